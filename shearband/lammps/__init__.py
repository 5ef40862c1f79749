"""Bridge to LAMMPS: input decks that run the same DEM, and a reader for its dump files.

``write_deck`` writes a LAMMPS input script and data file reproducing a shearband DEM
state (same contact law, Lees-Edwards shear via a triclinic box); ``read_dump`` reads
LAMMPS custom dumps (``id x y vx vy``) into frames in shearband's conventions, so the
coarse graining can use data from far larger LAMMPS runs; ``read_pressure`` reads the
pressure tensor a deck writes with ``pressure_every`` (:mod:`.pressure`).
"""

from .deck import LammpsDeck, parse_deck, write_deck
from .dump import DumpFrame, LammpsDumpTrajectory, read_dump
from .pressure import read_pressure
from .runner import lammps_available, run_lammps

__all__ = [
    "DumpFrame",
    "LammpsDeck",
    "LammpsDumpTrajectory",
    "lammps_available",
    "parse_deck",
    "read_dump",
    "read_pressure",
    "run_lammps",
    "write_deck",
]

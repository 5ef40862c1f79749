r"""LAMMPS input decks that run the shearband DEM (same contact law, same Lees-Edwards shear).

The deck uses LAMMPS ``units lj`` with shearband's paper units (mass :math:`m`, length
:math:`d`, time :math:`2d/U`), ``atom_style sphere`` disks of diameter 1 and mass 1 in 2D,
``pair_style granular`` with the ``hooke`` normal model and ``damping velocity`` (so
:math:`f_n = k_n \delta - \eta_n \dot\delta` exactly as in :mod:`shearband.dem`), no
tangential force, and Lees-Edwards shear as a triclinic box whose ``xy`` tilt grows at speed
:math:`U = 2` (``fix deform ... xy vel 2.0 remap v``).

Why the box is flipped by hand: with ``fix deform ... remap v flip yes`` LAMMPS
(22 Jul 2025) wraps atoms at a box flip without the Lees-Edwards velocity shift,
which injects energy (a 13-18 % temperature jump per affected flip).  The deck
therefore uses ``flip no`` and runs in chunks; between chunks, when the tilt has
reached :math:`+L/2`, it changes the tilt by :math:`-L` (``change_box`` without ``remap``: the same
periodic lattice, so no atom changes its y image and no velocity shift is owed) and
the next ``run`` rebuilds the neighbour lists before any force is computed.

Why the initial tilt leads the offset by :math:`U \Delta t`: ``fix deform`` changes the box
at the end of each step, so the forces of step :math:`n` see the tilt of step :math:`n - 1`,
one step (:math:`U \Delta t = 0.005 d` at :math:`\Delta t = t_c/20`) behind shearband's offset
:math:`s(t_n)`.  That is a valid Lees-Edwards system (the offset shifted in time by
:math:`\Delta t`), but not the *same* trajectory: a cross-boundary collision then has a
different impact parameter (measured: outgoing velocities differ by
:math:`1.6 \times 10^{-3}` at :math:`t_c/20`).  With the tilt started :math:`U \Delta t` ahead
they differ by :math:`1.8 \times 10^{-4}` at :math:`t_c/20` and :math:`2.7 \times 10^{-5}` at
:math:`t_c/100`, LAMMPS' half-step dashpot
velocity (``tests/lammps``).  The deck records the lead (``variable tilt_lead``);
:func:`shearband.lammps.read_dump` subtracts it, so a dump's offset is shearband's.

Hand-written (not a LAMMPS Python API call) so that a deck can be generated and
inspected on machines without LAMMPS; :func:`parse_deck` reads it back.
"""

from __future__ import annotations

import math
import os
import shlex
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io import write_text_atomic
from ..params import ContactLaw, ShearBox, check_range
from ..units import SHEAR_VELOCITY
from .pressure import PRESSURE_NAME, pressure_commands

INPUT_NAME = "in.shear"
DATA_NAME = "data.shear"


@dataclass(frozen=True)
class LammpsDeck:
    r"""Paths and settings of a generated deck.

    Attributes
    ----------
    input_path, data_path : pathlib.Path
        The input script and the data file.
    dump_path : pathlib.Path or None
        Where LAMMPS will write the custom dump (relative to its working directory).
    n_steps : int
        Total number of time steps the deck runs.
    dt : float
        Time step in :math:`2d/U`.
    tilt_lead : float
        Lead :math:`U \Delta t` of the box tilt over the Lees-Edwards offset (:math:`d`); pass it to
        :func:`shearband.lammps.read_dump`.
    pressure_path : pathlib.Path or None
        Where LAMMPS writes the pressure tensor (:func:`shearband.lammps.read_pressure`).
    """

    input_path: Path
    data_path: Path
    dump_path: Path | None
    n_steps: int
    dt: float
    tilt_lead: float
    pressure_path: Path | None = None


def _data_file(
    box: ShearBox,
    positions: np.ndarray,
    velocities: np.ndarray,
    offset: float = 0.0,
    lead: float = 0.0,
) -> str:
    L = box.box_length
    # the tilt is the Lees-Edwards offset plus the lead, in LAMMPS' range [-L/2, L/2)
    tilt = (offset + lead + 0.5 * L) % L - 0.5 * L
    n = positions.shape[0]
    lines = [
        "shearband initial state (paper units: m, d, 2d/U)",
        "",
        f"{n} atoms",
        "1 atom types",
        "",
        f"0.0 {L!r} xlo xhi",
        f"0.0 {L!r} ylo yhi",
        "-0.5 0.5 zlo zhi",
        f"{tilt!r} 0.0 0.0 xy xz yz",
        "",
        "Atoms # sphere",
        "",
    ]
    # atom_style sphere: id type diameter density x y z; in 2D LAMMPS takes the density
    # per area, so 4/pi gives mass 1 for diameter 1 (the deck also sets the mass to 1).
    dens = 4.0 / math.pi
    for i in range(n):
        lines.append(
            f"{i + 1} 1 1.0 {dens!r} {float(positions[i, 0])!r} {float(positions[i, 1])!r} 0.0"
        )
    lines += ["", "Velocities", ""]
    for i in range(n):
        lines.append(
            f"{i + 1} {float(velocities[i, 0])!r} {float(velocities[i, 1])!r} 0.0 0.0 0.0 0.0"
        )
    return "\n".join(lines) + "\n"


def _input_script(
    box: ShearBox,
    contact: ContactLaw,
    dt: float,
    n_steps: int,
    dump_every: int,
    dump_name: str | None,
    skin: float,
    thermo_every: int,
    lead: float,
    pressure_every: int = 0,
) -> str:
    L = box.box_length
    pressure = pressure_commands(pressure_every) if pressure_every > 0 else []
    dump = (
        [
            f"dump traj all custom {dump_every} {dump_name} id x y vx vy",
            "dump_modify traj sort id format float %.17g",
        ]
        if dump_name
        else ["# no dump requested"]
    )
    return "\n".join(
        [
            "# shearband DEM in LAMMPS: frictionless disks, linear spring-dashpot, Lees-Edwards",
            "# units: LAMMPS lj with m = d = 1 and time unit 2d/U (shearband's paper units)",
            f"# N = {box.n}, L = {L!r} d, nu0 = {box.area_fraction!r}, eps = {box.eps!r},"
            f" e = {contact.restitution!r}",
            "units lj",
            "dimension 2",
            "atom_style sphere",
            "atom_modify map array",
            "boundary p p p",
            "comm_modify vel yes",
            f"read_data {DATA_NAME}",
            "set group all mass 1.0",
            "pair_style granular",
            f"pair_coeff * * hooke {contact.k_n!r} {contact.eta_n!r} "
            "tangential linear_nohistory 0.0 0.0 damping velocity",
            f"neighbor {skin!r} bin",
            "neigh_modify delay 0 every 1 check yes",
            "fix integrate all nve/sphere disc",
            "fix twod all enforce2d",
            "# Lees-Edwards: the tilt xy is the offset of the upper image; it grows at U = 2.",
            "# 'flip no' on purpose: LAMMPS' own flip (flip yes) wraps atoms without the",
            "# Lees-Edwards velocity shift and injects energy; we flip by hand below.",
            f"fix shear all deform 1 xy vel {SHEAR_VELOCITY!r} remap v flip no",
            "# fix deform moves the tilt at the end of a step, so forces see the tilt of the",
            "# previous step; the data file's tilt leads shearband's offset by U dt to match.",
            f"variable tilt_lead equal {lead!r}",
            f"timestep {dt!r}",
            f"thermo {thermo_every}",
            "thermo_style custom step time xy ke press",
            *dump,
            *pressure,
            f"variable total equal {n_steps}",
            "label chunk",
            "# steps left, and steps until the tilt reaches +L/2",
            "variable left equal v_total-step",
            f"variable room equal floor((0.5*lx-xy)/({SHEAR_VELOCITY!r}*dt))",
            "variable n equal ternary(v_left<v_room,v_left,v_room)",
            "run ${n}",
            'if "$(step) >= ${total}" then "jump SELF done"',
            "# hand flip: xy -> xy - L is the same periodic lattice (no y image changes, so",
            "# no velocity shift is owed); the next run rebuilds the neighbour lists.",
            "change_box all xy delta $(-lx) units box",
            "jump SELF chunk",
            "label done",
            "",
        ]
    )


def write_deck(
    directory: str | os.PathLike,
    box: ShearBox,
    contact: ContactLaw,
    positions: np.ndarray,
    velocities: np.ndarray,
    *,
    dt: float | None = None,
    n_steps: int,
    dump_every: int = 0,
    dump_name: str = "dump.lammpstrj",
    offset: float = 0.0,
    skin: float = 0.3,
    thermo_every: int = 10000,
    pressure_every: int = 0,
) -> LammpsDeck:
    r"""Write ``in.shear`` and ``data.shear`` running the given state in LAMMPS.

    Parameters
    ----------
    directory : path
        Output directory (created if missing); files are written atomically.
    box, contact : ShearBox, ContactLaw
        The system (paper units).
    positions, velocities : ndarray, shape (N, 2)
        Initial state: positions in :math:`[0, L)` (:math:`d`), lab-frame velocities
        (:math:`U/2`), with the streaming profile :math:`u = \varepsilon (y - L/2)` as in
        :mod:`shearband.dem`.
    dt : float, optional
        Time step in :math:`2d/U` (default :math:`t_c / 20`), validated by the contact law.
    n_steps : int
        Number of time steps to run (>= 0).
    dump_every : int
        Dump interval in steps (0: no dump).
    dump_name : str
        Dump file name, relative to LAMMPS' working directory.
    skin : float
        Neighbour skin in d.
    offset : float
        Lees-Edwards offset :math:`s` of the state (:math:`d`); the initial tilt is
        :math:`s + U \Delta t`
        (the lead explained in the module docstring).
    pressure_every : int
        Write the pressure tensor (kinetic part about shearband's streaming profile,
        virial, and LAMMPS' ``temp/deform`` pressure) every that many steps to
        ``pressure.txt`` (0: not at all; :mod:`shearband.lammps.pressure`).

    Returns
    -------
    LammpsDeck
    """
    pos, vel = box.check_state(positions, velocities)
    dt = contact.default_time_step() if dt is None else contact.check_time_step(dt)
    if isinstance(n_steps, bool) or not isinstance(n_steps, int) or n_steps < 0:
        raise ValueError(f"n_steps = {n_steps!r} must be an integer in [0, inf)")
    if isinstance(dump_every, bool) or not isinstance(dump_every, int) or dump_every < 0:
        raise ValueError(f"dump_every = {dump_every!r} must be an integer in [0, inf)")
    if (
        isinstance(pressure_every, bool)
        or not isinstance(pressure_every, int)
        or pressure_every < 0
    ):
        raise ValueError(f"pressure_every = {pressure_every!r} must be an integer in [0, inf)")
    check_range("skin", skin, 0.0, 1.0, low_open=True)
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    data_path = out / DATA_NAME
    input_path = out / INPUT_NAME
    lead = SHEAR_VELOCITY * dt
    write_text_atomic(data_path, _data_file(box, pos, vel, check_range("offset", offset), lead))
    name = dump_name if dump_every > 0 else None
    write_text_atomic(
        input_path,
        _input_script(
            box, contact, dt, n_steps, dump_every, name, skin, thermo_every, lead, pressure_every
        ),
    )
    return LammpsDeck(
        input_path=input_path,
        data_path=data_path,
        dump_path=(out / dump_name) if name else None,
        n_steps=n_steps,
        dt=dt,
        tilt_lead=lead,
        pressure_path=(out / PRESSURE_NAME) if pressure_every > 0 else None,
    )


def parse_deck(path: str | os.PathLike) -> dict:
    """Parse a deck written by :func:`write_deck` back into its settings.

    Parameters
    ----------
    path : path
        The input script (``in.shear``).

    Returns
    -------
    dict
        ``commands`` (list of (name, args) in order), and the settings ``k_n``,
        ``eta_n``, ``dt``, ``tilt_velocity``, ``flip``, ``n_steps``, ``units``,
        ``dimension``, ``damping``, ``dump_every``, ``data_file``, ``tilt_lead``,
        ``pressure_every``.
    """
    commands: list[tuple[str, list[str]]] = []
    for raw in Path(path).read_text().splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        words = shlex.split(line, posix=True)
        commands.append((words[0], words[1:]))
    out: dict = {"commands": commands, "dump_every": 0, "pressure_every": 0}
    for name, args in commands:
        if name == "units":
            out["units"] = args[0]
        elif name == "dimension":
            out["dimension"] = int(args[0])
        elif name == "read_data":
            out["data_file"] = args[0]
        elif name == "pair_coeff":
            i = args.index("hooke")
            out["k_n"], out["eta_n"] = float(args[i + 1]), float(args[i + 2])
            out["damping"] = args[args.index("damping") + 1]
        elif name == "timestep":
            out["dt"] = float(args[0])
        elif name == "fix" and args[2] == "deform":
            i = args.index("xy")
            if args[i + 1] != "vel":
                raise ValueError(f"unexpected deform style {args[i + 1]!r} in {path}")
            out["tilt_velocity"] = float(args[i + 2])
            out["flip"] = args[args.index("flip") + 1]
            out["remap"] = args[args.index("remap") + 1]
        elif name == "variable" and args[0] == "total":
            out["n_steps"] = int(args[2])
        elif name == "variable" and args[0] == "tilt_lead":
            out["tilt_lead"] = float(args[2])
        elif name == "dump":
            out["dump_every"] = int(args[3])
        elif name == "fix" and args[2] == "ave/time" and args[0] == "pressure":
            out["pressure_every"] = int(args[3])
    return out


def read_data_file(path: str | os.PathLike) -> tuple[float, np.ndarray, np.ndarray]:
    """Read a data file written by :func:`write_deck`: ``(L, positions, velocities)``."""
    lines = Path(path).read_text().splitlines()
    L = None
    n = None
    for ln in lines:
        if ln.endswith("xlo xhi"):
            L = float(ln.split()[1])
        elif ln.endswith(" atoms"):
            n = int(ln.split()[0])
    if L is None or n is None:
        raise ValueError(f"{path} is not a shearband LAMMPS data file")
    ia = next(i for i, ln in enumerate(lines) if ln.startswith("Atoms"))
    iv = next(i for i, ln in enumerate(lines) if ln.startswith("Velocities"))
    atoms = np.array([ln.split() for ln in lines[ia + 2 : ia + 2 + n]], dtype=float)
    vels = np.array([ln.split() for ln in lines[iv + 2 : iv + 2 + n]], dtype=float)
    order = np.argsort(atoms[:, 0])
    vorder = np.argsort(vels[:, 0])
    return L, atoms[order][:, 4:6], vels[vorder][:, 1:3]

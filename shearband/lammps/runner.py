"""Run a deck with the ``lammps`` Python package, where it is installed.

The PyPI ``lammps`` wheel links against MPICH's ``libmpi.so.12``, which the ``mpich``
wheel installs into ``<prefix>/lib``; that directory is not on the loader path of a
venv, so the library is preloaded (RTLD_GLOBAL) before ``lammps`` is imported.
Install both with ``pip install -e ".[lammps]"``.
"""

from __future__ import annotations

import ctypes
import os
import sys
from pathlib import Path


def _preload_mpi() -> None:
    for cand in (Path(sys.prefix) / "lib" / "libmpi.so.12", Path(sys.prefix) / "lib" / "libmpi.so"):
        if cand.exists():
            ctypes.CDLL(str(cand), mode=ctypes.RTLD_GLOBAL)
            return


def lammps_available() -> bool:
    """True if the ``lammps`` Python module can be imported and started."""
    try:
        _preload_mpi()
        import lammps  # noqa: F401
    except (ImportError, OSError):
        return False
    return True


def run_lammps(input_path: str | os.PathLike, *, log: str | None = None) -> dict:
    """Run a LAMMPS input script in its own directory.

    Parameters
    ----------
    input_path : path
        The input script; relative file names inside it resolve against its directory.
    log : str, optional
        LAMMPS log file (default: none).

    Returns
    -------
    dict
        ``step`` (final time step) and ``xy`` (final tilt) read back from LAMMPS.
    """
    _preload_mpi()
    import lammps

    p = Path(input_path).resolve()
    cwd = os.getcwd()
    os.chdir(p.parent)
    try:
        lmp = lammps.lammps(cmdargs=["-log", log or "none", "-screen", "none", "-nocite"])
        try:
            lmp.file(p.name)
            out = {"step": int(lmp.get_thermo("step")), "xy": float(lmp.get_thermo("xy"))}
        finally:
            lmp.close()
    finally:
        os.chdir(cwd)
    return out

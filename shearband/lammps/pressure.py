r"""The pressure tensor in a LAMMPS deck, comparable with the DEM's ``pressure_tensor``.

LAMMPS' ``compute pressure`` adds to the virial the kinetic-energy tensor of a temperature
compute.  With the shear of our decks (``fix deform ... xy vel 2.0``) the natural one is
``compute temp/deform``, which subtracts the streaming velocity
``h_rate[5] lamda_y + h_ratelo[0]`` :math:`= (dxy/dt) (y - y_\text{lo}) / l_y`: zero at the
bottom of the box, :math:`U` at the top (LAMMPS source ``compute_temp_deform.cpp``).
shearband's profile is centred, :math:`u = (U/L)(y - L/2)` (zero mean momentum in the box),
so with our velocities ``temp/deform``'s thermal velocity is :math:`V_x - U/2` and its
kinetic :math:`P_{xx}` is too large by :math:`\sum m (U/2)^2 / A - U \sum m V_x / A`, i.e.
:math:`N m / A` (0.23 at :math:`\nu = 0.18`, a hundred times the pressure itself);
:math:`P_{xy}` and :math:`P_{yy}` are unaffected (zero mean :math:`V_y`).  The deck therefore
takes the kinetic part with an atom-style variable relative to shearband's own profile, and
LAMMPS' virial alone from ``compute pressure NULL virial`` (the pair forces'
:math:`r \otimes f`, compressive positive: the same definition as ours); ``temp/deform``'s
pressure is written beside them for the record.

Columns of the output (``pressure.txt``, one row every ``pressure_every`` steps, the
velocities of the end of the step): ``step``, ``Pxx Pxy Pyy`` (kinetic about our profile +
virial), ``Cxx Cxy Cyy`` (virial), ``Dxx Dxy Dyy`` (``compute pressure`` with
``temp/deform``), all in :math:`m (U/2)^2/d^2`.  LAMMPS' dashpot acts with the half-step
velocity (docs/lammps.md), which leaves the time averages unchanged to
:math:`O(\Delta t^2)`.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..units import SHEAR_VELOCITY

__all__ = ["PRESSURE_COLUMNS", "PRESSURE_NAME", "pressure_commands", "read_pressure"]

#: File name of the pressure output in the deck's directory.
PRESSURE_NAME = "pressure.txt"

#: Columns of :data:`PRESSURE_NAME` (module docstring).
PRESSURE_COLUMNS: tuple[str, ...] = (
    "step", "Pxx", "Pxy", "Pyy", "Cxx", "Cxy", "Cyy", "Dxx", "Dxy", "Dyy",
)  # fmt: skip


def pressure_commands(every: int, name: str = PRESSURE_NAME) -> list[str]:
    """The deck lines writing the pressure tensor every ``every`` steps (module docstring).

    Parameters
    ----------
    every : int
        Output interval in time steps.
    name : str
        File name of the output, relative to the deck's directory.

    Returns
    -------
    list of str
        LAMMPS input lines: the computes and variables of the tensor and a ``fix print`` to
        ``name`` with the columns :data:`PRESSURE_COLUMNS` (in :math:`m (U/2)^2/d^2`).
    """
    u = SHEAR_VELOCITY
    return [
        "# pressure tensor (compressive positive): kinetic part about shearband's centred",
        "# profile u = (U/L)(y - L/2) (temp/deform's is zero at ylo: written only for the",
        "# record, as D*), virial part from the pair forces",
        f"variable vpx atom vx-{u!r}*(y/ly-0.5)",
        "variable kxx atom mass*v_vpx*v_vpx",
        "variable kxy atom mass*v_vpx*vy",
        "variable kyy atom mass*vy*vy",
        "compute kin all reduce sum v_kxx v_kxy v_kyy",
        "compute vir all pressure NULL virial",
        "compute tdef all temp/deform",
        "compute pdef all pressure tdef",
        "variable area equal lx*ly",
        "variable pxx equal c_kin[1]/v_area+c_vir[1]",
        "variable pxy equal c_kin[2]/v_area+c_vir[4]",
        "variable pyy equal c_kin[3]/v_area+c_vir[2]",
        f"fix pressure all ave/time {every} 1 {every} v_pxx v_pxy v_pyy c_vir[1] c_vir[4] "
        f'c_vir[2] c_pdef[1] c_pdef[4] c_pdef[2] file {name} format " %.12g"',
    ]


def read_pressure(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read a deck's pressure output: a dict of the :data:`PRESSURE_COLUMNS` arrays.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If it holds no rows or rows of the wrong width (naming the file).
    """
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"LAMMPS pressure file {p} does not exist")
    rows = []
    for line in p.read_text().splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        parts = line.split()
        if len(parts) != len(PRESSURE_COLUMNS):
            raise ValueError(
                f"LAMMPS pressure file {p}: a row has {len(parts)} columns, expected "
                f"{len(PRESSURE_COLUMNS)}"
            )
        rows.append([float(v) for v in parts])
    if not rows:
        raise ValueError(f"LAMMPS pressure file {p} holds no rows")
    arr = np.asarray(rows)
    out = {k: arr[:, i] for i, k in enumerate(PRESSURE_COLUMNS)}
    out["step"] = out["step"].astype(np.int64)
    return out

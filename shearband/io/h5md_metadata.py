"""What shearband's H5MD files say for other tools (the layout is in
:mod:`shearband.io.h5md`).

**Lees-Edwards.**  H5MD's ``boundary`` attribute knows only ``"periodic"`` and ``"none"`` per
dimension: both are ``"periodic"`` (a particle leaving through a face re-enters through the
opposite one).  That the y images are displaced along x by the offset and move at the shear
velocity is said in ``/particles/all/lees_edwards``, where ESPResSo's H5MD writer puts it
(the box attribute ``lees_edwards`` names the group): attributes ``shear_velocity`` (:math:`U/2`),
``shear_rate`` (``shear_velocity / L``, :math:`1/(2d/U)`) and ``description``; datasets
``direction = 0`` (the images move along x) and ``normal = 1`` (across the y boundary); the
group ``offset/{value,step,time}``, a hard link to ``/observables/lees_edwards_offset`` (one
dataset, two names).

**Units.**  Every ``value`` and ``time`` dataset of a dimensional quantity carries H5MD's
``unit`` attribute, a string of unit factors (symbol and integer power, a leading number for
a multiple) in the package's units: ``d`` (length), :math:`2 d U^{-1}` (time), :math:`0.5 U`
(velocity); dimensionless data (tau, ids, groups) carry none.  :data:`UNIT_SYMBOLS` names the
symbols (the ``/h5md`` attribute ``unit_symbols``).

**Parameters.**  ``/parameters`` holds the contact law in the package's units (``k_n = 2000``,
``eta_n = 2`` for the paper's law) and, as ``k_n_U_units``, ``eta_n_U_units``, in the paper's U
units (500 :math:`m U^2/d^2`, 1 :math:`m U/d`, as the docs quote them); ``/parameters/units`` names
the unit of every dimensional parameter (:data:`PARAMETER_UNITS`).
"""

from __future__ import annotations

from typing import Any

import h5py
import numpy as np

from .. import units

__all__ = [
    "PARAMETER_UNITS",
    "UNITS",
    "UNIT_SYMBOLS",
    "with_u_units",
    "write_lees_edwards",
]

#: H5MD ``unit`` strings of the package's units (module docstring).
UNITS: dict[str, str] = {"length": "d", "time": "2 d U-1", "velocity": "0.5 U"}
#: What the unit symbols mean (stored as the ``/h5md`` attribute ``unit_symbols``).
UNIT_SYMBOLS = (
    "m: disk mass; d: disk diameter; U: relative speed of the Lees-Edwards images "
    "(the package's units: time 2d/U, velocity U/2)"
)
#: The unit of each dimensional run parameter (``/parameters/units``); parameters not
#: named are dimensionless (counts, fractions, flags, tau values).
PARAMETER_UNITS: dict[str, str] = {
    "box_length": "d",
    "k_n": "0.25 m U2 d-2",
    "eta_n": "0.5 m U d-1",
    "k_n_U_units": "m U2 d-2",
    "eta_n_U_units": "m U d-1",
    "mass": "m",
    "contact_time": "2 d U-1",
    "dt": "2 d U-1",
    "shear_velocity": "0.5 U",
    "noise": "0.5 U",
    "skin": "d",
    "overlap_bound": "d",
}
#: Element paths and their units (``value`` datasets).
_VALUE_UNITS = {
    "particles/all/position": UNITS["length"],
    "particles/all/velocity": UNITS["velocity"],
    "observables/lees_edwards_offset": UNITS["length"],
}


def with_u_units(parameters: dict[str, Any]) -> dict[str, Any]:
    """The parameters, with the contact law also in the paper's U units (module docstring)."""
    out = dict(parameters)
    k, eta = out.get("k_n"), out.get("eta_n")
    if isinstance(k, (int, float)) and not isinstance(k, bool):
        out.setdefault("k_n_U_units", units.spring_to_u_units(float(k)))
    if isinstance(eta, (int, float)) and not isinstance(eta, bool):
        out.setdefault("eta_n_U_units", units.damping_to_u_units(float(eta)))
    return out


def write_lees_edwards(
    part: h5py.Group, offset: h5py.Group, box_length: float, parameters: dict[str, Any]
) -> None:
    """Write the ``lees_edwards`` group (module docstring); its offset is the observable's.

    Parameters
    ----------
    part : h5py.Group
        The particle group (``particles/all``) the group is created in.
    offset : h5py.Group
        The H5MD element of the Lees-Edwards offset observable (``d``), linked as the
        group's offset.
    box_length : float
        Box side ``L`` (``d``), for the shear rate.
    parameters : dict
        Run parameters; ``shear_velocity`` (:math:`U/2`) defaults to
        :data:`shearband.units.SHEAR_VELOCITY`.
    """
    v = parameters.get("shear_velocity", units.SHEAR_VELOCITY)
    v = float(v) if isinstance(v, (int, float)) else units.SHEAR_VELOCITY
    le = part.create_group("lees_edwards")
    le.attrs["description"] = (
        "Lees-Edwards boundary: the periodic images across y (normal axis 1) are "
        "displaced along x (direction axis 0) by offset(t) in [0, L) and move at "
        "+-shear_velocity/2; shear_rate = shear_velocity / L"
    )
    le.attrs["shear_velocity"] = v
    le.attrs["shear_velocity_unit"] = UNITS["velocity"]
    le.attrs["shear_rate"] = v / box_length
    le.attrs["shear_rate_unit"] = "0.5 U d-1"
    le.create_dataset("direction", data=np.int64(0))
    le.create_dataset("normal", data=np.int64(1))
    le["offset"] = offset  # a hard link: one dataset, two names

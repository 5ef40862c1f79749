r"""Mode series: the layering-mode sums of a run as a time series, from frames or recorded.

A :class:`ModeSeries` holds ``a_n(t)`` for :math:`n = 1\ldots M` and the four densities (number,
peculiar x- and y-momentum, peculiar kinetic energy; :mod:`shearband.dem.kernels.modes`) at
uniformly spaced times.  It comes from

* a DEM run that recorded the observable ``modes/layering`` (every ``observables_every``
  steps, :class:`shearband.dem.observables.LayeringModes`), or
* the frames of any trajectory :func:`shearband.io.open_trajectory` reads (H5MD or LAMMPS
  dumps, with velocities), through the same compiled sums (:func:`frame_mode_sums`),

both by :func:`read_mode_series`.  Units: ``t`` in :math:`2d/U`; the sums per particle in
``1``, :math:`m U/2`, :math:`m U/2`, :math:`m U^2/4`.

The *symmetric basis*.  The sheared box is invariant under the point reflection about its centre
(:math:`r -> 2c - r`, :math:`v -> -v`: the Lees-Edwards images and the shear profile map onto
themselves).  It maps ``a_n`` onto ``S conj(a_n)`` with :math:`S = \operatorname{diag}(1, -1, -1,
1)`, so the vector :math:`b_n = (a_{\mathrm{number}}, -i a_{px}, -i a_{py}, a_{\mathrm{energy}})`
(:func:`symmetric_basis`) has the same statistics as its complex conjugate: its correlation matrices
and the ensemble means of symmetric starts are real, and the generator in this basis is a real
matrix (its eigenvalues are real or complex-conjugate pairs).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import units
from ..docstrings import fill_in_docstring
from ..io import atomic_output, dumps, open_trajectory

__all__ = [
    "MODE_FIELDS",
    "SERIES_NAME",
    "ModeSeries",
    "frame_mode_sums",
    "read_mode_series",
    "symmetric_basis",
]

#: Name of the recorded time series in a trajectory (``/observables/modes/layering``).
SERIES_NAME = "modes/layering"
#: The four densities of a mode, in column order.
MODE_FIELDS: tuple[str, ...] = ("number", "momentum_x", "momentum_y", "energy")
#: ``b = ROTATION * a`` (elementwise): the symmetric basis (module docstring).
ROTATION = np.array([1.0, -1j, -1j, 1.0])


def symmetric_basis(a: np.ndarray) -> np.ndarray:
    """:math:`b = (a_0, -i a_1, -i a_2, a_3)` along the last axis (module docstring)."""
    a = np.asarray(a)
    if a.shape[-1] != 4:
        raise ValueError(f"mode vectors must have 4 components on the last axis, got {a.shape}")
    return a * ROTATION


def frame_mode_sums(frame: Any, modes: int, shear_velocity: float = 2.0, mass: float = 1.0):
    """Layering-mode sums ``(modes, 4)`` of one :class:`shearband.io.Frame` (with velocities).

    Parameters
    ----------
    frame : shearband.io.Frame
        Positions in :math:`d`, velocities in :math:`U/2`, its box length :math:`L` in
        :math:`d`.
    modes : int
        Number of layering modes :math:`n = 1 \\ldots` ``modes``.
    shear_velocity : float
        Lees-Edwards image velocity in :math:`U/2` (the linear profile it sets is
        subtracted to give peculiar velocities; 2 in paper units).
    mass : float
        Disk mass in :math:`m`.

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(modes, 4)``: the sums per particle (number, peculiar x- and
        y-momentum, peculiar kinetic energy).

    Raises
    ------
    ValueError
        If the frame has no velocities or ``modes < 1``.
    """
    from ..dem.kernels.modes import layering_mode_sums  # deferred: loads numba, scipy

    if frame.velocities is None:
        raise ValueError("frame_mode_sums needs a frame with velocities")
    if modes < 1:
        raise ValueError(f"modes = {modes} is outside the valid range [1, inf)")
    return layering_mode_sums(
        frame.positions, frame.velocities, frame.box_length, modes, shear_velocity, mass
    )


@dataclass(frozen=True)
@fill_in_docstring
class ModeSeries:
    r"""Layering-mode sums of one run at uniformly spaced times.

    Attributes
    ----------
    time : ndarray (T,)
        Times ``t`` (:math:`2d/U`), uniformly spaced by :attr:`interval`.
    values : complex ndarray (T, M, 4)
        ``a_n(t)`` for :math:`n = 1\ldots M` (row :math:`n - 1`), columns :data:`MODE_FIELDS`.
    box_length : float
        {ARG_BOX_LENGTH}
    n_particles : int
        ``N``.
    parameters : dict
        Run parameters (area fraction, restitution, seed, initial state, ...), as stored.
    """

    time: np.ndarray
    values: np.ndarray
    box_length: float
    n_particles: int
    parameters: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = np.asarray(self.time, dtype=float)
        v = np.asarray(self.values)
        if v.ndim != 3 or v.shape[2] != 4 or v.shape[0] != t.size:
            raise ValueError(
                f"values must have shape (len(time), M, 4) = ({t.size}, M, 4), got {v.shape}"
            )
        if t.size >= 3:
            dt = np.diff(t)
            if np.any(dt <= 0) or np.ptp(dt) > 1e-6 * abs(dt.mean()):
                raise ValueError("mode series times must be uniformly spaced and increasing")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "values", v.astype(np.complex128, copy=False))

    @property
    def modes(self) -> int:
        """``M``, the highest mode."""
        return int(self.values.shape[1])

    @property
    def interval(self) -> float:
        """Sampling interval (:math:`2d/U`)."""
        return float(self.time[1] - self.time[0]) if self.time.size > 1 else math.nan

    @property
    def area_fraction(self) -> float:
        r""":math:`\nu_0 = N \pi / (4 L^2)`."""
        return self.n_particles * math.pi / 4.0 / self.box_length**2

    def wavenumber(self, n: int) -> float:
        r""":math:`k_n = 2 \pi n / L` (:math:`1/d`)."""
        return 2.0 * math.pi * n / self.box_length

    def mode(self, n: int, symmetric: bool = True) -> np.ndarray:
        """``(T, 4)`` series of mode ``n`` (in the symmetric basis by default).

        Parameters
        ----------
        n : int
            Layering mode, :math:`1 \\le n \\le` :attr:`modes` (wavenumber
            :math:`2\\pi n/L`).
        symmetric : bool
            Return the symmetric basis (:func:`symmetric_basis`) instead of the raw sums.

        Returns
        -------
        numpy.ndarray
            Complex, shape ``(T, 4)``: number, x- and y-momentum, kinetic energy per particle (in
            ``1``, :math:`m U/2`, :math:`m U/2`, :math:`m U^2/4`; the momenta times :math:`-i` in
            the symmetric basis).

        Raises
        ------
        ValueError
            If ``n`` is out of range.
        """
        if not 1 <= n <= self.modes:
            raise ValueError(f"mode n = {n} is outside the valid range [1, {self.modes}]")
        a = self.values[:, n - 1, :]
        return symmetric_basis(a) if symmetric else a

    def after(self, t_start: float) -> ModeSeries:
        """The part at ``t >= t_start``."""
        keep = self.time >= t_start - 1e-9 * max(1.0, abs(t_start))
        return ModeSeries(
            self.time[keep], self.values[keep], self.box_length, self.n_particles, self.parameters
        )

    # -- files ----------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write an ``.npz`` file atomically (:func:`shearband.io.atomic_output`)."""
        path = Path(path)
        with atomic_output(path) as tmp, open(tmp, "wb") as fh:
            np.savez_compressed(
                fh,
                time=self.time,
                values=self.values,
                box_length=self.box_length,
                n_particles=self.n_particles,
                parameters=np.array(dumps(self.parameters, indent=None)),
            )
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> ModeSeries:
        """Read a file written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as z:
            return cls(
                z["time"],
                z["values"],
                float(z["box_length"]),
                int(z["n_particles"]),
                json.loads(str(z["parameters"])),
            )


def _shear_velocity(parameters: dict[str, Any]) -> float:

    v = parameters.get("shear_velocity", units.SHEAR_VELOCITY)
    return float(v) if isinstance(v, (int, float)) else units.SHEAR_VELOCITY


#: How to get a mode series from a DEM run (the message of non-uniform frames).
HOW_TO_RECORD = (
    "record the sums during the run (shearband dem ... --observables modes/layering "
    "--observables-every STEPS), or compute them from frames at uniform times (one "
    "snapshot group: --snapshots T --samples K --sample-every STEPS)"
)


def _check_frame_times(path: str | os.PathLike, t: np.ndarray) -> None:
    """Refuse frames that are not a uniform series, saying how to get one."""
    if t.size < 3:
        return
    dt = np.diff(t)
    if np.all(dt > 0) and np.ptp(dt) <= 1e-6 * abs(dt.mean()):
        return
    shown = ", ".join(f"{v:.6g}" for v in t[:6]) + (", ..." if t.size > 6 else "")
    raise ValueError(
        f"{path}: no recorded {SERIES_NAME} series, and its {t.size} frames are not "
        f"uniformly spaced in time (t = {shown}; 2d/U), as the mode analysis needs: "
        + HOW_TO_RECORD
    )


def read_mode_series(
    path: str | os.PathLike, modes: int | None = None, source: str = "auto"
) -> ModeSeries:
    """The mode series of a trajectory file.

    Parameters
    ----------
    path : str or Path
        A trajectory :func:`shearband.io.open_trajectory` reads.
    modes : int, optional
        Highest mode ``M`` (default: all recorded, or 16 from frames).
    source : {"auto", "recorded", "frames"}
        ``"recorded"``: the time series ``/observables/modes/layering``; ``"frames"``: the
        sums of every frame (velocities needed); ``"auto"``: recorded if present.

    Returns
    -------
    ModeSeries

    Raises
    ------
    ValueError
        If the file holds neither (or not what ``source`` asks for), more modes are asked for
        than recorded, or the samples are not uniformly spaced in time.
    """
    if source not in ("auto", "recorded", "frames"):
        raise ValueError(f"source = {source!r} is not one of 'auto', 'recorded', 'frames'")
    with open_trajectory(path) as tr:
        params = dict(tr.parameters)
        recorded = SERIES_NAME in tr.observable_names
        if source == "recorded" and not recorded:
            raise ValueError(f"{path}: no recorded time series {SERIES_NAME}")
        if recorded and source != "frames":
            ts = tr.observable(SERIES_NAME)
            values = np.asarray(ts.value)
            if values.ndim != 3 or values.shape[1] < 1 or values.shape[2] != len(MODE_FIELDS):
                raise ValueError(
                    f"{path}: the recorded {SERIES_NAME} series has shape {values.shape}, "
                    f"not (samples, modes, {len(MODE_FIELDS)}): not a shearband mode series"
                )
            if modes is not None:
                if modes > values.shape[1] or modes < 1:
                    raise ValueError(
                        f"modes = {modes} is outside the valid range [1, {values.shape[1]}] "
                        f"recorded in {path}"
                    )
                values = values[:, :modes]
            time = np.asarray(ts.time, dtype=float)
        else:
            if len(tr) < 2:
                raise ValueError(
                    f"{path}: no recorded {SERIES_NAME} series and fewer than 2 frames"
                )
            _check_frame_times(path, np.asarray(tr.times, dtype=float))
            m = 16 if modes is None else int(modes)
            U = _shear_velocity(params)
            mass = float(params.get("mass", 1.0))
            values = np.stack([frame_mode_sums(tr.frame(k), m, U, mass) for k in range(len(tr))])
            time = np.asarray(tr.times, dtype=float)
        bad = int(np.count_nonzero(~np.isfinite(values))) + int(
            np.count_nonzero(~np.isfinite(time))
        )
        if bad:
            raise ValueError(
                f"{path}: the {SERIES_NAME} series holds {bad} non-finite (NaN or inf) "
                f"value(s) or time(s) among {values.size + time.size}; nothing can be "
                "measured from it"
            )
        return ModeSeries(time, values, float(tr.box_length), int(tr.n), params)

r"""The amplitude-statistics tracker of TDGL runs (a py-pde ``DataTracker``).

:class:`AmplitudeStatisticsTracker` records mean :math:`|A|`, max :math:`|A|`,
:math:`\langle |A|^2 \rangle`, the :math:`L^2` norm, the dominant wavevector and, at
requested times, the :math:`\zeta`-projection of Eq. (Abarbar) (the mean of :math:`A` over
:math:`\xi`).  Its table is a dict of numpy arrays and can be written as an HDF5 group next
to a py-pde FileStorage.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from pde.trackers.interrupts import InterruptsBase, parse_interrupt
from pde.trackers.trackers import DataTracker

from .grid import check_state, wavenumbers

__all__ = ["AmplitudeStatisticsTracker"]


class _MergedInterrupts(InterruptsBase):
    """Interrupt at the union of a py-pde interrupt and fixed times."""

    def __init__(self, base: InterruptsBase, times: Sequence[float] | np.ndarray):
        self.base = base
        self.times = np.sort(np.asarray(times, dtype=float))
        self.dt = getattr(base, "dt", 0.0)

    def copy(self) -> _MergedInterrupts:
        return _MergedInterrupts(self.base.copy(), self.times.copy())

    def initialize(self, t: float) -> float:
        self._next_base = self.base.initialize(t)
        return self._pick(t, inclusive=True)

    def _pick(self, t: float, inclusive: bool) -> float:
        later = self.times[self.times >= t] if inclusive else self.times[self.times > t]
        t_fixed = later[0] if later.size else math.inf
        return float(min(self._next_base, t_fixed))

    def next(self, t: float) -> float:
        tol = 1e-9 * (1.0 + abs(t))  # the solver may stop a rounding error short
        while self._next_base <= t + tol:
            self._next_base = self.base.next(t + tol)
        return self._pick(t + tol, inclusive=False)


class AmplitudeStatisticsTracker(DataTracker):
    r"""Record amplitude statistics of a TDGL run (a py-pde ``DataTracker``).

    Parameters
    ----------
    interrupts :
        When to record statistics (any py-pde interrupt spec, units ``tau``).
    projection_times : sequence of float, optional
        Times at which the zeta-projection :math:`\bar{\bar{A}}(\zeta, \tau)` (mean of
        ``A`` over ``xi``, Eq. (Abarbar)) is stored; the tracker also interrupts there.
    filename : str, optional
        Passed to py-pde's ``DataTracker`` (written at the end of the run).

    Attributes
    ----------
    times, data :
        py-pde's ``DataTracker`` record: the times and one dict of statistics per row.
    table : dict of ndarray
        Columns ``tau, mean_abs, max_abs, mean_abs2, l2_norm, k_xi, k_zeta``.
    projections : dict
        ``tau_requested``, ``tau`` (actual), ``zeta`` and ``abarbar`` (complex,
        shape ``(n_times, n_zeta)``).
    """

    name = "amplitude_statistics"
    _COLUMNS = ("tau", "mean_abs", "max_abs", "mean_abs2", "l2_norm", "k_xi", "k_zeta")

    def __init__(
        self,
        interrupts: Any = 0.1,
        *,
        projection_times: Sequence[float] | None = None,
        filename: str | None = None,
    ):
        super().__init__(self._statistics, interrupts=interrupts, filename=filename)
        self.projection_times = (
            np.sort(np.asarray(projection_times, dtype=float)) if projection_times else np.array([])
        )
        if self.projection_times.size:
            self.interrupt = _MergedInterrupts(parse_interrupt(interrupts), self.projection_times)
        self._proj: list[tuple[float, float, np.ndarray]] = []
        self._zeta: np.ndarray | None = None

    def initialize(self, field: Any, info: Any = None) -> float:
        r"""Prepare the tracker for a run on the grid of ``field`` (py-pde's hook).

        Parameters
        ----------
        field : pde.ScalarField
            The start state, the complex amplitude :math:`A`.
        info : dict, optional
            py-pde's run information.

        Returns
        -------
        float
            The first time to handle, in :math:`\tau` (py-pde's ``TrackerBase.initialize``).
        """
        check_state(field)
        grid = field.grid
        self._zeta = grid.axes_coords[-1].copy()
        self._vol = float(np.prod(grid.discretization))
        self._ks = wavenumbers(grid)
        self._pending = list(self.projection_times)
        return super().initialize(field, info)

    def _statistics(self, field: Any, t: float) -> dict[str, float]:
        """One row of statistics of ``field`` (the ``DataTracker`` function)."""
        a = field.data
        absa = np.abs(a)
        a2 = absa**2
        spec = np.abs(np.fft.fftn(a))
        idx = np.unravel_index(int(np.argmax(spec)), spec.shape)
        if a.ndim == 2:
            kx, kz = float(self._ks[0][idx[0]]), float(self._ks[1][idx[1]])
        else:
            kx, kz = 0.0, float(self._ks[0][idx[0]])
        return {
            "mean_abs": float(absa.mean()),
            "max_abs": float(absa.max()),
            "mean_abs2": float(a2.mean()),
            "l2_norm": float(math.sqrt(a2.sum() * self._vol)),
            "k_xi": kx,
            "k_zeta": kz,
        }

    def handle(self, field: Any, t: float) -> None:
        r"""Record the statistics row and any projection due at ``t`` (py-pde's hook).

        Parameters
        ----------
        field : pde.ScalarField
            The current amplitude :math:`A`.
        t : float
            The current time, in :math:`\tau`.
        """
        super().handle(field, float(t))
        a = field.data
        tol = 1e-9 * (1.0 + abs(t))
        while self._pending and self._pending[0] <= t + tol:
            t_req = self._pending.pop(0)
            prof = a.mean(axis=0) if a.ndim == 2 else a.copy()
            self._proj.append((t_req, float(t), np.asarray(prof, dtype=complex)))

    @property
    def table(self) -> dict[str, np.ndarray]:
        """The statistics as a dict of arrays (``tau`` first)."""
        out = {"tau": np.asarray(self.times, dtype=float).reshape(-1)}
        for name in self._COLUMNS[1:]:
            out[name] = np.array([row[name] for row in self.data], dtype=float)
        return out

    @property
    def projections(self) -> dict[str, np.ndarray]:
        """Zeta-projections recorded at the requested times."""
        n = 0 if self._zeta is None else self._zeta.size
        return {
            "tau_requested": np.array([p[0] for p in self._proj]),
            "tau": np.array([p[1] for p in self._proj]),
            "zeta": np.array([]) if self._zeta is None else self._zeta.copy(),
            "abarbar": np.array([p[2] for p in self._proj], dtype=complex).reshape(-1, n),
        }

    @property
    def dataframe(self) -> Any:
        """The statistics as a pandas DataFrame (columns of :attr:`table`; needs pandas)."""
        import pandas as pd  # deferred: pandas is heavy, loaded on first use

        return pd.DataFrame(self.table)

    def to_info(self) -> dict[str, Any]:
        """JSON-safe dict (complex values as ``[re, im]`` pairs) for storage info."""
        p = self.projections
        return {
            "statistics": {k: v.tolist() for k, v in self.table.items()},
            "projections": {
                "tau_requested": p["tau_requested"].tolist(),
                "tau": p["tau"].tolist(),
                "zeta": p["zeta"].tolist(),
                "abarbar": np.stack([p["abarbar"].real, p["abarbar"].imag], -1).tolist(),
            },
        }

    def to_hdf5(self, path: Any, group: str = "tdgl_statistics") -> None:
        """Write the table and projections as HDF5 group ``group`` of ``path``.

        Call after the run (py-pde's FileStorage has closed the file); an existing group
        of that name is replaced.

        Parameters
        ----------
        path : str or os.PathLike
            The HDF5 file (opened in append mode).
        group : str
            Name of the group.
        """
        import h5py  # deferred: h5py is heavy, loaded on first use

        with h5py.File(path, "a") as fh:
            if group in fh:
                del fh[group]
            grp = fh.create_group(group)
            for k, v in self.table.items():
                grp.create_dataset(k, data=v)
            pg = grp.create_group("projections")
            for k, v in self.projections.items():
                pg.create_dataset(k, data=v)
            grp.attrs["description"] = (
                "amplitude statistics of the hybrid TDGL run (tau = eps^2 t); projections: "
                "mean of A over xi, Eq. (Abarbar)"
            )

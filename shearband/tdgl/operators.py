r"""The Lees-Edwards linear operators of the hybrid TDGL (sheared coordinates).

In the sheared (Rogallo) coordinates :math:`\xi' = \xi - \zeta \tau/\varepsilon` the
amplitude is exactly doubly periodic in the Lees-Edwards box, and a Fourier label
:math:`(k, p)` (:math:`k` along :math:`\xi'`, :math:`p` along :math:`\zeta`, the ``fftfreq``
wavenumbers of the grid) is the lab wavevector :math:`(k, p - k \tau/\varepsilon)` of the
envelope, i.e. :math:`(k, q_c + p - k \tau/\varepsilon)` of the physical perturbation
:math:`A \phi e^{i q_c \zeta} + \text{c.c.}`.  The linear part is diagonal in the labels with
a time-dependent eigenvalue :math:`L_k(\tau)`; an operator provides its exact integral
:math:`\Lambda_k(t_1, t_2) = \int_{t_1}^{t_2} L_k \, d\tau` (inside the compiled ETDRK4
weights of :mod:`.kelvin_weights`, and as numpy arrays for the guard and the tests).

* :class:`QuadraticKelvinOperator` (``kelvin="quadratic"``, the default of the theory
  record): :math:`L = \sigma_c - D (p - k \tau/\varepsilon)^2`; in lab coordinates this is
  :math:`\partial_\tau A + (\zeta/\varepsilon) \partial_\xi A = \sigma_c A + D \partial_\zeta^2 A
  + \dots` and, written in the sheared labels as the paper's form,
  :math:`D_1 = D \tau^2/\varepsilon^2`, :math:`D_2 = -2 D \tau/\varepsilon`,
  :math:`D_\zeta = D`: positive semidefinite (:math:`D_2^2 = 4 D_1 D`), so well-posed.

  .. math::

      \Lambda = \sigma_c h - D h (q_1^2 + q_1 q_2 + q_2^2)/3,
      \qquad q_i = p - k t_i/\varepsilon

  (the closed form
  :math:`D[p^2 h - p k (t_2^2 - t_1^2)/\varepsilon + k^2 (t_2^3 - t_1^3)/(3 \varepsilon^2)]`
  without its cancellation).  With ``symbols="finite-difference"`` the same integral of
  :math:`\sigma_c + D_1 S_{xx} + D_2 S_{xz} + D S_{zz}` with py-pde's stencil symbols.
* :class:`ExactKelvinOperator` (``kelvin="exact"``): each label follows the theory's exact
  Kelvin amplitude (:mod:`shearband.theory.kelvin`: least-stable eigenvector start at
  :math:`\tau = 0`, acoustic-energy norm): :math:`k = 0` labels grow at
  :math:`\operatorname{Re} \sigma(q_c + p)` exactly; the labels of the rows
  :math:`0 < |k| \le \pi n_\text{exact}` (``exact_rows``) carry the exact :math:`\ln A_K`
  tabulated on the Magnus grid of their row (cubic Hermite in :math:`\tau`) until
  ``horizon`` or until they have decayed below :math:`e^{-\text{dead}}` (their own content is
  then gone; later, nonlinearly forced content cannot carry the non-normal history of a
  four-component mode in a scalar amplitude anyway); beyond that, and for rows
  :math:`|k| > \pi n_\text{exact}`, the rate is the instantaneous least-stable eigenvalue
  :math:`\operatorname{Re} \sigma(k, q(\tau))` (adiabatic), integrated exactly from a per-row
  table on an :math:`\operatorname{asinh}` grid of the lab wavenumber (linear beyond its
  ends, where the rate has reached its large-:math:`q` plateau).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..theory.base_state import BaseState
from ..theory.kelvin import adiabatic_rate, kelvin_decay_table, least_stable_mode
from .grid import fourier_symbols, wavenumbers

__all__ = [
    "KELVIN_KINDS",
    "ExactKelvinOperator",
    "KelvinOperator",
    "QuadraticKelvinOperator",
    "kelvin_operator",
    "run_horizon",
]

#: Values of ``TDGLCoefficients.kelvin``: the Lees-Edwards operators and the lab-frame form.
KELVIN_KINDS = ("quadratic", "exact", "none")

_I0 = np.zeros(1, dtype=np.int64)
_F0 = np.zeros(1)


def _labels(grid: Any) -> tuple[np.ndarray, np.ndarray]:
    """Flat ``(k, p)`` of the grid's Fourier labels (C order of the FFT array)."""
    ks = wavenumbers(grid)
    if grid.num_axes == 1:
        p = ks[0]
        return np.zeros_like(p), p.copy()
    kk, pp = np.meshgrid(ks[0], ks[1], indexing="ij")
    return kk.ravel().copy(), pp.ravel().copy()


class KelvinOperator:
    """A diagonal, time-dependent linear operator in the sheared labels (abstract).

    Attributes
    ----------
    shape : tuple of int
        The grid's shape.
    name : str
        ``"quadratic"`` or ``"exact"``.
    """

    name = ""

    def __init__(self, grid: Any) -> None:
        self.shape = tuple(grid.shape)
        self.size = int(np.prod(self.shape))

    def kernel_args(self) -> tuple:
        r"""``(kind, fp, ip, tab_lam, tab_rate, ad_c, ad_r)`` of the compiled :math:`\Lambda`."""
        raise NotImplementedError

    def log_factor(self, t1: float, t2: float) -> np.ndarray:
        r""":math:`\Lambda_k(t_1, t_2)` of every label (complex array of the grid's shape).

        Parameters
        ----------
        t1, t2 : float
            Limits of the integral, in :math:`\tau`.

        Returns
        -------
        numpy.ndarray
            :math:`\Lambda_k(t_1, t_2) = \int_{t_1}^{t_2} L_k \, d\tau` (dimensionless), complex,
            of the grid's shape.
        """
        from .kelvin_weights import log_factors  # deferred: loads numba, scipy

        return log_factors(self.kernel_args(), t1, t2, self.size).reshape(self.shape)

    def rate(self, t: float, dt: float = 1e-7) -> np.ndarray:
        r""":math:`L_k(t)` (per :math:`\tau`), by a symmetric difference of :math:`\Lambda`.

        Used by the numpy reference right-hand side; :math:`\Lambda` is the compiled kernel on every
        backend.

        Parameters
        ----------
        t : float
            Slow time :math:`\tau`.
        dt : float
            Half-width of the difference, in :math:`\tau`.

        Returns
        -------
        numpy.ndarray
            :math:`L_k(t)` per unit :math:`\tau`, complex, of the grid's shape.
        """
        lo = max(0.0, t - dt)
        return self.log_factor(lo, t + dt) / (t + dt - lo)


class QuadraticKelvinOperator(KelvinOperator):
    r""":math:`L = \sigma_c - D (p - k \tau/\varepsilon)^2` (module docstring).

    Parameters
    ----------
    sigma_c, D : float or complex
        Growth rate (per :math:`\tau`) and diffusion coefficient (:math:`\zeta^2/\tau`).
    eps : float
        Shear rate :math:`\varepsilon = 2d/L`.
    grid : CartesianGrid
        The periodic grid (its labels).
    symbols : {"spectral", "finite-difference"}
        Fourier symbols of the derivatives.
    """

    name = "quadratic"

    def __init__(
        self, sigma_c: Any, D: Any, eps: float, grid: Any, symbols: str = "spectral"
    ) -> None:
        super().__init__(grid)
        s, d = complex(sigma_c), complex(D)
        self.fp = np.array([s.real, s.imag, d.real, d.imag, float(eps)])
        self.symbols = symbols
        self.k, self.p = _labels(grid)
        if symbols == "spectral":
            self._args = (0, self.fp, _I0, self.k, self.p, _F0, _F0)
        else:
            sxx, sxz, szz = fourier_symbols(grid, symbols)
            if sxx is None or sxz is None:
                sxx = sxz = np.zeros(grid.shape)
            stacked = np.concatenate([np.ravel(sxx), np.ravel(sxz), np.ravel(szz)])
            self._args = (1, self.fp, _I0, _F0, _F0, stacked.astype(float), _F0)

    def kernel_args(self) -> tuple:
        return self._args


class ExactKelvinOperator(KelvinOperator):
    r"""The theory's exact Kelvin amplitude per label (module docstring).

    Parameters
    ----------
    base : shearband.theory.BaseState
        The uniform shear state (:math:`\varepsilon`, closures).
    q_c : float
        The carrier wavenumber (:math:`\zeta` units): label :math:`(k, p)` starts at
        :math:`q_c + p`.
    grid : CartesianGrid
        The periodic grid.
    horizon : float
        End of the exact tables (units :math:`\tau`; the run's end time).
    exact_rows : int
        Rows :math:`0 < |k| \le \pi n_\text{exact}` get exact tables (:math:`k` in units
        :math:`\pi/(L_\xi/2)`).
    dead : float
        A label's exact table ends once :math:`\ln A_K < -\text{dead}`.
    dq : float
        Largest change of the lab wavenumber per Magnus step of the tables.
    """

    name = "exact"

    def __init__(
        self,
        base: Any,
        q_c: float,
        grid: Any,
        horizon: float,
        *,
        exact_rows: int = 4,
        dead: float = 150.0,
        dq: float = 0.1,
    ) -> None:
        super().__init__(grid)
        if not (math.isfinite(horizon) and horizon > 0):
            raise ValueError(f"horizon = {horizon!r} is outside the valid range (0, inf)")
        if int(exact_rows) < 0:
            raise ValueError(f"exact_rows = {exact_rows!r} is outside the valid range [0, inf)")
        self.base, self.q_c, self.horizon = base, float(q_c), float(horizon)
        eps = base.eps
        k, p = _labels(grid)
        q0 = self.q_c + p
        n = k.size
        self.k, self.q0 = k, q0
        r0 = np.zeros(n)
        zero = k == 0
        if zero.any():
            r0[zero] = np.real(least_stable_mode(base, np.zeros(int(zero.sum())), q0[zero])[0])
        th = np.zeros(n)
        th_h = np.ones(n)
        off = np.zeros(n, dtype=np.int64)
        nn = np.ones(n, dtype=np.int64)
        lam_parts: list[np.ndarray] = []
        rate_parts: list[np.ndarray] = []
        pos = 0
        kabs = np.abs(k)
        unit = 2 * np.pi / float(np.diff(grid.axes_bounds[0])[0]) if grid.num_axes == 2 else 1.0
        rows = sorted({float(v) for v in kabs[~zero]})
        for kr in rows:
            if kr > unit * exact_rows * (1 + 1e-9):
                continue
            sel = np.flatnonzero(kabs == kr)
            qs = np.sign(k[sel]) * q0[sel]  # start of the mirrored label on the k > 0 row
            uq, inv = np.unique(qs, return_inverse=True)
            h, lam, rate, ends = kelvin_decay_table(base, kr, uq, self.horizon, dq, dead)
            base_off = pos
            for c in range(uq.size):
                m = ends[c]
                lam_parts.append(lam[c, : m + 1])
                rate_parts.append(rate[c, : m + 1])
            col_off = np.concatenate([[0], np.cumsum(ends + 1)[:-1]]) + base_off
            pos = base_off + int(np.sum(ends + 1))
            for j, mode in enumerate(sel):
                c = inv[j]
                off[mode] = col_off[c]
                nn[mode] = ends[c]
                th[mode] = ends[c] * h
                th_h[mode] = h
        tab_lam = np.concatenate(lam_parts) if lam_parts else _F0.copy()
        tab_rate = np.concatenate(rate_parts) if rate_parts else _F0.copy()
        # adiabatic rows: C(q) = int R dq on an asinh grid, per |k|
        qs_scale = 10.0
        qmax = abs(self.q_c) + float(np.max(np.abs(p))) + float(np.max(kabs)) * horizon / eps
        umax = math.asinh(max(qmax, 10.0) * 1.5 / qs_scale)
        du = 0.01
        nu_ = int(math.ceil(2 * umax / du))
        u0 = -0.5 * nu_ * du
        uu = u0 + du * np.arange(nu_ + 1)
        umid = uu[:-1] + 0.5 * du
        row_off = np.zeros(n, dtype=np.int64)
        row_n = np.full(n, nu_, dtype=np.int64)
        c_parts: list[np.ndarray] = []
        r_parts: list[np.ndarray] = []
        pos_ad = 0
        for kr in rows:
            qn = qs_scale * np.sinh(uu)
            qm = qs_scale * np.sinh(umid)
            rn = adiabatic_rate(base, np.full(qn.size, kr), qn)
            rm = adiabatic_rate(base, np.full(qm.size, kr), qm)
            gn = rn * qs_scale * np.cosh(uu)
            gm = rm * qs_scale * np.cosh(umid)
            cc = np.concatenate([[0.0], np.cumsum(du * (gn[:-1] + 4 * gm + gn[1:]) / 6.0)])
            c_parts.append(cc)
            r_parts.append(rn)
            row_off[kabs == kr] = pos_ad
            pos_ad += cc.size
        ad_c = np.concatenate(c_parts) if c_parts else _F0.copy()
        ad_r = np.concatenate(r_parts) if r_parts else _F0.copy()
        fp = np.concatenate([[eps, qs_scale, u0, du], k, q0, r0, th, th_h]).astype(float)
        ip = np.concatenate([[n], off, nn, row_off, row_n]).astype(np.int64)
        self.exact_rows = int(exact_rows)
        self.table_horizon = th.reshape(self.shape)
        self._args = (2, fp, ip, tab_lam, tab_rate, ad_c, ad_r)

    def kernel_args(self) -> tuple:
        return self._args


def run_horizon(t_range: Any) -> float:
    r"""The exact operator's table horizon of a run over ``t_range`` (units :math:`\tau`).

    Parameters
    ----------
    t_range : float or (float, float) or None
        py-pde's time range of the run: its end, or ``(start, end)``.

    Returns
    -------
    float
        The end time; 1 if it is zero, missing or not a number.

    Examples
    --------
    >>> from shearband.tdgl.operators import run_horizon
    >>> run_horizon((0.5, 4)), run_horizon(2.5), run_horizon(None)
    (4.0, 2.5, 1.0)
    """
    try:
        t_end = float(t_range[1] if np.ndim(t_range) else t_range)
    except (TypeError, IndexError, ValueError):
        return 1.0
    return t_end if t_end else 1.0


def kelvin_operator(coefficients: Any, grid: Any, *, horizon: float, symbols: str) -> Any:
    r"""The Lees-Edwards operator of ``coefficients`` on ``grid`` (``None`` for ``"none"``).

    ``"exact"`` needs the record's ``nu0``, ``restitution``, ``q_c`` and ``dissipation``
    (the theory is evaluated again at set-up; the record's ``sigma_c`` and ``D`` are not
    used by it) and ``symbols="spectral"``.

    Parameters
    ----------
    coefficients : TDGLCoefficients
        The coefficient record (its ``kelvin`` chooses the operator).
    grid : pde.CartesianGrid
        The periodic grid in :math:`(\xi, \zeta)`.
    horizon : float
        End of the exact operator's tables, in :math:`\tau`.
    symbols : {"spectral", "finite-difference"}
        Fourier symbols of the derivatives (:func:`~shearband.tdgl.grid.fourier_symbols`).

    Returns
    -------
    KelvinOperator or None
        :class:`QuadraticKelvinOperator`, :class:`ExactKelvinOperator`, or None for
        ``kelvin="none"``.

    Raises
    ------
    ValueError
        For ``"exact"`` with other symbols than ``"spectral"`` or a record without ``nu0``,
        ``restitution`` or ``q_c``.
    """
    c = coefficients
    kind = c.kelvin
    if kind == "none":
        return None
    if kind == "quadratic":
        return QuadraticKelvinOperator(c.sigma_c, c.D, c.eps, grid, symbols)
    if symbols != "spectral":
        raise ValueError(
            "kelvin='exact' is defined on the Fourier labels: it needs symbols='spectral', "
            f"got {symbols!r}"
        )
    missing = [n for n in ("nu0", "restitution", "q_c") if getattr(c, n) is None]
    if missing:
        raise ValueError(
            f"kelvin='exact' evaluates the theory's Kelvin modes and needs {', '.join(missing)}"
            " in the coefficient record (use the record of `shearband coeffs --json`)"
        )
    base = BaseState(float(c.nu0), float(c.restitution), float(c.eps), c.dissipation or "paper")
    opts = dict(c.extra.get("kelvin_options", {}) or {})
    return ExactKelvinOperator(base, float(c.q_c), grid, horizon, **opts)

"""Calibration of TDGL coefficients against a band amplitude history.

The forward model is the 1D amplitude equation (Eqs. red_TDGL3_layer, GL5_red)::

    d Abar / d tau = sigma_c Abar + D d^2 Abar / d zeta^2 + betabar Abar |Abar|^2
                     + eps gammabar Abar |Abar|^4

on the periodic zeta domain [-1, 1) (length 2), pseudo-spectral in zeta (the
second derivative exact on the Fourier grid, the nonlinear terms pointwise) and
integrated in tau with ``scipy.integrate.solve_ivp`` (DOP853, complex state).  It is
written here, small and self-contained, so that the calibration does not depend on
the 2D hybrid solver and can be tested against data it generated itself; the
hybrid (xi-dependent) terms D1, D2 do not act on xi-independent data.

The data are the relative density modes ``c_m(tau)`` of the DEM (see
:mod:`~shearband.compare.amplitude`), which fix ``s c_nu Abar / nu_0``; the fitted
``betabar``/``gammabar`` therefore refer to the eigenvector normalisation
``c_nu`` and amplitude scale ``s`` passed in (``scale = s c_nu / nu_0``).  The fit is a
nonlinear least-squares problem (``scipy.optimize.least_squares``) over the
coefficients named in ``fit`` (the others fixed), optionally also over the initial
envelope; the uncertainties are the square roots of the diagonal of
``s^2 (J^T J)^-1`` (``s^2`` the residual variance), i.e. they assume independent
equal-variance residuals and a locally linear model.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

from .amplitude import envelope_to_modes, modes_to_envelope

COEFFICIENT_NAMES: tuple[str, ...] = ("sigma_c", "D", "beta_bar", "gamma_bar")


def integrate_amplitude(
    abar0: np.ndarray,
    taus: Sequence[float],
    *,
    sigma_c: float,
    D: float,
    beta_bar: float,
    gamma_bar: float | None = None,
    eps: float = 0.0,
    rtol: float = 1e-9,
    atol: float = 1e-12,
) -> np.ndarray:
    """Integrate the 1D amplitude equation from ``taus[0]``.

    Parameters
    ----------
    abar0 : complex array (n,)
        ``Abar`` at ``taus[0]`` on the grid ``zeta_k = -1 + 2 k / n``.
    taus : sequence of float
        Increasing output times (the first is the initial time).
    sigma_c, D, beta_bar : float
        Coefficients (paper's scaled units).
    gamma_bar : float, optional
        Quintic coefficient; the quintic term is ``eps gamma_bar Abar |Abar|^4``.
    eps : float
        Shear rate multiplying the quintic term (Eq. GL5_red).
    rtol, atol : float
        ``solve_ivp`` tolerances.

    Returns
    -------
    complex ndarray (len(taus), n)
        Rows are NaN after a blow-up (the solver stopping early).
    """
    a0 = np.asarray(abar0, dtype=complex)
    n = a0.size
    t_out = np.asarray(taus, dtype=float)
    k = np.pi * np.fft.fftfreq(n, 1.0 / n)
    lin = sigma_c - D * k**2
    g5 = 0.0 if gamma_bar is None else eps * gamma_bar

    def rhs(_t, a):
        a2 = (a * np.conj(a)).real
        out = np.fft.ifft(lin * np.fft.fft(a)) + beta_bar * a * a2
        if g5:
            out = out + g5 * a * a2 * a2
        return out

    def blowup(_t, a):
        return 1e6 - np.max(np.abs(a))

    blowup.terminal = True  # type: ignore[attr-defined]  # solve_ivp's event protocol
    out = np.full((t_out.size, n), np.nan, dtype=np.complex128)
    out[0] = a0
    if t_out.size == 1:
        return out
    sol = solve_ivp(
        rhs,
        (t_out[0], t_out[-1]),
        a0,
        method="DOP853",
        t_eval=t_out,
        rtol=rtol,
        atol=atol,
        events=blowup,
    )
    m = sol.y.shape[1]
    out[:m] = sol.y.T
    return out


@dataclass
class Calibration:
    """Fitted TDGL coefficients with uncertainties.

    Attributes
    ----------
    values : dict
        All coefficients (fitted and fixed).
    stderr : dict
        Standard errors of the fitted ones (0 for fixed).
    fitted : tuple of str
    covariance : ndarray
        Covariance of the fitted coefficients (in the order of ``fitted``).
    rms : float
        RMS residual of the density modes.
    success : bool
    initial_envelope : complex ndarray
        Envelope at the first time (fitted if ``fit_initial``).
    """

    values: dict[str, float | None]
    stderr: dict[str, float]
    fitted: tuple[str, ...]
    covariance: np.ndarray
    rms: float
    success: bool
    initial_envelope: np.ndarray = field(repr=False)
    message: str = ""

    def to_dict(self) -> dict:
        """JSON-safe summary."""
        return {
            "values": dict(self.values),
            "stderr": dict(self.stderr),
            "fitted": list(self.fitted),
            "covariance": self.covariance.tolist(),
            "rms": self.rms,
            "success": self.success,
            "message": self.message,
        }


def model_modes(
    abar0: np.ndarray,
    taus: Sequence[float],
    coeffs: Mapping[str, float | None],
    *,
    carrier_mode: int,
    scale: complex,
    modes: int,
    eps: float = 0.0,
    rtol: float = 1e-9,
) -> np.ndarray:
    """Density modes ``c_m(tau)`` (m = 0..modes) predicted by the amplitude equation."""
    traj = integrate_amplitude(
        abar0,
        taus,
        sigma_c=float(coeffs["sigma_c"]),  # type: ignore[arg-type]
        D=float(coeffs["D"]),  # type: ignore[arg-type]
        beta_bar=float(coeffs["beta_bar"]),  # type: ignore[arg-type]
        gamma_bar=coeffs.get("gamma_bar"),
        eps=eps,
        rtol=rtol,
        atol=1e-3 * rtol,
    )
    return envelope_to_modes(traj, carrier_mode=carrier_mode, scale=scale, modes=modes)


def calibrate_amplitude(
    taus: Sequence[float],
    data_modes: np.ndarray,
    *,
    carrier_mode: int,
    scale: complex,
    fit: Sequence[str] = ("sigma_c", "D", "beta_bar"),
    fixed: Mapping[str, float | None] | None = None,
    initial: Mapping[str, float] | None = None,
    eps: float = 0.0,
    n_grid: int = 32,
    fit_initial: bool = False,
    rtol: float = 1e-8,
    d_max: float = 2.0,
    max_nfev: int = 100,
) -> Calibration:
    """Fit the amplitude equation's coefficients to density-mode histories.

    Parameters
    ----------
    taus : sequence of float
        Times of the data (increasing); the first row gives the initial envelope.
    data_modes : complex array (len(taus), M + 1)
        Relative density modes ``c_m``, m = 0..M (``density_modes``).
    carrier_mode : int
        Mode number ``m_b`` of the band carrier (``q = pi m_b``).
    scale : complex
        ``s c_nu / nu_0`` (amplitude scale times eigenvector density entry over nu_0).
    fit : sequence of str
        Coefficients to fit, among sigma_c, D, beta_bar, gamma_bar.
    fixed : mapping
        Values of the coefficients not fitted (gamma_bar None: cubic).
    initial : mapping
        Start values of the fitted coefficients (default: fixed ones or 0 / 1).
    eps : float
        Multiplies the quintic term.
    n_grid : int
        Fourier grid of the model (>= 2 (M + m_b) + 2).
    fit_initial : bool
        Also fit the initial envelope modes that the data fix (else they are taken
        from the first data row).
    rtol : float
        Relative tolerance of the forward integrations.
    d_max : float
        Upper bound of a fitted ``D`` (keeps the explicit integration non-stiff; the
        diffusive rate ``D (pi M)^2`` of the highest data mode is then at most
        ``2 (pi M)^2``).
    max_nfev : int
        Cap on residual evaluations (each one integration); a fit that hits it has
        ``success = False``.

    Returns
    -------
    Calibration
    """
    fit = tuple(fit)
    for name in fit:
        if name not in COEFFICIENT_NAMES:
            raise ValueError(f"fit contains {name!r}; valid: {COEFFICIENT_NAMES}")
    t_data = np.asarray(taus, dtype=float)
    data = np.asarray(data_modes, dtype=complex)
    if data.ndim != 2 or data.shape[0] != t_data.size:
        raise ValueError(f"data_modes has shape {data.shape}, expected ({t_data.size}, M + 1)")
    if t_data.size < len(fit) + 1:
        raise ValueError(f"{t_data.size} times cannot fix {len(fit)} coefficients")
    modes = data.shape[1] - 1
    if n_grid < 2 * (modes + carrier_mode) + 2:
        raise ValueError(
            f"n_grid = {n_grid} is too small for {modes} modes: the valid range "
            f"is >= {2 * (modes + carrier_mode) + 2}"
        )
    base = {"sigma_c": 0.0, "D": 0.0, "beta_bar": 0.0, "gamma_bar": None}
    base.update(fixed or {})
    start = {n: (1.0 if n == "D" else (base[n] if base[n] is not None else 0.0)) for n in fit}
    start.update({k: v for k, v in (initial or {}).items() if k in fit})
    a0 = modes_to_envelope(data[0], carrier_mode=carrier_mode, scale=scale, n=n_grid)
    alpha0 = np.fft.fft(a0) / n_grid
    jj = np.fft.fftfreq(n_grid, 1.0 / n_grid).astype(int)
    known = (jj >= 1 - carrier_mode) & (jj <= modes - carrier_mode)
    free_init = np.flatnonzero(known) if fit_initial else np.array([], int)
    lo = [0.0 if n == "D" else -np.inf for n in fit] + [-np.inf] * (2 * free_init.size)
    # an upper bound on D keeps the explicit forward integration non-stiff
    hi = [d_max if n == "D" else np.inf for n in fit] + [np.inf] * (2 * free_init.size)
    x0 = [start[n] for n in fit] + list(alpha0[free_init].real) + list(alpha0[free_init].imag)
    n_fit = len(fit)

    def unpack(x):
        c = dict(base)
        c.update({n: float(v) for n, v in zip(fit, x[:n_fit], strict=True)})
        if free_init.size:
            al = alpha0.copy()
            k = free_init.size
            al[free_init] = x[n_fit : n_fit + k] + 1j * x[n_fit + k :]
            env = np.fft.ifft(al) * n_grid
        else:
            env = a0
        return c, env

    rows = slice(0, None) if fit_initial else slice(1, None)

    def residuals(x):
        c, env = unpack(x)
        pred = model_modes(
            env, t_data, c, carrier_mode=carrier_mode, scale=scale, modes=modes, eps=eps, rtol=rtol
        )
        d = (pred[rows, 1:] - data[rows, 1:]).ravel()
        r = np.concatenate([d.real, d.imag])
        return np.where(np.isfinite(r), r, 1e3)

    sol = least_squares(
        residuals,
        np.array(x0, float),
        bounds=(np.array(lo), np.array(hi)),
        x_scale="jac",
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
        max_nfev=max_nfev,
    )
    c, env = unpack(sol.x)
    dof = max(sol.fun.size - sol.x.size, 1)
    s2 = float(sol.fun @ sol.fun) / dof
    cov = np.linalg.pinv(sol.jac.T @ sol.jac) * s2
    err = np.sqrt(np.clip(np.diag(cov), 0, None))
    stderr = {n: 0.0 for n in COEFFICIENT_NAMES}
    stderr.update({n: float(e) for n, e in zip(fit, err[:n_fit], strict=True)})
    return Calibration(
        values=c,
        stderr=stderr,
        fitted=fit,
        covariance=cov[:n_fit, :n_fit],
        rms=float(np.sqrt(np.mean(sol.fun**2))),
        success=bool(sol.success),
        initial_envelope=env,
        message=str(sol.message),
    )

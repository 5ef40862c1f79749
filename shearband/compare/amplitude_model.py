r"""The forward model of the calibration: the 1D amplitude equation on the periodic zeta axis.

Eqs. (red_TDGL3_layer) and (GL5_red) of the paper, for an xi-independent envelope::

    d Abar / d tau = sigma_c Abar + D d^2 Abar / d zeta^2 + betabar Abar |Abar|^2
                     + eps gammabar Abar |Abar|^4

on :math:`\zeta \in [-1, 1)` (period 2), pseudo-spectral in zeta (the second derivative
exact on the Fourier grid, the nonlinear terms pointwise).  Two integrators, written here, small and
self-contained, so that the calibration does not depend on the 2D hybrid solver and can be tested
against data it generated itself (the hybrid terms ``D1``, ``D2`` do not act on xi-independent
data):

* :func:`integrate_amplitude`: adaptive ``scipy.integrate.solve_ivp`` (DOP853), one coefficient
  set: the reference;
* :class:`AmplitudeModel`: fixed-step ETDRK4 (Cox & Matthews 2002, with the contour-integral
  coefficients of Kassam & Trefethen 2005) for a whole batch of coefficient sets at once, the
  linear part :math:`\sigma_c - D k^2` exact.  A fixed step makes every evaluation the same
  arithmetic on every machine (no adaptive step sequence), and the batch lets the fit evaluate
  a Jacobian or a profile in one call.  It agrees with the reference to ~1e-9 (tested).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from .amplitude import envelope_to_modes

__all__ = ["AmplitudeModel", "integrate_amplitude", "model_modes"]

#: ``max |Abar|`` above which a run counts as blown up (its later rows are NaN).
BLOWUP = 1e6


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
    r"""Integrate the 1D amplitude equation from ``taus[0]`` (adaptive reference integrator).

    Parameters
    ----------
    abar0 : complex array (n,)
        ``Abar`` at ``taus[0]`` on the grid :math:`\zeta_k = -1 + 2 k / n`.
    taus : sequence of float
        Increasing output times (the first is the initial time).
    sigma_c, D, beta_bar : float
        Coefficients (paper's scaled units).
    gamma_bar : float, optional
        Quintic coefficient; the quintic term is :math:`\epsilon \bar{\gamma} \bar{A}
        \lvert \bar{A}\rvert ^4`.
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
        return BLOWUP - np.max(np.abs(a))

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


class AmplitudeModel:
    r"""Batched fixed-step ETDRK4 integrator of the 1D amplitude equation (module docstring).

    Parameters
    ----------
    taus : sequence of float
        Increasing output times (the first is the initial time), in tau.
    n : int
        Points of the periodic zeta grid :math:`\zeta_k = -1 + 2 k / n`.
    h_max : float
        Largest time step; each interval between output times is cut into equal steps no
        longer than this.  At 0.1 the error is ~1e-7 relative for the decaying bands of the
        scenes and ~1e-4 for fast-growing, strongly nonlinear ones (tested against
        :func:`integrate_amplitude`).
    """

    #: Points on the unit circle of the contour integrals of the ETDRK4 coefficients.
    CONTOUR = 32

    def __init__(self, taus: Sequence[float], n: int, *, h_max: float = 0.1) -> None:
        self.taus = np.asarray(taus, dtype=float)
        if self.taus.ndim != 1 or self.taus.size < 1 or np.any(np.diff(self.taus) <= 0):
            raise ValueError("taus must be a non-empty increasing sequence")
        if h_max <= 0:
            raise ValueError(f"h_max = {h_max} must be > 0")
        self.n = int(n)
        self.k2 = (np.pi * np.fft.fftfreq(self.n, 1.0 / self.n)) ** 2
        dt = np.diff(self.taus)
        self.steps = np.maximum(1, np.ceil(dt / h_max - 1e-9)).astype(int)
        self.h = dt / self.steps
        j = np.arange(1, self.CONTOUR + 1)
        self._roots = np.exp(1j * np.pi * (j - 0.5) / self.CONTOUR)
        k = np.arange(self.n)
        self._dft = np.exp(-2j * np.pi * np.outer(k, k) / self.n)  # np.fft.fft as a matrix
        self._idft = self._dft.conj() / self.n

    def _coefficients(self, lin: np.ndarray, h: float) -> tuple[np.ndarray, ...]:
        """``E, E2, Q, f1, f2, f3`` of ETDRK4 for the diagonal linear part ``lin`` (B, n)."""
        lr = h * lin[..., None] + self._roots
        elr = np.exp(lr)
        q = h * np.mean((np.exp(lr / 2) - 1) / lr, axis=-1).real
        f1 = h * np.mean((-4 - lr + elr * (4 - 3 * lr + lr**2)) / lr**3, axis=-1).real
        f2 = h * np.mean((2 + lr + elr * (lr - 2)) / lr**3, axis=-1).real
        f3 = h * np.mean((-4 - 3 * lr - lr**2 + elr * (4 - lr)) / lr**3, axis=-1).real
        return np.exp(h * lin), np.exp(h * lin / 2), q, f1, f2, f3

    def run(
        self,
        abar0: np.ndarray,
        sigma_c: np.ndarray | float,
        D: np.ndarray | float,
        beta_bar: np.ndarray | float,
        quintic: np.ndarray | float = 0.0,
    ) -> np.ndarray:
        r"""``Abar`` at the output times for every coefficient set of the batch.

        Parameters
        ----------
        abar0 : complex array (n,) or (B, n)
            Initial envelope on the grid.
        sigma_c, D, beta_bar : float or array (B,)
            Coefficients of each batch member.
        quintic : float or array (B,)
            ``eps gamma_bar`` (0 for the cubic equation).

        Returns
        -------
        complex ndarray (B, len(taus), n)
            Rows of a member that blew up (:math:`\max \lvert \bar{A}\rvert` above 1e6 or not
            finite) are NaN from the first output time after it.
        """
        a0 = np.atleast_2d(np.asarray(abar0, dtype=complex))
        coeffs = [
            np.atleast_1d(np.asarray(c, dtype=float)) for c in (sigma_c, D, beta_bar, quintic)
        ]
        b = max([a0.shape[0]] + [c.size for c in coeffs])
        s, d, beta, g5 = (np.broadcast_to(c, (b,))[:, None] for c in coeffs)
        a0 = np.broadcast_to(a0, (b, self.n))
        # the ETDRK4 coefficients depend on (sigma_c, D) only: computed once per distinct pair
        pairs, inverse = np.unique(np.hstack([s, d]), axis=0, return_inverse=True)
        inverse = np.asarray(inverse).ravel()
        lin = pairs[:, :1] - pairs[:, 1:] * self.k2[None, :]
        out = np.full((b, self.taus.size, self.n), np.nan, dtype=complex)
        out[:, 0] = a0
        alive = np.all(np.isfinite(a0), axis=1)
        # the transforms as matrix products: at these sizes (n ~ 16) cheaper than np.fft
        fwd, inv = self._dft.T, self._idft.T
        u = a0 @ fwd

        def nonlinear(v: np.ndarray) -> np.ndarray:
            a = v @ inv
            a2 = (a * a.conj()).real
            return (a * a2 * (beta + g5 * a2)) @ fwd

        cache: dict[float, tuple[np.ndarray, ...]] = {}
        for i, (h, m) in enumerate(zip(self.h, self.steps, strict=True)):
            key = round(float(h), 14)
            if key not in cache:
                cache[key] = tuple(c[inverse] for c in self._coefficients(lin, float(h)))
            e, e2, q, f1, f2, f3 = cache[key]
            with np.errstate(all="ignore"):
                for _ in range(m):
                    nu = nonlinear(u)
                    a = e2 * u + q * nu
                    na = nonlinear(a)
                    bb = e2 * u + q * na
                    nb = nonlinear(bb)
                    c = e2 * a + q * (2 * nb - nu)
                    nc = nonlinear(c)
                    u = e * u + f1 * nu + 2 * f2 * (na + nb) + f3 * nc
                phys = u @ inv
                bad = ~np.all(np.isfinite(phys), axis=1) | (np.abs(phys).max(axis=1) > BLOWUP)
            alive &= ~bad
            u[~alive] = 0.0  # a dead member stays NaN in the output and costs no overflow
            out[alive, i + 1] = phys[alive]
        return out


def model_modes(
    abar0: np.ndarray,
    taus: Sequence[float],
    coeffs: Mapping[str, float | None],
    *,
    carrier_mode: int,
    scale: complex,
    modes: int,
    eps: float = 0.0,
    h_max: float = 0.1,
) -> np.ndarray:
    """Density modes :math:`c_m(\\tau)` (m = 0..modes) predicted by the amplitude equation.

    Integrated with :class:`AmplitudeModel`.

    Parameters
    ----------
    abar0 : numpy.ndarray
        The initial envelope on the grid :math:`\\zeta_k = -1 + 2k/n` (complex, shape
        ``(n,)``).
    taus : sequence of float
        Output times, in :math:`\\tau = \\epsilon^2 t`; the first is the start.
    coeffs : mapping of str to float or None
        ``sigma_c`` (per :math:`\\tau`), ``D``, ``beta_bar`` and optionally ``gamma_bar``
        (None: the quintic term is dropped).
    carrier_mode : int
        The carrier's mode :math:`m_b`.
    scale : complex
        :math:`s c_\\nu / \\nu_0` (:func:`~shearband.compare.amplitude.density_scale`).
    modes : int
        Highest density mode returned.
    eps : float
        Shear rate :math:`\\epsilon` multiplying ``gamma_bar`` (Eq. GL5_red).
    h_max : float
        Largest ETDRK4 step, in :math:`\\tau`.

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(len(taus), modes + 1)`` (dimensionless).
    """
    a0 = np.asarray(abar0, dtype=complex)
    gamma = coeffs.get("gamma_bar")
    traj = AmplitudeModel(taus, a0.size, h_max=h_max).run(
        a0,
        float(coeffs["sigma_c"]),  # type: ignore[arg-type]
        float(coeffs["D"]),  # type: ignore[arg-type]
        float(coeffs["beta_bar"]),  # type: ignore[arg-type]
        0.0 if gamma is None else eps * float(gamma),
    )[0]
    return envelope_to_modes(traj, carrier_mode=carrier_mode, scale=scale, modes=modes)

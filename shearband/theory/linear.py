r"""Exact linearisation of Eqs. (hy1)-(hy4) about the uniform shear state.

A perturbation :math:`(\delta\nu, \delta u, \delta w, \delta\theta) \exp(i k_x x + i k_y y)`
of the base state :math:`(\nu_0, \varepsilon y, 0, \theta_0)` obeys, in the frame that
streams with the base flow (:math:`d/dt = \partial_t + \varepsilon y \partial_x`),
:math:`d a/dt = M(k_x, k_y) a` with the 4x4 matrix of :func:`linear_matrix` (paper units,
time :math:`2d/U`).  The streaming makes the wavevector of a non-layering mode time
dependent, :math:`k_y(t) = k_{y0} - \varepsilon k_x t` (Kelvin modes,
:func:`kelvin_evolution`); layering modes (:math:`k_x = 0`) have a constant matrix and an
exponential spectrum (:func:`layering_spectrum`).

Scaled quantities follow the paper: :math:`q = k/\varepsilon` (wavenumber in
:math:`\zeta = \varepsilon y`), :math:`\sigma = s/\varepsilon^2` (growth rate in
:math:`\tau = \varepsilon^2 t`).  In a box of side :math:`L = 2/\varepsilon` the periodic
layering wavenumbers are :math:`q = \pi n` (:math:`\zeta \in [-1, 1)`).

Eigenvector convention (:class:`CriticalMode`): the paper's form
:math:`\phi_{q_c} = (\nu_{q_c}, i u_{q_c}, i w_{q_c}, \theta_{q_c})` in the *raw* fields
(:math:`\nu`; :math:`u` and :math:`w` in :math:`U/2`, :math:`\theta` in :math:`U^2/4`),
normalised to :math:`\nu_{q_c} = 1`.  For a real critical eigenvalue the reflection symmetry
:math:`y \to -y, u \to -u, w \to -w` makes :math:`\nu_{q_c}, u_{q_c}, w_{q_c}, \theta_{q_c}`
real.  The adjoint :math:`\psi` satisfies :math:`\psi^H M = s \psi^H` and
:math:`\psi^H \phi = 1`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from ..params import check_range
from .base_state import BaseState
from .closures import nu2g, nu2g_derivative

logger = logging.getLogger(__name__)

FIELDS: tuple[str, ...] = ("nu", "u", "w", "theta")


def linear_matrix(base: BaseState, kx: float, ky: float) -> np.ndarray:
    r"""The 4x4 matrix of the linearised Eqs. (hy1)-(hy4) at wavevector :math:`(k_x, k_y)`.

    Parameters
    ----------
    base : BaseState
        Uniform shear state.
    kx, ky : float
        Wavevector in :math:`1/d` (unscaled); :math:`k_x = 0` gives the layering modes.

    Returns
    -------
    numpy.ndarray
        Complex ``(4, 4)`` matrix :math:`M` with
        :math:`d(\delta\nu, \delta u, \delta w, \delta\theta)/dt = M a` in the streaming
        frame (time :math:`2d/U`).

    Notes
    -----
    With :math:`D = i(k_x \delta u + k_y \delta w)`,
    :math:`\delta e_{xx} = -\delta e_{yy} = i(k_x \delta u - k_y \delta w)/2`,
    :math:`\delta e_{xy} = i(k_y \delta u + k_x \delta w)/2` and
    :math:`s_0 = \theta_0^{1/2}`:

    .. math::

        \delta P_{ii} &= p' \theta_0 \delta\nu + p \delta\theta - \xi s_0 D
            - \eta s_0 \delta e_{ii}, \\
        \delta P_{xy} &= -\left(\eta' s_0 \delta\nu + \frac{\eta \delta\theta}{2 s_0}\right)
            \frac{\varepsilon}{2} - \eta s_0 \delta e_{xy}, \\
        \nu_0 (\delta u' + \varepsilon \delta w) &= -i(k_x \delta P_{xx} + k_y \delta P_{xy}),
        \qquad \nu_0 \delta w' = -i(k_x \delta P_{xy} + k_y \delta P_{yy}), \\
        \frac{\nu_0}{2} \delta\theta' &= -\varepsilon \delta P_{xy} - p \theta_0 D
            + \eta s_0 \frac{\varepsilon}{2} i (k_y \delta u + k_x \delta w)
            - k^2 (\kappa s_0 \delta\theta + \lambda s_0^3 \delta\nu) - \delta\chi, \\
        \delta\chi &= (C \nu^2 g)' s_0^3 \delta\nu + \tfrac{3}{2} C \nu^2 g s_0 \delta\theta
            - C' \nu^2 g \theta_0 D

    (:math:`C` a constant for Table I, :math:`C(\nu)` for measured closures).
    """
    c = base.closures
    nu0, eps, th = base.nu0, base.eps, base.theta0
    s0 = math.sqrt(th)
    p, dp = c.pressure(nu0), c.pressure_derivative(nu0)
    xi = c.bulk_viscosity(nu0)
    eta, deta = c.shear_viscosity(nu0), c.shear_viscosity_derivative(nu0)
    kap = c.heat_conductivity(nu0)
    lam = c.density_heat_coefficient(nu0)
    n2g, dn2g = nu2g(nu0), nu2g_derivative(nu0)
    C, Cd = c.cooling_coefficient(nu0), c.chi_div_coefficient
    dC = c.cooling_coefficient_derivative(nu0)  # 0 for Table I (then dchi is bit-identical)
    k2 = kx * kx + ky * ky
    i = 1j
    # rows: linear forms in a = (dnu, du, dw, dth)
    Dv = np.array([0, i * kx, i * ky, 0], dtype=complex)  # div v
    exx = np.array([0, i * kx / 2, -i * ky / 2, 0], dtype=complex)
    exy = np.array([0, i * ky / 2, i * kx / 2, 0], dtype=complex)
    Pbase = np.array([dp * th, 0, 0, p], dtype=complex)
    Pxx = Pbase - xi * s0 * Dv - eta * s0 * exx
    Pyy = Pbase - xi * s0 * Dv + eta * s0 * exx
    Pxy = -np.array([deta * s0, 0, 0, eta / (2 * s0)], dtype=complex) * eps / 2 - eta * s0 * exy
    M = np.zeros((4, 4), dtype=complex)
    M[0] = -nu0 * Dv
    M[1] = (-i * (kx * Pxx + ky * Pxy)) / nu0
    M[1, 2] -= eps
    M[2] = (-i * (kx * Pxy + ky * Pyy)) / nu0
    heat = (
        -eps * Pxy
        - p * th * Dv
        + eta * s0 * eps * exy
        - k2 * np.array([lam * s0**3, 0, 0, kap * s0], dtype=complex)
        - np.array([(dC * n2g + C * dn2g) * s0**3, 0, 0, 1.5 * C * n2g * s0], dtype=complex)
        + Cd * n2g * th * Dv
    )
    M[3] = heat * 2.0 / nu0
    return M


def layering_matrix(base: BaseState, q: float) -> np.ndarray:
    r"""Layering matrix (:math:`k_x = 0`) at scaled wavenumber :math:`q = k/\varepsilon`.

    In :math:`\tau` units.

    Parameters
    ----------
    base : BaseState
        Uniform shear state.
    q : float
        Scaled wavenumber :math:`q = k/\varepsilon` (in :math:`\zeta` units).

    Returns
    -------
    numpy.ndarray
        :math:`M(0, \varepsilon q) / \varepsilon^2`, shape ``(4, 4)`` (its eigenvalues are
        the paper's :math:`\sigma`, per unit :math:`\tau`).
    """
    return linear_matrix(base, 0.0, base.eps * q) / base.eps**2


def layering_spectrum(base: BaseState, q) -> np.ndarray:
    r"""Eigenvalues :math:`\sigma(q)` (scaled by :math:`\varepsilon^2`) of the layering modes.

    Parameters
    ----------
    base : BaseState
    q : float or array
        Scaled wavenumbers (:math:`\zeta` units); the box allows :math:`q = \pi n`.

    Returns
    -------
    numpy.ndarray
        Shape ``q.shape + (4,)``, sorted by decreasing real part.
    """
    qa = np.atleast_1d(np.asarray(q, dtype=float))
    out = np.empty(qa.shape + (4,), dtype=complex)
    for idx, qq in np.ndenumerate(qa):
        ev = np.linalg.eigvals(layering_matrix(base, qq))
        out[idx] = ev[np.argsort(-ev.real, kind="stable")]
    return out.reshape(np.shape(q) + (4,))


def leading_growth_rate(base: BaseState, q: float) -> float:
    r""":math:`\max \operatorname{Re} \sigma(q)` over the four layering branches.

    Parameters
    ----------
    base, q
        As in :func:`layering_matrix`.

    Returns
    -------
    float
        The rate per unit :math:`\tau`.
    """
    return float(layering_spectrum(base, q)[..., 0].real)


def check_q_grid(q_grid: np.ndarray, rates: np.ndarray) -> int:
    r"""Index of the maximum of ``rates`` on ``q_grid``; error if it sits on an end.

    Parameters
    ----------
    q_grid : numpy.ndarray
        Increasing positive scaled wavenumbers :math:`q` (at least 3).
    rates : numpy.ndarray
        Growth rates on the grid (per unit :math:`\tau`).

    Returns
    -------
    int
        Index of the maximum.

    Raises
    ------
    ValueError
        If ``q_grid`` is not an increasing positive 1D array of at least 3 wavenumbers, or the
        maximum lies at the first or last grid point (the grid misses it).
    """
    q_grid = np.asarray(q_grid, dtype=float)
    if q_grid.ndim != 1 or q_grid.size < 3 or np.any(np.diff(q_grid) <= 0):
        raise ValueError(
            f"q_grid must be an increasing 1D array of >= 3 wavenumbers, got shape {q_grid.shape}"
        )
    if q_grid[0] <= 0:
        raise ValueError(f"q_grid[0] = {q_grid[0]!r} is outside the valid range (0, inf)")
    j = int(np.argmax(rates))
    if j == 0 or j == q_grid.size - 1:
        raise ValueError(
            f"q_grid [{q_grid[0]:g}, {q_grid[-1]:g}] misses the maximum of the layering "
            f"growth rate: it lies at the grid end q = {q_grid[j]:g}; widen the grid"
        )
    return j


def continuous_maximum(base: BaseState, q_grid: np.ndarray | None = None) -> tuple[float, float]:
    r"""The wavenumber :math:`q_c` maximising :math:`\operatorname{Re} \sigma(q)`.

    Over continuous :math:`q`; also gives :math:`\sigma_c = \sigma(q_c)`.

    Parameters
    ----------
    base : BaseState
    q_grid : array, optional
        Scan grid (default: 400 log-spaced points from :math:`\pi/8` to
        :math:`\pi/\varepsilon`, i.e. wavelengths from 16 box lengths down to :math:`2 d`); the
        maximum must lie inside.

    Returns
    -------
    (q_c, sigma_c) : tuple of float
        ``sigma_c`` is the real part of the leading eigenvalue.
    """
    if q_grid is None:
        q_grid = np.geomspace(math.pi / 8, math.pi / base.eps, 400)
    rates = np.array([leading_growth_rate(base, q) for q in q_grid])
    j = check_q_grid(q_grid, rates)
    res = minimize_scalar(
        lambda lq: -leading_growth_rate(base, math.exp(lq)),
        bracket=(math.log(q_grid[j - 1]), math.log(q_grid[j]), math.log(q_grid[j + 1])),
        tol=1e-12,
    )
    qc = math.exp(res.x)
    return qc, leading_growth_rate(base, qc)


def discrete_maximum(base: BaseState, n_max: int | None = None) -> tuple[float, float, int]:
    r""":math:`q_c = \pi n` maximising :math:`\operatorname{Re} \sigma` over the box's wavenumbers.

    The mode number :math:`n` ranges over :math:`1, \dots, n_\text{max}`.

    Parameters
    ----------
    base : BaseState
        Uniform shear state.
    n_max : int, optional
        Highest mode number (default :math:`L/4`: wavelengths down to :math:`4 d`).

    Returns
    -------
    q_c : float
        Scaled wavenumber :math:`\pi n` of the maximum.
    sigma_c : float
        Its :math:`\operatorname{Re} \sigma`, per unit :math:`\tau`.
    n : int
        Its mode number.

    Examples
    --------
    The linear stability of the paper's dilute setup (:math:`\nu_0 = 0.18`, :math:`L = 189\,d`):
    the box mode :math:`n = 1` is the least stable and it decays, with either dissipation:

    >>> from shearband.params import ContactLaw
    >>> from shearband.theory import BaseState, discrete_maximum
    >>> e = ContactLaw().restitution
    >>> for dissipation in ("paper", "enskog"):
    ...     q_c, sigma_c, n = discrete_maximum(BaseState(0.18, e, 2 / 189, dissipation))
    ...     print(dissipation, n, f"{sigma_c:.3f}")
    paper 1 -0.150
    enskog 1 -0.086
    """
    L = base.box_length
    if n_max is None:
        n_max = max(2, int(L / 4))
    n = np.arange(1, n_max + 1)
    rates = np.array([leading_growth_rate(base, math.pi * k) for k in n])
    j = int(np.argmax(rates))
    return float(math.pi * n[j]), float(rates[j]), int(n[j])


@dataclass(frozen=True)
class CriticalMode:
    r"""Leading layering eigenmode at :math:`q` (scaled units).

    Attributes
    ----------
    q : float
        Scaled wavenumber (:math:`\zeta` units).
    sigma : complex
        Eigenvalue scaled by :math:`\varepsilon^2` (per unit :math:`\tau`).
    phi : numpy.ndarray
        Right eigenvector of the raw fields :math:`(\delta\nu, \delta u, \delta w, \delta\theta)`,
        :math:`\delta\nu = 1`.
    psi : numpy.ndarray
        Adjoint (left) eigenvector with :math:`\psi^H \phi = 1`.
    """

    q: float
    sigma: complex
    phi: np.ndarray
    psi: np.ndarray

    @property
    def paper_components(self) -> dict[str, complex]:
        r""":math:`(\nu_{qc}, u_{qc}, w_{qc}, \theta_{qc})` with :math:`\phi = (\nu_{qc}, i u_{qc},
        i w_{qc}, \theta_{qc})`.
        """
        return {
            "nu": complex(self.phi[0]),
            "u": complex(self.phi[1] / 1j),
            "w": complex(self.phi[2] / 1j),
            "theta": complex(self.phi[3]),
        }


def critical_mode(base: BaseState, q: float) -> CriticalMode:
    r"""Leading eigenpair of the layering matrix at ``q`` with the documented normalisation.

    Parameters
    ----------
    base : BaseState
        Uniform shear state.
    q : float
        Scaled wavenumber (as in :func:`layering_matrix`).

    Returns
    -------
    CriticalMode
        Eigenvalue per unit :math:`\tau`, eigenvector with :math:`\delta\nu = 1` and
        adjoint with :math:`\psi^H \phi = 1`.
    """
    M = layering_matrix(base, q)
    ev, vr = np.linalg.eig(M)
    j = int(np.argmax(ev.real))
    # among a complex pair pick the one with non-negative imaginary part
    close = np.flatnonzero(np.abs(ev.real - ev[j].real) < 1e-12 * max(1.0, abs(ev[j])))
    if close.size > 1:
        j = int(close[np.argmax(ev[close].imag)])
    s = ev[j]
    phi = vr[:, j] / vr[0, j]
    evl, vl = np.linalg.eig(M.conj().T)
    jl = int(np.argmin(np.abs(evl - np.conj(s))))
    psi = vl[:, jl]
    psi = psi / np.conj(np.vdot(psi, phi))  # psi^H phi = 1
    return CriticalMode(q=float(q), sigma=complex(s), phi=phi, psi=psi)


def matrix_coefficients(base: BaseState) -> dict[str, np.ndarray]:
    r"""Exact polynomial form of the linear matrix.

    .. math::

        M = A_0 + k_x A_x + k_y A_y + k_x^2 A_{xx} + k_x k_y A_{xy} + k_y^2 A_{yy}

    :func:`linear_matrix` is a polynomial of degree 2 in :math:`(k_x, k_y)`; the six
    coefficient matrices follow exactly from its values at six points.
    """
    f = lambda a, b: linear_matrix(base, a, b)  # noqa: E731
    a0 = f(0.0, 0.0)
    ax = 0.5 * (f(1.0, 0.0) - f(-1.0, 0.0))
    axx = 0.5 * (f(1.0, 0.0) + f(-1.0, 0.0)) - a0
    ay = 0.5 * (f(0.0, 1.0) - f(0.0, -1.0))
    ayy = 0.5 * (f(0.0, 1.0) + f(0.0, -1.0)) - a0
    axy = f(1.0, 1.0) - a0 - ax - ay - axx - ayy
    return {"A0": a0, "Ax": ax, "Ay": ay, "Axx": axx, "Axy": axy, "Ayy": ayy}


def batched_matrix(coef: dict[str, np.ndarray], kx, ky) -> np.ndarray:
    """:math:`M(k_x, k_y)` for arrays of wavevectors, shape ``kx.shape + (4, 4)``.

    Parameters
    ----------
    coef : dict of numpy.ndarray
        The matrix coefficients (``"A0"``, ``"Ax"``, ``"Ay"``, ``"Axx"``, ``"Axy"``, ``"Ayy"``) of
        :func:`matrix_coefficients`.
    kx, ky : array_like
        Wavevector components, in :math:`1/d`; they broadcast.

    Returns
    -------
    numpy.ndarray
        The matrices per unit time :math:`2d/U`, shape ``broadcast(kx, ky).shape + (4, 4)``.
    """
    kx = np.asarray(kx, dtype=float)[..., None, None]
    ky = np.asarray(ky, dtype=float)[..., None, None]
    return (
        coef["A0"]
        + kx * coef["Ax"]
        + ky * coef["Ay"]
        + kx * kx * coef["Axx"]
        + kx * ky * coef["Axy"]
        + ky * ky * coef["Ayy"]
    )


def kelvin_evolution(
    base: BaseState,
    kx,
    ky0,
    t_eval: np.ndarray,
    a0: np.ndarray,
    rtol: float = 1e-11,
    atol: float = 1e-15,
) -> np.ndarray:
    r"""Integrate sheared (Kelvin) modes, :math:`k_y(t) = k_{y0} - \varepsilon k_x t`, all at once.

    Parameters
    ----------
    base : BaseState
    kx, ky0 : float or arrays (broadcast)
        Wavevectors at :math:`t = 0` in :math:`1/d` (unscaled).
    t_eval : array
        Output times in :math:`2d/U` (increasing, starting at 0).
    a0 : array (4,)
        Initial amplitudes :math:`(\delta\nu, \delta u, \delta w, \delta\theta)` (the same for
        every mode).

    Returns
    -------
    numpy.ndarray
        ``kx.shape + (len(t_eval), 4)`` complex amplitudes.  Integrated with scipy's
        DOP853 on the stacked real system (the matrix is evaluated from its exact
        polynomial form, :func:`matrix_coefficients`).
    """
    eps = base.eps
    kx, ky0 = np.broadcast_arrays(np.asarray(kx, dtype=float), np.asarray(ky0, dtype=float))
    shape = kx.shape
    kxf, kyf = kx.ravel(), ky0.ravel()
    n = kxf.size
    coef = matrix_coefficients(base)
    t_eval = np.asarray(t_eval, dtype=float)

    def rhs(t, y):
        a = (y[: 4 * n] + 1j * y[4 * n :]).reshape(n, 4)
        M = batched_matrix(coef, kxf, kyf - eps * kxf * t)
        da = np.einsum("nij,nj->ni", M, a).ravel()
        return np.concatenate([da.real, da.imag])

    a_init = np.tile(np.asarray(a0, dtype=complex), n)
    y0 = np.concatenate([a_init.real, a_init.imag])
    sol = solve_ivp(
        rhs, (t_eval[0], t_eval[-1]), y0, t_eval=t_eval, method="DOP853", rtol=rtol, atol=atol
    )
    if not sol.success:  # pragma: no cover - integration failure is exceptional
        raise RuntimeError(f"Kelvin-mode integration failed: {sol.message}")
    a = (sol.y[: 4 * n] + 1j * sol.y[4 * n :]).T.reshape(t_eval.size, n, 4)
    return np.moveaxis(a, 0, 1).reshape(shape + (t_eval.size, 4))


def check_restitution(e: float) -> float:
    """Validate :math:`0 < e < 1`."""
    return check_range("restitution", e, 0.0, 1.0, low_open=True, high_open=True)

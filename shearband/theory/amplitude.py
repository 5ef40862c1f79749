r"""Amplitude-equation coefficients of the layering mode and the hybrid TDGL record.

:func:`compute_coefficients` returns an :class:`AmplitudeCoefficients` record whose
:meth:`~AmplitudeCoefficients.to_tdgl_dict` is the theory -> tdgl dict of the
project conventions.  Definitions (all derived in docs/theory.md):

* ``sigma_c``, ``q_c``: the leading layering eigenvalue :math:`\sigma_c` (real part) and its
  wavenumber :math:`q_c`, scaled (:math:`\tau = \varepsilon^2 t`,
  :math:`\zeta = \varepsilon y`).  ``q_choice="discrete"`` (default) maximises over the
  box's wavenumbers :math:`q = \pi n`; ``"continuous"`` over real :math:`q` (an error if the
  maximum is not interior: in the linearly stable regime the supremum sits at
  :math:`q \to 0`, the conserved long-wave limit).
* ``D``: :math:`D = -\sigma''(q_c)/2` from exact eigenvalue perturbation theory (the
  layering matrix is exactly quadratic in :math:`q`).
* ``beta_bar``, ``gamma_bar``: with the eigenvector normalised to :math:`\nu_{q_c} = 1` and
  the Stuart-Watson coefficients :math:`\tilde\beta`, :math:`\tilde\gamma` (``beta_t``,
  ``gamma_t``) of :math:`dA/dt` (time :math:`2d/U`, :mod:`~shearband.theory.landau`), the
  paper's :math:`A` obeys

  .. math::

      \frac{dA}{d\tau} = \sigma_c A + \frac{\tilde\beta}{\varepsilon^2} A|A|^2
          + \frac{\tilde\gamma}{\varepsilon^2} A|A|^4.

  With :math:`A = \varepsilon^{1/2} \bar A` (the paper's
  :math:`\bar A = \varepsilon^{1/2} A_1` with :math:`A = \varepsilon A_1`):

  .. math::

      \frac{d\bar A}{d\tau} = \sigma_c \bar A + \bar\beta \bar A|\bar A|^2
          + \varepsilon \bar\gamma \bar A|\bar A|^4,
      \qquad \bar\beta = \tilde\beta/\varepsilon, \quad \bar\gamma = \tilde\gamma/\varepsilon;

  the paper's :math:`\beta = \varepsilon \bar\beta = \tilde\beta`.  The physical
  perturbation is :math:`\bar A \phi_\text{rec} e^{i q \zeta} + \text{c.c.}` with the
  record's eigenvector
  :math:`\phi_\text{rec} = \varepsilon^{1/2} (1, i u_q, i w_q, \theta_q)` (raw fields).
* :math:`D_1(\tau)`, :math:`D_2(\tau)`: from sheared (Kelvin) modes started at :math:`\tau = 0` in
  the critical eigenvector with scaled wavevector :math:`(k_\xi, q_c + \delta q)`.  Their amplitude
  :math:`A_K = \psi^H a` grows at the instantaneous rate
  :math:`r(\tau) = d \ln A_K/d\tau`;

  .. math::

      D_1 = -\frac{1}{2} \frac{\partial^2 \operatorname{Re} r}{\partial k_\xi^2}, \qquad
      D_2 = -\frac{\partial^2 \operatorname{Re} r}{\partial k_\xi \, \partial \delta q}

  at zero offset (central differences in the offset with Richardson extrapolation).  The
  first-order terms :math:`V_1 = \partial \operatorname{Re} r/\partial k_\xi` and
  :math:`V_2 = \partial \operatorname{Re} r/\partial \delta q` and the :math:`\delta q`
  curvature :math:`D_\zeta(\tau)` are kept in the record's extras: the paper's hybrid form
  has no first-order terms and a constant :math:`D`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field

import numpy as np

from .base_state import BaseState, check_eps, check_nu0
from .closures import Closures
from .landau import landau_expansion
from .linear import (
    batched_matrix,
    check_restitution,
    continuous_maximum,
    critical_mode,
    discrete_maximum,
    kelvin_evolution,
    layering_matrix,
    matrix_coefficients,
)

logger = logging.getLogger(__name__)

REGIMES: tuple[str, ...] = ("supercritical", "subcritical", "neither")
Q_CHOICES: tuple[str, ...] = ("discrete", "continuous")

#: Default output times of the D1(tau), D2(tau) tables.
DEFAULT_TAUS: tuple[float, ...] = (0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0)


def classify_regime(beta_bar: float, gamma_bar: float | None) -> str:
    r"""The bifurcation regime from the signs of the Landau coefficients.

    Parameters
    ----------
    beta_bar : float
        Reduced cubic Landau coefficient :math:`\bar\beta` (dimensionless).
    gamma_bar : float or None
        Reduced quintic coefficient :math:`\bar\gamma` (dimensionless), None if not computed.

    Returns
    -------
    str
        ``"supercritical"`` (:math:`\bar\beta < 0`), ``"subcritical"``
        (:math:`\bar\beta > 0`, :math:`\bar\gamma < 0`) or ``"neither"``.
    """
    if beta_bar < 0:
        return "supercritical"
    if gamma_bar is not None and beta_bar > 0 and gamma_bar < 0:
        return "subcritical"
    return "neither"


def eigenvalue_derivatives(base: BaseState, q: float) -> tuple[complex, complex, complex]:
    r"""The eigenvalue and its first two :math:`q`-derivatives, leading layering branch (exact).

    The scaled layering matrix is exactly :math:`M(q) = M_0 + q M_1 + q^2 M_2`; with the
    adjoint normalised to :math:`\psi^H \phi = 1`,

    .. math::

        \sigma' = \psi^H M' \phi, \qquad
        \sigma'' = \psi^H M'' \phi + 2 \psi^H M' \phi',

    where :math:`\phi'` solves the bordered system :math:`(M - \sigma) \phi' = (\sigma' - M') \phi`,
    :math:`\psi^H \phi' = 0`.

    Parameters
    ----------
    base, q
        As in :func:`~shearband.theory.linear.layering_matrix`.

    Returns
    -------
    tuple of complex
        :math:`\sigma`, :math:`d\sigma/dq` and :math:`d^2\sigma/dq^2`, with :math:`\sigma`
        per unit :math:`\tau`.
    """
    m0 = layering_matrix(base, 0.0)
    mp = layering_matrix(base, 1.0)
    mm = layering_matrix(base, -1.0)
    m2 = 0.5 * (mp + mm) - m0
    m1 = 0.5 * (mp - mm)
    mode = critical_mode(base, q)
    phi, psi, s = mode.phi, mode.psi, mode.sigma
    M = m0 + q * m1 + q * q * m2
    dM = m1 + 2 * q * m2
    ddM = 2 * m2
    ph = np.conj(psi)
    s1 = ph @ dM @ phi
    B = np.zeros((5, 5), dtype=complex)
    B[:4, :4] = M - s * np.eye(4)
    B[:4, 4] = phi
    B[4, :4] = ph
    sol = np.linalg.solve(B, np.concatenate([(s1 * np.eye(4) - dM) @ phi, [0.0]]))
    dphi = sol[:4]
    s2 = ph @ ddM @ phi + 2 * ph @ dM @ dphi
    return complex(s), complex(s1), complex(s2)


def kelvin_rate(base: BaseState, q_c: float, kxi, dq, taus) -> np.ndarray:
    r"""Instantaneous growth rate :math:`d \ln(\psi^H a)/d\tau` of Kelvin modes (scaled units).

    Each mode starts at :math:`\tau = 0` as the critical layering eigenvector with scaled
    wavevector :math:`(k_\xi, q_c + \delta q)` and is sheared:
    :math:`q_\zeta(\tau) = q_c + \delta q - k_\xi \tau/\varepsilon`.  ``kxi`` and ``dq``
    broadcast.

    Parameters
    ----------
    base : BaseState
        Uniform shear state.
    q_c : float
        Critical scaled wavenumber :math:`q_c` (in :math:`\zeta` units).
    kxi, dq : array_like
        Scaled streamwise wavenumbers :math:`k_\xi` (in :math:`\xi` units) and offsets
        :math:`\delta q` of the initial scaled wavenumber from :math:`q_c` (they broadcast).
    taus : array_like
        Slow times :math:`\tau` of the output.

    Returns
    -------
    numpy.ndarray
        The complex rates per unit :math:`\tau`, shape
        ``broadcast(kxi, dq).shape + (len(taus),)``.
    """
    eps = base.eps
    taus = np.asarray(taus, dtype=float)
    kxi, dq = np.broadcast_arrays(np.asarray(kxi, dtype=float), np.asarray(dq, dtype=float))
    mode = critical_mode(base, q_c)
    kx, ky0 = eps * kxi, eps * (q_c + dq)
    a = kelvin_evolution(base, kx, ky0, taus / eps**2, mode.phi)
    coef = matrix_coefficients(base)
    ky = ky0[..., None] - kxi[..., None] * taus  # eps kx t = kxi tau
    M = batched_matrix(coef, np.broadcast_to(kx[..., None], ky.shape), ky)
    ph = np.conj(mode.psi)
    num = np.einsum("i,...ij,...j->...", ph, M, a)
    den = a @ ph
    return num / den / eps**2


def hybrid_linear_tables(
    base: BaseState, q_c: float, taus=DEFAULT_TAUS, h: float = 2e-3
) -> dict[str, np.ndarray]:
    r"""Tables of :math:`D_1, D_2, V_1, V_2, D_\zeta` against :math:`\tau` from Kelvin modes.

    Central second differences in the offset :math:`(k_\xi, \delta q)` with steps :math:`h` and
    :math:`h/2`, Richardson-extrapolated (error :math:`O(h^4)`); all 17 modes are integrated in
    one call.

    Parameters
    ----------
    base, q_c
        As in :func:`kelvin_rate`.
    taus : array_like
        Slow times :math:`\tau` of the tables.
    h : float
        Largest finite-difference step of the offsets (scaled wavenumber units).

    Returns
    -------
    dict of numpy.ndarray
        ``"tau"`` and the coefficient tables against it (``"D1"``, ``"D2"``, ``"V1"``,
        ``"V2"``, ``"Dzeta"``) and ``"rate"`` (the growth rate at the critical wavevector, per
        unit :math:`\tau`), in the scaled units of the TDGL (:math:`\tau`, :math:`\xi`,
        :math:`\zeta`).
    """
    taus = np.asarray(taus, dtype=float)
    ii, jj = np.meshgrid([-1.0, 0.0, 1.0], [-1.0, 0.0, 1.0], indexing="ij")
    steps = np.array([h, h / 2])[:, None, None]
    rates = kelvin_rate(base, q_c, steps * ii, steps * jj, taus).real  # (2, 3, 3, ntau)

    def coeffs(r, hh):
        d1 = -(r[2, 1] + r[0, 1] - 2 * r[1, 1]) / (2 * hh * hh)
        dz = -(r[1, 2] + r[1, 0] - 2 * r[1, 1]) / (2 * hh * hh)
        d2 = -(r[2, 2] - r[2, 0] - r[0, 2] + r[0, 0]) / (4 * hh * hh)
        v1 = (r[2, 1] - r[0, 1]) / (2 * hh)
        v2 = (r[1, 2] - r[1, 0]) / (2 * hh)
        return np.array([d1, d2, dz, v1, v2])

    c1 = coeffs(rates[0], h)
    c2 = coeffs(rates[1], h / 2)
    c = (4 * c2 - c1) / 3
    return {
        "tau": taus,
        "D1": c[0],
        "D2": c[1],
        "Dzeta": c[2],
        "V1": c[3],
        "V2": c[4],
        "rate": rates[0, 1, 1],
    }


def _cplx(z: complex) -> list[float]:
    return [float(np.real(z)), float(np.imag(z))]


@dataclass(frozen=True)
class AmplitudeCoefficients:
    r"""Coefficients of the hybrid TDGL equations derived from the hydrodynamics.

    All in the paper's scaled units (:math:`\tau = \varepsilon^2 t`,
    :math:`(\xi, \zeta) = \varepsilon (x, y)`, :math:`\zeta \in [-1, 1)`); see the module
    docstring for every definition.
    """

    sigma_c: float
    q_c: float
    D: float
    beta_bar: float
    gamma_bar: float | None
    eps: float
    nu0: float
    restitution: float
    regime: str
    tau_table: tuple[float, ...]
    D1_table: tuple[float, ...]
    D2_table: tuple[float, ...]
    eigenvector: dict[str, complex]
    dissipation: str = "paper"
    source: str = "theory"
    # extras (not part of the tdgl record)
    q_choice: str = "discrete"
    mode_number: int | None = None
    sigma_c_imag: float = 0.0
    sigma_prime: float = 0.0
    q_c_continuous: float | None = None
    sigma_c_continuous: float | None = None
    beta_t: float = float("nan")
    gamma_t: float = float("nan")
    theta0: float = float("nan")
    eigenvector_unit: dict[str, complex] = field(default_factory=dict)
    adjoint: dict[str, complex] = field(default_factory=dict)
    V1_table: tuple[float, ...] = ()
    V2_table: tuple[float, ...] = ()
    Dzeta_table: tuple[float, ...] = ()
    n_harm: int = 3

    @property
    def linearly_stable(self) -> bool:
        r""":math:`\sigma_c < 0`: the Landau constants are then formal (least stable mode)."""
        return self.sigma_c < 0

    @property
    def beta(self) -> float:
        r"""The paper's :math:`\beta = \varepsilon \bar\beta` (equal to ``beta_t``)."""
        return self.eps * self.beta_bar

    def to_tdgl_dict(self) -> dict:
        """The theory -> tdgl record (JSON-safe; complex numbers as ``[re, im]``)."""
        return {
            "sigma_c": float(self.sigma_c),
            "q_c": float(self.q_c),
            "D": float(self.D),
            "beta_bar": float(self.beta_bar),
            "gamma_bar": None if self.gamma_bar is None else float(self.gamma_bar),
            "eps": float(self.eps),
            "nu0": float(self.nu0),
            "restitution": float(self.restitution),
            "regime": self.regime,
            "tau_table": [float(x) for x in self.tau_table],
            "D1_table": [float(x) for x in self.D1_table],
            "D2_table": [float(x) for x in self.D2_table],
            "eigenvector": {k: _cplx(v) for k, v in self.eigenvector.items()},
            "source": self.source,
            "dissipation": self.dissipation,
            "kelvin": "quadratic",
        }

    def to_dict(self) -> dict:
        """Everything (record plus extras), JSON-safe."""
        d = self.to_tdgl_dict()
        extra = asdict(self)
        for k, v in extra.items():
            if k in d:
                continue
            if isinstance(v, dict):
                v = {kk: _cplx(vv) for kk, vv in v.items()}
            elif isinstance(v, tuple):
                v = [float(x) for x in v]
            elif isinstance(v, float) and not math.isfinite(v):
                v = None
            d[k] = v
        d["linearly_stable"] = self.linearly_stable
        d["beta"] = self.beta
        d["formal_landau_constant"] = self.linearly_stable
        return d


def record_eigenvector(unit: Mapping[str, complex], eps: float) -> dict[str, complex]:
    r"""The eigenvector of a coefficient record from the unit one: :math:`\epsilon^{1/2}` times it.

    With :math:`A = \epsilon^{1/2} \bar{A}` (module docstring) the physical perturbation is
    :math:`\bar{A} \phi_{\mathrm{rec}} e^{i q \zeta} + \text{c.c.}` with :math:`\phi_{\mathrm{rec}}
    = \epsilon^{1/2} \phi`, ``phi`` normalised to ``nu_q = 1`` in the paper's form :math:`(\nu, i u,
    i w, \theta)`.

    Parameters
    ----------
    unit : mapping of str to complex
        ``phi`` by field (``nu``, ``u``, ``w``, ``theta``), dimensionless.
    eps : float
        Shear rate :math:`2d/L` (> 0).
    """
    root = math.sqrt(eps)
    return {k: root * v for k, v in unit.items()}


def compute_coefficients(
    nu0: float,
    restitution: float,
    eps: float,
    dissipation: str = "paper",
    q_choice: str = "discrete",
    q_grid=None,
    n_harm: int = 3,
    n_grid: int = 32,
    taus=DEFAULT_TAUS,
    kelvin: bool = True,
    closures: Closures | None = None,
) -> AmplitudeCoefficients:
    r"""Compute the hybrid-TDGL coefficients from the Jenkins-Richman equations.

    Parameters
    ----------
    nu0 : float
        Mean area fraction, in (0, 0.7).
    restitution : float
        Restitution coefficient ``e`` in (0, 1).
    eps : float
        Shear rate :math:`2d/L` (> 0).
    dissipation : {"paper", "enskog"}
        Eq. (chi) as printed, or twice it (ignored when ``closures`` is given).
    q_choice : {"discrete", "continuous"}
        ``q_c`` on the box's :math:`\pi n` or the interior maximum over real ``q``.
    q_grid : array, optional
        Scan grid for the continuous maximum (must contain it in its interior).
    n_harm : int
        Harmonic truncation of the weakly nonlinear expansion (>= 3 is exact to
        quintic order).
    n_grid : int
        Pseudo-spectral points per wavelength.
    taus : sequence of float
        Output times of the ``D1, D2`` tables.
    kelvin : bool
        Compute the Kelvin-mode tables (set False for fast scans).
    closures : Closures, optional
        The constitutive functions, e.g. the DEM's measured ones
        (:meth:`MeasuredClosures.from_rheology`); default Table I with ``dissipation``.  When given,
        ``dissipation`` is taken from them (``"measured"``) and ``restitution`` must equal
        theirs.  Everything else (base state, spectrum, amplitude and TDGL coefficients)
        follows from them unchanged.

    Returns
    -------
    AmplitudeCoefficients
    """
    nu0 = check_nu0(nu0)
    restitution = check_restitution(restitution)
    eps = check_eps(eps)
    if q_choice not in Q_CHOICES:
        raise ValueError(f"q_choice = {q_choice!r} is not one of {Q_CHOICES}")
    if closures is not None:
        if not isinstance(closures, Closures):
            raise TypeError(f"closures must be a Closures, got {closures!r}")
        dissipation = closures.dissipation
    base = BaseState(nu0, restitution, eps, dissipation, closure_model=closures)
    q_cont = s_cont = None
    n_mode = None
    if q_choice == "continuous":
        q_c, _ = continuous_maximum(base, q_grid)
        q_cont = q_c
    else:
        q_c, _, n_mode = discrete_maximum(base)
        try:
            q_cont, s_cont = continuous_maximum(base, q_grid)
        except ValueError:
            if q_grid is not None:
                raise
            q_cont = s_cont = None
    s, s1, s2 = eigenvalue_derivatives(base, q_c)
    if q_choice == "continuous":
        s_cont = s.real
    mode = critical_mode(base, q_c)
    exp = landau_expansion(base, q_c, n_harm=n_harm, n_grid=n_grid)
    beta_t = exp.beta_t.real
    gamma_t = exp.gamma_t.real
    beta_bar = beta_t / eps
    gamma_bar = gamma_t / eps
    if abs(s.imag) > 1e-9 * max(1.0, abs(s)):
        logger.warning(
            "the leading layering mode is oscillatory (sigma = %s): the real TDGL record "
            "keeps Re parts only",
            s,
        )
    unit = mode.paper_components
    rec_vec = record_eigenvector(unit, eps)
    if kelvin:
        tab = hybrid_linear_tables(base, q_c, taus)
    else:
        tab = {k: np.array([]) for k in ("tau", "D1", "D2", "Dzeta", "V1", "V2")}
    return AmplitudeCoefficients(
        sigma_c=float(s.real),
        q_c=float(q_c),
        D=float(-0.5 * s2.real),
        beta_bar=float(beta_bar),
        gamma_bar=float(gamma_bar),
        eps=eps,
        nu0=nu0,
        restitution=restitution,
        regime=classify_regime(beta_bar, gamma_bar),
        tau_table=tuple(float(x) for x in tab["tau"]),
        D1_table=tuple(float(x) for x in tab["D1"]),
        D2_table=tuple(float(x) for x in tab["D2"]),
        eigenvector=rec_vec,
        dissipation=dissipation,
        q_choice=q_choice,
        mode_number=n_mode,
        sigma_c_imag=float(s.imag),
        sigma_prime=float(s1.real),
        q_c_continuous=None if q_cont is None else float(q_cont),
        sigma_c_continuous=None if s_cont is None else float(s_cont),
        beta_t=float(beta_t),
        gamma_t=float(gamma_t),
        theta0=base.theta0,
        eigenvector_unit=unit,
        adjoint={k: complex(v) for k, v in zip(("nu", "u", "w", "theta"), mode.psi, strict=True)},
        V1_table=tuple(float(x) for x in tab["V1"]),
        V2_table=tuple(float(x) for x in tab["V2"]),
        Dzeta_table=tuple(float(x) for x in tab["Dzeta"]),
        n_harm=n_harm,
    )

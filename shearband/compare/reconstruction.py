r"""Fields reconstructed from the TDGL amplitude, Eqs. (Abarbar) and (tdgl_nu)-(tdgl_th).

The paper projects the hybrid solution on the zeta axis,
:math:`\phi_h(\zeta, \tau) \sim \bar{\bar{A}}(\zeta, \tau) \phi_{qc} \exp(i q_\zeta(\tau)
\zeta) + \text{c.c.}` (Eq. Abarbar) with :math:`\phi_{qc} = (\nu_{qc}, i u_{qc}, i w_{qc},
\theta_{qc})`, so that for real ``Abarbar`` and real coefficients

    nu    = nu_0    + 2 nu_qc    Abarbar cos(q_zeta zeta)      (tdgl_nu)
    u     = zeta    - 2 u_qc     Abarbar sin(q_zeta zeta)      (tdgl_ux)
    w     =         - 2 w_qc     Abarbar sin(q_zeta zeta)      (tdgl_uy)
    theta = theta_0 + 2 theta_qc Abarbar cos(q_zeta zeta)      (tdgl_th)

What this module takes, and the alternatives it offers:

* **General form.**  :math:`X = X_0 + 2 \operatorname{Re}[s \bar{A} c_X \exp(i q_\zeta \zeta)]` with
  :math:`c = (\nu_{qc}, i u_{qc}, i w_{qc}, \theta_{qc})`; it reduces to the four equations above
  for real amplitude and coefficients and keeps the phase otherwise.
* **q_zeta(tau).**  ``drift="paper"``: :math:`q_\zeta = q_c - \tau` exactly as printed (the
  paper's footnote [qzeta] calls it the zeta component of the sheared wavevector
  :math:`q(\tau)`).  A Kelvin mode of streamwise wavenumber ``q_xi`` (in xi units) has
  :math:`q_\zeta(\tau) = q_c - q_\xi \tau / \epsilon` (:math:`\mathtt{dq\_y}/dt = -\epsilon q_x` in
  the paper's units); the printed form is that with :math:`q_\xi = \epsilon`; the zeta-projection of
  a layering band (``q_xi = 0``) has no drift, ``drift="none"``: :math:`q_\zeta = q_c`.
  ``drift="kelvin"`` takes ``q_xi`` explicitly.
* **Amplitude scale s.**  :math:`A = \epsilon A_1 + \ldots` and :math:`\bar{A}_1 = \epsilon^{1/2}
  A_1`, so the physical perturbation is :math:`\epsilon^{1/2} \bar{A}` times the unit-normalised
  eigenvector (``nu_qc = 1``).  The coefficient record's ``eigenvector`` already carries that factor
  (:mod:`shearband.theory.amplitude`: :math:`\phi_{\mathrm{rec}} = \epsilon^{1/2} (1, i u_q, i w_q,
  \theta_q)`), so ``amplitude_scaling="physical"`` (default) uses ``s = 1`` with the record; Eqs.
  (tdgl_nu)-(tdgl_th) as printed put ``Abarbar`` times the unit eigenvector (``"literal"``, :math:`s
  = \epsilon^{-1/2}` with the record), a factor the paper's ``a*_X`` may absorb.
* **theta.**  ``theta_0`` and ``theta_qc`` are the hydrodynamic temperature
  :math:`\langle \lvert V\rvert ^2 \rangle` of Eqs. (hy4), (chi) and Table I; the DEM's Eq. (cgtm)
  gives
  :math:`\langle \lvert V\rvert ^2 \rangle /2` (docs/findings.md, section 2).
  :func:`reconstruct_fields` returns the hydrodynamic theta unless ``theta_convention="cgtm"``,
  which halves it.
* **Eigenvector form.**  The coefficient record's ``eigenvector`` holds
  :math:`(\nu_{qc}, u_{qc}, w_{qc}, \theta_{qc})` of the paper's form (velocity entries multiplied
  by ``i`` here); ``eigenvector_form="full"`` takes the entries as the full components.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..tdgl.coefficients import TDGLCoefficients

DRIFTS = ("paper", "none", "kelvin")
FIELDS: tuple[str, ...] = ("nu", "u", "w", "theta")
AMPLITUDE_SCALINGS = ("physical", "literal")


def wavenumber(
    q_c: float, tau: float, drift: str = "paper", *, q_xi: float = 0.0, eps: float | None = None
) -> float:
    r""":math:`q_\zeta(\tau)` of Eq. (Abarbar) (zeta units).

    Parameters
    ----------
    q_c : float
        Critical wavenumber in zeta units.
    tau : float
        Slow time.
    drift : {"paper", "none", "kelvin"}
        :math:`q_c - \tau` (printed), ``q_c``, or :math:`q_c - q_\xi \tau / \epsilon`.
    q_xi, eps : float
        Streamwise wavenumber (xi units) and shear rate, for ``"kelvin"``.
    """
    if drift == "paper":
        return q_c - tau
    if drift == "none":
        return q_c
    if drift == "kelvin":
        if eps is None or eps <= 0:
            raise ValueError(f"eps = {eps!r} must be > 0 for drift='kelvin'")
        return q_c - q_xi * tau / eps
    raise ValueError(f"drift = {drift!r} is not one of {DRIFTS}")


def amplitude_scale(eps: float, amplitude_scaling: str = "physical") -> float:
    """Factor ``s`` applied to ``Abarbar`` times the record's eigenvector (module docstring).

    Parameters
    ----------
    eps : float
        Shear rate :math:`\\epsilon = 2d/L`, in :math:`1/(2d/U)`.
    amplitude_scaling : {"physical", "literal"}
        ``"physical"``: :math:`s = 1`; ``"literal"``: :math:`s = 1/\\sqrt{\\epsilon}`.

    Returns
    -------
    float
        :math:`s` (dimensionless).

    Raises
    ------
    ValueError
        For another ``amplitude_scaling``.
    """
    if amplitude_scaling == "physical":
        return 1.0
    if amplitude_scaling == "literal":
        return float(1.0 / np.sqrt(eps))
    raise ValueError(
        f"amplitude_scaling = {amplitude_scaling!r} is not one of {AMPLITUDE_SCALINGS}"
    )


def _complex(v: Any) -> complex:
    if isinstance(v, (list, tuple)):
        if len(v) != 2:
            raise ValueError(f"eigenvector entry {v!r} must be [re, im]")
        return complex(float(v[0]), float(v[1]))
    return complex(v)


def mode_vector(eigenvector: Mapping[str, Any], form: str = "paper") -> dict[str, complex]:
    r"""The full complex mode ``c_X`` of each field from a record's ``eigenvector``.

    ``form="paper"``: entries are :math:`(\nu_{qc}, u_{qc}, w_{qc}, \theta_{qc})` and
    :math:`c = (\nu_{qc}, i u_{qc}, i w_{qc}, \theta_{qc})`; ``form="full"``: entries are ``c``.

    Parameters
    ----------
    eigenvector : mapping of str
        Entries ``nu``, ``u``, ``w``, ``theta`` (numbers or ``[re, im]`` pairs).
    form : {"paper", "full"}
        How the entries are stored (above).

    Returns
    -------
    dict of str to complex
        :math:`c_X` for ``nu``, ``u``, ``w``, ``theta``.

    Raises
    ------
    ValueError
        For another ``form``.
    """
    if form not in ("paper", "full"):
        raise ValueError(f"eigenvector_form = {form!r} is not 'paper' or 'full'")
    c = {k: _complex(eigenvector[k]) for k in ("nu", "u", "w", "theta")}
    if form == "paper":
        c["u"] *= 1j
        c["w"] *= 1j
    return c


def project_amplitude(A: np.ndarray, xi_axis: int = 0) -> np.ndarray:
    """Zeta-projection :math:`\\bar{\\bar{A}}(\\zeta)` of a hybrid amplitude :math:`A(\\xi,
    \\zeta)`: its xi-mean.

    The x-average of :math:`A \\phi e^{i q.z} + \\text{c.c.}` over a period keeps the xi-mean of the
    amplitude of the layering component; that is the projection used here.

    Parameters
    ----------
    A : numpy.ndarray
        The amplitude :math:`A(\\xi, \\zeta)` (2-d), or an already projected 1-d profile
        (returned as it is).
    xi_axis : int
        The axis of :math:`\\xi` in a 2-d ``A``.

    Returns
    -------
    numpy.ndarray
        :math:`\\bar{\\bar A}(\\zeta)`, 1-d.
    """
    A = np.asarray(A)
    return A.mean(axis=xi_axis) if A.ndim == 2 else A


def _profile(
    abarbar: np.ndarray, zeta: np.ndarray, q: float, c: complex, base: Any, half: float
) -> np.ndarray:
    """``half (X_0 + 2 Re[Abarbar c exp(i q zeta)])``: the one formula of this module."""
    pert = 2.0 * np.real(abarbar * c * np.exp(1j * q * zeta))
    return half * (base + pert)


def _base(field: str, coefficients: TDGLCoefficients, theta0: float, nu0: float | None) -> Any:
    """``X_0`` of a field (None for u: the base profile is ``zeta`` itself)."""
    if field == "nu":
        return float(coefficients.nu0) if nu0 is None else float(nu0)  # type: ignore[arg-type]
    if field == "u":
        return None
    if field == "w":
        return 0.0
    if field == "theta":
        return theta0
    raise ValueError(f"field {field!r} is not one of nu, u, w, theta")


def _half(field: str, theta_convention: str) -> float:
    if theta_convention not in ("hydro", "cgtm"):
        raise ValueError(f"theta_convention = {theta_convention!r} is not 'hydro' or 'cgtm'")
    return 0.5 if field == "theta" and theta_convention == "cgtm" else 1.0


def reconstruct_fields(
    abarbar: np.ndarray | complex,
    zeta: np.ndarray,
    tau: float,
    coefficients: TDGLCoefficients,
    *,
    theta0: float,
    nu0: float | None = None,
    drift: str = "paper",
    amplitude_scaling: str = "physical",
    eigenvector_form: str = "paper",
    theta_convention: str = "hydro",
    q_xi: float = 0.0,
    fields: tuple[str, ...] = FIELDS,
) -> dict[str, np.ndarray]:
    r""":math:`\phi_{\mathrm{TDGL}}(\zeta, \tau) = \phi_0 + \phi_h`, Eqs. (tdgl_nu)-(tdgl_th).

    Parameters
    ----------
    abarbar : array (complex or real)
        Projected amplitude :math:`\bar{\bar{A}}(\zeta, \tau)` at ``zeta`` (or a scalar).
    zeta : array
        Points in :math:`[-1, 1)` (zeta = eps (y - L/2)).
    tau : float
        Slow time (enters :math:`q_\zeta(\tau)`).
    coefficients : TDGLCoefficients
        The TDGL's coefficients (uses ``q_c``, ``eps``, ``nu0`` and ``eigenvector``).
    theta0 : float
        Base temperature in the hydrodynamic convention :math:`\langle \lvert V\rvert ^2 \rangle`
        (paper units).
    nu0 : float, optional
        Base area fraction (default ``coefficients.nu0``).
    drift, amplitude_scaling, eigenvector_form, q_xi
        See the module docstring.
    theta_convention : {"hydro", "cgtm"}
        Return theta as :math:`\langle \lvert V\rvert ^2 \rangle` or as Eq. (cgtm)'s :math:`\langle
        \lvert V\rvert ^2 \rangle /2`.
    fields : tuple of str
        Fields to return.

    Returns
    -------
    dict of str to ndarray
        Real profiles, velocities in :math:`U/2` (``u`` includes the base ``zeta``).
    """
    zeta = np.asarray(zeta, dtype=float)
    eps = float(coefficients.eps)
    q = wavenumber(_q_c(coefficients), tau, drift, q_xi=q_xi, eps=eps)
    s = amplitude_scale(eps, amplitude_scaling)
    c = mode_vector(_eigenvector(coefficients), eigenvector_form)
    a = np.asarray(abarbar)
    out = {}
    for f in fields:
        base = _base(f, coefficients, theta0, nu0)
        half = _half(f, theta_convention)
        out[f] = _profile(a, zeta, q, s * c[f], zeta if base is None else base, half)
    return out


def _q_c(coefficients: TDGLCoefficients) -> float:
    if coefficients.q_c is None:
        raise ValueError("the coefficients have no q_c: the carrier wavenumber is undefined")
    return float(coefficients.q_c)


def _eigenvector(coefficients: TDGLCoefficients) -> Mapping[str, Any]:
    if coefficients.eigenvector is None:
        raise ValueError("the coefficients have no eigenvector: the fields cannot be rebuilt")
    return coefficients.eigenvector


class ProfileModel:
    r""":math:`X_{\mathrm{TDGL}}(\zeta, \tau)` of one field from the stored projections,
    (anti)symmetrised.

    The model of the scaling fit (Eq. scaling): :func:`reconstruct_fields` with the theta of
    Eq. (cgtm) (halved), its projected amplitude ``Abarbar`` interpolated linearly in tau
    and periodically in zeta (by index arithmetic on the uniform grid), then (anti)symmetrised
    about ``zeta = 0`` like the DEM profiles of Eqs. (barnu)-(baruy)
    (:func:`shearband.coarse.profiles.symmetric_part` with the field's
    :data:`~shearband.coarse.profiles.PARITY`).  The fit evaluates it thousands of times, so
    the interpolation works on the stored arrays directly.

    Parameters
    ----------
    tau : array (T,)
        Increasing times of the projections (at least two).
    zeta : array (n,)
        The uniform periodic zeta grid of the projections (cell centres on [-1, 1)).
    abarbar : complex array (T, n)
        :math:`\bar{\bar{A}}(\zeta, \tau)`.
    coefficients : TDGLCoefficients
        The coefficients the TDGL ran with.
    theta0 : float
        Hydrodynamic base temperature :math:`\langle \lvert V\rvert ^2 \rangle`.
    field : {"nu", "u", "w", "theta"}
    drift, amplitude_scaling
        See the module docstring.
    """

    def __init__(
        self,
        tau: np.ndarray,
        zeta: np.ndarray,
        abarbar: np.ndarray,
        coefficients: TDGLCoefficients,
        *,
        theta0: float,
        field: str,
        drift: str = "paper",
        amplitude_scaling: str = "physical",
    ) -> None:
        from ..coarse.profiles import PARITY  # deferred: loads py-pde, scipy

        A = np.asarray(abarbar)
        self.tau = np.asarray(tau, dtype=float)
        zeta = np.asarray(zeta, dtype=float)
        if self.tau.size < 2 or A.shape != (self.tau.size, zeta.size):
            raise ValueError(
                f"abarbar has shape {A.shape}; expected ({self.tau.size}, {zeta.size}) with at "
                "least two times"
            )
        self.z0 = float(zeta[0])
        self.n = zeta.size
        self.dz = 2.0 / zeta.size  # a uniform periodic grid: interpolation by index arithmetic
        self.A = np.concatenate([A, A[:, :1]], axis=1).astype(complex)
        self.field = field
        self.parity = PARITY[field]
        self.eps = float(coefficients.eps)
        self.q_c = _q_c(coefficients)
        self.drift = drift
        self.c = (
            amplitude_scale(self.eps, amplitude_scaling)
            * mode_vector(_eigenvector(coefficients))[field]
        )
        self.base = _base(field, coefficients, theta0, None)
        self.half = _half(field, "cgtm")

    def raw(self, z: np.ndarray, tau: float) -> np.ndarray:
        """The reconstructed field at ``z`` (not symmetrised).

        Parameters
        ----------
        z : numpy.ndarray
            Points :math:`\\zeta` (dimensionless; periodic with period 2).
        tau : float
            Time in :math:`\\tau` (the amplitude is interpolated linearly between the stored
            times, held at the ends).

        Returns
        -------
        numpy.ndarray
            The field :math:`X_0 + 2\\,\\mathrm{Re}[s \\bar{\\bar A} c_X e^{i q_\\zeta \\zeta}]`
            at ``z``, in the field's units (module docstring).
        """
        k = min(max(int(np.searchsorted(self.tau, tau)) - 1, 0), len(self.tau) - 2)
        t0, t1 = self.tau[k], self.tau[k + 1]
        w = min(max((tau - t0) / (t1 - t0), 0.0), 1.0)
        row = (1.0 - w) * self.A[k] + w * self.A[k + 1]
        u = ((z - self.z0) % 2.0) / self.dz
        i0 = np.minimum(u.astype(int), self.n - 1)
        f = u - i0
        a = row[i0] * (1.0 - f) + row[i0 + 1] * f
        q = wavenumber(self.q_c, tau, self.drift, eps=self.eps)
        return _profile(a, z, q, self.c, z if self.base is None else self.base, self.half)

    def __call__(self, z: np.ndarray, tau: float) -> np.ndarray:
        """The (anti)symmetrised field at ``z`` and ``tau``."""
        from ..coarse.profiles import symmetric_part  # deferred: loads py-pde, scipy

        z = np.asarray(z, float)
        return symmetric_part(self.raw(z, tau), self.raw(-z, tau), self.parity)

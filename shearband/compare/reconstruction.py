"""Fields reconstructed from the TDGL amplitude, Eqs. (Abarbar) and (tdgl_nu)-(tdgl_th).

The paper projects the hybrid solution on the zeta axis,
``phi_h(zeta, tau) ~ Abarbar(zeta, tau) phi_qc exp(i q_zeta(tau) zeta) + c.c.``
(Eq. Abarbar) with ``phi_qc = (nu_qc, i u_qc, i w_qc, theta_qc)``, so that for real
``Abarbar`` and real coefficients

    nu    = nu_0    + 2 nu_qc    Abarbar cos(q_zeta zeta)      (tdgl_nu)
    u     = zeta    - 2 u_qc     Abarbar sin(q_zeta zeta)      (tdgl_ux)
    w     =         - 2 w_qc     Abarbar sin(q_zeta zeta)      (tdgl_uy)
    theta = theta_0 + 2 theta_qc Abarbar cos(q_zeta zeta)      (tdgl_th)

What this module takes, and the alternatives it offers:

* **General form.**  ``X = X_0 + 2 Re[s Abarbar c_X exp(i q_zeta zeta)]`` with
  ``c = (nu_qc, i u_qc, i w_qc, theta_qc)``; it reduces to the four equations above
  for real amplitude and coefficients and keeps the phase otherwise.
* **q_zeta(tau).**  ``drift="paper"``: ``q_zeta = q_c - tau`` exactly as printed (the
  paper's footnote [qzeta] calls it the zeta component of the sheared wavevector
  ``q(tau)``).  A Kelvin mode of streamwise wavenumber ``q_xi`` (in xi units) has
  ``q_zeta(tau) = q_c - q_xi tau / eps`` (``dq_y/dt = -eps q_x`` in the paper's units);
  the printed form is that with ``q_xi = eps``; the zeta-projection of a layering band
  (``q_xi = 0``) has no drift, ``drift="none"``: ``q_zeta = q_c``.  ``drift="kelvin"``
  takes ``q_xi`` explicitly.
* **Amplitude scale s.**  ``A = eps A_1 + ...`` and ``Abar_1 = eps^(1/2) A_1``, so the
  physical perturbation is ``eps^(1/2) Abar`` times the unit-normalised eigenvector
  (``nu_qc = 1``).  The coefficient record's ``eigenvector`` already carries that
  factor (:mod:`shearband.theory.amplitude`: ``phi_rec = eps^(1/2) (1, i u_q, i w_q,
  theta_q)``), so ``amplitude_scaling="physical"`` (default) uses ``s = 1`` with the
  record; Eqs. (tdgl_nu)-(tdgl_th) as printed put ``Abarbar`` times the unit eigenvector
  (``"literal"``, ``s = eps^(-1/2)`` with the record), a factor the paper's ``a*_X`` may
  absorb.
* **theta.**  ``theta_0`` and ``theta_qc`` are the hydrodynamic temperature
  ``<|V|^2>`` of Eqs. (hy4), (chi) and Table I; the DEM's Eq. (cgtm) gives
  ``<|V|^2>/2`` (THEORY.md, second finding).  :func:`reconstruct_fields` returns the
  hydrodynamic theta unless ``theta_convention="cgtm"``, which halves it.
* **Eigenvector form.**  The coefficient record's ``eigenvector`` holds
  ``(nu_qc, u_qc, w_qc, theta_qc)`` of the paper's form (velocity entries multiplied by
  ``i`` here); ``eigenvector_form="full"`` takes the entries as the full components.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

DRIFTS = ("paper", "none", "kelvin")
AMPLITUDE_SCALINGS = ("physical", "literal")


def wavenumber(
    q_c: float, tau: float, drift: str = "paper", *, q_xi: float = 0.0, eps: float | None = None
) -> float:
    """``q_zeta(tau)`` of Eq. (Abarbar) (zeta units).

    Parameters
    ----------
    q_c : float
        Critical wavenumber in zeta units.
    tau : float
        Slow time.
    drift : {"paper", "none", "kelvin"}
        ``q_c - tau`` (printed), ``q_c``, or ``q_c - q_xi tau / eps``.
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
    """Factor ``s`` applied to ``Abarbar`` times the record's eigenvector (module docstring)."""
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
    """The full complex mode ``c_X`` of each field from a record's ``eigenvector``.

    ``form="paper"``: entries are ``(nu_qc, u_qc, w_qc, theta_qc)`` and
    ``c = (nu_qc, i u_qc, i w_qc, theta_qc)``; ``form="full"``: entries are ``c``.
    """
    if form not in ("paper", "full"):
        raise ValueError(f"eigenvector_form = {form!r} is not 'paper' or 'full'")
    c = {k: _complex(eigenvector[k]) for k in ("nu", "u", "w", "theta")}
    if form == "paper":
        c["u"] *= 1j
        c["w"] *= 1j
    return c


def project_amplitude(A: np.ndarray, xi_axis: int = 0) -> np.ndarray:
    """Zeta-projection ``Abarbar(zeta)`` of a hybrid amplitude ``A(xi, zeta)``: its xi-mean.

    The x-average of ``A phi e^{i q.z} + c.c.`` over a period keeps the xi-mean of the
    amplitude of the layering component; that is the projection used here.
    """
    A = np.asarray(A)
    return A.mean(axis=xi_axis) if A.ndim == 2 else A


def reconstruct_fields(
    abarbar: np.ndarray,
    zeta: np.ndarray,
    tau: float,
    coefficients: Mapping[str, Any],
    *,
    theta0: float,
    nu0: float | None = None,
    drift: str = "paper",
    amplitude_scaling: str = "physical",
    eigenvector_form: str = "paper",
    theta_convention: str = "hydro",
    q_xi: float = 0.0,
    fields: tuple[str, ...] = ("nu", "u", "w", "theta"),
) -> dict[str, np.ndarray]:
    """``phi_TDGL(zeta, tau) = phi_0 + phi_h``, Eqs. (tdgl_nu)-(tdgl_th).

    Parameters
    ----------
    abarbar : array (complex or real)
        Projected amplitude ``Abarbar(zeta, tau)`` at ``zeta`` (or a scalar).
    zeta : array
        Points in ``[-1, 1)`` (zeta = eps (y - L/2)).
    tau : float
        Slow time (enters ``q_zeta(tau)``).
    coefficients : mapping
        TDGL coefficient record (keys ``q_c``, ``eps``, ``nu0``, ``eigenvector``).
    theta0 : float
        Base temperature in the hydrodynamic convention ``<|V|^2>`` (paper units).
    nu0 : float, optional
        Base area fraction (default ``coefficients["nu0"]``).
    drift, amplitude_scaling, eigenvector_form, q_xi
        See the module docstring.
    theta_convention : {"hydro", "cgtm"}
        Return theta as ``<|V|^2>`` or as Eq. (cgtm)'s ``<|V|^2>/2``.
    fields : tuple of str
        Fields to return.

    Returns
    -------
    dict of str to ndarray
        Real profiles, velocities in ``U/2`` (``u`` includes the base ``zeta``).
    """
    zeta = np.asarray(zeta, dtype=float)
    eps = float(coefficients["eps"])
    nu0 = float(coefficients["nu0"]) if nu0 is None else float(nu0)
    q = wavenumber(float(coefficients["q_c"]), tau, drift, q_xi=q_xi, eps=eps)
    s = amplitude_scale(eps, amplitude_scaling)
    c = mode_vector(coefficients["eigenvector"], eigenvector_form)
    carrier = s * np.asarray(abarbar) * np.exp(1j * q * zeta)
    base = {"nu": nu0 + 0 * zeta, "u": zeta.copy(), "w": 0 * zeta, "theta": theta0 + 0 * zeta}
    out = {}
    for f in fields:
        if f not in base:
            raise ValueError(f"field {f!r} is not one of nu, u, w, theta")
        out[f] = base[f] + 2.0 * np.real(carrier * c[f])
    if "theta" in out:
        if theta_convention == "cgtm":
            out["theta"] = 0.5 * out["theta"]
        elif theta_convention != "hydro":
            raise ValueError(f"theta_convention = {theta_convention!r} is not 'hydro' or 'cgtm'")
    return out


def symmetrise(
    zeta: np.ndarray,
    values: np.ndarray,
    antisymmetric: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """(Anti)symmetrised half profile on ``0 < zeta < 1`` (Eqs. barnu-baruy).

    ``zeta`` must be a uniform periodic grid on ``[-1, 1)`` symmetric about 0 (cell
    centres ``-1 + (j + 1/2) h``, or nodes ``-1 + j h`` with an even count).  Returns
    the positive points and ``(X(zeta) +- X(-zeta)) / 2`` there.
    """
    zeta = np.asarray(zeta, dtype=float)
    values = np.asarray(values, dtype=float)
    idx = np.argsort(zeta)
    z, v = zeta[idx], values[idx]
    pos = z > 1e-12
    zp = z[pos]
    vm = np.interp(-zp, z, v, period=2.0)
    vp = v[pos]
    return zp, 0.5 * (vp - vm) if antisymmetric else 0.5 * (vp + vm)

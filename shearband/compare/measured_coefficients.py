r"""TDGL coefficients measured in the DEM, each entry with its value, error and source.

:func:`measured_coefficients` builds a :class:`~shearband.tdgl.TDGLCoefficients` of
Eq. (hybrid_GL3_red) for a box from DEM measurements, the rest from the theory:

* :math:`\sigma_c` **and** :math:`D` from the measured slow-branch rates of a spectrum
  (``shearband spectrum --out``) at two or more modes.  The rates, in units of the box's
  shear rate (:math:`s(k) = \text{rate}/\epsilon`, :math:`\epsilon = 2d/L`), are fitted by
  the conserved-mode form :math:`s(k) = -D_\text{eff} k^2 - B k^4 \,[- C k^6]`
  (:func:`~shearband.modes.dispersion_fit.fit_dispersion`, weighted by the stated errors).
  The TDGL's linear rate is the slow eigenvalue in the scaled units
  (:math:`\tau = \epsilon^2 t`, :math:`\zeta = \epsilon y`, the box's modes at
  :math:`q = \pi n`): :math:`\sigma(q) = \text{rate}(\epsilon q)/\epsilon^2 =
  s(\epsilon q)/\epsilon`, so at the critical mode :math:`k_c = 2 \pi n_c / L`

  .. math::

      \sigma_c = s(k_c)/\epsilon, \qquad
      D = -\tfrac{1}{2} \sigma''(q_c) = -\tfrac{\epsilon}{2} s''(k_c)
        = \epsilon (D_\text{eff} + 6 B k_c^2 + 15 C k_c^4),

  the definitions of the theory's record (:mod:`shearband.theory.amplitude`:
  :math:`\sigma_c = \operatorname{Re}\sigma(q_c)`, :math:`D = -\sigma''(q_c)/2`).  Both are
  linear in the fitted coefficients, so their errors (and their covariance) follow exactly
  from the fit's covariance.  The box of the coefficients may differ from the spectrum's:
  :math:`s(k)` at fixed :math:`k` does not depend on the box in the theory (the slow rate is
  proportional to the shear rate, :mod:`shearband.compare.stability_map`), and that is the
  assumption of such a transfer.
* :math:`\bar\beta` **from the second harmonic** when a ``shearband nonlinear`` file is given:
  the measured harmonic ratio :math:`H = a_2/a_1^2` is the expansion's
  :math:`\nu_0 h_{20,\nu}` (:mod:`shearband.compare.nonlinear`), and the expansion's cubic
  coefficient is linear in :math:`h_{20}`:
  :math:`\tilde\beta(\lambda) = \tilde\beta_0 + \lambda \tilde\beta_1` with :math:`h_{20}`
  scaled by :math:`\lambda` (``h20_scale`` of :func:`~shearband.theory.landau.landau_expansion`).
  The measured coefficient is the expansion's with :math:`\lambda = H_\text{DEM} /
  H_\text{theory}` (the shape of :math:`h_{20}` the theory's, its size the DEM's), at the
  coefficients' box; its error is :math:`|\tilde\beta_1| \, \delta\lambda / \epsilon`.
  Without the file, :math:`\bar\beta` is the theory's.
* :math:`\bar\gamma`, the eigenvector and :math:`q_c = \pi n_c` from the theory (the
  dissipation option named), :math:`\epsilon` from the box.

:func:`interpolate_coefficients` carries two such sets to an area fraction between theirs
(linear in :math:`\nu_0`, the errors of independent measurements combined).

The result (:class:`MeasuredCoefficients`) is written as JSON (``kind`` =
``"measured_tdgl_coefficients"``): ``coefficients`` is the record
:meth:`TDGLCoefficients.from_dict` reads, ``entries`` holds ``value``, ``err`` and
``source`` per entry.  Units: rates in :math:`1/(2d/U)`, ``k`` in :math:`1/d`,
:math:`\sigma_c` in :math:`1/\tau`, :math:`D` in :math:`\zeta^2/\tau`, :math:`\bar\beta` in
:math:`1/\tau` (amplitude :math:`\bar A` of the record).
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..io import read_json, write_json
from ..modes.dispersion_fit import DispersionFit, fit_dispersion
from ..tdgl.coefficients import TDGLCoefficients
from .measured_inputs import harmonic_records, slow_rates

__all__ = [
    "KIND",
    "Entry",
    "MeasuredCoefficients",
    "interpolate_coefficients",
    "linear_coefficients",
    "measured_coefficients",
    "read_measured",
]

#: The ``kind`` of a measured-coefficients file.
KIND = "measured_tdgl_coefficients"

#: The entries a measured set reports.
ENTRY_NAMES: tuple[str, ...] = ("sigma_c", "D", "beta_bar", "gamma_bar", "q_c", "eps")

UNITS: dict[str, str] = {
    "rate": "1/(2d/U)",
    "k": "1/d",
    "sigma_c": "1/tau",
    "D": "zeta^2/tau",
    "beta_bar": "1/tau (record amplitude A_bar)",
    "gamma_bar": "1/tau (record amplitude A_bar; enters as eps gamma_bar)",
    "q_c": "1/zeta",
    "eps": "1 (2d/L)",
    "harmonic_ratio": "1 (mode sums per particle)",
}


@dataclass(frozen=True)
class Entry:
    """One coefficient: value, standard error (0: exact or not measured) and its source."""

    value: float
    err: float
    source: str

    def to_dict(self) -> dict[str, Any]:
        """``value``, ``err``, ``source`` (JSON)."""
        return {"value": self.value, "err": self.err, "source": self.source}


@dataclass(frozen=True)
class MeasuredCoefficients:
    """A TDGL coefficient set whose every entry says where it came from.

    Attributes
    ----------
    coefficients : TDGLCoefficients
        The record the TDGL runs with (``source = "measured"``).
    entries : dict of str to Entry
        ``sigma_c``, ``D``, ``beta_bar``, ``gamma_bar``, ``q_c``, ``eps``.
    inputs : dict
        What was read: the fitted rates, the fit, the harmonic ratio and the theory's values
        beside them (JSON-safe).
    """

    coefficients: TDGLCoefficients
    entries: dict[str, Entry]
    inputs: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The JSON document (module docstring)."""
        return {
            "kind": KIND,
            "units": dict(UNITS),
            "entries": {k: e.to_dict() for k, e in self.entries.items()},
            "coefficients": self.coefficients.to_dict(),
            "inputs": self.inputs,
        }

    def write(self, path: str | os.PathLike) -> None:
        """Write :meth:`to_dict` atomically to ``path``."""
        write_json(path, self.to_dict())


def read_measured(path: str | os.PathLike) -> MeasuredCoefficients:
    """Read a file written by :meth:`MeasuredCoefficients.write` (``shearband coeffs
    --from-dem --out``).

    Parameters
    ----------
    path : str or os.PathLike
        The JSON file.

    Raises
    ------
    ValueError
        The file is not a measured-coefficients file (its ``kind``), or an entry lacks
        ``value``, ``err`` or ``source``, or its record is invalid.
    """
    data = read_json(path, "measured-coefficients file")
    where = f"measured-coefficients file {os.fspath(path)}"
    if not isinstance(data, Mapping) or data.get("kind") != KIND:
        kind = data.get("kind") if isinstance(data, Mapping) else type(data).__name__
        raise ValueError(f"{where}: kind = {kind!r} is not {KIND!r}")
    entries_in = data.get("entries")
    if not isinstance(entries_in, Mapping):
        raise ValueError(f"{where}: no 'entries' table")
    entries = {}
    for name in ENTRY_NAMES:
        e = entries_in.get(name)
        if not isinstance(e, Mapping) or not {"value", "err", "source"} <= set(e):
            raise ValueError(f"{where}: entry {name!r} lacks value, err or source")
        entries[name] = Entry(float(e["value"]), float(e["err"]), str(e["source"]))
    rec = data.get("coefficients")
    if not isinstance(rec, Mapping):
        raise ValueError(f"{where}: no 'coefficients' record")
    try:
        coeffs = TDGLCoefficients.from_dict(rec)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{where}: {exc}") from None
    return MeasuredCoefficients(coeffs, entries, dict(data.get("inputs") or {}))


# --------------------------------------------------------------------------------------
# assembling the set
# --------------------------------------------------------------------------------------
def _harmonic_scale(
    records: list[dict[str, Any]], dissipation: str
) -> tuple[float, float, dict[str, Any]]:
    """:math:`\\lambda = H_\\text{DEM}/H_\\text{theory}` and its error (inverse-variance mean of
    the records; the error scaled by :math:`\\sqrt{\\chi^2/\\text{dof}}` when that is > 1).
    """
    v = np.array([float(r["value"]) for r in records])
    e = np.array([float(r["err"]) for r in records])
    w = 1.0 / e**2
    h = float((w * v).sum() / w.sum())
    he = float(1.0 / math.sqrt(w.sum()))
    chi2 = float((w * (v - h) ** 2).sum())
    dof = len(v) - 1
    scale = math.sqrt(chi2 / dof) if dof > 0 and chi2 > dof else 1.0
    he *= scale
    h_th = float(records[0][f"theory_{dissipation}"])
    info = {
        "H": h,
        "H_err": he,
        "H_theory": h_th,
        "amplitudes": [r.get("amplitude") for r in records],
        "values": v.tolist(),
        "errs": e.tolist(),
        "chi2_dof": chi2 / dof if dof > 0 else None,
        "error_scale": scale,
    }
    return h / h_th, he / h_th, info


@functools.lru_cache(maxsize=32)
def _theory_parts(nu: float, e: float, box: float, n_c: int, dissipation: str) -> dict[str, Any]:
    """The theory's record at the box, and its cubic coefficient at two ``h20`` scales."""
    from ..theory.amplitude import compute_coefficients  # deferred: loads the theory
    from ..theory.base_state import BaseState  # deferred: loads the theory
    from ..theory.landau import landau_expansion  # deferred: loads the theory

    eps = 2.0 / box
    rec = compute_coefficients(nu, e, eps, dissipation=dissipation, kelvin=False)
    q = math.pi * n_c
    base = BaseState(nu, e, eps, dissipation)
    b0 = landau_expansion(base, q, n_harm=3, max_order=3, h20_scale=0.0).beta_t.real
    b1 = landau_expansion(base, q, n_harm=3, max_order=3, h20_scale=1.0).beta_t.real - b0
    return {"record": rec, "beta0": float(b0), "beta1": float(b1), "eps": eps, "q_c": q}


def _assemble(
    point: tuple[float, float, float],
    n_c: int,
    dissipation: str,
    sigma_c: Entry,
    D: Entry,
    lam: tuple[float, float, str] | None,
    inputs: dict[str, Any],
) -> MeasuredCoefficients:
    from ..theory.amplitude import classify_regime  # deferred: loads the theory

    nu, box, e = point
    th = _theory_parts(nu, e, box, n_c, dissipation)
    rec, eps = th["record"], th["eps"]
    if lam is None:
        beta = Entry(float(rec.beta_bar), 0.0, f"theory ({dissipation} dissipation)")
    else:
        value = (th["beta0"] + lam[0] * th["beta1"]) / eps
        beta = Entry(float(value), abs(th["beta1"]) * lam[1] / eps, lam[2])
    gamma = rec.gamma_bar
    entries = {
        "sigma_c": sigma_c,
        "D": D,
        "beta_bar": beta,
        "gamma_bar": Entry(
            math.nan if gamma is None else float(gamma), 0.0, f"theory ({dissipation} dissipation)"
        ),
        "q_c": Entry(th["q_c"], 0.0, f"box: pi n_c, n_c = {n_c}"),
        "eps": Entry(eps, 0.0, f"box: 2 d / L, L = {box:g} d"),
    }
    inputs = dict(inputs)
    inputs["theory"] = {
        "dissipation": dissipation,
        "sigma_c": float(rec.sigma_c),
        "D": float(rec.D),
        "beta_bar": float(rec.beta_bar),
        "beta_t_h20_parts": [th["beta0"], th["beta1"]],
    }
    inputs["point"] = {"area_fraction": nu, "box_length": box, "restitution": e}
    coeffs = TDGLCoefficients(
        sigma_c=sigma_c.value,
        D=D.value,
        beta_bar=beta.value,
        gamma_bar=gamma,
        eps=eps,
        q_c=th["q_c"],
        nu0=nu,
        restitution=e,
        regime=classify_regime(beta.value, gamma),
        eigenvector=rec.eigenvector,
        source="measured",
        dissipation=dissipation,
    )
    return MeasuredCoefficients(coeffs, entries, inputs)


def _linear_entries(fit: DispersionFit, eps: float, k_c: float) -> tuple[float, ...]:
    """:math:`\\sigma_c`, :math:`D`, their errors and covariance from the fit (module docstring)."""
    nt = fit.terms
    j = np.arange(1, nt + 1)
    coef = np.array([fit.d_eff, fit.b4] + ([fit.c6] if fit.c6 is not None else []))
    g_s = -(k_c ** (2 * j)) / eps
    g_d = eps * (2 * j) * (2 * j - 1) / 2.0 * k_c ** (2 * j - 2)
    cov = np.asarray(fit.covariance)
    s = float(g_s @ coef)
    d = float(g_d @ coef)
    return (
        s,
        d,
        math.sqrt(float(g_s @ cov @ g_s)),
        math.sqrt(float(g_d @ cov @ g_d)),
        float(g_s @ cov @ g_d),
    )


def linear_coefficients(
    spectrum: str | os.PathLike | Mapping[str, Any],
    *,
    box_length: float | None = None,
    mode: int = 1,
    method: str = "combined",
    terms: int | None = None,
) -> dict[str, Any]:
    r"""The measured :math:`\sigma_c` and :math:`D` alone (no theory; module docstring).

    Parameters
    ----------
    spectrum : path or mapping
        A ``shearband spectrum`` JSON (or its document).
    box_length : float, optional
        ``L`` in ``d`` of the coefficients' box (default: the spectrum's).
    mode : int
        The critical mode :math:`n_c \ge 1`.
    method : {"combined", "seeded", "fluctuation"}
        Which estimators' rates (:func:`slow_rates`).
    terms : {2, 3}, optional
        Terms of the fitted :math:`s(k)`.

    Returns
    -------
    dict
        ``sigma_c`` and ``D`` (:class:`Entry`), ``point`` (area fraction, box length of the
        coefficients, restitution), ``spectrum_box`` (``L`` of the spectrum), ``where``
        (the spectrum's name) and ``inputs`` (the rates, the fit, the covariance).
    """
    if isinstance(mode, bool) or not isinstance(mode, (int, np.integer)) or mode < 1:
        raise ValueError(f"mode = {mode!r} is outside the valid range [1, inf) (an integer)")
    s_where = "spectrum" if isinstance(spectrum, Mapping) else f"spectrum file {spectrum}"
    s_data = spectrum if isinstance(spectrum, Mapping) else read_json(spectrum, "spectrum file")
    rates = slow_rates(s_data, method, s_where)
    nu, box0, e = rates["area_fraction"], rates["box_length"], rates["restitution"]
    box = box0 if box_length is None else float(box_length)
    if not (math.isfinite(box) and box > 0):
        raise ValueError(f"box_length = {box_length!r} is outside the valid range (0, inf)")
    eps0, eps = 2.0 / box0, 2.0 / box
    k = np.asarray(rates["k"])
    fit = fit_dispersion(
        k, np.asarray(rates["rate"]) / eps0, np.asarray(rates["rate_err"]) / eps0, terms=terms
    )
    k_c = 2.0 * math.pi * mode / box
    s, d, s_err, d_err, cov_sd = _linear_entries(fit, eps, k_c)
    # a fit rejected by its chi^2 has errors too small for its scatter: scaled up by
    # sqrt(chi^2/dof) (never down), as for the harmonic ratios
    fit_scale = math.sqrt(fit.chi2_dof) if fit.dof > 0 and fit.chi2_dof > 1 else 1.0
    s_err, d_err, cov_sd = s_err * fit_scale, d_err * fit_scale, cov_sd * fit_scale**2
    if d < 0:
        raise ValueError(
            f"the measured D = {d:.4g} +- {d_err:.2g} is negative (the TDGL with it is "
            f"ill-posed); the spectrum {s_where} does not give a TDGL at n_c = {mode}"
        )
    law = "-D_eff k^2 - B k^4" + (" - C k^6" if fit.terms == 3 else "")
    fitted = (
        f"DEM: slow-branch rates of {s_where} at modes {rates['modes']} "
        f"({', '.join(rates['methods'])}), s(k) = rate/eps = {law} fitted "
        f"(chi^2/dof = {fit.chi2_dof:.3g}; errors x {fit_scale:.3g})"
    )
    moved = "" if box == box0 else f"; moved from L = {box0:g} d to L = {box:g} d at fixed k"
    sigma_c = Entry(s, s_err, f"{fitted}, s(k_c)/eps at k_c = 2 pi {mode}/L{moved}")
    D = Entry(d, d_err, f"{fitted}, -eps s''(k_c)/2{moved}")
    inputs: dict[str, Any] = {
        "spectrum": {k_: v for k_, v in rates.items()},
        "dispersion_fit": fit.to_dict(),
        "cov_sigma_c_D": cov_sd,
        "error_scale": fit_scale,
    }
    return {
        "sigma_c": sigma_c,
        "D": D,
        "point": (nu, box, e),
        "spectrum_box": box0,
        "where": s_where,
        "moved": moved,
        "inputs": inputs,
    }


def measured_coefficients(
    spectrum: str | os.PathLike | Mapping[str, Any],
    nonlinear: str | os.PathLike | Mapping[str, Any] | None = None,
    *,
    box_length: float | None = None,
    mode: int = 1,
    dissipation: str = "enskog",
    method: str = "combined",
    terms: int | None = None,
) -> MeasuredCoefficients:
    r"""The TDGL coefficients measured in the DEM (module docstring).

    Parameters
    ----------
    spectrum : path or mapping
        A ``shearband spectrum`` JSON (or its document): slow-branch rates at two or more
        modes.
    nonlinear : path or mapping, optional
        A ``shearband nonlinear`` JSON (or the power file of docs/nonlinear.md) with the
        harmonic ratio at the spectrum's area fraction and box; then :math:`\bar\beta` is
        measured, else the theory's.
    box_length : float, optional
        ``L`` in ``d`` of the box the coefficients are for (default: the spectrum's).
    mode : int
        The critical mode :math:`n_c \ge 1` (:math:`q_c = \pi n_c`).
    dissipation : {"enskog", "paper"}
        The theory's option for the entries not measured.
    method : {"combined", "seeded", "fluctuation"}
        Which estimators' rates (:func:`slow_rates`).
    terms : {2, 3}, optional
        Terms of the fitted :math:`s(k)` (default: 2, or 3 when 2 are rejected,
        :func:`~shearband.modes.dispersion_fit.fit_dispersion`).

    Returns
    -------
    MeasuredCoefficients

    Raises
    ------
    ValueError
        A file of the wrong kind, fewer than two modes, no harmonic ratio at the spectrum's
        point, a bad option, or a measured :math:`D < 0` (the TDGL is then ill-posed).
    """
    if dissipation not in ("enskog", "paper"):
        raise ValueError(f"dissipation = {dissipation!r} is not one of 'enskog', 'paper'")
    lin = linear_coefficients(
        spectrum, box_length=box_length, mode=mode, method=method, terms=terms
    )
    nu = lin["point"][0]
    box0, moved, inputs = lin["spectrum_box"], lin["moved"], lin["inputs"]
    lam = None
    if nonlinear is not None:
        n_where = "nonlinear" if isinstance(nonlinear, Mapping) else f"nonlinear file {nonlinear}"
        n_data = (
            nonlinear if isinstance(nonlinear, Mapping) else read_json(nonlinear, "nonlinear file")
        )
        recs = harmonic_records(n_data, nu, box0, n_where)
        scale, scale_err, info = _harmonic_scale(recs, dissipation)
        inputs["harmonic_ratio"] = info
        lam = (
            scale,
            scale_err,
            f"theory ({dissipation} dissipation) with h20 scaled by H_DEM/H_theory = "
            f"{scale:.4g} +- {scale_err:.2g} (H = {info['H']:.4g} +- {info['H_err']:.2g} of "
            f"{n_where} at nu_0 = {nu:g}, L = {box0:g} d){moved}",
        )
        inputs["harmonic_scale"] = {"value": scale, "err": scale_err}
    return _assemble(lin["point"], mode, dissipation, lin["sigma_c"], lin["D"], lam, inputs)


def interpolate_coefficients(
    low: MeasuredCoefficients, high: MeasuredCoefficients, area_fraction: float
) -> MeasuredCoefficients:
    r"""Measured coefficients at an area fraction between two measured sets, same box.

    :math:`\sigma_c`, :math:`D` and the harmonic scale :math:`\lambda` (when both sets have
    one) are interpolated linearly in :math:`\nu_0`, with the errors of two independent
    measurements (:math:`w_a^2 \delta_a^2 + w_b^2 \delta_b^2`); :math:`\bar\beta` is then the
    theory's at ``area_fraction`` with that :math:`\lambda`, the rest the theory's there.

    Parameters
    ----------
    low, high : MeasuredCoefficients
        Two sets of one box and dissipation option, at different area fractions.
    area_fraction : float
        :math:`\nu_0` between theirs.

    Returns
    -------
    MeasuredCoefficients
    """
    a, b = low.coefficients, high.coefficients
    if not (a.nu0 is not None and b.nu0 is not None and a.nu0 != b.nu0):
        raise ValueError("the two sets must be of different area fractions")
    if not math.isclose(a.eps, b.eps, rel_tol=1e-9) or a.dissipation != b.dissipation:
        raise ValueError(
            f"the two sets must share box and dissipation: eps {a.eps:.6g}, {b.eps:.6g}; "
            f"{a.dissipation}, {b.dissipation}"
        )
    lo, hi = sorted((float(a.nu0), float(b.nu0)))
    if not lo <= area_fraction <= hi:
        raise ValueError(
            f"area_fraction = {area_fraction!r} is outside the valid range [{lo}, {hi}]"
        )
    wb = (area_fraction - float(a.nu0)) / (float(b.nu0) - float(a.nu0))
    wa = 1.0 - wb

    def mix(x: Entry, y: Entry) -> tuple[float, float]:
        return wa * x.value + wb * y.value, math.hypot(wa * x.err, wb * y.err)

    how = (
        f"interpolated linearly in nu_0 between {a.nu0:g} and {b.nu0:g} "
        f"(weights {wa:.3g}, {wb:.3g})"
    )
    s, se = mix(low.entries["sigma_c"], high.entries["sigma_c"])
    d, de = mix(low.entries["D"], high.entries["D"])
    lam = None
    la, lb = low.inputs.get("harmonic_scale"), high.inputs.get("harmonic_scale")
    if la and lb:
        lv = wa * la["value"] + wb * lb["value"]
        le = math.hypot(wa * la["err"], wb * lb["err"])
        lam = (
            lv,
            le,
            f"theory ({a.dissipation} dissipation) with h20 scaled by {lv:.4g} +- {le:.2g}, {how}",
        )
    inputs: dict[str, Any] = {"low": low.inputs, "high": high.inputs, "weights": [wa, wb]}
    inputs["harmonic_scale"] = None if lam is None else {"value": lam[0], "err": lam[1]}
    return _assemble(
        (float(area_fraction), 2.0 / a.eps, float(a.restitution or b.restitution or math.nan)),
        round(float(a.q_c or math.pi) / math.pi),
        str(a.dissipation),
        Entry(s, se, f"DEM sigma_c {how}"),
        Entry(d, de, f"DEM D {how}"),
        lam,
        inputs,
    )

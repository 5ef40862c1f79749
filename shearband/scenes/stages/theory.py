"""The TDGL coefficient sources: ``theory``, ``calibrate`` (fit to the DEM) and ``explicit``.

Each writes a coefficient record (the JSON form that
:meth:`shearband.tdgl.TDGLCoefficients.from_dict` reads, kept as written in the report):

* ``theory``: :func:`shearband.theory.amplitude.compute_coefficients` (weakly nonlinear
  analysis of the stated model) and the layering spectrum for the figure;
* ``calibrate``: :func:`shearband.compare.calibrate_amplitude` fits the named coefficients
  to the DEM's band-mode history, the others fixed at the theory's values;
* ``explicit``: the scene's ``[tdgl.explicit]`` table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...io import write_json
from ..results import CTX, Config, Inputs, StageContext, StageOutput
from .coefficients import coefficients_of

__all__ = [
    "CoefficientSource",
    "SPECTRUM_Q",
    "TheoryOutput",
    "calibrate_stage",
    "explicit_stage",
    "theory_stage",
]

#: Wavenumbers of the layering spectrum shown in the spectrum figure (zeta units).
SPECTRUM_Q = (0.05, 8 * math.pi, 240)

#: Field order of an explicit eigenvector.
FIELDS = ("nu", "u", "w", "theta")


@dataclass(frozen=True)
class CoefficientSource(StageOutput):
    """A coefficient record (None if the source gave none, with the reason in ``skipped``).

    ``calibration`` is the calibration's summary (:meth:`Calibration.to_dict`) for the
    ``calibrate`` stage.
    """

    record: dict[str, Any] | None
    skipped: str | None = None
    calibration: dict[str, Any] | None = None


@dataclass(frozen=True)
class TheoryOutput(CoefficientSource):
    """The theory's coefficient record, its extras (base temperatures...) and spectrum.

    Attributes
    ----------
    extras : dict
        ``theta0`` (hydrodynamic ``<|V|^2>`` of the scene's dissipation option),
        ``theta0_<other option>``, ``dissipation`` and other scalars of the analysis.
    spectrum_file : Path or None
        ``spectrum.npz``: wavenumbers ``q`` and the layering growth rates ``sigma(q)``.
    """

    extras: dict[str, Any] | None = None
    spectrum_file: Path | None = None

    @property
    def theta0(self) -> float:
        """Hydrodynamic base temperature ``<|V|^2>`` of the theory (paper units)."""
        return float((self.extras or {})["theta0"])

    def theta0_by_dissipation(self) -> dict[str, float | None]:
        """``theta_0`` of both dissipation options, the scene's first."""
        ex = dict(self.extras or {})
        own = ex.get("dissipation") or "paper"
        out = {own: ex.get("theta0")}
        out.update({k[7:]: v for k, v in ex.items() if k.startswith("theta0_")})
        return out

    def spectrum(self) -> tuple[np.ndarray, np.ndarray]:
        """``(q, sigma)``: the layering spectrum (complex growth rates per branch)."""
        if self.spectrum_file is None:
            raise ValueError("this theory result has no spectrum")
        with np.load(self.spectrum_file) as s:
            return s["q"], s["sigma"]


def theory_stage(cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> TheoryOutput:
    """Coefficients, base temperatures and layering spectrum of the stated model."""
    from ...io import atomic_output
    from ...theory.amplitude import compute_coefficients
    from ...theory.base_state import BaseState
    from ...theory.linear import layering_spectrum

    rec = compute_coefficients(
        cfg["nu0"], cfg["restitution"], cfg["eps"], dissipation=cfg["dissipation"]
    )
    full = rec.to_dict()
    write_json(wd / "coefficients.json", rec.to_tdgl_dict())
    base = BaseState(cfg["nu0"], cfg["restitution"], cfg["eps"], cfg["dissipation"])
    q = np.linspace(*SPECTRUM_Q)
    with atomic_output(wd / "spectrum.npz") as tmp, open(tmp, "wb") as fh:
        np.savez(fh, q=q, sigma=layering_spectrum(base, q))
    other = "enskog" if cfg["dissipation"] == "paper" else "paper"
    theta_other = BaseState(cfg["nu0"], cfg["restitution"], cfg["eps"], other).theta0
    keys = ("theta0", "beta_t", "gamma_t", "mode_number", "sigma_c_imag", "linearly_stable")
    extras = {k: full.get(k) for k in keys}
    extras[f"theta0_{other}"] = float(theta_other)
    extras["dissipation"] = cfg["dissipation"]
    return TheoryOutput(record=rec.to_tdgl_dict(), extras=extras, spectrum_file=wd / "spectrum.npz")


def calibrate_stage(
    cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> CoefficientSource:
    """Fit the TDGL coefficients named in ``cfg["fit"]`` to the DEM band-mode history."""
    from ...compare.amplitude import carrier_mode, density_scale
    from ...compare.calibration import calibrate_amplitude
    from ...theory.amplitude import classify_regime

    theory = inputs["theory"].value.record
    history = inputs["history"].value.history
    keep = history.tau >= cfg["start_tau"] - 1e-12
    taus, modes = history.tau[keep], history.modes[keep, : cfg["modes"] + 1]
    fixed = {k: theory[k] for k in ("sigma_c", "D", "beta_bar")}
    fixed["gamma_bar"] = theory["gamma_bar"] if cfg["order"] == 5 else None
    start = dict(fixed)
    start["D"] = max(float(start["D"]), 1e-3)
    try:
        coeffs = coefficients_of(theory)[0]
        mb = carrier_mode(coeffs)
        n_grid = max(16, 2 * (cfg["modes"] + mb) + 2)
        cal = calibrate_amplitude(
            taus,
            modes,
            carrier_mode=mb,
            scale=density_scale(coeffs, cfg["amplitude_scaling"]),
            fit=cfg["fit"],
            fixed=fixed,
            initial=start,
            eps=coeffs.eps,
            n_grid=n_grid,
            fit_initial=cfg["fit_initial"],
        )
    except ValueError as exc:
        return CoefficientSource(None, skipped=f"calibration failed: {exc}")
    record = dict(theory)
    record.update({k: cal.values[k] for k in cfg["fit"]})
    record["source"] = "calibrated"
    record["regime"] = classify_regime(record["beta_bar"], record["gamma_bar"])
    write_json(wd / "coefficients.json", record)
    return CoefficientSource(record, calibration=cal.to_dict())


def explicit_stage(
    cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> CoefficientSource:
    """The scene's own coefficients (``[tdgl.explicit]``) as a record."""
    from ...theory.amplitude import classify_regime

    ex = cfg["explicit"]
    eps = cfg["eps"]
    vec = ex["eigenvector"] or [1.0, 0.0, 0.0, 0.0]
    record = {
        "sigma_c": ex["sigma_c"],
        "q_c": ex["q_c"],
        "D": ex["D"],
        "beta_bar": ex["beta_bar"],
        "gamma_bar": ex["gamma_bar"],
        "eps": eps,
        "nu0": cfg["nu0"],
        "restitution": cfg["restitution"],
        "regime": classify_regime(ex["beta_bar"], ex["gamma_bar"]),
        "tau_table": [],
        "D1_table": [],
        "D2_table": [],
        "eigenvector": {k: [math.sqrt(eps) * v, 0.0] for k, v in zip(FIELDS, vec, strict=True)},
        "source": "user",
        "dissipation": None,
    }
    return CoefficientSource(record)

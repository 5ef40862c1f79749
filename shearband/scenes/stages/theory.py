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

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from ...docstrings import fill_in_docstring
from ...io import write_json
from ..results import CTX, Inputs, StageContext, StageOutput, input_value
from ..rheology_file import file_digest
from ..sections import ExplicitSection
from .history import HistoryOutput

if TYPE_CHECKING:
    from collections.abc import Sequence

    from ...tdgl.coefficients import TDGLCoefficients
    from ..loader import Scene

__all__ = [
    "SPECTRUM_Q",
    "CalibrateConfig",
    "CoefficientSource",
    "ExplicitConfig",
    "MeasuredConfig",
    "TheoryConfig",
    "TheoryOutput",
    "calibrate_stage",
    "explicit_stage",
    "measured_stage",
    "theory_stage",
]

#: Wavenumbers of the layering spectrum shown in the spectrum figure (zeta units).
SPECTRUM_Q = (0.05, 8 * math.pi, 240)

#: Field order of an explicit eigenvector.
FIELDS = ("nu", "u", "w", "theta")


@dataclass(frozen=True)
class TheoryConfig:
    r"""The stated model: dissipation option, ``nu_0``, restitution ``e`` and :math:`\epsilon =
    2d/L`.
    """

    dissipation: str
    nu0: float
    restitution: float
    eps: float

    @classmethod
    def from_scene(cls, scene: Scene) -> TheoryConfig:
        """``theory.dissipation`` at the scene's box and contact law."""
        box = scene.box()
        return cls(
            scene.theory.dissipation, box.area_fraction, scene.contact_law().restitution, box.eps
        )


@dataclass(frozen=True)
class CalibrateConfig:
    """The fit of ``[calibration]``, the equation's ``order`` and the amplitude scaling."""

    order: int
    amplitude_scaling: str
    fit: tuple[str, ...]
    start_tau: float
    modes: int
    fit_initial: bool
    prior_width: float

    @classmethod
    def from_scene(cls, scene: Scene) -> CalibrateConfig:
        """``[calibration]`` with ``tdgl.order`` and ``compare.amplitude_scaling``."""
        cal = scene.calibration
        return cls(
            order=scene.tdgl.order,
            amplitude_scaling=scene.compare.amplitude_scaling,
            fit=cal.fit,
            start_tau=cal.start_tau,
            modes=cal.modes,
            fit_initial=cal.fit_initial,
            prior_width=cal.prior_width,
        )


@dataclass(frozen=True)
class ExplicitConfig:
    """The scene's ``[tdgl.explicit]`` and its ``nu_0``, restitution and ``eps``."""

    explicit: ExplicitSection
    nu0: float
    restitution: float
    eps: float

    @classmethod
    def from_scene(cls, scene: Scene) -> ExplicitConfig:
        """``[tdgl.explicit]`` at the scene's box and contact law."""
        box = scene.box()
        e = scene.contact_law().restitution
        return cls(scene.tdgl.explicit, box.area_fraction, e, box.eps)


@dataclass(frozen=True)
class CoefficientSource(StageOutput):
    """A coefficient record (None if the source gave none, with the reason in ``skipped``).

    ``calibration`` is the calibration's summary (:meth:`Calibration.to_dict`) for the
    ``calibrate`` stage.
    """

    record: dict[str, Any] | None
    skipped: str | None = None
    calibration: dict[str, Any] | None = None

    @functools.cached_property
    def coefficients(self) -> TDGLCoefficients:
        """The coefficients of :attr:`record`, built once
        (:func:`~shearband.tdgl.records.coefficients_of_record`).

        Raises
        ------
        ValueError
            If the source gave no record, or its record is not valid.
        """
        if self.record is None:
            raise ValueError(f"no coefficient record: {self.skipped}")
        from ...tdgl.records import coefficients_of_record  # deferred: py-pde loads on use

        return coefficients_of_record(self.record)[0]


@dataclass(frozen=True)
class TheoryOutput(CoefficientSource):
    r"""The theory's coefficient record, its extras (base temperatures...) and spectrum.

    Attributes
    ----------
    extras : dict
        ``theta0`` (hydrodynamic :math:`\langle \lvert V\rvert ^2 \rangle` of the scene's
        dissipation option), ``theta0_<other option>``, ``dissipation`` and other scalars of the
        analysis.
    spectrum_file : Path or None
        ``spectrum.npz``: wavenumbers ``q``, the layering growth rates :math:`\sigma(q)` and those
        of the other dissipation option (``sigma_<option>``).
    """

    extras: dict[str, Any] | None = None
    spectrum_file: Path | None = None

    @property
    def theta0(self) -> float:
        r"""Hydrodynamic base temperature :math:`\langle \lvert V\rvert ^2 \rangle` of the theory
        (paper units).
        """
        return float((self.extras or {})["theta0"])

    @property
    def theta0_cg(self) -> float:
        r"""The same temperature as Eq. (cgtm), :math:`\langle \lvert V\rvert ^2 \rangle /2`
        (:attr:`shearband.theory.base_state.BaseState.theta0_cg`).
        """
        return float((self.extras or {})["theta_cgtm"])

    def theta0_by_dissipation(self) -> dict[str, float | None]:
        """``theta_0`` of both dissipation options, the scene's first."""
        ex = dict(self.extras or {})
        own = ex.get("dissipation") or "paper"
        out = {own: ex.get("theta0")}
        out.update({k[7:]: v for k, v in ex.items() if k.startswith("theta0_")})
        return out

    def other_spectra(self) -> dict[str, np.ndarray]:
        """The layering spectra of the other dissipation option(s), by option (may be empty)."""
        if self.spectrum_file is None:
            return {}
        with np.load(self.spectrum_file) as s:
            return {k[6:]: s[k] for k in s.files if k.startswith("sigma_")}

    def spectrum(self) -> tuple[np.ndarray, np.ndarray]:
        r""":math:`(q, \sigma)`: the layering spectrum (complex growth rates per branch)."""
        if self.spectrum_file is None:
            raise ValueError("this theory result has no spectrum")
        with np.load(self.spectrum_file) as s:
            return s["q"], s["sigma"]


@fill_in_docstring
def theory_stage(
    cfg: TheoryConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> TheoryOutput:
    r"""Coefficients, base temperatures and layering spectrum of the stated model.

    The record of the scene's dissipation option drives the TDGL; the other option's
    coefficients are computed too (``extras["by_dissipation"]``), so that the report can
    lay the DEM beside both.

    Parameters
    ----------
    cfg : TheoryConfig
        The dissipation option, :math:`\nu_0`, :math:`e` and :math:`\epsilon`.
    inputs : Inputs
        None used.
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...io import atomic_output
    from ...theory.amplitude import compute_coefficients
    from ...theory.base_state import BaseState
    from ...theory.linear import layering_spectrum

    own = cfg.dissipation
    other = "enskog" if own == "paper" else "paper"
    records = {
        d: compute_coefficients(cfg.nu0, cfg.restitution, cfg.eps, dissipation=d)
        for d in (own, other)
    }
    rec = records[own]
    full = rec.to_dict()
    write_json(wd / "coefficients.json", rec.to_tdgl_dict())
    base = BaseState(cfg.nu0, cfg.restitution, cfg.eps, own)
    q = np.linspace(*SPECTRUM_Q)
    other_base = BaseState(cfg.nu0, cfg.restitution, cfg.eps, other)
    with atomic_output(wd / "spectrum.npz") as tmp, open(tmp, "wb") as fh:
        arrays = {"q": q, "sigma": layering_spectrum(base, q)}
        arrays[f"sigma_{other}"] = layering_spectrum(other_base, q)
        np.savez(fh, **arrays)  # type: ignore[arg-type]  # numpy's stub types **kwds loosely
    keys = ("theta0", "beta_t", "gamma_t", "mode_number", "sigma_c_imag", "linearly_stable")
    extras = {k: full.get(k) for k in keys}
    extras["theta_cgtm"] = base.theta0_cg  # Eq. (cgtm): <|V|^2>/2
    extras[f"theta0_{other}"] = float(records[other].to_dict()["theta0"])
    extras["dissipation"] = own
    summary = ("sigma_c", "q_c", "D", "beta_bar", "gamma_bar", "regime")
    extras["by_dissipation"] = {
        d: {
            **{k: r.to_tdgl_dict().get(k) for k in summary},
            "theta0": float(r.to_dict()["theta0"]),
        }
        for d, r in records.items()
    }
    return TheoryOutput(record=rec.to_tdgl_dict(), extras=extras, spectrum_file=wd / "spectrum.npz")


@fill_in_docstring
def calibrate_stage(
    cfg: CalibrateConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> CoefficientSource:
    r"""Fit the TDGL coefficients of ``cfg.fit`` that the DEM band-mode history determines.

    :func:`shearband.compare.calibration.calibrate_determined` with a Gaussian prior about the
    theory values of relative width ``cfg.prior_width`` and, with replicas, the noise of
    every mode from their scatter.  Undetermined coefficients stay at their theory values; a
    fit that does not converge, or determines nothing, gives no coefficient set (the TDGL of
    this source does not run, and the stage says why).

    Parameters
    ----------
    cfg : CalibrateConfig
        The fitted coefficients, the prior width and the fit window (:math:`\tau`).
    inputs : Inputs
        ``theory`` and ``history``.
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...compare.amplitude import carrier_mode, density_scale
    from ...compare.calibration import Prior, calibrate_determined
    from ...theory.amplitude import classify_regime

    source = input_value(inputs, "theory", TheoryOutput)
    theory = source.record
    if theory is None:
        raise RuntimeError("the theory stage gave no coefficient record")
    history = input_value(inputs, "history", HistoryOutput).history
    keep = history.tau >= cfg.start_tau - 1e-12
    first = int(np.argmax(keep))
    taus, modes = history.tau[keep], history.modes[keep, : cfg.modes + 1]
    noise = history.mode_noise(first)
    if noise is not None:
        noise = noise[: cfg.modes][None, None, :]
    names = ("sigma_c", "D", "beta_bar", "gamma_bar")
    centre = {k: theory[k] for k in names}
    if cfg.order != 5:
        centre["gamma_bar"] = None
    fit = [k for k in cfg.fit if centre.get(k) is not None]
    try:
        coeffs = source.coefficients
        mb = carrier_mode(coeffs)
        n_grid = max(16, 2 * (cfg.modes + mb) + 2)
        cal = calibrate_determined(
            cast("Sequence[float]", taus),
            modes,
            fit=fit,
            theory=centre,
            prior=Prior.relative({k: centre[k] for k in fit}, cfg.prior_width),
            carrier_mode=mb,
            scale=density_scale(coeffs, cfg.amplitude_scaling),
            noise=noise,
            eps=coeffs.eps,
            n_grid=n_grid,
            fit_initial=cfg.fit_initial,
        )
    except ValueError as exc:
        why = f"not calibrated: {exc}"
        ctx.say(why)
        return CoefficientSource(None, skipped=why)
    summary = cal.to_dict()
    if not cal.success:
        why = (
            f"not calibrated: the fit did not converge ({cal.message})"
            if not cal.converged
            else "not calibrated: the DEM history determines none of " + ", ".join(fit)
        )
        ctx.say(why)
        return CoefficientSource(None, skipped=why, calibration=summary)
    record = dict(theory)
    record.update({k: cal.values[k] for k in cal.fitted})
    record["source"] = "calibrated"
    record["regime"] = classify_regime(record["beta_bar"], record["gamma_bar"])
    if cal.undetermined:
        why = "; ".join(f"{k}: {cal.reasons.get(k, 'not determined')}" for k in cal.undetermined)
        ctx.say(
            f"calibration: fitted {', '.join(cal.fitted)}; the theory values of "
            f"{', '.join(cal.undetermined)} are kept, not determined by the data ({why})"
        )
    write_json(wd / "coefficients.json", record)
    return CoefficientSource(record, calibration=summary)


@fill_in_docstring
def explicit_stage(
    cfg: ExplicitConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> CoefficientSource:
    """The scene's own coefficients (``[tdgl.explicit]``) as a record.

    Parameters
    ----------
    cfg : ExplicitConfig
        The scene's ``[tdgl.explicit]`` values.
    inputs : Inputs
        None used.
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...theory.amplitude import classify_regime, record_eigenvector

    ex = cfg.explicit
    eps = cfg.eps
    if ex.beta_bar is None:  # the loader requires it when "explicit" is a source
        return CoefficientSource(None, skipped="no coefficients in [tdgl.explicit]")
    unit = dict(zip(FIELDS, ex.eigenvector or [1.0, 0.0, 0.0, 0.0], strict=True))
    record: dict[str, Any] = {
        "sigma_c": ex.sigma_c,
        "q_c": ex.q_c,
        "D": ex.D,
        "beta_bar": ex.beta_bar,
        "gamma_bar": ex.gamma_bar,
        "eps": eps,
        "nu0": cfg.nu0,
        "restitution": cfg.restitution,
        "regime": classify_regime(ex.beta_bar, ex.gamma_bar),
        "tau_table": [],
        "D1_table": [],
        "D2_table": [],
        "eigenvector": {
            k: [complex(v).real, 0.0] for k, v in record_eigenvector(unit, eps).items()
        },
        "source": "user",
        "dissipation": None,
    }
    return CoefficientSource(record)


@dataclass(frozen=True)
class MeasuredConfig:
    """The scene's ``tdgl.measured`` file: its path and SHA-256 (an edited file reruns)."""

    path: str
    sha256: str

    @classmethod
    def from_scene(cls, scene: Scene) -> MeasuredConfig | None:
        """The measured coefficients of the scene (None: it names none)."""
        path = scene.measured_path()
        if path is None:
            return None
        return cls(str(path), file_digest(path))


@fill_in_docstring
def measured_stage(
    cfg: MeasuredConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> CoefficientSource:
    """The TDGL coefficients measured in the DEM (``tdgl.measured``) as a record.

    The file (``shearband coeffs --from-dem ... --out``,
    :mod:`shearband.compare.measured_coefficients`) was checked by the loader; its record
    is used as it is, and its entries (value, error, source) are kept beside it.

    Parameters
    ----------
    cfg : MeasuredConfig
        The file and its digest.
    inputs : Inputs
        None used.
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...compare.measured_coefficients import read_measured  # deferred: loads the TDGL

    m = read_measured(cfg.path)
    record = m.coefficients.to_dict()
    record["entries"] = {k: e.to_dict() for k, e in m.entries.items()}
    write_json(wd / "coefficients.json", record)
    return CoefficientSource(record)

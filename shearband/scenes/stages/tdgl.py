r"""The TDGL stages: ``tdgl_<source>`` (the hybrid TDGL run) and ``reconstruction_<source>``.

``tdgl_<source>`` runs Eq. (hybrid_GL3_red) or (hybrid_GL5_red) with the coefficients of one
source, started from the DEM's band (demodulated from the density modes of its first snapshot
group) or from noise, and stores two py-pde storage files:

* ``projections.h5``: :math:`\bar{\bar{A}}(\zeta, \tau)` (Eq. Abarbar, the xi-mean of the
  amplitude), a complex ``ScalarField`` on the zeta grid :math:`[-1, 1)` at ``projections`` times;
* ``snapshots.h5``: the amplitude :math:`A(\xi, \zeta)` at the compare times.

``reconstruction_<source>`` turns the projections into :math:`\phi_{\mathrm{TDGL}}(\zeta, \tau)`,
Eqs. (tdgl_nu)-(tdgl_th) (``reconstruction.h5``: nu, u, w, theta on the zeta grid, theta in the Eq.
(cgtm) convention).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..results import CTX, Inputs, StageContext, StageOutput, input_value
from ..storage import UNITS, FieldSeries, read_fields, write_fields
from ..values import SceneError
from .history import HistoryOutput
from .outputs import HISTORY_MODES, CoarseOutput
from .theory import CoefficientSource, TheoryOutput

if TYPE_CHECKING:
    from ...tdgl.coefficients import TDGLCoefficients
    from ..loader import Scene

__all__ = [
    "COEFFICIENT_STAGES",
    "ReconstructionConfig",
    "ReconstructionOutput",
    "TDGLConfig",
    "TDGLOutput",
    "reconstruction_stage",
    "tdgl_stage",
]


#: The stage that gives the coefficients of each source (``tdgl.sources``).
COEFFICIENT_STAGES = {
    "theory": "theory",
    "calibrated": "calibrate",
    "explicit": "explicit",
    "measured": "measured",
}


@dataclass(frozen=True)
class TDGLConfig:
    r"""One TDGL run: its coefficient stage, the equation, grid, steps, start and records.

    ``dt``, ``until_tau`` and ``snapshot_taus`` in ``tau``; ``grid`` the cells
    :math:`(n_\xi, n_\zeta)`; ``projections`` the number of stored ``Abarbar`` times;
    ``band_mode`` and ``modes`` the band mode and the highest density mode of the TDGL's
    band history (the DEM's, :class:`~.dem.HistoryConfig`).
    """

    coefficients_stage: str
    order: int
    dt: float
    initial: str
    noise: float
    seed: int
    projections: int
    grid: tuple[int, ...]
    until_tau: float
    snapshot_taus: tuple[float, ...]
    amplitude_scaling: str
    band_mode: int
    modes: int

    @classmethod
    def from_scene(cls, scene: Scene, source: str) -> TDGLConfig:
        """The run of coefficient source ``source`` of ``tdgl.sources``.

        Parameters
        ----------
        scene : Scene
            The validated scene.
        source : str
            One of ``tdgl.sources``.

        Raises
        ------
        SceneError
            If ``tdgl.dt`` steps past the times the run records.
        """
        from ...tdgl.run import check_dt_resolves  # deferred: py-pde loads on use

        t = scene.tdgl
        until = scene.tdgl_until_tau()
        try:
            check_dt_resolves(t.dt, 0.0, until, np.linspace(0.0, until, t.projections), name="")
        except ValueError as exc:
            raise SceneError(str(exc).lstrip(), "tdgl.dt", scene.path) from None
        return cls(
            coefficients_stage=COEFFICIENT_STAGES[source],
            order=t.order,
            dt=t.dt,
            initial=t.initial,
            noise=t.noise,
            seed=t.seed,
            projections=t.projections,
            grid=t.grid,
            until_tau=until,
            snapshot_taus=scene.compare.taus,
            amplitude_scaling=scene.compare.amplitude_scaling,
            band_mode=scene.dem.seed_mode,
            modes=HISTORY_MODES,
        )

    def inputs(self) -> tuple[str, ...]:
        """The stages the run reads: its coefficients and the DEM start it is demodulated from."""
        start = {"dem": ("history",), "dem2d": ("coarse",)}.get(self.initial, ())
        return (self.coefficients_stage, *start)


@dataclass(frozen=True)
class TDGLOutput(StageOutput):
    r"""One TDGL run (or why it did not run).

    Attributes
    ----------
    record : dict or None
        The coefficient record the run used (None if its source gave none).
    order : int or None
        The equation that ran: 3 (Eq. hybrid_GL3_red) or 5 (Eq. hybrid_GL5_red); it differs
        from the scene's ``tdgl.order`` when that equation is unbounded for these
        coefficients and the theory's regime calls for the other (:func:`bounded_order`).
    skipped : str or None
        Why the TDGL did not run.
    stopped : str or None
        Why it stopped before ``until_tau`` (its guard), if it did.
    note : str or None
        What was changed to run it (e.g. ill-posed D1/D2 tables dropped).
    carrier_mode : int or None
        ``m_b`` of the carrier :math:`\exp(i \pi m_b \zeta)`.
    band_tau, band_amplitude : list of float
        The band mode's :math:`2 \lvert c_m\rvert` at the projection times.
    projections_file, snapshots_file : Path or None
        The storage files of the module docstring (None where there is nothing to store).
    """

    record: dict[str, Any] | None
    order: int | None = None
    skipped: str | None = None
    stopped: str | None = None
    note: str | None = None
    carrier_mode: int | None = None
    band_tau: list[float] | None = None
    band_amplitude: list[float] | None = None
    projections_file: Path | None = None
    snapshots_file: Path | None = None

    @functools.cached_property
    def coefficients(self) -> TDGLCoefficients:
        """The coefficients the run used, built once from :attr:`record`.

        Raises
        ------
        ValueError
            If the TDGL did not run for want of a coefficient record.
        """
        if self.record is None:
            raise ValueError(f"the TDGL did not run: {self.skipped}")
        from ...tdgl.records import coefficients_of_record  # deferred: py-pde loads on use

        return coefficients_of_record(self.record)[0]

    def projections(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r""":math:`(\tau, \zeta, \bar{a})`: times, zeta grid and ``Abarbar`` (shape (T, n))."""
        if self.projections_file is None:
            raise ValueError("this TDGL run stored no projections")
        s = read_fields(self.projections_file)
        zeta = s.fields[0].grid.axes_coords[0]
        return s.times, zeta, np.stack([f.data for f in s.fields])

    def snapshots(self) -> FieldSeries | None:
        r"""The stored amplitudes :math:`A(\xi, \zeta)` (None if none were stored)."""
        return None if self.snapshots_file is None else read_fields(self.snapshots_file)

    def field_files(self) -> dict[str, Path]:
        """The py-pde storage files of this result."""
        files = {"projections": self.projections_file, "snapshots": self.snapshots_file}
        return {k: v for k, v in files.items() if v is not None}


def tdgl_stage(cfg: TDGLConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> TDGLOutput:
    r"""Run the hybrid TDGL with the coefficients of ``cfg.coefficients_stage``.

    Parameters
    ----------
    cfg : TDGLConfig
        The equation, grid, start and run (:math:`dt` and times in :math:`\tau`).
    inputs : Inputs
        The coefficient stage ``cfg.coefficients_stage``, and ``history`` or ``coarse`` for a
        DEM start.
    wd : Path
        The stage's own directory (its files are written there).
    ctx : StageContext
        Progress bars, announcements and worker cap (part of no hash).
    """
    from ...compare.amplitude import (
        carrier_mode,
        density_scale,
        envelope_to_modes,
        layer_amplitude,
    )
    from ...compare.start import start_amplitude, start_amplitude_from_modes
    from ...tdgl import default_grid
    from ...tdgl.pdes import bounded_order, equation_class
    from ...tdgl.records import coefficients_of_record
    from ...tdgl.run import collect_solver_warnings, initial_state, run_tdgl

    src = input_value(inputs, cfg.coefficients_stage, CoefficientSource)
    record = src.record
    if record is None:
        return TDGLOutput(None, skipped=src.skipped or "no coefficients")
    try:
        coeffs, record, note = coefficients_of_record(record)
    except ValueError as exc:
        return TDGLOutput(record, skipped=f"not run: {exc}")
    order, why = bounded_order(coeffs, cfg.order)
    if order is None:
        ctx.say(f"{why}: this TDGL does not run")
        return TDGLOutput(record, skipped=f"not run: {why}", note=note)
    if why:
        ctx.say(why)
        note = why if note is None else f"{why}; {note}"
    try:
        equation_class(order)(coeffs)
    except ValueError as exc:
        ctx.say(f"not run: {exc}")
        return TDGLOutput(record, skipped=f"not run: {exc}", note=note)
    nxi, nz = cfg.grid
    grid = default_grid((nxi, nz))
    zeta0 = float(grid.axes_coords[1][0])
    mb = carrier_mode(coeffs)
    scale = density_scale(coeffs, cfg.amplitude_scaling)
    tau0 = 0.0  # the first snapshot group starts at tau = 0 (its K samples follow it)
    if cfg.initial == "dem":  # the demodulated band of the first snapshot group
        modes0 = input_value(inputs, "history", HistoryOutput).history.modes[0]
        state = start_amplitude_from_modes(
            modes0, coeffs, shape=(nxi, nz), amplitude_scaling=cfg.amplitude_scaling
        )
    elif cfg.initial == "dem2d":  # the 2D density of the first compare time, row by row
        co = input_value(inputs, "coarse", CoarseOutput)
        tau0 = float(co.mean_frame_taus[0])
        state = start_amplitude(
            co.field_series().collections()[0][0],  # nu on the DEM grid
            coeffs,
            shape=(nxi, nz),
            tau=tau0,
            modes=cfg.modes,
            amplitude_scaling=cfg.amplitude_scaling,
        )
    else:
        state = initial_state(grid, "white", cfg.noise, cfg.seed)
    until = cfg.until_tau
    proj = np.linspace(tau0, until, cfg.projections)
    snap_times = [t for t in cfg.snapshot_taus if tau0 <= t <= until]
    with collect_solver_warnings() as log:
        run = run_tdgl(
            coeffs,
            state,
            t_range=(tau0, until),
            dt=cfg.dt,
            order=order,
            statistics_interval=(until - tau0) / 50,
            projection_times=list(proj),
            storage_interrupts=snap_times or until - tau0,
            guard_interval=cfg.dt * 10,
            progress=ctx.progress,
        )
    storage, stopped = run.storage, run.stopped
    if stopped:
        ctx.say(f"the TDGL stopped early: {stopped}")
    elif log:
        ctx.say("solver: " + "; ".join(log))
    p = run.statistics.projections
    abarbar = np.asarray(p["abarbar"]) if len(p.get("tau", [])) else np.zeros((0, nz))
    ptau = np.asarray(p.get("tau", []), float)
    c = (
        envelope_to_modes(abarbar, carrier_mode=mb, scale=scale, modes=cfg.modes, zeta0=zeta0)
        if abarbar.size
        else np.zeros((0, cfg.modes + 1))
    )
    info = {
        "scene": ctx.scene,
        "units": UNITS + "; xi = eps x",
        "coefficients": record,
        "order": order,
        "equation": f"Eq. (hybrid_GL{order}_red)",
    }
    projections = None
    if ptau.size:
        import pde

        zgrid = default_grid((nz,))
        projections = write_fields(
            wd / "projections.h5",
            [pde.ScalarField(zgrid, a, dtype=complex, label="abarbar") for a in abarbar],
            ptau,
            dict(info, quantity="Abarbar(zeta, tau), Eq. (Abarbar): xi-mean of A", tau=ptau),
        )
    snapshots = None
    if len(storage):
        times = np.asarray(storage.times, float)
        snapshots = write_fields(
            wd / "snapshots.h5",
            [storage[k] for k in range(len(storage))],
            times,
            dict(info, quantity="TDGL amplitude A(xi, zeta) at the compare times", tau=times),
        )
    band = cfg.band_mode
    return TDGLOutput(
        record,
        order=order,
        stopped=stopped,
        note=note,
        carrier_mode=mb,
        band_tau=ptau.tolist(),
        band_amplitude=layer_amplitude(c[:, band]).tolist() if c.size else [],
        projections_file=projections,
        snapshots_file=snapshots,
    )


@dataclass(frozen=True)
class ReconstructionConfig:
    """The TDGL stage reconstructed, the wavenumber drift and the amplitude scaling."""

    tdgl_stage: str
    drift: str
    amplitude_scaling: str

    @classmethod
    def from_scene(cls, scene: Scene, source: str) -> ReconstructionConfig:
        """The reconstruction of the run of ``source`` (``compare`` conventions).

        Parameters
        ----------
        scene : Scene
            The validated scene.
        source : str
            The TDGL coefficient source whose run is reconstructed.
        """
        c = scene.compare
        return cls(f"tdgl_{source}", c.wavenumber_drift, c.amplitude_scaling)


@dataclass(frozen=True)
class ReconstructionOutput(StageOutput):
    r""":math:`\phi_{\mathrm{TDGL}}(\zeta, \tau)` of one TDGL run (or why there is none)."""

    file: Path | None
    theta0_cgtm: float | None = None
    skipped: str | None = None

    def fields(self) -> FieldSeries:
        """nu, u, w, theta on the zeta grid at the projection times."""
        if self.file is None:
            raise ValueError(f"no reconstruction: {self.skipped}")
        return read_fields(self.file)

    def field_files(self) -> dict[str, Path]:
        """The py-pde storage files of this result."""
        return {} if self.file is None else {"reconstruction": self.file}


def reconstruction_stage(
    cfg: ReconstructionConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> ReconstructionOutput:
    """Eqs. (tdgl_nu)-(tdgl_th) from the TDGL run's projections.

    Parameters
    ----------
    cfg : ReconstructionConfig
        The TDGL stage and the compare conventions.
    inputs : Inputs
        ``theory`` and the TDGL stage ``cfg.tdgl_stage``.
    wd : Path
        The stage's own directory (its files are written there).
    ctx : StageContext
        Progress bars, announcements and worker cap (part of no hash).
    """
    import pde

    from ...compare.reconstruction import FIELDS, reconstruct_fields

    t = input_value(inputs, cfg.tdgl_stage, TDGLOutput)
    if t.skipped or t.projections_file is None:
        return ReconstructionOutput(None, skipped=t.skipped or "no TDGL projections")
    tau, zeta, abarbar = t.projections()
    coeffs = t.coefficients
    theory = input_value(inputs, "theory", TheoryOutput)
    theta0 = theory.theta0
    zgrid = read_fields(t.projections_file).fields[0].grid
    out = []
    for k, tk in enumerate(tau):
        prof = reconstruct_fields(
            abarbar[k],
            zeta,
            float(tk),
            coeffs,
            theta0=theta0,
            drift=cfg.drift,
            amplitude_scaling=cfg.amplitude_scaling,
            theta_convention="cgtm",
        )
        out.append(pde.FieldCollection([pde.ScalarField(zgrid, prof[f], label=f) for f in FIELDS]))
    path = write_fields(
        wd / "reconstruction.h5",
        out,
        tau,
        {
            "scene": ctx.scene,
            "units": UNITS,
            "quantity": "phi_TDGL(zeta, tau), Eqs. (tdgl_nu)-(tdgl_th); theta as Eq. (cgtm)",
            "tau": tau,
            "drift": cfg.drift,
            "amplitude_scaling": cfg.amplitude_scaling,
        },
    )
    return ReconstructionOutput(path, theta0_cgtm=theory.theta0_cg)

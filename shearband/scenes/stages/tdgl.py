"""The TDGL stages: ``tdgl_<source>`` (the hybrid TDGL run) and ``reconstruction_<source>``.

``tdgl_<source>`` runs Eq. (hybrid_GL3_red) or (hybrid_GL5_red) with the coefficients of one
source, started from the DEM's band (demodulated from the density modes of its first snapshot
group) or from noise, and stores two py-pde storage files:

* ``projections.h5``: ``Abarbar(zeta, tau)`` (Eq. Abarbar, the xi-mean of the amplitude), a
  complex ``ScalarField`` on the zeta grid ``[-1, 1)`` at ``projections`` times;
* ``snapshots.h5``: the amplitude ``A(xi, zeta)`` at the compare times.

``reconstruction_<source>`` turns the projections into ``phi_TDGL(zeta, tau)``, Eqs.
(tdgl_nu)-(tdgl_th) (``reconstruction.h5``: nu, u, w, theta on the zeta grid, theta in the
Eq. (cgtm) convention).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..results import CTX, Config, Inputs, StageContext, StageOutput
from ..storage import UNITS, FieldSeries, read_fields, write_fields
from .coefficients import coefficients_of

if TYPE_CHECKING:
    import pde

    from ...tdgl.coefficients import TDGLCoefficients

__all__ = [
    "ReconstructionOutput",
    "TDGLOutput",
    "bounded_order",
    "reconstruction_stage",
    "tdgl_stage",
]


@dataclass(frozen=True)
class TDGLOutput(StageOutput):
    """One TDGL run (or why it did not run).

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
        ``m_b`` of the carrier ``exp(i pi m_b zeta)``.
    band_tau, band_amplitude : list of float
        The band mode's ``2 |c_m|`` at the projection times.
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

    def coefficients(self) -> TDGLCoefficients:
        """The coefficients the run used."""
        if self.record is None:
            raise ValueError(f"the TDGL did not run: {self.skipped}")
        return coefficients_of(self.record)[0]

    def projections(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(tau, zeta, abarbar)``: times, zeta grid and ``Abarbar`` (shape (T, n))."""
        if self.projections_file is None:
            raise ValueError("this TDGL run stored no projections")
        s = read_fields(self.projections_file)
        zeta = s.fields[0].grid.axes_coords[0]
        return s.times, zeta, np.stack([f.data for f in s.fields])

    def snapshots(self) -> FieldSeries | None:
        """The stored amplitudes ``A(xi, zeta)`` (None if none were stored)."""
        return None if self.snapshots_file is None else read_fields(self.snapshots_file)

    def field_files(self) -> dict[str, Path]:
        """The py-pde storage files of this result."""
        files = {"projections": self.projections_file, "snapshots": self.snapshots_file}
        return {k: v for k, v in files.items() if v is not None}


def tdgl_stage(cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> TDGLOutput:
    """Run the hybrid TDGL with the coefficients of ``cfg["coefficients_stage"]``."""
    from ...compare.amplitude import carrier_mode, density_scale, envelope_to_modes
    from ...tdgl import default_grid
    from ...tdgl.pdes import equation_class
    from ...tdgl.run import run_tdgl

    src = inputs[cfg["coefficients_stage"]].value
    record = src.record
    if record is None:
        return TDGLOutput(None, skipped=src.skipped or "no coefficients")
    try:
        coeffs, record, note = coefficients_of(record)
    except ValueError as exc:
        return TDGLOutput(record, skipped=f"not run: {exc}")
    order, why = bounded_order(coeffs, cfg["order"])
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
    nxi, nz = cfg["grid"]
    grid = default_grid((nxi, nz))
    zeta0 = float(grid.axes_coords[1][0])
    mb = carrier_mode(coeffs)
    scale = density_scale(coeffs, cfg["amplitude_scaling"])
    tau0 = 0.0  # the first snapshot group starts at tau = 0 (its K samples follow it)
    dem_modes = inputs["history"].value.history.modes[0] if cfg["initial"] == "dem" else None
    dem_field = None
    if cfg["initial"] == "dem2d":
        co = inputs["coarse"].value
        tau0 = float(co.mean_frame_taus[0])
        dem_field = co.field_series().fields[0][0]  # nu on the DEM grid, first compare time
    state = _initial_state(
        grid,
        cfg,
        dem_modes,
        carrier_mode=mb,
        scale=scale,
        dem_field=dem_field,
        coeffs=coeffs,
        tau0=tau0,
    )
    until = cfg["until_tau"]
    proj = np.linspace(tau0, until, cfg["projections"])
    snap_times = [t for t in cfg["snapshot_taus"] if tau0 <= t <= until]
    with _solver_log() as log:
        run = run_tdgl(
            coeffs,
            state,
            t_range=(tau0, until),
            dt=cfg["dt"],
            order=order,
            statistics_interval=(until - tau0) / 50,
            projection_times=list(proj),
            storage_interrupts=snap_times or until - tau0,
            guard_interval=cfg["dt"] * 10,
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
        envelope_to_modes(abarbar, carrier_mode=mb, scale=scale, modes=cfg["modes"], zeta0=zeta0)
        if abarbar.size
        else np.zeros((0, cfg["modes"] + 1))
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
    band = cfg["band_mode"]
    return TDGLOutput(
        record,
        order=order,
        stopped=stopped,
        note=note,
        carrier_mode=mb,
        band_tau=ptau.tolist(),
        band_amplitude=(2 * np.abs(c[:, band])).tolist() if c.size else [],
        projections_file=projections,
        snapshots_file=snapshots,
    )


def bounded_order(coefficients: TDGLCoefficients, order: int) -> tuple[int | None, str | None]:
    """The equation to run: the scene's ``order`` if bounded, else the regime's, else none.

    The cubic (Eq. hybrid_GL3_red) is bounded for ``beta_bar < 0``; the quintic (Eq.
    hybrid_GL5_red) for ``gamma_bar < 0``.  With ``beta_bar > 0`` and ``gamma_bar < 0``
    (subcritical) the quintic runs in place of a requested cubic; with ``beta_bar < 0`` and
    ``gamma_bar >= 0`` (or none) the cubic runs in place of a requested quintic; with both
    positive no equation is bounded.

    Returns
    -------
    (int or None, str or None)
        The order and a one-line note when it is not ``order`` (or the reason for None).
    """
    beta = complex(coefficients.beta_bar).real
    g = coefficients.gamma_bar
    gamma = None if g is None else complex(g).real
    cubic_ok = beta < 0
    quintic_ok = gamma is not None and gamma < 0
    if order == 3 and cubic_ok or order == 5 and quintic_ok:
        return order, None
    if order == 3 and quintic_ok:
        return 5, (
            f"the cubic (paper's Eq. hybrid_GL3_red) is unbounded with beta_bar = {beta:.4g} > "
            f"0; the theory's regime (subcritical, gamma_bar = {gamma:.4g} < 0) calls for the "
            "quintic, Eq. (hybrid_GL5_red), which runs instead"
        )
    if order == 5 and cubic_ok:
        what = "has no gamma_bar" if gamma is None else f"has gamma_bar = {gamma:.4g} >= 0"
        return 3, (
            f"the quintic {what}; with beta_bar = {beta:.4g} < 0 (supercritical) the cubic, "
            "Eq. (hybrid_GL3_red), runs instead"
        )
    gtxt = "none" if gamma is None else f"{gamma:.4g}"
    return None, (
        f"no bounded equation: beta_bar = {beta:.4g} >= 0 and gamma_bar = {gtxt} (the cubic "
        "needs beta_bar < 0, the quintic gamma_bar < 0)"
    )


@contextlib.contextmanager
def _solver_log() -> Iterator[list[str]]:
    """Collect py-pde's solver warnings (e.g. "Simulation aborted") instead of printing them.

    The stage reports a stopped run itself, in one line and in the report.
    """
    import logging

    messages: list[str] = []

    class _Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            messages.append(record.getMessage())

    from pde.solvers import controller

    logger = getattr(controller, "_logger", None)  # py-pde's "pde.solvers.controller"
    if not isinstance(logger, logging.Logger):  # pragma: no cover - another py-pde layout
        yield messages
        return
    handler = _Collect(logging.WARNING)
    old = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield messages
    finally:
        logger.removeHandler(handler)
        logger.propagate = old


def _initial_state(
    grid: Any,
    cfg: Mapping[str, Any],
    dem_modes: np.ndarray | None,
    *,
    carrier_mode: int,
    scale: complex,
    dem_field: Any = None,
    coeffs: Any = None,
    tau0: float = 0.0,
) -> pde.ScalarField:
    """The start of the run: the DEM's demodulated band, or complex noise.

    ``dem_modes`` (``initial = "dem"``): the x-averaged density modes, an xi-uniform
    envelope.  ``dem_field`` (``initial = "dem2d"``): the 2D coarse-grained density on the
    DEM grid ``[0, L]^2`` at ``tau0``; it is put on the slow grid
    (:func:`~shearband.tdgl.frames.to_slow_grid`, resampled to the TDGL grid), demodulated
    row by row along zeta (the same :func:`~shearband.compare.amplitude.modes_to_envelope`
    as for ``"dem"``) and, with a Lees-Edwards operator, mapped to the sheared frame at
    ``tau0`` (:func:`~shearband.tdgl.frames.to_sheared_frame`).
    """
    import pde

    from ...compare.amplitude import modes_to_envelope, profile_modes

    nxi, nz = grid.shape
    if dem_field is not None:
        from ...tdgl.frames import to_sheared_frame, to_slow_grid

        slow = to_slow_grid(dem_field, coeffs.eps, shape=(nxi, nz))
        rho = np.asarray(slow.data, dtype=float) / float(coeffs.nu0)
        zeta = slow.grid.axes_coords[1]
        c = profile_modes(zeta, rho, cfg["modes"])
        env = modes_to_envelope(
            c, carrier_mode=carrier_mode, scale=scale, n=nz, zeta0=float(zeta[0])
        )
        state = pde.ScalarField(grid, np.asarray(env, dtype=complex), dtype=complex)
        if coeffs.kelvin != "none":
            state = to_sheared_frame(state, tau0, coeffs.eps)
        return state
    if dem_modes is not None:
        zeta0 = float(grid.axes_coords[1][0])
        env = modes_to_envelope(
            dem_modes, carrier_mode=carrier_mode, scale=scale, n=nz, zeta0=zeta0
        )
        data = np.broadcast_to(env[None, :], (nxi, nz)).astype(complex)
        return pde.ScalarField(grid, data, dtype=complex)
    from ...tdgl.run import initial_state

    return initial_state(grid, "white", cfg["noise"], cfg["seed"])


@dataclass(frozen=True)
class ReconstructionOutput(StageOutput):
    """``phi_TDGL(zeta, tau)`` of one TDGL run (or why there is none)."""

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
    cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> ReconstructionOutput:
    """Eqs. (tdgl_nu)-(tdgl_th) from the TDGL run's projections."""
    import pde

    from ...compare.reconstruction import FIELDS, reconstruct_fields

    t: TDGLOutput = inputs[cfg["tdgl_stage"]].value
    if t.skipped or t.projections_file is None:
        return ReconstructionOutput(None, skipped=t.skipped or "no TDGL projections")
    tau, zeta, abarbar = t.projections()
    coeffs = t.coefficients()
    theta0 = inputs["theory"].value.theta0
    zgrid = read_fields(t.projections_file).fields[0].grid
    out = []
    for k, tk in enumerate(tau):
        prof = reconstruct_fields(
            abarbar[k],
            zeta,
            float(tk),
            coeffs,
            theta0=theta0,
            drift=cfg["drift"],
            amplitude_scaling=cfg["amplitude_scaling"],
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
            "drift": cfg["drift"],
            "amplitude_scaling": cfg["amplitude_scaling"],
        },
    )
    return ReconstructionOutput(path, theta0_cgtm=0.5 * theta0)

"""The real stages of ``shearband run``: a scene becomes a graph of :class:`Stage` s.

Stages (each a plain function of its configuration and its inputs' results; see
:mod:`shearband.scenes.planner` for hashing and caching)::

    dem ──► history (band-mode amplitudes of every snapshot group, from the particles)
     └────► coarse (sample-averaged 2D fields and the profiles of Eqs. barnu-baruy)
    theory (coefficient record, spectrum)
     └─► calibrate (fit to the DEM band-mode history; needs history)
    tdgl_<source> (hybrid TDGL run per coefficient source)
     └─► reconstruction_<source> (phi_TDGL(zeta, tau), Eqs. tdgl_nu-tdgl_th)
    compare (scaling fits, Eq. (err), amplitude histories and rates)
    plots (figures), report (report.md / report.json)

Conventions fixed here (documented in the report too):

* The DEM's ``theta`` is Eq. (cgtm), ``<|V|^2>/2``; the theory's ``theta_0`` and
  eigenvector are the hydrodynamic ``<|V|^2>``; the TDGL temperature is halved before it
  is compared (THEORY.md, second finding).
* The band mode is ``dem.seed_mode`` (default 1, the box-scale band); its amplitude is
  ``2 |c_m|``, the relative layer amplitude (:mod:`shearband.compare.amplitude`);
  a random arrangement of N disks has ``2 |c_m| ~ sqrt(pi / N)``.
* The TDGL carrier is the theory's ``q_c`` (a box mode ``pi m_c``); the DEM initial
  envelope is demodulated from the density modes of the first snapshot group.
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from .loader import Scene
from .planner import Stage, StageResult

logger = logging.getLogger(__name__)

#: Threads of the DEM kernel: the serial kernel was measured faster than two threads on the
#: shared 2-core machine (docs/dem.md); results do not depend on it (fixed summation order).
DEM_THREADS = 1

#: Highest density mode kept in the band-mode history.
HISTORY_MODES = 8

FIELDS = ("nu", "u", "w", "theta")
PARITY = {"nu": 1, "theta": 1, "u": -1, "w": -1}


# ---------------------------------------------------------------------------------------
# helpers
def _read_json(path: Path) -> Any:
    return json.loads(Path(path).read_text())


def _write_json(path: Path, obj: Any) -> None:
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1, default=_json_default))
    tmp.replace(path)


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, complex):
        return [o.real, o.imag]
    raise TypeError(f"not JSON-serialisable: {type(o).__name__}")


def _save_npz(path: Path, **arrays: Any) -> None:
    tmp = Path(str(path) + ".tmp.npz")
    np.savez(tmp, **arrays)
    tmp.replace(path)


def group_taus(scene: Scene) -> list[float]:
    """Snapshot times of the DEM: the compare taus plus the history times.

    History times (``compare.history_points`` evenly spaced from 0 to the DEM's end)
    closer to an earlier time than two sample spans are dropped, so the K-sample groups
    never overlap.
    """
    c = scene.compare
    until = scene.until_tau()
    eps2 = scene.box().eps ** 2
    span = 2.0 * c.samples * c.sample_every * scene.time_step() * eps2
    times = sorted(float(t) for t in c.taus)
    for t in np.linspace(0.0, until, c.history_points):
        if all(abs(t - s) > span for s in times):
            times.append(float(t))
            times.sort()
    return times


def noise_level(n: int) -> float:
    """Expected ``2 |c_m|`` of N uniformly random disks, ``sqrt(pi / N)``."""
    return math.sqrt(math.pi / n)


def _carrier_mode(record: Mapping[str, Any]) -> int:
    return max(1, int(round(float(record["q_c"]) / math.pi)))


def _scale(record: Mapping[str, Any], amplitude_scaling: str) -> complex:
    from ..compare import amplitude_scale, mode_vector

    c = mode_vector(record["eigenvector"])
    return amplitude_scale(float(record["eps"]), amplitude_scaling) * c["nu"] / float(record["nu0"])


# ---------------------------------------------------------------------------------------
# stage functions
def _dem(cfg: Mapping[str, Any], inputs: Mapping[str, StageResult], wd: Path, progress: bool):
    from ..dem import Simulation
    from ..params import ContactLaw, ShearBox

    traj, ck = wd / "trajectory.h5", wd / "checkpoint.npz"
    if ck.exists():
        logger.info("resuming the DEM from %s", ck)
        sim = Simulation.resume(ck, progress=progress, threads=DEM_THREADS)
    else:
        box = ShearBox(cfg["n"], box_length=cfg["box_length"])
        law = ContactLaw(k_n=cfg["k_n"], eta_n=cfg["eta_n"])
        seeded = cfg["initial"] == "seeded"
        sim = Simulation(
            box,
            law,
            cfg["dt"],
            seed=cfg["seed"],
            initial=cfg["initial"],
            seed_amplitude=cfg["seed_amplitude"] if seeded else 0.0,
            seed_mode=cfg["seed_mode"],
            threads=DEM_THREADS,
        )
        sim.run(
            until_tau=cfg["until_tau"],
            snapshot_taus=cfg["group_taus"],
            samples=cfg["samples"],
            sample_every=cfg["sample_every"],
            path=traj,
            progress=progress,
            checkpoint_path=ck,
            checkpoint_every_s=cfg["checkpoint_seconds"],
        )
    diag = {k: float(v) for k, v in sim.diagnostics().items()}
    return {"trajectory": traj.name, "group_taus": cfg["group_taus"], "diagnostics": diag}


def _history(cfg, inputs, wd, progress):
    import h5py

    from ..compare import density_modes

    path = inputs["dem"].path("trajectory")
    with h5py.File(path, "r") as f:
        pos = f["particles/all/position/value"]
        groups = f["observables/sample_group/value"]
        taus = f["observables/tau/value"]
        n_frames = min(pos.shape[0], groups.shape[0], taus.shape[0])
        L = float(np.asarray(f["particles/all/box/edges"])[0])
        g = np.asarray(groups[:n_frames])
        tau = np.asarray(taus[:n_frames])
        out_t, out_c, out_a, out_e = [], [], [], []
        for grp in np.unique(g):
            idx = np.flatnonzero(g == grp)
            c = np.stack([density_modes(pos[k, :, 1], L, HISTORY_MODES) for k in idx])
            out_t.append(float(tau[idx].mean()))
            out_c.append(c.mean(axis=0))
            a = 2 * np.abs(c)
            out_a.append(a.mean(axis=0))
            out_e.append(a.std(axis=0, ddof=1) / np.sqrt(len(idx)) if len(idx) > 1 else a[0] * 0)
        n = pos.shape[1]
    _save_npz(
        wd / "history.npz",
        tau=np.array(out_t),
        modes=np.array(out_c),
        amplitude=np.array(out_a),
        stderr=np.array(out_e),
    )
    m = cfg["band_mode"]
    return {
        "file": "history.npz",
        "band_mode": m,
        "noise_level": noise_level(n),
        "tau": out_t,
        "band_amplitude": [float(a[m]) for a in out_a],
    }


def _coarse(cfg, inputs, wd, progress):
    from ..coarse import average_snapshots
    from ..dem import read_trajectory

    path = inputs["dem"].path("trajectory")
    res = average_snapshots(
        path,
        taus=cfg["taus"],
        samples=cfg["samples"],
        fields=cfg["fields"],
        grid=cfg["grid"],
        width=cfg["width"],
        profiles=True,
        progress=progress,
    )
    traj = read_trajectory(path)
    arrays: dict[str, np.ndarray] = {}
    for k, r in enumerate(res):
        for f in r.fields:
            arrays[f"field_{k}_{f.label}"] = f.data
        for f, e in zip(r.profiles.mean, r.profiles.stderr, strict=True):
            arrays[f"profile_{k}_{f.label}"] = f.data
            arrays[f"stderr_{k}_{f.label}"] = e.data
            arrays["zeta_half"] = f.grid.axes_coords[0]
        arrays[f"positions_{k}"] = traj.frame(r.frames[0]).position
    _save_npz(wd / "coarse.npz", **arrays)
    return {
        "file": "coarse.npz",
        "taus": [r.tau for r in res],
        "mean_frame_taus": [r.mean_frame_tau for r in res],
        "fields": list(cfg["fields"]),
        "box_length": traj.box_length if hasattr(traj, "box_length") else None,
    }


def _theory(cfg, inputs, wd, progress):
    from ..theory.amplitude import compute_coefficients
    from ..theory.base_state import BaseState
    from ..theory.linear import layering_spectrum

    rec = compute_coefficients(
        cfg["nu0"], cfg["restitution"], cfg["eps"], dissipation=cfg["dissipation"]
    )
    full = rec.to_dict()
    _write_json(wd / "coefficients.json", rec.to_tdgl_dict())
    base = BaseState(cfg["nu0"], cfg["restitution"], cfg["eps"], cfg["dissipation"])
    q = np.linspace(0.05, 8 * math.pi, 240)
    _save_npz(wd / "spectrum.npz", q=q, sigma=layering_spectrum(base, q))
    other = "enskog" if cfg["dissipation"] == "paper" else "paper"
    theta_other = BaseState(cfg["nu0"], cfg["restitution"], cfg["eps"], other).theta0
    extras = {
        k: full.get(k)
        for k in ("theta0", "beta_t", "gamma_t", "mode_number", "sigma_c_imag", "linearly_stable")
    }
    extras[f"theta0_{other}"] = float(theta_other)
    extras["dissipation"] = cfg["dissipation"]
    return {
        "record": rec.to_tdgl_dict(),
        "extras": extras,
        "file": "coefficients.json",
        "spectrum": "spectrum.npz",
    }


def _calibrate(cfg, inputs, wd, progress):
    from ..compare import calibrate_amplitude
    from ..theory.amplitude import classify_regime

    theory = inputs["theory"].result["record"]
    h = np.load(inputs["history"].path("file"))
    keep = h["tau"] >= cfg["start_tau"] - 1e-12
    taus, modes = h["tau"][keep], h["modes"][keep, : cfg["modes"] + 1]
    fixed = {k: theory[k] for k in ("sigma_c", "D", "beta_bar")}
    fixed["gamma_bar"] = theory["gamma_bar"] if cfg["order"] == 5 else None
    start = dict(fixed)
    start["D"] = max(float(start["D"]), 1e-3)
    mb = _carrier_mode(theory)
    n_grid = max(16, 2 * (cfg["modes"] + mb) + 2)
    try:
        cal = calibrate_amplitude(
            taus,
            modes,
            carrier_mode=mb,
            scale=_scale(theory, cfg["amplitude_scaling"]),
            fit=cfg["fit"],
            fixed=fixed,
            initial=start,
            eps=float(theory["eps"]),
            n_grid=n_grid,
            fit_initial=cfg["fit_initial"],
        )
    except ValueError as exc:
        return {"skipped": f"calibration failed: {exc}", "record": None}
    record = dict(theory)
    record.update({k: cal.values[k] for k in cfg["fit"]})
    record["source"] = "calibrated"
    record["regime"] = classify_regime(record["beta_bar"], record["gamma_bar"])
    _write_json(wd / "coefficients.json", record)
    return {"record": record, "calibration": cal.to_dict(), "file": "coefficients.json"}


def _explicit(cfg, inputs, wd, progress):
    from ..theory.amplitude import classify_regime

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
    return {"record": record}


def _tdgl(cfg, inputs, wd, progress):
    import pde

    from ..compare import envelope_to_modes, modes_to_envelope
    from ..tdgl import (
        AmplitudeStatisticsTracker,
        GuardTracker,
        HybridTDGL3,
        HybridTDGL5,
        TDGLCoefficients,
        TDGLInstabilityError,
        default_grid,
    )

    src = inputs[cfg["coefficients_stage"]].result
    record = src.get("record")
    if record is None:
        return {"skipped": src.get("skipped", "no coefficients"), "record": None}
    note = None
    try:
        coeffs = TDGLCoefficients.from_dict(record)
    except ValueError as exc:
        if not record.get("D1_table") and not record.get("D2_table"):
            return {"skipped": f"not run: {exc}", "record": record}
        # the hybrid terms are ill-posed at this eps; an xi-independent state never feels them
        note = f"D1/D2 tables dropped ({exc})"
        record = dict(record, tau_table=[], D1_table=[], D2_table=[])
        coeffs = TDGLCoefficients.from_dict(record)
    cls = HybridTDGL3 if cfg["order"] == 3 else HybridTDGL5
    try:
        eq = cls(coeffs, allow_unbounded=cfg["allow_unbounded"])
    except ValueError as exc:
        return {"skipped": f"not run: {exc}", "record": record}
    nxi, nz = cfg["grid"]
    grid = default_grid((nxi, nz))
    zeta = grid.axes_coords[1]
    zeta0 = float(zeta[0])
    mb = _carrier_mode(record)
    scale = _scale(record, cfg["amplitude_scaling"])
    tau0 = 0.0
    if cfg["initial"] == "dem":
        h = np.load(inputs["history"].path("file"))
        tau0 = 0.0  # the first snapshot group starts at tau = 0 (its K samples follow it)
        env = modes_to_envelope(h["modes"][0], carrier_mode=mb, scale=scale, n=nz, zeta0=zeta0)
        data = np.broadcast_to(env[None, :], (nxi, nz)).astype(complex)
    else:
        rng = np.random.default_rng(cfg["seed"])
        data = cfg["noise"] * (rng.standard_normal((nxi, nz)) + 1j * rng.standard_normal((nxi, nz)))
    state = pde.ScalarField(grid, data, dtype=complex)
    until = cfg["until_tau"]
    proj = np.linspace(tau0, until, cfg["projections"])
    stats = AmplitudeStatisticsTracker(interrupts=(until - tau0) / 50, projection_times=list(proj))
    guard = GuardTracker(interrupts=cfg["dt"] * 10, bound=1e3)
    storage = pde.MemoryStorage()
    snap_times = [t for t in cfg["snapshot_taus"] if tau0 <= t <= until]
    stopped = None
    try:
        eq.solve(
            state,
            t_range=(tau0, until),
            dt=cfg["dt"],
            solver="etdrk4",
            tracker=[guard, stats, guard.storage_tracker(storage, snap_times or until - tau0)],
        )
    except TDGLInstabilityError as exc:
        stopped = str(exc)
    p = stats.projections
    abarbar = np.asarray(p["abarbar"]) if len(p.get("tau", [])) else np.zeros((0, nz))
    ptau = np.asarray(p.get("tau", []), float)
    c = (
        envelope_to_modes(abarbar, carrier_mode=mb, scale=scale, modes=HISTORY_MODES, zeta0=zeta0)
        if abarbar.size
        else np.zeros((0, HISTORY_MODES + 1))
    )
    snaps = {f"snapshot_{k}": np.asarray(d) for k, d in enumerate(storage.data)}
    _save_npz(
        wd / "tdgl.npz",
        tau=ptau,
        zeta=zeta,
        abarbar=abarbar,
        modes=c,
        snapshot_times=np.asarray(storage.times, float),
        **snaps,
    )
    band = cfg["band_mode"]
    return {
        "record": record,
        "file": "tdgl.npz",
        "stopped": stopped,
        "note": note,
        "carrier_mode": mb,
        "tau": ptau.tolist(),
        "band_amplitude": (2 * np.abs(c[:, band])).tolist() if c.size else [],
    }


def _reconstruction(cfg, inputs, wd, progress):
    from ..compare import reconstruct_fields

    t = inputs[cfg["tdgl_stage"]].result
    if t.get("skipped") or not t.get("file"):
        return {"skipped": t.get("skipped", "no TDGL run")}
    d = np.load(inputs[cfg["tdgl_stage"]].path("file"))
    theta0 = float(inputs["theory"].result["extras"]["theta0"])
    out = {f: [] for f in FIELDS}
    for k, tau in enumerate(d["tau"]):
        prof = reconstruct_fields(
            d["abarbar"][k],
            d["zeta"],
            float(tau),
            t["record"],
            theta0=theta0,
            drift=cfg["drift"],
            amplitude_scaling=cfg["amplitude_scaling"],
            theta_convention="cgtm",
        )
        for f in FIELDS:
            out[f].append(prof[f])
    _save_npz(
        wd / "reconstruction.npz",
        tau=d["tau"],
        zeta=d["zeta"],
        **{f: np.array(v) for f, v in out.items()},
    )
    return {"file": "reconstruction.npz", "theta0_cgtm": 0.5 * theta0, "record": t["record"]}


class _Model:
    """``X_TDGL(zeta, tau)`` from stored projections, (anti)symmetrised like the DEM data.

    The same formula as :func:`shearband.compare.reconstruct_fields` (Eqs. tdgl_nu-tdgl_th,
    theta halved to the Eq. (cgtm) convention), written out for speed: the scaling fit
    evaluates it thousands of times.  ``Abarbar`` is interpolated linearly in tau and
    periodically in zeta.
    """

    def __init__(self, tdgl_npz: Path, record, theta0, field, drift, amplitude_scaling):
        from ..compare import amplitude_scale, mode_vector, wavenumber

        d = np.load(tdgl_npz)
        self.tau, zeta, A = d["tau"], d["zeta"], d["abarbar"]
        self.z0 = float(zeta[0])
        self.zz = np.concatenate([zeta, [zeta[0] + 2.0]])
        self.Ar = np.concatenate([A.real, A.real[:, :1]], axis=1)
        self.Ai = np.concatenate([A.imag, A.imag[:, :1]], axis=1)
        self.field = field
        self.sign = PARITY[field]
        eps = float(record["eps"])
        self.c = amplitude_scale(eps, amplitude_scaling) * mode_vector(record["eigenvector"])[field]
        self.q = lambda t: wavenumber(float(record["q_c"]), t, drift, eps=eps)
        self.base = {"nu": float(record["nu0"]), "u": None, "w": 0.0, "theta": theta0}[field]
        self.half = 0.5 if field == "theta" else 1.0

    def raw(self, z, tau):
        k = int(np.clip(np.searchsorted(self.tau, tau) - 1, 0, len(self.tau) - 2))
        t0, t1 = self.tau[k], self.tau[k + 1]
        w = float(np.clip((tau - t0) / (t1 - t0), 0.0, 1.0))
        zw = (z - self.z0) % 2.0 + self.z0
        ar = (1 - w) * np.interp(zw, self.zz, self.Ar[k]) + w * np.interp(
            zw, self.zz, self.Ar[k + 1]
        )
        ai = (1 - w) * np.interp(zw, self.zz, self.Ai[k]) + w * np.interp(
            zw, self.zz, self.Ai[k + 1]
        )
        pert = 2.0 * np.real((ar + 1j * ai) * self.c * np.exp(1j * self.q(tau) * z))
        base = z if self.base is None else self.base
        return self.half * (base + pert)

    def __call__(self, z, tau):
        z = np.asarray(z, float)
        return 0.5 * (self.raw(z, tau) + self.sign * self.raw(-z, tau))


def _compare(cfg, inputs, wd, progress):
    from ..compare import (
        PAPER_ERRORS,
        PAPER_FACTORS,
        fit_growth_rate,
        fit_scaling,
        relative_error,
    )

    co = np.load(inputs["coarse"].path("file"))
    ctaus = inputs["coarse"].result["taus"]
    fields = [f for f in FIELDS if f in inputs["coarse"].result["fields"]]
    zh = co["zeta_half"]
    data = {
        f: {t: (zh, co[f"profile_{k}_{f}"]) for k, t in enumerate(ctaus) if t > 0} for f in fields
    }
    data = {
        f: {t: (z, v) for t, (z, v) in d.items() if np.all(np.isfinite(v))} for f, d in data.items()
    }
    theta0 = float(inputs["theory"].result["extras"]["theta0"])
    hist = inputs["history"].result
    noise = hist["noise_level"]
    hist_tau = np.asarray(hist["tau"])
    hist_amp = np.asarray(hist["band_amplitude"])
    amp = {"DEM": {"tau": hist_tau.tolist(), "amplitude": hist_amp.tolist()}}
    g = fit_growth_rate(hist_tau, hist_amp, floor=2 * noise)
    amp["DEM"].update(rate=g.rate, rate_stderr=g.stderr, n_points=g.n_points)
    late = hist_tau >= cfg["start_tau"] - 1e-12
    gl = fit_growth_rate(hist_tau[late], hist_amp[late], floor=2 * noise)
    amp["DEM"].update(late_rate=gl.rate, late_rate_stderr=gl.stderr, late_from=cfg["start_tau"])
    fits, errs, errs_other, global_fits, global_errs = {}, {}, {}, {}, {}
    skipped = {}
    until_dem = max(ctaus)
    for src in cfg["sources"]:
        tres = inputs[f"tdgl_{src}"].result
        if tres.get("skipped") or not tres.get("file"):
            skipped[src] = tres.get("skipped", "no TDGL run")
            continue
        tt, ta = np.asarray(tres["tau"]), np.asarray(tres["band_amplitude"])
        inside = tt <= hist_tau.max() + 1e-12
        gt = fit_growth_rate(tt[inside], ta[inside])
        lt = inside & (tt >= cfg["start_tau"] - 1e-12)
        gtl = fit_growth_rate(tt[lt], ta[lt])
        amp[f"TDGL ({src})"] = {
            "tau": tt.tolist(),
            "amplitude": ta.tolist(),
            "rate": gt.rate,
            "rate_stderr": gt.stderr,
            "late_rate": gtl.rate,
            "late_rate_stderr": gtl.stderr,
            "stopped": tres.get("stopped"),
        }
        if not data or not tt.size or tt.max() < until_dem:
            skipped[src] = "TDGL run too short for the comparison"
            continue
        path = inputs[f"tdgl_{src}"].path("file")
        models = {
            f: _Model(path, tres["record"], theta0, f, cfg["drift"], cfg["amplitude_scaling"])
            for f in data
        }
        bounds = (until_dem / tt.max(), np.inf)
        start = {"tau_star": max(1.0, bounds[0])}
        # the global fit first; the per-time fit starts from it (more freedom, same optimum
        # basin), so its Err cannot come out worse through a poor start
        for per_time, fdict, edict in (
            (False, global_fits, global_errs),
            (cfg["per_time"], fits, errs),
        ):
            fit = fit_scaling(
                models,
                data,
                per_time=per_time,
                tau_star_bounds=bounds,
                initial=start,
                xtol=1e-10,
                max_nfev=120,
            )
            start = {
                "tau_star": fit.tau_star,
                "a": dict(fit.a),
                "zeta_star": {f: dict(v) for f, v in fit.zeta_star.items()},
            }
            fdict[src] = fit.to_dict()
            e1, e2 = {}, {}
            for f in data:
                dem_l = [data[f][t][1] for t in sorted(data[f])]
                mod_l = [fit.evaluate(f, data[f][t][0], t) for t in sorted(data[f])]
                e1[f] = relative_error(dem_l, mod_l, cfg["error_mean"])
                other = (
                    "mean_of_ratios"
                    if cfg["error_mean"] == "ratio_of_means"
                    else ("ratio_of_means")
                )
                e2[f] = relative_error(dem_l, mod_l, other)
            edict[src] = e1
            if fdict is fits:
                errs_other[src] = e2
            # keep the scaled model profiles for the figures
            np.savez(
                wd / f"model_{src}_{'per_time' if per_time else 'global'}.npz",
                **{f"{f}_{t:g}": fit.evaluate(f, data[f][t][0], t) for f in data for t in data[f]},
            )
    out = {
        "amplitude_history": amp,
        "noise_level": noise,
        "scaling_factors": fits,
        "global_scaling_factors": global_fits,
        "err_table": errs,
        "err_table_other_mean": errs_other,
        "err_table_global": global_errs,
        "skipped": skipped,
        "paper_err": PAPER_ERRORS,
        "paper_factors": PAPER_FACTORS,
        "profile_taus": sorted({t for d in data.values() for t in d}),
    }
    _write_json(wd / "compare.json", out)
    return {"file": "compare.json", "summary": out}


def _plots(cfg, inputs, wd, progress):
    from .. import plots

    figdir = wd / "figures"
    figdir.mkdir(exist_ok=True)
    made = []
    dpi = cfg["dpi"]
    want = cfg["figures"]
    if "coarse" in inputs:
        co = np.load(inputs["coarse"].path("file"))
        ctaus = inputs["coarse"].result["taus"]
        L = cfg["box_length"]
    if "fig1_density" in want:
        tdgl_nu = None
        tk = inputs.get(f"tdgl_{cfg['primary']}")
        if tk is not None and tk.result.get("file"):
            d = np.load(tk.path("file"))
            rec = tk.result["record"]
            from ..compare import mode_vector

            cnu = mode_vector(rec["eigenvector"])["nu"]
            st = list(d["snapshot_times"])
            zeta = d["zeta"]
            tdgl_nu = []
            for t in ctaus:
                k = int(np.argmin(np.abs(np.asarray(st) - t))) if st else None
                if k is None or abs(st[k] - t) > 1e-3 * max(1.0, t):
                    tdgl_nu = None
                    break
                A = d[f"snapshot_{k}"]
                q = float(rec["q_c"])
                tdgl_nu.append(rec["nu0"] + 2 * np.real(A * cnu * np.exp(1j * q * zeta)[None, :]))
        pos = [co[f"positions_{k}"] for k in range(len(ctaus))]
        nu = [co[f"field_{k}_nu"] for k in range(len(ctaus))]
        made.append(
            plots.fig1_density(figdir / "fig1_density.png", ctaus, pos, L, nu, tdgl_nu, dpi=dpi)
        )
    if "fig2_fields" in want:
        fl = {
            f: [co[f"field_{k}_{f}"] for k in range(len(ctaus))]
            for f in ("u", "w", "theta")
            if f"field_0_{f}" in co
        }
        if fl:
            made.append(plots.fig2_fields(figdir / "fig2_fields.png", ctaus, fl, dpi=dpi))
    cmp = inputs["compare"].result["summary"] if "compare" in inputs else None
    if "profiles" in want and cmp is not None:
        zh = co["zeta_half"]
        dem = {}
        for k, t in enumerate(ctaus):
            if t <= 0:
                continue
            for f in FIELDS:
                if f"profile_{k}_{f}" in co:
                    dem.setdefault(f, {})[t] = (zh, co[f"profile_{k}_{f}"], co[f"stderr_{k}_{f}"])
        model = None
        mpath = inputs["compare"].workdir / f"model_{cfg['primary']}_per_time.npz"
        if mpath.exists():
            m = np.load(mpath)
            model = {
                f: {t: (zh, m[f"{f}_{t:g}"]) for t in dem[f] if f"{f}_{t:g}" in m} for f in dem
            }
        errs = cmp["err_table"].get(cfg["primary"])
        made.append(
            plots.profiles_figure(
                figdir / "profiles.png",
                dem,
                model,
                errs,
                title=f"DEM vs TDGL ({cfg['primary']})",
                dpi=dpi,
            )
        )
    if "errors" in want and cmp is not None:
        ours = {f"{s} ({'per-time' if True else ''})": e for s, e in cmp["err_table"].items()}
        ours.update({f"{s} (global)": e for s, e in cmp["err_table_global"].items()})
        made.append(
            plots.errors_figure(
                figdir / "errors.png", ours, cmp["paper_err"].get(cfg["paper_case"]), dpi=dpi
            )
        )
    if "amplitude_history" in want and cmp is not None:
        ah = cmp["amplitude_history"]
        series = {k: (np.asarray(v["tau"]), np.asarray(v["amplitude"])) for k, v in ah.items()}
        rates = {k: v.get("rate") for k, v in ah.items()}
        sc = inputs["theory"].result["record"]["sigma_c"] if "theory" in inputs else None
        made.append(
            plots.amplitude_history_figure(
                figdir / "amplitude_history.png",
                series,
                rates,
                sigma_c=sc,
                noise_floor=cmp["noise_level"],
                dpi=dpi,
            )
        )
    if "spectrum" in want and "theory" in inputs:
        s = np.load(inputs["theory"].path("spectrum"))
        rec = inputs["theory"].result["record"]
        made.append(
            plots.spectrum_figure(
                figdir / "spectrum.png",
                s["q"],
                s["sigma"],
                q_c=rec["q_c"],
                sigma_c=rec["sigma_c"],
                allowed=np.pi * np.arange(1, 9),
                dpi=dpi,
            )
        )
    return {"figures": [str(Path(p).relative_to(wd)) for p in made]}


def _statement_theory(rec: Mapping[str, Any] | None, nu0: float, tdgl: Mapping | None) -> str:
    if rec is None:
        return "no theory coefficients"
    s = rec["sigma_c"]
    grow = s > 0
    txt = (
        f"at nu_0 = {nu0:.4g} the theory-derived TDGL {'grows' if grow else 'does not grow'} a "
        f"band from small amplitude: sigma_c = {s:.4g} per tau "
        f"({'linearly unstable' if grow else 'linearly stable'}, q_c = {rec['q_c']:.4g}), "
        f"betabar = {rec['beta_bar']:.4g}, gammabar = "
        f"{'-' if rec.get('gamma_bar') is None else format(rec['gamma_bar'], '.4g')} "
        f"(regime: {rec['regime']})."
    )
    if not grow and rec["beta_bar"] > 0:
        thr = math.sqrt(-s / rec["beta_bar"])
        txt += (
            f" With betabar > 0 a band of |Abar| above sqrt(-sigma_c/betabar) = {thr:.3g} "
            "would grow in the cubic equation (subcritical threshold)."
        )
    if tdgl:
        a = tdgl.get("amplitude") or []
        if len(a) > 1:
            txt += (
                f" Started from the DEM's band, the theory TDGL's band amplitude goes "
                f"{a[0]:.3g} -> {a[-1]:.3g}."
            )
    return txt


def _statement_dem(h: Mapping[str, Any], noise: float, seeded: bool) -> str:
    a = h["amplitude"]
    rate = h.get("rate")
    first, last = a[0], a[-1]
    kind = "seeded band" if seeded else "band mode (random start)"
    if last > 1.5 * first and last > 2 * noise:
        verdict = "GREW"
    elif last < first / 1.5:
        verdict = "DECAYED"
    else:
        verdict = "neither grew nor decayed clearly"
    txt = (
        f"the DEM {kind} {verdict}: amplitude 2|c_m| {first:.3g} -> {last:.3g} over tau "
        f"{h['tau'][0]:.3g}..{h['tau'][-1]:.3g} (noise level sqrt(pi/N) = {noise:.3g})"
    )
    if rate is not None and np.isfinite(rate):
        txt += f"; fitted rate {rate:.3g} +- {h.get('rate_stderr', float('nan')):.2g} per tau"
    if last < 2 * noise:
        txt += "; it ends at the noise level"
    return txt + "."


def _statement_temperature(diag: Mapping[str, Any], extras: Mapping[str, Any]) -> str:
    dem = 2.0 * float(diag["temperature"])  # <|V|^2> about the linear profile, end of run
    th = {
        k[7:] or extras.get("dissipation", "paper"): v
        for k, v in extras.items()
        if k.startswith("theta0") and v is not None
    }
    parts = ", ".join(f"{k} {v:.4g} (DEM/theory {dem / v:.3g})" for k, v in th.items())
    return (
        f"base-state temperature: the DEM's <|V|^2> about the linear profile at the end of the "
        f"run is {dem:.4g} (paper units); theory theta_0: {parts}. The coarse-grained "
        "Eq. (cgtm) temperature with w = 1 is biased low by the self-term factor b (docs/"
        "coarse.md), which the fitted a*_theta absorbs."
    )


def _report(cfg, inputs, wd, progress):
    from ..compare import write_report

    cmp = inputs["compare"].result["summary"]
    th = inputs["theory"].result
    coeffs = {"theory": th["record"]}
    cal = None
    if "calibrate" in inputs:
        coeffs["calibrated"] = inputs["calibrate"].result.get("record")
        cal = inputs["calibrate"].result.get("calibration")
    if "explicit" in inputs:
        coeffs["explicit"] = inputs["explicit"].result.get("record")
    notes = list(cfg["notes"])
    for src, why in cmp["skipped"].items():
        notes.append(f"TDGL ({src}): {why}")
    ah = cmp["amplitude_history"]
    for k, v in ah.items():
        if v.get("stopped"):
            notes.append(f"{k} was stopped: {v['stopped']}")
    for s in cfg["sources"]:
        r = inputs.get(f"tdgl_{s}")
        if r is not None and r.result.get("note"):
            notes.append(f"TDGL ({s}): {r.result['note']}")
    notes.append(_statement_temperature(inputs["dem"].result["diagnostics"], th["extras"]))
    if cal and not cal.get("success", True):
        notes.append(
            f"calibration: the least-squares fit did not converge ({cal.get('message')}); "
            "its values are where it stopped, not a fit result"
        )
    if cal:
        loose = [
            k
            for k in cal["fitted"]
            if not (abs(cal["stderr"].get(k, 0.0)) < 0.5 * abs(cal["values"].get(k) or 0.0))
        ]
        if loose:
            notes.append(
                "calibration: the DEM history does not determine "
                + ", ".join(loose)
                + " (standard error above half the value); read those calibrated values as "
                "unconstrained"
            )
    rep = {
        "scene": cfg["scene"],
        "description": cfg["description"],
        "version": __version__,
        "system": cfg["system"],
        "regime": th["record"]["regime"],
        "coefficient_sources": list(cfg["sources"]),
        "coefficients": coeffs,
        "theory_band_statement": _statement_theory(
            th["record"], cfg["system"]["nu0"], ah.get("TDGL (theory)")
        ),
        "dem_band_statement": _statement_dem(ah["DEM"], cmp["noise_level"], cfg["seeded"]),
        "amplitude_history": ah,
        "calibration": cal,
        "err_table": cmp["err_table"],
        "err_table_other_mean": cmp["err_table_other_mean"],
        "err_table_global": cmp["err_table_global"],
        "paper_err": cmp["paper_err"],
        "error_mean": cfg["error_mean"],
        "scaling_factors": cmp["scaling_factors"],
        "global_scaling_factors": cmp["global_scaling_factors"],
        "paper_factors": cmp["paper_factors"],
        "stage_seconds": {k: {"seconds": r.seconds, "cached": r.cached} for k, r in inputs.items()},
        "figures": [f"figures/{n}.png" for n in cfg["figures"]],
        "notes": notes,
    }
    write_report(wd, rep)
    return {"report_md": "report.md", "report_json": "report.json"}


# ---------------------------------------------------------------------------------------
def build_stages(scene: Scene, *, progress: bool = True) -> dict[str, Stage]:
    """The stage graph of ``scene`` (only the stages its outputs can use).

    ``progress`` switches the per-stage tqdm bars; it is not part of any hash.
    """
    box, law = scene.box(), scene.contact_law()
    d, c, t = scene.dem, scene.compare, scene.tdgl
    until = scene.until_tau()
    gt = group_taus(scene)
    seeded = d.initial == "seeded"

    def wrap(func):
        return lambda cfg, inputs, wd: func(cfg, inputs, wd, progress)

    st: dict[str, Stage] = {}
    st["dem"] = Stage(
        "dem",
        wrap(_dem),
        (),
        {
            "n": box.n,
            "box_length": box.L,
            "k_n": law.k_n,
            "eta_n": law.eta_n,
            "dt": scene.time_step(),
            "seed": d.seed,
            "initial": d.initial,
            "seed_amplitude": d.seed_amplitude,
            "seed_mode": d.seed_mode,
            "until_tau": until,
            "group_taus": gt,
            "samples": c.samples,
            "sample_every": c.sample_every,
            "checkpoint_seconds": d.checkpoint_seconds,
        },
    )
    st["history"] = Stage(
        "history", wrap(_history), ("dem",), {"band_mode": d.seed_mode, "modes": HISTORY_MODES}
    )
    st["coarse"] = Stage(
        "coarse",
        wrap(_coarse),
        ("dem",),
        {
            "taus": list(c.taus),
            "samples": c.samples,
            "fields": list(scene.coarse.fields),
            "grid": scene.coarse.grid,
            "width": scene.coarse.width,
        },
    )
    st["theory"] = Stage(
        "theory",
        wrap(_theory),
        (),
        {
            "nu0": box.nu0,
            "restitution": law.restitution,
            "eps": box.eps,
            "dissipation": scene.theory.dissipation,
        },
    )
    cal = scene.calibration
    st["calibrate"] = Stage(
        "calibrate",
        wrap(_calibrate),
        ("history", "theory"),
        {
            "fit": list(cal.fit),
            "start_tau": cal.start_tau,
            "modes": cal.modes,
            "fit_initial": cal.fit_initial,
            "order": t.order,
            "amplitude_scaling": c.amplitude_scaling,
        },
    )
    ex = scene.section("tdgl.explicit")
    st["explicit"] = Stage(
        "explicit",
        wrap(_explicit),
        (),
        {
            "explicit": dict(ex),
            "eps": box.eps,
            "nu0": box.nu0,
            "restitution": law.restitution,
        },
    )
    tdgl_until = t.until_tau if t.until_tau is not None else 4.0 * until
    coeff_stage = {"theory": "theory", "calibrated": "calibrate", "explicit": "explicit"}
    for src in t.sources:
        deps = (coeff_stage[src],) + (("history",) if t.initial == "dem" else ())
        st[f"tdgl_{src}"] = Stage(
            f"tdgl_{src}",
            wrap(_tdgl),
            deps,
            {
                "coefficients_stage": coeff_stage[src],
                "order": t.order,
                "grid": list(t.grid),
                "dt": t.dt,
                "initial": t.initial,
                "noise": t.noise,
                "seed": t.seed,
                "until_tau": tdgl_until,
                "projections": t.projections,
                "allow_unbounded": t.allow_unbounded,
                "amplitude_scaling": c.amplitude_scaling,
                "snapshot_taus": list(c.taus),
                "band_mode": d.seed_mode,
            },
        )
        st[f"reconstruction_{src}"] = Stage(
            f"reconstruction_{src}",
            wrap(_reconstruction),
            (f"tdgl_{src}", "theory"),
            {
                "tdgl_stage": f"tdgl_{src}",
                "drift": c.wavenumber_drift,
                "amplitude_scaling": c.amplitude_scaling,
            },
        )
    st["compare"] = Stage(
        "compare",
        wrap(_compare),
        ("coarse", "history", "theory")
        + tuple(f"tdgl_{s}" for s in t.sources)
        + tuple(f"reconstruction_{s}" for s in t.sources),
        {
            "sources": list(t.sources),
            "drift": c.wavenumber_drift,
            "amplitude_scaling": c.amplitude_scaling,
            "per_time": c.scaling == "per_time",
            "error_mean": c.error_mean,
            "start_tau": cal.start_tau,
        },
    )
    paper_case = "supercritical" if box.nu0 < 0.245 else "subcritical"
    figs = list(scene.outputs.figures)
    fig_deps = {
        "fig1_density": ("coarse", f"tdgl_{t.sources[0]}"),
        "fig2_fields": ("coarse",),
        "profiles": ("coarse", "compare"),
        "errors": ("compare",),
        "amplitude_history": ("compare", "theory"),
        "spectrum": ("theory",),
    }
    pdeps: list[str] = []
    for f in figs:
        for dep in fig_deps[f]:
            if dep not in pdeps:
                pdeps.append(dep)
    st["plots"] = Stage(
        "plots",
        wrap(_plots),
        tuple(pdeps),
        {
            "figures": figs,
            "dpi": scene.outputs.dpi,
            "primary": t.sources[0],
            "box_length": box.L,
            "paper_case": paper_case,
        },
    )
    rdeps = ["compare", "theory", "dem", "history", "coarse"]
    rdeps += [f"tdgl_{s}" for s in t.sources] + [f"reconstruction_{s}" for s in t.sources]
    if "calibrated" in t.sources:
        rdeps.append("calibrate")
    if "explicit" in t.sources:
        rdeps.append("explicit")
    notes = [
        "theta: the DEM's Eq. (cgtm) gives <|V|^2>/2; the TDGL's theta_0 + 2 theta_qc A cos "
        "is the hydrodynamic <|V|^2> and is halved before comparing (THEORY.md, 2nd finding).",
        f"q_zeta(tau): drift = {c.wavenumber_drift!r} ('paper' = q_c - tau as printed); "
        f"amplitude scaling {c.amplitude_scaling!r}.",
        f"Err: '{c.error_mean}' (mean over zeta points and the compare times tau > 0); "
        "the other reading is in report.json (err_table_other_mean).",
    ]
    st["report"] = Stage(
        "report",
        wrap(_report),
        tuple(rdeps),
        {
            "scene": scene.name,
            "description": scene.section("scene").description,
            "system": {
                "n": box.n,
                "L": box.L,
                "nu0": box.nu0,
                "eps": box.eps,
                "restitution": law.restitution,
                "dt": scene.time_step(),
                "until_tau": until,
                "initial": d.initial,
                "seed_amplitude": d.seed_amplitude if seeded else 0.0,
            },
            "sources": list(t.sources),
            "seeded": seeded,
            "paper_case": paper_case,
            "error_mean": c.error_mean,
            "figures": figs,
            "notes": notes,
        },
    )
    return st


def targets(scene: Scene) -> list[str]:
    """The stages the scene's outputs need (plan roots)."""
    out = []
    if scene.outputs.figures:
        out.append("plots")
    if scene.outputs.report:
        out.append("report")
    return out

"""Kelvin modes of the DEM against the theory's exact Kelvin dynamics and the TDGL operators.

A linear-response (fluctuation) test, no seeding: in a steady sheared DEM run the mode sums
``b(t) = (number, m V_x, m V_y, m |V|^2/2)`` of a sheared label (``m = 1, 2``) are followed
from a start ``t0`` along the label's advected lab wavevector

.. math::

    \\mathbf k(t_0 + s) = \\left(\\frac{2\\pi m}{L},\\;
    \\frac{2\\pi n'}{L} - \\frac{2\\pi m}{L}\\,\\gamma(t_0 + s)\\right),
    \\qquad \\gamma(t) = \\varepsilon t ,

(:func:`shearband.dem.kernels.modes.kelvin_mode_sums`, ``gamma`` the strain accumulated
since step 0).  The starts are the records whose lab ``k_y`` at ``t0`` is within
``window * 2 pi / L`` of ``2 pi n / L`` (``n' = n + round(m gamma0)``), so every start has the
same wavevector, ``(2 pi m / L, 2 pi n / L)`` up to the window.  Linear fluctuating
hydrodynamics (white noise) gives, for ``s > 0``,

.. math::

    C(s) = \\langle b(t_0 + s)\\, b(t_0)^H \\rangle = T\\, G(s)\\, T^{-1}\\, C(0),

``G`` the theory's 4x4 Kelvin propagator (:func:`shearband.theory.kelvin_evolution`) and ``T``
the map from the theory's fields ``(dnu, du, dw, dtheta)`` to the sums (docs/spectrum.md
section 1: ``b = (dnu/nu0, du, dw, (theta dnu/nu0 + dtheta)/2)``, ``theta = <|V|^2>`` of the
DEM).  The density element ``C_nn(s)/C_nn(0)`` is compared with that prediction (dissipation
``paper`` and ``enskog``) and with the TDGL's scalar propagator ``exp(int sigma ds)`` of the
label for the ``quadratic`` operator (``sigma_c - D (q - q_c)^2`` at the lab ``q(tau)``) and
the ``exact`` one (the theory's Kelvin amplitude ``A_K`` in the energy norm, least-stable
start, :func:`shearband.theory.kelvin.kelvin_log_amplitude`, which the exact operator
tabulates).  Errors: the scatter of independent blocks of starts (consecutive in ``t0``).

Two steps (the run takes about 2 min of one core at N = 1000, 104-108 s CPU):

    python docs/examples/kelvin_modes.py run --out /tmp/kelvin_run.npz
    python docs/examples/kelvin_modes.py analyse --data /tmp/kelvin_run.npz \\
        --figure docs/_static/kelvin_modes.png --json /tmp/kelvin_1.json
    python docs/examples/kelvin_modes.py compare /tmp/kelvin_1.json /tmp/kelvin_2.json

(the last line checks the errors with a second run, ``run --seed 2``, analysed likewise).

Units: ``t`` in ``2d/U``, ``tau = eps^2 t``, lengths in ``d``.  Nothing is fitted.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import time

import numpy as np

#: Target labels (m, n): the lab wavevector at the start is (2 pi m / L, 2 pi n / L).
LABELS = [(m, n) for m in (1, 2) for n in (-1, 0, 1, 2)]


def run(args: argparse.Namespace) -> None:
    """Steady sheared DEM run; Kelvin sums of every label a start could need, per record."""
    from shearband.dem import Simulation
    from shearband.dem.kernels.modes import kelvin_mode_sums
    from shearband.params import ContactLaw, ShearBox

    L = math.sqrt(args.n * math.pi / (4.0 * args.nu0))
    box = ShearBox(args.n, box_length=L)
    law = ContactLaw.from_restitution(args.restitution)
    sim = Simulation(box, law, seed=args.seed, threads=1)
    eps = 2.0 / L
    w0, c0 = time.perf_counter(), time.process_time()
    sim.advance(int(round(args.equilibrate / sim.dt)))
    every = max(1, int(round(args.record_every / sim.dt)))
    nrec = int(args.production / (every * sim.dt))
    ms = sorted({m for m, _ in LABELS})
    nmin = min(n for _, n in LABELS)
    nmax = max(n for _, n in LABELS)
    rec_t = np.empty(nrec)
    rec_theta = np.empty(nrec)
    ent_rec, ent_m, ent_n, ent_b = [], [], [], []
    for r in range(nrec):
        sim.advance(every)
        fr = sim.frame()
        gamma = sim.t * eps
        rec_t[r] = sim.t
        v = fr.velocities.copy()
        v[:, 0] -= eps * (fr.positions[:, 1] - 0.5 * L)
        rec_theta[r] = float(np.mean(np.sum(v * v, axis=1)))  # theory theta = <|V|^2>
        labs = []
        for m in ms:
            lo = math.floor(nmin + m * (gamma - args.max_strain) - 1)
            hi = math.ceil(nmax + m * gamma + 1)
            labs += [(m, k) for k in range(max(lo, nmin - 1), hi + 1)]
        lab = np.array(labs, dtype=np.int64)
        b = kelvin_mode_sums(fr.positions, fr.velocities, L, lab, gamma)
        ent_rec.append(np.full(len(labs), r))
        ent_m.append(lab[:, 0])
        ent_n.append(lab[:, 1])
        ent_b.append(b)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    meta = {
        "n": args.n,
        "nu0": args.nu0,
        "restitution": args.restitution,
        "box_length": L,
        "dt": sim.dt,
        "seed": args.seed,
        "equilibrate": args.equilibrate,
        "record_every_steps": every,
        "max_strain": args.max_strain,
        "wall_seconds": wall,
        "cpu_seconds": cpu,
    }
    np.savez_compressed(
        args.out,
        rec_t=rec_t,
        rec_theta=rec_theta,
        rec=np.concatenate(ent_rec),
        m=np.concatenate(ent_m),
        nl=np.concatenate(ent_n),
        b=np.concatenate(ent_b),
        meta=json.dumps(meta),
    )
    print(json.dumps(meta))


def load(path: str) -> dict:
    """The run's records and an index ``(m, n') -> (first record, offset)`` of its sums."""
    d = np.load(path)
    meta = json.loads(str(d["meta"]))
    rec, m, nl, b = d["rec"], d["m"], d["nl"], d["b"]
    order = np.lexsort((rec, nl, m))
    rec, m, nl, b = rec[order], m[order], nl[order], b[order]
    key = m * 1_000_000 + nl
    cuts = np.flatnonzero(np.diff(key)) + 1
    first = np.concatenate([[0], cuts])
    index = {}
    for f, e in zip(first, np.concatenate([cuts, [key.size]]), strict=True):
        assert np.all(np.diff(rec[f:e]) == 1), "a label's records must be consecutive"
        index[(int(m[f]), int(nl[f]))] = (int(rec[f]), int(f), int(e - f))
    return {"meta": meta, "t": d["rec_t"], "theta": d["rec_theta"], "b": b, "index": index}


def series_of(data: dict, m: int, n: int, window: float, nlag: int) -> tuple:
    """``b`` of every start of the target ``(m, n)`` at lags ``0..nlag`` (records)."""
    from shearband.modes.kelvin import kelvin_starts

    eps = 2.0 / data["meta"]["box_length"]
    strain = eps * data["t"]
    idx, label, delta = kelvin_starts(strain[: strain.size - nlag], m, n, window)
    rows = []
    for i, lab in zip(idx, label, strict=True):
        r0, off, cnt = data["index"][(m, int(lab))]
        j = off + (i - r0)
        assert i - r0 >= 0
        assert i - r0 + nlag < cnt
        rows.append(data["b"][j : j + nlag + 1])
    return np.stack(rows), delta


def tdgl_quadratic(coef, m: int, n: float, eps: float, taus: np.ndarray) -> np.ndarray:
    """``ln`` of the quadratic operator's propagator of the label (dominant of A, conj A).

    The lab ``q(tau) = pi n - pi m tau / eps`` (``zeta`` units); ``L = sigma_c - D (q -
    q_c)^2`` for the amplitude ``A`` and ``sigma_c - D (-q - q_c)^2`` for the conjugate
    partner that carries the same physical wave; the integral in closed form.
    """
    out = []
    for sign in (1.0, -1.0):
        u0 = sign * math.pi * n - coef.q_c
        u = u0 - sign * math.pi * m * taus / eps
        out.append(coef.sigma_c * taus - coef.D * (u0**3 - u**3) * eps / (3 * sign * math.pi * m))
    return np.maximum(out[0], out[1])


@functools.cache
def _coefficients(nu0: float, e: float, eps: float, dissipation: str):
    from shearband.theory import compute_coefficients

    return compute_coefficients(nu0, e, eps, dissipation, kelvin=False)


def models(meta: dict, theta: float, m: int, n: float, lags_t: np.ndarray, c0: np.ndarray):
    """Predicted ``C_nn(s)`` (not normalised) of the start wavevector ``(2pi m/L, 2pi n/L)``.

    Theory (paper, enskog): ``[T G T^{-1} C(0)]_nn``; TDGL quadratic / exact (coefficients
    of each dissipation): ``exp(int sigma) C_nn(0)``.
    """
    from shearband.compare.kelvin import fields_to_sums, kelvin_propagator, predicted_correlation
    from shearband.theory import BaseState
    from shearband.theory.kelvin import kelvin_log_amplitude

    L, nu0, e = meta["box_length"], meta["nu0"], meta["restitution"]
    eps = 2.0 / L
    kx, ky0 = 2 * math.pi * m / L, 2 * math.pi * n / L
    taus = eps**2 * lags_t
    T = fields_to_sums(nu0, theta)
    out = {}
    for d in ("paper", "enskog"):
        base = BaseState(nu0, e, eps, d)
        out[f"theory {d}"] = predicted_correlation(kelvin_propagator(base, kx, ky0, lags_t), T, c0)[
            :, 0, 0
        ]
    for d in ("paper", "enskog"):
        base = BaseState(nu0, e, eps, d)
        coef = _coefficients(nu0, e, eps, d)
        out[f"TDGL quadratic {d}"] = np.exp(tdgl_quadratic(coef, m, n, eps, taus)) * c0[0, 0]
        lam, _ = kelvin_log_amplitude(base, math.pi * m, math.pi * n, taus)
        out[f"TDGL exact {d}"] = np.exp(lam) * c0[0, 0]
    return out


def binned_models(meta, theta, m, n, lags_t, series, delta, window, bins):
    """:func:`models` summed over ``bins`` bins of the starts' residual ``delta``.

    Each bin contributes its share of ``C(0)`` propagated at its centre ``n + delta_b``, so
    the prediction averages over the same spread of start wavevectors as the DEM estimate.
    Returns the normalised ``C_nn(s)/C_nn(0)`` per model.
    """
    edges = np.linspace(-window, window, bins + 1)
    which = np.clip(np.digitize(delta, edges) - 1, 0, bins - 1)
    total: dict = {}
    c00 = 0.0
    for b in range(bins):
        sel = which == b
        if not np.any(sel):
            continue
        c0 = np.einsum("sf,sg->fg", series[sel, 0], series[sel, 0].conj()) / series.shape[0]
        c00 += c0[0, 0].real
        centre = 0.5 * (edges[b] + edges[b + 1])
        for name, y in models(meta, theta, m, n + centre, lags_t, c0).items():
            total[name] = total.get(name, 0.0) + y
    return {k: v / c00 for k, v in total.items()}


def analyse(args: argparse.Namespace) -> None:
    """Correlations of every target label, the deviation table and the figure."""
    from shearband.modes.kelvin import start_correlation

    data = load(args.data)
    meta = data["meta"]
    L = meta["box_length"]
    eps = 2.0 / L
    dt_rec = float(np.median(np.diff(data["t"])))
    nlag = int(meta["max_strain"] / (eps * dt_rec))
    lags_t = dt_rec * np.arange(nlag + 1)
    theta = float(np.mean(data["theta"]))
    results = []
    for m, n in LABELS:
        series, delta = series_of(data, m, n, args.window, nlag)
        pooled, per = start_correlation(series, args.blocks)
        dem = pooled[:, 0, 0] / pooled[0, 0, 0]
        rb = per[:, :, 0, 0] / per[:, :1, 0, 0]
        err_re = np.std(rb.real, axis=0, ddof=1) / math.sqrt(args.blocks)
        err_abs = np.std(np.abs(rb), axis=0, ddof=1) / math.sqrt(args.blocks)
        mod = binned_models(meta, theta, m, n, lags_t, series, delta, args.window, args.bins)
        below = np.flatnonzero(np.abs(dem) < math.exp(-1.0))
        ldec = int(below[0]) if below.size else nlag
        sl = slice(1, ldec + 1)
        dev = {}
        for name, r in mod.items():
            dev[name] = {
                "re": float(np.sqrt(np.mean(((r.real - dem.real)[sl] / err_re[sl]) ** 2))),
                "re_plain": float(np.sqrt(np.mean((r.real - dem.real)[sl] ** 2))),
                "abs": float(np.sqrt(np.mean(((np.abs(r) - np.abs(dem))[sl] / err_abs[sl]) ** 2))),
            }
        # binning systematics: half the bins, largest change over the decay, in DEM errors
        half = binned_models(
            meta, theta, m, n, lags_t, series, delta, args.window, max(1, args.bins // 2)
        )
        syst = max(float(np.max(np.abs(half[k].real - mod[k].real)[sl] / err_re[sl])) for k in mod)
        results.append(
            {
                "m": m,
                "n": n,
                "starts": int(series.shape[0]),
                "decay_strain": float(eps * lags_t[ldec]),
                "bin_systematic": syst,
                "dem": dem,
                "err_re": err_re,
                "models": mod,
                "deviation": dev,
            }
        )
    strain = eps * lags_t
    print(
        f"N = {meta['n']}, nu0 = {meta['nu0']}, e = {meta['restitution']}, L = {L:.2f}, "
        f"recorded t = {data['t'][-1] - data['t'][0]:.0f}, <|V|^2> = {theta:.5f}, "
        f"blocks = {args.blocks}, window = {args.window}"
    )
    names = list(results[0]["models"])
    print("| (m, n) | starts | decay strain | " + " | ".join(names) + " |")
    print("|---" * (3 + len(names)) + "|")
    for r in results:
        cells = [f"{r['deviation'][k]['re']:.1f} / {r['deviation'][k]['abs']:.1f}" for k in names]
        print(
            f"| ({r['m']}, {r['n']}) | {r['starts']} | {r['decay_strain']:.2f} | "
            + " | ".join(cells)
            + " |"
        )
    print("plain rms of Re C_nn/C_nn(0) - DEM over the decay (median DEM error in brackets):")
    for r in results:
        med = float(np.median(r["err_re"][1 : int(round(r["decay_strain"] / strain[1])) + 1]))
        cells = [f"{r['deviation'][k]['re_plain']:.3f}" for k in names]
        print(f"| ({r['m']}, {r['n']}) | ({med:.4f}) | " + " | ".join(cells) + " |")
    print(
        f"binning systematic ({args.bins} vs {max(1, args.bins // 2)} bins of the start "
        "wavevector, largest change of any model over the decay, in DEM errors):"
    )
    print(", ".join(f"({r['m']},{r['n']}): {r['bin_systematic']:.2f}" for r in results))
    if args.json:
        from shearband.io import write_json

        write_json(args.json, {"meta": meta, "theta": theta, "strain": strain, "labels": results})
    if args.figure:
        figure(results, strain, args.figure)


def figure(results: list, strain: np.ndarray, path: str) -> None:
    """``Re C_nn(s)/C_nn(0)`` against the strain since the start, four labels with the DEM's
    error band (:func:`shearband.plots.kelvin.kelvin_modes_figure`)."""
    from shearband.plots.kelvin import kelvin_modes_figure

    kelvin_modes_figure(path, strain, results)


def compare(args: argparse.Namespace) -> None:
    """Two independent runs' DEM curves against each other, in their combined errors."""
    from shearband.io import read_json

    a, b = read_json(args.json[0], "analysis"), read_json(args.json[1], "analysis")
    strain = np.asarray(a["strain"])
    print("| (m, n) | rms z | max abs z |  (z = (DEM_1 - DEM_2)/combined error, Re, to the decay)")
    for ra, rb in zip(a["labels"], b["labels"], strict=True):
        da = np.array([complex(*x) for x in ra["dem"]]).real
        db = np.array([complex(*x) for x in rb["dem"]]).real
        err = np.hypot(ra["err_re"], rb["err_re"])
        sl = slice(1, int(np.searchsorted(strain, ra["decay_strain"])) + 1)
        z = (da - db)[sl] / err[sl]
        print(
            f"| ({ra['m']}, {ra['n']}) | {np.sqrt(np.mean(z**2)):.2f} | {np.max(np.abs(z)):.2f} |"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="DEM run writing the Kelvin sums (npz)")
    r.add_argument("--out", required=True)
    r.add_argument("--n", type=int, default=1000)
    r.add_argument("--nu0", type=float, default=0.30)
    r.add_argument("--restitution", type=float, default=0.905)
    r.add_argument("--seed", type=int, default=1)
    r.add_argument("--equilibrate", type=float, default=1500.0, help="t before recording")
    r.add_argument("--production", type=float, default=50000.0, help="recorded t")
    r.add_argument("--record-every", type=float, default=1.0, help="t between records")
    r.add_argument("--max-strain", type=float, default=3.0, help="longest lag (strain)")
    a = sub.add_parser("analyse", help="correlations, table and figure")
    a.add_argument("--data", required=True)
    a.add_argument("--figure", default=None)
    a.add_argument("--blocks", type=int, default=10)
    a.add_argument("--window", type=float, default=0.1, help="start residual, 2 pi / L")
    a.add_argument("--bins", type=int, default=6, help="bins of the start residual")
    a.add_argument("--json", default=None)
    c = sub.add_parser("compare", help="two runs' analyses (--json files) against each other")
    c.add_argument("json", nargs=2)
    args = ap.parse_args()
    {"run": run, "analyse": analyse, "compare": compare}[args.cmd](args)


if __name__ == "__main__":
    main()

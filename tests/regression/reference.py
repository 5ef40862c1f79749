"""Stored copies of two results, to prove that a refactoring changed no number.

Made with ``python -m tests.regression.reference --write`` (from the repository root) before
the re-layering of shearband 0.2 (the quick scene's ``report.json`` numbers and a short DEM
trajectory).  Regenerate only when a change is *meant* to move these numbers, and say why in
the commit message.

The DEM copy holds every frame's positions and velocities (float64, compared bit for bit:
the DEM kernels fix their summation order, and the copy is equal to the last bit on the
machine that wrote it and on CI's). The quick-scene copy holds every leaf of ``report.json``
except timings and versions, flattened to ``path -> value``. Its string leaves are compared
exactly, except the prose sentences named in :data:`PROSE`; its numbers to the tolerances of
:data:`TOLERANCES`, derived from the measured variation of the scene between environments
(see there): unlike the DEM, the report's numbers pass through LAPACK (whose kernels
OpenBLAS picks by CPU), through the coarse graining's per-thread partial sums (their
grouping follows numba's thread count) and through least-squares fits and the theory's TDGL
run, which amplify those last-bit differences.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import math
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
DEM_COPY = HERE / "dem_reference.npz"
QUICK_COPY = HERE / "quick_report_reference.json"

#: Keys of report.json that are not results (timings, versions, machine, file names; ``fields``
#: lists the field files by their stage directories, whose names carry code hashes).
VOLATILE = ("stage_seconds", "version", "system", "figures", "fields")

#: The short DEM run of the stored copy (seeded layer, crosses the Lees-Edwards boundary,
#: several list rebuilds and one reorder).
DEM_RUN = dict(n=256, area_fraction=0.3, seed=3, seed_amplitude=0.3, steps=(0, 1500, 3000))


def dem_frames(tmp: Path) -> dict[str, np.ndarray]:
    """Run the short DEM of the copy and return its frames as arrays."""
    import h5py

    from shearband import ShearBox
    from shearband.dem import Simulation

    box = ShearBox(DEM_RUN["n"], area_fraction=DEM_RUN["area_fraction"])
    sim = Simulation(
        box, seed=DEM_RUN["seed"], initial="seeded", seed_amplitude=DEM_RUN["seed_amplitude"]
    )
    ts = [s * sim.dt for s in DEM_RUN["steps"]]
    path = tmp / "dem.h5"
    sim.run(snapshot_ts=ts, path=path, progress=False)
    with h5py.File(path, "r") as f:
        return {
            "position": np.asarray(f["particles/all/position/value"]),
            "velocity": np.asarray(f["particles/all/velocity/value"]),
            "id": np.asarray(f["particles/all/id/value"]),
            "step": np.asarray(f["particles/all/position/step"]),
            "offset": np.asarray(f["observables/lees_edwards_offset/value"]),
        }


def flatten(obj, prefix: str = "") -> dict[str, object]:
    """``{"a/b/0": leaf}`` for every leaf of a JSON object (NaN, "nan" and null are NaN)."""
    out: dict[str, object] = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            if not prefix and k in VOLATILE:
                continue
            out.update(flatten(v, f"{prefix}{k}/"))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out.update(flatten(v, f"{prefix}{i}/"))
    else:
        if obj is None or (isinstance(obj, str) and obj.lower() in ("nan", "inf", "-inf")):
            obj = float("nan") if obj is None else float(obj)
        out[prefix.rstrip("/")] = obj
    return out


def quick_report(tmp: Path) -> dict:
    """Run the packaged quick scene into ``tmp`` and return its report.json."""
    from shearband.scenes import load_scene
    from shearband.scenes.run import run_scene

    out = tmp / "quick"
    run_scene(load_scene("quick"), out, progress=False, say=lambda *a, **k: None)
    return json.loads((out / "report.json").read_text())


#: String leaves that are prose: sentences that quote rounded numbers or explain a choice;
#: they may be reworded.  Every other string leaf (regime, fitted and undetermined parameter
#: names, operator, dissipation, source, method, units, status) must be equal.
PROSE = (
    "answer/*",
    "summary",
    "description",
    "notes/*",
    "dem_band_statement",
    "theory_band_statement",
    "calibration/message",
    "calibration/reasons/*",
    "hydro/placement/sentence",
)

#: ``(pattern, rtol, atol)`` of the numbers, first match wins: ``|x - y| <= rtol |y| + atol``.
#:
#: Derived from the measured variation of the quick scene (``python -m
#: tests.regression.reference --spread FILE ...`` prints it for report copies made under
#: different settings).  Measured on the 2-core AMD EPYC of CI (numpy 2.4.6, scipy 1.17.1,
#: numba 0.68.1, OpenBLAS 0.3.31 with DYNAMIC_ARCH) against the default run there, largest
#: relative difference of any leaf:
#:
#: * the stored copy (written on another machine): 2.8e-6 (``*/stderr/*``), 2.1e-6
#:   (``calibration/screening_intervals``), 6.1e-8 elsewhere (the DEM band's fitted rate
#:   1.3e-9, which no setting below moves; the code that wrote the copy gives the same
#:   bits as today's on CI's machine, so these are the environment's differences);
#: * ``NUMBA_NUM_THREADS=1`` (the coarse graining's partial sums in another grouping): 2.1e-6
#:   (``*/stderr/*``), 1.2e-7 elsewhere;
#: * ``OPENBLAS_CORETYPE=Prescott`` (generic LAPACK kernels instead of the CPU's): 3.9e-6
#:   (``*/stderr/*``), 1.2e-6 (``calibration/screening_intervals``), 7.3e-8 elsewhere;
#:   Sandybridge, Nehalem and Prescott kernels each move the theory's ``sigma_c`` in the
#:   last bit and its ``D1_table`` by up to 2e-10;
#: * ``OPENBLAS_NUM_THREADS=1``: no leaf moves (bit for bit equal);
#: * absolute: leaves that are round-off zeros (eigenvector components of size 1e-17) move by
#:   up to 8.8e-17.
#:
#: The tolerances are about ten times these: ``stderr`` leaves (standard errors of
#: ill-conditioned scaling-factor fits) and the calibration's screening intervals 4e-5, every
#: other number 1e-6, and 1e-15 absolute for all.  The physics changes that regenerated the
#: copy moved some of its numbers by 1e-3 to tens of per cent.
TOLERANCES = (
    ("*/stderr/*", 4e-5, 1e-15),
    ("*/stderr", 4e-5, 1e-15),
    ("calibration/screening_intervals/*", 4e-5, 1e-15),
    ("*", 1e-6, 1e-15),
)


def tolerance(key: str, tolerances=TOLERANCES) -> tuple[float, float]:
    """``(rtol, atol)`` of a leaf: the first pattern of ``tolerances`` that matches."""
    for pattern, rtol, atol in tolerances:
        if fnmatch.fnmatchcase(key, pattern):
            return rtol, atol
    return 0.0, 0.0


def is_prose(key: str) -> bool:
    """Whether the string leaf ``key`` is prose (see :data:`PROSE`)."""
    return any(fnmatch.fnmatchcase(key, p) for p in PROSE)


def leaves_differ(a: dict[str, object], b: dict[str, object], tolerances=TOLERANCES) -> list[str]:
    """Keys whose values differ: numbers beyond their tolerance (NaN equals NaN), strings
    unless prose, anything else (booleans, types) when unequal."""
    bad = [f"{k}: only in one" for k in sorted(set(a) ^ set(b))]
    for k in sorted(set(a) & set(b)):
        x, y = a[k], b[k]
        number = (int, float)
        if isinstance(x, number) and isinstance(y, number) and not isinstance(x, bool):
            if isinstance(y, bool):
                bad.append(f"{k}: {x!r} != {y!r}")
                continue
            if math.isnan(x) and math.isnan(y):
                continue
            rtol, atol = tolerance(k, tolerances)
            if not abs(x - y) <= rtol * abs(y) + atol:
                bad.append(f"{k}: {x!r} != {y!r} (rtol {rtol:g}, atol {atol:g})")
        elif isinstance(x, str) and isinstance(y, str) and is_prose(k):
            continue  # prose may be reworded; names, labels and units may not change
        elif type(x) is not type(y) or x != y:
            bad.append(f"{k}: {x!r} != {y!r}")
    return bad


def spread(copies: dict[str, dict[str, object]], reference: dict[str, object]) -> list[str]:
    """For each copy, its largest relative difference from ``reference`` in each tolerance
    class (leaves with an absolute difference below 1e-15 count as equal) and its largest
    absolute difference: the measurement behind :data:`TOLERANCES`."""
    lines = []
    for name, copy in copies.items():
        worst: dict[str, tuple[float, str]] = {}
        absolute = (0.0, "")
        for k, x in reference.items():
            y = copy.get(k)
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (x, y)):
                continue
            assert isinstance(x, (int, float))
            assert isinstance(y, (int, float))
            if math.isnan(x) and math.isnan(y):
                continue
            d = abs(x - y)
            absolute = max(absolute, (d, k))
            rel = d / abs(x) if d > 1e-15 and x != 0 else 0.0
            cls = next(p for p, *_ in (*TOLERANCES, ("*",)) if fnmatch.fnmatchcase(k, p))
            worst[cls] = max(worst.get(cls, (0.0, "")), (rel, k))
        lines.append(
            f"{name}: "
            + "; ".join(f"{c}: {r:.2g} ({k})" for c, (r, k) in sorted(worst.items()))
            + f"; absolute {absolute[0]:.2g} ({absolute[1]})"
        )
    return lines


def load_copy(path: Path) -> dict[str, object]:
    """A stored (flattened) copy, its nulls read as NaN."""
    stored = json.loads(Path(path).read_text())
    return {k: (float("nan") if v is None else v) for k, v in stored.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write the stored copies")
    ap.add_argument(
        "--flat",
        type=Path,
        help="write this run's flattened quick-scene report to FLAT (run it under other "
        "settings, e.g. NUMBA_NUM_THREADS=1 or OPENBLAS_CORETYPE=Prescott, for --spread)",
    )
    ap.add_argument(
        "--spread",
        type=Path,
        nargs="+",
        metavar="FILE",
        help="print each flattened copy's largest difference from the first FILE (and the "
        "stored copy's) per tolerance class; runs nothing",
    )
    args = ap.parse_args()
    if args.spread:
        ref = load_copy(args.spread[0])
        copies = {str(p): load_copy(p) for p in args.spread[1:]}
        copies["stored copy"] = load_copy(QUICK_COPY)
        print("\n".join(spread(copies, ref)))
        return
    with tempfile.TemporaryDirectory() as d:
        frames = dem_frames(Path(d)) if args.write else {}
        report = flatten(quick_report(Path(d)))
    if args.flat:
        args.flat.write_text(json.dumps(report, indent=0, sort_keys=True) + "\n")
    if args.write:
        np.savez_compressed(DEM_COPY, **frames)
        QUICK_COPY.write_text(json.dumps(report, indent=0, sort_keys=True) + "\n")
        print(f"wrote {DEM_COPY} and {QUICK_COPY} ({len(report)} numbers)")


if __name__ == "__main__":
    main()

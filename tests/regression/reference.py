"""Stored copies of two results, to prove that a refactoring changed no number.

Made with ``python -m tests.regression.reference --write`` (from the repository root) before
the re-layering of shearband 0.2 (the quick scene's ``report.json`` numbers and a short DEM
trajectory).  Regenerate only when a change is *meant* to move these numbers, and say why in
the commit message.

The DEM copy holds every frame's positions and velocities (float64, compared bit for bit); the
quick-scene copy holds every leaf of ``report.json`` except timings and versions, flattened
to ``path -> value``; its numbers (not its prose, which may be reworded) are compared to 1e-9
relative (the numbers pass through scipy fits whose
last digits may depend on the CPU's vector unit; on the machine that wrote the copy they are
equal to the last bit).
"""

from __future__ import annotations

import argparse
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
    from shearband.scenes.commands import run_scene

    out = tmp / "quick"
    run_scene(load_scene("quick"), out, progress=False, say=lambda *a, **k: None)
    return json.loads((out / "report.json").read_text())


def numbers_differ(a: dict[str, object], b: dict[str, object], rtol: float = 1e-9) -> list[str]:
    """Keys whose values differ (numbers beyond ``rtol``, anything else when unequal)."""
    bad = [f"{k}: only in one" for k in sorted(set(a) ^ set(b))]
    for k in sorted(set(a) & set(b)):
        x, y = a[k], b[k]
        if isinstance(x, (int, float)) and isinstance(y, (int, float)) and not isinstance(x, bool):
            if math.isnan(x) and math.isnan(y):
                continue
            if not math.isclose(x, y, rel_tol=rtol, abs_tol=1e-300):
                bad.append(f"{k}: {x!r} != {y!r}")
        elif isinstance(x, str) and isinstance(y, str):
            continue  # prose (notes, statements) may be reworded; numbers may not change
        elif x != y:
            bad.append(f"{k}: {x!r} != {y!r}")
    return bad


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write the stored copies")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        frames = dem_frames(Path(d))
        report = flatten(quick_report(Path(d)))
    if args.write:
        np.savez_compressed(DEM_COPY, **frames)
        QUICK_COPY.write_text(json.dumps(report, indent=0, sort_keys=True) + "\n")
        print(f"wrote {DEM_COPY} and {QUICK_COPY} ({len(report)} numbers)")


if __name__ == "__main__":
    main()

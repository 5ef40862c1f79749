"""Fixtures of the coarse-graining tests: small H5MD trajectory files in the shared layout."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import h5py
import numpy as np
import pytest


def write_h5md(
    path: Path,
    box_length: float,
    frames: Sequence[dict],
    parameters: dict | None = None,
    truncate: dict[str, int] | None = None,
) -> Path:
    """Write frames in the shearband trajectory layout (COMMON.md), like shearband.dem.

    Each frame is a dict with ``positions`` (N, 2), ``velocities`` (N, 2), ``offset``,
    ``tau``, ``time``, ``step``, ``group``.  ``truncate`` maps a frame dataset name
    (``position``, ``velocity``, ``tau``, ``offset``, ``group``) to the number of frames to
    keep, imitating a writer killed between the datasets of one frame.
    """
    truncate = truncate or {}
    n = len(frames)
    L = float(box_length)

    def length(name: str) -> int:
        return truncate.get(name, n)

    with h5py.File(path, "w") as f:
        h5 = f.create_group("h5md")
        h5.attrs["version"] = [1, 1]
        h5.create_group("author").attrs["name"] = "test"
        cr = h5.create_group("creator")
        cr.attrs["name"] = "shearband"
        cr.attrs["version"] = "0.1.0"
        part = f.create_group("particles/all")
        box = part.create_group("box")
        box.attrs["dimension"] = 2
        box.attrs["boundary"] = ["periodic", "periodic"]
        box.create_dataset("edges", data=np.array([L, L]))

        def series(group, name, key, dtype=float):
            m = length(name)
            g = group.create_group(key) if key not in group else group[key]
            vals = [np.asarray(fr[_SRC[name]], dtype=dtype) for fr in frames[:m]]
            shape = vals[0].shape if vals else ()
            g.create_dataset(
                "value",
                data=np.array(vals, dtype=dtype).reshape((m, *shape)),
                maxshape=(None, *shape),
            )
            g.create_dataset("step", data=np.array([fr["step"] for fr in frames[:m]], np.int64))
            g.create_dataset("time", data=np.array([fr["time"] for fr in frames[:m]], float))

        series(part, "position", "position")
        series(part, "velocity", "velocity")
        nmin = min(length("position"), length("velocity"))
        ids = np.tile(np.arange(len(frames[0]["positions"]), dtype=np.int64), (nmin, 1))
        part.create_group("id").create_dataset("value", data=ids)
        obs = f.create_group("observables")
        series(obs, "tau", "tau")
        series(obs, "offset", "lees_edwards_offset")
        series(obs, "group", "sample_group", dtype=np.int64)
        p = f.create_group("parameters")
        base = {
            "n": len(frames[0]["positions"]),
            "box_length": L,
            "area_fraction": len(frames[0]["positions"]) * np.pi / (4 * L * L),
            "eps": 2.0 / L,
            "shear_velocity": 2.0,
            "initial": "random",
        }
        base.update(parameters or {})
        for k, v in base.items():
            p.attrs[k] = v
    return path


_SRC = {
    "position": "positions",
    "velocity": "velocities",
    "tau": "tau",
    "offset": "offset",
    "group": "group",
}


def random_frames(
    rng: np.random.Generator,
    n: int,
    box_length: float,
    snapshot_taus: Sequence[float],
    samples: int,
    temperature: float = 0.01,
) -> list[dict]:
    """Uniform random disks with a linear shear profile plus Maxwellian noise."""
    L = box_length
    eps = 2.0 / L
    frames = []
    step = 0
    for g, tau in enumerate(snapshot_taus):
        for k in range(samples):
            pos = rng.uniform(0.0, L, (n, 2))
            vel = rng.normal(0.0, np.sqrt(temperature), (n, 2))
            vel[:, 0] += eps * (pos[:, 1] - L / 2)
            t = tau / eps**2 + 0.01 * (k - samples // 2)
            frames.append(
                {
                    "positions": pos,
                    "velocities": vel,
                    "offset": (2.0 * t) % L,
                    "tau": eps**2 * t,
                    "time": t,
                    "step": step,
                    "group": g,
                }
            )
            step += 10
    return frames


@pytest.fixture
def trajectory_writer():
    """The :func:`write_h5md` helper."""
    return write_h5md


@pytest.fixture
def frame_maker():
    """The :func:`random_frames` helper."""
    return random_frames

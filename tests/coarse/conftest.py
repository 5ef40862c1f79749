"""Fixtures of the coarse-graining tests: small H5MD trajectory files in the shared layout."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import h5py
import numpy as np
import pytest

from shearband.io import Frame, H5MDWriter


def write_h5md(
    path: Path,
    box_length: float,
    frames: Sequence[dict],
    parameters: dict | None = None,
    truncate: dict[str, int] | None = None,
) -> Path:
    """Write frames with the package's H5MD writer (:class:`shearband.io.H5MDWriter`).

    Each frame is a dict with ``positions`` (N, 2), ``velocities`` (N, 2), ``offset``,
    ``tau``, ``time``, ``step``, ``group``.  ``truncate`` maps a frame dataset name
    (``position``, ``velocity``, ``tau``, ``offset``, ``group``) to the number of frames to
    keep, imitating a writer killed between the datasets of one frame.
    """
    n = len(frames[0]["positions"])
    L = float(box_length)
    base = {
        "n": n,
        "box_length": L,
        "area_fraction": n * np.pi / (4 * L * L),
        "eps": 2.0 / L,
        "shear_velocity": 2.0,
        "initial": "random",
    }
    base.update(parameters or {})
    with H5MDWriter(path, n, L, base) as w:
        for fr in frames:
            w.append_frame(
                Frame(
                    positions=fr["positions"],
                    velocities=fr["velocities"],
                    box_length=L,
                    offset=fr["offset"],
                    tau=fr["tau"],
                    time=fr["time"],
                    step=fr["step"],
                    sample_group=fr["group"],
                )
            )
    with h5py.File(path, "r+") as f:
        for name, keep in (truncate or {}).items():
            for ds in ("value", "step", "time"):
                f[f"{_GROUPS[name]}/{ds}"].resize(keep, axis=0)
    return path


_GROUPS = {
    "position": "particles/all/position",
    "velocity": "particles/all/velocity",
    "tau": "observables/tau",
    "offset": "observables/lees_edwards_offset",
    "group": "observables/sample_group",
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


@pytest.fixture
def snapshot_file(tmp_path):
    """``make(seed, n, taus, samples) -> (path, frames)``: a 12 d box of ``n`` random disks
    with ``samples`` frames around each snapshot time of ``taus`` (stored as parameters)."""

    def make(seed: int, n: int, taus: Sequence[float], samples: int):
        frames = random_frames(np.random.default_rng(seed), n, 12.0, list(taus), samples)
        parameters = {"snapshot_taus": np.array(taus), "samples": samples}
        return write_h5md(tmp_path / "run.h5", 12.0, frames, parameters=parameters), frames

    return make

r"""One steady uniform-shear DEM run: its specification, its files, its block averages.

A :class:`ShearPoint` fixes a run completely (area fraction, restitution, N, seed, strains,
sampling).  :func:`run_point` carries it out with :class:`shearband.dem.Simulation` in a work
directory, resumably:

* ``STEM.json`` (the result) exists and belongs to the same point: it is returned, nothing runs;
* ``STEM.npz`` (the checkpoint, written every minute) exists and belongs to the same point:
  the run is resumed from it (:meth:`Simulation.resume`);
* otherwise the run starts afresh.

The trajectory ``STEM.h5`` holds the observables ``temperature``, ``pressure_tensor``,
``pressure_tensor_contact`` and ``dissipation`` every ``observables_every`` steps
(:mod:`shearband.dem.observables`) and a few frames at the end (the homogeneity check).

Strain: the box is sheared at :math:`\epsilon' = U_{le} / L` (:math:`2/L` in :math:`1/(2d/U)`, the
paper's ``eps``), so a strain ``gamma`` takes the time :math:`t = \gamma / \epsilon'`.  The first
``warmup_strain`` is cut; the rest is split into ``blocks`` consecutive blocks of equal length whose
means are the result (block means are nearly independent when a block spans several strain units,
the stress correlation time being below one strain unit; the analysis checks this by comparing
errors from blocks and from seeds).

This module measures only (it imports no theory).
"""

from __future__ import annotations

import logging
import math
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..dem.config import SimulationConfig, check_int
from ..io import open_trajectory, read_json, write_json
from ..params import ContactLaw, ShearBox, check_range

logger = logging.getLogger(__name__)

__all__ = ["STRESS_OBSERVABLES", "ShearPoint", "block_means", "homogeneity", "run_point"]

#: The observables a rheology run records.
STRESS_OBSERVABLES: tuple[str, ...] = (
    "temperature",
    "pressure_tensor",
    "pressure_tensor_contact",
    "dissipation",
)

#: Frames written at the end of a run for the homogeneity check.
CHECK_FRAMES: int = 5

#: Wall-clock seconds between checkpoints of a run.
CHECKPOINT_EVERY_S: float = 60.0


@dataclass(frozen=True)
class ShearPoint:
    """One steady-shear run (paper units: length ``d``, time :math:`2d/U`, velocity :math:`U/2`).

    Parameters
    ----------
    area_fraction : float
        ``nu`` in (0, 0.8).
    restitution : float
        Normal restitution ``e`` in (0, 1); the contact law is
        :meth:`ContactLaw.from_restitution` (the paper's spring ``k_n``).
    n : int
        Number of disks (>= 16).
    seed : int
        Seed of the random initial state (>= 0).
    warmup_strain, measure_strain : float
        Strain cut at the start (>= 0) and strain measured after it (> 0).
    observables_every : int
        Steps between observable rows (>= 1).
    blocks : int
        Blocks the measurement is split into (>= 2).
    noise : float
        Standard deviation of the initial peculiar velocity per component (:math:`U/2`, > 0);
        a value near the steady state shortens the warm-up.
    """

    area_fraction: float
    restitution: float
    n: int
    seed: int
    warmup_strain: float
    measure_strain: float
    observables_every: int = 20
    blocks: int = 10
    noise: float = 0.05

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(
            self,
            "area_fraction",
            check_range(
                "area_fraction", self.area_fraction, 0.0, 0.8, low_open=True, high_open=True
            ),
        )
        put(
            self,
            "restitution",
            check_range("restitution", self.restitution, 0.0, 1.0, low_open=True, high_open=True),
        )
        put(self, "n", check_int("n", self.n, 16))
        put(self, "seed", check_int("seed", self.seed, 0))
        put(self, "warmup_strain", check_range("warmup_strain", self.warmup_strain, 0.0, None))
        put(
            self,
            "measure_strain",
            check_range("measure_strain", self.measure_strain, 0.0, None, low_open=True),
        )
        put(self, "observables_every", check_int("observables_every", self.observables_every, 1))
        put(self, "blocks", check_int("blocks", self.blocks, 2))
        put(self, "noise", check_range("noise", self.noise, 0.0, None, low_open=True))

    # -- derived --------------------------------------------------------------------------
    def box(self) -> ShearBox:
        r"""The box (:math:`L = \sqrt{N \pi / (4 \nu)}`)."""
        return ShearBox(self.n, area_fraction=self.area_fraction)

    def contact(self) -> ContactLaw:
        """The contact law."""
        return ContactLaw.from_restitution(self.restitution)

    def config(self) -> SimulationConfig:
        """The DEM run of the point (its random start; the lattice start of a dense point
        takes the box, contact law and seed from here, :func:`start`).
        """
        return SimulationConfig(self.box(), self.contact(), seed=self.seed, noise=self.noise)

    @property
    def stem(self) -> str:
        """File name stem in the work directory."""
        return f"nu{self.area_fraction:.4f}_n{self.n}_seed{self.seed}"

    def to_dict(self) -> dict[str, Any]:
        """Plain values (stored with the result; a resumed scan compares them)."""
        return asdict(self)

    def cost(self) -> float:
        """Particle-steps of the run (for planning: N times the number of steps)."""
        box, c = self.box(), self.contact()
        steps = (self.warmup_strain + self.measure_strain) / (box.eps * c.default_time_step())
        return float(self.n * steps)


def block_means(series: dict[str, Any], point: ShearPoint, eps: float) -> dict[str, Any]:
    r"""Means of the measured part of the series in ``point.blocks`` equal blocks.

    Parameters
    ----------
    series : dict
        ``time`` (:math:`2d/U`) and the values of :data:`STRESS_OBSERVABLES` by name (rows).
    point : ShearPoint
    eps : float
        Shear rate :math:`U_{le} / L` (:math:`1/(2d/U)`).

    Returns
    -------
    dict
        ``rows`` used, ``strain`` range, and per block (lists of length ``blocks``): ``Pxx, Pxy,
        Pyy`` (total), ``Cxx, Cxy, Cyy`` (contact), ``T`` (:math:`\langle \lvert V\rvert ^2 \rangle
        /2`) and ``Gamma`` (dissipated power).
    """
    strain = eps * np.asarray(series["time"], dtype=float)
    keep = strain >= point.warmup_strain - 1e-12
    idx = np.flatnonzero(keep)
    nb = point.blocks
    if idx.size < nb:
        raise ValueError(
            f"only {idx.size} rows after the warm-up strain {point.warmup_strain}: fewer than "
            f"blocks = {nb}"
        )
    edges = np.linspace(0, idx.size, nb + 1).astype(int)
    p = np.asarray(series["pressure_tensor"])[idx]
    c = np.asarray(series["pressure_tensor_contact"])[idx]
    cols = {
        "Pxx": p[:, 0, 0],
        "Pxy": p[:, 0, 1],
        "Pyy": p[:, 1, 1],
        "Cxx": c[:, 0, 0],
        "Cxy": c[:, 0, 1],
        "Cyy": c[:, 1, 1],
        "T": np.asarray(series["temperature"])[idx],
        "Gamma": np.asarray(series["dissipation"])[idx],
    }
    out: dict[str, Any] = {
        "rows": int(idx.size),
        "strain": [float(strain[idx[0]]), float(strain[idx[-1]])],
    }
    for name, v in cols.items():
        out[name] = [float(v[edges[k] : edges[k + 1]].mean()) for k in range(nb)]
    return out


def homogeneity(frames: list[Any], box: ShearBox, shear_velocity: float) -> dict[str, float]:
    r"""Is the sheared state uniform?  Layering and velocity-profile checks of a few frames.

    Parameters
    ----------
    frames : list
        Trajectory frames (each with ``positions`` in ``d`` and ``velocities`` in :math:`U/2`).
    box : ShearBox
        The run's box (side ``L`` in ``d``, ``N`` disks).
    shear_velocity : float
        The Lees-Edwards image velocity ``U_le`` in :math:`U/2`; the linear profile
        :math:`U_{le} (y - L/2) / L` is subtracted from :math:`V_x`.

    Returns
    -------
    dict
        ``layering``: the largest :math:`|\sum_j e^{2\pi i m y_j / L}|^2 / N` over
        :math:`m = 1, 2, 3` and the frames (about 1 for a uniform gas, times its structure
        factor; much larger for layers or a band); ``profile``: the largest
        :math:`|\langle V_x\rangle_\mathrm{slab}| / \sqrt{\langle V_x^2\rangle/n_\mathrm{slab}}`
        over 8 slabs in :math:`y` and the frames (about 1 when the mean flow is the linear
        profile; much larger for shear localisation). Both dimensionless.
    """
    L = box.box_length
    lay = 0.0
    prof = 0.0
    for f in frames:
        y = f.positions[:, 1]
        for m in (1, 2, 3):
            z = np.exp(2j * math.pi * m * y / L).sum()
            lay = max(lay, float(abs(z) ** 2 / box.n))
        vx = f.velocities[:, 0] - shear_velocity / L * (y - L / 2)
        slab = np.minimum((y / L * 8).astype(int), 7)
        for k in range(8):
            v = vx[slab == k]
            if v.size > 1:
                prof = max(prof, float(abs(v.mean()) / math.sqrt((v @ v) / v.size / v.size)))
    return {"layering": lay, "profile": prof}


#: Above this area fraction the run starts from a lattice (random insertion jams near 0.55).
LATTICE_START_ABOVE: float = 0.5


def start(point: ShearPoint) -> Any:
    r"""The initial :class:`~shearband.dem.Simulation` of a run.

    Up to :data:`LATTICE_START_ABOVE`: random non-overlapping positions (the DEM's ``random``
    start, seeded by ``point.seed``).  Above it, where random insertion cannot reach the
    density: the disks on ``N`` randomly chosen sites (``point.seed``) of a square lattice of
    :math:`\operatorname{ceil}(\sqrt{N})^2` sites, spacing :math:`L / \operatorname{ceil}(\sqrt{N})
    > 1` up to :math:`\nu = \pi/4`; the shear melts it within the warm-up.  Velocities: the linear
    profile plus Gaussian noise of standard deviation ``point.noise`` per component.
    """
    from ..dem import Simulation  # deferred: loads numba

    config = point.config()
    box, contact = config.box, config.contact
    if point.area_fraction <= LATTICE_START_ABOVE:
        return Simulation.from_config(config)
    L = box.box_length
    m = math.ceil(math.sqrt(box.n))
    if L / m <= 1.0:
        raise ValueError(
            f"area_fraction = {point.area_fraction!r} is too dense for the lattice start of "
            f"N = {box.n} (spacing {L / m:.4g} d <= 1); the valid range is up to "
            f"{box.n * math.pi / 4 / m**2:.4g}"
        )
    rng = np.random.default_rng([point.seed, 20260])
    sites = np.sort(rng.choice(m * m, size=box.n, replace=False))
    pos = np.stack([(sites % m + 0.5) * L / m, (sites // m + 0.5) * L / m], axis=1)
    vel = rng.normal(0.0, point.noise, size=pos.shape)
    vel -= vel.mean(axis=0)
    vel[:, 0] += 2.0 / L * (pos[:, 1] - 0.5 * L)
    return Simulation.from_state(box, pos, vel, contact)


def _same_point(stored: Any, point: ShearPoint) -> bool:
    """True if a stored result belongs to ``point`` (floats equal to 1e-9 relative)."""
    if not isinstance(stored, dict) or not isinstance(stored.get("point"), dict):
        return False
    old, new = stored["point"], point.to_dict()
    if set(old) != set(new):
        return False
    for k, v in new.items():
        w = old[k]
        if isinstance(v, float):
            if not isinstance(w, (int, float)) or not math.isclose(w, v, rel_tol=1e-9):
                return False
        elif w != v:
            return False
    return True


def run_point(point: ShearPoint | dict, workdir: str | os.PathLike) -> dict[str, Any]:
    """Carry out (or resume, or reuse) one steady-shear run; return its result record.

    Parameters
    ----------
    point : ShearPoint or dict
        The run (a dict of :meth:`ShearPoint.to_dict` is accepted: task farms pickle dicts).
    workdir : path
        Directory of the run's files (module docstring).

    Returns
    -------
    dict
        ``point``, box ``box_length`` and ``eps``, ``dt``, the :func:`block_means`,
        :func:`homogeneity`, and the cost: ``cpu_seconds``, ``wall_seconds``,
        ``particle_steps``, ``reused`` (the result was found on disk).
    """
    from ..dem import Simulation  # deferred: loads numba

    if isinstance(point, dict):
        point = ShearPoint(**point)
    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    result_path = work / f"{point.stem}.json"
    traj = work / f"{point.stem}.h5"
    ckpt = work / f"{point.stem}.npz"
    if result_path.exists():
        stored = read_json(result_path, "rheology run result")
        if _same_point(stored, point):
            return {**stored, "reused": True}
        logger.info("%s belongs to another run: running anew", result_path)
    box, contact = point.box(), point.contact()
    eps = box.eps
    c0, w0 = time.process_time(), time.perf_counter()
    sim = None
    if ckpt.exists():
        try:
            old = Simulation.load_checkpoint(ckpt)
            wanted = point.config()
            same = (
                old.config
                == old.config.replace(
                    box=wanted.box, contact=wanted.contact, seed=wanted.seed, noise=wanted.noise
                )
                and old.plan is not None
                and old.plan.observables_every == point.observables_every
                and old.plan.path == str(traj.resolve())
            )
        except (OSError, ValueError):
            same = False
        end_step = int(round((point.warmup_strain + point.measure_strain) / eps / old.dt))
        if same and old.plan is not None and old.plan.end_step == end_step:
            logger.info("resuming %s from %s", point.stem, ckpt)
            sim = Simulation.resume(ckpt, progress=False)
    if sim is None:
        sim = start(point)
        end_t = (point.warmup_strain + point.measure_strain) / eps
        end_step = int(round(end_t / sim.dt))
        frames = [(end_step - k * 50) * sim.dt for k in range(CHECK_FRAMES)][::-1]
        sim.run(
            until_t=end_t,
            snapshot_ts=frames,
            path=traj,
            checkpoint_path=ckpt,
            checkpoint_every_s=CHECKPOINT_EVERY_S,
            observables_every=point.observables_every,
            observables=STRESS_OBSERVABLES,
            progress=False,
        )
    with open_trajectory(traj) as tr:
        series: dict[str, Any] = {"time": tr.observable("temperature").time}
        for name in STRESS_OBSERVABLES:
            series[name] = tr.observable(name).value
        frames_ = [tr.frame(k) for k in range(len(tr))]
    record = {
        "point": point.to_dict(),
        "box_length": box.box_length,
        "eps": eps,
        "dt": sim.dt,
        "contact": {"k_n": contact.k_n, "eta_n": contact.eta_n, "restitution": contact.restitution},
        "blocks": block_means(series, point, eps),
        "homogeneity": homogeneity(frames_, box, sim.shear_velocity),
        "cpu_seconds": time.process_time() - c0,
        "wall_seconds": time.perf_counter() - w0,
        "particle_steps": float(point.n * sim.step),
    }
    write_json(result_path, record)
    ckpt.unlink(missing_ok=True)
    return {**record, "reused": False}

r"""Dense starts above the random-insertion limit: a melted triangular lattice.

Random sequential insertion (:func:`shearband.dem.initial.insert_positions`) jams near an
area fraction of 0.547 and the package refuses it above ``MAX_INSERTION_FRACTION`` (0.52).
Denser boxes start here instead:

1. *Lattice.*  ``n_x x n_y`` sites of a (slightly stretched) triangular lattice fill the periodic
   ``L x L`` box exactly (``n_y`` even; rows :math:`a_y = L/n_y` apart, odd rows shifted by
   :math:`a_x/2`, :math:`a_x = L/n_x`), the pair ``(n_x, n_y)`` with :math:`n_x n_y \ge N` chosen to
   make the nearest-neighbour distance largest; :math:`n_x n_y - N` sites, drawn at random, stay
   empty (vacancies).  The box side and ``N`` are the caller's, so the area fraction
   :math:`N \pi / (4 L^2)` is exact.
2. *Melt.*  Hard-disk Metropolis Monte Carlo at fixed ``N`` and ``L`` (random displacements
   of single disks, rejected if they would overlap any other disk; step size adapted towards
   an acceptance of about 0.4 during the first fifth of the sweeps): the equilibrium
   hard-disk fluid below the freezing density (~0.70) loses the lattice's order.  Disks never
   overlap at any stage, so the start satisfies any contact-law tolerance.
3. *Velocities* as in the random start: the linear shear profile plus mean-free Gaussian
   noise (:func:`shearband.dem.initial.initial_velocities`).

The order left is measured by :func:`hexatic_order` (:math:`\lvert \psi_6\rvert` of the whole box,
six nearest neighbours per disk) and :func:`lattice_bragg_peak` (the static structure factor at the
lattice's reciprocal vectors, :math:`S(G)/N`: 1 on the perfect lattice, :math:`O(1/N)` in a fluid).
Units: lengths in ``d``, velocities in :math:`U/2`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..docstrings import fill_in_docstring
from .initial import DEFAULT_NOISE, initial_velocities, periodic_overlap

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_MELT_SWEEPS",
    "MAX_DENSE_FRACTION",
    "DenseStart",
    "dense_state",
    "hexatic_order",
    "lattice_bragg_peak",
    "melt_lattice",
    "triangular_lattice",
]

#: Largest area fraction the dense start accepts (the hard-disk fluid freezes near 0.70; at
#: 0.68 the default melt leaves order).
MAX_DENSE_FRACTION: float = 0.65
#: Default Monte Carlo sweeps of the melt (one sweep: ``N`` attempted single-disk moves).
DEFAULT_MELT_SWEEPS: int = 2000


@dataclass(frozen=True)
class DenseStart:
    """A melted-lattice start and what the melt left of the lattice.

    Attributes
    ----------
    positions : ndarray (N, 2)
        Positions in ``[0, L)`` (``d``), no two disks closer than ``d``.
    lattice_shape : tuple of int
        ``(n_x, n_y)`` of the lattice melted.
    reciprocal : ndarray (2, 2)
        Primitive reciprocal vectors of the lattice (rows, :math:`1/d`).
    acceptance : float
        Fraction of accepted Monte Carlo moves over the melt.
    step : float
        Final Monte Carlo displacement bound (``d``).
    sweeps : int
        Sweeps done.
    """

    positions: np.ndarray
    lattice_shape: tuple[int, int]
    reciprocal: np.ndarray
    acceptance: float
    step: float
    sweeps: int


def _check_box(n: int, box_length: float) -> tuple[int, float, float]:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise TypeError(f"n must be an integer, got {n!r}")
    if n < 2:
        raise ValueError(f"n = {n} is outside the valid range [2, inf)")
    L = float(box_length)
    if not (math.isfinite(L) and L >= 4.0):
        raise ValueError(f"box_length = {box_length!r} is outside the valid range [4, inf)")
    nu = n * math.pi / 4.0 / L**2
    if nu > MAX_DENSE_FRACTION:
        raise ValueError(
            f"area_fraction = {nu:.4g} (n = {n}, box_length = {L:g}) is outside the range "
            f"(0, {MAX_DENSE_FRACTION}] of the melted-lattice start (hard disks freeze near 0.70)"
        )
    return int(n), L, nu


@fill_in_docstring
def triangular_lattice(n: int, box_length: float) -> tuple[np.ndarray, tuple[int, int]]:
    """All sites of the periodic triangular lattice used for ``n`` disks in an ``L x L`` box.

    Parameters
    ----------
    n : int
        Number of disks to place (the lattice has at least ``n`` sites).
    box_length : float
        {ARG_BOX_LENGTH}

    Returns
    -------
    sites : ndarray (n_x n_y, 2)
        Site positions in ``[0, L)`` (``d``).
    shape : tuple of int
        ``(n_x, n_y)``; ``n_y`` is even, so the lattice is periodic in the box.

    Raises
    ------
    ValueError
        If no such lattice keeps its sites at least ``d`` apart.
    """
    n, L, _ = _check_box(n, box_length)
    best: tuple[float, int, int] | None = None
    ideal_ny = math.sqrt(2.0 * n / math.sqrt(3.0))  # rows of the ideal triangular lattice
    for ny in range(2, 2 * int(ideal_ny) + 4, 2):
        nx = math.ceil(n / ny)
        ax, ay = L / nx, L / ny
        dmin = min(ax, math.hypot(0.5 * ax, ay), 2.0 * ay)
        if best is None or dmin > best[0]:
            best = (dmin, nx, ny)
    assert best is not None
    dmin, nx, ny = best
    if dmin < 1.0:
        raise ValueError(
            f"no triangular lattice of >= n = {n} sites fits box_length = {L:g} with sites "
            f"at least 1 d apart (best {dmin:.4g} d)"
        )
    ax, ay = L / nx, L / ny
    j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    x = (i + 0.5 * (j % 2) + 0.25) * ax
    y = (j + 0.5) * ay
    sites = np.stack([np.mod(x.ravel(), L), y.ravel()], axis=1)
    return sites, (nx, ny)


def _reciprocal(L: float, shape: tuple[int, int]) -> np.ndarray:
    nx, ny = shape
    ax, ay = L / nx, L / ny
    # direct vectors a1 = (ax, 0), a2 = (ax/2, ay): b1 = 2 pi (1/ax, -1/(2 ay)), b2 = (0, 2 pi/ay)
    return np.array([[2 * math.pi / ax, -math.pi / ay], [0.0, 2 * math.pi / ay]])


@njit(cache=True)
def _mc_melt(x, y, L, sweeps, step, adapt_sweeps, seed):  # pragma: no cover - compiled
    """Hard-disk Metropolis sweeps in place; returns (accepted fraction, final step)."""
    np.random.seed(seed)  # noqa: NPY002 - numba's own, seeded stream
    n = x.size
    nc = max(int(math.floor(L)), 3)
    h = L / nc
    cap = 12
    cells = -np.ones((nc * nc, cap), dtype=np.int64)
    count = np.zeros(nc * nc, dtype=np.int64)
    where = np.empty(n, dtype=np.int64)
    for p in range(n):
        c = min(int(y[p] / h), nc - 1) * nc + min(int(x[p] / h), nc - 1)
        cells[c, count[c]] = p
        count[c] += 1
        where[p] = c
    half = 0.5 * L
    accepted = 0
    total = 0
    window_acc = 0
    for sweep in range(sweeps):
        for _ in range(n):
            p = np.random.randint(0, n)  # noqa: NPY002
            xn = x[p] + (2.0 * np.random.random() - 1.0) * step  # noqa: NPY002
            yn = y[p] + (2.0 * np.random.random() - 1.0) * step  # noqa: NPY002
            xn = xn % L
            yn = yn % L
            if xn >= L:
                xn = 0.0
            if yn >= L:
                yn = 0.0
            cx = min(int(xn / h), nc - 1)
            cy = min(int(yn / h), nc - 1)
            ok = True
            for ddy in range(-1, 2):
                row = (cy + ddy) % nc
                for ddx in range(-1, 2):
                    cc = row * nc + (cx + ddx) % nc
                    for k in range(count[cc]):
                        j = cells[cc, k]
                        if j == p:
                            continue
                        if periodic_overlap(xn - x[j], yn - y[j], L, half):
                            ok = False
                            break
                    if not ok:
                        break
                if not ok:
                    break
            total += 1
            if not ok:
                continue
            c_new = cy * nc + cx
            c_old = where[p]
            if c_new != c_old:
                if count[c_new] >= cap:
                    continue  # (cannot happen for unit disks in cells of side >= 1)
                for k in range(count[c_old]):
                    if cells[c_old, k] == p:
                        count[c_old] -= 1
                        cells[c_old, k] = cells[c_old, count[c_old]]
                        cells[c_old, count[c_old]] = -1
                        break
                cells[c_new, count[c_new]] = p
                count[c_new] += 1
                where[p] = c_new
            x[p] = xn
            y[p] = yn
            accepted += 1
            window_acc += 1
        if sweep < adapt_sweeps:
            rate = window_acc / n
            if rate > 0.45:
                step = min(step * 1.1, 0.5 * h)
            elif rate < 0.35:
                step *= 0.9
        window_acc = 0
    return accepted / max(total, 1), step


def melt_lattice(
    n: int,
    box_length: float,
    seed: int,
    sweeps: int = DEFAULT_MELT_SWEEPS,
) -> DenseStart:
    r"""Positions of ``n`` unit disks from a triangular lattice melted by hard-disk MC.

    Parameters
    ----------
    n : int
        Number of disks.
    box_length : float
        ``L`` (``d``); the area fraction :math:`n \pi / (4 L^2)` must be at most
        :data:`MAX_DENSE_FRACTION`.
    seed : int
        Seed of the vacancies and of the Monte Carlo stream (bit-reproducible).
    sweeps : int
        Monte Carlo sweeps (``N`` attempted moves each); at least 10.

    Returns
    -------
    DenseStart
    """
    n, L, _ = _check_box(n, box_length)
    if isinstance(sweeps, bool) or not isinstance(sweeps, (int, np.integer)) or sweeps < 10:
        raise ValueError(f"sweeps = {sweeps!r} is outside the valid range [10, inf)")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed = {seed!r} is outside the valid range [0, inf)")
    sites, shape = triangular_lattice(n, L)
    rng = np.random.default_rng([int(seed), 7])
    keep = np.sort(rng.choice(len(sites), size=n, replace=False))
    x = sites[keep, 0].copy()
    y = sites[keep, 1].copy()
    spacing = min(L / shape[0], math.hypot(0.5 * L / shape[0], L / shape[1]))
    step0 = max(0.05, 0.5 * (spacing - 1.0))
    acc, step = _mc_melt(
        x, y, L, int(sweeps), float(step0), max(1, int(sweeps) // 5), int(rng.integers(2**31 - 1))
    )
    pos = np.stack([x, y], axis=1)
    pos[pos >= L] = np.nextafter(L, 0.0)
    logger.debug("melted %s lattice: acceptance %.3f, step %.3g d", shape, acc, step)
    return DenseStart(pos, shape, _reciprocal(L, shape), float(acc), float(step), int(sweeps))


def dense_state(
    n: int,
    box_length: float,
    seed: int,
    *,
    sweeps: int = DEFAULT_MELT_SWEEPS,
    noise: float = DEFAULT_NOISE,
    shear_velocity: float = 2.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Positions and full-step lab velocities of a melted-lattice start (module docstring).

    Parameters
    ----------
    n, box_length, seed, sweeps
        As in :func:`melt_lattice`.
    noise : float
        Standard deviation of the velocity noise per component (:math:`U/2`).
    shear_velocity : float
        ``U`` of the Lees-Edwards images (:math:`U/2`).

    Returns
    -------
    positions, velocities : ndarray (N, 2)
        For :meth:`shearband.dem.Simulation.from_state`.
    """
    start = melt_lattice(n, box_length, seed, sweeps)
    pos = start.positions
    vx, vy = initial_velocities(pos[:, 1], float(box_length), shear_velocity, noise, seed)
    return pos, np.stack([vx, vy], axis=1)


def _neighbours(positions: np.ndarray, box_length: float, k: int) -> tuple:
    from scipy.spatial import cKDTree  # deferred: keeps the import of this module light

    L = float(box_length)
    pos = np.mod(np.asarray(positions, dtype=float), L)
    tree = cKDTree(pos, boxsize=L)
    _, idx = tree.query(pos, k=k + 1)
    return pos, idx[:, 1:]


@fill_in_docstring
def hexatic_order(positions: np.ndarray, box_length: float) -> float:
    r""":math:`\lvert \psi_6\rvert` of the whole box: :math:`\lvert N^{-1} \sum_j 6^{-1} \sum_k
    \exp(6 i \theta_{jk})\rvert`.

    ``theta_jk`` is the angle of the bond from disk ``j`` to each of its six nearest
    neighbours (periodic minimum image).  About 1 on a triangular lattice, :math:`O(N^{-1/2})`
    (times the hexatic correlation length in ``d``) in a fluid.

    Parameters
    ----------
    positions : ndarray (N, 2)
        Disk centres (``d``).
    box_length : float
        {ARG_BOX_LENGTH}
    """
    L = float(box_length)
    pos, idx = _neighbours(positions, L, 6)
    d = pos[idx] - pos[:, None, :]
    d -= L * np.round(d / L)
    theta = np.arctan2(d[..., 1], d[..., 0])
    local = np.exp(6j * theta).mean(axis=1)
    return float(abs(local.mean()))


def lattice_bragg_peak(positions: np.ndarray, reciprocal: np.ndarray) -> float:
    r"""Largest :math:`S(G)/N = |\sum_j e^{i G \cdot r_j}|^2 / N^2` over the first shell.

    The shell is the lattice's six first reciprocal vectors :math:`G` (the three shortest of
    the rows of ``reciprocal``, their sum and difference, and their negatives, which give the
    same value).  1 on the perfect lattice (0.9x with vacancies), :math:`O(1/N)` in a fluid.

    Parameters
    ----------
    positions : ndarray (N, 2)
        Disk centres (``d``).
    reciprocal : ndarray (2, 2)
        The lattice's reciprocal basis vectors :math:`b_1, b_2` as rows (:math:`1/d`).

    Returns
    -------
    float
        Dimensionless, in :math:`[0, 1]`.
    """
    pos = np.asarray(positions, dtype=float)
    b1, b2 = np.asarray(reciprocal, dtype=float)
    gs = np.array([b1, b2, b1 + b2, b1 - b2])
    # the first shell: the three shortest of b1, b2, b1 +- b2 (and their negatives, same |S|)
    gs = gs[np.argsort(np.hypot(gs[:, 0], gs[:, 1]))[:3]]
    n = len(pos)
    s = [abs(np.exp(1j * (pos @ g)).sum()) ** 2 / n**2 for g in gs]
    return float(max(s))

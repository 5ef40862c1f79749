r"""Initial states: random (paper Sec. III A) and density-seeded non-overlapping disks.

Positions come from cell-accelerated random sequential insertion (RSA) of unit disks into
the periodic ``L x L`` box (the Lees-Edwards offset is 0 at ``t = 0``).  RSA jams near an
area fraction of 0.547; with the cell grid it reaches ``nu_0 = 0.5`` for ``N = 8192`` in well
under a second.  Beyond what it can reach (``MAX_INSERTION_FRACTION``) the insertion refuses
with a ``ValueError``.  It is hand-written (numba) because no library offers periodic
hard-disk RSA with a prescribed density profile.

Velocities are the linear shear profile :math:`u(y) = (U/L) (y - L/2)` (in :math:`U/2`) plus
Gaussian noise of standard deviation ``noise`` per component, with the noise's mean removed so the
peculiar momentum is exactly zero up to round-off.

The *seeded* state samples positions from :math:`\nu(y) = \nu_0 [1 + a \cos(2 \pi m (y - L/2) /
L)]`, i.e. :math:`\nu_0 [1 + a \cos(\pi m \zeta)]` in the slow variable :math:`\zeta = \epsilon (y -
L/2)`: for
:math:`a > 0` the box centre (``zeta = 0``) is dense.  The number of disks in each horizontal
strip (width about :math:`2 d`) is fixed to the integral of the target profile (stratified), and
inside a strip ``y`` follows the profile by rejection.

A *profile* start (:class:`LayerProfile`, :func:`profile_state`; for the mode spectroscopy of
:mod:`shearband.modes`) prescribes the density, velocity and temperature profiles of one
layering mode, e.g. those of a theory eigenvector: positions as in the seeded state, then
velocities drawn around the prescribed mean profile with the prescribed local temperature.
Such a state is handed to :meth:`shearband.dem.Simulation.from_state`; the random and seeded
states are unchanged by it.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..docstrings import fill_in_docstring

logger = logging.getLogger(__name__)

#: Largest local area fraction the insertion is guaranteed to reach (RSA jams at ~0.547).
MAX_INSERTION_FRACTION: float = 0.52

#: Default standard deviation of the initial velocity noise per component (units ``U/2``).
DEFAULT_NOISE: float = 0.05


@njit(cache=True, inline="always")
def periodic_overlap(dx, dy, L, half):
    r"""Whether two unit disks at separation ``(dx, dy)`` overlap in the periodic ``L x L`` box.

    The separation (units ``d``, each component within one box side) is folded once to its
    minimum image (:math:`\text{half} = L / 2`); the disks overlap if it is shorter than ``d``.

    Parameters
    ----------
    dx, dy : float
        Separation components (``d``).
    L : float
        Box side (``d``).
    half : float
        :math:`L / 2`.

    Returns
    -------
    bool
    """
    if dx > half:
        dx -= L
    elif dx < -half:
        dx += L
    if dy > half:
        dy -= L
    elif dy < -half:
        dy += L
    return dx * dx + dy * dy < 1.0


@njit(cache=True)
def _insert_disks(n, L, strip_of_disk, strip_lo, strip_hi, amp, mode, seed, max_attempts):
    """Random sequential insertion of ``n`` unit disks; returns (x, y, number placed)."""
    np.random.seed(seed)  # noqa: NPY002 - numba's own, seeded, per-call stream
    nc = max(int(math.floor(L)), 1)
    h = L / nc
    inv_h = 1.0 / h
    head = -np.ones(nc * nc, dtype=np.int64)
    nxt = -np.ones(n, dtype=np.int64)
    x = np.empty(n)
    y = np.empty(n)
    half = 0.5 * L
    bound = 1.0 + abs(amp)
    twopi_m = 2.0 * math.pi * mode / L
    for p in range(n):
        b = strip_of_disk[p]
        lo = strip_lo[b]
        width = strip_hi[b] - lo
        placed = False
        for _attempt in range(max_attempts):
            xi = np.random.random() * L  # noqa: NPY002
            yi = lo + np.random.random() * width  # noqa: NPY002
            if amp != 0.0:
                w = 1.0 + amp * math.cos(twopi_m * (yi - half))
                if np.random.random() * bound > w:  # noqa: NPY002
                    continue
            if yi >= L:
                yi = np.nextafter(L, 0.0)
            cx = min(int(xi * inv_h), nc - 1)
            cy = min(int(yi * inv_h), nc - 1)
            ok = True
            for ddy in range(-1, 2):
                row = (cy + ddy) % nc
                for ddx in range(-1, 2):
                    col = (cx + ddx) % nc
                    j = head[row * nc + col]
                    while j >= 0:
                        if periodic_overlap(xi - x[j], yi - y[j], L, half):
                            ok = False
                            break
                        j = nxt[j]
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                x[p] = xi
                y[p] = yi
                c = cy * nc + cx
                nxt[p] = head[c]
                head[c] = p
                placed = True
                break
        if not placed:
            return x, y, p
    return x, y, n


@fill_in_docstring
def insert_positions(
    n: int,
    box_length: float,
    seed: int,
    amplitude: float = 0.0,
    mode: int = 1,
    stratified: bool = False,
    max_attempts: int = 2_000_000,
) -> tuple[np.ndarray, np.ndarray]:
    """Non-overlapping random positions of ``n`` unit disks in :math:`[0, L)^2`.

    Parameters
    ----------
    n : int
        Number of disks.
    box_length : float
        {ARG_BOX_LENGTH}
    seed : int
        Seed of the insertion's random stream (bit-reproducible for a given seed).
    amplitude, mode : float, int
        Density modulation ``a`` and mode number ``m`` of the seeded profile (module
        docstring); ``amplitude = 0`` gives a uniform density.
    stratified : bool
        Fix the number of disks per horizontal strip to the profile's integral (used for the
        seeded state); otherwise every disk is drawn over the whole box (the random state).
        If the strip quotas jam (dense layers), the start is drawn unstratified instead.
    max_attempts : int
        Attempts per disk before giving up.

    Returns
    -------
    x, y : ndarray
        Positions (units ``d``), in insertion order.

    Raises
    ------
    ValueError
        If the (local) area fraction is beyond what the insertion can reach.
    """
    L = float(box_length)
    nu0 = n * math.pi / 4.0 / L**2
    peak = nu0 * (1.0 + abs(amplitude))
    if peak > MAX_INSERTION_FRACTION:
        what = "area_fraction" if amplitude == 0.0 else "area_fraction * (1 + |seed_amplitude|)"
        raise ValueError(
            f"{what} = {peak:.4g} is outside the range (0, {MAX_INSERTION_FRACTION}] that "
            "random sequential insertion of non-overlapping disks can reach (it jams near 0.547)"
        )
    rng = np.random.default_rng(seed)
    if stratified:
        nstrip = max(1, int(L // 2.0))
        edges = np.linspace(0.0, L, nstrip + 1)
        # cumulative of nu(y) / nu0 = 1 + a cos(2 pi m (y - L/2) / L)
        k = 2.0 * math.pi * mode / L
        cum = edges + amplitude / k * (np.sin(k * (edges - L / 2)) - math.sin(-k * L / 2))
        target = np.rint(n * cum / cum[-1]).astype(np.int64)
        counts = np.diff(target)
        strip_of_disk = np.repeat(np.arange(nstrip, dtype=np.int64), counts)
        rng.shuffle(strip_of_disk)
        lo, hi = edges[:-1].copy(), edges[1:].copy()
    else:
        strip_of_disk = np.zeros(n, dtype=np.int64)
        lo, hi = np.array([0.0]), np.array([L])
    x, y, placed = _insert_disks(
        n,
        L,
        strip_of_disk,
        lo,
        hi,
        float(amplitude),
        int(mode),
        int(rng.integers(2**31 - 1)),
        int(max_attempts),
    )
    if placed < n and stratified:
        # the strip quotas jam first near the limit (e.g. nu_0 = 0.50, a = 0.03 at L = 60 in
        # half the seeds); the unstratified draw of the same profile still fills the box.
        # Starts that succeed stratified keep their bits.
        logger.info(
            "stratified insertion placed %d of %d disks (peak %.4g); inserting unstratified",
            placed, n, peak,
        )  # fmt: skip
        return insert_positions(
            n, box_length, seed, amplitude, mode, stratified=False, max_attempts=max_attempts
        )
    if placed < n:
        raise ValueError(
            f"random sequential insertion placed only {placed} of n = {n} disks "
            f"(area fraction {nu0:.4g}, peak {peak:.4g}); lower area_fraction or seed_amplitude"
        )
    return x, y


@fill_in_docstring
def initial_velocities(
    y: np.ndarray, box_length: float, shear_velocity: float, noise: float, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    r"""Linear shear profile plus mean-free Gaussian noise (units :math:`U/2`).

    :math:`v_x = (U/L)(y - L/2) + a\, g_x`, :math:`v_y = a\, g_y` with :math:`a` the
    ``noise`` and standard normal :math:`g` (mean subtracted), from a stream independent of
    the position stream.

    Parameters
    ----------
    y : ndarray (N,)
        Heights of the disks in ``[0, L)`` (``d``).
    box_length : float
        {ARG_BOX_LENGTH}
    shear_velocity : float
        ``U`` (:math:`U/2`; the paper's value is 2).
    noise : float
        Standard deviation :math:`a` of each component (:math:`U/2`).
    seed : int
        Seed of the random stream.

    Returns
    -------
    vx, vy : ndarray (N,)
        Lab-frame velocities (:math:`U/2`).
    """
    rng = np.random.default_rng([int(seed), 1])
    g = rng.standard_normal((2, y.size))
    g -= g.mean(axis=1, keepdims=True)
    vx = shear_velocity / box_length * (y - 0.5 * box_length) + noise * g[0]
    vy = noise * g[1]
    return vx, vy


@dataclass(frozen=True)
class LayerProfile:
    r"""A layered (x-independent) perturbation of the uniform sheared state at mode ``m``.

    With :math:`\zeta = 2 y / L - 1` and :math:`E = \exp(i \pi m \zeta)` the start has

    * density :math:`\nu(y) = \nu_0 [1 + \operatorname{Re}(\text{density} E)]` (positions by
      stratified insertion, the ``"seeded"`` state's method, shifted in ``y`` for a complex
      ``density``),
    * peculiar velocity :math:`V = (\operatorname{Re}(\mathtt{velocity\_x} E),
      \operatorname{Re}(\mathtt{velocity\_y} E)) + \text{noise}` (units
      :math:`U/2`) relative to the linear profile :math:`u(y) = (U/L)(y - L/2)`,
    * noise of variance :math:`\mathtt{temperature\_base} [1 + \operatorname{Re}(\text{temperature}
      E)]` per component, i.e.
      :math:`\langle \lvert V - \langle V \rangle \rvert ^2\rangle /2 = T(y)` in the Eq. (cgtm)
      convention (units :math:`U^2/4`; the hydrodynamic ``theta`` of the theory is :math:`2 T`).

    Attributes
    ----------
    mode : int
        :math:`m \ge 1`.
    density, velocity_x, velocity_y, temperature : complex
        Complex amplitudes (relative for density and temperature).
    temperature_base : float
        :math:`T_0 > 0` (units :math:`U^2/4`).
    """

    mode: int = 1
    density: complex = 0.0
    velocity_x: complex = 0.0
    velocity_y: complex = 0.0
    temperature: complex = 0.0
    temperature_base: float = 0.5 * DEFAULT_NOISE**2

    def __post_init__(self) -> None:
        if isinstance(self.mode, bool) or not isinstance(self.mode, (int, np.integer)):
            raise TypeError(f"mode must be an integer, got {self.mode!r}")
        if self.mode < 1:
            raise ValueError(f"mode = {self.mode} is outside the valid range [1, inf)")
        for name in ("density", "velocity_x", "velocity_y", "temperature"):
            v = complex(getattr(self, name))
            if not (math.isfinite(v.real) and math.isfinite(v.imag)):
                raise ValueError(f"{name} = {v!r} must be finite")
            object.__setattr__(self, name, v)
        if abs(self.density) >= 1.0:
            raise ValueError(f"|density| = {abs(self.density):.4g} is outside the range [0, 1)")
        if abs(self.temperature) >= 1.0:
            raise ValueError(
                f"|temperature| = {abs(self.temperature):.4g} is outside the range [0, 1)"
            )
        if not (self.temperature_base > 0 and math.isfinite(self.temperature_base)):
            raise ValueError(
                f"temperature_base = {self.temperature_base!r} is outside the range (0, inf)"
            )

    def to_dict(self) -> dict[str, object]:
        """Plain values (complex as ``[re, im]``)."""
        c = lambda z: [float(z.real), float(z.imag)]  # noqa: E731
        return {
            "mode": int(self.mode),
            "density": c(self.density),
            "velocity_x": c(self.velocity_x),
            "velocity_y": c(self.velocity_y),
            "temperature": c(self.temperature),
            "temperature_base": float(self.temperature_base),
        }

    @classmethod
    def from_dict(cls, d: dict) -> LayerProfile:
        """Inverse of :meth:`to_dict`."""
        z = lambda v: complex(v[0], v[1]) if isinstance(v, (list, tuple)) else complex(v)  # noqa: E731
        return cls(
            int(d["mode"]),
            z(d["density"]),
            z(d["velocity_x"]),
            z(d["velocity_y"]),
            z(d["temperature"]),
            float(d["temperature_base"]),
        )


def profile_state(
    n: int,
    box_length: float,
    seed: int,
    profile: LayerProfile,
    shear_velocity: float = 2.0,
) -> tuple[np.ndarray, np.ndarray]:
    r"""Positions and full-step lab-frame velocities of a :class:`LayerProfile` start.

    Parameters
    ----------
    n, box_length
        As in :func:`insert_positions`.
    seed : int
        Seed (positions by :func:`insert_positions`; the velocity noise from an independent
        stream).
    profile : LayerProfile
        The perturbation.
    shear_velocity : float
        ``U`` of the Lees-Edwards images (units :math:`U/2`).  The total peculiar momentum of
        the disks (equal masses) is removed.

    Returns
    -------
    positions, velocities : ndarray (N, 2)
        Positions in ``[0, L)`` (``d``), velocities in :math:`U/2`.

    Raises
    ------
    ValueError
        If the density peak is beyond what the insertion reaches
        (:math:`\nu_0 (1 + \lvert \text{density}\rvert ) > 0.52`).
    """
    L = float(box_length)
    m = profile.mode
    rho = profile.density
    x, y = insert_positions(n, L, seed, amplitude=abs(rho), mode=m, stratified=True)
    if rho != 0:
        # 1 + |rho| cos(pi m zeta') with zeta' = zeta + phi/(pi m): shift y by -phi L/(2 pi m)
        y = np.mod(y - np.angle(rho) * L / (2.0 * math.pi * m), L)
        y = np.where(y >= L, np.nextafter(L, 0.0), y)
    zeta = 2.0 * y / L - 1.0
    e = np.exp(1j * math.pi * m * zeta)
    rng = np.random.default_rng([int(seed), 2])
    g = rng.standard_normal((2, n))
    temp = profile.temperature_base * (1.0 + np.real(profile.temperature * e))
    sd = np.sqrt(temp)
    vpx = np.real(profile.velocity_x * e) + sd * g[0]
    vpy = np.real(profile.velocity_y * e) + sd * g[1]
    vpx -= vpx.mean()  # zero total peculiar momentum (a k = 0 change only)
    vpy -= vpy.mean()
    pos = np.stack([x, y], axis=1)
    vel = np.stack([vpx + shear_velocity / L * (y - 0.5 * L), vpy], axis=1)
    return pos, vel

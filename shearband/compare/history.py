r"""Band-mode amplitude history of a DEM run: the density modes of every snapshot group.

The DEM writes its snapshots in groups (K consecutive samples around each time, see
:func:`shearband.scenes.graph.group_taus`).  For each group the relative density modes
:math:`c_m = (1/N) \sum_j \exp(-i \pi m \zeta_j)` of every frame (:func:`density_modes`, from the
particle heights, no coarse graining) are averaged; :math:`2 \lvert c_m\rvert` is the relative
amplitude of a layer of mode ``m`` (:mod:`shearband.compare.amplitude`), and its standard error is
the spread over the group's samples.  A random arrangement of N disks has
:math:`2 \lvert c_m\rvert \sim \sqrt{\pi / N}` (:func:`noise_level`).

Replicas (independent DEM runs of one scene) are combined by :func:`combine_replicas`: the
modes are averaged over them, and their scatter gives the noise of every mode
(:meth:`BandHistory.mode_noise`) and the error of a rate
(:func:`shearband.compare.decay.fit_rate`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..docstrings import fill_in_docstring
from ..io import atomic_output
from .amplitude import density_modes, layer_amplitude

__all__ = ["BandHistory", "band_history", "combine_replicas", "noise_level", "replica_mean_noise"]


def noise_level(n: int) -> float:
    r"""Expected :math:`2 \lvert c_m\rvert` of N uniformly random disks, :math:`\sqrt{\pi / N}`."""
    return math.sqrt(math.pi / n)


@dataclass(frozen=True)
class BandHistory:
    r"""Density modes of the DEM's snapshot groups.

    Attributes
    ----------
    tau : ndarray (G,)
        Mean slow time :math:`\tau = \epsilon^2 t` of each group's frames.
    modes : complex ndarray (G, M + 1)
        Group mean of the relative density modes ``c_m``, :math:`m = 0\ldots M`.
    amplitude : ndarray (G, M + 1)
        Group mean of :math:`2 \lvert c_m\rvert` (the relative layer amplitude of mode m).
    stderr : ndarray (G, M + 1)
        Standard error of that mean: over the replicas if there are several, else over the
        group's samples (0 for a one-frame group).
    n_particles : int
        N, which fixes the noise level :math:`\sqrt{\pi / N}`.
    replica_modes : complex ndarray (R, G, M + 1), optional
        The group means of every replica (``modes`` is their mean); None for one run.
    """

    tau: np.ndarray
    modes: np.ndarray
    amplitude: np.ndarray
    stderr: np.ndarray
    n_particles: int
    replica_modes: np.ndarray | None = None

    @property
    def n_replicas(self) -> int:
        """Number of independent runs averaged (1 without replicas)."""
        return 1 if self.replica_modes is None else int(self.replica_modes.shape[0])

    def per_replica(self) -> np.ndarray:
        """The modes of every replica, (R, G, M + 1) (R = 1 without replicas)."""
        return self.modes[None] if self.replica_modes is None else self.replica_modes

    def projection(self, mode: int) -> np.ndarray:
        r""":math:`2 \operatorname{Re}[c_m \exp(-i \phi_0)]` of every replica, (R, G): the signed
        band amplitude.

        ``phi_0`` is the phase of the (replica-mean) mode in the first group, the seed's
        phase for a seeded layer.  Its noise has zero mean (:math:`2 \lvert c_m\rvert` has not).
        """
        c = self.per_replica()[:, :, mode]
        phase = np.exp(-1j * np.angle(self.modes[0, mode]))
        return 2.0 * (c * phase).real

    def mode_noise(self, first: int = 0) -> np.ndarray | None:
        r"""Standard error of the real and imaginary part of each replica-mean mode, (M,).

        The replicas' scatter about their mean, pooled over the groups from ``first`` on
        and over both parts, divided by :math:`\sqrt{R}`; None with fewer than two replicas.
        """
        if self.n_replicas < 2:
            return None
        c = self.per_replica()[:, first:, 1:]
        var = 0.5 * (c.real.var(axis=0, ddof=1) + c.imag.var(axis=0, ddof=1))  # (G, M)
        return np.sqrt(var.mean(axis=0) / self.n_replicas)

    @property
    def noise_level(self) -> float:
        r""":math:`\sqrt{\pi / N}`: :math:`2 \lvert c_m\rvert` of a random arrangement."""
        return noise_level(self.n_particles)

    def band(self, mode: int) -> np.ndarray:
        r""":math:`2 \lvert c_m\rvert` of mode ``m`` in every group (shape (G,))."""
        return self.amplitude[:, mode]

    def save(self, path: str | Path) -> Path:
        """Write the history to an ``.npz`` file atomically; return its path."""
        arrays: dict[str, Any] = {"tau": self.tau, "modes": self.modes, "amplitude": self.amplitude}
        arrays.update(stderr=self.stderr, n_particles=np.int64(self.n_particles))
        if self.replica_modes is not None:
            arrays["replica_modes"] = self.replica_modes
        with atomic_output(path) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
        return Path(path)

    @classmethod
    def load(cls, path: str | Path) -> BandHistory:
        """Read a history written by :meth:`save`."""
        with np.load(path) as d:
            return cls(
                tau=d["tau"],
                modes=d["modes"],
                amplitude=d["amplitude"],
                stderr=d["stderr"],
                n_particles=int(d["n_particles"]),
                replica_modes=d["replica_modes"] if "replica_modes" in d.files else None,
            )

    def projection_stderr(self, mode: int) -> np.ndarray:
        r"""Standard error of the replica mean of :meth:`projection`, (G,).

        .. math:: s_g = \operatorname{std}_{ddof=1}(p_{r g}) / \sqrt{R}

        Parameters
        ----------
        mode : int
            The mode number :math:`m`.

        Returns
        -------
        numpy.ndarray
            :math:`s_g` of every group (units of the relative amplitude); NaN for one replica.
        """
        p = self.projection(mode)
        if p.shape[0] < 2:
            return np.full(p.shape[1], math.nan)
        return p.std(axis=0, ddof=1) / np.sqrt(p.shape[0])


@fill_in_docstring
def band_history(
    heights: Callable[[int], np.ndarray],
    groups: np.ndarray,
    taus: np.ndarray,
    *,
    box_length: float,
    modes: int,
    n_particles: int,
) -> BandHistory:
    """Average the density modes of every snapshot group.

    Parameters
    ----------
    heights : callable
        ``heights(k)`` is the array of particle heights ``y`` (d) of frame k (read lazily,
        one frame at a time).
    groups : int array (F,)
        Snapshot group of every frame.
    taus : array (F,)
        Slow time of every frame.
    box_length : float
        {ARG_BOX_LENGTH}
    modes : int
        Highest mode M.
    n_particles : int
        N.

    Returns
    -------
    BandHistory
        One row per group, in increasing group number.
    """
    groups = np.asarray(groups)
    taus = np.asarray(taus)
    out_t, out_c, out_a, out_e = [], [], [], []
    for grp in np.unique(groups):
        idx = np.flatnonzero(groups == grp)
        c = np.stack([density_modes(heights(int(k)), box_length, modes) for k in idx])
        out_t.append(float(taus[idx].mean()))
        out_c.append(c.mean(axis=0))
        a = layer_amplitude(c)
        out_a.append(a.mean(axis=0))
        out_e.append(a.std(axis=0, ddof=1) / np.sqrt(len(idx)) if len(idx) > 1 else a[0] * 0)
    return BandHistory(
        tau=np.array(out_t),
        modes=np.array(out_c),
        amplitude=np.array(out_a),
        stderr=np.array(out_e),
        n_particles=int(n_particles),
    )


def combine_replicas(histories: list[BandHistory]) -> BandHistory:
    """One history from independent replicas of a run (same groups, same N).

    ``modes`` and ``amplitude`` are the replica means, ``stderr`` the standard error of the
    mean amplitude over the replicas, ``tau`` the mean group times; a single history is
    returned as it is.
    """
    if not histories:
        raise ValueError("no histories to combine")
    if len(histories) == 1:
        return histories[0]
    shapes = {h.modes.shape for h in histories}
    if len(shapes) != 1 or len({h.n_particles for h in histories}) != 1:
        raise ValueError(f"replicas differ in groups, modes or N: shapes {sorted(shapes)}")
    modes = np.stack([h.modes for h in histories])
    amp = np.stack([h.amplitude for h in histories])
    return BandHistory(
        tau=np.mean([h.tau for h in histories], axis=0),
        modes=modes.mean(axis=0),
        amplitude=amp.mean(axis=0),
        stderr=amp.std(axis=0, ddof=1) / np.sqrt(len(histories)),
        n_particles=histories[0].n_particles,
        replica_modes=modes,
    )


def replica_mean_noise(level: float, replicas: int) -> float:
    r"""The noise of the mean of ``replicas`` independent histories of noise ``level``.

    .. math:: \sigma_R = \sigma_1 / \sqrt{R}

    Parameters
    ----------
    level : float
        The noise of one history (units of the amplitude, e.g. :func:`noise_level`).
    replicas : int
        Number :math:`R` of independent replicas averaged (>= 1).

    Returns
    -------
    float
        :math:`\sigma_R`, in the units of ``level``.

    Raises
    ------
    ValueError
        If ``replicas < 1``.
    """
    if int(replicas) < 1:
        raise ValueError(f"replicas = {replicas!r} is outside the valid range [1, inf)")
    return level / math.sqrt(replicas)

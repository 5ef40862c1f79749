r"""Reader for LAMMPS custom dump files (``id x y vx vy``) of a sheared triclinic box.

Hand-written because the format is a few lines of text per frame and no maintained
reader (e.g. MDAnalysis, ovito) is a dependency of shearband.  It depends only on
:mod:`shearband.io` (and this package's deck parser) and converts each frame to a
:class:`shearband.io.Frame` in shearband's conventions: positions in :math:`[0, L)^2`, the
Lees-Edwards offset :math:`s = (xy - \text{lead}) \text{mod} L` (the tilt of the triclinic box is
the x-shift of the upper image), lab-frame velocities in :math:`U/2`.

The tilt lead: ``fix deform`` changes the box at the end of a step, so the tilt that a dump
written at step ``n`` shows is one step ahead of the one the forces of step ``n`` used
(:mod:`shearband.lammps.deck`).  A deck written by :func:`shearband.lammps.write_deck`
starts its tilt :math:`\text{lead} = U dt` ahead of the shearband offset (so that LAMMPS' forces see
shearband's offset) and records ``lead``; subtracting it gives back the offset of the
shearband trajectory at that step.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..io import Frame, TrajectoryError, TrajectoryReader
from ..units import SHEAR_VELOCITY, shear_rate, tau_from_t

__all__ = ["REQUIRED_COLUMNS", "DumpFrame", "LammpsDumpTrajectory", "read_dump"]

REQUIRED_COLUMNS = ("id", "x", "y", "vx", "vy")

#: The frames of a dump are :class:`shearband.io.Frame` objects (name of shearband 0.2).
DumpFrame = Frame


class _Truncated(TrajectoryError):
    """The last frame of a dump is cut off (a killed run)."""


def _parse_frame(lines: list[str], i: int, path: str, tilt_lead: float = 0.0) -> tuple[Frame, int]:
    def expect(tag: str) -> None:
        if i >= len(lines) or not lines[i].startswith(tag):
            raise TrajectoryError(f"{path}: expected {tag!r} at line {i + 1}")

    expect("ITEM: TIMESTEP")
    step = int(lines[i + 1])
    i += 2
    expect("ITEM: NUMBER OF ATOMS")
    n = int(lines[i + 1])
    i += 2
    expect("ITEM: BOX BOUNDS")
    header = lines[i].split()
    triclinic = "xy" in header
    bx = [float(v) for v in lines[i + 1].split()]
    by = [float(v) for v in lines[i + 2].split()]
    xy = bx[2] if triclinic else 0.0
    yz = by[2] if triclinic and len(by) > 2 else 0.0
    # LAMMPS writes the bounding box of the tilted cell; undo it (xz = 0 in 2D)
    xlo = bx[0] - min(0.0, xy)
    xhi = bx[1] - max(0.0, xy)
    ylo = by[0] - min(0.0, yz)
    yhi = by[1] - max(0.0, yz)
    i += 4
    expect("ITEM: ATOMS")
    cols = lines[i].split()[2:]
    missing = [c for c in REQUIRED_COLUMNS if c not in cols]
    if missing:
        raise TrajectoryError(f"{path}: dump lacks columns {missing} (need {REQUIRED_COLUMNS})")
    i += 1
    if i + n > len(lines):
        raise _Truncated(f"{path}: frame at step {step} is truncated")
    data = np.array([ln.split() for ln in lines[i : i + n]], dtype=float).reshape(n, len(cols))
    i += n
    Lx, Ly = xhi - xlo, yhi - ylo
    if abs(Lx - Ly) > 1e-9 * Lx:
        raise TrajectoryError(f"{path}: box is not square ({Lx} x {Ly})")
    ids = data[:, cols.index("id")].astype(np.int64)
    order = np.argsort(ids)
    x = data[order, cols.index("x")] - xlo
    y = data[order, cols.index("y")] - ylo
    vel = np.stack([data[order, cols.index("vx")], data[order, cols.index("vy")]], axis=1)
    # atoms may sit slightly outside between re-neighbourings: wrap with Lees-Edwards
    s = (xy - tilt_lead) % Lx
    up = y >= Ly
    down = y < 0.0
    y = np.where(up, y - Ly, np.where(down, y + Ly, y))
    x = np.where(up, x - s, np.where(down, x + s, x))
    U = SHEAR_VELOCITY
    vel[:, 0] = np.where(up, vel[:, 0] - U, np.where(down, vel[:, 0] + U, vel[:, 0]))
    x = np.mod(x, Lx)
    x[x >= Lx] = 0.0
    frame = Frame(
        positions=np.stack([x, y], axis=1),
        velocities=vel,
        box_length=Lx,
        offset=s,
        step=step,
        ids=ids[order],
    )
    return frame, i


def read_dump(path: str | os.PathLike, tilt_lead: float = 0.0) -> list[Frame]:
    """Read every frame of a LAMMPS custom dump (columns ``id x y vx vy``).

    Parameters
    ----------
    path : path
        The dump file.
    tilt_lead : float
        Amount (d) by which the box tilt leads the Lees-Edwards offset of the trajectory
        (``LammpsDeck.tilt_lead`` for a deck of :func:`shearband.lammps.write_deck`;
        0 for a dump of any other deck, whose offset is then the tilt itself).

    Returns
    -------
    list of Frame
        In file order (``step`` set, ``time``/``tau`` unknown: a dump holds no time step).
        A trailing frame cut off by a killed run is dropped.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    TrajectoryError
        If the file is not a custom dump with the required columns.
    """
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"LAMMPS dump {p} does not exist")
    try:
        lines = p.read_text().splitlines()
    except UnicodeDecodeError:
        raise TrajectoryError(f"{p} is not a LAMMPS dump (not a text file)") from None
    frames: list[Frame] = []
    i = 0
    while i < len(lines):
        try:
            frame, i = _parse_frame(lines, i, str(p), tilt_lead)
        except _Truncated:
            if frames:
                break
            raise
        except (ValueError, IndexError) as exc:
            if isinstance(exc, TrajectoryError):
                raise
            raise TrajectoryError(f"{p}: not a LAMMPS custom dump near line {i + 1}") from None
        frames.append(frame)
    if not frames:
        raise TrajectoryError(f"{p}: no frame found")
    return frames


class LammpsDumpTrajectory(TrajectoryReader):
    r"""A LAMMPS custom dump as a :class:`shearband.io.TrajectoryReader` (read at once).

    Parameters
    ----------
    path : path
        The dump file.
    dt : float, optional
        Time step in :math:`2d/U`; by default read from the ``in.shear`` deck written by
        :func:`shearband.lammps.write_deck` next to the dump (needed for :math:`t` and
        :math:`\tau = \varepsilon^2 t`; without it they are NaN).
    tilt_lead : float, optional
        Lead of the tilt over the Lees-Edwards offset (d, :func:`read_dump`); by default
        read from that deck, else 0.
    """

    suffixes = (".dump", ".lammpstrj")
    format = "LAMMPS dump"

    def __init__(
        self, path: str | os.PathLike, dt: float | None = None, tilt_lead: float | None = None
    ) -> None:
        self.path = Path(path)
        deck = self.path.parent / "in.shear"
        settings: dict[str, Any] = {}
        if deck.exists():
            from .deck import parse_deck

            settings = parse_deck(deck)
        if dt is None:
            dt = settings.get("dt")
        if tilt_lead is None:
            tilt_lead = settings.get("tilt_lead", 0.0)
        self.tilt_lead = float(tilt_lead)
        self._frames = read_dump(self.path, self.tilt_lead)
        self.box_length = self._frames[0].box_length
        self.dt = dt
        eps = shear_rate(self.box_length)
        self.parameters = {
            "n": int(self._frames[0].n),
            "box_length": self.box_length,
            "eps": eps,
            "dt": dt,
            "source": "lammps",
        }
        # the deck's contact law (disks of mass 1): the coarse stress fields need it
        if "k_n" in settings and "eta_n" in settings:
            self.parameters.update(k_n=settings["k_n"], eta_n=settings["eta_n"], mass=1.0)
        steps = np.array([f.step for f in self._frames], dtype=np.int64)
        times = steps * dt if dt else np.full(len(self._frames), np.nan)
        self._set_frame_arrays(
            steps=steps,
            times=times,
            taus=tau_from_t(times, eps),
            offsets=np.array([f.offset for f in self._frames]),
        )

    @property
    def n_frames(self) -> int:
        """Number of complete frames."""
        return len(self._frames)

    def _read_frame(self, index: int, velocities: bool) -> Frame:
        f = self._frames[index]
        return Frame(
            positions=f.positions,
            velocities=f.velocities if velocities else None,
            box_length=f.box_length,
            offset=f.offset,
            tau=float(self.taus[index]),
            time=float(self.times[index]),
            step=f.step,
            ids=f.ids,
        )

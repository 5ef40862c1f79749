r"""The ``hydro`` stage: the 1D nonlinear hydrodynamics of the layering mode, one run per closure.

:class:`shearband.theory.hydro1d.LayeringHydro1D` (Eqs. hy1-hy4 without :math:`x`
dependence) started from the DEM's seeded band, :math:`\nu = \nu_0 [1 + a \cos(\pi m
\zeta)]` with :math:`u - \zeta = w = 0` and the DEM's start temperature (that of its
velocity noise; :func:`~shearband.theory.hydro1d.seeded_band_state`), integrated to the DEM's end
(:func:`~shearband.theory.hydro1d.run_layering`, implicit BDF) with the printed ("paper"),
Enskog ("enskog") and the scene's measured closures ("measured", with ``theory.rheology``).
A scene whose DEM starts at random has no seeded band: its hydrodynamics starts from a band
of the noise level's amplitude :math:`\sqrt{\pi/N}` in mode ``dem.seed_mode``.
Each run is one py-pde storage file ``profiles_<closure>.h5``: the x-averaged profiles
``nu, u, w, theta`` on the periodic grid :math:`\zeta \in [-1, 1)` against :math:`\tau`, in
the DEM's conventions (``u`` the full streamwise velocity, ``theta`` as Eq. (cgtm),
:math:`\langle |V|^2 \rangle / 2`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..results import CTX, Inputs, StageContext
from ..rheology_file import file_digest
from ..storage import UNITS, write_fields
from .outputs import HydroOutput, hydro_closures

if TYPE_CHECKING:
    from ...theory.base_state import BaseState
    from ..loader import Scene

__all__ = ["HydroConfig", "hydro_stage"]

#: Relative and absolute tolerances of the implicit integration.
RTOL, ATOL = 1e-6, 1e-10

#: Field order of the stored profiles.
FIELDS = ("nu", "u", "w", "theta")


@dataclass(frozen=True)
class HydroConfig:
    r"""The runs: closures, the seeded band and box, grid and stored times.

    ``nu0``, ``restitution`` ``e``, ``eps = 2d/L``; ``amplitude`` ``a`` and ``mode`` ``m`` of
    the seeded layer (a random DEM start: the noise level :math:`\sqrt{\pi/N}` in mode
    ``dem.seed_mode``); ``grid`` cells on :math:`[-1, 1)`; ``times`` the stored times in
    :math:`\tau` (from 0 to the DEM's end, the compare times included); ``theta_start`` the
    DEM's start temperature :math:`\langle |V|^2 \rangle = 2 \sigma^2` of its velocity
    noise :math:`\sigma` (:data:`shearband.dem.initial.DEFAULT_NOISE`), in :math:`U^2/4`;
    ``rheology`` and
    ``sha256`` the measured closures' file (None without); ``left_out`` the closures of
    ``hydro.closures`` that cannot run, with the reason.
    """

    closures: tuple[str, ...]
    nu0: float
    restitution: float
    eps: float
    amplitude: float
    mode: int
    grid: int
    times: tuple[float, ...]
    theta_start: float | None = None
    rheology: str | None = None
    sha256: str | None = None
    left_out: tuple[tuple[str, str], ...] = ()

    @classmethod
    def from_scene(cls, scene: Scene) -> HydroConfig | None:
        """``[hydro]`` at the scene's box, contact law and seed (None: no closure to run)."""
        from ...dem.initial import DEFAULT_NOISE  # deferred: numba loads on use

        h = scene.hydro
        path = scene.rheology_path()
        closures, left = hydro_closures(scene)
        if not closures:
            return None
        box = scene.box()
        seeded = scene.dem.initial == "seeded"
        end = scene.until_tau()
        taus = [t for t in scene.compare.taus if t <= end]
        grid = [t for t in np.linspace(0.0, end, h.points) if all(abs(t - c) > 1e-9 for c in taus)]
        times = np.union1d(grid, taus)
        return cls(
            closures=tuple(closures),
            nu0=box.area_fraction,
            restitution=scene.contact_law().restitution,
            eps=box.eps,
            amplitude=scene.dem.seed_amplitude if seeded else math.sqrt(math.pi / box.n),
            mode=scene.dem.seed_mode,
            grid=h.grid,
            theta_start=2.0 * DEFAULT_NOISE**2,
            times=tuple(float(t) for t in times),
            rheology=None if path is None else str(path),
            sha256=None if path is None else file_digest(path),
            left_out=tuple(left),
        )

    def base(self, closure: str) -> BaseState:
        """The base state of one closure (the measured one from :attr:`rheology`)."""
        from ...theory.base_state import BaseState  # deferred: loads scipy

        if closure != "measured":
            return BaseState(self.nu0, self.restitution, self.eps, closure)
        from ...theory.measured_closures import MeasuredClosures  # deferred: loads scipy

        if self.rheology is None:
            raise ValueError("closure 'measured' needs theory.rheology")
        path = Path(self.rheology)
        if file_digest(path) != self.sha256:
            raise ValueError(f"{path} changed after the scene was planned: run the scene again")
        mc = MeasuredClosures.from_rheology(path)
        return BaseState(self.nu0, mc.restitution, self.eps, mc.dissipation, closure_model=mc)


def hydro_stage(cfg: HydroConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> HydroOutput:
    r"""Run the layering hydrodynamics from the seeded band with every closure of ``cfg``.

    Parameters
    ----------
    cfg : HydroConfig
        The closures, the seeded band (:math:`a`, :math:`m`), the box and the stored times
        (:math:`\tau`).
    inputs : Inputs
        None used (the stage reads only its configuration).
    wd : Path
        The stage's own directory (its files are written there).
    ctx : StageContext
        Progress bars, announcements and worker cap (part of no hash).
    """
    import pde  # deferred: py-pde loads on use

    from ...theory.hydro1d import (  # deferred: loads py-pde and scipy
        LayeringHydro1D,
        run_layering,
        seeded_band_state,
        zeta_grid,
    )

    files: dict[str, Path] = {}
    theta0: dict[str, float] = {}
    skipped = dict(cfg.left_out)
    times = np.asarray(cfg.times)
    for closure in cfg.closures:
        try:
            base = cfg.base(closure)
            eq = LayeringHydro1D(base)
            grid = zeta_grid(cfg.grid)
            start = seeded_band_state(eq, grid, cfg.amplitude, cfg.mode, cfg.theta_start)
            tau, states = run_layering(
                base, start, float(times[-1]), rtol=RTOL, atol=ATOL, times=times
            )
        except (ValueError, RuntimeError) as exc:
            skipped[closure] = f"not run: {exc}"
            ctx.say(f"hydro ({closure}) {skipped[closure]}")
            continue
        zeta = grid.axes_coords[0]
        series = []
        for st in states:
            nu, ud, w, th = st.data
            vals = {"nu": nu, "u": zeta + ud, "w": w, "theta": 0.5 * th}
            series.append(
                pde.FieldCollection([pde.ScalarField(grid, vals[f], label=f) for f in FIELDS])
            )
        files[closure] = write_fields(
            wd / f"profiles_{closure}.h5",
            series,
            tau,
            {
                "scene": ctx.scene,
                "units": UNITS,
                "quantity": f"1D hydrodynamics (Eqs. hy1-hy4), {closure} closures: x-averaged "
                "nu, u, w, theta (Eq. (cgtm)) from the seeded band",
                "tau": tau,
                "closures": closure,
                "seed_amplitude": cfg.amplitude,
                "seed_mode": cfg.mode,
            },
            coordinates="zeta = eps (y - L/2) on [-1, 1)",
        )
        theta0[closure] = float(base.theta0_cg)
    return HydroOutput(files, theta0, skipped, cfg.nu0, list(files))

"""Load and validate scene files (TOML) against :data:`shearband.scenes.schema.SCHEMA`.

Every error is a :class:`SceneError` (a ``ValueError``) naming the dotted key
(``dem.area_fraction``) and the file, for unknown keys, wrong types, missing values,
values outside the valid range (:mod:`shearband.scenes.values`) and inconsistent
combinations (here).  The result is a :class:`Scene`, a tree of frozen dataclasses
(:mod:`shearband.scenes.sections`).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .. import workload as wl
from ..params import ContactLaw, ShearBox
from .rheology_file import check_measured, check_rheology, rheology_path
from .schema import SCHEMA
from .sections import (
    CalibrationSection,
    CoarseSection,
    CompareSection,
    DemSection,
    HydroSection,
    IdentitySection,
    OutputsSection,
    TDGLSection,
    TheorySection,
    build_section,
    section_values,
)
from .values import SceneError, lookup, unknown, validate_section

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PACKAGE = "shearband.scenes"


@dataclass(frozen=True)
class Scene:
    """A validated scene: a frozen dataclass per section, every key resolved (defaults in).

    Sections are attributes (``scene.dem.n``, :mod:`shearband.scenes.sections`); the
    sub-table ``[tdgl.explicit]`` is ``scene.tdgl.explicit``.

    Attributes
    ----------
    scene, dem, compare, coarse, theory, tdgl, calibration, hydro, outputs : dataclass
        The sections.
    path : str or None
        File the scene came from (for messages).
    raw : dict
        The parsed TOML as given (for overrides).
    """

    scene: IdentitySection
    dem: DemSection
    compare: CompareSection
    coarse: CoarseSection
    theory: TheorySection
    tdgl: TDGLSection
    calibration: CalibrationSection
    hydro: HydroSection
    outputs: OutputsSection
    path: str | None = None
    raw: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_values(
        cls, data: Mapping[str, Mapping[str, Any]], path: str | None = None, raw: Any = None
    ) -> Scene:
        """The scene of validated ``{section: {key: value}}`` (dotted sub-table names).

        Parameters
        ----------
        data : mapping
            The validated values ``{section: {key: value}}``, sub-tables under their dotted
            names (``"tdgl.explicit"``).
        path : str, optional
            The scene file (None for a scene without a file).
        raw : mapping, optional
            The scene's table as read (kept for the run directory's record).
        """
        tops = [s.name for s in SCHEMA if "." not in s.name]
        secs: dict[str, Any] = {}
        for name in tops:
            subs = {
                s.name.split(".", 1)[1]: build_section(s.name, data[s.name])
                for s in SCHEMA
                if s.name.startswith(name + ".")
            }
            secs[name] = build_section(name, data[name], **subs)
        return cls(**secs, path=path, raw=dict(raw or {}))

    @property
    def name(self) -> str:
        """Scene name (``[scene] name``)."""
        return self.scene.name

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """The resolved values ``{section: {key: value}}`` (JSON-safe; dotted sub-tables)."""
        out: dict[str, dict[str, Any]] = {}
        for sec in SCHEMA:
            top, _, sub = sec.name.partition(".")
            obj = getattr(self, top)
            out[sec.name] = section_values(getattr(obj, sub) if sub else obj)
        return out

    def content_hash(self) -> str:
        """SHA-256 of the resolved values (canonical JSON), hex."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    # -- derived physical objects -------------------------------------------------------
    def box(self) -> ShearBox:
        """The :class:`~shearband.params.ShearBox` of ``[dem]``."""
        d = self.dem
        return ShearBox(n=d.n, box_length=d.box_length, area_fraction=d.area_fraction)

    def contact_law(self) -> ContactLaw:
        """The :class:`~shearband.params.ContactLaw` of ``[dem]`` (paper units inside)."""
        d = self.dem
        law0 = ContactLaw.from_u_units(d.k_n, 1.0)
        if d.restitution is not None:
            return ContactLaw.from_restitution(d.restitution, k_n=law0.k_n)
        eta = 1.0 if d.eta_n is None else d.eta_n
        return ContactLaw.from_u_units(d.k_n, eta)

    def time_step(self) -> float:
        """DEM time step in :math:`2d/U` (``[dem] dt`` or :math:`t_c/20`)."""
        law = self.contact_law()
        dt = self.dem.dt
        return law.default_time_step() if dt is None else law.check_time_step(dt)

    def measured_path(self) -> Path | None:
        """``tdgl.measured`` resolved (relative to the scene file's directory), or None."""
        value = self.tdgl.measured
        return None if value is None else rheology_path(value, self.path)

    def rheology_path(self) -> Path | None:
        """``theory.rheology`` resolved (relative to the scene file's directory), or None."""
        value = self.theory.rheology
        return None if value is None else rheology_path(value, self.path)

    def until_tau(self) -> float:
        """End of the DEM run in ``tau``."""
        u = self.dem.until_tau
        return max(self.compare.taus) if u is None else u

    def tdgl_until_tau(self) -> float:
        """End of the TDGL runs in ``tau`` (``tdgl.until_tau``, default 4 x the DEM's)."""
        u = self.tdgl.until_tau
        return 4.0 * self.until_tau() if u is None else float(u)

    def group_taus(self) -> list[float]:
        """Snapshot times of the DEM: the compare taus plus the history times.

        History times (``compare.history_points`` evenly spaced from 0 to the DEM's end)
        closer to an earlier time than two sample spans are dropped, so the K-sample groups
        never overlap.
        """
        c = self.compare
        until = self.until_tau()
        span = 2.0 * c.samples * c.sample_every * self.time_step() * self.box().eps ** 2
        times = sorted(float(t) for t in c.taus)
        for t in np.linspace(0.0, until, c.history_points):
            if all(abs(t - s) > span for s in times):
                times.append(float(t))
                times.sort()
        return times

    def workload(self) -> dict[str, Any]:
        """Estimated work of a run of the scene (:mod:`shearband.workload`), upper bounds.

        Returns
        -------
        dict
            ``dem_steps`` (steps of one DEM replica: to the end time, plus the samples of a
            last snapshot group starting there), ``replicas``, ``particle_steps`` (all
            replicas), ``dem_processes`` (replicas running at once on the local cores),
            ``dem_memory_bytes`` (all of them), ``frames`` (snapshot frames per replica:
            compare taus plus history points, ``compare.samples`` each),
            ``snapshot_bytes`` (all replicas), ``tdgl_runs`` (one per source),
            ``tdgl_cells``, ``tdgl_until_tau``, ``tdgl_steps`` (per run),
            ``tdgl_cell_steps`` (all runs), ``tdgl_memory_bytes`` (one run) and
            ``cpu_seconds`` (DEM and TDGL at the documented throughputs).
        """
        d, c, t = self.dem, self.compare, self.tdgl
        box = self.box()
        n = int(box.n)
        extra = (int(c.samples) - 1) * int(c.sample_every)
        steps = wl.dem_steps(until_tau=self.until_tau(), eps=box.eps, dt=self.time_step()) + extra
        replicas = int(d.replicas)
        procs = max(1, min(replicas, os.cpu_count() or 1))
        frames = (len(c.taus) + int(c.history_points)) * int(c.samples)
        cells = math.prod(int(v) for v in t.grid)
        t_until = self.tdgl_until_tau()
        t_steps = wl.tdgl_steps(t_until, float(t.dt))
        runs = len(t.sources)
        pst = wl.particle_steps(n, steps, replicas)
        cst = float(cells) * float(t_steps) * runs
        return {
            "n": n,
            "dem_steps": steps,
            "replicas": replicas,
            "particle_steps": pst,
            "dem_processes": procs,
            "dem_memory_bytes": procs * wl.dem_memory_bytes(n),
            "frames": frames,
            "snapshot_bytes": replicas * wl.snapshot_bytes(n, frames),
            "tdgl_runs": runs,
            "tdgl_cells": cells,
            "tdgl_until_tau": t_until,
            "tdgl_steps": t_steps,
            "tdgl_cell_steps": cst,
            "tdgl_memory_bytes": wl.tdgl_memory_bytes(
                cells, len(c.taus), int(t.projections) * int(t.grid[-1])
            ),
            "cpu_seconds": pst / wl.PARTICLE_STEPS_PER_CPU_SECOND
            + cst / wl.TDGL_CELL_STEPS_PER_CPU_SECOND,
        }

    def with_overrides(self, overrides: Mapping[str, Any]) -> Scene:
        """A new validated scene with dotted keys replaced (``{"dem.area_fraction": 0.2}``).

        Setting one of the exclusive pairs (``box_length``/``area_fraction``,
        ``eta_n``/``restitution``) removes the other.
        """
        raw = copy.deepcopy(self.raw)
        exclusive = {
            "dem.box_length": "dem.area_fraction",
            "dem.area_fraction": "dem.box_length",
            "dem.eta_n": "dem.restitution",
            "dem.restitution": "dem.eta_n",
        }
        for key, value in overrides.items():
            *secs, name = key.split(".")
            if not secs:
                raise SceneError("override keys must be dotted (section.key)", key, self.path)
            table = raw
            for s in secs:
                table = table.setdefault(s, {})
            table[name] = value
            if key in exclusive:
                *osecs, oname = exclusive[key].split(".")
                otable = raw
                for s in osecs:
                    otable = otable.get(s, {})
                otable.pop(oname, None)
        return validate(raw, self.path)


def validate(raw: Mapping[str, Any], path: str | None = None) -> Scene:
    """Validate a parsed scene table and resolve defaults.

    Parameters
    ----------
    raw : mapping
        The parsed TOML (``{section: {key: value}}``).
    path : str, optional
        The file name used in error messages.

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        Naming the key and the file.
    """
    raw_table: dict[str, Any] = copy.deepcopy(dict(raw))
    raw = raw_table
    top = tuple(s.name for s in SCHEMA if "." not in s.name)
    for name in raw:
        if name not in top:
            raise unknown(name, top, path, "section")
    if "scene" not in raw or "dem" not in raw:
        missing = "scene" if "scene" not in raw else "dem"
        raise SceneError("section is required but missing", missing, path)
    data: dict[str, dict[str, Any]] = {}
    for sec in SCHEMA:
        table = lookup(raw_table, sec.name)
        data[sec.name] = validate_section(sec, {} if table is None else table, path)
    _cross_check(data, path)
    scene = Scene.from_values(data, path, raw_table)
    try:
        scene.box()
    except (ValueError, TypeError) as exc:
        raise SceneError(str(exc), "dem", path) from None
    try:
        scene.contact_law()
    except (ValueError, TypeError) as exc:
        raise SceneError(str(exc), "dem", path) from None
    _check_workload(scene, path, memory_only=True)  # before the checks that follow from N
    spacing = scene.box().box_length / data["coarse"]["grid"]
    if spacing > 2.0 * data["coarse"]["width"]:
        raise SceneError(
            f"= {data['coarse']['grid']} gives a grid spacing {spacing:.4g} d above twice the "
            f"kernel width {data['coarse']['width']} d (half the truncation radius): use at "
            f"least {math.ceil(scene.box().box_length / (2.0 * data['coarse']['width']))} cells",
            "coarse.grid",
            path,
        )
    try:
        scene.time_step()
    except (ValueError, TypeError) as exc:
        raise SceneError(str(exc), "dem.dt", path) from None
    _check_workload(scene, path)
    if data["tdgl"]["measured"] is not None:
        where = scene.measured_path()
        assert where is not None
        try:
            check_measured(where, scene.box().area_fraction, scene.box().eps)
        except (ValueError, TypeError, OSError) as exc:
            raise SceneError(
                f"= {data['tdgl']['measured']!r}: {exc}", "tdgl.measured", path
            ) from None
    if data["theory"]["rheology"] is not None:
        where = scene.rheology_path()
        assert where is not None
        try:
            check_rheology(where, scene.box().area_fraction, scene.contact_law().restitution)
        except (ValueError, TypeError) as exc:
            raise SceneError(
                f"= {data['theory']['rheology']!r}: {exc}", "theory.rheology", path
            ) from None
    return scene


def _cross_check(data: dict[str, dict[str, Any]], path: str | None) -> None:
    dem = data["dem"]
    if (dem["box_length"] is None) == (dem["area_fraction"] is None):
        raise SceneError("give exactly one of box_length and area_fraction", "dem", path)
    if dem["restitution"] is not None and dem["eta_n"] is not None:
        raise SceneError("give restitution or eta_n, not both", "dem", path)
    if dem["initial"] == "seeded" and dem["seed_amplitude"] <= 0.0:
        raise SceneError("must be > 0 when dem.initial = 'seeded'", "dem.seed_amplitude", path)
    taus = data["compare"]["taus"]
    if sorted(taus) != taus or len(set(taus)) != len(taus):
        raise SceneError(f"must be strictly increasing, got {taus}", "compare.taus", path)
    if dem["until_tau"] is not None and dem["until_tau"] < max(taus):
        raise SceneError(
            f"= {dem['until_tau']} is before the last compare tau {max(taus)}",
            "dem.until_tau",
            path,
        )
    if data["coarse"]["grid"] % 2:
        raise SceneError(
            f"= {data['coarse']['grid']} must be even (profiles reflect the cell centres about "
            "zeta = 0)",
            "coarse.grid",
            path,
        )
    if data["tdgl"]["until_tau"] is not None and data["tdgl"]["until_tau"] < max(taus):
        raise SceneError(
            f"= {data['tdgl']['until_tau']} is before the last compare tau {max(taus)}",
            "tdgl.until_tau",
            path,
        )
    if data["tdgl"]["order"] not in (3, 5):
        raise SceneError(f"= {data['tdgl']['order']} is not 3 or 5", "tdgl.order", path)
    sources = data["tdgl"]["sources"]
    if len(set(sources)) != len(sources):
        raise SceneError(f"lists a source twice: {sources}", "tdgl.sources", path)
    if data["tdgl"]["measured"] is not None and "measured" not in sources:
        data["tdgl"]["sources"] = sources = [*sources, "measured"]
    if "measured" in sources and data["tdgl"]["measured"] is None:
        raise SceneError(
            "names 'measured', which needs tdgl.measured (a `shearband coeffs --from-dem "
            "--out` file)",
            "tdgl.sources",
            path,
        )
    if "explicit" in sources:
        ex = data["tdgl.explicit"]
        need = ["sigma_c", "q_c", "D", "beta_bar"] + (
            ["gamma_bar"] if data["tdgl"]["order"] == 5 else []
        )
        for key in need:
            if ex[key] is None:
                raise SceneError(
                    "is required when 'explicit' is in tdgl.sources", f"tdgl.explicit.{key}", path
                )
    if "gamma_bar" in data["calibration"]["fit"] and data["tdgl"]["order"] != 5:
        raise SceneError(
            "lists gamma_bar, which only the quintic equation has (tdgl.order = 5)",
            "calibration.fit",
            path,
        )


def _check_workload(scene: Scene, path: str | None, memory_only: bool = False) -> None:
    """Refuse a scene whose :meth:`Scene.workload` is past a limit of
    :mod:`shearband.workload` (or the machine's memory), naming the keys and the estimate.

    ``memory_only``: only the DEM's memory (it needs only the box, not the time step).
    """
    if memory_only:
        d = scene.dem
        n = int(scene.box().n)
        procs = max(1, min(int(d.replicas), os.cpu_count() or 1))
        try:
            wl.check_memory(
                f"dem.n = {n} ({procs} DEM process(es) at once)",
                procs * wl.dem_memory_bytes(n),
                "the DEM state",
            )
        except wl.WorkloadError as exc:
            err = SceneError(str(exc), None, path)
            err.key = "dem.n"
            raise err from None
        return
    from ..coarse.fields import check_grid_budget

    g = int(scene.coarse.grid)
    try:  # the coarse stage's own budget, before the DEM it waits for
        check_grid_budget((g, g), n_fields=len(scene.coarse.fields), name="coarse.grid")
    except ValueError as exc:
        grid_err = SceneError(str(exc), None, path)
        grid_err.key = "coarse.grid"
        raise grid_err from None
    w = scene.workload()
    d, c, t = scene.dem, scene.compare, scene.tdgl
    until = "dem.until_tau" if d.until_tau is not None else "tau (the last compare.taus)"
    checks: list[tuple[str, Callable[[], object]]] = [
        (
            "compare",
            lambda: wl.check_count(
                f"compare.samples = {c.samples} per time at {len(c.taus)} compare.taus "
                f"and compare.history_points = {c.history_points}",
                w["frames"],
                wl.MAX_SNAPSHOT_FRAMES,
                "snapshot frames per DEM run",
            ),
        ),
        (
            "compare",
            lambda: wl.check_memory(
                f"{w['frames']} snapshot frames (compare.samples = {c.samples}, "
                f"compare.history_points = {c.history_points}) of dem.n = {w['n']} disks "
                f"x dem.replicas = {w['replicas']}",
                w["snapshot_bytes"],
                "the stored snapshots (disk)",
                limit=wl.MAX_SNAPSHOT_BYTES,
            ),
        ),
        (
            "dem",
            lambda: wl.check_work(
                f"the DEM of dem.n = {w['n']} disks to {until} = {scene.until_tau():g} "
                f"({w['dem_steps']:.3g} steps of dt = {scene.time_step():.3g}) x dem.replicas "
                f"= {w['replicas']}",
                w["particle_steps"],
                wl.MAX_PARTICLE_STEPS,
                "particle-steps",
                wl.PARTICLE_STEPS_PER_CPU_SECOND,
            ),
        ),
        (
            "tdgl",
            lambda: wl.check_tdgl_run(
                t.grid,
                w["tdgl_until_tau"],
                t.dt,
                runs=w["tdgl_runs"],
                stored_states=len(c.taus),
                projection_values=int(t.projections) * int(t.grid[-1]),
                grid_name="tdgl.grid =",
                dt_name="tdgl.dt",
                until_name="tdgl.until_tau",
                runs_name="len(tdgl.sources)",
                projections_name="tdgl.projections",
            ),
        ),
    ]
    for key, check in checks:
        try:
            check()
        except wl.WorkloadError as exc:
            err = SceneError(str(exc), None, path)
            err.key = key
            raise err from None


def packaged_scenes() -> list[str]:
    """Names of the scenes shipped with the package."""
    files = resources.files(PACKAGE)
    return sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".toml"))


def _read_toml(text: str, path: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"is not valid TOML: {exc}", None, path) from None
    except RecursionError:
        raise SceneError(f"scene file {path}: its tables or arrays nest too deep") from None


def load_scene(scene: str | Path, overrides: Mapping[str, Any] | None = None) -> Scene:
    """Load a packaged scene by name or a scene file by path, and validate it.

    Parameters
    ----------
    scene : str or Path
        A packaged scene name (see :func:`packaged_scenes`) or a path to a ``.toml``.
    overrides : mapping, optional
        Dotted keys to replace (see :meth:`Scene.with_overrides`).

    Returns
    -------
    Scene

    Examples
    --------
    >>> from shearband.scenes import load_scene
    >>> load_scene("quick").dem.initial
    'seeded'
    """
    text_path = str(scene)
    p = Path(text_path)
    if p.suffix == ".toml" or p.exists() or "/" in text_path:
        if p.is_dir():
            raise SceneError(f"scene file {text_path} is a directory; give a .toml file")
        if not p.is_file():
            raise FileNotFoundError(f"scene file {text_path} does not exist")
        try:
            text = p.read_bytes().decode("utf-8")
        except UnicodeDecodeError:
            raise SceneError(f"scene file {text_path} is not a text (UTF-8 TOML) file") from None
        raw = _read_toml(text, str(p))
        result = validate(raw, str(p))
    else:
        names = packaged_scenes()
        if text_path not in names:
            raise SceneError(
                f"unknown scene {text_path!r}: packaged scenes are {', '.join(names)}; "
                "or give a path to a .toml file",
                None,
                None,
            )
        res = resources.files(PACKAGE) / f"{text_path}.toml"
        raw = _read_toml(res.read_text(), f"<packaged scene {text_path}.toml>")
        result = validate(raw, f"<packaged scene {text_path}.toml>")
    if overrides:
        result = result.with_overrides(overrides)
    return result

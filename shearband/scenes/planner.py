"""Planning and the content-hashed stage cache of a run directory.

A run is a graph of :class:`Stage` s (:mod:`shearband.scenes.graph`).  Each stage is a plain
function of its own configuration (the part of the scene it reads) and of its inputs'
results; its content hash is the SHA-256 of (stage name, its configuration, its inputs'
hashes, the shearband version, and the code identity of its function,
:func:`shearband.scenes.fingerprint.code_fingerprint`), so a stage whose code changed is
never reused.  :func:`plan` keeps only the stages the requested outputs need;
:func:`run_plan` executes them in order, storing each result in
``DIR/stages/<name>-<hash12>/`` and marking it finished by an atomically written
``stage.json`` (the stage's record, its hash and its wall time).  A stage whose
``stage.json`` exists with the same hash is not run again, so re-running an unchanged scene
does no work and changing only a plot option reruns only the plotting stage (and the
report, which embeds the figures).

A stage's configuration is a frozen dataclass (the scene's stages,
:mod:`shearband.scenes.stages`) or a JSON-safe mapping; its JSON form
(:func:`config_record`) enters the hash.  A stage's result is a typed object (its
:attr:`Stage.output` class, with ``to_record()`` and ``from_record(record, workdir)``; its
fields live in py-pde storage files in the stage directory) or, for a stage without an
output class, a JSON-safe dict.
A finished stage's value is always rebuilt from its record, so a later stage sees the same
inputs whether its inputs ran now or were reused.

A stage that was interrupted leaves its directory without ``stage.json``; the next
run calls the stage function again with the same directory, so a stage that writes
checkpoints (the DEM) resumes from them.

The run directory holds ``run.json``, naming the scene and the shearband version that
made it.  :func:`check_run_dir` refuses a directory made by another scene (unless
``force``); :func:`open_run_dir` says plainly when the shearband version or the scene's
content differs (stages then rerun where their hashes changed; old stage directories are
kept, never overwritten, since they are keyed by hash).  One process at a time works in a
run directory (:func:`run_lock`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from .. import __version__
from ..io import ExclusiveLock, check_output, dumps, read_json, write_json
from .fingerprint import code_fingerprint

logger = logging.getLogger(__name__)

#: A stage function: ``func(config, inputs, workdir) -> value`` (typed output or dict); the
#: graph's stages are typed one by one (:func:`shearband.scenes.graph.typed_stage`).
StageFunc = Callable[[Any, Mapping[str, "StageResult"], Path], Any]


class RecordedOutput(Protocol):
    """What a typed stage result provides: a JSON-safe record and the way back."""

    def to_record(self) -> dict[str, Any]:
        """JSON-safe record (files named relative to the stage directory)."""
        ...


@dataclass(frozen=True)
class Stage:
    """One node of the stage graph.

    Parameters
    ----------
    name : str
        Stage name (unique in a graph).
    func : callable
        ``func(config, inputs, workdir) -> value``: ``config`` is this stage's own
        configuration, ``inputs`` maps each dependency's name to its
        :class:`StageResult`, ``workdir`` is the stage's own directory (files it
        writes go there).
    deps : tuple of str
        Names of the stages whose results it reads.
    config : frozen dataclass or dict
        The stage's configuration (a dict must be JSON-safe); part of the content hash
        (:func:`config_record`).
    output : class, optional
        The type of the value ``func`` returns: it has ``to_record()`` and a classmethod
        ``from_record(record, workdir)``.  None: ``func`` returns a JSON-safe dict.
    """

    name: str
    func: StageFunc
    deps: tuple[str, ...] = ()
    config: Any = field(default_factory=dict)
    output: Any = None

    def config_value(self) -> Any:
        """What ``func`` receives: the dataclass itself, or a fresh dict of a mapping."""
        if dataclasses.is_dataclass(self.config):
            return self.config
        return dict(self.config)

    def record_of(self, value: Any) -> dict[str, Any]:
        """The JSON-safe record of a value this stage returned."""
        if self.output is None:
            if not isinstance(value, dict):
                raise TypeError(
                    f"stage {self.name!r} returned {type(value).__name__}, expected dict"
                )
            return json.loads(dumps(value))
        if not isinstance(value, self.output):
            raise TypeError(
                f"stage {self.name!r} returned {type(value).__name__}, "
                f"expected {self.output.__name__}"
            )
        return json.loads(dumps(value.to_record()))

    def value_of(self, record: Mapping[str, Any], workdir: Path) -> Any:
        """The stage's value rebuilt from its record.

        Parameters
        ----------
        record : mapping
            The stage's JSON record (``stage.json``'s value).
        workdir : Path
            The stage's directory (its files are read from there).
        """
        if self.output is None:
            return dict(record)
        return self.output.from_record(record, Path(workdir))


@dataclass(frozen=True)
class StageResult:
    """A finished stage: its value, directory, hash and wall time (s)."""

    name: str
    value: Any
    workdir: Path
    hash: str
    seconds: float
    cached: bool


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def config_record(config: Any) -> dict[str, Any]:
    """The JSON form of a stage configuration (a dataclass's fields, nested ones as dicts)."""
    if dataclasses.is_dataclass(config) and not isinstance(config, type):
        return dataclasses.asdict(config)
    return dict(config)


def stage_hashes(stages: Mapping[str, Stage], version: str = __version__) -> dict[str, str]:
    """Content hash of every stage (config, inputs' hashes, version and code identity).

    Parameters
    ----------
    stages : mapping of str to Stage
        The stage graph.
    version : str
        The shearband version that enters every hash.
    """
    out: dict[str, str] = {}

    def visit(name: str, trail: tuple[str, ...]) -> str:
        if name in out:
            return out[name]
        if name in trail:
            raise ValueError(f"stage graph has a cycle: {' -> '.join(trail + (name,))}")
        if name not in stages:
            raise ValueError(f"stage {trail[-1]!r} depends on unknown stage {name!r}")
        st = stages[name]
        dep_hashes = [visit(d, trail + (name,)) for d in st.deps]
        code = code_fingerprint(st.func)
        text = _canonical([st.name, config_record(st.config), dep_hashes, version, code])
        out[name] = hashlib.sha256(text.encode()).hexdigest()
        return out[name]

    for n in stages:
        visit(n, ())
    return out


def plan(stages: Mapping[str, Stage], targets: Iterable[str]) -> list[str]:
    """The stages needed for ``targets``, in an order that respects dependencies.

    Parameters
    ----------
    stages : mapping of name to Stage
        The full graph.
    targets : iterable of str
        Stages whose results are wanted (e.g. the outputs' stages).

    Returns
    -------
    list of str
        Topologically ordered names; stages no target needs are left out.
    """
    order: list[str] = []
    seen: set[str] = set()

    def visit(name: str, trail: tuple[str, ...]) -> None:
        if name in seen:
            return
        if name in trail:
            raise ValueError(f"stage graph has a cycle: {' -> '.join(trail + (name,))}")
        if name not in stages:
            raise ValueError(f"unknown stage {name!r}; stages: {', '.join(stages)}")
        for d in stages[name].deps:
            visit(d, trail + (name,))
        seen.add(name)
        order.append(name)

    for t in targets:
        visit(t, ())
    return order


def stage_dir(run_dir: Path, name: str, digest: str) -> Path:
    """Directory of stage ``name`` with content hash ``digest`` inside ``run_dir``.

    Parameters
    ----------
    run_dir : Path
        The run directory.
    name : str
        The stage's name.
    digest : str
        Its content hash (:func:`stage_hashes`).
    """
    return Path(run_dir) / "stages" / f"{name}-{digest[:12]}"


def load_finished(run_dir: Path, stage: Stage, digest: str) -> StageResult | None:
    """The finished result of ``stage`` with this hash, or None.

    Parameters
    ----------
    run_dir : Path
        The run directory.
    stage : Stage
        The stage.
    digest : str
        Its content hash (:func:`stage_hashes`).
    """
    wd = stage_dir(run_dir, stage.name, digest)
    marker = wd / "stage.json"
    if not marker.is_file():
        return None
    rec = read_json(marker, "stage record")
    if rec.get("hash") != digest:
        return None
    value = stage.value_of(rec["result"], wd)
    return StageResult(stage.name, value, wd, digest, float(rec["seconds"]), True)


def run_plan(
    stages: Mapping[str, Stage],
    order: Iterable[str],
    run_dir: Path,
    *,
    progress: Callable[[str], object] | None = None,
    version: str = __version__,
) -> dict[str, StageResult]:
    """Run the planned stages, reusing finished ones with the same hash.

    Parameters
    ----------
    stages : mapping of name to Stage
    order : iterable of str
        Output of :func:`plan`.
    run_dir : Path
        Run directory.
    progress : callable, optional
        Called with one line of text per stage (start, reuse, finish).
    version : str
        Version string that enters the hashes (default: the package's).

    Returns
    -------
    dict of name to StageResult
    """
    say = progress or (lambda msg: logger.info(msg))
    hashes = stage_hashes(stages, version)
    results: dict[str, StageResult] = {}
    order = list(order)
    for i, name in enumerate(order, 1):
        st = stages[name]
        digest = hashes[name]
        done = load_finished(run_dir, st, digest)
        if done is not None:
            say(f"[{i}/{len(order)}] {name}: cached ({digest[:12]}, took {done.seconds:.1f} s)")
            results[name] = done
            continue
        wd = stage_dir(run_dir, name, digest)
        resumed = wd.exists()
        wd.mkdir(parents=True, exist_ok=True)
        say(f"[{i}/{len(order)}] {name}: {'resuming' if resumed else 'running'} ...")
        t0 = time.perf_counter()
        inputs = {d: results[d] for d in st.deps}
        record = st.record_of(st.func(st.config_value(), inputs, wd))
        seconds = time.perf_counter() - t0
        write_json(
            wd / "stage.json",
            {"name": name, "hash": digest, "seconds": seconds, "result": record},
            sort_keys=True,
        )
        value = st.value_of(record, wd)  # as a later run will see it
        results[name] = StageResult(name, value, wd, digest, seconds, False)
        say(f"[{i}/{len(order)}] {name}: done in {seconds:.1f} s")
    return results


#: Entries of a run directory that are not results (the lock file of :func:`run_lock`).
_HOUSEKEEPING = (".lock",)


def check_run_dir(run_dir: Path, scene_name: str, *, force: bool = False) -> None:
    """Refuse ``run_dir`` if it cannot hold a run of ``scene_name``; writes nothing.

    Parameters
    ----------
    run_dir : Path
        The directory asked for.
    scene_name : str
        The scene that would run into it.
    force : bool
        Accept a directory that holds a run of another scene.

    Raises
    ------
    ValueError
        If ``run_dir`` is a file, a non-empty directory that is not a run directory, or holds
        a run of another scene (and ``force`` is False).
    """
    run_dir = Path(run_dir)
    check_output(run_dir, directory=True, option="--out")
    manifest = run_dir / "run.json"
    if (
        run_dir.is_dir()
        and not manifest.is_file()
        and any(p.name not in _HOUSEKEEPING for p in run_dir.iterdir())
    ):
        raise ValueError(
            f"--out {run_dir} exists, is not empty and is not a shearband run directory "
            "(no run.json); choose another directory"
        )
    if manifest.is_file():
        old = read_json(manifest, "run manifest")
        if old.get("scene") != scene_name and not force:
            raise ValueError(
                f"--out {run_dir} holds a run of scene {old.get('scene')!r}, not "
                f"{scene_name!r}; choose another directory or pass --force to share it"
            )


def run_lock(run_dir: Path) -> ExclusiveLock:
    """The exclusive lock of a run directory (one process per run directory).

    A second process that asks for it while the first holds it gets a one-line
    :class:`~shearband.io.LockedError` naming the directory and the holder's pid.
    """
    Path(run_dir).mkdir(parents=True, exist_ok=True)
    return ExclusiveLock(run_dir, "run directory")


def open_run_dir(
    run_dir: Path,
    scene_name: str,
    scene_data: Mapping[str, Any],
    *,
    force: bool = False,
    version: str = __version__,
) -> list[str]:
    """Create or check a run directory; return notes to show the user.

    Call it holding :func:`run_lock` of the directory.

    Parameters
    ----------
    run_dir : Path
        The run directory (created if absent).
    scene_name : str
        The scene that runs into it.
    scene_data : mapping
        The scene's values, recorded in the directory.
    force : bool
        Accept a directory that holds a run of another scene.
    version : str
        The shearband version recorded with the run.

    Raises
    ------
    ValueError
        See :func:`check_run_dir`.
    """
    run_dir = Path(run_dir)
    check_run_dir(run_dir, scene_name, force=force)
    manifest = run_dir / "run.json"
    notes: list[str] = []
    if manifest.is_file():
        old = read_json(manifest, "run manifest")
        if old.get("version") != version:
            notes.append(
                f"{run_dir} was made by shearband {old.get('version')}; this is {version}: "
                "no stage is reused across versions (old stage directories are kept)"
            )
        changed = sorted(
            f"{sec}.{k}"
            for sec, table in scene_data.items()
            for k, v in table.items()
            if old.get("data", {}).get(sec, {}).get(k, v) != v
        )
        if changed:
            notes.append(
                f"scene {scene_name!r} changed since the last run in {run_dir} "
                f"({', '.join(changed)}): stages that depend on these rerun, the others are reused"
            )
    write_json(
        manifest,
        {"scene": scene_name, "version": version, "data": json.loads(_canonical(scene_data))},
        sort_keys=True,
    )
    return notes

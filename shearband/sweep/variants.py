"""Scene variants of a sweep: ``--vary key=start:stop:step`` and ``--seeds K``.

A variant is a set of dotted-key overrides of a scene (``dem.area_fraction = 0.2``,
``dem.seed = 3``); :func:`expand_variants` forms the Cartesian product of the varied
values and the seeds.  A bare key (``area_fraction``) is resolved against the scene
schema when it names exactly one key.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..workload import (
    MAX_PARTICLE_STEPS,
    MAX_RUNS,
    PARTICLE_STEPS_PER_CPU_SECOND,
    check_count,
    check_work,
)

_RANGE = re.compile(r"^\s*([^:]+):([^:]+):([^:]+)\s*$")


#: Characters a variant label (its directory name) may not hold: path separators, NUL.
_UNSAFE = re.compile(r"[/\\\x00]")


@dataclass(frozen=True)
class Variant:
    """One scene variant: a label and its dotted-key overrides.

    The label names the variant's directory inside the sweep directory, so it is one plain
    path component (no separator, not ``.`` or ``..``).
    """

    label: str
    overrides: dict[str, Any]

    def __post_init__(self) -> None:
        if not self.label or self.label in (".", "..") or _UNSAFE.search(self.label):
            raise ValueError(
                f"variant label {self.label!r} is not a plain directory name (no '/', '\\', "
                "'.' or '..')"
            )


def _number(text: str, spec: str) -> float | int:
    v: float | int
    try:
        v = int(text)
    except ValueError:
        try:
            v = float(text)
        except ValueError:
            raise ValueError(f"--vary {spec!r}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise ValueError(f"--vary {spec!r}: {text!r} is not finite")
    return v


def parse_vary(spec: str) -> tuple[str, list[Any]]:
    """Parse ``key=start:stop:step`` (stop included) or ``key=v1,v2,...``.

    Parameters
    ----------
    spec : str
        The ``--vary`` argument.

    Returns
    -------
    (str, list)
        The key and its values.

    Examples
    --------
    >>> from shearband.sweep.variants import parse_vary
    >>> parse_vary("area_fraction=0.14:0.20:0.02")
    ('area_fraction', [0.14, 0.16, 0.18, 0.2])
    >>> parse_vary("dem.seed=1,2")
    ('dem.seed', [1, 2])
    """
    if "=" not in spec:
        raise ValueError(f"--vary {spec!r}: expected key=start:stop:step or key=v1,v2")
    key, _, rhs = spec.partition("=")
    key = key.strip()
    if not key:
        raise ValueError(f"--vary {spec!r}: empty key")
    m = _RANGE.match(rhs)
    if m:
        start, stop, step = (_number(t, spec) for t in m.groups())
        if step <= 0:
            raise ValueError(f"--vary {spec!r}: step = {step} must be > 0")
        if stop < start:
            raise ValueError(f"--vary {spec!r}: stop = {stop} is below start = {start}")
        n = int(math.floor((stop - start) / step + 1e-9)) + 1
        if n > 1000:
            raise ValueError(f"--vary {spec!r}: {n} values, at most 1000 allowed")
        if all(isinstance(v, int) for v in (start, stop, step)):
            return key, [start + i * step for i in range(n)]
        return key, [round(start + i * step, 12) for i in range(n)]
    values = [_number(t.strip(), spec) if _looks_numeric(t) else t.strip() for t in rhs.split(",")]
    if not values or any(v == "" for v in values):
        raise ValueError(f"--vary {spec!r}: empty value")
    return key, values


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def resolve_key(key: str, sections: Mapping[str, Iterable[str]]) -> str:
    """Return the dotted form ``section.key`` of ``key``.

    Parameters
    ----------
    key : str
        Dotted (``dem.area_fraction``) or bare (``area_fraction``).
    sections : mapping
        Section name -> key names (the scene schema).
    """
    if "." in key:
        sec, _, name = key.partition(".")
        if sec not in sections or name not in set(sections[sec]):
            raise ValueError(f"--vary key {key!r} is not a scene key")
        return key
    hits = [f"{s}.{key}" for s, names in sections.items() if key in set(names)]
    if not hits:
        raise ValueError(f"--vary key {key!r} is not a scene key")
    if len(hits) > 1:
        raise ValueError(f"--vary key {key!r} is ambiguous: use one of {hits}")
    return hits[0]


def expand_variants(
    vary: Sequence[tuple[str, Sequence[Any]]],
    seeds: int = 1,
    *,
    seed_key: str = "dem.seed",
    first_seed: int = 1,
) -> list[Variant]:
    """Cartesian product of the varied values and ``seeds`` seeds.

    Parameters
    ----------
    vary : sequence of (dotted key, values)
    seeds : int
        Number of seeds (>= 1); seeds ``first_seed ... first_seed + seeds - 1``.
    seed_key : str
        Dotted key of the random seed.
    """
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ValueError(f"seeds = {seeds!r} must be an integer in [1, inf)")
    count = math.prod(len(v) for _, v in vary) * seeds
    what = " x ".join([f"{len(v)} {k} values" for k, v in vary] + [f"seeds = {seeds}"])
    check_count(what, count, MAX_RUNS, "variants")
    keys = [k for k, _ in vary]
    if len(set(keys)) != len(keys):
        raise ValueError(f"--vary keys repeat: {keys}")
    grids = [list(v) for _, v in vary]
    out = []
    for combo in itertools.product(*grids) if grids else [()]:
        for s in range(first_seed, first_seed + seeds):
            ov = dict(zip(keys, combo))
            if seeds > 1 or seed_key in ov:
                ov.setdefault(seed_key, s)
            parts = [f"{k.split('.')[-1]}={_safe(v)}" for k, v in zip(keys, combo)]
            if seeds > 1:
                parts.append(f"seed={s}")
            out.append(Variant(label="_".join(parts) or "base", overrides=ov))
    return out


def _safe(value: Any) -> str:
    """A value as it appears in a label: path separators become ``_`` (a path-valued key
    such as ``theory.rheology`` must not nest or escape the variant's directory).
    """
    return _UNSAFE.sub("_", str(value))


def check_variants(scene: str, variants: Sequence[Variant]) -> None:
    """Load ``scene`` with each variant's overrides; the first invalid one raises.

    A sweep calls this before any variant runs, so an unknown scene, an override out of
    range or a sweep whose DEM work adds up past
    :data:`~shearband.workload.MAX_PARTICLE_STEPS` is one error, not a sweep of failed
    variants.

    Parameters
    ----------
    scene : str
        Name of a packaged scene or path of a scene file.
    variants : sequence of Variant
        The variants of the sweep, each with its scene-key overrides.

    Raises
    ------
    SceneError
        Naming the scene or the key (a ``ValueError``), or FileNotFoundError for a missing
        scene file.
    """
    from ..scenes.loader import load_scene

    base = load_scene(scene)
    total = 0.0
    for v in variants:
        total += base.with_overrides(v.overrides).workload()["particle_steps"]
    check_work(
        f"the sweep of {len(variants)} variants of scene {scene!r}",
        total,
        MAX_PARTICLE_STEPS,
        "particle-steps",
        PARTICLE_STEPS_PER_CPU_SECOND,
    )

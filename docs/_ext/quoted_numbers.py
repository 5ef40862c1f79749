"""Numbers quoted in README.md and the docs pages of :data:`PAGES`, filled from the results files.

A quoted number carries its source in an HTML comment right after it (invisible on GitHub and
in the built pages)::

    no layering mode grows below 0.3225<!-- num theory_onsets_e0905.json:infinite_box.paper .4f -->

* ``FILE`` is a JSON file of ``docs/data/`` or ``quick``, the quick scene's report as stored in
  ``tests/regression/quick_report_reference.json`` (its keys are the report's paths joined by
  ``/``);
* ``PATH`` is a dotted key path into it (integers index lists), or ``derived.NAME``: a
  quantity computed here, in code, from the file's records (:data:`DERIVED`: ranges and ratios
  the prose quotes, so that prose and table come from the same numbers);
* ``FMT`` is a format specification of a float (``.4f``, ``.2g``, ``+.0f``); the words
  ``abs`` and ``neg`` after it take the absolute value or the negative first.

The number may be followed by up to two characters (``$``, ``%``, ``)``, ``*``, space) before
the comment, so that ``$\\sigma_c = -0.150$<!-- num ... -->`` works inside math.  Nothing read
from a file is evaluated: paths are looked up, formats validated against a pattern.

``python docs/_ext/quoted_numbers.py`` fills the pages of :data:`PAGES` in place (and
``--check`` only reports stale numbers); the Sphinx build does the same on ``builder-inited``
(this module is a Sphinx extension), and ``tests/test_docs_numbers.py`` checks that every
quoted number equals its source.
"""

from __future__ import annotations

import json
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "docs" / "data"
QUICK = ROOT / "tests" / "regression" / "quick_report_reference.json"
#: The files whose quoted numbers are filled and checked.
PAGES = (
    ROOT / "README.md",
    ROOT / "docs" / "findings.md",
    ROOT / "docs" / "spectrum.md",
    ROOT / "docs" / "nonlinear.md",
    ROOT / "docs" / "dem.md",
)

#: A number; a sign right after a digit or a comment (``2<!-- ... -->-7``: a range) is a dash.
NUMBER = r"(?:(?<![\d>])[-+\u2212])?\d+(?:\.\d+)?(?:e[-+]?\d+)?"
ANNOTATION = re.compile(rf"(?P<num>{NUMBER})(?P<gap>[$%)* ]{{0,2}})<!-- num (?P<spec>[^>]*?) -->")
FORMAT = re.compile(r"^[+-]?\.?\d*[fgeF%]$")


def _range(values: list[float]) -> dict[str, float]:
    return {"min": min(values), "max": max(values)}


def _rel_pct(dem: float, theory: float) -> float:
    """``(DEM - theory)/|theory|`` in per cent (for a decay rate: > 0 decays slower)."""
    return 100.0 * (dem - theory) / abs(theory)


def _spectrum(doc: dict[str, Any]) -> dict[str, Any]:
    recs = doc["records"]
    ac = [r for r in recs if r["branch"] == "acoustic"]
    out: dict[str, Any] = {}
    im_rel = [abs(_rel_pct(r["rate_im"], r["theory_enskog_im"])) for r in ac if not r["flags"]]
    out["acoustic_im_rel_enskog_unflagged"] = _range(im_rel)
    flagged = [abs(_rel_pct(r["rate_im"], r["theory_enskog_im"])) for r in ac if r["flags"]]
    if flagged:
        out["acoustic_im_rel_enskog_flagged"] = _range(flagged)
    out["acoustic_im_ratio_paper"] = _range([r["theory_paper_im"] / r["rate_im"] for r in ac])
    for r in recs:
        if r["branch"] == "slow":
            key = f"slow_n{r['mode']}_{r['method']}"
            out[f"{key}_rel_enskog"] = _rel_pct(r["rate_re"], r["theory_enskog_re"])
            out[f"{key}_ratio_enskog"] = r["rate_re"] / r["theory_enskog_re"]
            out[f"{key}_stderr_pct"] = 100.0 * r["rate_re_err"] / abs(r["rate_re"])
    th = doc.get("theory_base_temperature", {})
    for opt, t in th.items():
        out[f"base_temperature_rel_{opt}"] = _rel_pct(doc["base_temperature"], t)
    return out


def _nu_scan(doc: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for p in doc["points"]:
        key = f"e{round(1000 * p['restitution']):04d}_nu{round(100 * p['area_fraction']):03d}"
        if key in out:  # a repeated point (a second run): keep the first
            continue
        out[key] = {
            "ratio_enskog": p["rate_re"] / p["theory_enskog_re"],
            "ratio_paper": p["rate_re"] / p["theory_paper_re"],
        }
    return out


def _rheology(doc: dict[str, Any]) -> dict[str, Any]:
    pts = doc["points"]
    out: dict[str, Any] = {}
    for q in ("temperature", "pressure", "viscosity", "cooling"):
        for opt in ("enskog", "paper"):
            vals = [p[f"{q}_rel_{opt}"] for p in pts]
            above = [abs(p[f"{q}_rel_{opt}"]) for p in pts if p["area_fraction"] > 0.051]
            out[f"{q}_rel_{opt}"] = {**_range(vals), "absmax_above_005": max(above)}
    return out


def _kelvin(doc: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for who in ("dem", "theory_enskog", "theory_paper"):
        out[f"peaks_{who}"] = _range([p[who] for p in doc["peaks"]])
    labels = doc["labels"]
    for col in ("theory_enskog", "theory_paper"):
        out[f"{col}_errors"] = _range([lab[col]["deviation_in_errors_re"] for lab in labels])
        out[f"{col}_rms"] = _range([lab[col]["rms_re"] for lab in labels])
    tdgl = [k for k in labels[0] if k.startswith("tdgl_")]
    out["tdgl_errors"] = _range([lab[c]["deviation_in_errors_re"] for lab in labels for c in tdgl])
    quad = [c for c in tdgl if "quadratic" in c]
    out["tdgl_quadratic_errors"] = _range(
        [lab[c]["deviation_in_errors_re"] for lab in labels for c in quad]
    )
    return out


#: Derived quantities per ``kind`` of a results file (its ``"kind"`` key).
DERIVED: dict[str, Callable[[dict[str, Any]], dict[str, Any]]] = {
    "spectrum": _spectrum,
    "nu_scan": _nu_scan,
    "rheology": _rheology,
    "kelvin": _kelvin,
}

_cache: dict[str, Any] = {}


def load(source: str) -> Any:
    """The results document ``source`` (a file of docs/data, or ``quick``), with ``derived``."""
    if source not in _cache:
        if source == "quick":
            path = QUICK
        else:
            path = DATA / source
            if path.parent != DATA or path.suffix != ".json":
                raise ValueError(f"source {source!r} must be a JSON file of docs/data or 'quick'")
        if not path.exists():
            raise ValueError(f"source {source!r}: {path} does not exist")
        doc = json.loads(path.read_text())
        if isinstance(doc, dict) and doc.get("kind") in DERIVED:
            doc = {**doc, "derived": DERIVED[doc["kind"]](doc)}
        _cache[source] = doc
    return _cache[source]


def lookup(source: str, path: str) -> float:
    """The number at ``path`` of ``source`` (a float; ValueError naming what is missing)."""
    doc = load(source)
    if source == "quick":
        if path not in doc:
            raise ValueError(f"{source}: no key {path!r}")
        value = doc[path]
    else:
        value = doc
        for part in path.split("."):
            if isinstance(value, list) and re.fullmatch(r"\d+", part):
                if int(part) >= len(value):
                    raise ValueError(f"{source}:{path}: index {part} out of range")
                value = value[int(part)]
            elif isinstance(value, dict) and part in value:
                value = value[part]
            else:
                raise ValueError(f"{source}:{path}: no key {part!r}")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{source}:{path} is {value!r}, not a finite number")
    return float(value)


def render(spec: str) -> str:
    """The text of the number ``spec`` (``FILE:PATH FMT [abs] [neg]``) names."""
    words = spec.split()
    if len(words) < 2 or ":" not in words[0]:
        raise ValueError(f"quoted-number spec {spec!r} must be 'FILE:PATH FMT [abs] [neg]'")
    source, path = words[0].split(":", 1)
    fmt, mods = words[1], words[2:]
    if not FORMAT.match(fmt):
        raise ValueError(f"quoted-number spec {spec!r}: format {fmt!r} is not like .3g, +.1f")
    bad = [m for m in mods if m not in ("abs", "neg")]
    if bad:
        raise ValueError(f"quoted-number spec {spec!r}: unknown words {bad} (abs, neg)")
    x = lookup(source, path)
    for m in mods:
        x = abs(x) if m == "abs" else -x
    text = format(x, fmt)
    return "0" if re.fullmatch(r"-0(\.0*)?", text) and fmt.endswith("f") else text


def annotations(text: str) -> list[tuple[str, str, str]]:
    """``(written number, spec, rendered number)`` of every annotation of ``text``."""
    return [(m["num"], m["spec"], render(m["spec"])) for m in ANNOTATION.finditer(text)]


def fill(text: str) -> str:
    """``text`` with every annotated number replaced by its source's value."""
    return ANNOTATION.sub(lambda m: render(m["spec"]) + m.group(0)[len(m["num"]) :], text)


def fill_pages(check: bool = False) -> list[str]:
    """Fill (or with ``check`` only compare) :data:`PAGES`; the pages whose numbers changed."""
    changed = []
    for page in PAGES:
        old = page.read_text()
        new = fill(old)
        if new != old:
            changed.append(str(page.relative_to(ROOT)))
            if not check:
                page.write_text(new)
    return changed


def theory_document() -> dict[str, Any]:
    """The theory's numbers of ``docs/data/theory_e0905.json``, recomputed (a few seconds)."""
    from shearband.compare.spectrum import finite_box_onset
    from shearband.compare.stability_map import longwave_onset
    from shearband.params import ContactLaw
    from shearband.theory import compute_coefficients

    e = ContactLaw().restitution
    options = ("paper", "enskog")
    setups = {}
    for key, nu, L in (("nu018_L189", 0.18, 189.0), ("nu0268_L155", 0.268, 155.0)):
        setups[key] = {"area_fraction": nu, "box_length": L}
        for d in options:
            r = compute_coefficients(nu, e, 2.0 / L, d)
            setups[key][d] = {"sigma_c": float(r.sigma_c), "beta_bar": float(r.beta_bar)}
    return {
        "restitution": e,
        "infinite_box": {d: longwave_onset(e, d) for d in options},
        "finite_box": {
            f"L{L:g}": {d: finite_box_onset(e, L, d) for d in options} for L in (189.0, 155.0, 60.0)
        },
        "paper_setups": setups,
    }


def _builder_inited(app: Any) -> None:
    from sphinx.util import logging

    changed = fill_pages()
    if changed:
        logging.getLogger(__name__).info("quoted numbers filled from docs/data in %s", changed)


def setup(app: Any) -> dict[str, Any]:
    """Sphinx extension: fill the quoted numbers before the pages are read."""
    app.connect("builder-inited", _builder_inited)
    return {"parallel_read_safe": True, "parallel_write_safe": True}


if __name__ == "__main__":
    if "--theory" in sys.argv[1:]:
        path = DATA / "theory_e0905.json"
        doc = {**json.loads(path.read_text()), **theory_document()}
        path.write_text(json.dumps(doc, indent=1) + "\n")
        print(f"wrote {path}")
        sys.exit(0)
    stale = fill_pages(check="--check" in sys.argv[1:])
    print(("stale: " if "--check" in sys.argv[1:] else "filled: ") + (", ".join(stale) or "none"))
    sys.exit(1 if stale and "--check" in sys.argv[1:] else 0)

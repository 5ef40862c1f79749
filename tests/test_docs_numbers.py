"""Every number README.md and the docs pages quote from a results file equals its source.

The quoted numbers carry their source (``<!-- num FILE:PATH FMT -->``, docs/_ext/
quoted_numbers.py); the sources are the committed results files (docs/data/*.json and the
quick scene's stored report).  The slow test recomputes the theory's file from the theory.
"""

import importlib.util
import json
import math
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location(
    "quoted_numbers", ROOT / "docs" / "_ext" / "quoted_numbers.py"
)
qn = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(qn)

PAGES = {p.name: p.read_text() for p in qn.PAGES}


@pytest.mark.parametrize("page", sorted(PAGES))
def test_every_quoted_number_of_the_page_equals_its_source(page):
    found = qn.annotations(PAGES[page])
    assert len(found) >= 10, f"{page}: only {len(found)} numbers tied to a source"
    wrong = [f"{w} (source: {r}, {spec})" for w, spec, r in found if w != r]
    assert not wrong, f"{page}: " + "; ".join(wrong)


@pytest.mark.parametrize("page", sorted(PAGES))
def test_every_source_comment_of_the_page_follows_a_number(page):
    comments = re.findall(r"<!-- num [^>]*-->", PAGES[page])
    assert len(comments) == len(qn.annotations(PAGES[page]))


def test_the_fill_changes_only_the_numbers():
    text = "rate $9.99$<!-- num quick:answer/rate .2f --> per tau"
    assert qn.fill(text) == "rate $-0.28$<!-- num quick:answer/rate .2f --> per tau"
    ranged = qn.fill("9<!-- num quick:answer/verdicts/enskog/z .0f -->-9<!-- num "
                     "quick:answer/verdicts/paper/z .0f --> errors")  # fmt: skip
    assert ranged.startswith("3<!--")
    assert "-->-6<!--" in ranged


@pytest.mark.parametrize(
    "spec",
    [
        "nofile.json:x .2f",
        "../pyproject.toml:x .2f",
        "theory_e0905.json:no.such.key .2f",
        "theory_e0905.json:finite_box.L60.paper .2f",  # null: stable in that box
        "theory_e0905.json:infinite_box.paper __import__",
        "theory_e0905.json:infinite_box.paper .2f sqrt",
    ],
)
def test_a_bad_source_is_refused_by_name(spec):
    with pytest.raises(ValueError, match=r"source|key|not a finite|format|unknown"):
        qn.render(spec)


def _table_records(page: str, heading: str) -> list[list[str]]:
    lines = (ROOT / "docs" / page).read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(heading))
    rows = []
    for line in lines[start:]:
        if line.startswith("|"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
        elif rows:
            break
    return rows[2:]


@pytest.mark.parametrize(
    ("name", "heading"), [("nu018", "### nu_0 = 0.1800"), ("nu030", "### nu_0 = 0.3000")]
)
def test_the_spectrum_files_hold_the_rates_of_the_spectrum_page_tables(name, heading):
    doc = json.loads((qn.DATA / f"spectrum_e0905_{name}_L60.json").read_text())
    rows = _table_records("spectrum.md", heading)
    assert len(rows) == len(doc["records"])
    for row, rec in zip(rows, doc["records"], strict=True):
        assert int(row[0]) == rec["mode"]
        assert row[2] == rec["branch"]
        assert row[3].startswith(rec["method"])
        assert float(row[4].split("±")[0]) == rec["rate_re"]
        assert float(row[6].split(",")[0]) == rec["theory_paper_re"]
        assert float(row[7].split(",")[0]) == rec["theory_enskog_re"]


def test_the_rheology_file_holds_the_stress_page_table():
    doc = json.loads((qn.DATA / "rheology_e0905.json").read_text())
    rows = _table_records("stress.md", "| nu | L | T DEM")
    assert [float(r[0]) for r in rows] == [p["area_fraction"] for p in doc["points"]]
    for r, p in zip(rows, doc["points"], strict=True):
        assert float(r[4].rstrip("%")) == p["temperature_rel_enskog"]
        assert float(r[10].rstrip("%")) == p["viscosity_rel_enskog"]


def test_the_derived_spectrum_numbers_are_the_records_own():
    doc = qn.load("spectrum_e0905_nu018_L60.json")
    (rec,) = [r for r in doc["records"] if r["branch"] == "slow" and r["method"] == "seeded"]
    d = doc["derived"]
    assert math.isclose(d["slow_n1_seeded_ratio_enskog"], rec["rate_re"] / rec["theory_enskog_re"])
    acoustic = [r for r in doc["records"] if r["branch"] == "acoustic"]
    ratios = [r["theory_paper_im"] / r["rate_im"] for r in acoustic]
    assert d["acoustic_im_ratio_paper"] == {"min": min(ratios), "max": max(ratios)}


@pytest.mark.slow
def test_the_theory_file_is_what_the_theory_computes():
    stored = json.loads((qn.DATA / "theory_e0905.json").read_text())
    fresh = qn.theory_document()

    def leaves(x, prefix=""):
        if isinstance(x, dict):
            for k, v in x.items():
                yield from leaves(v, f"{prefix}{k}.")
        else:
            yield prefix.rstrip("."), x

    got = dict(leaves({k: stored[k] for k in fresh}))
    for key, value in leaves(fresh):
        if value is None:
            assert got[key] is None, key
        else:
            assert math.isclose(got[key], value, rel_tol=1e-6), key


def test_the_quoted_kelvin_peaks_are_the_maxima_of_the_committed_curves():
    peaks = json.loads((qn.DATA / "kelvin_modes_nu030.json").read_text())["peaks"]
    curves = json.loads((qn.DATA / "kelvin_curves_nu030.json").read_text())
    by_label = {(lab["m"], lab["n"]): lab for lab in curves["labels"]}
    for p in peaks:
        lab = by_label[(p["m"], p["n"])]
        k = max(range(len(lab["dem"])), key=lab["dem"].__getitem__)
        half = 0.005 + 1e-4  # half the quoted digit, and the curves' 4-digit rounding
        assert abs(lab["dem"][k] - p["dem"]) <= half
        assert abs(curves["strain"][k] - p["strain"]) < 0.1
        assert abs(max(lab["models"]["theory enskog"]) - p["theory_enskog"]) <= half
        assert abs(max(lab["models"]["theory paper"]) - p["theory_paper"]) <= half

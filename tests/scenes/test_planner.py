"""Planner and stage cache with stand-in stage functions (test scaffolding)."""

import json
import math
from dataclasses import dataclass
from pathlib import Path

import pytest

from shearband.scenes import Stage, open_run_dir, plan, run_plan, stage_hashes

CALLS: list[str] = []


def make(name, deps=(), **config):
    def func(cfg, inputs, wd):
        CALLS.append(name)
        total = cfg.get("value", 0) + sum(r.value["total"] for r in inputs.values())
        (wd / "out.txt").write_text(str(total))
        return {"total": total, "file": "out.txt"}

    return Stage(name, func, tuple(deps), config)


def graph(plot_dpi=100, dem_n=10):
    stages = [
        make("dem", value=dem_n),
        make("coarse", ["dem"], value=1),
        make("profiles", ["coarse"], value=2),
        make("theory", value=3),
        make("tdgl", ["theory"], value=4),
        make("reconstruction", ["tdgl"], value=5),
        make("compare", ["profiles", "reconstruction"], value=6),
        make("plots", ["compare"], value=7, dpi=plot_dpi),
        make("report", ["compare", "plots"], value=8),
    ]
    return {s.name: s for s in stages}


def test_plan_keeps_only_needed_stages_in_dependency_order():
    g = graph()
    assert plan(g, ["tdgl"]) == ["theory", "tdgl"]
    order = plan(g, ["report"])
    assert set(order) == set(g)
    for name, st in g.items():
        for d in st.deps:
            assert order.index(d) < order.index(name)


def test_plan_rejects_unknown_stage_and_cycles():
    g = graph()
    with pytest.raises(ValueError, match="unknown stage"):
        plan(g, ["nope"])
    g["dem"] = Stage("dem", g["dem"].func, ("report",), {})
    with pytest.raises(ValueError, match="cycle"):
        plan(g, ["report"])


def test_rerun_of_unchanged_graph_does_no_work(tmp_path):
    CALLS.clear()
    g = graph()
    r1 = run_plan(g, plan(g, ["report"]), tmp_path)
    assert len(CALLS) == len(g)
    CALLS.clear()
    r2 = run_plan(g, plan(g, ["report"]), tmp_path)
    assert CALLS == []
    assert all(r.cached for r in r2.values())
    assert r2["report"].value == r1["report"].value
    report = r2["report"]
    assert (report.workdir / report.value["file"]).read_text() == str(r1["report"].value["total"])


def test_changing_a_plot_option_reruns_only_plotting(tmp_path):
    CALLS.clear()
    run_plan(graph(), plan(graph(), ["report"]), tmp_path)
    CALLS.clear()
    g = graph(plot_dpi=50)
    run_plan(g, plan(g, ["report"]), tmp_path)
    assert CALLS == ["plots", "report"]


def test_changing_dem_reruns_its_descendants_only(tmp_path):
    CALLS.clear()
    run_plan(graph(), plan(graph(), ["report"]), tmp_path)
    CALLS.clear()
    g = graph(dem_n=11)
    run_plan(g, plan(g, ["report"]), tmp_path)
    assert set(CALLS) == {"dem", "coarse", "profiles", "compare", "plots", "report"}


def test_hash_depends_on_version():
    g = graph()
    assert stage_hashes(g, "1")["dem"] != stage_hashes(g, "2")["dem"]
    assert stage_hashes(g, "1")["report"] != stage_hashes(g, "2")["report"]


def test_interrupted_stage_is_called_again_in_its_directory(tmp_path):
    seen = []

    def flaky(cfg, inputs, wd):
        ck = wd / "checkpoint"
        seen.append(ck.exists())
        if not ck.exists():
            ck.write_text("half")
            raise KeyboardInterrupt
        return {"resumed_from": ck.read_text()}

    g = {"dem": Stage("dem", flaky)}
    with pytest.raises(KeyboardInterrupt):
        run_plan(g, ["dem"], tmp_path)
    res = run_plan(g, ["dem"], tmp_path)
    assert seen == [False, True]
    assert res["dem"].value == {"resumed_from": "half"}


def test_run_dir_of_another_scene_is_refused(tmp_path):
    open_run_dir(tmp_path / "run", "quick", {"dem": {"n": 1}})
    with pytest.raises(ValueError, match="holds a run of scene 'quick'"):
        open_run_dir(tmp_path / "run", "banding", {"dem": {"n": 1}})
    notes = open_run_dir(tmp_path / "run", "banding", {"dem": {"n": 1}}, force=True)
    assert isinstance(notes, list)


def test_run_dir_notes_version_and_scene_changes(tmp_path):
    open_run_dir(tmp_path, "quick", {"dem": {"n": 1}}, version="0.0")
    notes = open_run_dir(tmp_path, "quick", {"dem": {"n": 2}}, version="0.1")
    text = " ".join(notes)
    assert "0.0" in text
    assert "dem.n" in text
    assert json.loads((tmp_path / "run.json").read_text())["version"] == "0.1"


def test_non_run_directory_is_refused(tmp_path):
    (tmp_path / "x.txt").write_text("mine")
    with pytest.raises(ValueError, match="not a shearband run directory"):
        open_run_dir(tmp_path, "quick", {})


@dataclass(frozen=True)
class Half:
    """A typed stage output (test scaffolding): a number and a file it wrote."""

    x: float
    file: Path

    def to_record(self):
        return {"x": self.x, "file": self.file.name}

    @classmethod
    def from_record(cls, record, workdir):
        return cls(float("nan") if record["x"] is None else record["x"], workdir / record["file"])


def test_typed_output_is_rebuilt_from_its_record_fresh_or_cached(tmp_path):
    def halve(cfg, inputs, wd):
        (wd / "h.txt").write_text("x")
        return Half(cfg["v"] / 2, wd / "h.txt")

    def nan(cfg, inputs, wd):
        return Half(float("nan"), inputs["half"].value.file)

    g = {
        "half": Stage("half", halve, (), {"v": 3}, Half),
        "nan": Stage("nan", nan, ("half",), {}, Half),
    }
    fresh = run_plan(g, ["half", "nan"], tmp_path)
    cached = run_plan(g, ["half", "nan"], tmp_path)
    assert fresh["half"].value == cached["half"].value == Half(1.5, fresh["half"].workdir / "h.txt")
    # NaN is null in stage.json (the JSON policy) and NaN again in the value, both times
    for res in (fresh, cached):
        assert math.isnan(res["nan"].value.x)
    assert json.loads((fresh["nan"].workdir / "stage.json").read_text())["result"]["x"] is None


def test_a_stage_returning_the_wrong_type_is_a_bug(tmp_path):
    g = {"a": Stage("a", lambda cfg, inputs, wd: {"x": 1}, (), {}, Half)}
    with pytest.raises(TypeError, match="expected Half"):
        run_plan(g, ["a"], tmp_path)


STAGE_MODULE = """
from .lib import helper


def body(cfg, inputs, wd):
    return {"v": helper() + 1}


def other(cfg, inputs, wd):
    return {"v": 0}
"""


def _fake_package(root):
    """``fakepkg.stage`` (stage functions) using ``fakepkg.lib`` (a library function)."""
    (root / "fakepkg").mkdir()
    (root / "fakepkg" / "__init__.py").write_text("")
    (root / "fakepkg" / "lib.py").write_text("def helper():\n    return 1\n")
    (root / "fakepkg" / "stage.py").write_text(STAGE_MODULE)


def test_a_code_change_changes_the_stage_hash(tmp_path, monkeypatch):
    """Editing a stage's module, or a module it uses, can never reuse the old result."""
    import importlib

    _fake_package(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    mod = importlib.import_module("fakepkg.stage")
    g = {"s": Stage("s", mod.body)}
    first = stage_hashes(g)["s"]
    assert stage_hashes(g)["s"] == first
    # a docstring or a comment is no code change
    src = tmp_path / "fakepkg" / "stage.py"
    src.write_text('"""Docs."""\n# a comment\n' + STAGE_MODULE)
    assert stage_hashes(g)["s"] == first
    # a changed statement in the stage's module
    src.write_text(STAGE_MODULE.replace("helper() + 1", "helper() + 2"))
    second = stage_hashes(g)["s"]
    assert second != first
    # a changed statement in a module the stage function uses
    (tmp_path / "fakepkg" / "lib.py").write_text("def helper():\n    return 2\n")
    assert stage_hashes(g)["s"] != second
    # ... and the cache reruns the stage
    run_dir = tmp_path / "run"
    run_plan(g, ["s"], run_dir)
    (tmp_path / "fakepkg" / "lib.py").write_text("def helper():\n    return 3\n")
    assert not run_plan(g, ["s"], run_dir)["s"].cached


def test_the_code_identity_follows_what_the_function_uses(tmp_path, monkeypatch):
    import importlib

    from shearband.scenes.fingerprint import code_modules

    _fake_package(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    mod = importlib.import_module("fakepkg.stage")
    assert set(code_modules(mod.body)) == {"fakepkg.stage", "fakepkg.lib"}
    assert set(code_modules(mod.other)) == {"fakepkg.stage"}

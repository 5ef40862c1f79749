"""The scene -> stage path is typed: frozen section dataclasses that match the schema, a
frozen configuration dataclass and an output class on every stage, chosen by the scene's
content and not its name."""

import dataclasses
import typing
from pathlib import Path

import pytest

from shearband.scenes import SCHEMA, load_scene, packaged_scenes, planner
from shearband.scenes.graph import build_stages
from shearband.scenes.planner import config_record
from shearband.scenes.results import StageOutput
from shearband.scenes.sections import section_class

TINY = Path(__file__).with_name("tiny.toml")


def _no_any(hint, where):
    assert hint is not typing.Any, where
    for arg in typing.get_args(hint):
        _no_any(arg, where)
    if dataclasses.is_dataclass(hint):
        for name, sub in typing.get_type_hints(hint).items():
            _no_any(sub, f"{where}.{name}")


def test_every_schema_section_has_a_frozen_dataclass_with_its_keys():
    for sec in SCHEMA:
        cls = section_class(sec.name)
        assert cls.__dataclass_params__.frozen, sec.name
        subs = tuple(s.name.rsplit(".", 1)[1] for s in SCHEMA if s.name.startswith(sec.name + "."))
        assert tuple(f.name for f in dataclasses.fields(cls)) == sec.names + subs, sec.name
        _no_any(cls, sec.name)


@pytest.mark.parametrize("name", [*packaged_scenes(), str(TINY)])
def test_a_loaded_scene_is_a_frozen_tree_that_gives_back_its_values(name):
    scene = load_scene(name)
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.dem.n = 3  # type: ignore[misc]
    data = scene.to_dict()
    assert list(data) == [s.name for s in SCHEMA]
    assert data["tdgl.explicit"] == config_record(scene.tdgl.explicit)
    assert isinstance(data["compare"]["taus"], list)


def test_every_stage_of_a_comparison_scene_has_a_typed_config_and_output():
    for name in [*packaged_scenes(), str(TINY)]:
        scene = load_scene(name)
        if scene.scene.workflow != "compare":
            continue
        for st in build_stages(scene, progress=False).values():
            hints = typing.get_type_hints(st.func.func)
            cfg_type, out_type = hints["cfg"], hints["return"]
            assert dataclasses.is_dataclass(cfg_type)
            assert cfg_type.__dataclass_params__.frozen
            assert isinstance(st.config, cfg_type), st.name
            _no_any(cfg_type, st.name)
            assert issubclass(out_type, StageOutput) and st.output is out_type, st.name  # noqa: PT018
            assert dataclasses.is_dataclass(out_type), st.name


def test_the_stage_set_follows_the_scene_workflow_not_its_name():
    spectrum = load_scene("spectrum")
    renamed = spectrum.with_overrides({"scene.name": "my-spectrum"})
    assert sorted(build_stages(renamed, progress=False)) == ["plots", "report", "spectrum"]
    quick = load_scene("quick", {"scene.name": "spectrum"})
    assert "tdgl_theory" in build_stages(quick, progress=False)
    assert "spectrum" in build_stages(load_scene("quick", {"scene.workflow": "spectrum"}))


def test_only_the_results_module_defines_a_class_called_stage_output():
    assert not hasattr(planner, "StageOutput")
    assert planner.RecordedOutput is not StageOutput


def test_a_stage_reads_its_inputs_as_their_output_classes(tmp_path):
    from shearband.scenes import StageResult
    from shearband.scenes.results import input_value, optional_input
    from shearband.scenes.stages.dem import DemOutput, HistoryOutput

    dem = DemOutput(tmp_path / "t.h5", [0.0], {"temperature": 1.0})
    inputs = {"dem": StageResult("dem", dem, tmp_path, "0" * 64, 0.0, False)}
    assert input_value(inputs, "dem", DemOutput) is dem
    assert optional_input(inputs, "history", HistoryOutput) is None
    with pytest.raises(TypeError, match="'dem' is a DemOutput, expected HistoryOutput"):
        input_value(inputs, "dem", HistoryOutput)

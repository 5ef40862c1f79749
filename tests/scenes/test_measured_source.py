"""The scene's ``tdgl.measured``: TDGL coefficients measured in the DEM beside the theory's."""

import json
import math

import pytest

from shearband.compare.measured_coefficients import measured_coefficients
from shearband.scenes import SceneError, load_scene
from shearband.scenes.graph import build_stages
from shearband.scenes.stages.theory import MeasuredConfig, measured_stage
from shearband.tdgl import TDGLCoefficients

E = 0.9053844735147347


def measured_file(path, nu, box):
    """A measured set (from synthetic slow rates) for ``nu`` and a box of side ``box``."""
    rates = {1: -6.4e-4, 2: -3.4e-3}
    doc = {
        "records": [
            {"mode": n, "k": 2 * math.pi * n / box, "branch": "slow", "method": "seeded",
             "rate_re": r, "rate_re_err": 0.05 * abs(r), "area_fraction": nu,
             "box_length": box, "restitution": E}
            for n, r in rates.items()
        ]
    }  # fmt: skip
    measured_coefficients(doc).write(path)
    return path


def tiny_with(tiny_scene_file, line):
    text = tiny_scene_file.read_text().replace("[tdgl]\n", f"[tdgl]\n{line}\n")
    tiny_scene_file.write_text(text)
    return tiny_scene_file


def tiny_box(tiny_scene_file):
    s = load_scene(tiny_scene_file)
    return s.box().area_fraction, s.box().box_length


def test_a_measured_file_adds_the_measured_tdgl_and_its_stage(tiny_scene_file):
    nu, box = tiny_box(tiny_scene_file)
    measured_file(tiny_scene_file.parent / "m.json", nu, box)
    scene = load_scene(tiny_with(tiny_scene_file, 'measured = "m.json"'))
    assert scene.tdgl.sources[-1] == "measured"
    stages = build_stages(scene)
    assert {"measured", "tdgl_measured", "reconstruction_measured"} <= set(stages)


def test_a_scene_without_it_is_unchanged(tiny_scene_file):
    scene = load_scene(tiny_scene_file)
    assert scene.tdgl.measured is None
    assert "measured" not in scene.tdgl.sources
    assert "measured" not in build_stages(scene)


def test_the_measured_stage_gives_the_files_record_with_its_entries(tiny_scene_file, tmp_path):
    nu, box = tiny_box(tiny_scene_file)
    path = measured_file(tmp_path / "m.json", nu, box)
    out = measured_stage(MeasuredConfig(str(path), "x"), {}, tmp_path)
    c = TDGLCoefficients.from_dict(out.record)
    assert c.source == "measured"
    assert c.sigma_c == pytest.approx(-6.4e-4 / (2 / box) ** 2)
    assert set(out.record["entries"]["sigma_c"]) == {"value", "err", "source"}
    assert json.loads((tmp_path / "coefficients.json").read_text())["source"] == "measured"


@pytest.mark.parametrize(
    ("line", "make", "match"),
    [
        ('measured = "none.json"', None, "does not exist"),
        ('measured = "m.json"', (0.25, None), "is for nu_0 = 0.25"),
        ('measured = "m.json"', (None, 90.0), "give --for-box-length"),
        ('sources = ["theory", "measured"]', None, "needs tdgl.measured"),
    ],
)
def test_a_bad_measured_file_is_refused_naming_the_key(tiny_scene_file, line, make, match):
    nu, box = tiny_box(tiny_scene_file)
    if make is not None:
        measured_file(tiny_scene_file.parent / "m.json", make[0] or nu, make[1] or box)
    with pytest.raises(SceneError, match=match) as info:
        load_scene(tiny_with(tiny_scene_file, line))
    assert "tdgl." in str(info.value)

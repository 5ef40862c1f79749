"""The scene reports' theory with the paper, Enskog and measured closures (``theory.rheology``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from shearband.compare.report import render_markdown
from shearband.io import write_json
from shearband.scenes import SceneError, load_scene
from shearband.scenes.graph import build_stages
from shearband.scenes.results import StageContext
from shearband.scenes.stages.closures import closures_stage
from shearband.theory import Closures

TINY = Path(__file__).with_name("tiny.toml")
#: The tiny scene's restitution (k_n = 500, eta_n = 1 in U units: about 0.905).
E = load_scene(TINY).contact_law().restitution


def enskog_rheology(path: Path, restitution: float = E, nus=(0.1, 0.2, 0.3, 0.4)) -> Path:
    """A synthetic rheology document whose measured functions are Table I with the Enskog
    dissipation (so the measured column must equal the Enskog one)."""
    t = Closures(restitution, "enskog")
    pts = [
        {"area_fraction": nu, "reduced": {
            "p": [float(t.pressure(nu)), 1e-3], "eta": [float(t.shear_viscosity(nu)), 1e-3],
            "chi_coefficient": [t.chi_theta_coefficient, 1e-3]}}
        for nu in nus
    ]  # fmt: skip
    doc = {"kind": "shearband rheology", "parameters": {"restitution": restitution}, "points": pts}
    return write_json(path, doc)


def tiny_with(tmp_path: Path, rheology: str) -> Path:
    scene = tmp_path / "tiny.toml"
    scene.write_text(
        TINY.read_text().replace("[tdgl]", f'[theory]\nrheology = "{rheology}"\n[tdgl]')
    )
    return scene


def test_the_measured_column_equals_enskog_for_enskog_data_and_reaches_the_report(tmp_path):
    enskog_rheology(tmp_path / "rheo.json")
    scene = load_scene(tiny_with(tmp_path, "rheo.json"))  # relative to the scene file
    assert scene.rheology_path() == (tmp_path / "rheo.json").resolve()
    st = build_stages(scene, progress=False)
    assert "closures" in st["report"].deps
    assert st["closures"].deps == ()
    out = closures_stage(st["closures"].config, {}, tmp_path, ctx=StageContext(progress=False))
    tab = out.table
    for k in ("theta0", "sigma_c", "q_c", "D", "beta_bar", "gamma_bar"):
        assert tab["measured"][k] == pytest.approx(tab["enskog"][k], rel=1e-6), k
    assert tab["paper"]["theta0"] == pytest.approx(2 * tab["enskog"]["theta0"], rel=1e-9)
    md = render_markdown({"scene": "t", "coefficients": {"theory": None}, "theory_closures": tab})
    head = next(i for i, s in enumerate(md.splitlines()) if s.startswith("| quantity"))
    lines = md.splitlines()[head : head + 9]
    assert lines[0] == "| quantity | paper | enskog | measured |"
    labels = [s.split("|")[1].strip() for s in lines[2:]]
    assert labels == ["sigma_c (per tau)", "q_c", "D", "beta_bar", "gamma_bar", "regime",
                      "theta_0 ((U/2)^2)"]  # fmt: skip
    assert "nan" not in md.lower()
    assert "heat_conductivity" in md
    assert tab["notes"] == []  # the file's restitution is the scene's


def test_without_a_rheology_file_the_report_says_how_to_get_the_measured_column():
    st = build_stages(load_scene(TINY), progress=False)
    assert "closures" not in st
    assert "closures" not in st["report"].deps
    md = render_markdown({"scene": "t", "coefficients": {"theory": None}, "theory_closures": None})
    (line,) = [s for s in md.splitlines() if s.startswith("Theory with measured closures")]
    assert "theory.rheology" in line
    assert "shearband rheology" in line


@pytest.mark.parametrize(
    ("make", "expect"),
    [
        (lambda p: None, r"theory\.rheology.*does not exist"),
        (lambda p: write_json(p, {"kind": "something else"}), "not a usable rheology document"),
        (lambda p: enskog_rheology(p, restitution=0.8), "measured at restitution 0.8"),
        (lambda p: enskog_rheology(p, nus=(0.05, 0.1, 0.2)), "outside the measured range"),
    ],
    ids=["missing", "not-rheology", "restitution", "nu-range"],
)
def test_an_unusable_rheology_file_is_refused_when_the_scene_loads(tmp_path, make, expect):
    make(tmp_path / "rheo.json")
    with pytest.raises(SceneError, match=expect) as err:
        load_scene(tiny_with(tmp_path, "rheo.json"))
    assert "theory.rheology" in str(err.value)
    assert "\n" not in str(err.value)

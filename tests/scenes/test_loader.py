"""Scene files: packaged scenes load, bad files fail naming key and file."""

import pytest

from shearband.scenes import SCHEMA, SceneError, load_scene, packaged_scenes, scene_reference

GOOD = """
[scene]
name = "t"
[dem]
n = 100
area_fraction = 0.2
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_packaged_scenes_are_the_four_of_the_issue():
    assert packaged_scenes() == ["banding", "quick", "spectrum", "subcritical", "supercritical"]


def test_paper_setups_match_sec_3a():
    sup = load_scene("supercritical")
    sub = load_scene("subcritical")
    assert (sup.dem.n, sup.box().box_length) == (8192, 189.0)
    assert (sub.dem.n, sub.box().box_length) == (8192, 155.0)
    for s in (sup, sub):
        assert s.compare.taus == (0.0, 4.8, 11.2, 20.0)
        assert s.compare.samples == 100
        assert s.contact_law().restitution == pytest.approx(0.905, abs=1e-3)
    assert sup.tdgl.order == 3
    assert sub.tdgl.order == 5


def test_banding_and_quick_are_seeded():
    for name in ("banding", "quick"):
        s = load_scene(name)
        assert s.dem.initial == "seeded"
        assert s.dem.seed_amplitude > 0


def test_defaults_fill_every_schema_key(tmp_path):
    s = load_scene(write(tmp_path, GOOD))
    for sec in SCHEMA:
        assert set(s.to_dict()[sec.name]) == set(sec.names)
    assert s.compare.taus == (0.0, 4.8, 11.2, 20.0)


@pytest.mark.parametrize(
    ("extra", "key"),
    [
        ("[dem]\nn = 100\narea_fraction = 0.2\nnn = 3\n", "dem.nn"),
        ("[dem]\nn = 100.5\narea_fraction = 0.2\n", "dem.n"),
        ("[dem]\nn = 100\narea_fraction = 1.5\n", "dem.area_fraction"),
        ("[dem]\nn = 100\narea_fraction = 'x'\n", "dem.area_fraction"),
        ("[dem]\narea_fraction = 0.2\n", "dem.n"),
        ("[dem]\nn = 100\narea_fraction = 0.2\n[compare]\ntaus = [0, 'a']\n", "compare.taus[1]"),
        ("[dem]\nn = 100\narea_fraction = 0.2\n[tdgl]\norder = 4\n", "tdgl.order"),
        ("[dem]\nn = 100\narea_fraction = 0.2\n[tdgl]\nsources = ['magic']\n", "tdgl.sources[0]"),
        ("[dem]\nn = 100\narea_fraction = 0.2\n[outputs]\nreport = 1\n", "outputs.report"),
        ("[dem]\nn = 100\narea_fraction = 0.2\n[plots]\ndpi = 1\n", "plots"),
        ("[dem]\nn = 100\nbox_length = 30.0\narea_fraction = 0.2\n", "dem"),
        ("[dem]\nn = 100\narea_fraction = 0.2\ndt = 1.0\n", "dem.dt"),
        ("[dem]\nn = 100\narea_fraction = 0.2\ninitial = 'seeded'\n", "dem.seed_amplitude"),
        ("[dem]\nn = 100\narea_fraction = 0.2\n[compare]\ntaus = [2.0, 1.0]\n", "compare.taus"),
        (
            "[dem]\nn = 100\narea_fraction = 0.2\n[tdgl]\nsources = ['explicit']\n",
            "tdgl.explicit.sigma_c",
        ),
        (
            "[dem]\nn = 100\narea_fraction = 0.2\n[tdgl.explicit]\nsigma = 1.0\n",
            "tdgl.explicit.sigma",
        ),
        ("[dem]\nn = 100\narea_fraction = 0.2\n[coarse]\ngrid = 8\n", "coarse.grid"),
        ("[dem]\nn = 1000\narea_fraction = 0.2\n[coarse]\ngrid = 17\n", "coarse.grid"),
    ],
)
def test_bad_scene_error_names_key_and_file(tmp_path, extra, key):
    p = write(tmp_path, '[scene]\nname = "t"\n' + extra)
    with pytest.raises(SceneError) as info:
        load_scene(p)
    assert info.value.key == key
    msg = str(info.value)
    assert key in msg
    assert str(p) in msg


def test_missing_name_is_reported(tmp_path):
    p = write(tmp_path, "[scene]\n[dem]\nn = 100\narea_fraction = 0.2\n")
    with pytest.raises(SceneError, match=r"scene\.name: is required"):
        load_scene(p)


def test_invalid_toml_names_file(tmp_path):
    p = write(tmp_path, "[scene\nname=1")
    with pytest.raises(SceneError, match=r"s.toml"):
        load_scene(p)


def test_unknown_key_suggests_the_close_one(tmp_path):
    p = write(tmp_path, GOOD + "aera_fraction = 0.3\n")
    with pytest.raises(SceneError, match="did you mean 'area_fraction'"):
        load_scene(p)


def test_unknown_packaged_name_lists_the_packaged_ones():
    with pytest.raises(SceneError, match="quick"):
        load_scene("nonexistent")


def test_overrides_replace_the_exclusive_partner():
    s = load_scene("supercritical", {"dem.area_fraction": 0.2})
    assert s.box().area_fraction == pytest.approx(0.2)
    assert s.dem.box_length is None
    assert s.content_hash() != load_scene("supercritical").content_hash()


def test_content_hash_is_stable_and_sensitive():
    a, b = load_scene("quick"), load_scene("quick")
    assert a.content_hash() == b.content_hash()
    assert a.with_overrides({"outputs.dpi": 50}).content_hash() != a.content_hash()


def test_restitution_sets_dashpot():
    s = load_scene("quick", {"dem.restitution": 0.5})
    assert s.contact_law().restitution == pytest.approx(0.5, rel=1e-12)


def test_reference_lists_every_key():
    text = scene_reference()
    for sec in SCHEMA:
        assert f"## [{sec.name}]" in text
        for k in sec.keys:
            assert f"`{k.name}`" in text

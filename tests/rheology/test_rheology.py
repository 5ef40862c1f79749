"""Steady-shear rheology: runs, block means, analysis beside JR, the scan document."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shearband.io import read_json
from shearband.rheology.analysis import analyse_point, jackknife, jackknife_groups
from shearband.rheology.runs import ShearPoint, block_means, run_point, start
from shearband.rheology.scan import assemble, plan_scan, scan_cost
from shearband.theory import BaseState, Closures

E = 0.905


def _record(nu, seed, blocks, n=1024, L=None, eps=None):
    """A run record with given block means (the shape run_point returns)."""
    from shearband import ContactLaw, ShearBox

    box = ShearBox(n, area_fraction=nu)
    c = ContactLaw.from_restitution(E)
    return {
        "point": ShearPoint(nu, E, n, seed, 1.0, 10.0, 50, len(blocks["T"])).to_dict(),
        "box_length": box.box_length if L is None else L,
        "eps": box.eps if eps is None else eps,
        "dt": c.default_time_step(),
        "contact": {"k_n": c.k_n, "eta_n": c.eta_n, "restitution": c.restitution},
        "blocks": blocks,
        "homogeneity": {"layering": 1.0, "profile": 1.0},
        "cpu_seconds": 1.0,
        "particle_steps": 1e6,
    }


def _blocks(rng, nb, T=3e-3, Pxx=3e-3, Pyy=2.9e-3, Pxy=-6e-4, G=0.1, noise=0.01):
    def col(v):
        return list(v * (1 + noise * rng.standard_normal(nb)))

    return {
        "Pxx": col(Pxx), "Pyy": col(Pyy), "Pxy": col(Pxy), "Cxx": col(Pxx / 2),
        "Cxy": col(Pxy / 2), "Cyy": col(Pyy / 2), "T": col(T), "Gamma": col(G),
    }  # fmt: skip


def test_shear_point_validates_and_names_its_files():
    p = ShearPoint(0.3, E, 512, 2, 5.0, 20.0)
    assert p.stem == "nu0.3000_n512_seed2"
    assert p.box().area_fraction == pytest.approx(0.3)
    assert p.cost() == pytest.approx(512 * 25 / (p.box().eps * p.contact().default_time_step()))
    with pytest.raises(ValueError, match=r"area_fraction = 0.9 is outside"):
        ShearPoint(0.9, E, 512, 0, 1.0, 1.0)
    with pytest.raises(ValueError, match=r"measure_strain = 0.0 is outside"):
        ShearPoint(0.3, E, 512, 0, 1.0, 0.0)
    with pytest.raises(ValueError, match="blocks = 1 is outside"):
        ShearPoint(0.3, E, 512, 0, 1.0, 1.0, blocks=1)


def test_block_means_cut_the_warmup_strain_and_split_the_rest_evenly():
    p = ShearPoint(0.3, E, 512, 0, 2.0, 8.0, blocks=4)
    eps = 0.05
    t = np.arange(0, 201) / eps / 20  # strain 0 .. 10 in steps of 0.05
    val = np.where(eps * t < 2.0, 99.0, eps * t)  # the warm-up holds outliers
    series = {"time": t, "temperature": val, "dissipation": val,
              "pressure_tensor": np.zeros((t.size, 2, 2)) + val[:, None, None],
              "pressure_tensor_contact": np.zeros((t.size, 2, 2))}  # fmt: skip
    b = block_means(series, p, eps)
    assert b["strain"][0] == pytest.approx(2.0)
    assert b["rows"] == 161
    assert max(b["T"]) < 11
    assert len(b["T"]) == 4
    np.testing.assert_allclose(np.mean(b["T"]), 6.0, rtol=0.01)


def test_jackknife_of_a_mean_is_the_standard_error_and_seed_groups_are_independent():
    rng = np.random.default_rng(0)
    x = rng.normal(size=40)
    v, e = jackknife({"x": x}, lambda m: m["x"])
    assert v == pytest.approx(x.mean())
    assert e == pytest.approx(x.std(ddof=1) / math.sqrt(40))
    groups = [{"x": x[k : k + 10]} for k in range(0, 40, 10)]
    means = np.array([g["x"].mean() for g in groups])
    assert jackknife_groups(groups, lambda m: m["x"]) == pytest.approx(
        means.std(ddof=1) / 2.0, rel=1e-12
    )


def test_analysis_gives_the_defined_quantities_and_the_jr_steady_state():
    rng = np.random.default_rng(1)
    recs = [_record(0.3, s, _blocks(rng, 10)) for s in range(3)]
    out = analyse_point(recs)
    L, eps, n = recs[0]["box_length"], recs[0]["eps"], 1024
    m = {k: np.mean(np.concatenate([r["blocks"][k] for r in recs])) for k in recs[0]["blocks"]}
    assert out["dem"]["p"][0] == pytest.approx((m["Pxx"] + m["Pyy"]) / 2)
    assert out["dem"]["N1"][0] == pytest.approx(m["Pxx"] - m["Pyy"])
    assert out["dem"]["eta"][0] == pytest.approx(-m["Pxy"] / eps)
    assert out["dem"]["cooling_rate"][0] == pytest.approx(m["Gamma"] / (n * m["T"]))
    assert out["dem"]["energy_balance"][0] == pytest.approx(-m["Pxy"] * eps * L * L / m["Gamma"])
    th = 2 * m["T"]
    assert out["reduced"]["p"][0] == pytest.approx(math.pi / 4 * (m["Pxx"] + m["Pyy"]) / 2 / th)
    for diss in ("paper", "enskog"):
        base = BaseState(0.3, recs[0]["contact"]["restitution"], eps, diss)
        col = out[f"jr_{diss}"]
        assert col["T"][0] == pytest.approx(base.theta0 / 2, rel=1e-12)
        c = base.closures
        # energy balance of the theory's steady state: shear work = dissipation
        work = -col["Pxy"][0] * eps * L * L
        assert work == pytest.approx(col["dissipation_rate"][0] * L * L, rel=1e-10)
        assert col["p"][0] == pytest.approx(4 / math.pi * c.pressure(0.3) * base.theta0)
    assert out["table_one"]["p"] == pytest.approx(Closures(E).pressure(0.3), rel=1e-6)
    # errors: never below the seed-to-seed estimate
    assert out["dem"]["T"][1] >= out["error_check"]["T"]["seeds"] - 1e-18
    with pytest.raises(ValueError, match="different points were mixed"):
        analyse_point([recs[0], _record(0.4, 0, _blocks(rng, 10))])


def test_the_scan_document_fits_closures_that_reproduce_the_dem_temperature():
    """A scan of synthetic records whose data are the Enskog steady state times known
    factors: the fitted closures give back the input temperature (by construction)."""
    rng = np.random.default_rng(2)
    recs = []
    for nu in (0.1, 0.2, 0.3, 0.4, 0.5):
        from shearband import ShearBox

        box = ShearBox(1024, area_fraction=nu)
        base = BaseState(nu, E, box.eps, "enskog")
        th, c = base.theta0, base.closures
        pxy = -c.shear_viscosity(nu) * math.sqrt(th) * box.eps / 2 / (math.pi / 4) * 1.03
        gamma = -pxy * box.eps * box.box_length**2
        p = c.pressure(nu) * th / (math.pi / 4)
        for s in range(3):
            bl = _blocks(rng, 6, T=th / 2, Pxx=1.01 * p, Pyy=0.99 * p, Pxy=pxy, G=gamma,
                         noise=1e-3)  # fmt: skip
            recs.append(_record(nu, s, bl))
    doc = assemble(recs)
    assert doc["kind"] == "shearband rheology"
    assert [p["area_fraction"] for p in doc["points"]] == [0.1, 0.2, 0.3, 0.4, 0.5]
    fits = doc["closures"]["fits"]
    assert fits["viscosity"]["coefficients"][0] == pytest.approx(1.03, rel=2e-3)
    for t in doc["closures"]["temperature_check"]:
        assert abs(t["relative_difference"]) < 0.01
    assert doc["units"]["eta"] == "m (U/2) / d"


def test_lattice_start_is_used_where_random_insertion_cannot_reach():
    p = ShearPoint(0.62, E, 400, 3, 1.0, 1.0, noise=0.05)
    sim = start(p)
    pos = sim.frame().positions
    d = pos[:, None, :] - pos[None, :, :]
    d -= sim.box.box_length * np.round(d / sim.box.box_length)
    r = np.hypot(d[..., 0], d[..., 1]) + 2 * np.eye(400)
    assert r.min() > 1.0
    assert sim.initial == "given"
    low = start(ShearPoint(0.3, E, 400, 3, 1.0, 1.0))
    assert low.initial == "random"


def test_run_point_writes_a_result_and_reuses_it(tmp_path):
    p = ShearPoint(0.3, E, 256, 1, 0.5, 2.0, observables_every=20, blocks=2, noise=0.1)
    rec = run_point(p, tmp_path)
    assert not rec["reused"]
    assert (tmp_path / f"{p.stem}.json").exists()
    assert not (tmp_path / f"{p.stem}.npz").exists()  # the checkpoint is removed at the end
    assert len(rec["blocks"]["T"]) == 2
    assert rec["blocks"]["strain"][0] >= 0.5 - 1e-9
    again = run_point(p.to_dict(), tmp_path)
    assert again["reused"]
    assert again["blocks"] == rec["blocks"]
    assert read_json(tmp_path / f"{p.stem}.json")["point"] == p.to_dict()


def test_plan_scan_and_its_cost():
    pts = plan_scan(E, [0.1, 0.3], n=512, seeds=[0, 1], warmup_strain=1, measure_strain=2)
    assert len(pts) == 4
    assert {p.seed for p in pts} == {0, 1}
    assert pts[0].noise == pytest.approx(math.sqrt(BaseState(0.1, E, pts[0].box().eps,
                                                              "enskog").theta0 / 2))  # fmt: skip
    c = scan_cost(pts)
    assert c["particle_steps"] == pytest.approx(sum(p.cost() for p in pts))
    with pytest.raises(ValueError, match="repeat a value"):
        plan_scan(E, [0.1, 0.1])
    with pytest.raises(ValueError, match="seeds"):
        plan_scan(E, [0.1], seeds=[])


def test_a_killed_run_is_resumed_from_its_checkpoint_bit_identically(tmp_path, monkeypatch):
    import shearband.rheology.runs as runs
    from shearband.dem import ObservableBase

    class Stop(Exception):
        pass

    class Killer(ObservableBase):
        name = "test_rheology_killer"
        armed = True

        def compute(self, sim):
            if Killer.armed and sim.step >= 3000:
                Killer.armed = False
                raise Stop
            return 0.0

    try:
        p = ShearPoint(0.3, E, 256, 4, 0.5, 2.0, observables_every=20, blocks=2, noise=0.1)
        monkeypatch.setattr(runs, "STRESS_OBSERVABLES", (*runs.STRESS_OBSERVABLES, Killer.name))
        monkeypatch.setattr(runs, "CHECKPOINT_EVERY_S", 0.05)
        with pytest.raises(Stop):
            run_point(p, tmp_path / "a")
        monkeypatch.setattr(runs, "CHECKPOINT_EVERY_S", 60.0)
        assert (tmp_path / "a" / f"{p.stem}.npz").exists()
        resumed = run_point(p, tmp_path / "a")  # resumes from the checkpoint
        ref = run_point(p, tmp_path / "b")
        assert resumed["blocks"] == ref["blocks"]
        assert resumed["particle_steps"] == ref["particle_steps"]
    finally:
        ObservableBase._registry.pop("test_rheology_killer", None)

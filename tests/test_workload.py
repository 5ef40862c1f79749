"""shearband.workload: the estimators agree with what the runs do, and the limits leave the
packaged scenes (real work) far inside."""

from __future__ import annotations

import math

import pytest

from shearband import workload as wl
from shearband.scenes import load_scene, packaged_scenes


def test_dem_steps_equal_the_final_step_of_the_run_plan():
    from shearband.dem.plan import RunPlan

    for until_tau, eps, dt in (
        (6.0, 0.0386, 0.00248),
        (20.0, 2 / 189.0, 0.0025),
        (0.01, 0.1, 1e-3),
    ):
        plan = RunPlan.build(step=0, dt=dt, eps=eps, run_id="x" * 32, until_tau=until_tau)
        assert wl.dem_steps(until_tau=until_tau, eps=eps, dt=dt) == plan.end_step
    assert wl.dem_steps(until_t=100.0, dt=0.0025) == 40000


def test_a_scenes_dem_steps_bound_its_run_plan_from_above_by_at_most_one_sample_group():
    """Scene.workload()'s steps: the end step of the replica's RunPlan, at most one group of
    samples more (the estimate does not place the groups)."""
    from shearband.dem.plan import RunPlan
    from shearband.scenes.graph import group_taus

    for name in ("quick", "banding", "supercritical"):
        sc = load_scene(name)
        box, c = sc.box(), sc.compare
        plan = RunPlan.build(
            step=0, dt=sc.time_step(), eps=box.eps, run_id="x" * 32, until_tau=sc.until_tau(),
            snapshot_taus=group_taus(sc), samples=c.samples, sample_every=c.sample_every,
            path="unused.h5",
        )  # fmt: skip
        w = sc.workload()
        assert plan.end_step <= w["dem_steps"] <= plan.end_step + c.samples * c.sample_every
        assert len(plan.frame_steps) <= w["frames"]
        assert w["particle_steps"] == box.n * w["dem_steps"] * sc.dem.replicas


def test_the_paper_scenes_cost_what_their_files_say():
    """supercritical.toml: "tau = 20 is ... 7.2e7 steps, 5.9e11 particle-steps"."""
    w = load_scene("supercritical").workload()
    assert w["dem_steps"] == pytest.approx(7.2e7, rel=0.01)
    assert w["particle_steps"] == pytest.approx(5.9e11, rel=0.01)
    assert w["tdgl_steps"] == 16000  # until 4 x 20 at dt = 0.005


@pytest.mark.parametrize("name", packaged_scenes())
def test_every_packaged_scene_is_far_inside_the_limits(name):
    w = load_scene(name).workload()
    assert w["particle_steps"] < wl.MAX_PARTICLE_STEPS / 100
    assert w["frames"] < wl.MAX_SNAPSHOT_FRAMES / 10
    assert w["tdgl_steps"] < wl.MAX_TDGL_STEPS / 1000
    assert w["tdgl_cell_steps"] < wl.MAX_TDGL_CELL_STEPS / 100
    assert w["tdgl_cells"] < wl.MAX_TDGL_CELLS / 100


def test_tdgl_steps_round_up_to_reach_the_end():
    assert wl.tdgl_steps(24.0, 0.005) == 4800
    assert wl.tdgl_steps(1.0, 0.3) == 4
    assert wl.tdgl_steps(1e10, 1e-300) == wl.dem_steps(until_t=1e10, dt=1e-320) == 2**63 - 1
    with pytest.raises(ValueError, match=r"dt = 0.0 is outside the valid range"):
        wl.dem_steps(until_t=1.0, dt=0.0)


def test_tdgl_memory_counts_the_solver_arrays_and_the_kept_values():
    assert wl.tdgl_memory_bytes(100) == 16 * wl.TDGL_SOLVER_ARRAYS * 100
    assert wl.tdgl_memory_bytes(100, 3, 50) == 16 * (wl.TDGL_SOLVER_ARRAYS * 100 + 300 + 50)


def test_check_work_names_the_subject_the_estimate_the_cpu_time_and_the_limit():
    with pytest.raises(wl.WorkloadError) as info:
        wl.check_work("--n 5", 2e15, 1e14, "particle-steps", 2e8)
    assert str(info.value) == (
        "--n 5 needs 2e+15 particle-steps (about 116 days of CPU at 2e+08 per CPU-s), over "
        "the limit of 1e+14 particle-steps"
    )
    wl.check_work("--n 5", 1e14, 1e14, "particle-steps", 2e8)  # at the limit: accepted


def test_check_count_refuses_nan_and_counts_past_the_limit():
    wl.check_count("x", 10, 10, "runs")
    with pytest.raises(wl.WorkloadError, match=r"x gives 11 runs, over the limit of 10"):
        wl.check_count("x", 11, 10, "runs")
    with pytest.raises(wl.WorkloadError):
        wl.check_count("x", math.nan, 10, "runs")


def test_check_memory_defaults_to_the_machines_memory():
    total = wl.machine_memory_bytes()
    assert total is None or total > 2**27
    if total is not None:
        wl.check_memory("x", total, "it")
        with pytest.raises(wl.WorkloadError, match=r"x needs about .* of memory for it, over the "
                           r"machine's memory of"):  # fmt: skip
            wl.check_memory("x", total + 1, "it")
    with pytest.raises(wl.WorkloadError, match=r"over the limit of 1 KiB"):
        wl.check_memory("x", 2048, "it", limit=1024)


def test_check_tdgl_run_names_its_inputs_as_told():
    w = wl.check_tdgl_run((64, 64), 10.0, 0.005, runs=2)
    assert w["steps"] == 2000
    assert w["cell_steps"] == 2 * 2000 * 4096
    with pytest.raises(wl.WorkloadError, match=r"^--dt = 1e-09 over --until = 10 gives 1e\+10"):
        wl.check_tdgl_run((8, 8), 10.0, 1e-9, dt_name="--dt", until_name="--until")


def test_the_tdgl_solver_limit_is_the_workload_limit():
    from shearband.tdgl.run import MAX_CELLS

    assert MAX_CELLS == wl.MAX_TDGL_CELLS


def test_the_rheology_cost_uses_the_documented_throughput():
    from shearband.rheology.scan import NOMINAL_RATE

    assert NOMINAL_RATE == wl.PARTICLE_STEPS_PER_CPU_SECOND


def test_format_bytes_and_seconds():
    assert wl.format_bytes(1536) == "1.5 KiB"
    assert wl.format_bytes(3 * 1024**3) == "3 GiB"
    assert wl.format_seconds(30) == "30 s"
    assert wl.format_seconds(3 * 86400) == "3 days"

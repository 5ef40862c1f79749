"""The parallel kernel (pair pass, corrector and list build split over threads) gives the serial
kernel's bits for any number of threads and chunks, and the engine picks it only from
PARALLEL_MIN_PARTICLES disks on."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from shearband.dem import Simulation, kernels
from shearband.dem.kernels import integrator, neighbours
from shearband.params import ShearBox


def _dense(seed=3):
    # dense enough for many contacts and list growth, sheared across the boundary, with
    # reorders every 150 steps
    return Simulation(
        ShearBox(600, area_fraction=0.45), seed=seed, noise=0.3, threads=1, reorder_every=150
    )


def _advance_with(sim, nsteps, nchunks):
    """Advance ``sim`` with the parallel implementation split into ``nchunks`` ranges."""

    def kernel():
        return lambda *a: integrator._advance_parallel_impl(*a, nchunks)

    sim._kernel = kernel
    sim.advance(nsteps)


def _same_state(a, b):
    fa, fb = a.frame(), b.frame()
    return (
        np.array_equal(fa.positions, fb.positions)
        and np.array_equal(fa.velocities, fb.velocities)
        and np.array_equal(a.ids, b.ids)
        and a.diagnostics()["n_list_builds"] == b.diagnostics()["n_list_builds"]
    )


@pytest.mark.parametrize("nchunks", [2, 3, 7])
def test_chunked_kernel_gives_the_serial_bits_for_any_chunk_count(nchunks):
    ref = _dense()
    ref.advance(700)
    sim = _dense()
    _advance_with(sim, 700, nchunks)
    assert ref.diagnostics()["n_contacts"] > 20  # the pair pass had contacts to add
    assert _same_state(ref, sim)
    np.testing.assert_array_equal(sim.fx, ref.fx)
    np.testing.assert_array_equal(sim.fy, ref.fy)


def test_parallel_kernel_on_two_threads_gives_the_serial_bits():
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 numba threads (NUMBA_NUM_THREADS)")
    ref = _dense(seed=5)
    ref.advance(500)
    for threads in (2, 1):  # numba's thread count sets the chunks of advance_parallel
        sim = _dense(seed=5)

        def kernel(threads=threads):
            numba.set_num_threads(threads)
            return kernels.advance_parallel

        sim._kernel = kernel
        sim.advance(200)
        sim.advance(300)  # two calls: the state kept between calls is the same too
        assert _same_state(ref, sim), threads
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def test_switching_kernels_mid_run_changes_no_bit():
    ref = _dense(seed=8)
    ref.advance(600)
    sim = _dense(seed=8)
    sim.advance(150)
    _advance_with(sim, 250, 2)
    del sim._kernel
    sim.advance(200)
    assert _same_state(ref, sim)


def test_chunked_kernel_redoes_the_fused_pair_pass_when_the_drift_breaks_the_speed_cap():
    # a speed cap of zero: the next drift breaks it, the list is rebuilt at the drifted
    # positions and the pair pass fused with the drift must be discarded (recomputed)
    ref, sim = _dense(seed=4), _dense(seed=4)
    ref.advance(120)
    _advance_with(sim, 120, 3)
    builds = ref.diagnostics()["n_list_builds"]
    for s in (ref, sim):
        s._fmeta[kernels.FMETA_VCAP] = 0.0
    ref.advance(1)
    _advance_with(sim, 1, 3)
    assert ref.diagnostics()["n_list_builds"] == builds + 1
    assert _same_state(ref, sim)
    np.testing.assert_array_equal(sim.fx, ref.fx)
    np.testing.assert_array_equal(sim.fy, ref.fy)
    ref.advance(300)
    _advance_with(sim, 300, 3)
    assert _same_state(ref, sim)


def test_chunked_kernel_returns_the_positions_in_the_callers_arrays():
    # the fused drift writes a second buffer: after an odd number of steps the result must
    # still be in the engine's own arrays
    ref, sim = _dense(seed=6), _dense(seed=6)
    x_array = sim.x
    ref.advance(7)
    _advance_with(sim, 7, 2)
    assert sim.x is x_array
    assert _same_state(ref, sim)


@pytest.mark.parametrize("nchunks", [1, 2, 5])
@pytest.mark.parametrize("capacity", [1.0, 0.01])
def test_chunked_list_build_equals_the_serial_build(nchunks, capacity):
    sim = Simulation(ShearBox(3000, area_fraction=0.3), seed=2, noise=0.2, threads=1)
    sim.advance(777)  # a non-zero Lees-Edwards offset: image rows are searched
    assert sim.offset > 1.0
    state = (sim.x, sim.y, sim.vx, sim.vy)
    geometry = (sim.box.box_length, sim.offset, sim.shear_velocity, 1.0 + sim.skin)
    ref = tuple(a.copy() for a in sim._lists())
    status, ri, rj = kernels.build_list(state, sim.step, geometry, ref)
    assert status == kernels.STATUS_OK
    lists = [a.copy() for a in sim._lists()]
    size = max(1, int(lists[0].size * capacity))  # too small: the builder must grow them
    lists[0], lists[1] = lists[0][:size].copy(), lists[1][:size].copy()
    status, pi, pj = neighbours.build_list_chunked(state, sim.step, geometry, tuple(lists), nchunks)
    assert status == kernels.STATUS_OK
    npairs = int(ref[4][kernels.META_NPAIRS])
    assert npairs > 100
    np.testing.assert_array_equal(pi[:npairs], ri[:npairs])
    np.testing.assert_array_equal(pj[:npairs], rj[:npairs])
    for got, want in zip(lists[2:], ref[2:]):  # cells, meta (segments, counts), speed cap
        np.testing.assert_array_equal(got, want)


def test_chunked_list_build_reports_a_position_outside_the_box():
    sim = Simulation(ShearBox(500, area_fraction=0.3), seed=1, threads=1)
    x = sim.x.copy()
    x[17] = np.nan
    status, _, _ = neighbours.build_list_chunked(
        (x, sim.y, sim.vx, sim.vy), 0, (sim.box.box_length, 0.0, 2.0, 1.1), tuple(sim._lists()), 2
    )
    assert status == kernels.STATUS_NONFINITE


def test_engine_runs_the_parallel_kernel_only_from_the_threshold_on(monkeypatch):
    t = kernels.PARALLEL_MIN_PARTICLES
    assert kernels.effective_threads(1, 10 * t) == 1
    assert kernels.effective_threads(2, t - 1) == 1
    assert kernels.effective_threads(2, t) == 2
    if numba.config.NUMBA_NUM_THREADS < 2:
        return
    small = Simulation(ShearBox(256, area_fraction=0.3), seed=0, threads=2)
    assert small._kernel() is kernels.advance_serial
    monkeypatch.setattr(integrator, "PARALLEL_MIN_PARTICLES", 256)
    assert small._kernel() is kernels.advance_parallel


def test_bench_pairs_the_thread_counts_and_prints_their_ratio():
    from shearband.bench.dem import _ratio_summary, paired_throughput

    counts = (1, 2) if numba.config.NUMBA_NUM_THREADS >= 2 else (1,)
    L = float(np.sqrt(400 * np.pi / 4 / 0.18))
    rows = paired_throughput(L, counts, steps=300, n=400, rounds=3)
    assert [r["threads"] for r in rows] == list(counts)
    for r in rows:
        assert r["steps"] == 300
        assert r["rounds"] == 3
        assert r["kernel"] == "serial"
        assert r["particle_steps_per_s"] >= r["particle_steps_per_s_median"] > 0
        assert r["list_builds"] >= 1
        assert r["state_bytes"] > 400 * 8 * 9
    assert rows[0]["ratio"] == 1.0
    line = _ratio_summary(rows)
    if len(counts) == 2:
        assert line.endswith(f"N = 400 {rows[1]['ratio']:.2f}")
    else:
        assert "not measured" in line


def test_bench_names_the_size_from_which_the_parallel_kernel_paid():
    from shearband.bench.dem import parallel_pays_from

    def row(n, ratio, kernel="parallel", nu=0.18):
        return {"n": n, "threads": 2, "ratio": ratio, "kernel": kernel, "area_fraction": nu}

    one = [{"n": n, "threads": 1, "ratio": 1.0, "kernel": "serial"} for n in (8192, 32768)]
    paid = one + [row(8192, 0.9), row(16384, 1.1), row(32768, 1.4), row(32768, 1.2, nu=0.268)]
    assert parallel_pays_from(paid) == 16384
    assert parallel_pays_from(one + [row(8192, 1.2), row(32768, 0.95)]) is None
    assert parallel_pays_from(one + [row(8192, 1.5, kernel="serial")]) is None

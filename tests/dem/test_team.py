"""The two-thread kernel (both threads run the step loop, meeting at a spinning barrier) gives
the serial kernel's bits, survives list growth and a failing partner, and the engine picks it
only from PARALLEL_MIN_PARTICLES disks on."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from numba import njit

from shearband.dem import DEMBlowUpError, Simulation, kernels
from shearband.dem.kernels import balance, integrator, sync, team, team_build
from shearband.params import ShearBox


def _dense(seed=3):
    # dense enough for many contacts, cross-block contacts and list growth, sheared across
    # the boundary, with reorders every 150 steps
    return Simulation(
        ShearBox(600, area_fraction=0.45), seed=seed, noise=0.3, threads=1, reorder_every=150
    )


# the list's partition (its class ends and split) follows the team's balancing, which follows
# the threads' measured speeds; everything else is the state, bit for bit
_PARTITION = (kernels.META_SEG1, kernels.META_SEG2, kernels.META_SPLIT)


def _same_state(a, b):
    fa, fb = a.frame(), b.frame()
    kept = [k for k in range(kernels.META_SIZE) if k not in _PARTITION]
    return (
        np.array_equal(fa.positions, fb.positions)
        and np.array_equal(fa.velocities, fb.velocities)
        and np.array_equal(a.ids, b.ids)
        and np.array_equal(a.fx, b.fx)
        and np.array_equal(a.fy, b.fy)
        and np.array_equal(a._meta[kept], b._meta[kept])
        and np.array_equal(a._fmeta, b._fmeta)
    )


def _partition(pair_i, pair_j, npairs, meta, split):
    """Partition the first ``npairs`` pairs at ``split`` in place (classes 0, 1, 2, each in
    list order), with their class ends and split in ``meta``."""
    pi, pj = pair_i[:npairs].copy(), pair_j[:npairs].copy()
    order = np.lexsort((pj, pi))  # the sorted half list, whatever its partition was
    pi, pj = pi[order], pj[order]
    cls = np.where(pj < split, 0, np.where(pi >= split, 1, 2))
    keep = np.argsort(cls, kind="stable")
    pair_i[:npairs], pair_j[:npairs] = pi[keep], pj[keep]
    meta[kernels.META_SEG1] = np.count_nonzero(cls == 0)
    meta[kernels.META_SEG2] = np.count_nonzero(cls <= 1)
    meta[kernels.META_SPLIT] = split


def _repartition(sim, split):
    """Partition ``sim``'s pair list at ``split``."""
    n = int(sim._meta[kernels.META_NPAIRS])
    _partition(sim._pair_i, sim._pair_j, n, sim._meta, split)


def _use(sim, kernel):
    sim._kernel = lambda: kernel


def _run_pair(particles, lists, params, step0, nsteps):
    """advance_team, returning both threads' results."""
    work = team.team_work(particles.x.size, lists.pair_i.size, lists.cell_count.size - 1)
    out = {}

    def other():
        out[1] = team.team_steps(particles, lists, params, step0, nsteps, 1, 2, work)

    t = threading.Thread(target=other)
    t.start()
    out[0] = team.team_steps(particles, lists, params, step0, nsteps, 0, 2, work)
    t.join()
    return out[0], out[1]


def test_team_kernel_gives_the_serial_bits_through_reorders_and_contacts():
    ref = _dense()
    ref.advance(300)
    ref.advance(400)
    sim = _dense()
    _use(sim, team.advance_team)
    sim.advance(300)
    sim.advance(400)  # two calls: the state kept between calls is the same too
    assert ref.diagnostics()["n_contacts"] > 20  # the pair pass had contacts to add
    assert ref._meta[kernels.META_NPAIRS] > ref._meta[kernels.META_SEG2]  # cross-block pairs
    assert _same_state(ref, sim)


def _pair_forces(sim):
    """The contact forces of ``sim``'s state through its pair list (the serial pair pass)."""
    L = sim.box.box_length
    s = kernels.lees_edwards_offset(sim.step, sim.dt, sim.shear_velocity, L)
    fx, fy = np.zeros(sim.n), np.zeros(sim.n)
    kernels.pair_forces(
        sim.x, sim.y, sim.vx, sim.vy, sim.fx, sim.fy, fx, fy, sim._pair_i, sim._pair_j,
        sim._meta, L, s, sim.shear_velocity, sim.contact.k_n,
        sim.contact.eta_n, 0.5 * sim.dt / sim.contact.mass,
    )  # fmt: skip
    return fx, fy


def test_forces_do_not_depend_on_where_the_list_is_split():
    # every disk sums its contacts in increasing partner index (classes 0, 2, 1), so the
    # split of the pair classes changes no bit of any force; a compressed triangular
    # lattice in random index order gives every disk six contacts across any split
    sim = Simulation(ShearBox(600, area_fraction=0.5), seed=6, threads=1)
    rng = np.random.default_rng(0)
    a, b = np.meshgrid(np.arange(25), np.arange(24))
    px = 0.97 * (a + 0.5 * (b % 2)) + 2.0
    py = 0.97 * np.sqrt(3) / 2 * b + 2.0
    order = rng.permutation(600)
    sim.x[:], sim.y[:] = px.ravel()[order], py.ravel()[order]
    for arr in (sim.vx, sim.vy, sim.fx, sim.fy):
        arr[:] = rng.normal(size=600)
    sim._meta[kernels.META_BUILD_STEP] = -1
    sim._ensure_list()
    forces = []
    for split in (sim.n // 2, 7, 160, 431, sim.n - 3):
        _repartition(sim, split)
        forces.append(_pair_forces(sim))
    assert np.count_nonzero(forces[0][0]) > 500
    for fx, fy in forces[1:]:
        assert np.array_equal(fx, forces[0][0])
        assert np.array_equal(fy, forces[0][1])
    # and the test can tell: the same contacts in reverse list order (one class) differ
    _repartition(sim, sim.n)
    n = int(sim._meta[kernels.META_NPAIRS])
    sim._pair_i[:n], sim._pair_j[:n] = sim._pair_i[:n][::-1].copy(), sim._pair_j[:n][::-1].copy()
    fx, _ = _pair_forces(sim)
    assert np.allclose(fx, forces[0][0], rtol=1e-12, atol=1e-9)
    assert np.count_nonzero(fx != forces[0][0]) > 10


@pytest.mark.parametrize("fraction", [0.31, 0.5, 0.69])
def test_team_kernel_on_a_moved_split_gives_the_serial_bits(fraction):
    # the team's threads own the disks below and above the split, wherever it lies
    ref, sim = _dense(seed=7), _dense(seed=7)
    for s in (ref, sim):
        s.advance(120)
    split = int(fraction * sim.n) // 8 * 8
    _repartition(sim, split)
    _use(sim, team.advance_team)
    ref.advance(25)  # no reorder and at most a build or two in between
    sim.advance(25)
    assert _same_state(ref, sim)
    ref.advance(400)
    sim.advance(400)
    assert _same_state(ref, sim)


def test_the_balancing_moves_the_split_towards_the_faster_thread():
    n = 8192
    half = n // 2
    assert balance.balanced_split(half, n, 1000, 1000) == half  # even: stays
    assert balance.balanced_split(half, n, 0, 1000) == half  # no measurement: stays
    # thread 0 twice as slow a disk: the balance is N/3, reached half-way per build
    s1 = balance.balanced_split(half, n, 2000, 1000)
    assert s1 % balance.SPLIT_GRAIN == 0
    assert abs(s1 - (half + n / 3) / 2) <= balance.SPLIT_GRAIN
    s2 = balance.balanced_split(s1, n, 2 * s1, n - s1)  # the same costs on the new split
    assert n / 3 - balance.SPLIT_GRAIN <= s2 < s1
    # thread 1 far slower: never below 30 % of the disks for thread 1
    assert balance.balanced_split(half, n, 1, 10**9) == int(0.7 * n) // 8 * 8


def test_the_docs_quote_the_balancing_constants_of_the_code():
    from pathlib import Path

    text = " ".join((Path(__file__).parents[2] / "docs" / "dem.md").read_text().split())
    lo, hi = balance.SPLIT_RANGE
    assert f"Every {balance.BALANCE_EVERY}th step" in text
    assert f"within {lo} N to {hi} N" in text
    assert f"more than {balance.SPLIT_DEAD_BAND} N away" in text


def test_team_kernel_on_one_thread_gives_the_serial_bits():
    ref, sim = _dense(seed=5), _dense(seed=5)
    ref.advance(500)

    def solo(particles, lists, params, step0, nsteps):
        work = team.team_work(particles.x.size, lists.pair_i.size, lists.cell_count.size - 1)
        return team.team_steps(particles, lists, params, step0, nsteps, 0, 1, work)

    _use(sim, solo)
    sim.advance(200)
    sim.advance(300)
    assert _same_state(ref, sim)


def test_switching_kernels_mid_run_changes_no_bit():
    ref = _dense(seed=8)
    ref.advance(600)
    sim = _dense(seed=8)
    sim.advance(150)
    _use(sim, team.advance_team)
    sim.advance(251)  # odd: the current forces end in the second buffer inside the call
    del sim._kernel
    sim.advance(199)
    assert _same_state(ref, sim)


def test_team_kernel_rebuilds_when_a_kick_breaks_the_speed_cap():
    # a speed cap of zero: the next kick breaks it and the list is rebuilt at the drifted
    # positions, on both threads, before the pair pass
    ref, sim = _dense(seed=4), _dense(seed=4)
    ref.advance(120)
    _use(sim, team.advance_team)
    sim.advance(120)
    builds = ref.diagnostics()["n_list_builds"]
    for s in (ref, sim):
        s._fmeta[kernels.FMETA_VCAP] = 0.0
    ref.advance(1)
    sim.advance(1)
    assert ref.diagnostics()["n_list_builds"] == builds + 1
    assert _same_state(ref, sim)
    ref.advance(300)
    sim.advance(300)
    assert _same_state(ref, sim)


def test_team_kernel_finishes_on_one_thread_when_the_list_outgrows_its_arrays():
    ref, sim = _dense(seed=6), _dense(seed=6)
    for s in (ref, sim):
        s.advance(50)
        s._pair_i = np.empty(3, dtype=np.int32)  # far too small: the next build must grow
        s._pair_j = np.empty(3, dtype=np.int32)
        s._meta[kernels.META_BUILD_STEP] = -1
    ref.advance(200)
    first, second = _run_pair(sim.particle_arrays(), sim._lists(), sim._step_parameters(), 50, 200)
    assert second[0] == team_build.TEAM_GROW  # thread 1 left at the first build
    assert first[0] == kernels.STATUS_OK
    assert first[1] == 250
    sim.step = 250
    sim._pair_i, sim._pair_j = first[3], first[4]
    assert sim._pair_i.size > 3
    assert _same_state(ref, sim)


def test_team_kernel_reports_an_overlap_blow_up_like_the_serial_kernel():
    ref, sim = _dense(seed=9), _dense(seed=9)
    _use(sim, team.advance_team)
    for s in (ref, sim):
        s.advance(100)
        s.overlap_bound = 1e-9  # every contact now exceeds the bound
        s.config = s.config.replace(overlap_bound=1e-9)
    errors = []
    for s in (ref, sim):
        with pytest.raises(DEMBlowUpError, match="overlap") as info:
            s.advance(500)
        errors.append(str(info.value))
    assert errors[0] == errors[1]
    assert ref.step == sim.step
    assert ref._meta[kernels.META_FAIL_STEP] == sim._meta[kernels.META_FAIL_STEP]


def test_a_thread_waiting_for_a_partner_that_never_comes_leaves_on_abort():
    sim = _dense(seed=2)
    work = team.team_work(sim.n, sim._pair_i.size, sim._lists().cell_count.size - 1)
    out = {}

    def lonely():
        out["r"] = team.team_steps(
            sim.particle_arrays(), sim._lists(), sim._step_parameters(), 0, 10, 0, 2, work
        )

    t = threading.Thread(target=lonely)
    t.start()
    t.join(0.3)
    assert t.is_alive()  # waiting at the first barrier
    sync.raise_abort(work.sync)
    t.join(10.0)
    assert not t.is_alive()
    assert out["r"][0] == team_build.TEAM_ABORTED


@njit(nogil=True)
def _ping(data, flags, tid, rounds):
    # thread 0 writes round r before barrier 2r-1; thread 1 reads it after: it must see it
    bad = 0
    gen = 0
    for r in range(1, rounds + 1):
        if tid == 0:
            data[0] = r
        gen += 1
        sync.barrier(flags, tid, 2, gen)
        if tid == 1 and data[0] != r:
            bad += 1
        gen += 1
        sync.barrier(flags, tid, 2, gen)
    return bad


def test_the_barrier_makes_every_store_before_it_visible_after_it():
    data = np.zeros(1, dtype=np.int64)
    flags = np.zeros(sync.sync_size(2), dtype=np.int64)
    out = {}
    t = threading.Thread(target=lambda: out.setdefault(1, _ping(data, flags, 1, 20000)))
    t.start()
    out[0] = _ping(data, flags, 0, 20000)
    t.join()
    assert out[1] == 0
    assert flags[sync.SYNC_STRIDE] == flags[2 * sync.SYNC_STRIDE] == 40000


@pytest.mark.parametrize(("capacity", "split"), [(1.0, 1500), (0.5, 1500), (1.0, 1096)])
def test_team_list_build_equals_the_serial_build(capacity, split):
    sim = Simulation(ShearBox(3000, area_fraction=0.3), seed=2, noise=0.2, threads=1)
    sim.advance(777)  # a non-zero Lees-Edwards offset: image rows are searched
    assert sim.offset > 1.0
    state = (sim.x, sim.y, sim.vx, sim.vy)
    geometry = (sim.box.box_length, sim.offset, sim.shear_velocity, 1.0 + sim.skin)
    ref = tuple(a.copy() for a in sim._lists())
    status, ri, rj = kernels.build_list(state, sim.step, geometry, ref)
    assert status == kernels.STATUS_OK
    npairs = int(ref[4][kernels.META_NPAIRS])
    assert npairs > 100
    lists = [a.copy() for a in sim._lists()]
    size = max(1, int(npairs * capacity))  # 0.5: too small, the build must say so
    lists[0], lists[1] = np.empty(size, np.int32), np.empty(size, np.int32)
    work = team.team_work(sim.n, size, lists[2].size - 1)
    out = {}

    def build(tid):
        team_ = (tid, work.sync, work.xi, work.xf)
        out[tid] = team_build.team_build(
            state,
            sim.step,
            geometry,
            tuple(lists),
            team_,
            (work.bi, work.bj, work.count1, work.key),
            0,
            split,
        )

    t = threading.Thread(target=build, args=(1,))
    t.start()
    build(0)
    t.join()
    if capacity < 1.0:
        assert out[0][0] == out[1][0] == team_build.TEAM_GROW
        return
    assert out[0][0] == out[1][0] == kernels.STATUS_OK
    assert out[0][2:] == out[1][2:]
    if split != sim.n // 2:  # the serial list, partitioned at the split
        _partition(ri, rj, npairs, ref[4], split)
    np.testing.assert_array_equal(lists[0][:npairs], ri[:npairs])
    np.testing.assert_array_equal(lists[1][:npairs], rj[:npairs])
    for got, want in zip(lists[2:], ref[2:]):  # cells, meta (segments, counts), speed cap
        np.testing.assert_array_equal(got, want)


def test_team_list_build_reports_a_position_outside_the_box():
    sim = Simulation(ShearBox(500, area_fraction=0.3), seed=1, threads=1)
    x = sim.x.copy()
    x[17] = np.nan
    work = team.team_work(sim.n, sim._pair_i.size, sim._lists().cell_count.size - 1)
    out = {}

    def build(tid):
        out[tid] = team_build.team_build(
            (x, sim.y, sim.vx, sim.vy), 0, (sim.box.box_length, 0.0, 2.0, 1.0 + sim.skin),
            tuple(sim._lists()), (tid, work.sync, work.xi, work.xf),
            (work.bi, work.bj, work.count1, work.key), 0, sim.n // 2,
        )  # fmt: skip

    t = threading.Thread(target=build, args=(1,))
    t.start()
    build(0)
    t.join()
    assert out[0][0] == out[1][0] == kernels.STATUS_NONFINITE


def test_engine_runs_the_team_kernel_only_from_the_threshold_on(monkeypatch):
    t = kernels.PARALLEL_MIN_PARTICLES
    assert kernels.effective_threads(1, 10 * t) == 1
    assert kernels.effective_threads(2, t - 1) == 1
    assert kernels.effective_threads(2, t) == 2
    assert kernels.effective_threads(16, t) == 2  # two index blocks: two threads at most
    small = Simulation(ShearBox(256, area_fraction=0.3), seed=0, threads=2)
    assert small._kernel() is kernels.advance_serial
    monkeypatch.setattr(integrator, "PARALLEL_MIN_PARTICLES", 256)
    assert small._kernel() is kernels.advance_team


def test_bench_pairs_the_thread_counts_and_prints_their_ratio():
    from shearband.bench.dem import _ratio_summary, paired_throughput

    counts = (1, 2)
    L = float(np.sqrt(400 * np.pi / 4 / 0.18))
    rows = paired_throughput(L, counts, steps=1500, n=400, rounds=3)
    assert [r["threads"] for r in rows] == list(counts)
    for r in rows:
        assert r["steps"] == 1500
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


def test_bench_times_two_independent_jobs_as_the_ceiling_of_two_threads(capsys):
    from shearband.bench.dem import _THROUGHPUT_COLUMNS, _print, _ratio_summary, paired_throughput

    L = float(np.sqrt(400 * np.pi / 4 / 0.18))
    rows = paired_throughput(L, (1, 2), steps=1500, n=400, rounds=3, replicas=True)
    one, two = rows
    assert "replica_ratio" not in one
    assert two["replica_particle_steps_per_s"] > 0
    assert two["replica_ratio"] > 0
    assert two["efficiency"] > 0
    assert "two independent jobs / one: N = 400" in _ratio_summary(rows)
    assert two["replica_round_seconds"] > 0
    starved = [one, {**two, "replica_ratio": 1.2, "replica_round_seconds": 0.3}]
    assert "were not two whole cores in this run" in _ratio_summary(starved)
    fine = [one, {**two, "replica_ratio": 1.9, "replica_round_seconds": 0.3}]
    assert "were not two whole cores" not in _ratio_summary(fine)
    short = [one, {**two, "replica_ratio": 1.2, "replica_round_seconds": 0.001}]
    assert "were not two whole cores" not in _ratio_summary(short)  # too short to tell
    _print(rows, _THROUGHPUT_COLUMNS, False)
    head, first, second = capsys.readouterr().out.splitlines()
    assert "2 jobs" in head
    # columns from the end: 2 jobs, eff, bal, split, load
    assert first.split()[-5:-3] == ["-", "-"]  # not measured with one thread
    assert second.split()[-5] == f"{two['replica_ratio']:.2f}"
    assert second.split()[-3:-1] == ["-", "-"]  # the serial kernel ran: nothing to balance


def test_bench_times_the_balanced_team_kernel_beside_the_fixed_split():
    from shearband.bench.dem import _ratio_summary, paired_throughput

    L = float(np.sqrt(400 * np.pi / 4 / 0.18))
    one, two = paired_throughput(L, (1, 2), steps=1500, n=400, rounds=3, raw=True)
    assert "balance_gain" not in one
    assert two["balance_gain"] > 0
    assert two["fixed_split_particle_steps_per_s"] > 0
    assert balance.SPLIT_RANGE[0] <= two["split_fraction"] <= balance.SPLIT_RANGE[1]
    assert "balanced split / split fixed at N/2: N = 400" in _ratio_summary([one, two])


def test_bench_rounds_interleave_every_timed_variant_slice_by_slice(monkeypatch):
    # the machine's two-thread capacity changes within a second: a round cuts each
    # variant's steps into SLICES_PER_ROUND slices and runs them in turn (order reversed
    # every slice), so the 1-thread, 2-thread, fixed-split and two-job rates of a round
    # are measured over the same moments
    from shearband.bench import dem as bench_dem

    seen = []
    real = bench_dem._use_kernel

    def spy(sim, threads, raw, balance=True):
        seen.append((threads, balance))
        return real(sim, threads, raw, balance)

    monkeypatch.setattr(bench_dem, "_use_kernel", spy)
    L = float(np.sqrt(400 * np.pi / 4 / 0.18))
    slices = bench_dem.SLICES_PER_ROUND
    one, two = bench_dem.paired_throughput(
        L, (1, 2), steps=70 * slices, n=400, rounds=1, raw=True, replicas=True
    )
    timed = seen[2:]  # after the warm-up of each count
    # per slice: 1 thread, 2 threads, the fixed split, then the jobs (on the serial kernel)
    order = [(1, True), (2, True), (2, False), (1, True)]
    assert len(timed) == 4 * slices
    for k in range(slices):
        assert timed[4 * k : 4 * k + 4] == (order if k % 2 == 0 else order[::-1])
    assert one["steps"] == two["steps"] == 70 * slices


def test_two_serial_kernels_at_once_give_the_bits_of_one_after_the_other():
    # the bench's two-job ceiling runs two serial kernels at once (the kernel releases the
    # GIL): they share no scratch, so each gives the bits it gives alone
    from shearband.bench.dem import replica_rounds

    alone = [_dense(seed=2), _dense(seed=3)]
    for s in alone:
        s.advance(600)
    together = [_dense(seed=2), _dense(seed=3)]
    rate = replica_rounds((together[0], together[1]), 600, 60.0)
    assert rate > 0
    for a, b in zip(alone, together):
        assert a.step == b.step == 600
        assert _same_state(a, b)
    # the same on a kept worker thread (the bench's rounds reuse one)
    from concurrent.futures import ThreadPoolExecutor

    pooled = [_dense(seed=2), _dense(seed=3)]
    with ThreadPoolExecutor(max_workers=1) as pool:
        for _ in range(2):
            assert replica_rounds((pooled[0], pooled[1]), 300, 60.0, pool) > 0
    for a, b in zip(alone, pooled):
        assert b.step == 600
        assert _same_state(a, b)


def test_bench_names_the_size_from_which_the_parallel_kernel_paid():
    from shearband.bench.dem import parallel_pays_from

    def row(n, ratio, kernel="parallel", nu=0.18):
        return {"n": n, "threads": 2, "ratio": ratio, "kernel": kernel, "area_fraction": nu}

    one = [{"n": n, "threads": 1, "ratio": 1.0, "kernel": "serial"} for n in (8192, 32768)]
    paid = one + [row(8192, 0.9), row(16384, 1.1), row(32768, 1.4), row(32768, 1.2, nu=0.268)]
    assert parallel_pays_from(paid) == 16384
    assert parallel_pays_from(one + [row(8192, 1.2), row(32768, 0.95)]) is None
    assert parallel_pays_from(one + [row(8192, 1.5, kernel="serial")]) is None


def test_a_failing_second_thread_releases_the_first(monkeypatch):
    sim = _dense(seed=2)
    calls = []

    def broken(*args):
        if args[5] == 1:  # thread 1 fails before its first barrier
            calls.append(1)
            raise RuntimeError("thread 1 broke")
        return original(*args)

    original = team.team_steps
    monkeypatch.setattr(team, "team_steps", broken)
    _use(sim, team.advance_team)
    with pytest.raises(RuntimeError, match="thread 1 broke"):
        sim.advance(10)
    assert calls == [1]


@njit(cache=True)
def _write_through_view(a):
    v = sync.unmanaged(a)
    w = v[1:]  # a slice of the view: still the caller's memory
    w[0] = 7.0
    return v.shape[0], v.strides[0]


def test_an_unmanaged_view_is_the_callers_memory():
    # the kernels' views without reference counting must alias the caller's arrays exactly
    a = np.zeros(5)
    shape, stride = _write_through_view(a)
    assert (shape, stride) == (5, 8)
    assert a[1] == 7.0
    assert a.sum() == 7.0


@pytest.mark.parametrize("kernel", ["serial", "team"])
def test_the_kernels_hand_back_the_callers_pair_arrays(kernel):
    # the step loops work on views without reference counting; what they return to Python
    # must be the caller's own arrays (a view's memory would have no owner), unless grown
    sim = _dense(seed=8)
    sim.advance(20)
    args = (sim.particle_arrays(), sim._lists(), sim._step_parameters(), sim.step, 50)
    out = integrator.advance_serial(*args) if kernel == "serial" else team.advance_team(*args)
    assert out[0] == kernels.STATUS_OK
    assert out[3] is sim._pair_i
    assert out[4] is sim._pair_j

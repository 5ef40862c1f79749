"""The task farm returns every task's result in task order, locally and in this process."""

import os
import signal
import threading
import time

import pytest

from shearband.farm import default_workers, makespan, map_tasks, resolve_callable, start_order


def test_results_come_back_in_task_order_from_two_spawned_workers():
    tasks = [(k, 10) for k in range(5)]
    assert map_tasks("operator:add", tasks, workers=2, progress=False) == [10, 11, 12, 13, 14]


def test_one_worker_runs_in_this_process_and_resolves_module_function_names():
    seen = []
    assert map_tasks(lambda a: seen.append(a) or a * 2, [(1,), (2,)], workers=1) == [2, 4]
    assert seen == [1, 2]
    assert resolve_callable("math:sqrt")(9.0) == 3.0
    with pytest.raises(ValueError, match="module:function"):
        resolve_callable("nocolon")


def test_worker_counts_are_validated_and_capped_by_the_task_count():
    assert default_workers(3, 8) == 3
    assert default_workers(0) == 1
    with pytest.raises(ValueError, match="workers = 0"):
        default_workers(3, 0)


def test_costly_tasks_start_first_and_results_stay_in_task_order():
    seen = []
    tasks = [(1,), (2,), (3,)]
    out = map_tasks(lambda a: seen.append(a) or a * 2, tasks, workers=1, costs=[1.0, 5.0, 3.0])
    assert out == [2, 4, 6]
    assert seen == [2, 3, 1]  # most costly first
    assert map_tasks("operator:neg", tasks, workers=2, progress=False, costs=[1, 5, 3]) == [
        -1,
        -2,
        -3,
    ]
    with pytest.raises(ValueError, match="costs has 2 entries for 3 tasks"):
        map_tasks("operator:neg", tasks, workers=1, costs=[1, 2])


def test_makespan_is_the_end_of_the_last_task_started_on_the_first_free_worker():
    cpu = [3.0, 1.0, 1.0, 2.0, 5.0]
    order = start_order(len(cpu), cpu)
    assert order == [4, 0, 3, 1, 2]  # most costly first, ties in task order
    # worker A: 5; worker B: 3 + 2 = 5; then the two 1s: A 6, B 6
    assert makespan(cpu, 2, order) == 6.0
    # in task order: A 3, B 1 -> B 2 -> B 4 (the 2) -> A 8 (the 5)
    assert makespan(cpu, 2) == 8.0
    assert makespan(cpu, 1) == sum(cpu)
    assert makespan(cpu, 9) == 5.0
    assert makespan([], 2) == 0.0
    with pytest.raises(ValueError, match="workers = 0"):
        makespan(cpu, 0)
    with pytest.raises(ValueError, match="costs has 1 entries for 2 tasks"):
        start_order(2, [1.0])


def _spawned_workers() -> list[int]:
    from pathlib import Path

    from shearband.farm import _descendants

    out = []
    for pid in _descendants([os.getpid()]):
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes()
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if b"spawn_main" in cmd and state != "Z":
            out.append(pid)
    return out


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="lists the workers from /proc")
def test_sigterm_stops_the_farm_and_its_workers_at_once():
    from shearband.interrupts import Terminated, sigterm_raises

    timer = threading.Timer(3.0, os.kill, (os.getpid(), signal.SIGTERM))
    t0 = time.monotonic()
    with pytest.raises(Terminated), sigterm_raises() as log:  # noqa: PT012
        timer.start()
        map_tasks("time:sleep", [(60.0,)] * 4, workers=2, progress=False)
    timer.join()
    assert log.terminated
    assert time.monotonic() - t0 < 10.0  # not the 60 s of a task, nor 120 s of the queue
    assert _spawned_workers() == []

"""The task farm returns every task's result in task order, locally and in this process."""

import pytest

from shearband.farm import default_workers, map_tasks, resolve_callable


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

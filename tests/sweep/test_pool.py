"""The task farm returns every task's result in task order, locally and in this process."""

import pytest

from shearband.sweep import map_tasks
from shearband.sweep.pool import default_workers, resolve_callable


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

"""Sweeps: independent scene variants on the task farm (:mod:`shearband.farm`, a local
process pool or a Dask cluster; :func:`map_tasks` is re-exported here).
"""

from ..farm import map_tasks
from .runner import plot_sweep, run_sweep, write_table
from .variants import Variant, check_variants, expand_variants, parse_vary, resolve_key

__all__ = [
    "Variant",
    "check_variants",
    "expand_variants",
    "map_tasks",
    "parse_vary",
    "plot_sweep",
    "resolve_key",
    "run_sweep",
    "write_table",
]

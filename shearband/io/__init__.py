"""Files in and out: the one layer every other package reads and writes through.

* :mod:`.atomic` — atomic outputs (complete under their name, or not at all);
* :mod:`.jsonfile` — the package's one JSON convention (complex as ``[re, im]``, non-finite
  as ``null``);
* :mod:`.outputs` — output guards (no silent overwrite, never an output on an input);
* :mod:`.lock` — exclusive locks (one process per run directory).
"""

from .atomic import atomic_output, partial_name, write_text_atomic
from .jsonfile import dumps, read_json, to_jsonable, write_json
from .lock import ExclusiveLock, LockedError
from .outputs import OutputError, check_output, same_file

__all__ = [
    "ExclusiveLock",
    "LockedError",
    "OutputError",
    "atomic_output",
    "check_output",
    "dumps",
    "partial_name",
    "read_json",
    "same_file",
    "to_jsonable",
    "write_json",
    "write_text_atomic",
]

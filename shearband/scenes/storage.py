"""py-pde storage files of a run: every field result of a scene is one ``FileStorage``.

The package's one field writer (:mod:`shearband.io.fields`), under the names the stages
use: :func:`write_fields`, :func:`read_fields`, :func:`read_info`, :class:`FieldSeries` and
:data:`UNITS` (:data:`shearband.io.fields.UNIT_SYSTEM`).
"""

from __future__ import annotations

from ..io.fields import UNIT_SYSTEM as UNITS
from ..io.fields import FieldSeries, read_fields, read_info, write_fields

__all__ = ["UNITS", "FieldSeries", "read_fields", "read_info", "write_fields"]

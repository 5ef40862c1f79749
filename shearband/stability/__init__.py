"""The layering stability map of the DEM: planning, results, the ``stability-map`` command.

* :mod:`.plan` — modes per box, the cheaper estimator per mode, run lengths and CPU;
* :mod:`.results` — records with the theory beside them, the ``D_eff`` fits, the onsets;
* :mod:`.commands` — ``shearband stability-map``.

The measurement itself is :mod:`shearband.stability.measure` (theory-free) and
:mod:`shearband.modes.dispersion_fit`; the theory's side :mod:`shearband.compare.
stability_map`.
"""

from __future__ import annotations

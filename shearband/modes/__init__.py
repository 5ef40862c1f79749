r"""Hydrodynamic-mode spectroscopy of the DEM: a theory-free measurement of layering rates.

* :mod:`.series` — :class:`ModeSeries`, mode sums of the x-averaged densities (number,
  peculiar momenta, kinetic energy) of a run, recorded or from frames
  (:func:`read_mode_series`); the symmetric basis;
* :mod:`.fluctuation` — rates from steady-state time correlations (generator
  :math:`\log(C(\tau) C(0)^{-1})/\tau`, plateau, block bootstrap; :func:`fluctuation_spectrum`);
* :mod:`.seeded` — rates from seeded ensembles (damped exponentials/cosines fitted to the
  replica mean, jackknife errors; :func:`fit_seeded`);
* :mod:`.seed_sets` — independent seed sets of one point: rates with the replica scatter
  pooled over the sets, and their :math:`\chi^2` (:func:`~.seed_sets.pooled_set_rates`);
* :mod:`.power` — power of a seeded design before running it (noise power, Fisher errors,
  replicas for 5 sigma; the second-harmonic ratio);
* :mod:`.branches` — branch names by spectral structure;
* :mod:`.synthetic` — Ornstein-Uhlenbeck processes with a known generator (validation);
* :mod:`.ensemble` — the DEM runs (steady and seeded replicas) on the task farm;
* :mod:`.slow_rate` — the measured ``n = 1`` slow rate of a run, for reports;
* :mod:`.kelvin` — time correlations of sheared (Kelvin) mode sums.

Nothing here imports :mod:`shearband.theory` or :mod:`shearband.tdgl`: the comparison with
the theory is :mod:`shearband.compare` (:mod:`~shearband.compare.spectrum`,
:mod:`~shearband.compare.kelvin`, and the commands ``shearband spectrum`` and ``shearband
modes`` in :mod:`~shearband.compare.commands`).
"""

from __future__ import annotations

from .branches import name_branches
from .fluctuation import BranchEstimate, FluctuationResult, fluctuation_spectrum
from .seeded import SeededResult, fit_seeded
from .series import MODE_FIELDS, ModeSeries, frame_mode_sums, read_mode_series, symmetric_basis

__all__ = [
    "MODE_FIELDS",
    "BranchEstimate",
    "FluctuationResult",
    "ModeSeries",
    "SeededResult",
    "fit_seeded",
    "fluctuation_spectrum",
    "frame_mode_sums",
    "name_branches",
    "read_mode_series",
    "symmetric_basis",
]

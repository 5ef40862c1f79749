r"""py-pde trackers for TDGL runs: amplitude statistics and a stability guard.

The statistics tracker :class:`~.amplitude_statistics.AmplitudeStatisticsTracker` (a py-pde
:class:`~pde.trackers.DataTracker`) records mean :math:`\lvert A\rvert`, max :math:`\lvert A\rvert`,
:math:`\langle \lvert A\rvert ^2 \rangle`, the L2 norm, the dominant wavevector and, at requested
times, the ``zeta``-projection of Eq. (Abarbar) (the mean of ``A`` over ``xi``).  Its table is a
dict of numpy arrays (:attr:`~.amplitude_statistics.AmplitudeStatisticsTracker.table`) and can be
written as an HDF5 group next to a py-pde FileStorage
(:meth:`~.amplitude_statistics.AmplitudeStatisticsTracker.to_hdf5`).

:class:`GuardTracker` stops a run on NaN/inf, on :math:`\max \lvert A\rvert` above a bound, or on
grid-scale growth that the equation does not allow (see the class).  It raises a ``StopIteration``
subclass inside the run, so py-pde finalises trackers and storage normally, and
:meth:`HybridTDGLBase.solve <shearband.tdgl.pdes.HybridTDGLBase.solve>` then raises
:class:`TDGLInstabilityError` naming time, cause and a stable ``dt`` estimate.  py-pde hands
every tracker the state even after one of them stopped the run; ``solve`` therefore puts
the guards first and wraps every other tracker (:func:`arrange_trackers`): a tracker never
sees a state that failed a guard, and at its own interrupts the state is checked for
NaN/inf and the bound before it is handed on.  Storage written this way ends with the last
clean state (also kept as ``guard.last_clean_state``).

Layout: the statistics tracker is in :mod:`.amplitude_statistics`, the guard, its error
type, :func:`arrange_trackers` and the explicit stability limit in :mod:`.guard`; this
module re-exports their public names, so ``from shearband.tdgl.trackers import ...`` keeps
working.
"""

from __future__ import annotations

from .amplitude_statistics import AmplitudeStatisticsTracker
from .guard import (
    STABILITY_INTERVALS,
    GuardTracker,
    TDGLInstabilityError,
    arrange_trackers,
    explicit_stability_limit,
)

__all__ = [
    "STABILITY_INTERVALS",
    "AmplitudeStatisticsTracker",
    "GuardTracker",
    "TDGLInstabilityError",
    "arrange_trackers",
    "explicit_stability_limit",
]

"""Status codes and the layout of the small state arrays the DEM kernels share.

The advance kernels keep their bookkeeping between calls in two small arrays owned by the
:class:`shearband.dem.Simulation`: ``meta`` (int64, indices ``META_*``) and ``fmeta``
(float64, indices ``FMETA_*``).  Plain module constants, so numba folds them into the
compiled code.
"""

from __future__ import annotations

#: Kernel status codes returned by the advance kernels and :func:`build_pair_list`.
STATUS_OK = 0
STATUS_LIST_FULL = 1
STATUS_NONFINITE = 2
STATUS_OVERLAP = 3

# indices into the int64 ``meta`` array kept between kernel calls
META_BUILD_STEP = 0  # step of the last neighbour-list build (-1: no valid list)
META_LAST_REORDER = 1  # step at which the last reorder happened (-1: none)
META_N_BUILDS = 2  # number of list builds (diagnostics)
META_FAIL_STEP = 3  # step at which a blow-up was detected
META_NPAIRS = 4  # number of listed pairs
META_SEG1 = 5  # end of the class-0 pairs (both disks below the split)
META_SEG2 = 6  # end of the class-1 pairs (both at or above it; the cross pairs follow)
META_SPLIT = 7  # the split index of the pair classes (.forces)
META_SIZE = 8

# indices into the float64 ``fmeta`` array
FMETA_VCAP = 0  # speed cap V_cap fixed at the last build (units U/2)
FMETA_BOUND = 1  # bound B on the non-affine displacement since the last build (units d)
FMETA_SIZE = 2

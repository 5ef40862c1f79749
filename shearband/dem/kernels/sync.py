"""Atomic loads and stores and a spinning barrier for numba code running on several threads.

The two-thread DEM kernel (:mod:`.team`) runs the whole step loop on two threads, which meet
at a barrier a few times a step.  A numba ``prange`` region costs 4-40 us to open (OpenMP or
the workqueue layer), more than a step of a few thousand disks; a barrier between two
running threads costs one cache-line round trip between the cores (well below 1 us).  numba
has no atomics, so the load and store are LLVM atomic instructions emitted through
:func:`numba.extending.intrinsic`; their acquire/release ordering makes every store a
thread made before it arrives at a barrier visible to the other thread after it leaves
(C++11 memory model, which LLVM implements on every target).

The barrier spins with the CPU's pause hint and, after :data:`SPIN_LIMIT` rounds, yields its
time slice (``sched_yield``), so that on a machine shared with other jobs a thread waiting
for a descheduled partner gives its core away instead of burning it.  A shared abort flag
ends every wait (the driver sets it when one thread raised), so a failing thread can never
leave the other spinning forever.
"""

from __future__ import annotations

import platform
import sys

from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import populate_array

#: Stride (int64 entries) between the slots of the sync array: one slot a 128-byte line pair.
SYNC_STRIDE: int = 16
#: Slot of the abort flag (nonzero: every barrier returns False).
SYNC_ABORT: int = 0
#: Spins with the pause hint before a waiting thread starts yielding its time slice.
SPIN_LIMIT: int = 4000

_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")
_POSIX = sys.platform != "win32"


def sync_size(nthreads: int) -> int:
    """Length of the int64 sync array for ``nthreads`` threads (abort flag + one slot each).

    Parameters
    ----------
    nthreads : int
        Threads that meet at the barrier.

    Returns
    -------
    int
    """
    return SYNC_STRIDE * (nthreads + 1)


def _element_pointer(context, builder, aryty, ary_value, index):
    ary = context.make_array(aryty)(context, builder, ary_value)
    return cgutils.get_item_pointer(context, builder, aryty, ary, [index])


@intrinsic
def load_acquire(typingctx, arr, index):
    """``arr[index]`` of a 1D int64 array as an atomic load with acquire ordering."""
    sig = types.int64(arr, index)

    def codegen(context, builder, signature, args):
        ptr = _element_pointer(context, builder, signature.args[0], args[0], args[1])
        return builder.load_atomic(ptr, ordering="acquire", align=8)

    return sig, codegen


@intrinsic
def store_release(typingctx, arr, index, value):
    """``arr[index] = value`` (1D int64 array) as an atomic store with release ordering."""
    sig = types.void(arr, index, value)

    def codegen(context, builder, signature, args):
        ptr = _element_pointer(context, builder, signature.args[0], args[0], args[1])
        v = context.cast(builder, args[2], signature.args[2], types.int64)
        builder.store_atomic(v, ptr, ordering="release", align=8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def cpu_relax(typingctx):
    """The spin-wait hint (x86 ``pause``; nothing elsewhere)."""
    sig = types.void()

    def codegen(context, builder, signature, args):
        if _X86:
            fnty = ir.FunctionType(ir.VoidType(), [])
            fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.x86.sse2.pause")
            builder.call(fn, [])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def yield_cpu(typingctx):
    """Give the time slice away (POSIX ``sched_yield``; nothing elsewhere)."""
    sig = types.void()

    def codegen(context, builder, signature, args):
        if _POSIX:
            fnty = ir.FunctionType(ir.IntType(32), [])
            fn = cgutils.get_or_insert_function(builder.module, fnty, "sched_yield")
            builder.call(fn, [])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def cycle_count(typingctx):
    """The CPU's cycle counter (``llvm.readcyclecounter``: the TSC on x86; 0 where none).

    For the team kernel's measure of each thread's work time (:mod:`.team`), which sets only
    how the work is split, never a result.
    """
    sig = types.int64()

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])

    return sig, codegen


@intrinsic
def unmanaged(typingctx, arr):
    """A view of ``arr`` (same data, shape, strides) that numba does not reference-count.

    numba counts the references of every array it passes around (a tuple built, a slice
    taken, a variable reassigned) with an atomic add on the array's memory record.  On an
    array both threads of a team use, every such add moves that record's cache line between
    the cores (~0.1-0.2 us each), dozens of times a step.  The view has no memory record, so
    its counting does nothing; the caller keeps the original alive (and hands the original,
    never the view, back to Python).
    """
    if not isinstance(arr, types.Array):
        return None
    sig = arr(arr)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        src = context.make_array(aryty)(context, builder, args[0])
        dst = context.make_array(signature.return_type)(context, builder)
        populate_array(
            dst, data=src.data, shape=src.shape, strides=src.strides, itemsize=src.itemsize,
            meminfo=None,
        )  # fmt: skip
        return dst._getvalue()

    return sig, codegen


@njit(cache=True, nogil=True)
def barrier(sync, tid, nthreads, generation):
    """Wait until all ``nthreads`` threads have arrived at barrier number ``generation``.

    Every thread calls the barriers in the same sequence with ``generation = 1, 2, ...``.
    Thread ``tid`` publishes its arrival (release store), then waits for every other slot to
    reach ``generation`` (acquire loads).

    Parameters
    ----------
    sync : ndarray of int64
        The shared array of :func:`sync_size` entries, zero at the start of a team call.
    tid, nthreads : int
        This thread's index and the team size.
    generation : int
        The barrier's number in the sequence (>= 1).

    Returns
    -------
    bool
        True, or False if the abort flag was raised while waiting.
    """
    store_release(sync, SYNC_STRIDE * (tid + 1), generation)
    for u in range(nthreads):
        if u == tid:
            continue
        spins = 0
        while load_acquire(sync, SYNC_STRIDE * (u + 1)) < generation:
            if load_acquire(sync, SYNC_ABORT) != 0:
                return False
            spins += 1
            if spins < SPIN_LIMIT:
                cpu_relax()
            else:
                yield_cpu()
    return load_acquire(sync, SYNC_ABORT) == 0


@njit(cache=True, nogil=True)
def raise_abort(sync):
    """Set the abort flag of ``sync`` (every waiting thread leaves its barrier).

    Parameters
    ----------
    sync : ndarray of int64
        The shared sync array.
    """
    store_release(sync, SYNC_ABORT, 1)

"""A shared counter that threads draw work from: dynamic scheduling of a ``prange``.

numba's ``prange`` splits its range into one contiguous block per thread.  The bodies
of a batch need very different numbers of integrator steps in a control interval (an
impact takes hundreds, a smooth stretch a few dozen), so with equal blocks one thread
waits for the other.  Instead, each thread takes the next body from a counter with an
atomic fetch-and-add until none is left: a thread is never idle while a body waits.
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def claim_next(typingctx, counter):
    """Atomically ``counter[0] += 1``; returns the value before (the claimed index)."""
    if not (isinstance(counter, types.Array) and counter.dtype == types.int64
            and counter.ndim == 1):
        return None

    def codegen(context, builder, signature, args):
        ary = context.make_array(counter)(context, builder, value=args[0])
        ptr = cgutils.get_item_pointer(context, builder, counter, ary,
                                       [context.get_constant(types.intp, 0)])
        one = context.get_constant(types.int64, 1)
        return builder.atomic_rmw("add", ptr, one, "monotonic")

    return types.int64(counter), codegen

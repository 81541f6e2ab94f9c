"""A shared counter that threads draw work from: dynamic scheduling of a ``prange``.

numba's ``prange`` splits its range into one contiguous block per thread.  The bodies
of a batch need very different numbers of integrator steps in a control interval (an
impact takes hundreds, a smooth stretch a few dozen), so with equal blocks one thread
waits for the other.  Instead, each thread takes the next body from a counter with an
atomic fetch-and-add until none is left: a thread is never idle while a body waits.

What holds up the end of a call is a long body claimed last.  So the bodies are claimed in
an order (:func:`claim_order`): those moving fastest toward the support first, since an
impact within the interval is what makes a body take many steps.  The order changes no
result: every body is advanced by the same code whichever thread or lane takes it.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from contractile_gym.physics.model import layout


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


@njit(cache=True, error_model="numpy", inline="always")
def claim_body(counter, order):
    """The next body of ``order`` (a permutation of the bodies); ``len(order)`` once all
    are claimed."""
    k = claim_next(counter)
    n = order.shape[0]
    return order[k] if k < n else n


def claim_order(state: np.ndarray, prm: np.ndarray) -> np.ndarray:
    """The bodies by their speed toward the support, fastest first (int64, a permutation;
    ties in body order).  With random actions a body's steps in a control interval follow
    its speed toward the support at the start (r = 0.42 crawl, 0.38 jump), not its steps
    in the interval before (r = -0.04); claimed this way, the lanes of two threads are busy
    in 78 % of their rounds at N = 64 instead of 63 %, against 85 % with the steps known
    beforehand (``benchmarks/lane_divergence.py --envs 64 --lanes 16``)."""
    toward = -(state[:, layout.V_X] * prm[:, layout.P_NX]
               + state[:, layout.V_Y] * prm[:, layout.P_NY])
    toward = np.where(np.isfinite(toward), toward, -np.inf)  # a bad body: last
    return np.argsort(-toward, kind="stable").astype(np.int64)

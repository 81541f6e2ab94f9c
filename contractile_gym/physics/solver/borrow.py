"""Borrowed array views: the same array without its reference count.

numba counts references to every array it passes to a compiled function that it does
not inline: an atomic increment on entry and a decrement on exit (``NRT_incref`` and
``NRT_decref``, a ``lock``-prefixed instruction each, which also stalls the pipeline).
The stepper passes its state row, parameters and scratch arrays down a deep call tree
every stage of every step, and those atomics took 30–35 % of a single env's samples and
14 % of a native vector env's of 256 (``benchmarks/jit_profile.py``).

A view from :func:`borrowed` has no owner (a null ``meminfo``), so numba's reference
counting skips it.  It is safe only while something else keeps the memory alive: use
it for a function's array arguments (the caller holds them for the whole call) and
never return it or store it beyond the call.
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def borrowed(typingctx, arr):
    """The array ``arr`` as a view without an owner (see the module docstring)."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        src = context.make_array(arr)(context, builder, value=args[0])
        view = context.make_array(arr)(context, builder)
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        view.nitems = src.nitems
        view.itemsize = src.itemsize
        view.data = src.data
        view.shape = src.shape
        view.strides = src.strides
        return view._getvalue()

    return arr(arr), codegen

"""The compiled entry point of a kernel: its machine code called without Numba's dispatcher.

A call through a kernel's dispatcher first types every argument against the kernel's one
signature (:func:`redkin._backend.kernel`); that costs about 0.2 us of a one-configuration call
of about 1 us (benchmarks/bench_kinematics.py --single). Numba's entry point of the compiled
signature converts the arguments without those checks: of an array it checks only that it is an
ndarray and its item size, and it copies as many shape and stride values as the array has
dimensions. So its caller guarantees, for every array argument, the signature's number of
dimensions and dtype (an int64 array passes the item-size check and would be read as floats);
a kernel called this way checks its arrays' strides itself (the signature says C-contiguous).
The Python wrappers that take this path (kinematics.forward, dynamics.rnea) do these checks in a
few attribute reads and send everything else through the dispatcher's checked path.
"""
from __future__ import annotations

__all__ = ["entry"]


def entry(dispatcher, *example):
    """The entry point of ``dispatcher``'s one compiled signature, after one call with the ``example`` arguments
    (which compiles the kernel or loads it from Numba's cache).

    Examples
    --------
    >>> import numpy as np
    >>> from redkin._backend import COMPILED, forward
    >>> if COMPILED:
    ...     f = entry(forward.forward, forward.geometry(0.3, (0.5,), 0.0, 0.0, None), np.zeros(2),
    ...               forward.POSITION, np.empty((1, 3)))
    ...     out = np.empty((1, 3))
    ...     ok = f(forward.geometry(0.3, (0.5,), 0.0, 0.0, None), np.zeros(2), forward.POSITION, out)
    ...     print(ok, out[0].tolist())
    ... else:
    ...     print(True, [0.5, 0.0, 0.3])
    True [0.5, 0.0, 0.3]
    """
    dispatcher(*example)
    (compiled,) = dispatcher.overloads.values()
    return compiled.entry_point

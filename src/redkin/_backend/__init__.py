"""The compiled kernels and their NumPy twins, behind ONE switch.

Numba compiles the kernels when it is installed (the ``fast`` extra) and the
environment variable ``REDKIN_NO_NUMBA`` is not set; otherwise every caller
uses the pure NumPy twin of each kernel. :data:`NUMBA` is the module (or None)
and every kernel module reads it, so the choice is made here once. The tests check that both backends give the same answers.

Every kernel called from Python is declared with :func:`kernel`: ONE signature (C-contiguous
arrays of one dtype each; the Python wrappers normalise their inputs to it), compiled on the
first call or loaded from Numba's on-disk cache, never again for another layout. :data:`KERNELS`
lists them, so that ``redkin compile`` fills the cache once for every later process.
"""
from __future__ import annotations

import os
import threading
import types
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

__all__ = ["NUMBA", "COMPILED", "KERNELS", "kernel", "signature", "renamed", "in_threads"]

NUMBA: Any = None                  # the numba module, or None without it
if not os.environ.get("REDKIN_NO_NUMBA"):
    try:
        import numba as NUMBA
    except ImportError:  # pragma: no cover - exercised where numba is absent
        NUMBA = None

#: True when the kernels are compiled (Numba present and not switched off).
COMPILED = NUMBA is not None

#: (name, dispatcher, signature) of every kernel declared with :func:`kernel`, in the order declared.
KERNELS: list = []


def signature(spec):
    """The Numba argument types of ``spec``: one space-separated token per argument.

    A token is a NumPy dtype character (``d`` float64, ``q`` int64, ``B`` uint8, ``H`` uint16,
    ``?`` bool), then, for an array, its number of dimensions (C-contiguous) and ``w`` if the
    kernel writes it. An array the kernel only reads is typed read-only, so writable and
    read-only arrays both match it; a scalar alone is a scalar.

    Example: ``signature("d2 d B1w")`` is (readonly array(float64, 2d, C), float64,
    array(uint8, 1d, C)) (Numba only; tests/_backend/test_kernels.py checks it).
    """
    out = []
    for tok in spec.split():
        dtype, rest = tok[0], tok[1:]
        scalar = NUMBA.from_dtype(np.dtype(dtype))
        if not rest:
            out.append(scalar)
            continue
        ndim = int(rest.rstrip("w"))
        out.append(NUMBA.types.Array(scalar, ndim, "C", readonly=not rest.endswith("w")))
    return tuple(out)


def renamed(func, name):
    """A copy of the Python function ``func`` named ``name``: Numba compiles and caches it apart from ``func``
    (its cache entry is keyed by the name), for a second build of one function with other options."""
    func = types.FunctionType(func.__code__, func.__globals__, name, func.__defaults__, func.__closure__)
    func.__qualname__ = name
    return func


def kernel(spec, name=None, **options):
    """Decorator: ``func`` compiled with ``numba.njit(**options)`` for the ONE signature ``spec``.

    ``spec`` as for :func:`signature`. The signature is compiled (or loaded from the cache, with
    ``cache=True``) on the first call, and compilation is then switched off: an argument of
    another layout or dtype raises Numba's TypeError instead of compiling a new version, so every
    caller normalises (``np.ascontiguousarray``) and every process compiles each kernel once. A kernel
    that another kernel calls is compiled for ``spec`` too (the caller's arguments are converted to it).
    ``name``: compile a renamed copy of ``func`` (its own dispatcher and cache entry), for a
    second build of one function (its parallel or single-branch version). Kernels that other
    kernels call are plain ``numba.njit``: Numba compiles them inside their callers.
    """
    def wrap(func):
        if name is not None:
            func = renamed(func, name)
        disp = NUMBA.njit(**options)(func)
        sig = signature(spec)

        def first_call(*args, **kws):   # Numba's hook for a call that matches no compiled version
            with NUMBA.core.compiler_lock.global_compiler_lock:     # (one thread compiles, in_threads' others wait)
                if disp._can_compile:
                    disp.compile(sig)
                    disp.disable_compile()
            return disp                  # called again with the arguments: they match sig, or TypeError

        call_template = disp.get_call_template

        def typed_call(args, kws):       # Numba's hook for a call from another kernel: sig too, not the caller's
            if disp._can_compile:        # types (a literal 0 for an int64 would make a second version)
                first_call()
            return call_template(args, kws)

        disp._compile_for_args = first_call
        disp.get_call_template = typed_call
        KERNELS.append((f"{func.__module__.rsplit('.', 1)[-1]}.{func.__qualname__}", disp, sig))
        return disp
    return wrap


_pool: list = [None, None]          # (the thread pool of in_threads, the process id that made it)
_pool_lock = threading.Lock()


def in_threads(func, n, *args):
    """``func(*args, a, b)`` for the ranges a <= i < b that split ``range(n)`` into equal parts, one per thread (Numba's
    thread count, :func:`numba.get_num_threads`), side by side: this thread runs the first, a pool the others.

    ``func`` is a serial ``nogil`` kernel over the targets a <= i < b, so a batch runs in threads without a second,
    ``parallel=True`` build of the kernel (the parfor passes and a second LLVM build of every callee: seconds of
    ``redkin compile``); the parts are the static split Numba's workqueue gives a prange. The same numbers: each
    target's result does not depend on the range it is computed in.
    Example: ``in_threads(kernel, len(P), P, out)`` calls ``kernel(P, out, 0, len(P) // 2)`` and, in another thread,
    ``kernel(P, out, len(P) // 2, len(P))`` on 2 threads.
    """
    t = max(1, min(NUMBA.get_num_threads(), n))
    bounds = [n * k // t for k in range(t + 1)]
    if t == 1:
        func(*args, 0, n)
        return
    with _pool_lock:                 # (a new pool in a forked child: the parent's threads are not in it)
        if _pool[1] != os.getpid() or _pool[0]._max_workers < t - 1:
            _pool[:] = [ThreadPoolExecutor(t - 1, thread_name_prefix="redkin"), os.getpid()]
        pool = _pool[0]
    parts = [pool.submit(func, *args, bounds[k], bounds[k + 1]) for k in range(1, t)]
    try:
        func(*args, bounds[0], bounds[1])
    finally:                         # (every part done before the caller sees its arrays, or an error)
        for part in parts:
            part.result()

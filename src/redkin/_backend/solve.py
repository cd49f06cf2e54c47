"""Which IK kernel solves an arm: the choice is made here, once, from the packed geometry.

Arms of three planar links run the lean kernel :mod:`redkin._backend.ik` (one redundant angle
eps, uint8 status, a single-target call, results written into the caller's buffers); every other
n runs the general kernel :mod:`redkin._backend.nlink`, which gives the same numbers for n = 3
(the tests compare the two). :func:`redkin.kinematics.ik_all` calls :func:`solve` (and
:func:`single`) for every n and never asks n itself.
"""
from __future__ import annotations

import numpy as np

from . import ik as K
from . import nlink as NK
from .entry import entry

__all__ = ["lean", "solve", "solve_one", "single", "general"]


def lean(geo) -> bool:
    """True where the lean n = 3 kernel solves the arm of packed geometry ``geo`` (``arm.packed``)."""
    return NK.n_of(geo) == 3


def solve(geo, P, PHI, H1, H2, branch=None, out=None):
    """Joints and status of the four branches, (N, 4, 1 + n) and (N, 4), or of one (``branch`` 0-3), (N, 1 + n), (N,).

    P (N, 3) targets (m); PHI (N, n - 2) the absolute angles of links 3..n (rad; eps for n = 3),
    H1, H2 (N,) the free-joint hints (rad), every angle within +-2^20 rad. ``out``: buffers as
    from :func:`redkin._backend.ik.buffers`, which only the lean kernel writes into (ValueError
    for another n). Status is uint8 from the lean kernel, uint16 from the general one.
    """
    if lean(geo):
        return K.solve(geo, P, PHI[:, 0], H1, H2, branch, out)
    if out is not None:
        raise ValueError(f"out= is for arms of 3 links; this arm has {NK.n_of(geo)}")
    return general(geo, P, PHI, H1, H2, branch)


def general(geo, P, PHI, H1, H2, branch=None, backend=None):
    """The general n-link kernel for any n, n = 3 included (:func:`redkin._backend.nlink.solve_n`).

    Takes the arrays of :func:`solve` in any layout (they are made contiguous, the layout the
    compiled kernel is cached for); ``backend="numpy"`` forces the NumPy twin.
    """
    c = np.ascontiguousarray
    return NK.solve_n(geo, c(P), c(PHI), c(H1), c(H2), branch, backend)


def single(geo):
    """The single-target call of the arm of packed geometry ``geo`` (``arm.packed``), or None where no single-target
    kernel serves this arm (n != 3, or no compiled kernels): :func:`solve` then.

    The call, ``(geo, x, y, z, e, h1, h2, sel) -> (Q, ST, OK)``, takes one target of plain floats (eps and the
    hints within +-2^20 rad) and gives all four branches (``sel`` -1: Q (4, 4), ST and OK (4,)) or branch
    ``sel`` (0-3: Q (4,), ST and OK ()), new arrays. It runs the kernel by its entry point (no dispatcher:
    :func:`redkin._backend.entry.entry`), whose array arguments it makes itself, with ``geo`` this geometry
    (float64, one contiguous dimension: checked here once); callers keep the call with the arm (one call per arm).
    """
    global _ik_one
    if K.ik_serial is None or not lean(geo) or geo.dtype != np.float64 or geo.ndim != 1 \
            or not geo.flags.c_contiguous:
        return None
    if _ik_one is None:
        _ik_one = entry(K.ik_one, 0.5, 0.0, 0.5, 0.0, 0.0, 0.0, np.ascontiguousarray(geo, dtype=float), -1,
                        np.empty((4, 4)), np.empty(4, np.uint8), np.empty(4, np.bool_))
    return _one_lean


def _one_lean(geo, x, y, z, e, h1, h2, sel):
    """:func:`single`'s call for an arm of three links."""
    if sel < 0:
        Q, ST, OK = _empty((4, 4)), _empty(4, _U8), _empty(4, _BOOL)
        _ik_one(x, y, z, e, h1, h2, geo, -1, Q, ST, OK)
        return Q, ST, OK
    Q, ST, OK = _empty((1, 4)), _empty(1, _U8), _empty(1, _BOOL)   # one compiled signature: (1, 4), (1,), (1,)
    _ik_one(x, y, z, e, h1, h2, geo, sel, Q, ST, OK)
    Q.shape, ST.shape, OK.shape = (4,), (), ()        # one branch: (4,), (), () (the arrays are new: set in place)
    return Q, ST, OK


_ik_one = None                      # the single-target kernel's entry point, once compiled
_empty, _U8, _BOOL = np.empty, np.uint8, np.bool_


def _solve_one(geo, x, y, z, e, h1, h2, sel):
    """One target of plain floats: (Q, ST, OK) of all four branches (``sel`` -1) or of branch ``sel``, or None.

    None where no single-target kernel serves this arm (n != 3): call :func:`solve` then.
    """
    call = single(geo)
    return None if call is None else call(geo, x, y, z, e, h1, h2, sel)


#: The single-target call, or None without the compiled kernels (the NumPy twin has no such call).
solve_one = _solve_one if K.ik_serial is not None else None

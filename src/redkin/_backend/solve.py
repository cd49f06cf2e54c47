"""Which IK kernel solves an arm: the choice is made here, once, from the packed geometry.

Arms of three planar links run the lean kernel :mod:`redkin._backend.ik` (one redundant angle
eps, uint8 status, a single-target call, results written into the caller's buffers); every other
n runs the general kernel :mod:`redkin._backend.nlink`, which gives the same numbers for n = 3
(the tests compare the two). :func:`redkin.kinematics.ik_all` calls :func:`solve` (and
:data:`solve_one`) for every n and never asks n itself.
"""
from __future__ import annotations

import numpy as np

from . import ik as K
from . import nlink as NK

__all__ = ["lean", "solve", "solve_one", "general"]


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


def _solve_one(geo, x, y, z, e, h1, h2, sel):
    """One target of plain floats: (Q, ST, OK) of all four branches (``sel`` -1) or of branch ``sel``, or None.

    None where no single-target kernel serves this arm (n != 3): call :func:`solve` then.
    """
    if NK.n_of(geo) != 3:
        return None
    k = 4 if sel < 0 else 1                          # one compiled signature: (k, 4), (k,), (k,) for both calls
    Q, ST, OK = np.empty((k, 4)), np.empty(k, np.uint8), np.empty(k, np.bool_)
    K.ik_one(x, y, z, e, h1, h2, geo, sel, Q, ST, OK)
    if sel >= 0:                                     # one branch: (4,), (), () (the arrays are new: set in place)
        Q.shape, ST.shape, OK.shape = (4,), (), ()
    return Q, ST, OK


#: The single-target call, or None without the compiled kernels (the NumPy twin has no such call).
solve_one = _solve_one if K.ik_serial is not None else None

"""Forward kinematics kernel: end point, end frame and position Jacobian of configurations, one loop, any n.

:func:`forward_kernel` evaluates, per configuration, the chain sums of eqs. (12)-(15) and (40)-(42)
(``phi_k = q2 + ... + q_{k+1}`` summed left to right, ``m = sum l_k cos phi_k``, ``n = sum l_k
sin phi_k`` in link order), the end point ``Rz(q1) (a + m, d, l1 + n)`` (eq. 12 with the
offsets), the frame of eq. (11) and the Jacobian of eq. (17) (reversed partial sums), then
applies the base transform T. It serves one configuration and a batch alike (one compiled
signature: flat arrays), so that :func:`redkin.kinematics.position`, :func:`~redkin.kinematics.fk`
and :func:`~redkin.kinematics.jacobian` of one configuration cost one compiled call and the
allocation of the result.

Its NumPy twin is the array code of :mod:`redkin.kinematics.forward` (the path without Numba);
tests/_backend/test_forward_kernel.py checks that both agree, and tests/kinematics checks both
against the D-H transform product and finite differences.
"""
from __future__ import annotations

import math

import numpy as np

from . import NUMBA, kernel
from .entry import entry

__all__ = ["forward", "direct", "geometry", "POSITION", "FRAME", "JACOBIAN", "BOUND", "HEADER"]

#: ``what`` of :func:`forward_kernel`: the end point (3 values per configuration), the end frame (16: the
#: 4 x 4 transform row by row), the position Jacobian (3 (1 + n): 3 rows of 1 + n).
POSITION, FRAME, JACOBIAN = 0, 1, 2
#: Joint angles beyond this magnitude (rad; 2^20, :data:`redkin._numeric.WRAP_FAST_BOUND`) are refused by the
#: kernel (it returns False): the caller reduces them exactly (or raises for NaN and infinity) and calls again.
BOUND = 1048576.0


#: The geometry array's header: n, l1, d, a, 1.0 with a base transform (else 0.0), the base transform's first
#: three rows (12 values, zeros without one); the link lengths l2 .. l_{n+1} follow.
HEADER = 17


def geometry(base_height, links, lateral_offset, radial_offset, base_transform):
    """The kernel's geometry array (:data:`HEADER` + n values, m) of an arm (``base_transform`` (4, 4) or None).

    Writable on purpose, for the caller to keep private: Numba's dispatcher types a read-only array
    argument by a slower path (about 40-80 ns a call); the kernel only reads it.
    """
    T = np.zeros(12) if base_transform is None else np.asarray(base_transform, dtype=float)[:3].ravel()
    return np.concatenate([[len(links), base_height, lateral_offset, radial_offset, base_transform is not None], T,
                           links]).astype(float)


def _transform(g, x, y, z, translate):
    """``R (x, y, z) (+ t)`` for the base transform of ``g``: rows summed ``((r0 x + r1 y) + r2 z) + t``."""
    if translate:
        return (((g[5] * x + g[6] * y) + g[7] * z) + g[8], ((g[9] * x + g[10] * y) + g[11] * z) + g[12],
                ((g[13] * x + g[14] * y) + g[15] * z) + g[16])
    return (g[5] * x + g[6] * y) + g[7] * z, (g[9] * x + g[10] * y) + g[11] * z, (g[13] * x + g[14] * y) + g[15] * z


def forward_kernel(g, q, what, results):
    """Rows of ``out`` for the configurations ``q``; False (nothing written) where the sizes do not match or some
    |q_j| > :data:`BOUND` or NaN.

    g : the arm's :func:`geometry` (m).
    q : (N (1 + n),) the configurations row after row (rad).
    what : :data:`POSITION`, :data:`FRAME` or :data:`JACOBIAN`.
    results : (R, C) float64 C-contiguous, R C = N w, w = 3, 16 or 3 (1 + n): the results row after row (m, m/rad),
        e.g. (N, 3) points, (4 N, 4) frames, (3 N, 1 + n) Jacobians (two dimensions: one configuration's frame
        or Jacobian is the array itself, no reshape).
    """
    n = int(g[0])
    nj = n + 1
    l1, d, a = g[1], g[2], g[3]
    base = g[4] != 0.0
    w = 3 if what == POSITION else 16 if what == FRAME else 3 * nj
    N = q.shape[0] // nj
    out = results.reshape(results.size)                 # (a view)
    if N * nj != q.shape[0] or N * w != out.shape[0] or (N > 0 and q.strides[0] != 8):
        return False                                    # (strides: a view through the entry point of direct())
    for i in range(q.shape[0]):
        if not abs(q[i]) <= BOUND:                      # NaN fails too
            return False
    for i in range(N):
        r, o = i * nj, i * w
        phi = m = nn = s = 0.0
        c = 1.0
        for j in range(n):
            phi += q[r + 1 + j]
            c, s = math.cos(phi), math.sin(phi)
            lj = g[HEADER + j]
            m += lj * c
            nn += lj * s
            if what == JACOBIAN:                        # the terms of the partial sums, in place
                out[o + 1 + j] = lj * s
                out[o + 2 * nj + 1 + j] = lj * c
        c1, s1 = math.cos(q[r]), math.sin(q[r])
        m = m + a
        x, y, z = m * c1 - d * s1, m * s1 + d * c1, l1 + nn
        if what == POSITION:
            if base:
                x, y, z = _transform(g, x, y, z, True)
            out[o], out[o + 1], out[o + 2] = x, y, z
        elif what == FRAME:                             # columns x5, y5, z5 (eq. 11) and the point
            X = (c1 * c, s1 * c, s)
            Y = (-c1 * s, -s1 * s, c)
            Z = (s1, -c1, 0.0)
            if base:
                X = _transform(g, X[0], X[1], X[2], False)
                Y = _transform(g, Y[0], Y[1], Y[2], False)
                Z = _transform(g, Z[0], Z[1], Z[2], False)
                x, y, z = _transform(g, x, y, z, True)
            out[o], out[o + 1], out[o + 2], out[o + 3] = X[0], Y[0], Z[0], x
            out[o + 4], out[o + 5], out[o + 6], out[o + 7] = X[1], Y[1], Z[1], y
            out[o + 8], out[o + 9], out[o + 10], out[o + 11] = X[2], Y[2], Z[2], z
            out[o + 12], out[o + 13], out[o + 14], out[o + 15] = 0.0, 0.0, 0.0, 1.0
        else:                                           # eq. (17): column 1 = z x p, then dp/dq_j for j >= 2
            out[o], out[o + nj], out[o + 2 * nj] = -m * s1 - d * c1, m * c1 - d * s1, 0.0
            am = an = 0.0
            for j in range(n - 1, -1, -1):
                am -= out[o + 1 + j]
                an += out[o + 2 * nj + 1 + j]
                out[o + 1 + j], out[o + nj + 1 + j], out[o + 2 * nj + 1 + j] = c1 * am, s1 * am, an
            if base:
                for j in range(nj):
                    out[o + j], out[o + nj + j], out[o + 2 * nj + j] = _transform(
                        g, out[o + j], out[o + nj + j], out[o + 2 * nj + j], False)
    return True


#: The compiled kernel, or None without Numba (the callers then run the NumPy code of kinematics.forward).
forward = None
if NUMBA is not None:
    _jit = dict(cache=True, error_model="numpy", nogil=True, forceinline=False)
    _transform = NUMBA.njit(**_jit)(_transform)
    forward = kernel("d1 d1 q d2w", **_jit)(forward_kernel)



def direct():
    """:data:`forward` called by its entry point (:func:`redkin._backend.entry.entry`: no dispatcher, about 0.2 us
    less a call), for a caller that passes ``g`` an arm's :func:`geometry`, ``q`` an ndarray of dtype float64 and
    one dimension (any strides: the kernel returns False for a stride other than 8 bytes) and ``results`` a new
    float64 array of two dimensions. Compiles the kernel (or loads it from Numba's cache) first.
    """
    return entry(forward, geometry(0.0, (1.0,), 0.0, 0.0, None), np.zeros(2), POSITION, np.empty((1, 3)))

"""Recursive Newton-Euler inverse dynamics of a yaw + n-parallel-pitch chain, compiled with Numba when present.

The chain: body 0 turns about the base z axis (q1); pitch body k = 1..n turns
about its local -y axis (a positive angle raises the link), its origin at
``(0, 0, h)`` in body 0 (k = 1) or ``(l_{k-1}, 0, 0)`` in body k - 1. Every
body frame coincides with the base frame at q = 0 (redkin.models.inertia).

Vectors are tuples ``(x, y, z)`` of floats (the kernel) or of (N,) arrays (the
NumPy twin): the same helper functions serve both. :func:`rnea_kernel` is one
loop over samples writing tau (N, n + 1); :func:`rnea_numpy` its twin on whole
arrays. The rotations are written out (yaw: about z; pitch: about -y), so a
sample costs about 60 (n + 1) multiply-adds and two sin/cos per body.

Packed parameters (``params``, (B, 13) float64, B = n + 1 bodies): per body
``mass, cx, cy, cz, ixx, iyy, izz, ixy, ixz, iyz, px, py, pz`` (kg, m, kg m^2,
the inertia about the centre of mass; ``p`` the body origin in its parent's frame).

Gravity ``g`` is a vector (3,) in the base frame O: the acceleration the base is given
upwards (m/s^2), ``-gravity``; ``(0, 0, 9.81)`` for a vertical yaw axis, ``R^T (0, 0, 9.81)``
for a base transform of rotation R (a tilted yaw axis), ``(0, 0, 0)`` without gravity.
"""
from __future__ import annotations

import math
import types

import numpy as np

from . import NUMBA, in_threads, kernel
from .entry import entry

__all__ = ["rnea", "rnea_numpy", "rnea_kernel", "direct", "SMALL"]

#: Below this many samples the serial kernel runs (no thread start-up).
SMALL = 4096


def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


def _inertia_mul(P, k, w0, w1, w2):
    ixx, iyy, izz, ixy, ixz, iyz = P[k, 4], P[k, 5], P[k, 6], P[k, 7], P[k, 8], P[k, 9]
    return ixx * w0 + ixy * w1 + ixz * w2, ixy * w0 + iyy * w1 + iyz * w2, ixz * w0 + iyz * w1 + izz * w2


def _rot_t(yaw, c, s, v0, v1, v2):
    """R^T v: a parent-frame vector in the child frame (yaw: R = Rz(q); pitch: R = Ry(-q))."""
    if yaw:
        return c * v0 + s * v1, -s * v0 + c * v1, v2
    return c * v0 + s * v2, v1, -s * v0 + c * v2


def _rot(yaw, c, s, v0, v1, v2):
    """R v: a child-frame vector in the parent frame."""
    if yaw:
        return c * v0 - s * v1, s * v0 + c * v1, v2
    return c * v0 - s * v2, v1, s * v0 + c * v2


def _body_forward(P, k, c, s, qd, qdd, w0, w1, w2, d0, d1, d2, a0, a1, a2):
    """Velocity, angular acceleration, origin acceleration of body k from its parent's; force and moment."""
    yaw = k == 0
    px, py, pz = P[k, 10], P[k, 11], P[k, 12]
    # origin acceleration in the parent frame, then in the child frame
    t0, t1, t2 = _cross(w0, w1, w2, px, py, pz)
    u0, u1, u2 = _cross(w0, w1, w2, t0, t1, t2)
    v0, v1, v2 = _cross(d0, d1, d2, px, py, pz)
    a0, a1, a2 = _rot_t(yaw, c, s, a0 + v0 + u0, a1 + v1 + u1, a2 + v2 + u2)
    r0, r1, r2 = _rot_t(yaw, c, s, w0, w1, w2)
    e0, e1, e2 = _rot_t(yaw, c, s, d0, d1, d2)
    if yaw:                                   # axis z
        w0, w1, w2 = r0, r1, r2 + qd
        x0, x1, x2 = r1 * qd, -r0 * qd, 0.0 * qd   # (R^T w) x (z qd)
        d0, d1, d2 = e0 + x0, e1 + x1, e2 + qdd
    else:                                     # axis -y
        w0, w1, w2 = r0, r1 - qd, r2
        x0, x1, x2 = r2 * qd, 0.0 * qd, -r0 * qd   # (R^T w) x (-y qd)
        d0, d1, d2 = e0 + x0, e1 - qdd, e2 + x2
    cx, cy, cz = P[k, 1], P[k, 2], P[k, 3]
    m = P[k, 0]
    t0, t1, t2 = _cross(w0, w1, w2, cx, cy, cz)
    u0, u1, u2 = _cross(w0, w1, w2, t0, t1, t2)
    v0, v1, v2 = _cross(d0, d1, d2, cx, cy, cz)
    F0, F1, F2 = m * (a0 + v0 + u0), m * (a1 + v1 + u1), m * (a2 + v2 + u2)
    i0, i1, i2 = _inertia_mul(P, k, d0, d1, d2)
    j0, j1, j2 = _inertia_mul(P, k, w0, w1, w2)
    g0, g1, g2 = _cross(w0, w1, w2, j0, j1, j2)
    N0, N1, N2 = i0 + g0, i1 + g1, i2 + g2
    return w0, w1, w2, d0, d1, d2, a0, a1, a2, F0, F1, F2, N0, N1, N2


def _body_backward(P, k, F0, F1, F2, N0, N1, N2, f0, f1, f2, n0, n1, n2, cn, sn, has_child):
    """Force and moment body k's parent joint carries, from its own (F, N) and its child's (f, n) at child angle."""
    if has_child:
        f0, f1, f2 = _rot(False, cn, sn, f0, f1, f2)          # children of any body are pitch bodies
        n0, n1, n2 = _rot(False, cn, sn, n0, n1, n2)
        qx, qy, qz = P[k + 1, 10], P[k + 1, 11], P[k + 1, 12]
        t0, t1, t2 = _cross(qx, qy, qz, f0, f1, f2)
        n0, n1, n2 = n0 + t0, n1 + t1, n2 + t2
    cx, cy, cz = P[k, 1], P[k, 2], P[k, 3]
    t0, t1, t2 = _cross(cx, cy, cz, F0, F1, F2)
    return F0 + f0, F1 + f1, F2 + f2, N0 + n0 + t0, N1 + n1 + t1, N2 + n2 + t2


def rnea_kernel(P, g, q, qd, qdd, out):
    """tau into ``out``, one loop over samples: 1 when every tau is finite, 2 where some is not, 0 (nothing written)
    where the sizes do not match or an input is not contiguous.

    ``P`` (B, 13) the packed parameters; ``g`` (3,) the base's upward acceleration (m/s^2, = -gravity in O);
    q, qd, qdd and ``out`` flat, (N B,): the samples row after row (the layout of (N, B) C-contiguous arrays).
    A NaN or an infinity in the inputs gives a non-finite tau (the arithmetic propagates them).
    """
    B = P.shape[0]
    N = q.shape[0] // B
    if N * B != q.shape[0] or qd.shape[0] != q.shape[0] or qdd.shape[0] != q.shape[0] or out.shape[0] != q.shape[0]:
        return 0
    if N > 0 and (q.strides[0] != 8 or qd.strides[0] != 8 or qdd.strides[0] != 8):
        return 0                              # (a strided view through the entry point of direct())
    S = np.empty((B, 8))                      # per body: F, N, cos, sin
    g0, g1, g2 = g[0], g[1], g[2]
    finite = True
    for i in range(N):
        r = i * B
        w0 = w1 = w2 = d0 = d1 = d2 = 0.0
        a0, a1, a2 = g0, g1, g2
        for k in range(B):
            c, s = math.cos(q[r + k]), math.sin(q[r + k])
            (w0, w1, w2, d0, d1, d2, a0, a1, a2, F0, F1, F2, N0, N1, N2) = _body_forward(
                P, k, c, s, qd[r + k], qdd[r + k], w0, w1, w2, d0, d1, d2, a0, a1, a2)
            S[k, 0], S[k, 1], S[k, 2], S[k, 3], S[k, 4], S[k, 5], S[k, 6], S[k, 7] = F0, F1, F2, N0, N1, N2, c, s
        f0 = f1 = f2 = n0 = n1 = n2 = 0.0
        for k in range(B - 1, -1, -1):
            has = k < B - 1
            cn, sn = (S[k + 1, 6], S[k + 1, 7]) if has else (1.0, 0.0)
            f0, f1, f2, n0, n1, n2 = _body_backward(P, k, S[k, 0], S[k, 1], S[k, 2], S[k, 3], S[k, 4], S[k, 5],
                                                    f0, f1, f2, n0, n1, n2, cn, sn, has)
            t = n2 if k == 0 else -n1
            out[r + k] = t
            finite = finite and t - t == 0.0
    return 1 if finite else 2


def _rnea_range(P, g, q, qd, qdd, out, a, b):
    """:func:`rnea_kernel` on the samples a <= i < b of the flat arrays (B values a sample): one part of a large
    batch that :func:`redkin._backend.in_threads` runs beside the others (the serial ``nogil`` kernel: no
    ``parallel=True`` build to compile)."""
    B = P.shape[0]
    rnea_kernel(P, g, q[a * B:b * B], qd[a * B:b * B], qdd[a * B:b * B], out[a * B:b * B])


def rnea_numpy(P, g, q, qd, qdd):
    """Pure NumPy twin of :func:`rnea_kernel`: tau (N, B) from q, qd, qdd (N, B)."""
    N, B = q.shape
    z = np.zeros(N)
    w0 = w1 = w2 = d0 = d1 = d2 = z
    a0, a1, a2 = (np.full(N, float(v)) for v in g)
    C, Sn = np.cos(q), np.sin(q)
    store = []
    for k in range(B):
        (w0, w1, w2, d0, d1, d2, a0, a1, a2, F0, F1, F2, N0, N1, N2) = _PYTHON["_body_forward"](
            P, k, C[:, k], Sn[:, k], qd[:, k], qdd[:, k], w0, w1, w2, d0, d1, d2, a0, a1, a2)
        store.append((F0, F1, F2, N0, N1, N2))
    out = np.empty((N, B))
    f0 = f1 = f2 = n0 = n1 = n2 = z
    for k in range(B - 1, -1, -1):
        has = k < B - 1
        cn, sn = (C[:, k + 1], Sn[:, k + 1]) if has else (1.0, 0.0)
        f0, f1, f2, n0, n1, n2 = _PYTHON["_body_backward"](P, k, *store[k], f0, f1, f2, n0, n1, n2, cn, sn, has)
        out[:, k] = n2 if k == 0 else -n1
    return out


#: The twin's own (Python) helpers: the block below rebinds the module's names to compiled versions, which the
#: twin would otherwise call with arrays (compiling array versions of them at its first call, ~16 s of CPU).
_PYTHON = {name: globals()[name] for name in ("_cross", "_inertia_mul", "_rot_t", "_rot")}
_PYTHON.update({f.__name__: types.FunctionType(f.__code__, {**globals(), **_PYTHON}, f.__name__)
                for f in (_body_forward, _body_backward)})

rnea_serial = None
if NUMBA is not None:
    _jit = dict(cache=True, nogil=True, error_model="numpy", forceinline=False)
    _cross = NUMBA.njit(inline="always", **_jit)(_cross)
    _inertia_mul = NUMBA.njit(inline="always", **_jit)(_inertia_mul)
    _rot_t = NUMBA.njit(inline="always", **_jit)(_rot_t)
    _rot = NUMBA.njit(inline="always", **_jit)(_rot)
    _body_forward = NUMBA.njit(inline="always", **_jit)(_body_forward)
    _body_backward = NUMBA.njit(inline="always", **_jit)(_body_backward)
    rnea_serial = rnea_kernel = kernel("d2 d1 d1 d1 d1 d1w", **_jit)(rnea_kernel)


def rnea(P, g, q, qd, qdd, out=None):
    """tau (N, B) (N m): the compiled kernel (serial for small batches; a large one in parts side by side in threads) or the twin.

    ``P`` packed parameters (B, 13), ``g`` (3,) the base's upward acceleration (m/s^2, -gravity in O:
    (0, 0, 9.81) for a vertical yaw axis), both C-contiguous float64 (a DynamicsModel's), ``q``, ``qd``, ``qdd``
    float64 (N, B) (made C-contiguous: the kernels' flat layout); ``out`` an optional C-contiguous (N, B) float64
    array to write. ValueError where the sizes differ.
    """
    c = np.ascontiguousarray                                 # the kernels' one layout (no copy if already so)
    q, qd, qdd = c(q, dtype=float), c(qd, dtype=float), c(qdd, dtype=float)
    if q.ndim != 2 or q.shape[1] != P.shape[0]:
        raise ValueError(f"q must have shape (N, {P.shape[0]}), got {q.shape}")
    if rnea_serial is None:
        r = rnea_numpy(P, g, q, qd, qdd)
        if out is not None:
            out[...] = r
            return out
        return r
    if out is None:
        out = np.empty(q.shape)
    elif not out.flags.c_contiguous:                         # (its flat view would be a copy, not written back)
        raise ValueError("out must be a C-contiguous float64 array")
    flat = q.ravel(), qd.ravel(), qdd.ravel(), out.ravel()   # the kernels' flat arrays (views: contiguous)
    if q.shape[0] > SMALL and qd.size == qdd.size == out.size == q.size:
        in_threads(_rnea_range, q.shape[0], P, g, *flat)
    elif not rnea_serial(P, g, *flat):                       # 0: the sizes differ (nothing written)
        raise ValueError(f"q, qd, qdd and out must have one shape (N, {P.shape[0]}), got {q.shape}, {qd.shape}, "
                         f"{qdd.shape}, {out.shape}")
    return out


def direct():
    """:data:`rnea_serial` called by its entry point (:func:`redkin._backend.entry.entry`: no dispatcher), for a
    caller that passes ``P`` and ``g`` of a DynamicsModel (float64 (B, 13) and (3,)), q, qd, qdd ndarrays of dtype
    float64 and one dimension (any strides: the kernel returns False for a stride other than 8 bytes) and
    ``out`` a new float64 array. Compiles the kernel (or loads it from Numba's cache) first.
    """
    z = np.zeros(1)
    return entry(rnea_serial, np.zeros((1, 13)), np.zeros(3), z, z, z, np.empty(1))

"""Compiled self-clearance kernel of an arm of any n links, from q (for :mod:`redkin.obstacles.selfcollision`).

:func:`self_clearances_q` computes, per configuration q (1 + n,) (rad), the chain's
collision segments (the column O-A, or O-C and the offset C-A, then the n links:
:mod:`redkin.obstacles.capsules`) by the forward kinematics in the base frame O, and
from them the signed self-clearances (m): each capsule pair, the smaller of its
segment pairs, then each link against the floor. :func:`self_free_q` decides
``clearances.min() >= 0`` for a batch, computing the clearances only where a
Lipschitz bound from a configuration whose clearances are known does not decide, and
keeps the known configurations in its packed array from call to call.

Both are ONE kernel (:func:`_self_q`), of few arguments: the searches call it hundreds of
times per track on a few configurations, so its dispatch (about 0.7 us per array
argument) is most of its cost there. The segment distance (:func:`_seg_seg`) is the clamped
closest-point construction of Ericson, *Real-Time Collision Detection* (2005) §5.1.9 (not the
n = 3 kernel's end-point form: a second, independent one; both are checked against coal). The NumPy twin is
:func:`redkin.obstacles.selfcollision.numpy_self_clearances` on
:func:`redkin.kinematics.joint_positions` (and :class:`~redkin.obstacles.selfcollision.SelfFree`'s
NumPy bound); the tests check that they agree, and both against coal.

The packed arguments (:func:`pack`; :func:`redkin.obstacles.selfcollision.nlink_pack` builds them for an arm):

* ``par`` float64: a header of :data:`HEADER` values (S segments, M known slots, the next slot, the
  configurations computed so far, E entries, 1 to decide by the bound), then ``geom`` (3 + n,)
  ``(l1, a, d, l_2, ..., l_{n+1})`` m (the column height, the radial and the lateral offset, the
  planar links), the S segments' radii (m), the floor (4,) ``n . x <= offset`` in the base frame O
  (all zeros: no floor); to decide by the bound, each joint's largest Lipschitz rate (1 + n,) m/rad over the
  entries (:func:`redkin.obstacles.selfcollision.self_rates`), the M known configurations (M, 1 + n) rad and
  their least clearances (M,) m (-inf: an empty slot);
* ``pairs`` (R, 3) int: ``(entry, s, u)``: entry ``entry`` is the smallest distance of segments s and u
  less their radii; ``u = -1``: segment s against the floor.
"""
from __future__ import annotations

import math

import numpy as np

from . import NUMBA, kernel

__all__ = ["COMPILED_NLINK", "HEADER", "pack", "self_clearances_q", "self_free_q", "computed", "DECIDE"]

COMPILED_NLINK = NUMBA is not None

#: m: a bound decides a configuration only where it clears 0 by more than this (far above rounding).
DECIDE = 1e-9
#: The header of ``par``: S, M, the next known slot, the count computed, E, whether to decide by the bound.
HEADER = 6


def _clip(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


def _seg_seg(px, py, pz, qx, qy, qz, ux, uy, uz, vx, vy, vz):
    """The distance (m) of the segments p-q and u-v: the closest points p + s (q - p), u + t (v - u), s, t in
    [0, 1], by Ericson's clamped construction (a degenerate segment is its point)."""
    ax, ay, az, bx, by, bz = qx - px, qy - py, qz - pz, vx - ux, vy - uy, vz - uz     # the directions
    rx, ry, rz = px - ux, py - uy, pz - uz
    a, e, f = ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz, bx * rx + by * ry + bz * rz
    s = t = 0.0
    if a <= 0.0 and e > 0.0:
        t = _clip(f / e)
    elif a > 0.0:
        c = ax * rx + ay * ry + az * rz
        if e <= 0.0:
            s = _clip(-c / a)
        else:
            b = ax * bx + ay * by + az * bz
            den = a * e - b * b
            s = _clip((b * f - c * e) / den) if den > 0.0 else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t, s = 0.0, _clip(-c / a)
            elif t > 1.0:
                t, s = 1.0, _clip((b - c) / a)
    dx, dy, dz = rx + s * ax - t * bx, ry + s * ay - t * by, rz + s * az - t * bz
    return math.sqrt(dx * dx + dy * dy + dz * dz)


def _segments(q, par, g0, pts):
    """The segment points (S + 1, 3) of q (1 + n,) into pts, base frame O: O, [C,] A, B, ..., the end; the
    geometry ``(l1, a, d, l_2, ...)`` at ``par[g0:]``. S + 1 = n + 3 with a column offset (the column top
    C = (0, 0, l1) is a point), else n + 2.
    """
    n = q.shape[0] - 1
    l1, a, d = par[g0], par[g0 + 1], par[g0 + 2]
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    pts[0, 0] = pts[0, 1] = pts[0, 2] = 0.0
    k = 1
    if pts.shape[0] == n + 3:
        pts[1, 0] = pts[1, 1] = 0.0
        pts[1, 2] = l1
        k = 2
    m, h, phi = a, l1, 0.0
    for j in range(n + 1):
        if j:
            phi += q[j]
            m += par[g0 + 2 + j] * math.cos(phi)
            h += par[g0 + 2 + j] * math.sin(phi)
        pts[k + j, 0] = m * c1 - d * s1
        pts[k + j, 1] = m * s1 + d * c1
        pts[k + j, 2] = h


def _entries(pts, par, r0, f0, pairs, row):
    """The self-clearances of the segment points ``pts`` into ``row`` (E,): per entry the least of its rows of
    ``pairs`` (NaN if one is NaN); the radii at ``par[r0:]``, the floor at ``par[f0:f0 + 4]`` (inf without)."""
    for e in range(row.shape[0]):
        row[e] = math.inf
    fx, fy, fz, fo = par[f0], par[f0 + 1], par[f0 + 2], par[f0 + 3]
    none = fx == 0.0 and fy == 0.0 and fz == 0.0
    for c in range(pairs.shape[0]):
        e, s, u = pairs[c, 0], pairs[c, 1], pairs[c, 2]
        if u < 0:
            if none:
                continue
            va = pts[s, 0] * fx + pts[s, 1] * fy + pts[s, 2] * fz
            vb = pts[s + 1, 0] * fx + pts[s + 1, 1] * fy + pts[s + 1, 2] * fz
            v = min(va, vb) - fo - par[r0 + s]
        else:
            v = _seg_seg(pts[s, 0], pts[s, 1], pts[s, 2], pts[s + 1, 0], pts[s + 1, 1], pts[s + 1, 2],
                         pts[u, 0], pts[u, 1], pts[u, 2], pts[u + 1, 0], pts[u + 1, 1], pts[u + 1, 2]) \
                - par[r0 + s] - par[r0 + u]
        if v < row[e] or v != v:
            row[e] = v


def _far(q, i, ref, r0, top):
    """How far (m) the clearances of configuration ``q[i]`` can be from those of the configuration
    ``ref[r0:r0 + 1 + n]``, at most: each joint's largest rate ``top`` times |dq|."""
    b = 0.0
    for j in range(q.shape[1]):
        b += top[j] * abs(q[i, j] - ref[r0 + j])
    return b


def _self_q(q, ok, par, pairs, out, free):
    """Self-clearances and ``free`` (K,) (their least >= 0, False where not ``ok``) of configurations q (K, 1 + n).

    Without the decide flag: every ``ok`` row of ``out`` (K, E) computed (NaN where not ``ok`` or q is NaN).
    With it (``out`` unused), a configuration is decided without its clearances where a known configuration's
    least clearance less each joint's largest rate times |dq| stays above DECIDE (free), or the last one's
    computed in this call does (free), or plus that stays below -DECIDE (colliding: the entry that was
    least is still < 0); else computed. The computed free one of the largest clearance then becomes
    known (the next slot of the ring), and the count computed grows.
    """
    K, nj = q.shape
    S, M, E = int(par[0]), int(par[1]), int(par[4])
    decide = par[5] != 0.0
    g0 = HEADER
    r0 = g0 + 2 + nj
    f0 = r0 + S
    R0 = f0 + 4
    kq0 = R0 + (nj if decide else 0)
    kc0 = kq0 + M * nj
    top = par[R0:kq0]                                   # each joint's largest rate (decide)
    pts = np.empty((S + 1, 3))
    buf = np.empty(E)
    last, computed, best, best_low, last_low = -1, 0, -1, -math.inf, -math.inf
    for i in range(K):
        free[i] = False
        if not ok[i]:
            if not decide:
                for e in range(E):
                    out[i, e] = math.nan
            continue
        if decide:
            for m in range(M):
                if par[kc0 + m] - _far(q, i, par, kq0 + m * nj, top) > DECIDE:
                    free[i] = True
                    break
            if free[i]:
                continue
            if last >= 0:
                far = _far(q, i, q[last], 0, top)
                if last_low - far > DECIDE or last_low + far < -DECIDE:   # free, or the least entry still < 0
                    free[i] = last_low > 0.0
                    continue
        row = buf if decide else out[i]
        bad = False
        for j in range(nj):
            bad = bad or q[i, j] != q[i, j]
        low = math.nan
        if bad:
            for e in range(E):
                row[e] = math.nan
        else:
            _segments(q[i], par, g0, pts)
            _entries(pts, par, r0, f0, pairs, row)
            low = math.inf
            for e in range(E):
                if row[e] < low or row[e] != row[e]:
                    low = row[e]
            last, last_low = i, low                     # the bound's reference in this call now
        free[i] = low >= 0.0
        computed += 1
        if low > best_low:
            best, best_low = i, low
    if decide:
        par[3] += computed
        if best >= 0 and best_low > DECIDE and M > 0:
            k = int(par[2])
            for j in range(nj):
                par[kq0 + k * nj + j] = q[best, j]
            par[kc0 + k] = best_low
            par[2] = (k + 1) % M


if NUMBA is not None:
    _jit = dict(cache=True, error_model="numpy", nogil=True)
    _segments = NUMBA.njit(inline="always", **_jit)(_segments)
    _clip = NUMBA.njit(inline="always", **_jit)(_clip)
    _seg_seg = NUMBA.njit(**_jit)(_seg_seg)
    _entries = NUMBA.njit(**_jit)(_entries)
    _far = NUMBA.njit(inline="always", **_jit)(_far)
    _self_q = kernel("d2 ?1 d1w q2 d2w ?1w", **_jit)(_self_q)


def pack(geom, radii, floor, pairs, rates=None, keep=0):
    """``(par, pairs)``: the kernel's packed arguments (the module's layout). ``geom`` (3 + n,), ``radii`` (S,),
    ``floor`` (4,) (base frame O), ``pairs`` (R, 3) int (E entries: its largest entry + 1); ``rates`` (E, 1 + n)
    m/rad to decide by the bound, with ``keep`` known slots; None: every clearance computed."""
    geom, radii = np.asarray(geom, dtype=float), np.asarray(radii, dtype=float)
    pairs = np.ascontiguousarray(pairs, dtype=np.int64).reshape(-1, 3)
    nj = geom.size - 2
    E = int(pairs[:, 0].max()) + 1 if pairs.size else 0
    decide = rates is not None
    top = np.asarray(rates, dtype=float).max(axis=0) if decide else np.zeros(0)
    keep = int(keep) if decide else 0
    head = [radii.size, keep, 0, 0, E, 1.0 if decide else 0.0]
    par = np.concatenate([head, geom, radii, np.asarray(floor, dtype=float), top, np.zeros(keep * nj),
                          np.full(keep, -np.inf)])
    return par, pairs


_EMPTY = np.zeros((0, 0))


def self_clearances_q(q, par, pairs):
    """The self-clearances (K, E) (m) of configurations q (K, 1 + n) (rad), ``par`` packed without rates
    (:func:`pack`). Compiled (None without Numba: the caller uses the NumPy twin)."""
    if NUMBA is None:
        return None
    q = np.ascontiguousarray(q, dtype=np.float64)
    out = np.empty((q.shape[0], int(par[4])))
    _self_q(q, np.ones(q.shape[0], dtype=bool), par, pairs, out, np.empty(q.shape[0], dtype=bool))
    return out


def self_free_q(q, ok, par, pairs):
    """(K,) bool: configurations q (K, 1 + n) (rad, float64 C-contiguous) free of self-collision, exactly
    ``ok`` and their least clearance >= 0; ``par`` packed with rates (:func:`pack`), its known configurations
    and count (:func:`computed`) updated. Compiled (None without Numba)."""
    if NUMBA is None:
        return None
    free = np.empty(q.shape[0], dtype=bool)
    _self_q(q, ok, par, pairs, _EMPTY, free)
    return free


def computed(par):
    """How many configurations :func:`self_free_q` computed the clearances of, with this ``par``."""
    return int(par[3])

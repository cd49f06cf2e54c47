"""Compiled link-capsule clearance kernel (for :mod:`redkin.obstacles`), with its NumPy reference elsewhere.

:func:`link_clearances` computes the signed distance of each link segment
(capsule) to each packed obstacle. The formulas are those of
:mod:`redkin.obstacles.distance` (its NumPy functions are the twin: the tests
check that both agree), written per pair for Numba. Packed obstacles:
``kind`` (n,) int (0 sphere, 1 capsule, 2 box, 3 plane) and ``par`` (n, 17)
float: sphere ``c(3), r``; capsule ``p0(3), p1(3), r``; box ``c(3), h(3), R(9)``
(row-major, columns are the box axes); plane ``n(3), offset``. ``shift`` (S, n, 3)
translates obstacle j of row i (S = 1: the same for every row).

:func:`self_clearances_q` computes the self-clearance of an arm of 3 links without offsets
(the other arms: :mod:`redkin._backend.nlink_distance`): the signed distances of the non-adjacent capsule pairs
(:data:`SELF_PAIRS`) and of the links to the floor half-space (:mod:`redkin.obstacles.selfcollision`).
The chain points of a configuration come from ONE function, :func:`chain_points_q`.
"""
from __future__ import annotations

import math

import numpy as np

from . import NUMBA, kernel

__all__ = ["link_clearances", "link_clearances_q", "self_clearances_q", "SELF_PAIRS",
           "FLOOR_LINKS", "COMPILED_DISTANCE", "self_pairs", "floor_links"]


def self_pairs(n):
    """The capsule pairs (a, b) that the self-collision check of an arm of ``n`` planar links tests.

    Capsule 0 is the column O-A, capsule k (1..n) link k+1; every pair that does not share a joint
    (b >= a + 2), for every n the same rule. n = 3: ``((0, 2), (0, 3), (1, 3))``.

    Examples
    --------
    >>> self_pairs(4)
    ((0, 2), (0, 3), (0, 4), (1, 3), (1, 4), (2, 4))
    """
    return tuple((a, b) for a in range(n + 1) for b in range(a + 2, n + 1))


def floor_links(n):
    """The capsules tested against the floor: every link but the column (it stands on it), ``(1, ..., n)``."""
    return tuple(range(1, n + 1))


#: The pairs and floor capsules of the paper's arm (n = 3): O-A/B-C, O-A/C-D, A-B/C-D; A-B, B-C, C-D.
SELF_PAIRS = self_pairs(3)
FLOOR_LINKS = floor_links(3)

COMPILED_DISTANCE = NUMBA is not None


def _clip01(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


def _pt_seg(px, py, pz, ax, ay, az, bx, by, bz):
    dx, dy, dz = bx - ax, by - ay, bz - az
    dd = dx * dx + dy * dy + dz * dz
    s = 0.0
    if dd > 0.0:
        s = _clip01(((px - ax) * dx + (py - ay) * dy + (pz - az) * dz) / dd)
    ex, ey, ez = px - (ax + s * dx), py - (ay + s * dy), pz - (az + s * dz)
    return math.sqrt(ex * ex + ey * ey + ez * ez)


def _seg_seg(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz):
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = dx - cx, dy - cy, dz - cz
    wx, wy, wz = ax - cx, ay - cy, az - cz
    a = ux * ux + uy * uy + uz * uz
    b = ux * vx + uy * vy + uz * vz
    c = vx * vx + vy * vy + vz * vz
    d = ux * wx + uy * wy + uz * wz
    e = vx * wx + vy * wy + vz * wz
    den = a * c - b * b
    s = 0.0
    if den > 1e-14 * max(a * c, 1e-300):
        s = _clip01((b * e - c * d) / den)
    t = 0.0
    if c > 0.0:
        t = _clip01((b * s + e) / c)
    ex, ey, ez = wx + s * ux - t * vx, wy + s * uy - t * vy, wz + s * uz - t * vz
    best = math.sqrt(ex * ex + ey * ey + ez * ez)
    best = min(best, _pt_seg(ax, ay, az, cx, cy, cz, dx, dy, dz))
    best = min(best, _pt_seg(bx, by, bz, cx, cy, cz, dx, dy, dz))
    best = min(best, _pt_seg(cx, cy, cz, ax, ay, az, bx, by, bz))
    best = min(best, _pt_seg(dx, dy, dz, ax, ay, az, bx, by, bz))
    return best


def _out2(a, d, h, t):
    g = 0.0
    for i in range(3):
        x = abs(a[i] + t * d[i]) - h[i]
        if x > 0.0:
            g += x * x
    return g


def _seg_box(a, d, h):
    """Signed distance of the segment a + t d, t in [0, 1], to the box |x_i| <= h_i (box frame)."""
    knots = np.empty(8)
    knots[0], knots[1] = 0.0, 1.0
    n = 2
    for i in range(3):
        if d[i] != 0.0:
            for sgn in (1.0, -1.0):
                t = (sgn * h[i] - a[i]) / d[i]
                if 0.0 < t < 1.0:
                    knots[n] = t
                    n += 1
    kn = np.sort(knots[:n])
    g = min(_out2(a, d, h, 0.0), _out2(a, d, h, 1.0))
    for k in range(n - 1):
        lo, hi = kn[k], kn[k + 1]
        mid = 0.5 * (lo + hi)
        A = 0.0
        B = 0.0
        for i in range(3):
            xm = a[i] + mid * d[i]
            s = 1.0 if xm > h[i] else (-1.0 if xm < -h[i] else 0.0)
            if s != 0.0:
                dd = s * d[i]
                A += dd * dd
                B += (s * a[i] - h[i]) * dd
        ts = -B / A if A > 0.0 else mid
        ts = lo if ts < lo else (hi if ts > hi else ts)
        g = min(g, _out2(a, d, h, ts), _out2(a, d, h, lo))
    if g > 0.0:
        return math.sqrt(g)
    # inside: minimum over t of the upper envelope of the lines +-x_i(t) - h_i
    sl = np.empty(6)
    ic = np.empty(6)
    for i in range(3):
        sl[i], ic[i] = d[i], a[i] - h[i]
        sl[i + 3], ic[i + 3] = -d[i], -a[i] - h[i]
    best = 1e300
    for j in range(6):
        for k in range(j, 6):
            if j == k:
                cands = (0.0, 1.0)
            else:
                den = sl[j] - sl[k]
                if den == 0.0:
                    continue
                t = (ic[k] - ic[j]) / den
                cands = (_clip01(t), _clip01(t))
            for t in cands:
                env = -1e300
                for i in range(6):
                    v = ic[i] + sl[i] * t
                    if v > env:
                        env = v
                if env < best:
                    best = env
    return min(best, 0.0)


def chain_points_q(q, geom, pts):
    """The chain points O, A, B, C, D (5, 3) of q (4,) into pts; geom = (l1, l2, l3, l4)."""
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    pts[0, 0] = pts[0, 1] = pts[0, 2] = 0.0
    pts[1, 0] = pts[1, 1] = 0.0
    pts[1, 2] = geom[0]
    m, n, phi = 0.0, geom[0], 0.0
    for k in range(3):
        phi += q[1 + k]
        m += geom[1 + k] * math.cos(phi)
        n += geom[1 + k] * math.sin(phi)
        pts[2 + k, 0] = m * c1
        pts[2 + k, 1] = m * s1
        pts[2 + k, 2] = n


def _kernel_q(q, geom, radii, kind, par, shift, out):
    pts = np.empty((1, 5, 3))
    a, d, h = np.empty(3), np.empty(3), np.empty(3)
    for i in range(q.shape[0]):
        chain_points_q(q[i], geom, pts[0])
        obstacle_clearances_row(pts, 0, i, radii, kind, par, shift, out, a, d, h)


def _kernel(pts, radii, kind, par, shift, out):
    a, d, h = np.empty(3), np.empty(3), np.empty(3)
    for i in range(pts.shape[0]):
        obstacle_clearances_row(pts, i, i, radii, kind, par, shift, out, a, d, h)


def obstacle_clearances_row(pts, ip, i, radii, kind, par, shift, out, a, d, h):
    """Row i of the obstacle clearances: the links of chain ``pts[ip]`` (., 5, 3) against the ``kind`` (n,)
    packed obstacles (their ``shift`` row i, or 0 where S = 1) into ``out[i]`` (4, n); ``a``, ``d``, ``h`` scratch."""
    n = kind.shape[0]
    S = shift.shape[0]
    if True:
        si = i if S > 1 else 0
        for k in range(pts.shape[1] - 1):
            ax, ay, az = pts[ip, k, 0], pts[ip, k, 1], pts[ip, k, 2]
            bx, by, bz = pts[ip, k + 1, 0], pts[ip, k + 1, 1], pts[ip, k + 1, 2]
            r = radii[k]
            for j in range(n):
                sx, sy, sz = shift[si, j, 0], shift[si, j, 1], shift[si, j, 2]
                p = par[j]
                kd = kind[j]
                if kd == 0:
                    v = _pt_seg(p[0] + sx, p[1] + sy, p[2] + sz, ax, ay, az, bx, by, bz) - p[3] - r
                elif kd == 1:
                    v = _seg_seg(ax, ay, az, bx, by, bz, p[0] + sx, p[1] + sy, p[2] + sz,
                                 p[3] + sx, p[4] + sy, p[5] + sz) - p[6] - r
                elif kd == 2:
                    cx, cy, cz = p[0] + sx, p[1] + sy, p[2] + sz
                    for c in range(3):                      # box frame: R^T (x - c); R row-major in p[6:15]
                        a[c] = (ax - cx) * p[6 + c] + (ay - cy) * p[9 + c] + (az - cz) * p[12 + c]
                        d[c] = ((bx - cx) * p[6 + c] + (by - cy) * p[9 + c] + (bz - cz) * p[12 + c]) - a[c]
                        h[c] = p[3 + c]
                    v = _seg_box(a, d, h) - r
                else:
                    if k == 0:
                        v = math.inf                           # the column (segment 0) stands on the floor
                    else:
                        v = min(ax * p[0] + ay * p[1] + az * p[2], bx * p[0] + by * p[1] + bz * p[2]) - p[3] - r
                out[i, k, j] = v


def self_clearances_row(pts, ip, i, radii, floor, pairs, out):
    """Row i of the self-clearance: the ``pairs`` (P, 2) distances, then links 1..n against ``floor`` = (n(3), offset).

    ``floor[0] == floor[1] == floor[2] == 0``: no floor (inf). ``pts`` (., n + 2, 3).
    """
    P = pairs.shape[0]
    for c in range(P):
        k, m = pairs[c, 0], pairs[c, 1]
        out[i, c] = _seg_seg(pts[ip, k, 0], pts[ip, k, 1], pts[ip, k, 2], pts[ip, k + 1, 0], pts[ip, k + 1, 1],
                             pts[ip, k + 1, 2], pts[ip, m, 0], pts[ip, m, 1], pts[ip, m, 2], pts[ip, m + 1, 0],
                             pts[ip, m + 1, 1], pts[ip, m + 1, 2]) - radii[k] - radii[m]
    none = floor[0] == 0.0 and floor[1] == 0.0 and floor[2] == 0.0
    for c in range(pts.shape[1] - 2):
        k = c + 1
        if none:
            out[i, P + c] = math.inf
        else:
            va = pts[ip, k, 0] * floor[0] + pts[ip, k, 1] * floor[1] + pts[ip, k, 2] * floor[2]
            vb = pts[ip, k + 1, 0] * floor[0] + pts[ip, k + 1, 1] * floor[1] + pts[ip, k + 1, 2] * floor[2]
            out[i, P + c] = min(va, vb) - floor[3] - radii[k]


def _self_kernel_q(q, geom, radii, floor, pairs, out):
    pts = np.empty((1, 5, 3))
    for i in range(q.shape[0]):
        chain_points_q(q[i], geom, pts[0])
        self_clearances_row(pts, 0, i, radii, floor, pairs, out)


if NUMBA is not None:
    _jit = dict(cache=True, error_model="numpy", nogil=True, forceinline=False)
    _clip01, _pt_seg, _seg_seg, _out2, _seg_box = (NUMBA.njit(inline="always", **_jit)(f) if f is not _seg_box
                                                  else NUMBA.njit(**_jit)(f)
                                                  for f in (_clip01, _pt_seg, _seg_seg, _out2, _seg_box))
    chain_points_q = NUMBA.njit(inline="always", **_jit)(chain_points_q)
    obstacle_clearances_row = NUMBA.njit(**_jit)(obstacle_clearances_row)
    _kernel = kernel("d3 d1 q1 d2 d3 d3w", **_jit)(_kernel)
    _kernel_q = kernel("d2 d1 d1 q1 d2 d3 d3w", **_jit)(_kernel_q)
    self_clearances_row = NUMBA.njit(**_jit)(self_clearances_row)
    _self_kernel_q = kernel("d2 d1 d1 d1 q2 d2w", **_jit)(_self_kernel_q)


def _floats(a):
    """``a`` as the kernels' one layout: a C-contiguous float64 array (no copy if it is one)."""
    return np.ascontiguousarray(a, dtype=np.float64)


def _ints(a):
    """``a`` as a C-contiguous int64 array (no copy if it is one)."""
    return np.ascontiguousarray(a, dtype=np.int64)


def link_clearances(pts, radii, kind, par, shift):
    """Signed distances (N, S, n) of the S segments of ``pts`` (N, S + 1, 3) (m), of ``radii`` (S,), to the
    packed obstacles: S = 4 for the chain points O, A, B, C, D; 5 for the segment points O, C, A, B, C, D
    of an arm whose column has an offset (:mod:`redkin.obstacles.capsules`). Segment 0, the vertical
    column, is not checked against planes (inf).

    Compiled with Numba (None without it: the caller uses the NumPy formulas).
    """
    if NUMBA is None:
        return None
    N = pts.shape[0]
    out = np.empty((N, pts.shape[1] - 1, kind.shape[0]))
    _kernel(_floats(pts), _floats(radii), _ints(kind), _floats(par), _floats(shift), out)
    return out


def link_clearances_q(q, geom, radii, kind, par, shift):
    """:func:`link_clearances` of configurations q (N, 4) (rad), the chain points computed in the kernel.

    ``geom`` = (l1, l2, l3, l4) (m). None without Numba.
    """
    if NUMBA is None:
        return None
    out = np.empty((q.shape[0], 4, kind.shape[0]))
    _kernel_q(_floats(q), _floats(geom), _floats(radii), _ints(kind), _floats(par), _floats(shift), out)
    return out


def _packed_pairs(n):
    return np.array(self_pairs(n), dtype=np.int64).reshape(-1, 2)


def self_clearances_q(q, geom, radii, floor):
    """Self-clearances (N, 6) (m) of configurations q (N, 4) (rad) of an arm of 3 links: the pairs of
    :func:`self_pairs`, then links 1..3 against ``floor`` (4,), the half-space ``n . x <= offset`` as
    (n, offset) (all zeros: no floor, inf); the chain points from :func:`chain_points_q`.

    ``geom`` = (l1, l2, l3, l4) (m). None without Numba.
    """
    if NUMBA is None:
        return None
    out = np.empty((q.shape[0], 6))
    _self_kernel_q(_floats(q), _floats(geom), _floats(radii), _floats(floor), _packed_pairs(3), out)
    return out

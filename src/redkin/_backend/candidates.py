"""Candidate ends of the feasible eps sets, and the arcs between them (kernels of :mod:`redkin.redundancy`).

For each target and base branch, :func:`candidates` gives every eps where a
branch's validity can change (closed forms: the reach sinusoid, q3 at a limit,
circle-circle intersections for q2 and q4 at a limit; see
:mod:`redkin.redundancy.ranges`), and :func:`arcs` cuts the circle at them.
Compiled with Numba when present (:mod:`redkin._backend`), each with its NumPy twin.
"""
from __future__ import annotations

import math

import numpy as np

from . import NUMBA, in_threads, kernel
from . import ik as _ik

__all__ = ["candidates", "candidates_numpy", "arcs", "arcs_numpy", "range_arcs", "cand_point", "range_point", "trig", "ARG_TOL"]

PI = math.pi
TAU = 2.0 * math.pi
ARG_TOL = 1e-9     # acos arguments this far beyond +-1 (rounding at a tangency) are clipped
_ARG_TOL = ARG_TOL


def _acos(c):
    return np.arccos(np.where(np.abs(c) <= 1.0 + _ARG_TOL, np.clip(c, -1.0, 1.0), np.nan))


def _by_wrist_distance(l4, R, th, rho2):
    """eps with |AC(eps)|^2 = rho2: ``cos(eps - theta_D) = (R^2 + l4^2 - rho2) / (2 l4 R)``."""
    a = _acos((R * R + l4 * l4 - rho2) / (2.0 * l4 * R))
    return np.concatenate([th + a, th - a], axis=-1)


def _by_elbow_angle(l2, l3, l4, m, n, alpha):
    """eps with q2 = alpha: B = l2 (cos, sin) alpha; C on circle(B, l3) and circle(D, l4)."""
    vx, vy = m - l2 * np.cos(alpha), n - l2 * np.sin(alpha)
    d2 = vx * vx + vy * vy
    beta = np.arctan2(vy, vx)
    g = _acos((d2 + l4 * l4 - l3 * l3) / (2.0 * l4 * np.sqrt(d2)))
    return np.concatenate([beta + g, beta - g], axis=-1)


def _by_elbow_distance(l2, l3, l4, m, n, R, th, delta2):
    """eps with |BD|^2 = delta2: B on circle(A, l2) and circle(D, |BD|), then as q2 = angle of B."""
    a = _acos((R * R + l2 * l2 - delta2) / (2.0 * l2 * R))
    return _by_elbow_angle(l2, l3, l4, m, n, np.concatenate([th + a, th - a], axis=-1))


def candidates_numpy(P, l1, l2, l3, l4, rho2, alpha, delta2, full, d=0.0, a=0.0):
    """NumPy twin of :func:`candidates`."""
    out = []
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):   # far targets: inf, then NaN = none
        r = np.hypot(P[:, 0:1], P[:, 1:2])
        if d != 0.0:                                   # the planar reach sqrt(r^2 - d^2); NaN inside |d|
            ad = abs(d)
            r = np.where(r < ad * (1.0 - _ik.OFFSET_TOL), np.nan, np.sqrt(np.maximum((r - ad) * (r + ad), 0.0)))
        n = P[:, 2:3] - l1
        R = np.hypot(r, n)
        for b in (1, -1):
            m = b * r
            if a != 0.0:                               # the radial offset: m = base rho - a from the shoulder
                m = m - a
                R = np.hypot(m, n)
            th = np.arctan2(n, m)
            parts = [_by_wrist_distance(l4, R, th, rho2), th, th + PI]      # th, th+pi: |AC| extreme
            al = np.broadcast_to(alpha, (P.shape[0], alpha.size))
            if full:
                al = np.concatenate([al, th, th + PI], axis=-1)              # A, B, D aligned: q4 stationary
            if al.shape[1]:
                parts.append(_by_elbow_angle(l2, l3, l4, m, n, al))
            if delta2.size:
                parts.append(_by_elbow_distance(l2, l3, l4, m, n, R, th, delta2))
            c = np.concatenate(parts, axis=-1)
            out.append(np.mod(c + PI, TAU) - PI)
    return np.stack(out, axis=1)


def _cand_acos(c):
    if c > 1.0 + _ARG_TOL or c < -1.0 - _ARG_TOL or c != c:
        return math.nan
    return math.acos(min(1.0, max(-1.0, c)))


def _cand_wrap(e):
    if e != e:                      # NaN (no candidate) stays NaN (plain Python's floor would raise)
        return e
    return e - TAU * math.floor((e + PI) / TAU)


def _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ca, sa):
    """eps with B = l2 (ca, sa): C on circle(B, l3) and circle(D, l4); writes 2 candidates."""
    vx = m - l2 * ca
    vy = n - l2 * sa
    d2 = vx * vx + vy * vy
    beta = math.atan2(vy, vx)
    g = _cand_acos((d2 + l4 * l4 - l3 * l3) / (2.0 * l4 * math.sqrt(d2))) if d2 > 0.0 else math.nan
    out[i, ib, k] = _cand_wrap(beta + g)
    out[i, ib, k + 1] = _cand_wrap(beta - g)
    return k + 2


def cand_point(x, y, z, l1, l2, l3, l4, d, ar, rho2, ca, sa, delta2, full, out, i):
    """The candidates of one target (x, y, z) into out[i] (2, K): :func:`_cand_kernel`'s body."""
    r = math.hypot(x, y)
    if d != 0.0:
        ad = abs(d)
        r = math.nan if r < ad * (1.0 - _ik.OFFSET_TOL) else math.sqrt(max((r - ad) * (r + ad), 0.0))
    n = z - l1
    R = math.hypot(r, n)
    for ib in range(2):
        m = r if ib == 0 else -r
        if ar != 0.0:
            m = m - ar
            R = math.hypot(m, n)
        th = math.atan2(n, m)
        ct, st = (m / R, n / R) if R > 0.0 else (1.0, 0.0)
        k = 0
        for j in range(rho2.shape[0]):
            den = 2.0 * l4 * R                                  # 0 also when R is subnormal (underflow)
            a = _cand_acos((R * R + l4 * l4 - rho2[j]) / den) if den > 0.0 else math.nan
            out[i, ib, k] = _cand_wrap(th + a)
            out[i, ib, k + 1] = _cand_wrap(th - a)
            k += 2
        out[i, ib, k] = _cand_wrap(th)
        out[i, ib, k + 1] = _cand_wrap(th + PI)
        k += 2
        for j in range(ca.shape[0]):
            k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ca[j], sa[j])
        if full:
            k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ct, st)
            k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, -ct, -st)
        for j in range(delta2.shape[0]):
            den = 2.0 * l2 * R
            c = (R * R + l2 * l2 - delta2[j]) / den if den > 0.0 else math.nan
            if abs(c) <= 1.0 + _ARG_TOL:
                c = min(1.0, max(-1.0, c))
                s = math.sqrt((1.0 - c) * (1.0 + c))
            else:
                c = s = math.nan
            k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ct * c - st * s, st * c + ct * s)
            k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ct * c + st * s, st * c - ct * s)


def _cand_kernel(P, l1, l2, l3, l4, d, ar, rho2, ca, sa, delta2, full, out, i0, i1):
    """Scalar kernel of :func:`candidates` for targets i0 <= i < i1 (compiled with Numba when present).

    ``ca, sa``: cos and sin of the fixed q2 angles (limits, pi); ``d`` the lateral offset (m): the planar
    reach is ``sqrt(r^2 - d^2)`` (NaN, no candidate, inside the offset cylinder); ``ar`` the radial
    offset (m): the end point is at ``m = base rho - a`` from the shoulder.
    """
    for i in range(i0, i1):
        cand_point(P[i, 0], P[i, 1], P[i, 2], l1, l2, l3, l4, d, ar, rho2, ca, sa, delta2, full, out, i)


def arcs_numpy(c):
    """Flat arcs between the sorted candidates ``c`` (N, 2, K): (lo, hi, row = 2 * target + base index)."""
    first = np.where(np.isnan(c[..., :1]), -PI, c[..., :1])
    cuts = np.concatenate([np.where(np.isnan(c), first + TAU, c), first + TAU], axis=-1)
    cuts[..., :1] = first
    i, b, k = np.nonzero(cuts[..., 1:] > cuts[..., :-1])                  # arcs of positive length
    return cuts[i, b, k], cuts[i, b, k + 1], 2 * i + b


def _arc_kernel(c, lo, hi, rows):
    """Scalar kernel of :func:`arcs`; returns the number of arcs written."""
    m = 0
    for i in range(c.shape[0]):
        for b in range(2):
            nf = 0
            while nf < c.shape[2] and c[i, b, nf] == c[i, b, nf]:
                nf += 1
            if nf == 0:                                    # no candidate: one arc, the whole circle
                lo[m], hi[m], rows[m] = -PI, PI, 2 * i + b
                m += 1
                continue
            for k in range(nf):
                a = c[i, b, k]
                e = c[i, b, k + 1] if k + 1 < nf else c[i, b, 0] + TAU
                if e > a:
                    lo[m], hi[m], rows[m] = a, e, 2 * i + b
                    m += 1
    return m


def sort_nan_last(c):
    """Sort the 1-D float array ``c`` in place, NaN last (``ndarray.sort``'s order): an insertion sort, for the few
    candidates of one target (a few tens; compiled, it is as fast there as Numba's quicksort and much quicker to
    compile). Equal values keep their order."""
    for i in range(1, c.shape[0]):
        v = c[i]
        j = i - 1
        if v == v:                                      # (a NaN stays where it is: after every number before it)
            while j >= 0 and not (c[j] <= v):           # c[j] > v, or c[j] is NaN
                c[j + 1] = c[j]
                j -= 1
            c[j + 1] = v


def range_point(x, y, z, h1, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, c2, row, lo, hi, rows, ok, m):
    """The arcs of one target from its candidates ``c2`` (2, K) (sorted here, in place): written from index m to
    lo, hi, rows (2 * row + base index) and ok; returns the new count (:func:`_range_kernel`'s body)."""
    nk = c2.shape[1]
    r, v1p, v1m, _, _, _ = _ik.shared_terms(x, y, z, 0.0, h1, l1, l4, lim[0], lim[1], d)   # q1, rho: not eps
    for b in range(2):
        c = c2[b]
        sort_nan_last(c)                               # NaN last
        nf = 0
        while nf < nk and c[nf] == c[nf]:
            nf += 1
        for k in range(max(nf, 1)):
            if nf == 0:                                # no candidate: one arc, the whole circle
                a, e = -PI, PI
            else:
                a = c[k]
                e = c[k + 1] if k + 1 < nf else c[0] + TAU
            if e > a:
                ew, lce, yp = _ik.eps_terms(z, 0.5 * (a + e), l1, l4)
                v = _ik.base_pair(r, v1p if b == 0 else v1m, ew, lce, yp, h2, 1.0 - 2.0 * b, l2, l3, s_tol,
                                   k1, k2, lim, d, ar)
                lo[m] = a
                hi[m] = e
                rows[m] = 2 * row + b
                ok[m, 0] = v[4] < _ik.TOO_FAR
                ok[m, 1] = v[9] < _ik.TOO_FAR
                m += 1
    return m


def _range_kernel(P, H1, h2, geo, rho2, ca, sa, delta2, full, C, lo, hi, rows, ok):
    """Every target of P: candidates, sorted, cut into arcs, the IK validity at each arc's midpoint.

    Writes the arcs in order of target, base index and angle to lo, hi, rows
    (2 * target + base index) and ok[:, elbow index], the ``status < TOO_FAR``
    of the IK kernel's branch (base, elbow) at eps = (lo + hi) / 2, computed by
    the kernel's own code, exactly as ``ik_all`` computes it there. C (N, 2, K)
    is scratch for the candidates. Returns the number of arcs written.
    """
    l1, l2, l3, l4, s_tol, k1, k2, lim = _ik.kernel_consts(geo)
    d = _ik.lateral(geo, 12)
    ar = _ik.radial(geo, 12)
    m = 0
    for i in range(P.shape[0]):
        x, y, z = P[i, 0], P[i, 1], P[i, 2]
        cand_point(x, y, z, l1, l2, l3, l4, d, ar, rho2, ca, sa, delta2, full, C, i)
        m = range_point(x, y, z, H1[i], h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, C[i], i, lo, hi, rows, ok, m)
    return m


_cand_serial = _arc_compiled = range_serial = None
if NUMBA is not None:
    _jit = dict(cache=True, nogil=True, forceinline=False)
    _cand_acos = NUMBA.njit(**_jit)(_cand_acos)
    _cand_wrap = NUMBA.njit(**_jit)(_cand_wrap)
    _cand_elbow = NUMBA.njit(**_jit)(_cand_elbow)
    cand_point = NUMBA.njit(**_jit)(cand_point)
    sort_nan_last = NUMBA.njit(**_jit)(sort_nan_last)
    range_point = NUMBA.njit(error_model="numpy", **_jit)(range_point)
    _cand_kernel = _cand_serial = kernel("d2 d d d d d d d1 d1 d1 d1 ? d3w q q", **_jit)(_cand_kernel)
    _arc_compiled = kernel("d3 d1w d1w q1w", **_jit)(_arc_kernel)
    range_serial = kernel("d2 d1 d d1 d1 d1 d1 d1 ? d3w d1w d1w q1w ?2w", error_model="numpy", **_jit)(_range_kernel)


def candidates(P, l1, l2, l3, l4, rho2, alpha, delta2, full, d=0.0, a=0.0):
    """Candidate ends, (N, 2, K) per base branch (+1, -1) in [-pi, pi), NaN where none.

    P (N, 3) targets (m) in the arm's base frame O; l1..l4 the geometry; ``rho2`` the values of |AC|^2,
    ``alpha`` the q2 angles and ``delta2`` the values of |BD|^2 where validity
    can change; ``full`` adds the stationary points of the joints; ``d`` the
    lateral offset (m), ``a`` the radial offset (m).
    """
    d, a = float(d), float(a)
    if _cand_serial is None:
        return candidates_numpy(P, l1, l2, l3, l4, rho2, alpha, delta2, full, d, a)
    k = 2 * rho2.size + 2 + 2 * alpha.size + (4 if full else 0) + 4 * delta2.size
    out = np.empty((P.shape[0], 2, k))
    c = np.ascontiguousarray                                 # the kernels' one layout (no copy if already so)
    args = (c(P, dtype=float), float(l1), float(l2), float(l3), float(l4), d, a, c(rho2, dtype=float),
            c(np.cos(alpha), dtype=float), c(np.sin(alpha), dtype=float), c(delta2, dtype=float), bool(full), out)
    if P.shape[0] <= 1024:
        _cand_serial(*args, 0, P.shape[0])
    else:
        in_threads(_cand_serial, P.shape[0], *args)
    return out


def arcs(c):
    """Flat arcs between the sorted candidates ``c`` (N, 2, K): (lo, hi, row = 2 * target + base index)."""
    if _arc_compiled is None:
        return arcs_numpy(c)
    size = c.shape[0] * 2 * c.shape[2] + 2 * c.shape[0]
    lo, hi, rows = np.empty(size), np.empty(size), np.empty(size, dtype=np.int64)
    m = _arc_compiled(np.ascontiguousarray(c, dtype=float), lo, hi, rows)
    return lo[:m], hi[:m], rows[:m]


_TRIGS: dict = {}


def trig(alpha):
    """cos and sin of the q2 angles ``alpha`` (C-contiguous float64), cached for a read-only array (the arm's)."""
    hit = _TRIGS.get(id(alpha))
    if hit is not None and hit[0] is alpha:
        return hit[1]
    v = np.ascontiguousarray(np.cos(alpha), dtype=float), np.ascontiguousarray(np.sin(alpha), dtype=float)
    if not alpha.flags.writeable:
        if len(_TRIGS) >= 16:
            _TRIGS.clear()
        _TRIGS[id(alpha)] = (alpha, v)     # holds alpha, so its id is not reused while cached
    return v


#: Up to this many targets, the compiled :func:`range_arcs` runs its one fused serial pass; above, the
#: vectorised, parallel pipeline (candidates, arcs, the batch IK kernel), which is faster there.
FUSED_MAX = 256


def range_arcs(P, H1, h2, geo, rho2, alpha, delta2, full):
    """Arcs between the candidate ends of every target and the IK validity at their midpoints.

    P (N, 3) C-contiguous targets (m); H1 (N,) the q1 hints and ``h2`` the q2
    hint (rad, within +-2^20); ``geo`` the packed geometry; ``rho2``,
    ``alpha``, ``delta2``, ``full`` as for :func:`candidates`.

    Returns flat arrays over the arcs, in order of target, base index (+1, -1)
    and angle: ``lo``, ``hi`` (rad, ``lo`` in [-pi, pi), ``hi <= lo_first + 2 pi``;
    the whole circle (-pi, pi) where there is no candidate), ``rows``
    (2 * target + base index) and ``ok`` (M, 2): whether the IK branch (base,
    elbow = +1, -1 for column 0, 1) is valid at the arc's midpoint. Compiled and
    at most :data:`FUSED_MAX` targets: one fused pass (no allocation per step);
    otherwise :func:`candidates`, :func:`arcs` and the batch IK (the compiled
    kernels or their NumPy twins): the same numbers.
    """
    n = P.shape[0]
    if range_serial is not None and n <= FUSED_MAX:
        k = 2 * rho2.size + 2 + 2 * alpha.size + (4 if full else 0) + 4 * delta2.size
        C = np.empty((n, 2, k))
        size = 2 * n * k
        lo, hi, rows = np.empty(size), np.empty(size), np.empty(size, dtype=np.int64)
        ok = np.empty((size, 2), dtype=np.bool_)
        c = np.ascontiguousarray                             # the kernels' one layout (no copy if already so)
        ca, sa = trig(alpha)
        m = range_serial(c(P, dtype=float), c(H1, dtype=float), float(h2), c(geo, dtype=float), c(rho2, dtype=float),
                          ca, sa, c(delta2, dtype=float), bool(full), C, lo, hi, rows, ok)
        return lo[:m], hi[:m], rows[:m], ok[:m]
    c = np.sort(candidates(P, geo[0], geo[1], geo[2], geo[3], rho2, alpha, delta2, full, _ik.lateral(geo, 12),
                           _ik.radial(geo, 12)), axis=-1)
    lo, hi, rows = arcs(c)
    i = rows >> 1
    _, st = _ik.solve(geo, P[i], 0.5 * (lo + hi), H1[i], np.broadcast_to(np.float64(h2), rows.shape))
    S = st.T                                                  # (4, M): rows of the kernel's own layout
    front = (rows & 1) == 0
    ok = np.empty((rows.size, 2), dtype=np.bool_)
    ok[:, 0] = np.where(front, S[0], S[2]) < _ik.TOO_FAR
    ok[:, 1] = np.where(front, S[1], S[3]) < _ik.TOO_FAR
    return lo, hi, rows, ok

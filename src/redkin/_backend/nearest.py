"""The certified nearest-IK search of :func:`redkin.redundancy.ik_nearest` as one compiled kernel (arms of 3 links).

:func:`nearest_kernel` runs, per target, the interval branch and bound of
:mod:`redkin.redundancy.nearest` (whose module docstring states the bounds and
the certificate) in scalar code: the seed is fitted into the limits
(:func:`fit_seed`), the feasible intervals are merged from the arcs of the
exact eps sets, computed per target in the kernel by the code of
:func:`redkin._backend.candidates.range_arcs` (its per-target steps; so one
``ik_nearest`` call is one compiled call, one target or a batch), cut into cells of
at most :data:`CELL` rad, and searched depth first with the cell bounds of
:func:`cell_bound` (first order: the seed's distance to each joint's range on
the cell; second order: the chord minus ``(K/2)(e - a)(b - e)``). The IK at a
point is the IK kernel's own code (:func:`redkin._backend.ik.base_pair`), so
the joints are the numbers ``ik_all`` gives. A cell is dropped when its bound
is at least ``U - tol``, kept to the end when it is narrow (the same rule as
the vectorised search), halved otherwise; last the best point is polished. The
certificate is the same: ``gap = distance - min(U - tol, min bound of the cells
kept)``.

Three things the vectorised twin does not do make it fast ("l2" most of all):

* a third cell bound (:func:`curvature`, :func:`_tangent_bound`): the slope
  ``G = dD/deps`` at every evaluated point (closed-form ``q'(eps)``) and an
  enclosure ``[m, M]`` of ``D''`` over the cell by interval arithmetic on the
  closed forms of ``q'`` and ``q''`` in ``t = eps - theta``; then ``D`` is at
  least the higher of the two parabolas of curvature ``m`` tangent at the
  ends, and ``M`` tightens the chord bound's ``K``. Round a minimum ``m > 0``:
  the cells are then certified at once instead of after 10-15 halvings;
* a local minimum first: the slope's root (regula falsi) next to the best
  point of the first cells, before the depth-first search, so that ``U`` is
  close to the optimum from the start (and at the end, instead of the golden
  section, for "l2");
* q1 is fixed on a base, so its own term ``w1 d1^2`` (``w1 |d1|``) bounds
  the whole base below: the nearer base is searched first and the other one
  only if that bound is below ``U`` (else all of it is dropped on the proof).

The NumPy twin is the vectorised round-by-round search in
:mod:`redkin.redundancy.nearest` (it needs the kinematics layer's IK on arrays,
so it lives there); :data:`nearest_compiled` is None without Numba and the
caller runs the twin. They differ in the order the cells are visited and in the
extra bound, so their distances agree within their gaps (the tests check it).
"""
from __future__ import annotations

import math

import numpy as np

from . import NUMBA, kernel
from . import ik as _ik
from . import vmath as V
from .candidates import cand_point, range_point

__all__ = ["nearest_kernel", "nearest_compiled", "fit_seed", "CELL", "STACK", "DEEP", "FULL_TURN"]

PI = math.pi
TAU = 2.0 * math.pi
SQRT2 = math.sqrt(2.0)
#: Width (rad) of the first cells of the compiled search (the depth-first search halves them where needed).
CELL = 0.5
#: Cells the depth-first stack holds; past it a cell is kept unrefined and the gap says so.
STACK = 4096
#: Halvings of cells already STOP wide, per target; past it a cell is kept unrefined and the gap says so. (In a
#: feasible set narrower than ~1e-5 rad at a fully stretched elbow only the first-order bound applies, which its
#: PAD keeps ~1e-7 below the distance however narrow the cells: without this every cell was halved to FLOOR, 2^25
#: cells and 40 s on one target.)
DEEP = 2048
# the constants of redkin.redundancy.nearest (equal values; the tests check them)
EDGE, STOP, FLOOR, TOL, PAD = 1e-9, 1e-8, 1e-14, 1e-10, 1e-7
INF = math.inf
#: A joint whose limits span at least this much (rad) has no limit: its difference is wrapped.
FULL_TURN = TAU - 1e-9
#: A cell whose bound is within this much (rad) of the best distance found is not refined further (l2, max).
GAP_L2, GAP_MAX = 2e-10, 2e-7


def _mod_tau(x):
    """x mod 2 pi in [0, 2 pi) (numpy.mod's sign convention)."""
    return x - TAU * math.floor(x / TAU)


def _range_distance(lo, hi, s, cont, llo, lhi):
    """Distance from s to the values a joint takes in [lo, hi] (mod 2 pi; cut to [llo, lhi] if limited)."""
    width = hi - lo
    if cont:
        u = _mod_tau(s - lo)
        if width >= TAU or u <= width:
            return 0.0
        return min(u - width, TAU - u)
    d = INF
    for k in range(int(math.ceil((llo - hi) / TAU)), int(math.floor((lhi - lo) / TAU)) + 1):
        a = max(lo + k * TAU, llo)
        b = min(hi + k * TAU, lhi)
        if a <= b:
            d = min(d, max(0.0, max(a - s, s - b)))
    return d


def _range_far(lo, hi, s, cont, llo, lhi):
    """The largest |delta| over the values a joint takes in [lo, hi]; inf where the wrap's corner is inside."""
    width = hi - lo
    if cont:
        u = _mod_tau(s + PI - lo)
        if width >= TAU or u <= width:
            return INF
        return max(abs(V.wrap(lo - s)), abs(V.wrap(hi - s)))
    f = -INF
    for k in range(int(math.ceil((llo - hi) / TAU)), int(math.floor((lhi - lo) / TAU)) + 1):
        x = max(lo + k * TAU, llo)
        y = min(hi + k * TAU, lhi)
        if x <= y:
            f = max(f, max(abs(x - s), abs(y - s)))
    return f if f > -INF else INF


def _c3(s2, l2, l3):
    return min(1.0, max(-1.0, (s2 - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)))


def _alpha(S, l2, kk):
    return math.acos(min(1.0, max(-1.0, (S * S + kk) / (2.0 * l2 * max(S, 1e-300)))))


def _imul(alo, ahi, blo, bhi):
    """The product of the intervals [alo, ahi] and [blo, bhi]."""
    p1 = alo * blo
    p2 = alo * bhi
    p3 = ahi * blo
    p4 = ahi * bhi
    return min(min(p1, p2), min(p3, p4)), max(max(p1, p2), max(p3, p4))


def _isq(lo, hi):
    """The square of the interval [lo, hi]."""
    if lo >= 0.0:
        return lo * lo, hi * hi
    if hi <= 0.0:
        return hi * hi, lo * lo
    return 0.0, max(lo * lo, hi * hi)


def _delta_range(lo, hi, s, cont, llo, lhi):
    """The signed difference q - s over the values a joint takes in [lo, hi]: (lo, hi); NaN where it is not smooth.

    On an unlimited joint the wrapped difference, NaN where the range holds the wrap's corner s + pi; on a
    limited one the hull of the pieces in the limits (the joint is continuous in its limits)."""
    width = hi - lo
    if cont:
        u = _mod_tau(s + PI - lo)
        if width >= TAU or u <= width:
            return math.nan, math.nan
        d = V.wrap(lo - s) if abs(lo - s) < 1048576.0 else lo - s - TAU * math.floor((lo - s) / TAU + 0.5)
        return d, d + width
    dlo = INF
    dhi = -INF
    for k in range(int(math.ceil((llo - hi) / TAU)), int(math.floor((lhi - lo) / TAU)) + 1):
        x = max(lo + k * TAU, llo)
        y = min(hi + k * TAU, lhi)
        if x <= y:
            dlo = min(dlo, x - s)
            dhi = max(dhi, y - s)
    if dlo > dhi:
        return math.nan, math.nan
    return dlo, dhi


def curvature(a, b, elbow, R, th, l2, l3, l4, s2lo, s2hi, s, w, cont, llo, lhi, lo, hi, ca, cb):
    """An enclosure [m, M] of D'' over the cell [a, b] of one branch (D the squared distance, "l2"); NaN if none.

    All of q2, q3, q4 depend on eps through t = eps - theta alone (the module docstring's S^2 = R^2 + l4^2
    - 2 l4 R cos t): with P = l2 l3 sin q3 (signed by the elbow), g = 1/2 + (l3^2 - l2^2) / (2 S^2),

    q3' = -l4 R sin t / P,            q3'' = -(l4 R cos t + (S^2 - l2^2 - l3^2) q3'^2 / 2) / P,
    q2' = phi' - g q3',               phi' = l4 (l4 - R cos t) / S^2,    phi'' = l4 (R^2 - l4^2) R sin t / S^4,
    q2'' = phi'' - g' q3' - g q3'',   g' = (l2^2 - l3^2) l4 R sin t / S^4,
    q4' = 1 - q2' - q3',              q4'' = -q2'' - q3'',

    and D'' = sum_j 2 w_j (q_j'^2 + delta_j q_j''), each term by interval arithmetic over the cell's exact
    ranges of sin t, cos t and S^2 (``s2lo``, ``s2hi``) and the joint ranges ``lo``, ``hi`` (4,) of
    :func:`cell_bound` (``ca``, ``cb``: cos t at the ends). None (NaN) where |sin q3| may fall below 1e-3 (the
    reach ends: q3' is unbounded), S^2 below 1e-12 or an unlimited joint's range holds the wrap's corner (D has a
    concave kink there).
    """
    h = b - a
    c3lo = (s2lo - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)
    c3hi = (s2hi - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)
    cm = max(abs(c3lo), abs(c3hi))
    if cm >= 1.0 - 5e-7 or s2lo < 1e-12:     # |sin q3| >= 1e-3 on the cell, or no bound
        return math.nan, math.nan
    klo = l2 * l3 * math.sqrt(1.0 - cm * cm) * (1.0 - 1e-9)
    cn = 0.0 if c3lo <= 0.0 <= c3hi else min(abs(c3lo), abs(c3hi))
    khi = l2 * l3 * math.sqrt(1.0 - cn * cn) * (1.0 + 1e-9)
    plo, phi_ = (klo, khi) if elbow > 0 else (-khi, -klo)
    ipl, iph = 1.0 / phi_, 1.0 / plo                     # 1 / P: P keeps its sign
    # R sin t, R cos t over the cell (exact ranges)
    sa = math.sin(a - th)
    sb = math.sin(b - th)
    smax = 1.0 if _mod_tau(th + 0.5 * PI - a) <= h else max(sa, sb)
    smin = -1.0 if _mod_tau(th - 0.5 * PI - a) <= h else min(sa, sb)
    cmax = 1.0 if _mod_tau(th - a) <= h else max(ca, cb)
    cmin = -1.0 if _mod_tau(th + PI - a) <= h else min(ca, cb)
    rs_lo, rs_hi = R * smin - 1e-15 * R, R * smax + 1e-15 * R
    rc_lo, rc_hi = R * cmin - 1e-15 * R, R * cmax + 1e-15 * R
    i2lo, i2hi = 1.0 / s2hi, 1.0 / s2lo
    i4lo, i4hi = i2lo * i2lo, i2hi * i2hi
    # first derivatives
    x0, x1 = _imul(-l4 * rs_hi, -l4 * rs_lo, ipl, iph)
    d3lo, d3hi = x0, x1                                  # q3'
    x0, x1 = _imul(l4 * (l4 - rc_hi), l4 * (l4 - rc_lo), i2lo, i2hi)
    fplo, fphi = x0, x1                                  # phi'
    kk = 0.5 * (l3 * l3 - l2 * l2)
    glo, ghi = (0.5 + kk * i2lo, 0.5 + kk * i2hi) if kk >= 0.0 else (0.5 + kk * i2hi, 0.5 + kk * i2lo)
    x0, x1 = _imul(glo, ghi, d3lo, d3hi)
    d2lo, d2hi = fplo - x1, fphi - x0                    # q2' = phi' - g q3'
    x0, x1 = _imul(1.0 - ghi, 1.0 - glo, d3lo, d3hi)
    d4lo, d4hi = 1.0 - fphi - x1, 1.0 - fplo - x0        # q4' = 1 - phi' - (1 - g) q3'
    # second derivatives
    q3s_lo, q3s_hi = _isq(d3lo, d3hi)
    x0, x1 = _imul(0.5 * (s2lo - l2 * l2 - l3 * l3), 0.5 * (s2hi - l2 * l2 - l3 * l3), q3s_lo, q3s_hi)
    x0, x1 = _imul(-(l4 * rc_hi + x1), -(l4 * rc_lo + x0), ipl, iph)
    e3lo, e3hi = x0, x1                                  # q3''
    c = l4 * (R * R - l4 * l4)
    x0, x1 = _imul(c * rs_lo, c * rs_hi, i4lo, i4hi) if c >= 0.0 else _imul(c * rs_hi, c * rs_lo, i4lo, i4hi)
    fqlo, fqhi = x0, x1                                  # phi''
    c = (l2 * l2 - l3 * l3) * l4
    x0, x1 = _imul(c * rs_lo, c * rs_hi, i4lo, i4hi) if c >= 0.0 else _imul(c * rs_hi, c * rs_lo, i4lo, i4hi)
    y0, y1 = _imul(x0, x1, d3lo, d3hi)                   # g' q3'
    z0, z1 = _imul(glo, ghi, e3lo, e3hi)                 # g q3''
    e2lo, e2hi = fqlo - y1 - z1, fqhi - y0 - z0          # q2''
    e4lo, e4hi = -e2hi - e3hi, -e2lo - e3lo              # q4''
    mlo = 0.0
    mhi = 0.0
    mag = 0.0
    for j in range(1, 4):
        if w[j] > 0.0:
            if j == 1:
                dl, dh, el, eh = d2lo, d2hi, e2lo, e2hi
            elif j == 2:
                dl, dh, el, eh = d3lo, d3hi, e3lo, e3hi
            else:
                dl, dh, el, eh = d4lo, d4hi, e4lo, e4hi
            xl, xh = _delta_range(lo[j], hi[j], s[j], cont[j], llo[j], lhi[j])
            if not (xl == xl):
                return math.nan, math.nan
            s0, s1 = _isq(dl, dh)
            p0, p1 = _imul(xl, xh, el, eh)
            mlo += 2.0 * w[j] * (s0 + p0)
            mhi += 2.0 * w[j] * (s1 + p1)
            mag += 2.0 * w[j] * (s1 + max(abs(p0), abs(p1)))
    pad = 1e-9 * mag + 1e-300
    return mlo - pad, mhi + pad


def _tangent_bound(Da, Db, Ga, Gb, h, m):
    """min over [0, h] of max(Da + Ga x + m x^2 / 2, Db - Gb (h - x) + m (h - x)^2 / 2): the least a function
    with these end values and slopes and D'' >= m can take on the cell."""
    best = INF
    # candidates: the ends, the crossing of the two parabolas (their difference is linear in x), their vertices
    for k in range(5):
        if k == 0:
            x = 0.0
        elif k == 1:
            x = h
        elif k == 2:
            den = Ga - Gb + m * h
            if den == 0.0:
                continue
            x = -(Da - Db + Gb * h - 0.5 * m * h * h) / den
        elif k == 3:
            if not m > 0.0:
                continue
            x = -Ga / m
        else:
            if not m > 0.0:
                continue
            x = h - Gb / m
        if not (0.0 <= x <= h):
            continue
        pa = Da + Ga * x + 0.5 * m * x * x
        y = h - x
        pb = Db - Gb * y + 0.5 * m * y * y
        best = min(best, max(pa, pb))
    return best


def cell_bound(a, b, Da, Db, Ga, Gb, v1, elbow, R, th, m, n, l2, l3, l4, s, w, cont, llo, lhi, norm_max, lo, hi, cut):
    """A lower bound of the distance measure over the cell [a, b] of one branch, and the q2, q3 spread.

    The scalar form of ``_Problem.lower_bound`` in :mod:`redkin.redundancy.nearest` (its module
    docstring, steps 1-5 and the two bounds). ``Da``, ``Db`` the measure at the ends (inf if
    unknown); ``v1`` the branch's q1 (NaN if unknown); ``elbow`` +-1; ``R``, ``th`` the polar
    (m, n) of the end point in the chain plane; ``s``, ``w``, ``cont``, ``llo``, ``lhi`` (4,) the
    seed, weights, unlimited joints and padded limits; ``lo``, ``hi`` (4,) scratch; ``cut``: a first-order
    bound at or above it is returned at once (the cell is dropped on it; ``inf`` for the full bound). Returns
    ``(bound, spread)``: the bound of the measure (squared distance for l2), the widest q2 / q3
    range (rad).
    """
    h = b - a
    # 1. S^2 = |AC|^2, a sinusoid in eps: exact range
    ca = math.cos(a - th)
    cb = math.cos(b - th)
    cmax = 1.0 if _mod_tau(th - a) <= h else max(ca, cb)
    cmin = -1.0 if _mod_tau(th + PI - a) <= h else min(ca, cb)
    k2 = R * R + l4 * l4
    s2lo = max(k2 - 2.0 * l4 * R * cmax, 0.0)
    s2hi = max(k2 - 2.0 * l4 * R * cmin, 0.0)
    # 2. |q3|, monotone in S^2
    q3lo = math.acos(_c3(s2hi, l2, l3))
    q3hi = math.acos(_c3(s2lo, l2, l3))
    # the q1 and q3 terms first: when they alone reach the cut (their sum, or max, is at most the first-order
    # bound below, also in rounding: the terms are >= 0), the cell is dropped on the same proof without steps 3-5
    lo2 = q3lo - PAD if elbow > 0 else -q3hi - PAD
    hi2 = q3hi + PAD if elbow > 0 else -q3lo + PAD
    n0 = 0.0 if v1 != v1 else _range_distance(v1, v1, s[0], cont[0], llo[0], lhi[0])
    n2 = _range_distance(lo2, hi2, s[2], cont[2], llo[2], lhi[2]) if (math.isfinite(lo2) and math.isfinite(hi2)) \
        else _range_distance(0.0, TAU, s[2], cont[2], llo[2], lhi[2])
    if cut < INF:
        t0 = w[0] * n0 if w[0] > 0.0 else 0.0           # (a joint of weight 0 has no term, as below)
        t2 = w[2] * n2 if w[2] > 0.0 else 0.0
        if not norm_max:
            t0 = t0 * n0 if w[0] > 0.0 else 0.0
            t2 = t2 * n2 if w[2] > 0.0 else 0.0
        part = max(t0, t2) if norm_max else t0 + t2
        if not part < cut:
            return part, 0.0
    # 3. alpha, monotone in S but for one turning point (a maximum)
    kk = l2 * l2 - l3 * l3
    slo = math.sqrt(s2lo)
    shi = math.sqrt(s2hi)
    x0 = _alpha(slo, l2, kk)
    x1 = _alpha(shi, l2, kk)
    alo = min(x0, x1)
    ahi = max(x0, x1)
    if kk > 0.0:
        turn = math.sqrt(kk)
        if slo <= turn <= shi:
            ahi = max(ahi, _alpha(turn, l2, kk))
    # 4. phi, the direction of AC: |d phi / d eps| <= l4 / S
    mid = 0.5 * (a + b)
    phi = math.atan2(n - l4 * math.sin(mid), m - l4 * math.cos(mid))
    r = l4 * 0.5 * h / slo if slo > 1e-12 else INF
    # 5. q2, q3, q4 by interval arithmetic, padded
    lo[0] = v1
    hi[0] = v1
    if elbow > 0:
        lo[1] = phi - r - ahi - PAD
        hi[1] = phi + r - alo + PAD
    else:
        lo[1] = phi - r + alo - PAD
        hi[1] = phi + r + ahi + PAD
    lo[2] = lo2
    hi[2] = hi2
    lo[3] = a - hi[1] - hi[2] - PAD
    hi[3] = b - lo[1] - lo[2] + PAD
    lb1 = 0.0
    wnj = -1.0           # (max) the dominating joint's w near, its index, and the largest w far of the others
    jm = -1
    nearjm = 0.0
    for j in range(4):
        if not (math.isfinite(lo[j]) and math.isfinite(hi[j])):
            lo[j] = 0.0
            hi[j] = TAU
        nj = n0 if j == 0 else (n2 if j == 2 else _range_distance(lo[j], hi[j], s[j], cont[j], llo[j], lhi[j]))
        if w[j] > 0.0:
            if norm_max:
                lb1 = max(lb1, w[j] * nj)
                if w[j] * nj > wnj:
                    wnj = w[j] * nj
                    jm = j
                    nearjm = nj
            else:
                lb1 += w[j] * nj * nj
    spread = max(hi[1] - lo[1], hi[2] - lo[2]) - 2.0 * PAD
    if not lb1 < cut:        # dropped on the first-order bound alone
        return lb1, spread
    if not h > 0.0:          # a cell of no width (an interval narrower than 4 EDGE) holds one point
        return min(Da, Db), spread
    # third ("l2"): D'' in [m, M] on the cell (curvature): the tangent parabolas from both ends, and M for the
    # chord bound's K (where it applies, the Jacobian bound of K is not computed)
    lb3 = -INF
    K = INF
    if not norm_max and math.isfinite(Ga) and math.isfinite(Gb) and math.isfinite(Da) and math.isfinite(Db):
        cm, cM = curvature(a, b, elbow, R, th, l2, l3, l4, s2lo, s2hi, s, w, cont, llo, lhi, lo, hi, ca, cb)
        if cm == cm:
            lb3 = _tangent_bound(Da, Db, Ga, Gb, h, cm) - (1e-14 * (abs(Da) + abs(Db)) + 1e-12 * h * (abs(Ga) + abs(Gb))
                                                           + 1e-30)
            K = max(cM, 0.0)
            if not lb3 < cut:
                return max(lb1, lb3), spread
    # second order: D'' <= K on the cell (the Jacobian bounds of the module docstring)
    s3 = max(min(math.sin(min(max(q3lo - PAD, 0.0), PI)), math.sin(min(max(q3hi + PAD, 0.0), PI))), 0.0)
    if K == INF and s3 > 1e-9 and math.isfinite(Da) and math.isfinite(Db):
        jinv = math.sqrt(s2hi + l3 * l3) / (l2 * l3 * s3)
        b1 = l4 * jinv
        b2 = jinv * (l4 + (l2 + 2.0 * l3) * b1 * b1)
        if not norm_max:
            K = 0.0
            for j in range(1, 4):            # q1 is constant on a branch
                if w[j] > 0.0:
                    d1 = 1.0 + SQRT2 * b1 if j == 3 else b1
                    d2 = SQRT2 * b2 if j == 3 else b2
                    K += 2.0 * w[j] * (d1 * d1 + _range_far(lo[j], hi[j], s[j], cont[j], llo[j], lhi[j]) * d2)
        elif jm >= 0 and nearjm > 0.0:
            other = -INF
            for j in range(4):
                if j != jm and w[j] > 0.0:
                    other = max(other, w[j] * _range_far(lo[j], hi[j], s[j], cont[j], llo[j], lhi[j]))
            if wnj >= other:
                K = 0.0 if jm == 0 else w[jm] * (SQRT2 * b2 if jm == 3 else b2)
    if not math.isfinite(K):
        return max(lb1, lb3), spread
    slope = (Db - Da) / h
    if K > 0.0:
        x = min(max(0.5 * h - slope / K, 0.0), h)
    else:
        x = h if Db < Da else 0.0
    lb2 = Da + (slope - 0.5 * K * h) * x + 0.5 * K * x * x - (1e-14 * abs(Da) + 1e-30)
    return max(max(lb1, lb2), lb3), spread


def _measure(k, e, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, norm_max, q):
    """The distance measure at eps on branch k (inf where the IK fails); q (4,) gets the joints.

    Returns (D, G, status): G = dD/deps for "l2" (NaN for "max" and where sin q3 = 0), from the
    derivatives of :func:`curvature` at the point (R sin t = m sin eps - n cos eps, R cos t = m cos eps +
    n sin eps with (m, n) the end point in the chain plane).
    """
    ew, lce, yp = _ik.eps_terms(z, e, l1, l4)
    b = k // 2
    v = _ik.base_pair(r, v1, ew, lce, yp, h2, 1.0 - 2.0 * b, l2, l3, s_tol, k1, k2, lim, d, ar)
    if k % 2 == 0:
        q[0], q[1], q[2], q[3], st = v[0], v[1], v[2], v[3], v[4]
    else:
        q[0], q[1], q[2], q[3], st = v[5], v[6], v[7], v[8], v[9]
    if st >= _ik.TOO_FAR:
        return INF, math.nan, st
    D = 0.0
    dl2 = 0.0
    dl3 = 0.0
    dl4 = 0.0
    for j in range(4):
        dj = q[j] - s[j]
        if cont[j]:
            dj = V.wrap(dj) if abs(dj) < 1048576.0 else dj - TAU * math.floor(dj / TAU + 0.5)
        if w[j] > 0.0:
            D = max(D, w[j] * abs(dj)) if norm_max else D + w[j] * dj * dj
            if j == 1:
                dl2 = w[j] * dj
            elif j == 2:
                dl3 = w[j] * dj
            elif j == 3:
                dl4 = w[j] * dj
    if norm_max:
        return D, math.nan, st
    P = l2 * l3 * math.sin(q[2])
    if P == 0.0:
        return D, math.nan, st
    mm = (1.0 - 2.0 * b) * r - ar
    nn = z - l1
    ce, se = V.cos_sin_wrapped(ew)
    rs = mm * se - nn * ce
    rc = mm * ce + nn * se
    xp = mm - lce
    S2 = xp * xp + yp * yp
    d3 = -l4 * rs / P
    g = 0.5 + 0.5 * (l3 * l3 - l2 * l2) / S2
    fp = l4 * (l4 - rc) / S2
    d2 = fp - g * d3
    d4 = 1.0 - d2 - d3
    return D, 2.0 * (dl2 * d2 + dl3 * d3 + dl4 * d4), st


def _base_term(v1, s1, w1, cont1, norm_max):
    """The q1 term of the distance measure on a base (q1 = v1 on all of it): a lower bound of the measure there."""
    if v1 != v1:
        return INF
    d1 = v1 - s1
    if cont1:
        d1 = V.wrap(d1) if abs(d1) < 1048576.0 else d1 - TAU * math.floor(d1 / TAU + 0.5)
    if not w1 > 0.0:
        return 0.0
    return w1 * abs(d1) if norm_max else w1 * d1 * d1


def _root(k, xa, Ga, xb, Gb, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, q, steps):
    """The stationary point of D ("l2") between xa and xb, where the slope G goes from Ga < 0 to Gb > 0:
    regula falsi with the Illinois rule (at most ``steps`` steps). Returns (eps, D, G) of the best point evaluated."""
    bx = math.nan
    bD = INF
    bG = math.nan
    side = 0
    for _ in range(steps):
        x = (xa * Gb - xb * Ga) / (Gb - Ga)
        if not (xa < x < xb):
            x = 0.5 * (xa + xb)
        D, G, _ = _measure(k, x, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, False, q)
        if D < bD:
            bx, bD, bG = x, D, G
        if not (G == G):
            break
        if G < 0.0:
            xa, Ga = x, G
            if side == -1:
                Gb *= 0.5
            side = -1
        elif G > 0.0:
            xb, Gb = x, G
            if side == 1:
                Ga *= 0.5
            side = 1
        else:
            break
        if xb - xa <= 4e-16 * (1.0 + abs(x)):
            break
    return bx, bD, bG


def _polish(k, e, De, Ge, lo, hi, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, q, steps):
    """The local minimum of D ("l2") next to e in [lo, hi] (e's neighbours on the side its slope Ge points to):
    ``_root`` where the slope changes sign there. Returns (eps, D, G): e, De, Ge if nothing better is found."""
    if not (Ge == Ge) or Ge == 0.0:
        return e, De, Ge
    x = lo if Ge > 0.0 else hi
    if x == e:
        return e, De, Ge
    Dx, Gx, _ = _measure(k, x, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, False, q)
    bx, bD, bG = (x, Dx, Gx) if Dx < De else (e, De, Ge)
    if Gx == Gx and (Gx < 0.0) != (Ge < 0.0) and Gx != 0.0:
        xa, Ga, xb, Gb = (x, Gx, e, Ge) if Ge > 0.0 else (e, Ge, x, Gx)     # (one call site: one compiled copy)
        y, Dy, Gy = _root(k, xa, Ga, xb, Gb, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, q,
                          steps)
        if Dy < bD:
            bx, bD, bG = y, Dy, Gy
    return bx, bD, bG


def nearest_kernel(P, S, H1, H2, given, geo, w, norm_max, allowed, restrict, h2a, rho2, ca, sa, delta2,
                   DIST, GAP, EPS, BR, Q, ST):
    """The certified nearest solution of every target (module docstring), each from its seed alone.

    P (N, 3) targets in the base frame O (m); S (N, 4) seeds, fitted into their limits here, in place
    (:func:`fit_seed`); H1, H2 (N,) the free-joint hints (rad), set here to the fitted seed's q1 / q2 in
    the limits unless ``given`` (2,) bool says they are given; ``geo`` the packed geometry (the unlimited
    joints and the limits padded by 1e-6 rad follow from it); ``w`` (4,) weights; ``norm_max`` True
    for "max", False for "l2"; ``allowed`` (4,) bool per branch; ``restrict`` (3,): (1, lo, hi)
    to keep only eps in [lo, hi] mod 2 pi, (0, ., .) for none; ``h2a`` (the arm's default q2 hint),
    ``rho2``, ``ca``, ``sa``, ``delta2``: the constants of the exact eps sets, computed per target here
    by the code of :func:`redkin._backend.candidates.range_arcs` (the same arcs). Writes per target DIST (the
    distance, inf where none), GAP (certified, NaN where none), EPS (rad in (-pi, pi]; NaN where
    none), BR (branch index, -1 where none), Q (N, 4) and ST (uint8 status; 0 where none).
    """
    l1, l2, l3, l4, s_tol, k1, k2, lim = _ik.kernel_consts(geo)
    d = _ik.lateral(geo, 12)
    ar = _ik.radial(geo, 12)            # the radial offset a: the end point at m = base rho - a in the chain plane
    cont = np.empty(4, np.bool_)
    llo = np.empty(4)
    lhi = np.empty(4)
    for j in range(4):
        cont[j] = lim[2 * j + 1] - lim[2 * j] >= FULL_TURN
        llo[j] = lim[2 * j] - 1e-6
        lhi[j] = lim[2 * j + 1] + 1e-6
    # the depth-first stack: cell ends, end values, branch, interval
    sa_ = np.empty(STACK)
    sb = np.empty(STACK)
    sda = np.empty(STACK)
    sdb = np.empty(STACK)
    sga = np.empty(STACK)
    sgb = np.empty(STACK)
    sk = np.empty(STACK, np.int64)
    si = np.empty(STACK, np.int64)
    # the arcs of one target (candidates, then arcs) and its intervals: ends and branch (at most one per arc and
    # restriction piece)
    nk = 2 * rho2.shape[0] + 2 + 2 * ca.shape[0] + 4 * delta2.shape[0]
    C = np.empty((1, 2, nk))
    alo = np.empty(2 * nk)
    ahi = np.empty(2 * nk)
    rows = np.empty(2 * nk, np.int64)
    aok = np.empty((2 * nk, 2), np.bool_)
    cap = 8 * (alo.shape[0] + 4)
    ilo = np.empty(cap)
    ihi = np.empty(cap)
    ik_ = np.empty(cap, np.int64)
    lo = np.empty(4)
    hi = np.empty(4)
    q = np.empty(4)
    MB = np.empty(2)
    RB = np.empty(2)
    TB = np.empty(2)
    s = np.empty(4)
    for t in range(P.shape[0]):
        fit_seed(S, t, lim, cont, H1, H2, given)
        x, y, z = P[t, 0], P[t, 1], P[t, 2]
        for j in range(4):
            s[j] = S[t, j]
        h2 = H2[t]
        cand_point(x, y, z, l1, l2, l3, l4, d, ar, rho2, ca, sa, delta2, False, C, 0)
        M = range_point(x, y, z, H1[t], h2a, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, C[0], 0, alo, ahi, rows,
                         aok, 0)
        j0 = 0
        r, v1p, v1m, _, _, _ = _ik.shared_terms(x, y, z, 0.0, H1[t], l1, l4, lim[0], lim[1], d)
        nn = z - l1
        for bb in range(2):                      # the end point in the chain plane per base: m, and polar R, theta
            MB[bb] = (r if bb == 0 else -r) - ar
            RB[bb] = math.hypot(MB[bb], nn)
            TB[bb] = math.atan2(nn, MB[bb])
        # ---- the feasible intervals of every allowed branch, from the arcs of base b
        ni = 0
        for b in range(2):
            j1 = j0
            while j1 < M and rows[j1] == b:
                j1 += 1
            na = j1 - j0
            for el in range(2):
                k = 2 * b + el
                if not allowed[k] or na == 0:
                    continue
                first_off = -1
                nall = 0
                for jj in range(j0, j1):
                    if aok[jj, el]:
                        nall += 1
                    elif first_off < 0:
                        first_off = jj - j0
                if nall == 0:
                    continue
                if nall == na:
                    ni = _add(ilo, ihi, ik_, ni, PI, 3.0 * PI, k, restrict)
                    continue
                cur = False
                c0 = 0.0
                c1 = 0.0
                for u in range(na):              # round the circle from the first excluded arc
                    jj = j0 + (first_off + u) % na
                    turn = TAU if first_off + u >= na else 0.0
                    if aok[jj, el]:
                        if not cur:
                            c0 = alo[jj] + turn
                            cur = True
                        c1 = ahi[jj] + turn
                    elif cur:
                        ni = _add(ilo, ihi, ik_, ni, c0, c1, k, restrict)
                        cur = False
                if cur:
                    ni = _add(ilo, ihi, ik_, ni, c0, c1, k, restrict)
            j0 = j1
        # ---- the first cells, their ends evaluated
        U = INF
        bestE = math.nan
        bestK = -1
        bestI = -1
        bestG = math.nan
        bstep = 0.0
        lower = INF
        width = 0.0
        top = 0
        deep = 0
        # q1 is fixed on a base: its own term bounds the whole base below. The nearer base first, then the
        # other one only if that bound is below the best distance found (its intervals are dropped on the proof)
        lbase0 = _base_term(v1p, s[0], w[0], cont[0], norm_max)
        lbase1 = _base_term(v1m, s[0], w[0], cont[0], norm_max)
        first = 0 if lbase0 <= lbase1 else 1
        polished = False
        for ps in range(3):
            if ps > 0 and not polished and bestK >= 0 and not norm_max:   # a local minimum first ("l2"): a low
                v1 = v1p if bestK < 2 else v1m                              # U prunes the most cells
                e1, D1, G1 = _polish(bestK, bestE, U, bestG, max(ilo[bestI], bestE - bstep),
                                     min(ihi[bestI], bestE + bstep), r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2,
                                     lim, d, ar, s, w, cont, q, 6)
                if D1 < U:
                    U, bestE, bestG = D1, e1, G1
                polished = True
            if ps == 2:
                break
            bsel = first if ps == 0 else 1 - first
            if U < INF and not (lbase1 if bsel == 1 else lbase0) < U - (1e-30 + 1e-12 * U):
                continue
            for i in range(ni):
                if ik_[i] // 2 != bsel:
                    continue
                a0, b0, k = ilo[i], ihi[i], ik_[i]
                if b0 - a0 < TAU - 4 * EDGE:
                    if b0 - a0 > 4 * EDGE:
                        a0 += EDGE
                        b0 -= EDGE
                    else:
                        a0 = b0 = 0.5 * (a0 + b0)
                    ilo[i], ihi[i] = a0, b0
                v1 = v1p if k < 2 else v1m
                cnt = max(1, int(math.ceil((b0 - a0) / CELL)))
                step = (b0 - a0) / cnt
                ep, Dp, Gp = a0, INF, math.nan
                for c in range(cnt + 1):             # the cell ends a0, ..., b0 (one call site: one compiled copy)
                    en = a0 if c == 0 else (b0 if c == cnt else a0 + step * c)
                    Dn, Gn, _ = _measure(k, en, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont,
                                         norm_max, q)
                    if Dn < U:
                        U, bestE, bestK, bestI, bestG, bstep = Dn, en, k, i, Gn, step
                    if c == 0:
                        pass
                    elif top < STACK:
                        sa_[top], sb[top], sda[top], sdb[top], sk[top], si[top] = ep, en, Dp, Dn, k, i
                        sga[top], sgb[top] = Gp, Gn
                        top += 1
                    else:                            # no room: the cell's bound stands in for it
                        lb, _ = cell_bound(ep, en, Dp, Dn, Gp, Gn, v1, 1.0 if k % 2 == 0 else -1.0, RB[k // 2],
                                           TB[k // 2], MB[k // 2], nn, l2, l3, l4, s, w, cont, llo, lhi, norm_max, lo,
                                           hi, INF)
                        lower = min(lower, lb)
                    ep, Dp, Gp = en, Dn, Gn
        # ---- depth first: drop, keep or halve
        while top > 0:
            top -= 1
            a0, b0, Da, Db, k, i = sa_[top], sb[top], sda[top], sdb[top], sk[top], si[top]
            Ga, Gb = sga[top], sgb[top]
            cut = U - (1e-30 + 1e-12 * (U if U < INF else 0.0))    # no incumbent yet (U = inf): every cell kept
            lb, spread = cell_bound(a0, b0, Da, Db, Ga, Gb, v1p if k < 2 else v1m, 1.0 if k % 2 == 0 else -1.0,
                                    RB[k // 2], TB[k // 2], MB[k // 2], nn, l2, l3, l4, s, w, cont, llo, lhi, norm_max,
                                    lo, hi, cut)
            if not lb < cut:
                continue
            h = b0 - a0
            # kept to the end: its bound within the target gap of U (then the gap is that small), or narrow
            # by the vectorised search's rule (STOP wide in eps, q2 and q3, and for l2 its bound within TOL
            # of its ends), or FLOOR wide
            if norm_max:
                close = U - lb <= GAP_MAX
            else:
                close = math.sqrt(U) - math.sqrt(max(lb, 0.0)) <= GAP_L2
            narrow = h <= STOP and not spread > STOP
            if narrow and not norm_max:
                narrow = min(Da, Db) - lb <= 2.0 * math.sqrt(U) * TOL + TOL * TOL
            if close or narrow or h <= FLOOR:
                lower = min(lower, lb)
                width = max(width, h)
                continue
            if h <= STOP:                        # past STOP: at most DEEP more halvings per target (then kept)
                deep += 1
                if deep > DEEP:
                    lower = min(lower, lb)
                    width = max(width, h)
                    continue
            if top + 2 > STACK:
                lower = min(lower, lb)
                width = max(width, h)
                continue
            em = 0.5 * (a0 + b0)
            Dm, Gm, _ = _measure(k, em, r, v1p if k < 2 else v1m, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s,
                                 w, cont, norm_max, q)
            if Dm < U:
                U, bestE, bestK, bestI, bestG = Dm, em, k, i, Gm
            if Da <= Db:                         # the half with the lower end first (pushed last)
                sa_[top], sb[top], sda[top], sdb[top], sk[top], si[top] = em, b0, Dm, Db, k, i
                sa_[top + 1], sb[top + 1], sda[top + 1], sdb[top + 1], sk[top + 1], si[top + 1] = a0, em, Da, Dm, k, i
                sga[top], sgb[top], sga[top + 1], sgb[top + 1] = Gm, Gb, Ga, Gm
            else:
                sa_[top], sb[top], sda[top], sdb[top], sk[top], si[top] = a0, em, Da, Dm, k, i
                sa_[top + 1], sb[top + 1], sda[top + 1], sdb[top + 1], sk[top + 1], si[top + 1] = em, b0, Dm, Db, k, i
                sga[top], sgb[top], sga[top + 1], sgb[top + 1] = Ga, Gm, Gm, Gb
            top += 2
        if bestK < 0:
            DIST[t], GAP[t], EPS[t], BR[t], ST[t] = INF, math.nan, math.nan, -1, 0
            for j in range(4):
                Q[t, j] = math.nan
            continue
        Ubb = U
        # ---- polish next to the best point: the slope's root ("l2"), golden section ("max")
        hw = 4.0 * max(width, STOP)
        ga = max(ilo[bestI], bestE - hw)
        gb = min(ihi[bestI], bestE + hw)
        v1 = v1p if bestK < 2 else v1m
        if not norm_max and bestG == bestG:      # ("l2" where the slope is known: no golden section)
            e1, D1, _ = _polish(bestK, bestE, U, bestG, ga, gb, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d,
                                ar, s, w, cont, q, 12)
            if D1 < U:
                U, bestE = D1, e1
            ga = gb = bestE
        if ga < gb:
            g = (math.sqrt(5.0) - 1.0) / 2.0
            gc = gb - g * (gb - ga)
            gd = ga + g * (gb - ga)
            fc = fd = INF
            dnext = False                        # the point evaluated next: gd (True) or gc
            for it in range(26):                 # gc, gd, then 24 steps (one call site: one compiled copy)
                fx, _, _ = _measure(bestK, gd if dnext else gc, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d,
                                    ar, s, w, cont, norm_max, q)
                if dnext:
                    fd = fx
                else:
                    fc = fx
                if it == 0:
                    dnext = True
                    continue
                if it == 25:
                    break
                if fc <= fd:
                    gb = gd
                    gd = gc
                    fd = fc
                    gc = gb - g * (gb - ga)
                    dnext = False
                else:
                    ga = gc
                    gc = gd
                    fc = fd
                    gd = ga + g * (gb - ga)
                    dnext = True
            if fc <= fd and fc < U:
                U, bestE = fc, gc
            elif fd < fc and fd < U:
                U, bestE = fd, gd
        _, _, st = _measure(bestK, bestE, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, norm_max,
                            q)
        bound = min(Ubb - (1e-30 + 1e-12 * Ubb), lower)
        if norm_max:
            dist = U
            gap = U - max(bound, 0.0)
        else:
            dist = math.sqrt(U)
            gap = dist - math.sqrt(max(bound, 0.0))
        DIST[t], GAP[t], EPS[t], BR[t], ST[t] = dist, max(gap, 0.0), V.wrap(bestE), bestK, st
        for j in range(4):
            Q[t, j] = q[j]


def _bound(a, b, Da, Db, Ga, Gb, k, v1p, v1m, r, ar, nn, l2, l3, l4, s, w, cont, llo, lhi, norm_max, lo, hi, cut):
    """:func:`cell_bound` for branch index k (base from k // 2, elbow from k % 2)."""
    m = (r if k < 2 else -r) - ar
    return cell_bound(a, b, Da, Db, Ga, Gb, v1p if k < 2 else v1m, 1.0 if k % 2 == 0 else -1.0, math.hypot(m, nn),
                      math.atan2(nn, m), m, nn, l2, l3, l4, s, w, cont, llo, lhi, norm_max, lo, hi, cut)


def fit_seed(S, t, lim, cont, H1, H2, given):
    """Seed t into its limits and its default hints, in place (the compiled form of ik_nearest's preparation).

    S (N, 4) rad: a limited joint's value outside its limits (``lim`` the 8 limits lo1, hi1, ..., lo4,
    hi4) becomes its equivalent +-2 pi inside, if there is one (``_seed_into_limits`` of
    :mod:`redkin.redundancy.nearest`); H1, H2 (N,) get the fitted seed's q1 / q2 clipped into the limits
    unless ``given`` (2,) says so.
    """
    for j in range(4):
        v = S[t, j]
        lo = lim[2 * j]
        hi = lim[2 * j + 1]
        if cont[j] or (lo <= v <= hi):
            continue
        wv = V.wrap(v) if abs(v) < 1048576.0 else v - TAU * math.floor(v / TAU + 0.5)
        for k in (0.0, -TAU, TAU):
            u = wv + k
            if lo <= u <= hi:
                S[t, j] = u
                break
    if not given[0]:
        H1[t] = min(max(S[t, 0], lim[0]), lim[1])
    if not given[1]:
        H2[t] = min(max(S[t, 1], lim[2]), lim[3])


def _add(ilo, ihi, ik_, ni, a, b, k, restrict):
    """Append the interval [a, b] of branch k (cut to the restriction, if any) to the rows; the new count."""
    if restrict[0] == 0.0:
        ilo[ni], ihi[ni], ik_[ni] = a, b, k
        return ni + 1
    full = b - a >= TAU
    for sh in range(-2, 3):
        x = restrict[1] + sh * TAU
        y = restrict[2] + sh * TAU
        if not full:
            x = max(x, a)
            y = min(y, b)
        if x <= y and (not full or sh == 0) and ni < ilo.shape[0]:
            ilo[ni], ihi[ni], ik_[ni] = x, y, k
            ni += 1
    return ni


def _one_version(disp):
    """The Numba dispatcher ``disp`` typed at its call sites without literal types, so that it compiles once.

    Numba types a call from compiled code with the arguments' literal types where it has them (``bestK = -1``
    before the search unifies it with int64, a constant ``6``), and compiles one more copy of the callee and of
    everything it calls for each; these callees of the kernel take plain int64, float64 and bool."""
    template = disp.get_call_template
    unlit = NUMBA.types.unliteral

    def typed(args, kws):
        return template(tuple(unlit(a) for a in args), {k: unlit(v) for k, v in kws.items()})

    disp.get_call_template = typed
    return disp


nearest_compiled = None
if NUMBA is not None:
    _jit = dict(cache=True, error_model="numpy", nogil=True, forceinline=False)
    (_mod_tau, _range_distance, _range_far, _c3, _alpha, _imul, _isq, _delta_range, curvature, _tangent_bound,
     cell_bound, _measure, _add, _root, _polish, _base_term, fit_seed) = (
        _one_version(NUMBA.njit(**_jit)(f)) for f in (_mod_tau, _range_distance, _range_far, _c3, _alpha, _imul, _isq,
                                                      _delta_range, curvature, _tangent_bound, cell_bound, _measure,
                                                      _add, _root, _polish, _base_term, fit_seed))
    nearest_compiled = kernel("d2 d2w d1w d1w ?1 d1 d1 ? ?1 d1 d d1 d1 d1 d1 d1w d1w d1w q1w d2w B1w", **_jit)(
        nearest_kernel)

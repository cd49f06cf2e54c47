"""The certified nearest-IK search of :func:`redkin.redundancy.ik_nearest` as one compiled kernel (arms of 3 links).

:func:`nearest_kernel` runs, per target, the interval branch and bound of
:mod:`redkin.redundancy.nearest` (whose module docstring states the bounds and
the certificate) in scalar code: the feasible intervals are merged from the
flat arcs of :func:`redkin._backend.candidates.range_arcs`, cut into cells of
at most :data:`CELL` rad, and searched depth first with the cell bounds of
:func:`cell_bound` (first order: the seed's distance to each joint's range on
the cell; second order: the chord minus ``(K/2)(e - a)(b - e)``). The IK at a
point is the IK kernel's own code (:func:`redkin._backend.ik.base_pair`), so
the joints are the numbers ``ik_all`` gives. A cell is dropped when its bound
is at least ``U - tol``, kept to the end when it is narrow (the same rule as
the vectorised search), halved otherwise; last a golden-section search polishes
the best point. The certificate is the same: ``gap = distance - min(U - tol,
min bound of the cells kept)``.

The NumPy twin is the vectorised round-by-round search in
:mod:`redkin.redundancy.nearest` (it needs the kinematics layer's IK on arrays,
so it lives there); :data:`nearest_compiled` is None without Numba and the
caller runs the twin. The two differ only in the order the cells are visited,
so their distances agree within their gaps (the tests check it).
"""
from __future__ import annotations

import math

import numpy as np

from . import NUMBA, kernel
from . import ik as _ik
from . import vmath as V

__all__ = ["nearest_kernel", "nearest_compiled", "fit_seeds", "fit_seeds_compiled", "CELL", "STACK"]

PI = math.pi
TAU = 2.0 * math.pi
SQRT2 = math.sqrt(2.0)
#: Width (rad) of the first cells of the compiled search (the depth-first search halves them where needed).
CELL = 0.25
#: Cells the depth-first stack holds; past it a cell is kept unrefined and the gap says so.
STACK = 4096
# the constants of redkin.redundancy.nearest (equal values; the tests check them)
EDGE, STOP, FLOOR, TOL, PAD = 1e-9, 1e-8, 1e-14, 1e-10, 1e-7
INF = math.inf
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


def cell_bound(a, b, Da, Db, v1, elbow, R, th, m, n, l2, l3, l4, s, w, cont, llo, lhi, norm_max, lo, hi, cut):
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
        lo[2] = q3lo - PAD
        hi[2] = q3hi + PAD
    else:
        lo[1] = phi - r + alo - PAD
        hi[1] = phi + r + ahi + PAD
        lo[2] = -q3hi - PAD
        hi[2] = -q3lo + PAD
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
        nj = 0.0 if (j == 0 and v1 != v1) else _range_distance(lo[j], hi[j], s[j], cont[j], llo[j], lhi[j])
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
    # second order: D'' <= K on the cell (the Jacobian bounds of the module docstring)
    s3 = max(min(math.sin(min(max(q3lo - PAD, 0.0), PI)), math.sin(min(max(q3hi + PAD, 0.0), PI))), 0.0)
    K = INF
    if s3 > 1e-9 and math.isfinite(Da) and math.isfinite(Db):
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
        return lb1, spread
    slope = (Db - Da) / h
    if K > 0.0:
        x = min(max(0.5 * h - slope / K, 0.0), h)
    else:
        x = h if Db < Da else 0.0
    lb2 = Da + (slope - 0.5 * K * h) * x + 0.5 * K * x * x - (1e-14 * abs(Da) + 1e-30)
    return max(lb1, lb2), spread


def _measure(k, e, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, norm_max, q):
    """The distance measure at eps on branch k (inf where the IK fails); q (4,) gets the joints. Returns (D, status)."""
    ew, lce, yp = _ik.eps_terms(z, e, l1, l4)
    b = k // 2
    v = _ik.base_pair(r, v1, ew, lce, yp, h2, 1.0 - 2.0 * b, l2, l3, s_tol, k1, k2, lim, d, ar)
    if k % 2 == 0:
        q[0], q[1], q[2], q[3], st = v[0], v[1], v[2], v[3], v[4]
    else:
        q[0], q[1], q[2], q[3], st = v[5], v[6], v[7], v[8], v[9]
    if st >= _ik.TOO_FAR:
        return INF, st
    D = 0.0
    for j in range(4):
        dj = q[j] - s[j]
        dj = abs(V.wrap(dj)) if cont[j] else abs(dj)
        if w[j] > 0.0:
            D = max(D, w[j] * dj) if norm_max else D + w[j] * dj * dj
    return D, st


def nearest_kernel(P, S, H1, H2, geo, w, cont, llo, lhi, norm_max, allowed, restrict, alo, ahi, rows, aok,
                   DIST, GAP, EPS, BR, Q, ST):
    """The certified nearest solution of every target (module docstring).

    P (N, 3) targets in the base frame O (m); S (N, 4) seeds (in their limits); H1, H2 (N,) the
    free-joint hints (rad); ``geo`` the packed geometry; ``w`` (4,) weights; ``cont`` (4,) bool,
    the unlimited joints; ``llo``, ``lhi`` (4,) the limits padded by 1e-6 rad; ``norm_max`` True
    for "max", False for "l2"; ``allowed`` (4,) bool per branch; ``restrict`` (3,): (1, lo, hi)
    to keep only eps in [lo, hi] mod 2 pi, (0, ., .) for none; ``alo``, ``ahi``, ``rows``, ``aok``
    the flat arcs of :func:`redkin._backend.candidates.range_arcs`. Writes per target DIST (the
    distance, inf where none), GAP (certified, NaN where none), EPS (rad in (-pi, pi]; NaN where
    none), BR (branch index, -1 where none), Q (N, 4) and ST (uint8 status; 0 where none).
    """
    l1, l2, l3, l4, s_tol, k1, k2, lim = _ik.kernel_consts(geo)
    d = _ik.lateral(geo, 12)
    ar = _ik.radial(geo, 12)            # the radial offset a: the end point at m = base rho - a in the chain plane
    N = P.shape[0]
    # the depth-first stack: cell ends, end values, branch, interval
    sa = np.empty(STACK)
    sb = np.empty(STACK)
    sda = np.empty(STACK)
    sdb = np.empty(STACK)
    sk = np.empty(STACK, np.int64)
    si = np.empty(STACK, np.int64)
    # the intervals of one target: ends and branch (at most one per arc and restriction piece)
    cap = 8 * (alo.shape[0] + 4)
    ilo = np.empty(cap)
    ihi = np.empty(cap)
    ik_ = np.empty(cap, np.int64)
    lo = np.empty(4)
    hi = np.empty(4)
    q = np.empty(4)
    s = np.empty(4)
    M = rows.shape[0]
    j0 = 0
    for t in range(N):
        x, y, z = P[t, 0], P[t, 1], P[t, 2]
        for j in range(4):
            s[j] = S[t, j]
        h2 = H2[t]
        r, v1p, v1m, _, _, _ = _ik.shared_terms(x, y, z, 0.0, H1[t], l1, l4, lim[0], lim[1], d)
        nn = z - l1
        # ---- the feasible intervals of every allowed branch, from the arcs of base b
        ni = 0
        for b in range(2):
            j1 = j0
            while j1 < M and rows[j1] == 2 * t + b:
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
        lower = INF
        width = 0.0
        top = 0
        for i in range(ni):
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
            ep = a0
            Dp, _ = _measure(k, ep, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, norm_max, q)
            if Dp < U:
                U, bestE, bestK, bestI = Dp, ep, k, i
            for c in range(cnt):
                en = b0 if c == cnt - 1 else a0 + step * (c + 1)
                Dn, _ = _measure(k, en, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, norm_max,
                                 q)
                if Dn < U:
                    U, bestE, bestK, bestI = Dn, en, k, i
                if top < STACK:
                    sa[top], sb[top], sda[top], sdb[top], sk[top], si[top] = ep, en, Dp, Dn, k, i
                    top += 1
                else:                            # no room: the cell's bound stands in for it
                    lb, _ = _bound(ep, en, Dp, Dn, k, v1p, v1m, r, ar, nn, l2, l3, l4, s, w, cont, llo, lhi, norm_max,
                                   lo, hi, INF)
                    lower = min(lower, lb)
                ep, Dp = en, Dn
        # ---- depth first: drop, keep or halve
        while top > 0:
            top -= 1
            a0, b0, Da, Db, k, i = sa[top], sb[top], sda[top], sdb[top], sk[top], si[top]
            cut = U - (1e-30 + 1e-12 * U)
            lb, spread = _bound(a0, b0, Da, Db, k, v1p, v1m, r, ar, nn, l2, l3, l4, s, w, cont, llo, lhi, norm_max,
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
            if top + 2 > STACK:
                lower = min(lower, lb)
                width = max(width, h)
                continue
            em = 0.5 * (a0 + b0)
            Dm, _ = _measure(k, em, r, v1p if k < 2 else v1m, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w,
                             cont, norm_max, q)
            if Dm < U:
                U, bestE, bestK, bestI = Dm, em, k, i
            if Da <= Db:                         # the half with the lower end first (pushed last)
                sa[top], sb[top], sda[top], sdb[top], sk[top], si[top] = em, b0, Dm, Db, k, i
                sa[top + 1], sb[top + 1], sda[top + 1], sdb[top + 1], sk[top + 1], si[top + 1] = a0, em, Da, Dm, k, i
            else:
                sa[top], sb[top], sda[top], sdb[top], sk[top], si[top] = a0, em, Da, Dm, k, i
                sa[top + 1], sb[top + 1], sda[top + 1], sdb[top + 1], sk[top + 1], si[top + 1] = em, b0, Dm, Db, k, i
            top += 2
        if bestK < 0:
            DIST[t], GAP[t], EPS[t], BR[t], ST[t] = INF, math.nan, math.nan, -1, 0
            for j in range(4):
                Q[t, j] = math.nan
            continue
        Ubb = U
        # ---- polish: golden section next to the best point
        hw = 4.0 * max(width, STOP)
        ga = max(ilo[bestI], bestE - hw)
        gb = min(ihi[bestI], bestE + hw)
        v1 = v1p if bestK < 2 else v1m
        g = (math.sqrt(5.0) - 1.0) / 2.0
        gc = gb - g * (gb - ga)
        gd = ga + g * (gb - ga)
        fc, _ = _measure(bestK, gc, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, norm_max, q)
        fd, _ = _measure(bestK, gd, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, norm_max, q)
        for _ in range(24):
            if fc <= fd:
                gb = gd
                gd = gc
                fd = fc
                gc = gb - g * (gb - ga)
                fc, _ = _measure(bestK, gc, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont,
                                 norm_max, q)
            else:
                ga = gc
                gc = gd
                fc = fd
                gd = ga + g * (gb - ga)
                fd, _ = _measure(bestK, gd, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont,
                                 norm_max, q)
        if fc <= fd and fc < U:
            U, bestE = fc, gc
        elif fd < fc and fd < U:
            U, bestE = fd, gd
        _, st = _measure(bestK, bestE, r, v1, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar, s, w, cont, norm_max, q)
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


def _bound(a, b, Da, Db, k, v1p, v1m, r, ar, nn, l2, l3, l4, s, w, cont, llo, lhi, norm_max, lo, hi, cut):
    """:func:`cell_bound` for branch index k (base from k // 2, elbow from k % 2)."""
    m = (r if k < 2 else -r) - ar
    return cell_bound(a, b, Da, Db, v1p if k < 2 else v1m, 1.0 if k % 2 == 0 else -1.0, math.hypot(m, nn),
                      math.atan2(nn, m), m, nn, l2, l3, l4, s, w, cont, llo, lhi, norm_max, lo, hi, cut)


def fit_seeds(S, lo, hi, cont, H1, H2, given1, given2):
    """Seeds into their limits and the default hints, in place (the compiled form of ik_nearest's preparation).

    S (N, 4) rad: a limited joint's value outside [lo, hi] becomes its equivalent +-2 pi inside,
    if there is one (``_seed_into_limits`` of :mod:`redkin.redundancy.nearest`); H1, H2 (N,) get
    the fitted seed's q1 / q2 clipped into the limits unless ``given1`` / ``given2``.
    """
    for t in range(S.shape[0]):
        for j in range(4):
            v = S[t, j]
            if cont[j] or (lo[j] <= v <= hi[j]):
                continue
            wv = V.wrap(v) if abs(v) < 1048576.0 else v - TAU * math.floor(v / TAU + 0.5)
            for k in (0.0, -TAU, TAU):
                u = wv + k
                if lo[j] <= u <= hi[j]:
                    S[t, j] = u
                    break
        if not given1:
            H1[t] = min(max(S[t, 0], lo[0]), hi[0])
        if not given2:
            H2[t] = min(max(S[t, 1], lo[1]), hi[1])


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


nearest_compiled = fit_seeds_compiled = None
if NUMBA is not None:
    _jit = dict(cache=True, error_model="numpy", nogil=True)
    _mod_tau, _range_distance, _range_far, _c3, _alpha, cell_bound, _measure, _bound, _add = (
        NUMBA.njit(**_jit)(f) for f in (_mod_tau, _range_distance, _range_far, _c3, _alpha, cell_bound, _measure,
                                       _bound, _add))
    nearest_compiled = kernel("d2 d2 d1 d1 d1 d1 ?1 d1 d1 ? ?1 d1 d1 d1 q1 ?2 d1w d1w d1w q1w d2w B1w", **_jit)(
        nearest_kernel)
    fit_seeds_compiled = kernel("d2w d1 d1 ?1 d1w d1w ? ?", **_jit)(fit_seeds)

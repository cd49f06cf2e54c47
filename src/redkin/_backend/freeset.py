"""Compiled g(eps) of the n = 3 collision-free eps sets: IK of one branch, the clearances, the cells and the roots.

:mod:`redkin.obstacles.freeset` finds the eps where ``g(eps) = min(clearance - margin, self-clearance)``
changes sign along each feasible interval of a (target, branch) row: a grid of cells, halved where a
Lipschitz bound does not decide them, then the Illinois roots in the cells whose ends differ in sign.
Its NumPy path evaluates g by batches (the IK kernel, then the clearance kernels, between them arrays of
(N, 4, 4) joints for both bases); one call per refinement level and per root iteration. Here the same
arithmetic runs per (row, eps) in one compiled function, :func:`g_one`: the IK of the row's branch
(:func:`redkin._backend.ik.shared_terms` and :func:`~redkin._backend.ik.base_pair`, the batch kernel's
operations), the chain points and the distances of :mod:`redkin._backend.distance`
(``chain_points_q``, ``obstacle_clearances_row``, ``self_clearances_row``), so that every g is the NumPy path's float, bit for bit, and

* :func:`evaluate` computes g and q2 at many (row, eps) pairs (the grid's nodes);
* :func:`refine` runs the cell refinement of every initial cell depth first (its cells come out in
  (interval, lo) order, the order the NumPy path sorts them into);
* :func:`roots` runs the Illinois iteration of each bracket to its end, one after the other.

Each does what the NumPy path does to each cell or bracket (they are independent of one another), so the
results are equal. For arms of 3 links without offsets (the fused FK); None without Numba.
"""
from __future__ import annotations

import math

import numpy as np

from . import NUMBA, kernel
from . import distance as D
from . import ik as K

__all__ = ["refine", "roots", "context", "COMPILED_FREESET"]

TAU = 2.0 * math.pi
#: The IK's TOO_FAR bit: a status at or above it is invalid (:mod:`redkin._backend.ik`).
TOO_FAR = K.TOO_FAR
#: m: a term's bound decides a cell only where it clears 0 by more than this (far above the rounding of g).
TINY = 1e-12
#: Initial cells tried as one block by :func:`refine_kernel` (4 x 4 deg).
BLOCK = 4


def row_terms(P, H1, geo, i, k):
    """The IK terms of target ``i``, branch ``k`` that do not depend on eps: (z, rho, q1 of the branch's base)
    (:func:`redkin._backend.ik.shared_terms`)."""
    r, v1p, v1m, _, _, _ = K.shared_terms_inlined(P[i, 0], P[i, 1], P[i, 2], 0.0, H1[i], geo[0], geo[3], geo[4], geo[5],
                                          K.lateral(geo, 12))
    return P[i, 2], r, v1p if k // 2 == 0 else v1m


def g_one(T, h2, geo, i, k, e, lgeom, radii, kind, par, shift, floor, margin, selfc, W, ent):
    """g and q2 at target ``i``, branch ``k`` (0-3), eps ``e``: ``(g, q2)``; its terms into ``ent`` (7,).

    ``T`` the target's :func:`row_terms` (the batch kernel's floats: it computes them with eps's, apart).

    g = min over the packed obstacles (``kind`` empty: inf) of the capsules' clearance minus ``margin``
    (``ent[0]``), and, with ``selfc``, the six self-clearances against ``floor`` (``ent[1:]``, inf without);
    -1 where the IK of the branch fails (q2 = 0 and ``ent`` NaN then).
    ``W``: scratch (:func:`_scratch`): the chain points, q, the (1, 4, n) obstacle and (1, 6) self outputs.
    """
    pts, q, obs, own, a, d, h = W
    z, r, v1 = T
    l1, l2, l3, l4, s_tol, k1, k2, lim = K.kernel_consts(geo)
    ew, lce, yp = K.eps_terms(z, e, l1, l4)
    a1, a2, a3, a4, sa, b1, b2, b3, b4, sb = K.base_pair_inlined(r, v1, ew, lce, yp, h2, 1.0 - 2.0 * (k // 2), l2, l3,
                                                         s_tol, k1, k2, lim, K.lateral(geo, 12), K.radial(geo, 12))
    if k % 2 == 0:
        q[0], q[1], q[2], q[3], st = a1, a2, a3, a4, sa
    else:
        q[0], q[1], q[2], q[3], st = b1, b2, b3, b4, sb
    if st >= TOO_FAR:
        for j in range(7):
            ent[j] = math.nan
        return -1.0, 0.0
    D.chain_points_q(q, lgeom, pts[0])
    o = np.int64(0)                                     # the output row: int64, as the distance kernels pass it
    nan = False
    n = kind.shape[0]
    g = math.inf
    if n:
        si = i if shift.shape[0] > 1 else 0
        D.obstacle_clearances_row(pts, 0, o, radii, kind, par, shift[si:si + 1], obs, a, d, h)
        for s in range(4):
            for j in range(n):
                v = obs[0, s, j]
                if v != v:
                    nan = True
                elif v < g:
                    g = v
        g = g - margin
    ent[0] = g
    if selfc:
        D.self_clearances_row(pts, 0, o, radii, floor, D_PAIRS, own)
        for j in range(6):
            v = own[0, j]
            ent[1 + j] = v
            if v != v:
                nan = True
            elif v < g:
                g = v
    else:
        for j in range(6):
            ent[1 + j] = math.inf
    if nan:
        g = math.nan
    return g, q[1]


def _scratch(n):
    return (np.empty((1, 5, 3)), np.empty(4), np.empty((1, 4, max(n, 1))), np.empty((1, 6)), np.empty(3),
            np.empty(3), np.empty(3))


def _mod_pi(x):
    """``np.mod(x + pi, 2 pi) - pi`` (Python's and NumPy's float remainder: the divisor's sign)."""
    return (x + math.pi) % TAU - math.pi


def _bound(ea, eb, dB, dC, free):
    """Whether every term stays >= TINY on the cell (``free``), or one stays < -TINY (not ``free``).

    The terms' Lipschitz bounds on a cell where B moves by at most ``dB`` and C by at most ``dC`` (m), with O, A
    and D fixed: the obstacles and B-C / column, B-C / floor max(dB, dC); C-D / column and C-D / floor dC;
    C-D / A-B dB + dC; A-B / floor dB (a segment's points move by at most its ends' largest move). From both
    ends at once: at eps in the cell the moves from lo and to hi add up to at most S (dB + dC, dC, dB + dC, dB:
    q2 is monotone on a cell), so a term stays within (e(lo) + e(hi) -+ S) / 2.
    """
    m = max(dB, dC)
    for j in range(7):
        L = m if (j == 0 or j == 1 or j == 5) else (dC if (j == 2 or j == 6) else (dB + dC if j == 3 else dB))
        S = dB + dC if (j == 0 or j == 1 or j == 5) else L
        if free:
            if not (max(ea[j], eb[j]) - L > TINY or ea[j] + eb[j] - S > 2.0 * TINY):
                return False
        elif min(ea[j], eb[j]) + L < -TINY or ea[j] + eb[j] + S < -2.0 * TINY:
            return True
    return free


def _copy7(dst, src, g, q):
    """A node's terms ``src`` (7,) into ``dst``; returns its (g, q2)."""
    for j in range(7):
        dst[j] = src[j]
    return g, q


def _put(S, t, a, b, ga, gb, qa, qb, ea, eb):
    """Stack slot t = the cell [a, b] with g, q2 and the terms (7,) at its ends."""
    S[t, 0], S[t, 1], S[t, 2], S[t, 3], S[t, 4], S[t, 5] = a, b, ga, gb, qa, qb
    for j in range(7):
        S[t, 6 + j] = ea[j]
        S[t, 13 + j] = eb[j]


def refine_kernel(P, H1, h2, geo, rt, rb, lgeom, radii, kind, par, shift, floor, margin, selfc,
                  row, lo, hi, iv, at, lip, l2, l4, resolution, start, out, count, stop):
    """The cells of :func:`redkin.obstacles.freeset.free_sets` from its initial cells (row, lo, hi, iv) (C,):
    g at their ends, then each halved depth first where the NumPy path halves it, into ``out`` (6, cap) rows
    row, lo, hi, g(lo), g(hi), iv (as floats); returns how many. ``count[0]`` += the g evaluations. From
    initial cell ``start`` on; where ``out`` is full, ``stop[0]`` = the cell to go on from and the cells before
    it are returned, else ``stop[0]`` = C.

    A cell the NumPy path would halve is kept whole where the terms' own bounds (:func:`_bound`) show g >= 0
    or g < 0 on all of it: halving it would give a run of cells of that sign, which the free set merges into
    this cell (the same set, fewer evaluations). Likewise up to :data:`BLOCK` initial cells in a row, where no
    candidate point (``at``: q2 may turn there) lies inside them: g at the block's ends first, and only if
    the bounds do not decide the block, at the nodes inside.
    """
    W = _scratch(kind.shape[0])
    FREE, COLL = np.bool_(True), np.bool_(False)         # _bound's two questions, one type: one build of _bound
    cap = out.shape[1]
    S = np.empty((256, 20))
    ent = np.empty(7)
    lo_e, hi_e, blk_e = np.empty(7), np.empty(7), np.empty(7)
    n = 0
    g_hi = q_hi = g_blk = q_blk = 0.0
    blk = -1                                            # the cell whose hi values blk_e holds (a tried block's end)
    stop[0] = row.shape[0]
    c = start
    while c < row.shape[0]:
        n_cell = n
        r = row[c]
        i, k = rt[r], rb[r]
        T = row_terms(P, H1, geo, i, k)
        if c > start and iv[c] == iv[c - 1] and lo[c] == hi[c - 1]:
            g_lo, q_lo = _copy7(lo_e, hi_e, g_hi, q_hi)
        else:
            g_lo, q_lo = g_one(T, h2, geo, i, k, lo[c], lgeom, radii, kind, par, shift, floor, margin, selfc, W,
                               lo_e)
            count[0] += 1
        e = c
        if blk < c:
            while e + 1 < row.shape[0] and e + 1 - c < BLOCK and iv[e + 1] == iv[c] and lo[e + 1] == hi[e] \
                    and not at[e + 1]:
                e += 1
        if e > c:                                       # a block: its ends decide it, or its cells are computed
            g_blk, q_blk = g_one(T, h2, geo, i, k, hi[e], lgeom, radii, kind, par, shift, floor, margin, selfc,
                                 W, blk_e)
            count[0] += 1
            blk = e
            dB = l2 * abs(_mod_pi(q_blk - q_lo))
            dC = l4 * (hi[e] - lo[c])
            if _bound(lo_e, blk_e, dB, dC, FREE) or _bound(lo_e, blk_e, dB, dC, COLL):
                if n >= cap:
                    stop[0] = c
                    return n_cell
                out[0, n], out[1, n], out[2, n], out[3, n], out[4, n], out[5, n] = r, lo[c], hi[e], g_lo, g_blk, \
                    iv[c]
                n += 1
                g_hi, q_hi = _copy7(hi_e, blk_e, g_blk, q_blk)
                c = e + 1
                continue
        if c == blk:
            g_hi, q_hi = _copy7(hi_e, blk_e, g_blk, q_blk)
        else:
            g_hi, q_hi = g_one(T, h2, geo, i, k, hi[c], lgeom, radii, kind, par, shift, floor, margin, selfc, W,
                               hi_e)
            count[0] += 1
        _put(S, 0, lo[c], hi[c], g_lo, g_hi, q_lo, q_hi, lo_e, hi_e)
        top = 0
        while top >= 0:
            a, b, ga, gb, qa, qb = S[top, 0], S[top, 1], S[top, 2], S[top, 3], S[top, 4], S[top, 5]
            t = top
            top -= 1
            w = b - a
            dB = l2 * abs(_mod_pi(qb - qa))
            dC = l4 * w
            M = lip * max(dB, dC)
            free = ga >= 0 and gb >= 0 and (max(ga, gb) - M >= 0)
            coll = ga < 0 and gb < 0 and (min(ga, gb) + M < 0)
            if not free and not coll and w > resolution and top + 3 < S.shape[0] \
                    and not _bound(S[t, 6:13], S[t, 13:20], dB, dC, FREE) \
                    and not _bound(S[t, 6:13], S[t, 13:20], dB, dC, COLL):
                m = 0.5 * (a + b)
                gm, qm = g_one(T, h2, geo, i, k, m, lgeom, radii, kind, par, shift, floor, margin, selfc, W, ent)
                count[0] += 1
                # the left half [a, m] above the right half [m, b] (in the cell's slot t): popped first, so that
                # the cells come out in order
                S[t + 1, 0], S[t + 1, 1], S[t + 1, 2], S[t + 1, 3], S[t + 1, 4], S[t + 1, 5] = a, m, ga, gm, qa, qm
                for j in range(7):
                    S[t + 1, 6 + j] = S[t, 6 + j]
                    S[t + 1, 13 + j] = ent[j]
                S[t, 0], S[t, 2], S[t, 4] = m, gm, qm             # [m, b]: its hi terms stay in the slot
                for j in range(7):
                    S[t, 6 + j] = ent[j]
                top = t + 1
                continue
            if n >= cap:
                stop[0] = c
                return n_cell
            out[0, n], out[1, n], out[2, n], out[3, n], out[4, n], out[5, n] = r, a, b, ga, gb, iv[c]
            n += 1
        c += 1
    return n


def roots_kernel(P, H1, h2, geo, rt, rb, lgeom, radii, kind, par, shift, floor, margin, selfc,
                 row, A, B, FA, FB, tol, C, count):
    """The Illinois roots (into C) of g on the brackets [A, B] (g(A), g(B) of opposite signs), each iterated as
    :func:`redkin.obstacles.freeset._illinois` iterates it (at most 200 steps, to ``tol`` rad)."""
    W = _scratch(kind.shape[0])
    ent = np.empty(7)
    for j in range(row.shape[0]):
        a, b, fa, fb = A[j], B[j], FA[j], FB[j]
        c = 0.5 * (a + b)
        side = 0
        r = row[j]
        T = row_terms(P, H1, geo, rt[r], rb[r])
        for _ in range(200):
            cc = b - fb * (b - a) / (fb - fa)
            if not (math.isfinite(cc) and cc > min(a, b) and cc < max(a, b)):
                cc = 0.5 * (a + b)
            fc, _q = g_one(T, h2, geo, rt[r], rb[r], cc, lgeom, radii, kind, par, shift, floor, margin, selfc, W,
                           ent)
            count[0] += 1
            c = cc
            if fc * fb > 0:
                if side == 1:
                    fa = fa * 0.5
                side = 1
            else:
                a, fa = b, fb
                side = 0
            b, fb = cc, fc
            if abs(b - a) <= tol or fc == 0:
                break
        C[j] = c


D_PAIRS = np.array(D.SELF_PAIRS, dtype=np.int64).reshape(-1, 2)
_refine = _roots = None
if NUMBA is not None:
    _jit = dict(cache=True, error_model="numpy", nogil=True, forceinline=False)
    # Compile time: g_one calls the IK and distance functions with the argument types the ik and distance
    # kernels compiled first (ik_one's *_inlined pair, an int64 output row), so Numba reuses those builds; one
    # call site of g_one instead of four, or these helpers inlined by Numba, measured no faster (issue 23).
    _mod_pi = NUMBA.njit(inline="always", **_jit)(_mod_pi)
    _scratch, row_terms, g_one, _bound, _put, _copy7 = (NUMBA.njit(**_jit)(f) for f in (
        _scratch, row_terms, g_one, _bound, _put, _copy7))
    _ctx = "d2 d1 d d1 q1 q1 d1 d1 q1 d2 d3 d1 d ?"
    _refine = kernel(f"{_ctx} q1 d1 d1 q1 ?1 d d d d q d2w q1w q1w", **_jit)(refine_kernel)
    _roots = kernel(f"{_ctx} q1 d1 d1 d1 d1 d d1w q1w", **_jit)(roots_kernel)

#: Whether the compiled path runs (Numba present and not switched off).
COMPILED_FREESET = _refine is not None


def refine(ctx, row, lo, hi, iv, at, lip, l2, l4, resolution):
    """The refined cells ``(row, lo, hi, glo, ghi, iv, evaluations)`` of the initial cells, in (interval, lo)
    order; ``ctx`` the tuple of :func:`context`."""
    c = np.ascontiguousarray
    args = (c(row, dtype=np.int64), c(lo, dtype=float), c(hi, dtype=float), c(iv, dtype=np.int64),
            c(at, dtype=np.bool_))
    cap, start, parts = 2 * row.size + 4096, 0, []
    count, stop = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64)
    while start < row.size:                             # a full buffer: go on from the cell it stopped at
        out = np.empty((6, cap))
        n = _refine(*ctx, *args, float(lip), float(l2), float(l4), float(resolution), start, out, count, stop)
        parts.append(out[:, :n])
        start, cap = int(stop[0]), 2 * cap
    o = np.concatenate(parts, axis=1) if len(parts) != 1 else parts[0]
    return o[0].astype(np.int64), o[1].copy(), o[2].copy(), o[3].copy(), o[4].copy(), o[5].astype(np.int64), \
        int(count[0])


def roots(ctx, rows, a, b, fa, fb, tol):
    """The Illinois roots (M,) of the brackets and the evaluations they took."""
    c = np.ascontiguousarray
    C, count = np.empty(a.size), np.zeros(1, dtype=np.int64)
    _roots(*ctx, c(rows, dtype=np.int64), c(a, dtype=float), c(b, dtype=float), c(fa, dtype=float),
           c(fb, dtype=float), float(tol), C, count)
    return C, int(count[0])


def context(P, H1, h2, geo, rt, rb, lgeom, radii, kind, par, shift, floor, margin, selfc):
    """The arguments every kernel here takes first, in their one layout: targets P (N, 3) in the base frame,
    q1 hints H1 (N,), the q2 hint, the packed geometry, each row's target and branch, the fused FK's
    (l1, l2, l3, l4), the radii, the packed scene (:func:`redkin.obstacles.clearance.pack`), the packed
    floor, the margin (m) and whether the self-clearance counts."""
    c = np.ascontiguousarray
    return (c(P, dtype=float), c(H1, dtype=float), float(h2), c(geo, dtype=float), c(rt, dtype=np.int64),
            c(rb, dtype=np.int64), c(lgeom, dtype=float), c(radii, dtype=float), c(kind, dtype=np.int64),
            c(par, dtype=float), c(shift, dtype=float), c(floor, dtype=float), float(margin), bool(selfc))

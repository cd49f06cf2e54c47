"""Exact collision-free eps sets of a target: the §3 feasible set minus where any link comes within ``margin``.

For a fixed end point D the points B and C move on known circles as eps
changes (paper §3, Fig. 5): C on the circle of radius l4 about D, B on the
circle of radius l2 about A. Every link-obstacle distance is then a continuous
function of eps on each branch, and the collision-free set is where
``g(eps) = min(clearance(q(eps)) - margin, self_clearance(q(eps))) >= 0``: at least
``margin`` from every obstacle and no self-collision
(:mod:`.selfcollision`: the non-adjacent capsule pairs and the floor; ``self_collision=False``
leaves it out).

Method, per branch and feasible interval (:func:`redkin.redundancy.redundant_ranges`):

1. **Cells.** The interval is cut at a grid of step :data:`GRID_STEP` (4 deg)
   and at every eps where q2 is stationary or a joint value can jump (the full
   candidate set of :func:`redkin.redundancy.ranges.candidate_ends`: q4 = 0 or
   pi is where B stops, since B is stationary exactly when B, C, D are aligned).
   On each cell q2 is then monotone.
2. **Lipschitz certificate.** On a cell [e0, e1] every point of every link moves
   at most ``M = max(l2 |q2(e1) - q2(e0)|, l4 (e1 - e0))`` (a point of a link is a
   convex combination of two of A, B, C, D; A and D are fixed, C travels l4 per
   radian, B travels l2 |dq2| with q2 monotone), and a distance to a fixed
   convex set changes by at most the displacement; the distance between two
   moving links (A-B and C-D of the self-collision check) by at most twice it,
   so with self-collision M is doubled. So ``g >= max(g(e0), g(e1)) - M``
   and ``g <= min(g(e0), g(e1)) + M`` on the cell: a cell is certified free or
   colliding by its two end values. This holds near the reach ends too, where
   dq2/deps is unbounded (the issue's "|AB| per radian" is not a bound there,
   docs/errata.md E15): the bound uses the change of q2, not its rate.
3. **Refinement.** Uncertain cells are halved until certified or narrower than
   :data:`RESOLUTION` (1e-5 rad), then
4. **Root finding** (Illinois' regula falsi, bracketed) puts each end where g
   changes sign to 1e-13 rad.

**Guarantee.** Every collision-free or colliding interval at least
:data:`RESOLUTION` = 1e-5 rad wide is found, with its ends within 1e-12 rad;
one narrower than that may be missed (it lies inside one final cell whose ends
have the same sign). Distances are the closed forms of :mod:`.distance`.

Moving obstacles are taken where they are at the target's time ``t``.

Examples
--------
>>> from redkin import powercube
>>> from redkin.obstacles import Scene, Sphere
>>> arm = powercube()
>>> rr = free_range(arm, [0.45, 0.0, 0.35], Scene([Sphere((0.25, 0.0, 0.62), 0.06)]), margin=0.02)
>>> [(round(lo, 4), round(hi, 4)) for lo, hi in rr.intervals((+1, -1))]
[(-2.1481, -1.9927), (-0.5922, 0.2313), (0.8638, 2.3694)]
"""
from __future__ import annotations

import math

import numpy as np

from .._numeric import TAU, as_float, as_points, as_real
from .._numeric.intervals import EDGE, FULL_CIRCLE
from ..kinematics import inverse
from ..redundancy import RedundantRange, redundant_ranges
from ..redundancy.ranges import candidate_ends, hints
from .._backend import ik as K
from .._backend import freeset as F
from .._backend.distance import COMPILED_DISTANCE
from .clearance import as_scene, pack, packed_q_clearances, q_clearances
from .scene import Scene
from .selfcollision import pack_floor, packed_q_self_clearances, q_self_clearances

__all__ = ["free_range", "free_ranges", "free_sets", "GRID_STEP", "RESOLUTION", "ROOT_TOL"]

#: The first grid of the cells (rad): 4 deg (refined where the certificate needs it).
GRID_STEP = math.radians(4.0)
#: Cells are halved down to this width (rad): no free or colliding interval this wide is missed.
RESOLUTION = 1e-5
#: The interval ends are found to this width (rad).
ROOT_TOL = 1e-13


def _check_margin(margin):
    return as_float(margin, "margin", "m")


class _Evaluator:
    """g(eps) = clearance - margin and q2 at (row, eps) pairs; a row is (target, branch).

    Calls the IK kernel and the clearance kernel directly (the inputs were checked once by the caller):
    this is the inner loop of the refinement and the root finding.
    """

    def __init__(self, arm, P, H, scene, margin, times, rows_target, rows_branch, self_collision=True):
        self.arm, self.H, self.scene, self.margin = arm, H, scene, margin
        self.P = inverse.to_base(arm, P)           # the IK kernel's targets are in the base frame O
        self.times, self.rt, self.rb = times, rows_target, rows_branch
        self.self_collision = self_collision
        self.count = 0
        self.packed = None if scene.moving else pack(scene)
        self.floor = pack_floor(scene.floor)
        self.ctx = None
        if F.COMPILED_FREESET and COMPILED_DISTANCE and not arm.has_offsets and len(arm.links) == 3:
            kind, par, shift = self.packed if self.packed is not None else \
                pack(scene, times)
            self.ctx = F.context(self.P, H, arm.default_hints[1], arm.packed, rows_target, rows_branch,
                                 (arm.base_height,) + tuple(arm.links), arm.link_radii, kind, par, shift,
                                 self.floor, margin, self_collision)

    def __call__(self, rows, e):
        self.count += e.size
        i, k = self.rt[rows], self.rb[rows]
        Q, ST = K.solve(self.arm.packed, self.P[i], np.ascontiguousarray(e, dtype=float), self.H[i],
                        np.full(e.size, self.arm.default_hints[1]))
        n = np.arange(e.size)
        ok = ST[n, k] < K.TOO_FAR
        q = np.where(ok[:, None], Q[n, k], 0.0)
        if not len(self.scene):
            g = np.full(e.size, np.inf)
        elif COMPILED_DISTANCE:
            kind, par, shift = self.packed if self.packed is not None else \
                pack(self.scene, None if self.times is None else self.times[i])
            c = packed_q_clearances(self.arm, q, kind, par, shift)
            g = c.reshape(e.size, -1).min(axis=1) - self.margin
        else:
            c = q_clearances(self.arm, q, self.scene, None if self.times is None else self.times[i])
            g = c.reshape(e.size, -1).min(axis=1) - self.margin
        if self.self_collision:
            sc = packed_q_self_clearances(self.arm, q, self.floor) if COMPILED_DISTANCE else \
                q_self_clearances(self.arm, q, self.scene.floor)
            g = np.minimum(g, sc.min(axis=1))
        g = np.where(ok, g, -1.0)                  # the IK failed (rounding at an end): not free
        return g, q[:, 1]


def _initial_cells(arm, P, rrs, cands, rows_target, rows_branch):
    """Nodes of every feasible interval: the grid plus the candidate points inside; cells between them.

    Returns ``(row, lo, hi, iv, ivs, at)``: the cells (C,) in order of interval and angle, ``ivs`` the
    intervals ``(row, lo, hi)``, ``at`` (C,) whether a cell's lo is a candidate point (q2 may turn there).
    The grid of an interval ``[lo, hi]`` is ``np.linspace(lo + EDGE, hi - EDGE, n + 1)`` (its
    floats: ``j * step + start``, the end exactly), ``n`` cells of at most :data:`GRID_STEP`; a sliver
    (``hi - lo <= 4 EDGE``: a tangency within the IK tolerance) is one cell of zero width at its midpoint.
    """
    ivs = [(r, lo, hi) for r, (i, k) in enumerate(zip(rows_target.tolist(), rows_branch.tolist()))
           for lo, hi in rrs[i].sets[k]]
    if not ivs:
        e = np.empty(0)
        return e.astype(int), e, e, e.astype(int), ivs, e.astype(bool)
    R, LO, HI = (np.array(v) for v in zip(*ivs))
    R = R.astype(int)
    sliver = HI - LO <= 4 * EDGE
    A, B = LO + EDGE, HI - EDGE
    n = np.where(sliver, 0, np.maximum(1, np.ceil((B - A) / GRID_STEP))).astype(int)
    grid_iv = np.repeat(np.arange(R.size), n + 1)
    j = np.arange(grid_iv.size) - np.repeat(np.cumsum(n + 1) - (n + 1), n + 1)
    step = (B - A) / np.maximum(n, 1)
    grid = j * step[grid_iv] + A[grid_iv]
    ends = j == n[grid_iv]
    grid[ends] = B[grid_iv[ends]]
    c = cands[rows_target[R], rows_branch[R] // 2]                     # (I, K) the candidates of each interval's row
    inside = (c[:, :, None] + TAU * np.arange(-1, 3)[None, None, :]).reshape(R.size, -1)
    keep = (inside > A[:, None]) & (inside < B[:, None]) & ~sliver[:, None]
    node_iv = np.concatenate([grid_iv[~sliver[grid_iv]], np.nonzero(keep)[0]])
    node = np.concatenate([grid[~sliver[grid_iv]], inside[keep]])
    cand = np.concatenate([np.zeros(node.size - int(keep.sum()), dtype=bool), np.ones(int(keep.sum()), dtype=bool)])
    order = np.lexsort((node, node_iv))
    node_iv, node, cand = node_iv[order], node[order], cand[order]
    new = np.ones(node.size, dtype=bool)                               # np.unique per interval
    new[1:] = (node_iv[1:] != node_iv[:-1]) | (node[1:] != node[:-1])
    if node.size:
        cand = np.logical_or.reduceat(cand, np.flatnonzero(new))      # a grid node that is a candidate too
    node_iv, node = node_iv[new], node[new]
    pair = np.flatnonzero(node_iv[1:] == node_iv[:-1])
    mid = 0.5 * (LO[sliver] + HI[sliver])
    iv = np.concatenate([node_iv[pair], np.flatnonzero(sliver)])
    lo = np.concatenate([node[pair], mid])
    hi = np.concatenate([node[pair + 1], mid])
    at = np.concatenate([cand[pair], np.ones(mid.size, dtype=bool)])
    order = np.lexsort((lo, iv))
    iv, lo, hi = iv[order], lo[order], hi[order]
    return R[iv], lo, hi, iv, ivs, at[order]


def _illinois(f, rows, a, b, fa, fb):
    """Roots of f(rows, e) in the brackets [a, b] (fa, fb of opposite signs), to ROOT_TOL (rad)."""
    if f.ctx is not None:                               # compiled: each bracket iterated to its end in turn
        c, count = F.roots(f.ctx, rows, a, b, fa, fb, ROOT_TOL)
        f.count += count
        return c
    a, b, fa, fb = a.copy(), b.copy(), fa.copy(), fb.copy()
    c = 0.5 * (a + b)
    live = np.ones(a.size, dtype=bool)
    side = np.zeros(a.size, dtype=int)
    for _ in range(200):
        if not live.any():
            break
        idx = np.flatnonzero(live)
        aa, bb, ffa, ffb = a[idx], b[idx], fa[idx], fb[idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            cc = bb - ffb * (bb - aa) / (ffb - ffa)
        bad = ~np.isfinite(cc) | (cc <= np.minimum(aa, bb)) | (cc >= np.maximum(aa, bb))
        cc = np.where(bad, 0.5 * (aa + bb), cc)
        fc, _ = f(rows[idx], cc)
        c[idx] = cc
        same = fc * ffb > 0                                  # c replaces b; keep a (halve fa if twice)
        flip = ~same
        na, nfa = np.where(flip, bb, aa), np.where(flip, ffb, ffa)
        s = side[idx]
        nfa = np.where(same & (s == 1), nfa * 0.5, nfa)
        side[idx] = np.where(same, 1, 0)
        a[idx], fa[idx], b[idx], fb[idx] = na, nfa, cc, fc
        live[idx] = ~((np.abs(b[idx] - a[idx]) <= ROOT_TOL) | (fc == 0))
    return c


def _refine(f, row, lo, hi, iv, lip, l2, l4, resolution):
    """g at the initial cells' ends, then the cells halved where the Lipschitz bound decides neither free nor
    colliding, down to ``resolution``: ``(row, lo, hi, glo, ghi, iv)`` in (interval, lo) order (breadth first,
    all cells of a level at once)."""
    # evaluate every node once: a cell's hi is the next cell's lo within an interval
    gl, ql = f(row, lo)
    glo, q2lo = gl, ql
    ghi, q2hi = np.empty_like(gl), np.empty_like(ql)
    ghi[:-1], q2hi[:-1] = gl[1:], ql[1:]
    last = np.ones(lo.size, dtype=bool)
    last[:-1] = ~((iv[1:] == iv[:-1]) & (lo[1:] == hi[:-1]))
    if last.any():
        ghi[last], q2hi[last] = f(row[last], hi[last])
    done_row, done_lo, done_hi, done_glo, done_ghi, done_iv = [], [], [], [], [], []
    while row.size:
        w = hi - lo
        M = lip * np.maximum(l2 * np.abs(np.mod(q2hi - q2lo + math.pi, TAU) - math.pi), l4 * w)
        free = (glo >= 0) & (ghi >= 0) & (np.maximum(glo, ghi) - M >= 0)
        coll = (glo < 0) & (ghi < 0) & (np.minimum(glo, ghi) + M < 0)
        split = ~free & ~coll & (w > resolution)
        keep = ~split
        for lst, v in zip((done_row, done_lo, done_hi, done_glo, done_ghi, done_iv), (row, lo, hi, glo, ghi, iv)):
            lst.append(v[keep])
        if not split.any():
            break
        r, a, b, ga, gb, qa, qb, ii = (v[split] for v in (row, lo, hi, glo, ghi, q2lo, q2hi, iv))
        m = 0.5 * (a + b)
        gm, qm = f(r, m)
        row, lo, hi = np.concatenate([r, r]), np.concatenate([a, m]), np.concatenate([m, b])
        glo, ghi = np.concatenate([ga, gm]), np.concatenate([gm, gb])
        q2lo, q2hi = np.concatenate([qa, qm]), np.concatenate([qm, qb])
        iv = np.concatenate([ii, ii])
    row, lo, hi, glo, ghi, iv = (np.concatenate(v) for v in (done_row, done_lo, done_hi, done_glo, done_ghi, done_iv))
    order = np.lexsort((lo, iv))
    return tuple(v[order] for v in (row, lo, hi, glo, ghi, iv))


def free_sets(arm, P, scene, margin=0.0, times=None, q1_hint=None, branches=range(4), resolution=RESOLUTION,
              self_collision=True):
    """The collision-free intervals of the given branches at every target: ``sets[i][k]`` tuples of (lo, hi).

    Parameters as :func:`free_ranges`; ``branches`` the branch indices to compute
    (the others are left empty), ``P`` (N, 3) m. Returns ``(sets, evaluations)``:
    a list (N) of 4-lists of interval tuples in the
    :class:`redkin.redundancy.RedundantRange` convention, and the number of
    clearance evaluations used. With Numba, for arms of 3 links without offsets, the cells and the roots
    run in the compiled kernels of :mod:`redkin._backend.freeset` (the same sets, fewer evaluations).
    """
    P = np.ascontiguousarray(np.asarray(P, dtype=float).reshape(-1, 3))
    N = P.shape[0]
    H = hints(arm, q1_hint, (N,))
    rrs = redundant_ranges(arm, P, H)
    branches = [inverse.branch_index(b) for b in branches]
    out = [[() for _ in range(4)] for _ in range(N)]
    if len(scene) == 0 and not self_collision:
        for i in range(N):
            for k in branches:
                out[i][k] = rrs[i].sets[k]
        return out, 0
    cands = candidate_ends(arm, P, True)
    rt = np.repeat(np.arange(N), len(branches))
    rb = np.tile(np.array(branches, dtype=int), N)
    f = _Evaluator(arm, P, H, scene, margin, times, rt, rb, self_collision)
    row, lo, hi, iv, ivs, at = _initial_cells(arm, P, rrs, cands, rt, rb)
    if not ivs:                                         # no feasible eps anywhere: nothing to cut
        return out, 0
    l2, l4 = arm.links[0], arm.links[2]
    lip = 2.0 if self_collision else 1.0              # two moving links: their distance changes by twice M
    if f.ctx is not None:                               # compiled: g at the ends, each cell halved depth first
        row, lo, hi, glo, ghi, iv, count = F.refine(f.ctx, row, lo, hi, iv, at, lip, l2, l4, resolution)
        f.count += count
    else:
        row, lo, hi, glo, ghi, iv = _refine(f, row, lo, hi, iv, lip, l2, l4, resolution)
    # free part of each cell: all, none, or up to / from a root
    cut = (glo >= 0) != (ghi >= 0)
    a = lo.copy()
    b = hi.copy()
    if cut.any():
        root = _illinois(f, row[cut], lo[cut], hi[cut], glo[cut], ghi[cut])
        up = glo[cut] >= 0                              # free at lo: [lo, root]; else [root, hi]
        a[np.flatnonzero(cut)[~up]] = root[~up]
        b[np.flatnonzero(cut)[up]] = root[up]
    freec = (glo >= 0) | (ghi >= 0)
    # merge runs of free cells (vectorised): a cell continues the previous one when that one is free up to
    # its hi, this one from its lo, in the same interval and touching
    cont = np.zeros(freec.size, dtype=bool)
    if freec.size > 1:
        cont[1:] = (freec[1:] & freec[:-1] & (iv[1:] == iv[:-1]) & (ghi[:-1] >= 0) & (glo[1:] >= 0)
                    & (a[1:] <= b[:-1] + 1e-15))
    starts = np.flatnonzero(freec & ~cont)
    last = np.ones(freec.size, dtype=bool)
    last[:-1] = ~cont[1:]
    stops = np.flatnonzero(freec & last)
    pieces = {}
    for j0, j1 in zip(starts.tolist(), stops.tolist()):
        pieces.setdefault(int(iv[j0]), []).append((float(a[j0]), float(b[j1])))
    for n_iv, (r, flo, fhi) in enumerate(ivs):
        i, k = int(rt[r]), int(rb[r])
        ends = pieces.get(n_iv, [])
        if ends:                                        # the shrunk grid ends stand for the interval's ends
            if abs(ends[0][0] - (flo + EDGE)) <= 1e-15 or ends[0][0] < flo + EDGE:
                ends[0] = (flo, ends[0][1])
            if abs(ends[-1][1] - (fhi - EDGE)) <= 1e-15 or ends[-1][1] > fhi - EDGE:
                ends[-1] = (ends[-1][0], fhi)
        if (flo, fhi) == FULL_CIRCLE and len(ends) > 1 and ends[0][0] == flo and ends[-1][1] == fhi:
            ends = [(ends[-1][0], ends[0][1] + TAU)] + ends[1:-1]    # free across eps = -pi: one interval
        out[i][k] = out[i][k] + tuple(ends)
    for i in range(N):
        for k in branches:
            ivl = []
            for x, y in out[i][k]:
                s = TAU * math.floor((x + math.pi) / TAU) if not -math.pi < x <= math.pi else 0.0
                if x - s <= -math.pi:
                    s -= TAU
                ivl.append((float(x - s), float(y - s)))
            out[i][k] = tuple(sorted(ivl))
    return out, f.count


def _times(times, n):
    if times is None:
        return None
    t = as_real(times, "t")
    if not np.all(np.isfinite(t)):
        raise ValueError("t must be finite (s)")
    try:
        return np.ascontiguousarray(np.broadcast_to(t, (n,)), dtype=float)
    except ValueError:
        raise ValueError(f"t of shape {t.shape} does not broadcast to {n} targets") from None


def free_ranges(arm, points, scene, margin=0.0, t=None, q1_hint=None, branches=None, self_collision=True) -> list:
    """:func:`free_range` of many targets (vectorised): a list of RedundantRange, targets in C order.

    ``t`` (s) broadcast to the targets: where moving obstacles are for each;
    ``branches`` (default all four) the branches computed (others are empty);
    ``self_collision`` as :func:`free_range`.

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.obstacles import Scene, Sphere
    >>> rrs = free_ranges(powercube(), [[0.45, 0, 0.35], [0.5, 0, 0.3]], Scene([Sphere((0.25, 0, 0.62), 0.06)]))
    >>> [round(float(r.measure()[1]), 4) for r in rrs]
    [3.0462, 2.659]
    """
    P = as_points(points, "points")
    shape = P.shape[:-1]
    P = np.ascontiguousarray(P.reshape(-1, 3))
    scene = as_scene(scene)
    margin = _check_margin(margin)
    br = range(4) if branches is None else branches
    sets, _ = free_sets(arm, P, scene, margin, _times(t, P.shape[0]),
                        None if q1_hint is None else hints(arm, q1_hint, shape), br, self_collision=self_collision)
    return [RedundantRange(p, s) for p, s in zip(P, sets)]


def free_range(arm, p, scene=None, margin=0.0, t=None, q1_hint=None, self_collision=True) -> RedundantRange:
    """The exact collision-free eps set of one end point, per branch (paper §3 minus the obstacles).

    Parameters
    ----------
    arm : ArmModel
        Its ``link_radii`` (m) are the link capsules' radii.
    p : array_like, (3,)
        End point D (m).
    scene : Scene (or a shape, a list of shapes, a scene file), optional
        None: no obstacles, the floor z <= 0 (the self-collision-free set).
    margin : float
        m; eps is collision-free where every link capsule is at least this far
        from every obstacle (``clearance >= margin``) and, with ``self_collision``,
        the arm does not hit itself or the floor (``self_clearance >= 0``).
    t : float, optional
        s; where moving obstacles are (default t = 0).
    q1_hint : float, optional
        rad; q1 on the base axis.
    self_collision : bool
        True (default): the self-collision check too (:mod:`.selfcollision`); False: the obstacles alone.

    Returns
    -------
    RedundantRange
        The same type as :func:`redkin.redundancy.redundant_range`: per branch,
        closed intervals (rad) of the feasible set where the clearance is at
        least ``margin``; see the module docstring for the guarantee.

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.obstacles import Scene, Sphere
    >>> rr = free_range(powercube(), [0.45, 0, 0.35], Scene([Sphere((0.25, 0, 0.62), 0.06)]))
    >>> rr.measure().round(4).tolist()
    [2.9337, 3.0462, 3.0462, 2.9337]
    """
    P = as_points(p)
    if P.shape != (3,):
        raise ValueError(f"p must have shape (3,), got {P.shape}; use free_ranges for many targets")
    if t is not None and np.ndim(t):
        raise ValueError("t must be one time (s) here")
    return free_ranges(arm, P.reshape(1, 3), Scene() if scene is None else scene, margin, t, q1_hint,
                       self_collision=self_collision)[0]

"""How :func:`redkin.trajectory.track` chooses eps along a path (paper §4, eqs. 45-47).

The feasible set of each sample comes from :func:`redkin.redundancy.redundant_ranges`; the
functions here pick one eps per sample inside it: a constant or random draw, the middle of
the interval, the per-sample global optimum (:func:`best_eps`), or a rate-bounded
dynamic-programming path for the coupled policies.

Policies (``policy=``)
----------------------
``"constant"``
    eps fixed: the given ``eps``, or — the paper's reading of "eps is randomly
    obtained" — one uniform draw (``seed``) from the feasible set at the first
    reachable sample.
``"mid-range"``
    The middle of the feasible interval that holds the current eps (the most
    room to the joint limits that bound the interval), followed at no more than
    ``eps_rate`` rad/s.
``"manipulability"``
    Maximise the sum over the samples of Yoshikawa's manipulability, eq. (45),
    over the feasible eps (the joint limits of eq. 47), with ``|d eps/dt| <= eps_rate``.
``"limits"``
    Maximise the smallest normalised joint-limit margin
    ``min(q - lo, hi - q) / (hi - lo)`` along the path; among the eps paths
    that reach it, maximise the sum of the margins — with q3 also kept off the
    branch's own singular ends q3 = 0 and |q3| = pi — plus 0.1 x the normalised
    manipulability; same rate bound.
``"random-per-sample"``
    A fresh uniform draw from the feasible set at every sample: the strawman
    that shows why eps must be chosen continuously (docs/errata.md).

Coupling (``"manipulability"``, ``"limits"``)
--------------------------------------------
A dynamic-programming (Viterbi) pass over a grid of eps (``grid_step``,
default 0.5 deg, holding every multiple of 15 deg exactly) at knot samples
spaced so that one grid step per knot is at most the ``eps_rate`` bound; a move
of ``w`` cells between knots is allowed where ``w * grid_step <= eps_rate * dt_knot``.
Grid values are projected onto the exact feasible intervals (cells within half
a step of the set snap onto its boundary), so the DP path is always feasible.
The DP optimum is global over the grid and the knots: every constant eps of
the grid that stays feasible is one of its candidate paths. eps is then
interpolated linearly between knots, smoothed by three passes of a box filter
of total width ``smooth`` (s), which keeps the rate bound, and projected onto
the feasible set of each sample. See docs/trajectory.md.
"""
from __future__ import annotations

import math

import numpy as np

from .. import redundancy
from .._numeric import project as _project
from .._numeric import runs as _runs
from .._numeric.intervals import EDGE as _EDGE
from ..kinematics import forward, inverse

__all__ = ["POLICIES", "best_eps", "margins", "min_margin", "DEFAULT_EPS_RATE", "DEFAULT_GRID_STEP", "DEFAULT_SMOOTH"]

POLICIES = ("constant", "mid-range", "manipulability", "limits", "random-per-sample")
#: Default bound on |d eps / dt| (rad/s) for the coupled policies.
DEFAULT_EPS_RATE = 1.0
#: Default eps grid step of the DP (rad): 0.5 deg.
DEFAULT_GRID_STEP = math.radians(0.5)
#: Default total width (s) of the eps smoothing filter.
DEFAULT_SMOOTH = 0.2
TAU = 2 * math.pi
_FULL = TAU - 1e-9  # a joint whose limits span at least this much has no limit (continuous joint)
_LAMBDA = 1e-3    # DP penalty per grid cell moved, relative to the objective's maximum
_TIE = 0.1        # weight of the normalised manipulability in the second pass of "limits"

# ---------------------------------------------------------------------------------------------
# helpers: branch, feasible intervals, projection
# ---------------------------------------------------------------------------------------------
_branch = inverse.parse_branch


def _feasible(arm, P, branch):
    """Feasible eps intervals of ``branch`` at every point: padded (N, I, 2) (NaN) and counts (N,)."""
    ivs = [rr.intervals(branch) for rr in redundancy.redundant_ranges(arm, P)]
    n = np.array([len(iv) for iv in ivs], dtype=int)
    iv = np.full((len(ivs), max(1, n.max(initial=0)), 2), np.nan)
    for i, v in enumerate(ivs):
        if v:
            iv[i, :len(v)] = v
    return iv, n


def margins(arm, q, limits=None):
    """Normalised joint-limit margins ``min(q - lo, hi - q) / (hi - lo)``, ``(..., 4)``.

    In [0, 0.5] inside the limits, negative outside. Joints whose limits span a
    full turn or more have no limit: their margin is NaN. ``limits`` (4, 2)
    replaces the arm's.

    >>> import numpy as np
    >>> from redkin import powercube
    >>> margins(powercube("lwa"), [0.0, 0.985, -1.97, 0.0]).round(3).tolist()
    [0.5, 0.25, 0.0, 0.5]
    """
    q = np.asarray(q, dtype=float)
    lim = arm.limits if limits is None else limits
    lo, hi = lim[:, 0], lim[:, 1]
    span = hi - lo
    m = np.minimum(q - lo, hi - q) / np.maximum(span, 1e-300)
    return np.where(span >= _FULL, np.nan, m)


def min_margin(m, none=np.nan):
    """Smallest margin over the last axis, ignoring NaN (unlimited joints); ``none`` where all are NaN."""
    with np.errstate(all="ignore"):
        return np.where(np.all(np.isnan(m), axis=-1), none, np.nanmin(np.where(np.isnan(m), np.inf, m), axis=-1))


def _objective(arm, q, kind):
    """Per-configuration objective (larger is better); q (..., 4) finite."""
    if kind == "manipulability":
        return forward.manipulability(arm, q)
    # eps moves q2..q4 only (q1 is fixed on a branch), so the margin of q1 cannot be improved:
    # maximising the pitch-joint margin also maximises the margin over all joints.
    return min_margin(margins(arm, q)[..., 1:], none=0.5)


def _branch_margin(arm, q, elbow):
    """Pitch-joint margin where the branch itself bounds q3: [0, pi] for elbow +1, [-pi, 0] for -1.

    q3 = 0 (links 2, 3 aligned) and |q3| = pi (folded) are the reach boundaries of a
    branch and singular; used, after the bottleneck, to keep "limits" away from them.
    """
    lim = np.array(arm.limits, dtype=float)
    b = (0.0, math.pi) if elbow > 0 else (-math.pi, 0.0)
    lim[2] = (max(lim[2, 0], b[0]), min(lim[2, 1], b[1]))
    return min_margin(margins(arm, q, lim)[..., 1:], none=0.5)


def _evaluate(arm, P, E, base, elbow, kind):
    """IK at targets P (N, 3) and eps E (N, G) (NaN = skip): objective (N, G) (-inf where invalid), q."""
    ok_e = np.isfinite(E)
    sol = inverse.ik(arm, P[:, None, :], np.where(ok_e, E, 0.0), base=base, elbow=elbow)
    ok = sol.ok & ok_e
    q = np.where(ok[..., None], sol.q, 0.0)
    f = np.where(ok, _objective(arm, q, kind), -np.inf)
    return f, sol.q, ok


_CHUNK = 512  # targets per block of the grid evaluation (bounds memory on long paths)


def _grid_eval(arm, P, IV, g, step, base, elbow, kind, extra=False):
    """The eps grid ``g`` projected onto each target's feasible set, and the objective there.

    Returns ``E`` (N, G) (NaN where the cell is more than half a step from the
    set), ``f`` (N, G) (-inf where invalid), ``mask`` (N, G) and, with
    ``extra``, the branch margin and the manipulability at the same cells.
    Evaluated in blocks of :data:`_CHUNK` targets: one batched ``ik`` and one
    batched objective call per block.
    """
    N, G = P.shape[0], g.size
    E = np.empty((N, G))
    f = np.empty((N, G))
    mask = np.empty((N, G), dtype=bool)
    bm = np.empty((N, G)) if extra else None
    tie = np.empty((N, G)) if extra else None
    for s in range(0, N, _CHUNK):
        sl = slice(s, min(N, s + _CHUNK))
        e, dist = _project(np.broadcast_to(g, (sl.stop - sl.start, G)), IV[sl])
        e = np.where(dist <= step / 2 + 1e-12, e, np.nan)
        fb, q, ok = _evaluate(arm, P[sl], e, base, elbow, kind)
        E[sl], f[sl], mask[sl] = e, fb, ok
        if extra:
            q = np.where(ok[..., None], q, 0.0)
            bm[sl] = _branch_margin(arm, q, elbow)
            tie[sl] = forward.manipulability(arm, q)
    return E, f, mask, bm, tie


def _grid(step):
    n = int(round(TAU / step))
    if n < 8 or abs(n * step - TAU) > 1e-9 * TAU:
        raise ValueError(f"grid_step must divide 2*pi into at least 8 cells, got {step!r}")
    return -math.pi + step * np.arange(n)


# ---------------------------------------------------------------------------------------------
# per-sample global optimum (no coupling)
# ---------------------------------------------------------------------------------------------
def best_eps(arm, points, branch=inverse.DEFAULT_BRANCH, objective="manipulability", grid_step=DEFAULT_GRID_STEP,
             iterations=40):
    """The globally best eps at each point, independently: a 1-D problem on known intervals.

    Brackets the maximum on the eps grid projected onto the exact feasible
    intervals of :func:`redkin.redundancy.redundant_ranges`, then refines it by
    a vectorised bounded golden-section search on ``[e - step, e + step]``
    intersected with the interval holding the bracket.

    Parameters
    ----------
    arm : Arm
    points : array_like, (N, 3)
        End points (m).
    branch : (base, elbow) or int
    objective : {"manipulability", "limits"}
        Eq. (45) manipulability (m^3), or the pitch-joint limit margin (see :func:`margins`).
    grid_step : float
        Bracketing grid step (rad).

    Returns
    -------
    eps : ndarray, (N,)
        rad, NaN where the branch's feasible set is empty.
    value : ndarray, (N,)
        The objective there (-inf where empty).

    >>> from redkin import powercube
    >>> e, m = best_eps(powercube(), [[0.1, 0.15, 0.4]])
    >>> round(float(e[0]), 3), round(float(m[0]), 5)
    (2.349, 0.01706)
    """
    base, elbow = _branch(branch)
    if objective not in ("manipulability", "limits"):
        raise ValueError(f"objective must be 'manipulability' or 'limits', got {objective!r}")
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    IV, n = _feasible(arm, P, (base, elbow))
    g = _grid(float(grid_step))
    E, f, _, _, _ = _grid_eval(arm, P, IV, g, grid_step, base, elbow, objective)
    k = np.argmax(f, axis=1)
    rows = np.arange(P.shape[0])
    e0, f0 = E[rows, k], f[rows, k]
    have = np.isfinite(f0)
    a, b = _window(np.where(have, e0, 0.0), grid_step, IV)
    e1, f1 = _golden(arm, P, a, b, base, elbow, objective, iterations)
    better = have & (f1 > f0)
    e = np.where(better, e1, e0)
    v = np.where(better, f1, f0)
    return np.where(have, inverse.wrap(e), np.nan), np.where(have, v, -np.inf)


def _window(e, half, IV):
    """[e - half, e + half] intersected with the (shrunk) interval holding e, in e's unwrapping."""
    lo, hi = IV[:, :, 0], IV[:, :, 1]
    u = lo + np.mod(e[:, None] - lo, TAU)
    hold = (u <= hi) | (hi - lo >= TAU - 4 * _EDGE)
    lo_u = e[:, None] - (u - lo) + _EDGE
    hi_u = e[:, None] + (hi - u) - _EDGE
    full = hi - lo >= TAU - 4 * _EDGE
    lo_u = np.where(full, -np.inf, lo_u)
    hi_u = np.where(full, np.inf, hi_u)
    lo_e = np.max(np.where(hold, lo_u, -np.inf), axis=1)
    hi_e = np.min(np.where(hold, hi_u, np.inf), axis=1)
    a = np.maximum(e - half, np.where(np.isfinite(lo_e), lo_e, e - half))
    b = np.minimum(e + half, np.where(np.isfinite(hi_e), hi_e, e + half))
    return np.minimum(a, e), np.maximum(b, e)


def _golden(arm, P, a, b, base, elbow, kind, iterations):
    """Vectorised golden-section maximisation of the objective on [a, b] per point."""
    r = (math.sqrt(5) - 1) / 2
    c, d = b - r * (b - a), a + r * (b - a)
    fc = _evaluate(arm, P, c[:, None], base, elbow, kind)[0][:, 0]
    fd = _evaluate(arm, P, d[:, None], base, elbow, kind)[0][:, 0]
    for _ in range(iterations):
        left = fc >= fd                      # maximum in [a, d]
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        nc = np.where(left, b - r * (b - a), d)
        nd = np.where(left, c, a + r * (b - a))
        fnew = _evaluate(arm, P, np.where(left, nc, nd)[:, None], base, elbow, kind)[0][:, 0]
        fc, fd = np.where(left, fnew, fd), np.where(left, fc, fnew)
        c, d = nc, nd
    e = np.where(fc >= fd, c, d)
    return e, np.maximum(fc, fd)


# ---------------------------------------------------------------------------------------------
# dynamic programming over the eps grid
# ---------------------------------------------------------------------------------------------
def _dp_sum(f, mask, wins, lam):
    """Max of sum f - lam * |moves| over grid paths through ``mask``; returns cell indices (K,).

    The caller guarantees that a path exists (see :func:`_reach`).
    """
    K, G = f.shape
    V = np.empty((K, G))
    V[0] = np.where(mask[0], f[0], -np.inf)
    for i in range(1, K):
        w = int(wins[i - 1])
        best = V[i - 1].copy()
        for d in range(1, w + 1):
            best = np.maximum(best, np.maximum(np.roll(V[i - 1], -d), np.roll(V[i - 1], d)) - lam * d)  # circular grid
        V[i] = np.where(mask[i], f[i] + best, -np.inf)
    path = np.empty(K, dtype=int)
    path[-1] = int(np.argmax(V[-1]))
    for i in range(K - 1, 0, -1):
        w = int(wins[i - 1])
        ds = np.arange(-w, w + 1)
        cand = V[i - 1][(path[i] + ds) % G] - lam * np.abs(ds)
        path[i - 1] = (path[i] + ds[int(np.argmax(cand))]) % G
    return path


def _dp_bottleneck(f, mask, wins):
    """Largest value m such that a grid path through ``mask`` has f >= m at every knot."""
    B = np.where(mask[0], f[0], -np.inf)
    for i in range(1, f.shape[0]):
        w = int(wins[i - 1])
        best = B.copy()
        for d in range(1, w + 1):
            best = np.maximum(best, np.maximum(np.roll(B, -d), np.roll(B, d)))
        B = np.where(mask[i], np.minimum(f[i], best), -np.inf)
    return float(B.max())


def _reach(mask, wins):
    """Forward reachability; widen a window where no grid path could continue.

    Where the feasible cells at knot i cannot be reached within the rate bound
    from any path so far (the interval holding eps moves faster than the bound
    or vanishes), ``wins[i - 1]`` is widened, in place, to the smallest move that
    reaches one: eps then jumps by the least possible amount. Returns the knot
    indices where that happened.
    """
    G = mask.shape[1]
    widened = []
    R = mask[0].copy()
    for i in range(1, mask.shape[0]):
        w = int(wins[i - 1])
        D = R.copy()
        for d in range(1, w + 1):
            D |= np.roll(R, d) | np.roll(R, -d)
        nxt = mask[i] & D
        while not nxt.any() and w < G // 2:
            w += 1
            D |= np.roll(R, w) | np.roll(R, -w)
            nxt = mask[i] & D
        if w != wins[i - 1]:
            wins[i - 1] = w
            widened.append(i)
        R = nxt
    return widened


def _box3(x, n):
    """Three passes of a centred box filter of ``2 (n // 2) + 1`` samples.

    Padded by odd reflection about the end values, so that a straight line is
    kept exactly (no bending at the ends); constants are kept, and the largest
    slope never grows.
    """
    if n <= 1 or x.size < 3:
        return x
    h = min(n // 2, x.size - 1)
    for _ in range(3):
        xp = np.concatenate([2 * x[0] - x[h:0:-1], x, 2 * x[-1] - x[-2:-h - 2:-1]])
        c = np.cumsum(np.concatenate([[0.0], xp]))
        x = (c[2 * h + 1:] - c[:-2 * h - 1]) / (2 * h + 1)
    return x


def _coupled(arm, t, P, IV, n_iv, base, elbow, kind, eps_rate, grid_step, smooth):
    """eps (N,) for the DP policies, and the knot samples where a widened window was needed."""
    N = t.size
    eps = np.full(N, np.nan)
    jumps = []
    g = _grid(grid_step)
    if not np.isfinite(eps_rate):
        e, _ = best_eps(arm, P[n_iv > 0], (base, elbow), kind, grid_step)
        eps[n_iv > 0] = e
        return eps, jumps
    dt_med = float(np.median(np.diff(t))) if N > 1 else 1.0
    k = max(1, math.ceil(grid_step / (eps_rate * dt_med) - 1e-9))
    for a, b in _runs(n_iv > 0):
        knots = np.arange(a, b, k)
        if knots[-1] != b - 1:
            knots = np.append(knots, b - 1)
        Pk = P[knots]
        E, f, mask, bm, tie = _grid_eval(arm, Pk, IV[knots], g, grid_step, base, elbow, kind,
                                         extra=kind == "limits")
        lost = ~mask.any(axis=1)           # interval thinner than the IK tolerance: use best_eps there
        if lost.any():
            e1, f1 = best_eps(arm, Pk[lost], (base, elbow), kind, grid_step)
            found = np.isfinite(e1)        # still nothing: a tangency (measure ~0), left infeasible
            lost[np.flatnonzero(lost)[~found]] = False
            e1, f1 = e1[found], f1[found]
        if lost.any():
            cell = np.round((inverse.wrap(e1) + math.pi) / grid_step).astype(int) % g.size
            rows = np.flatnonzero(lost)
            E[rows, cell], f[rows, cell], mask[rows, cell] = e1, f1, np.isfinite(f1)
            if bm is not None:
                q1 = np.nan_to_num(inverse.ik(arm, Pk[lost], np.nan_to_num(e1), base=base, elbow=elbow).q)
                bm[rows, cell], tie[rows, cell] = _branch_margin(arm, q1, elbow), forward.manipulability(arm, q1)
        # a knot with no feasible cell even so (a tangency: set of measure ~0) is invalid; the DP
        # passes through it unconstrained
        empty = ~mask.any(axis=1)
        mask[empty], f[empty] = True, 0.0
        E[empty] = np.where(np.isnan(E[empty]), g, E[empty])
        if bm is not None:
            bm[empty], tie[empty] = 0.0, 0.0
        wins = np.floor(eps_rate * np.diff(t[knots]) / grid_step + 1e-9).astype(int)
        fmax = np.max(np.abs(f[mask])) if mask.any() else 1.0
        fs = np.where(mask, f / (fmax or 1.0), -np.inf)
        widened = _reach(mask, wins)
        mstar = None
        if kind == "limits":
            mstar = _dp_bottleneck(fs, mask, wins)
            mask = mask & (fs >= mstar - 1e-12)
            fs = np.where(mask, bm / max(bm[mask].max(), 1e-300) + _TIE * tie / max(tie[mask].max(), 1e-300),
                          -np.inf)
        cells = _dp_sum(fs, mask, wins, _LAMBDA)
        ek = np.unwrap(E[np.arange(knots.size), cells])
        # a widened window that the path used is a jump: split the smoothing there
        cuts = [i for i in widened if abs(ek[i] - ek[i - 1]) > eps_rate * (t[knots[i]] - t[knots[i - 1]]) + grid_step]
        jumps += [int(knots[i]) for i in cuts]
        # samples between knots: linear in eps, smoothed, then projected onto each sample's set
        bounds = [a] + [int(knots[i]) for i in cuts] + [b]
        for u0, u1 in zip(bounds[:-1], bounds[1:]):
            sel = (knots >= u0) & (knots < u1)
            tk, ev = t[knots[sel]], ek[sel]
            seg = np.interp(t[u0:u1], tk, ev) if tk.size > 1 else np.full(u1 - u0, ev[0])
            seg = _project(seg[:, None], IV[u0:u1])[0][:, 0]
            floor = mstar * fmax if kind == "limits" else None
            eps[u0:u1] = _smooth_inside(arm, P[u0:u1], seg, IV[u0:u1], int(round(smooth / dt_med / 3)),
                                        base, elbow, kind, floor, grid_step)
            if u1 - u0 >= 2 and t[u1 - 1] - t[u1 - 2] < 0.5 * dt_med:
                # a short last step (duration not a whole number of dt): the filter works per sample,
                # so take the unsmoothed increment there
                last = eps[u1 - 2] + seg[-1] - seg[-2]
                eps[u1 - 1] = _project(np.array([[last]]), IV[u1 - 1:u1])[0][0, 0]
        eps[knots[empty]] = np.nan
    return eps, jumps


def _edge_distance(e, IV):
    """Distance (rad) from each e (N,) to the nearest end of the interval holding it (inf: full circle),
    and the signed direction (+1 up, -1 down) to that end."""
    lo, hi = IV[:, :, 0], IV[:, :, 1]
    u = lo + np.mod(e[:, None] - lo, TAU)
    full = hi - lo >= TAU - 4 * _EDGE
    up = np.abs(hi - u) <= u - lo
    d = np.where(full, np.inf, np.where(up, np.abs(hi - u), u - lo))
    d = np.where(np.isnan(lo) | ~((u <= hi) | full), np.inf, d)
    k = np.argmin(d, axis=1)
    rows = np.arange(e.size)
    return d[rows, k], np.where(up[rows, k], 1.0, -1.0)


def _smooth_inside(arm, P, e, IV, n, base, elbow, kind, floor, step):
    """Smooth the feasible eps path ``e`` without leaving the feasible set.

    ``s = box3(e) - e`` is applied with a weight ``w`` in [0, 1] per sample:
    the largest step towards the smoothed value that stays in the interval
    holding ``e`` (and, for ``"limits"``, keeps the objective >= ``floor``),
    made smooth by a minimum filter as wide as the box filter's support followed
    by the same box filter, so that ``w`` never exceeds the allowed fraction.
    """
    if n <= 1 or e.size < 3:
        return e
    from scipy.ndimage import minimum_filter1d
    sm = _box3(e, n)
    d = sm - e
    proj = _project(sm[:, None], IV)[0][:, 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        allow = np.where(np.abs(d) > 0, 1.0 - np.abs(proj - sm) / np.abs(d), 1.0)
    allow = np.clip(np.nan_to_num(allow), 0.0, 1.0)
    # where the path rides on a reach boundary of the set (q3 near 0 or pi: q3 varies like the square
    # root of the distance to it) it is left alone: pulling it off and back on would kink q3
    dist, side = _edge_distance(e, IV)
    near = dist < 2 * step
    if near.any():
        beyond = inverse.ik(arm, P[near], e[near] + side[near] * (dist[near] + 1e-6), base=base, elbow=elbow)
        reach = np.zeros(e.size, dtype=bool)
        reach[near] = (beyond.status & int(inverse.Status.TOO_FAR | inverse.Status.TOO_NEAR)) != 0
        allow = np.where(reach, 0.0, allow)
    if floor is not None:
        f = _evaluate(arm, P, (e + allow * d)[:, None], base, elbow, kind)[0][:, 0]
        allow = np.where(f >= floor - 1e-12, allow, 0.0)
    h = n // 2
    w = _box3(minimum_filter1d(allow, size=6 * h + 1, mode="nearest"), n)
    w = np.minimum(w, allow)
    return _project((e + w * d)[:, None], IV)[0][:, 0]


# ---------------------------------------------------------------------------------------------
# sequential and constant policies
# ---------------------------------------------------------------------------------------------
def _draw(IV, n_iv, rng):
    """One uniform draw from the feasible set at each sample (NaN where empty), (N,)."""
    w = np.nan_to_num(IV[..., 1] - IV[..., 0])
    c = np.cumsum(w, axis=1)
    u = rng.random(IV.shape[0]) * c[:, -1]
    k = np.minimum(np.sum(c < u[:, None], axis=1), IV.shape[1] - 1)
    rows = np.arange(IV.shape[0])
    e = IV[rows, k, 1] - (c[rows, k] - u)
    return np.where(n_iv > 0, inverse.wrap(e), np.nan)


def _mid_range(t, IV, n_iv, eps0, eps_rate):
    """Follow the middle of the interval holding eps at <= eps_rate rad/s."""
    N = t.size
    eps = np.full(N, np.nan)
    for a, b in _runs(n_iv > 0):
        ivs = [IV[i, :n_iv[i]].tolist() for i in range(a, b)]
        first = ivs[0]
        if eps0 is None:
            lo, hi = max(first, key=lambda v: v[1] - v[0])
            e = 0.5 * (lo + hi)
        else:
            e = float(_project(np.array([[eps0]]), IV[a:a + 1])[0][0, 0])
        for i in range(a, b):
            best = None
            for lo, hi in ivs[i - a]:
                full = hi - lo >= TAU - 4 * _EDGE
                u = lo + (e - lo) % TAU                       # e moved into [lo, lo + 2 pi)
                lo_u, hi_u = e - (u - lo), e - (u - lo) + (hi - lo)
                if full:
                    d, target, lim = 0.0, e, None
                elif u <= hi:
                    d, target, lim = 0.0, 0.5 * (lo_u + hi_u), (lo_u, hi_u)
                else:
                    up = lo_u + TAU - e                       # distance to the next interval start
                    down = e - hi_u
                    if down <= up:
                        d, target, lim = down, 0.5 * (lo_u + hi_u), (lo_u, hi_u)
                    else:
                        d, target, lim = up, 0.5 * (lo_u + hi_u) + TAU, (lo_u + TAU, hi_u + TAU)
                if best is None or d < best[0]:
                    best = (d, target, lim)
            _, target, lim = best
            if i > a:
                step = eps_rate * (t[i] - t[i - 1])
                target = min(max(target, e - step), e + step)
            if lim is not None:
                lo_l, hi_l = lim
                if hi_l - lo_l > 4 * _EDGE:
                    lo_l, hi_l = lo_l + _EDGE, hi_l - _EDGE
                target = min(max(target, lo_l), hi_l)
            e = target
            eps[i] = e
    return eps

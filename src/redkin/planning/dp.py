"""Rate-bounded eps along a path by dynamic programming over an eps grid (paper §4, eq. 47 along a path).

:func:`coupled` is what the ``"manipulability"`` and ``"limits"`` policies run:

1. **Grid and knots.** eps on a circular grid of step ``grid_step`` (rad),
   projected onto each sample's feasible set (:func:`redkin.planning.feasible.on_grid`),
   at knot samples spaced so that one grid step per knot is at most the rate
   bound; between knots eps may move ``w`` cells where ``w * grid_step <= eps_rate * dt_knot``.
2. **Reachability** (:func:`reach`): where no grid path can continue within the
   bound, that step's window is widened to the smallest move that does.
3. **Viterbi** (:func:`viterbi`): the grid path maximising the sum of the
   objective minus a small penalty per cell moved; with ``then`` a
   **bottleneck** pass (:func:`bottleneck`) first fixes the best achievable
   minimum of the objective, and the sum of the ``then`` objectives is
   maximised among the paths that reach it.
4. **Between knots** eps is interpolated linearly, projected onto each
   sample's set and smoothed without leaving it (:func:`smooth_inside`, three
   passes of a box filter, :func:`box3`).

With ``eps_rate = inf`` there is no coupling: the per-sample optimum
:func:`redkin.planning.objectives.best_eps`. See docs/trajectory.md.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .._numeric import project, runs, wrap
from .._numeric.intervals import EDGE
from ..kinematics import inverse
from .feasible import edge_distance, eps_grid, evaluate, on_grid
from .objectives import DEFAULT_GRID_STEP, Objective, Preferred, best_eps
from .._typing import BoolArray, FloatArray, IntArray

if TYPE_CHECKING:
    from ..models.arm import ArmModel
    from .feasible import FeasibleSets

__all__ = ["coupled", "viterbi", "bottleneck", "reach", "box3", "smooth_inside", "DEFAULT_GRID_STEP",
           "DEFAULT_SMOOTH", "MOVE_PENALTY"]

#: Default total width (s) of the eps smoothing filter.
DEFAULT_SMOOTH = 0.2
#: DP penalty per grid cell moved, relative to the objective's maximum (against chatter).
MOVE_PENALTY = 1e-3


def viterbi(f: FloatArray, mask: BoolArray, wins: IntArray, lam: float = MOVE_PENALTY) -> IntArray:
    """The grid path maximising ``sum f - lam * |moves|`` through ``mask``; cell indices (K,).

    Parameters
    ----------
    f : ndarray, (K, G)
        Value of each cell of a circular grid at each of K knots.
    mask : ndarray of bool, (K, G)
        Allowed cells; a path through them must exist (see :func:`reach`).
    wins : ndarray of int, (K - 1,)
        Most cells the path may move between knot i and i + 1 (circularly).
    lam : float
        Penalty per cell moved.

    Examples
    --------
    >>> viterbi(np.array([[1.0, 0, 0], [0, 0, 1]]), np.ones((2, 3), bool), np.array([1])).tolist()
    [0, 2]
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


def bottleneck(f: FloatArray, mask: BoolArray, wins: IntArray) -> float:
    """Largest m such that a grid path through ``mask`` (moves within ``wins``) has f >= m at every knot.

    Arguments as :func:`viterbi`; -inf if no path exists.

    Examples
    --------
    >>> f = np.array([[1.0, 0.2, 0.5], [0.1, 0.3, 0.9]])
    >>> float(bottleneck(f, np.ones((2, 3), bool), np.array([0]))), float(bottleneck(f, np.ones((2, 3), bool), np.array([1])))
    (0.5, 0.9)
    """
    B = np.where(mask[0], f[0], -np.inf)
    for i in range(1, f.shape[0]):
        w = int(wins[i - 1])
        best = B.copy()
        for d in range(1, w + 1):
            best = np.maximum(best, np.maximum(np.roll(B, -d), np.roll(B, d)))
        B = np.where(mask[i], np.minimum(f[i], best), -np.inf)
    return float(B.max())


def reach(mask: BoolArray, wins: IntArray, restart: bool = False) -> list[int]:
    """Forward reachability; widen a window, in place, where no grid path could continue.

    Where the allowed cells at knot i cannot be reached within ``wins[i - 1]``
    from any path so far (the interval holding eps moves faster than the bound
    or vanishes), ``wins[i - 1]`` is widened to the smallest move that reaches
    one: eps then jumps by the least possible amount. With ``restart=True`` it is
    widened to any move instead and the reachable cells start again from all of
    knot i's (as :func:`redkin.planning.feasible.rate_reachable` does on the exact
    sets): the path may then land where it stays within the bound afterwards, rather
    than jump by the least amount at i and again wherever that landing is cut off
    later. Returns the knot indices where that happened. Every knot must have an
    allowed cell.

    Examples
    --------
    >>> wins = np.array([1])
    >>> reach(np.array([[1, 0, 0, 0, 0], [0, 0, 0, 1, 0]], bool), wins), wins.tolist()
    ([1], [2])
    >>> wins = np.array([1])
    >>> reach(np.array([[1, 0, 0, 0, 0, 0], [0, 0, 1, 1, 0, 0]], bool), wins, restart=True), wins.tolist()
    ([1], [3])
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
        if restart and not nxt.any():
            w, nxt = G // 2, mask[i].copy()
        while not nxt.any() and w < G // 2:
            w += 1
            D |= np.roll(R, w) | np.roll(R, -w)
            nxt = mask[i] & D
        if w != wins[i - 1]:
            wins[i - 1] = w
            widened.append(i)
        R = nxt
    return widened


def box3(x: FloatArray, n: int) -> FloatArray:
    """Three passes of a centred box filter of ``2 (n // 2) + 1`` samples, (N,) -> (N,).

    Padded by odd reflection about the end values, so that a straight line is
    kept exactly (no bending at the ends); constants are kept, and the largest
    slope never grows.

    Examples
    --------
    >>> box3(np.array([0.0, 1.0, 2.0, 3.0, 4.0]), 3).tolist()
    [0.0, 1.0, 2.0, 3.0, 4.0]
    """
    if n <= 1 or x.size < 3:
        return x
    h = min(n // 2, x.size - 1)
    for _ in range(3):
        xp = np.concatenate([2 * x[0] - x[h:0:-1], x, 2 * x[-1] - x[-2:-h - 2:-1]])
        c = np.cumsum(np.concatenate([[0.0], xp]))
        x = (c[2 * h + 1:] - c[:-2 * h - 1]) / (2 * h + 1)
    return x


def smooth_inside(arm: ArmModel, P: FloatArray, e: FloatArray, intervals: FloatArray, n: int, branch: tuple[int, int],
                  objective: Objective | None = None, floor: float | None = None,
                  step: float = DEFAULT_GRID_STEP) -> FloatArray:
    """Smooth the feasible eps path ``e`` (N,) rad without leaving the feasible set.

    ``s = box3(e, n) - e`` is applied with a weight ``w`` in [0, 1] per sample:
    the largest step towards the smoothed value that stays in the interval
    holding ``e`` (and, with ``floor``, keeps ``objective >= floor``), zero
    where e rides on a reach boundary of the set (within ``step`` rad of it; q3
    varies like the square root of the distance there, so pulling eps off and
    back on would kink q3), made smooth by a minimum filter as wide as the box
    filter's support followed by the same box filter, so that ``w`` never
    exceeds the allowed fraction. ``P`` (N, 3) m, ``intervals`` (N, I, 2) rad,
    ``n`` the box width (samples), ``step`` (rad). Returns eps (N,) rad; ``e`` is not modified.
    """
    if n <= 1 or e.size < 3:
        return e
    from scipy.ndimage import minimum_filter1d
    base, elbow = branch
    sm = box3(e, n)
    d = sm - e
    proj = project(sm[:, None], intervals)[0][:, 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        allow = np.where(np.abs(d) > 0, 1.0 - np.abs(proj - sm) / np.abs(d), 1.0)
    allow = np.clip(np.nan_to_num(allow), 0.0, 1.0)
    dist, side = edge_distance(e, intervals)
    near = dist < 2 * step
    if near.any():
        beyond = inverse.ik(arm, P[near], e[near] + side[near] * (dist[near] + 1e-6), base=base, elbow=elbow)
        on_reach = np.zeros(e.size, dtype=bool)
        on_reach[near] = (beyond.status & int(inverse.Status.TOO_FAR | inverse.Status.TOO_NEAR)) != 0
        allow = np.where(on_reach, 0.0, allow)
    if floor is not None:
        f = evaluate(arm, P, (e + allow * d)[:, None], branch, objective)[0][:, 0]  # type: ignore[arg-type]  # with floor
        allow = np.where(f >= floor - 1e-12, allow, 0.0)
    h = n // 2
    w = box3(minimum_filter1d(allow, size=6 * h + 1, mode="nearest"), n)
    w = np.minimum(w, allow)
    return project((e + w * d)[:, None], intervals)[0][:, 0]


def coupled(arm: ArmModel, t: FloatArray, P: FloatArray, feasible: FeasibleSets, branch: tuple[int, int],
            objective: Objective, eps_rate: float, grid_step: float = DEFAULT_GRID_STEP, smooth: float = DEFAULT_SMOOTH,

            then: tuple | None = None, prefer: tuple | None = None) -> tuple[FloatArray, list]:
    """eps along a sampled path maximising an objective with ``|d eps/dt| <= eps_rate``.

    Parameters
    ----------
    arm : ArmModel
    t : ndarray, (N,)
        Sample times (s), increasing.
    P : ndarray, (N, 3)
        Targets (m).
    feasible : FeasibleSets
        The branch's feasible sets at P (:func:`redkin.planning.feasible.feasible_sets`).
    branch : (base, elbow)
    objective : Objective
        Maximised: its sum over the knots, or, with ``then``, its minimum.
    eps_rate : float
        Bound on |d eps/dt| (rad/s), > 0; ``inf``: the per-sample optimum (:func:`best_eps`).
    grid_step : float
        eps grid (rad), must divide 2 pi.
    smooth : float
        Total width (s) of the smoothing filter, >= 0.
    then : sequence of (weight, Objective), optional
        Second pass: among the grid paths whose smallest ``objective`` is the
        best achievable (a bottleneck pass), maximise the sum of
        ``sum_k weight_k * objective_k / max(objective_k)``.
    prefer : (eps0, weight), optional
        Subtract ``weight * angdiff(eps, eps0)^2`` (eps0 rad, weight per rad^2)
        from the normalised objective of every cell (both passes); with
        ``eps_rate = inf``, from ``objective / max`` of the per-sample optimum.

    Returns
    -------
    eps : ndarray, (N,)
        rad, inside each sample's feasible set (NaN where it has none).
    jumps : list of int
        Knot samples where a widened window was used (eps moved faster than the bound).

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> from redkin.planning import objectives
    >>> from redkin.planning.feasible import feasible_sets
    >>> arm, t = powercube(), np.linspace(0.0, 3.0, 31)
    >>> P = paths.eq43()(t)
    >>> eps, jumps = coupled(arm, t, P, feasible_sets(arm, P), (1, 1), objectives.Manipulability(), 1.0)
    >>> bool(np.all(np.abs(np.diff(eps)) <= 1.0 * 0.1 + 1e-12)), jumps
    (True, [])
    """
    N = t.size
    IV, n_iv = feasible
    eps = np.full(N, np.nan)
    jumps: list = []
    g = eps_grid(grid_step)
    if not np.isfinite(eps_rate):
        obj = objective
        if prefer is not None and np.any(n_iv > 0):
            _, v = best_eps(arm, P[n_iv > 0], branch, objective, grid_step)
            v = v[np.isfinite(v)]
            obj = Preferred(objective, prefer[0], prefer[1], float(np.max(np.abs(v))) if v.size and np.any(v) else 1.0)
        e, _ = best_eps(arm, P[n_iv > 0], branch, obj, grid_step)
        eps[n_iv > 0] = e
        return eps, jumps
    then = tuple(then or ())
    extra = tuple(obj for _, obj in then)
    dt_med = float(np.median(np.diff(t))) if N > 1 else 1.0
    k = max(1, math.ceil(grid_step / (eps_rate * dt_med) - 1e-9))
    g0 = g
    for a, b in runs(n_iv > 0):
        knots = np.arange(a, b, k)
        if knots[-1] != b - 1:
            knots = np.append(knots, b - 1)
        Pk = P[knots]
        # a run that starts pinned to one eps (track's start=: a set of one point) has that eps on its grid,
        # so that the path can stay exactly there
        off = 0.0
        lo0, hi0 = IV[a, 0]
        if n_iv[a] == 1 and hi0 - lo0 <= 4 * EDGE:
            off = float(wrap(0.5 * (lo0 + hi0) - g0[0]))
            off -= grid_step * round(off / grid_step)
        g = g0 + off
        E, f, mask, values = on_grid(arm, Pk, IV[knots], g, grid_step, branch, objective, extra)
        lost = ~mask.any(axis=1)           # interval thinner than the IK tolerance: use best_eps there
        if lost.any():
            e1, f1 = best_eps(arm, Pk[lost], branch, objective, grid_step)
            found = np.isfinite(e1)        # still nothing: a tangency (measure ~0), left infeasible
            lost[np.flatnonzero(lost)[~found]] = False
            e1, f1 = e1[found], f1[found]
        if lost.any():
            cell = np.round((wrap(e1 - off) + math.pi) / grid_step).astype(int) % g.size
            rows = np.flatnonzero(lost)
            E[rows, cell], f[rows, cell], mask[rows, cell] = e1, f1, np.isfinite(f1)
            if extra:
                q1 = np.nan_to_num(inverse.ik(arm, Pk[lost], np.nan_to_num(e1), base=branch[0], elbow=branch[1]).q)
                for v, obj in zip(values, extra):
                    v[rows, cell] = obj(arm, q1)
        # a knot with no feasible cell even so (a tangency: set of measure ~0) is invalid; the DP
        # passes through it unconstrained
        empty = ~mask.any(axis=1)
        mask[empty], f[empty] = True, 0.0
        E[empty] = np.where(np.isnan(E[empty]), g, E[empty])
        for v in values:
            v[empty] = 0.0
        wins = np.floor(eps_rate * np.diff(t[knots]) / grid_step + 1e-9).astype(int)
        fmax = np.max(np.abs(f[mask])) if mask.any() else 1.0
        pen = 0.0
        if prefer is not None:
            pen = prefer[1] * wrap(np.nan_to_num(E) - prefer[0]) ** 2
        fs: Any = np.where(mask, f / (fmax or 1.0) - pen, -np.inf)     # then: a sum of the terms
        widened = reach(mask, wins)
        floor = None
        if then:
            mstar = bottleneck(fs, mask, wins)
            mask = mask & (fs >= mstar - 1e-12)
            fs = None
            for (weight, _), v in zip(then, values):
                term = weight * v / max(v[mask].max(), 1e-300)
                fs = term if fs is None else fs + term
            fs = np.where(mask, fs - pen, -np.inf)
            floor = mstar * fmax
        cells = viterbi(fs, mask, wins, MOVE_PENALTY)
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
            seg = project(seg[:, None], IV[u0:u1])[0][:, 0]
            eps[u0:u1] = smooth_inside(arm, P[u0:u1], seg, IV[u0:u1], int(round(smooth / dt_med / 3)),
                                       branch, objective, floor, grid_step)
            if u1 - u0 >= 2 and t[u1 - 1] - t[u1 - 2] < 0.5 * dt_med:
                # a short last step (duration not a whole number of dt): the filter works per sample,
                # so take the unsmoothed increment there
                last = eps[u1 - 2] + seg[-1] - seg[-2]
                eps[u1 - 1] = project(np.array([[last]]), IV[u1 - 1:u1])[0][0, 0]
        eps[knots[empty]] = np.nan
    return eps, jumps

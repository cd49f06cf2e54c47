"""Tracking a Cartesian path with an arm of n != 3 links: the n - 2 link angles phi chosen continuously.

For n = 3, :func:`redkin.planning.track` chooses eps on the exact feasible
intervals (the DP of :mod:`redkin.planning.dp`). For n >= 4 the feasible set of
one sample is a region of the (n-2)-torus of ``phi = (phi_3, ..., phi_n)``
(:mod:`redkin.kinematics.nlink`), and :func:`track_n` solves the same policies
on it by sampling and a rate-limited local search. Both return a
:class:`redkin.planning.Trajectory` (q (N, 1 + n), ``phi`` (N, n - 2), ``eps`` =
phi_n, the tool's angle).

Feasible means: the IK of the branch succeeds at phi (reach and every joint
limit) and phi is inside ``phi_range`` (each coordinate, mod 2 pi; ``eps_range``
restricts phi_n, the tool's angle, as for n = 3).

How each policy is solved (``s_i = phi_rate * dt``, or the path-paced step with ``rest``):

* ``"manipulability"``, ``"limits"``, :class:`~redkin.planning.policies.Maximize`
  (a callable ``f(arm, q)``): maximise the objective (eq. 45; the smallest
  normalised margin of q2..q_{1+n}; ``f``) greedily along the path. First
  sample (and the first after an invalid one): the best feasible point of a grid
  of ``grid`` points per coordinate, refined by a pattern search without rate bound
  (steps from half the grid spacing down to 1e-7 rad). Every next sample: from the
  previous phi, ``rounds`` rounds of a pattern search over the ``3^(n-2)`` stencil
  ``phi + h {-1, 0, 1}^(n-2)`` (h from ``s_i / 2``, / 3 per round), only points
  with every coordinate within ``s_i`` of the previous phi; the best feasible one
  is taken. Local: it follows a ridge of the objective, not the global optimum of
  the whole path (the DP of n = 3 does that for one parameter; a DP over an
  (n-2)-dimensional grid is not done). Where no stencil point is feasible (the
  feasible region's edge moved past phi), the best feasible point of a grid of
  11^(n-2) (5^(n-2) for n >= 5) points of the box ``|dphi_k| <= s_i``; where
  none is, the sample is invalid and the search restarts from the grid.
* ``"mid-range"``: coordinate-wise middle. At every sample and for each
  coordinate k in turn, the feasible run of the line through phi along phi_k
  (sampled every ``grid_step`` = 0.5 deg) that holds phi_k; phi_k moves towards
  its middle by at most ``s_i`` (kept where the line is feasible all round, as n =
  3 keeps eps on a full circle). First sample: ``phi=`` / ``start``'s phi, else the
  feasible grid point farthest from the infeasible ones, then 10 unbounded sweeps.
* ``"constant"``: ``phi=`` held (else ``start``'s phi, else one uniform draw
  from the feasible grid points of the first reachable sample, ``seed``);
  samples where it is infeasible are invalid.
* ``"random-per-sample"``: a uniform draw per sample among up to 256 random
  points of the range box (then the feasible grid points): the strawman, not continuous.

Continuity: every policy but ``"random-per-sample"`` moves each coordinate of
phi by at most ``s_i`` between consecutive valid samples, so ``|dphi_k/dt| <=
phi_rate`` (rad/s) on every valid run, by construction; the search restarts
only after an invalid sample. ``start=q_now`` starts at its phi (the nearest
feasible grid point if its own phi is not feasible) and its branch.

Not for n >= 4: ``branch="auto"``, ``torque_limits=True``, the DP options
(``eps_rate`` — use ``phi_rate`` —, ``grid_step``, ``smooth``, ``prefer``,
``limit_margin``), a scalar ``eps``/``start`` of eps: ValueError naming it.
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import numbers

import numpy as np

from .._numeric import TAU, runs, wrap
from ..kinematics import forward, inverse, nlink
from . import objectives
from .objectives import DEFAULT_GRID_STEP, FULL_TURN
from .paths import as_path, path_time
from .policies import (DEFAULT_EPS_RATE, DEFAULT_LIMIT_MARGIN, DEFAULT_SMOOTH, Constant, CoupledPolicy, LimitMargin,
                       Manipulability, Maximize, MidRange, RandomPerSample, policy_from)
from .trajectory import Trajectory, finite_difference

__all__ = ["track_n", "NLINK_OPTIONS", "PHI_GRID_MAX"]

#: The options of :func:`track_n` beyond ``track``'s own (``seed`` goes to "constant" / "random-per-sample").
NLINK_OPTIONS = ("phi", "phi_rate", "phi_range", "grid", "rounds", "seed")
#: The largest first-sample grid (points in all) :func:`track_n` builds.
PHI_GRID_MAX = 200_000
_REFUSED = {"eps": "give phi= (n - 2 link angles, rad) for an arm of n >= 4 links",
            "eps_rate": "the rate bound of the n - 2 link angles is phi_rate= (rad/s)",
            "grid_step": "the DP eps grid is for n = 3; for n >= 4 the first sample's grid is grid= points per angle",
            "smooth": "the DP smoothing is for n = 3 (the local search of n >= 4 is continuous by construction)",
            "prefer": "a preferred eps is for n = 3; restrict the angles with phi_range= / eps_range=",
            "limit_margin": "the limit margin of the DP is for n = 3; use policy 'limits' or phi_range=",
            "start": None}


def _objective_of(policy):
    if isinstance(policy, Manipulability):
        return objectives.Manipulability()
    if isinstance(policy, LimitMargin):
        return objectives.LimitMargin()
    return policy.objective


def _as_ranges(phi_range, eps_range, d):
    """(d, 2) rad arcs or None per coordinate."""
    out = [None] * d
    if phi_range is not None:
        r = np.asarray(phi_range, dtype=float)
        if r.shape == (2,):
            r = np.broadcast_to(r, (d, 2))
        if r.shape != (d, 2) or not np.isfinite(r).all() or np.any(r[:, 1] < r[:, 0]):
            raise ValueError(f"phi_range must be (lo, hi) or ({d}, 2) rows of (lo, hi) rad with lo <= hi, "
                             f"got {phi_range!r}")
        out = [None if hi - lo >= FULL_TURN else (float(lo), float(hi)) for lo, hi in r]
    if eps_range is not None:
        try:
            lo, hi = (float(v) for v in eps_range)
        except (TypeError, ValueError):
            raise ValueError(f"eps_range must be (lo, hi) rad, got {eps_range!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError(f"eps_range must be (lo, hi) rad with lo <= hi, got {eps_range!r}")
        if out[-1] is not None:
            raise ValueError("give the tool angle's range once: eps_range or the last row of phi_range")
        out[-1] = None if hi - lo >= FULL_TURN else (lo, hi)
    return out


def _in_range(phi, ranges):
    ok = np.ones(phi.shape[:-1], bool)
    for k, r in enumerate(ranges):
        if r is not None:
            ok &= np.mod(phi[..., k] - r[0], TAU) <= (r[1] - r[0]) + 1e-12
    return ok


def _axes(ranges, G):
    return [(-math.pi + TAU * np.arange(G) / G) if r is None else r[0] + (r[1] - r[0]) * (np.arange(G) + 0.5) / G
            for r in ranges]


def _policy_n(policy, options, n):
    """The policy object (its rate bound set to phi_rate) and the n-link options, or ValueError."""
    for k in list(options):
        if k in _REFUSED and _REFUSED[k]:
            raise ValueError(f"option {k!r} does not apply to an arm of {n} links: {_REFUSED[k]}")
    own = {k: options.pop(k) for k in list(options) if k in NLINK_OPTIONS}
    if options:
        raise ValueError(f"track for an arm of {n} links takes the options {', '.join(NLINK_OPTIONS)}; "
                         f"got {', '.join(sorted(options))}")
    seed = own.pop("seed", None)
    if isinstance(policy, str) and policy in ("constant", "random-per-sample"):
        policy = policy_from(policy, seed=seed)
    elif seed is not None:
        raise ValueError("seed= goes with policy 'constant' or 'random-per-sample'")
    else:
        policy = policy_from(policy)
    if isinstance(policy, Constant) and policy.eps is not None:
        raise ValueError(_REFUSED["eps"])
    if isinstance(policy, MidRange) and (policy.start is not None or policy.prefer is not None):
        raise ValueError("MidRange(start=, prefer=) hold an eps (n = 3); for n >= 4 give phi= / start= (a "
                         "configuration) and phi_range=")
    if isinstance(policy, CoupledPolicy):
        for f, v in (("grid_step", DEFAULT_GRID_STEP), ("smooth", DEFAULT_SMOOTH), ("prefer", None),
                     ("limit_margin", DEFAULT_LIMIT_MARGIN)):
            if getattr(policy, f) != v:
                raise ValueError(f"option {f!r} does not apply to an arm of {n} links: {_REFUSED[f]}")
    if not isinstance(policy, (Constant, MidRange, Manipulability, LimitMargin, Maximize, RandomPerSample)):
        raise ValueError(f"policy {policy.name!r} chooses eps on feasible intervals (n = 3); for {n} links the "
                         f"policies are constant, mid-range, manipulability, limits, random-per-sample, Maximize(f)")
    rate = own.pop("phi_rate", None)
    if rate is None:
        rate = policy.eps_rate if policy.eps_rate is not None else DEFAULT_EPS_RATE
    if isinstance(rate, bool) or not isinstance(rate, numbers.Real) or not (math.isfinite(rate) and rate > 0):
        raise ValueError(f"phi_rate must be a positive finite number (rad/s), got {rate!r}")
    if isinstance(policy, (MidRange, CoupledPolicy)):
        policy = dataclasses.replace(policy, eps_rate=float(rate))
    return policy, float(rate), own, seed


def track_n(arm, path, dt=0.01, policy="manipulability", branch=None, *, duration=None, eps_range=None, start=None,
            rest="auto", progress=None, torque_limits=False, **options):
    """Track ``path`` with an arm of n != 3 links; see the module docstring for how phi is chosen.

    Parameters as :func:`redkin.planning.track`, and:

    phi : (n - 2,) rad, optional
        The angles held by ``"constant"``, the first sample's of the others.
    phi_rate : float
        rad/s, the bound on every |dphi_k/dt| (default the policy's ``eps_rate``, 1).
    phi_range : (lo, hi) or (n - 2, 2), optional
        rad, per coordinate (mod 2 pi); ``eps_range`` restricts phi_n.
    grid : int
        Points per coordinate of the first sample's grid (default about 4096 in all).
    rounds : int
        Pattern-search rounds per sample (default 3).
    seed : int, optional
        Of ``"constant"`` (no phi) and ``"random-per-sample"``.

    Returns
    -------
    Trajectory
        q (N, 1 + n), phi (N, n - 2), eps = phi_n; ``params`` hold ``phi_rate``,
        ``grid``, ``search`` and the policy's values (``phi`` of "constant").

    >>> from redkin.models import ArmModel
    >>> from redkin.planning import paths
    >>> arm = ArmModel(0.3, (0.3, 0.3, 0.2, 0.15))
    >>> tr = track_n(arm, paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 1.0), dt=0.05)
    >>> tr.q.shape, bool(tr.ok.all()), tr.report()["phi"]["max_rate"] <= 1.0
    ((21, 5), True, True)
    """
    n = len(arm.links)
    d = n - 2
    if torque_limits:
        raise ValueError(f"torque_limits=True is for n = 3 (the cut of the exact eps sets); not for {n} links")
    if isinstance(branch, str):
        raise ValueError(f"branch={branch!r}: for an arm of {n} links give (base, elbow) or an index 0-3")
    if start is not None and np.ndim(start) == 0:
        raise ValueError(f"start must be where the arm is, a configuration ({1 + n},) (rad), got {start!r}")
    policy, rate, own, seed = _policy_n("manipulability" if policy is None else policy, dict(options), n)
    if not (isinstance(dt, numbers.Real) and not isinstance(dt, bool) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    grid = own.get("grid")
    G = max(4, int(round(4096 ** (1 / d)))) if d and grid is None else (grid or 1)
    if isinstance(G, bool) or not isinstance(G, numbers.Integral) or G < 2 and d:
        raise ValueError(f"grid must be an integer >= 2 (points per link angle), got {grid!r}")
    if d and G ** d > PHI_GRID_MAX:
        raise ValueError(f"grid={G} gives {G ** d} points for {d} angles; at most {PHI_GRID_MAX}: lower grid")
    rounds = own.get("rounds", 3)
    if isinstance(rounds, bool) or not isinstance(rounds, numbers.Integral) or rounds < 1:
        raise ValueError(f"rounds must be an integer >= 1, got {rounds!r}")
    ranges = _as_ranges(own.get("phi_range"), eps_range, d) if d else []
    if start is not None:
        start = np.asarray(start, dtype=float)
        if start.shape != (1 + n,) or not np.isfinite(start).all():
            raise ValueError(f"start must be one configuration ({1 + n},) (rad), got {start!r}")
    phi0 = own.get("phi")
    if phi0 is not None:
        phi0 = np.asarray(phi0, dtype=float)
        if phi0.shape != (d,) or not np.isfinite(phi0).all():
            raise ValueError(f"phi must be {d} finite link angles (rad) for an arm of {n} links, got {own['phi']!r}")
    elif start is not None:
        phi0 = np.cumsum(start[1:])[2:]
    if branch is None:
        branch = nlink.branch_of_n(arm, start) if start is not None else inverse.DEFAULT_BRANCH
    branch = inverse.parse_branch(branch)
    b = inverse.branch_index(branch)
    path = as_path(path, duration)
    step = progress if progress is not None else (lambda text: None)
    t = path.times(dt)
    P = np.asarray(path(t), dtype=float).reshape(t.size, 3)
    if not np.all(np.isfinite(P)):
        raise ValueError(f"path {path.name!r} is NaN or infinite at some sample")
    if rest == "auto":
        sp = path.speed(t)
        peak = float(sp.max()) if sp.size else 0.0
        rest = bool(peak > 0 and sp[0] <= 1e-4 * peak and sp[-1] <= 1e-4 * peak)
    elif not isinstance(rest, (bool, np.bool_)):
        raise ValueError(f"rest must be 'auto', True or False, got {rest!r}")
    tau = path_time(path, t) if rest else t
    steps = rate * np.diff(tau)                       # the bound on each |dphi_k| from sample i - 1 to i
    N = t.size
    obj = _objective_of(policy) if isinstance(policy, (CoupledPolicy,)) else None

    def feasible(i, cand):
        sol = nlink.ik_all_n(arm, P[i], cand, branch=b)
        return sol.ok & _in_range(cand, ranges), sol.q

    def value(i, cand):
        ok, q = feasible(i, cand)
        v = np.asarray(obj(arm, np.where(ok[:, None], q, 0.0)), dtype=float) if ok.any() else np.zeros(ok.shape)
        return np.where(ok, v, -np.inf)

    axes = _axes(ranges, G) if d else []
    full = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, d) if d else np.zeros((1, 0))
    spacing = np.array([a[1] - a[0] if a.size > 1 else 1.0 for a in axes])
    stencil = np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=d)))
    box_grid = np.array(list(itertools.product(np.linspace(-1.0, 1.0, 11 if d <= 2 else 5), repeat=d)))
    PHI = np.full((N, d), np.nan)
    params = {"eps_rate": rate, "phi_rate": rate, "grid": int(G) if d else 0, "rest": bool(rest)}
    step(f"phi ({policy.name})")

    def pattern(i, x, h, box=None, tol=0.0):
        """Pattern search from x (feasible or not) with initial steps h (d,); within box of x0 if given."""
        x0 = x
        best = value(i, x[None])[0]
        while np.max(h) > tol:
            cand = x + h * stencil
            if box is not None:
                cand = cand[np.all(np.abs(cand - x0) <= box + 1e-15, axis=-1)]
            v = value(i, cand)
            k = int(np.argmax(v))
            if np.isfinite(v[k]) and v[k] >= best:
                x, best = cand[k], v[k]
            elif not np.isfinite(best):
                return None
            h = h / 3
            if box is not None and tol == 0.0 and h[0] < box / 3 ** rounds:
                break
        return x if np.isfinite(best) else None

    def nearest_feasible(i, target):
        ok, _ = feasible(i, full)
        if not ok.any():
            return None
        dist = np.abs(wrap(full[ok] - target)).max(axis=-1)
        return full[ok][int(np.argmin(dist))]

    if d == 0:
        PHI = np.zeros((N, 0))
    elif isinstance(policy, Constant):
        if phi0 is None:
            for i in range(N):
                ok, _ = feasible(i, full)
                if ok.any():
                    rng = np.random.default_rng(seed)
                    phi0 = full[ok][int(rng.integers(ok.sum()))]
                    params.update(drawn=True, seed=seed)
                    break
            else:
                phi0 = np.zeros(d)
        phi0 = wrap(phi0)
        params["phi"] = [float(v) for v in phi0]
        for i in range(N):
            if feasible(i, phi0[None])[0][0]:
                PHI[i] = phi0
    elif isinstance(policy, RandomPerSample):
        rng = np.random.default_rng(seed)
        lo = np.array([-math.pi if r is None else r[0] for r in ranges])
        span = np.array([TAU if r is None else r[1] - r[0] for r in ranges])
        for i in range(N):
            cand = lo + span * rng.random((256, d))
            ok, _ = feasible(i, cand)
            if not ok.any():
                cand = full
                ok, _ = feasible(i, cand)
            if ok.any():
                PHI[i] = cand[ok][int(rng.integers(ok.sum()))]
        params["seed"] = seed
    elif isinstance(policy, MidRange):
        line_u = -math.pi + DEFAULT_GRID_STEP * np.arange(int(round(TAU / DEFAULT_GRID_STEP)))

        def centre(i, x, box):
            for k in range(d):
                cand = np.repeat(x[None], line_u.size, axis=0)
                cand[:, k] = x[k] + line_u
                ok, _ = feasible(i, cand)
                z = int(np.argmin(np.abs(line_u)))      # u = 0: x itself
                if not ok[z] or ok.all():
                    continue
                j0 = z
                while ok[(j0 - 1) % ok.size] and j0 - z > -ok.size:
                    j0 -= 1
                j1 = z
                while ok[(j1 + 1) % ok.size] and j1 - z < ok.size:
                    j1 += 1
                mid = 0.5 * (line_u[z] + (j0 - z) * DEFAULT_GRID_STEP + line_u[z] + (j1 - z) * DEFAULT_GRID_STEP)
                move = mid if box is None else min(max(mid, -box), box)
                y = x.copy()
                y[k] += move
                if feasible(i, y[None])[0][0]:
                    x = y
            return x

        cur = None
        for i in range(N):
            if cur is None or i == 0:
                if i == 0 and phi0 is not None:
                    cur = phi0 if feasible(0, phi0[None])[0][0] else nearest_feasible(0, phi0)
                else:
                    ok, _ = feasible(i, full)
                    if ok.any():
                        from scipy import ndimage
                        mask = ok.reshape((G,) * d)
                        reps = tuple(3 if r is None else 1 for r in ranges)
                        tiled = np.tile(mask, reps)
                        dist = ndimage.distance_transform_edt(tiled)
                        sl = tuple(slice(G, 2 * G) if r is None else slice(0, G) for r in ranges)
                        cur = full[int(np.argmax(dist[sl].reshape(-1)))]
                        for _ in range(10):
                            cur = centre(i, cur, None)
                    else:
                        cur = None
            else:
                if feasible(i, cur[None])[0][0]:
                    cur = centre(i, cur, steps[i - 1])
                else:
                    cur = None                                   # infeasible at the held phi: restart next
            if cur is not None and feasible(i, cur[None])[0][0]:
                PHI[i] = cur
            else:
                cur = None
        params["search"] = "coordinate-wise middle of the feasible line runs, 0.5 deg sampling"
    else:                                                       # objective policies: the local search
        cur = None
        for i in range(N):
            if cur is None:
                if i == 0 and phi0 is not None:                 # start there (or at the nearest feasible phi)
                    cur = phi0 if feasible(0, phi0[None])[0][0] else nearest_feasible(0, phi0)
                else:
                    v = value(i, full)
                    k = int(np.argmax(v))
                    cur = pattern(i, full[k], spacing / 2, tol=1e-7) if np.isfinite(v[k]) else None
            else:
                s = steps[i - 1]
                prev, cur = cur, pattern(i, cur, np.full(d, s / 2), box=s)
                if cur is None and s > 0:                     # the stencil missed: a dense grid of the box
                    cand = prev + s * box_grid
                    v = value(i, cand)
                    k = int(np.argmax(v))
                    cur = cand[k] if np.isfinite(v[k]) else None
            if cur is not None:
                PHI[i] = cur
        params["search"] = (f"grid {G}^{d} + pattern search at the first sample, then {rounds} rounds of the "
                            f"3^{d} stencil within phi_rate * dt per sample")
    step("inverse kinematics")
    valid = np.all(np.isfinite(PHI), axis=1)
    held = PHI.copy()
    if d and valid.any():                                       # status of invalid samples: at the nearest phi
        idx = np.arange(N)
        prev = np.maximum.accumulate(np.where(valid, idx, -1))
        nxt = np.minimum.accumulate(np.where(valid, idx, N)[::-1])[::-1]
        src = np.where(prev >= 0, prev, nxt)
        held = PHI[np.clip(src, 0, N - 1)]
    held = np.nan_to_num(held)
    sol = nlink.ik_all_n(arm, P, held, branch=b)
    ok = valid & sol.ok & (_in_range(held, ranges) if d else True)
    status = np.asarray(sol.status, dtype=np.uint16).copy()
    q = np.where(ok[:, None], sol.q, np.nan)
    lim = np.asarray(arm.limits, dtype=float)
    span = lim[:, 1] - lim[:, 0]
    for j in range(1 + n):                                      # a limited joint may not cross its gap
        if span[j] < FULL_TURN:
            dq = np.abs(np.diff(q[:, j]))
            cross = np.flatnonzero((np.nan_to_num(dq) > math.pi) & ok[:-1] & ok[1:]) + 1
            ok[cross] = False
            status[cross] |= np.uint16(int(inverse.Status[f"Q{j + 1}_LIMIT"]))
    q = np.where(ok[:, None], q, np.nan)
    for a, c in runs(ok):
        for j in range(1 + n):
            if span[j] >= FULL_TURN:
                q[a:c, j] = np.unwrap(q[a:c, j])
    if start is not None and ok[0]:
        a, c = runs(ok)[0]
        q[a:c] += np.where(span >= FULL_TURN, TAU * np.round((start - q[0]) / TAU), 0.0)
        params["start"] = {"q": [float(v) for v in start], "branch": list(nlink.branch_of_n(arm, start)),
                           "offset": float(np.linalg.norm(forward.position(arm, start) - P[0])),
                           "phi": [float(v) for v in PHI[0]]}
    PHI = np.where(ok[:, None], PHI, np.nan)
    tool = np.where(ok, np.sum(np.where(ok[:, None], q[:, 1:], 0.0), axis=1), np.nan)
    for a, c in runs(ok):                                       # eps = phi_n (continuous), or q2 + q3 for n = 2
        tool[a:c] = np.unwrap(tool[a:c])
        tool[a:c] -= TAU * np.round((tool[a] - wrap(tool[a])) / TAU)
    eps = PHI[:, -1].copy() if d else tool
    step("derivatives")
    qd = finite_difference(q, t, ok)
    qdd = finite_difference(qd, t, ok)
    M = np.where(ok, forward.manipulability(arm, np.nan_to_num(q)), np.nan)
    return Trajectory(t, P, q, eps, qd, qdd, ok, status, M, (), arm, path, policy, branch, dt, params, PHI)

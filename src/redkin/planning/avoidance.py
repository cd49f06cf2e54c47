"""Obstacle avoidance in the redundant space: the ``"clearance"`` policy (ours) and ``"repulsive"`` (the baseline).

The paper's closing section: "the redundant space of the robot is used to
avoid the obstacle without affecting the terminal motion". Both policies
keep the end point on its path and choose eps; they differ in how.

* :class:`Clearance` (``"clearance"``) — the exact collision-free eps set of
  every sample (:func:`redkin.obstacles.freeset.free_sets`: the §3 feasible
  set minus where any link capsule is within ``margin`` of an obstacle, moving
  obstacles at the sample's time; and no self-collision), then the rate-bounded DP of
  :mod:`redkin.planning.dp` on it: a bottleneck pass maximises the smallest
  clearance along the path, then the sum of the clearance (``maximize="clearance"``)
  or of the manipulability (``maximize="manipulability"``: manipulability under
  the clearance floor ``margin``). Every grid cell of the DP lies in the free set
  where it is non-empty, so the chosen eps never comes within ``margin`` of an
  obstacle at a sample where some eps does not. Where the free set is empty,
  the whole feasible set is used and the smallest clearance is maximised
  (``params["unavoidable"]`` lists those samples).
* :class:`Repulsive` (``"repulsive"``) — the paper's "virtual repulsive force
  acting on the connecting link" and the field's classic: resolved-rate
  control at dt, ``q̇ = J⁺ (ṗ_d + K e) + (I − J⁺J) q̇₀`` with
  ``q̇₀ = Σ η (1/ρ − 1/ρ₀) / ρ² ∇_q ρ`` over every link-obstacle pair closer
  than the influence distance ρ₀ (Khatib 1986's potential; the null-space
  projection of Maciejewski & Klein 1985). ``∇_q ρ = J_cᵀ n`` (the closest
  point's Jacobian transposed times the unit normal) is evaluated by central
  differences of the closed-form distance. The trajectory holds the integrated
  q itself, which drifts from the path (``params["drift_max"]``, m) and may
  leave the starting elbow branch through q3 = 0 (``params["branch_changes"]``).
  The self-collision pairs and the floor (:mod:`redkin.obstacles.selfcollision`)
  repel like obstacles.

Both take ``obstacles`` (a :class:`redkin.obstacles.Scene`) and ``margin`` (m),
which :func:`redkin.planning.track` fills in from its ``obstacles=`` and ``margin=``.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from .._numeric import as_float, positive, project, runs
from ..kinematics import forward, inverse
from ..obstacles import Box, Capsule, Linear, Plane, Scene, Sphere, Waypoints
from ..obstacles.clearance import as_scene, q_clearances
from ..obstacles.freeset import free_sets
from ..obstacles.margin import DEFAULT_MARGIN, check_margin
from ..obstacles.selfcollision import q_self_clearances
from . import budget, dp, serial
from .feasible import FeasibleSets, eps_grid, intersect_sets, pack
from .objectives import DEFAULT_GRID_STEP
from .policies import DEFAULT_EPS_RATE, DEFAULT_SMOOTH, Choice, Context, Policy, Problem
from .._typing import FloatArray
from ..models.arm import ArmModel

__all__ = ["Clearance", "Repulsive", "free_path_exists", "CLEARANCE_GRID_STEP",
           "DEFAULT_RHO0", "DEFAULT_GAIN", "DEFAULT_TASK_GAIN",
           "free_along"]

for _cls in (Scene, Sphere, Capsule, Box, Plane, Linear, Waypoints):
    serial.register(_cls)

#: Default eps grid (rad) of the clearance policy's DP: 1 deg (the clearance is smooth in eps; the free sets
#: themselves are exact, and the DP's cells are projected onto them).
CLEARANCE_GRID_STEP = math.radians(1.0)
#: Default influence distance rho0 (m) of the repulsive baseline.
DEFAULT_RHO0 = 0.15
#: Default repulsive gain eta (m^3 rad / s per m of distance gradient) of the baseline.
DEFAULT_GAIN = 2e-3
#: Default task-space gain K (1/s) of the baseline's resolved-rate control.
DEFAULT_TASK_GAIN = 20.0


_number = as_float      # the vocabulary of redkin._numeric.checks


def _rate(v, what="eps_rate"):
    return positive(v, what, "rad/s", finite=False)      # inf: no bound


def _set(obj, **values):
    for k, v in values.items():
        object.__setattr__(obj, k, v)


def _scene(v):
    return None if v is None else as_scene(v)


def free_along(arm: ArmModel, P: FloatArray, scene: Scene, margin: float, times: FloatArray, branch: tuple[int, int],
               feasible: FeasibleSets, self_collision: bool = True) -> tuple:
    """The collision-free FeasibleSets of ``branch`` along the samples, and where none exists.

    ``P`` (N, 3) m, ``times`` (N,) s (where moving obstacles are), ``feasible``
    the branch's plain sets (cut by ``eps_range`` if any). Returns ``(free, empty)``:
    ``feasible`` minus where any link is within ``margin`` (m) of an obstacle or
    the arm hits itself; where that leaves nothing, minus the obstacles alone; kept
    whole where that too leaves nothing; and the bool mask (N,) of the samples
    where no eps is collision-free (obstacles and self). ``self_collision=False``: the obstacles alone.
    """
    k = inverse.branch_index(branch)
    sets, _ = free_sets(arm, P, scene, margin, times, branches=[k], self_collision=self_collision)
    rows = [list(s[k]) for s in sets]
    empty = intersect_sets(feasible, pack(rows)).counts == 0
    if self_collision and empty.any() and len(scene):
        # where the arm cannot miss itself, it still misses the obstacles where it can
        idx = np.flatnonzero(empty)
        obs, _ = free_sets(arm, P[idx], scene, margin, None if times is None else np.asarray(times)[idx],
                           branches=[k], self_collision=False)
        for i, s in zip(idx.tolist(), obs):
            rows[i] = list(s[k])
    return intersect_sets(feasible, pack(rows), fallback=True), empty


def _grid(arm, P, times, IV, g, step, branch, scene, margin=0.0, self_collision=True):
    """The eps grid projected onto each sample's set; clearance (m) and manipulability there, (N, G).

    The clearance is ``min(obstacle clearance, self-clearance + margin)``: the free sets' ``g`` plus ``margin``
    (the self-collision check's floor is 0, the obstacles' ``margin``).
    """
    N, G = P.shape[0], g.size
    E = np.empty((N, G))
    C = np.full((N, G), -np.inf)
    Mn = np.zeros((N, G))
    mask = np.zeros((N, G), dtype=bool)
    for s in range(0, N, 256):
        sl = slice(s, min(N, s + 256))
        e, dist = project(np.broadcast_to(g, (sl.stop - sl.start, G)), IV[sl])
        e = np.where(dist <= step / 2 + 1e-12, e, np.nan)
        ok_e = np.isfinite(e)
        sol = inverse.ik(arm, P[sl, None, :], np.where(ok_e, e, 0.0), base=branch[0], elbow=branch[1])
        ok = sol.ok & ok_e
        q = np.where(ok[..., None], sol.q, 0.0)
        c = q_clearances(arm, q, scene, times[sl, None])
        c = c.reshape(c.shape[:2] + (-1,)).min(axis=-1) if c.shape[-1] else np.full(ok.shape, np.inf)
        if self_collision:
            c = np.minimum(c, q_self_clearances(arm, q, scene.floor).min(axis=-1) + margin)
        E[sl], mask[sl] = e, ok
        C[sl] = np.where(ok, c, -np.inf)
        Mn[sl] = np.where(ok, forward.manipulability(arm, q), 0.0)
    return E, C, Mn, mask


class _Avoiding(Policy):
    """What the two avoiding policies share: track's obstacles and margin bound in, n = 3 only."""

    obstacles: Scene | None
    margin: float

    def bind(self, context: Context) -> Policy:
        changes = {}
        if context.obstacles is not None:
            changes["obstacles"] = context.obstacles
        if context.margin is not None:
            changes["margin"] = context.margin
        bound = dataclasses.replace(self, **changes) if changes else self  # type: ignore[type-var]  # a dataclass
        if bound.obstacles is None:
            raise ValueError(f"policy {self.name!r} needs obstacles=: a Scene, a list of shapes or a scene file")
        return bound

    def scene(self, context: Context) -> tuple:
        return self.obstacles, self.margin

    def work(self, size: budget.Size) -> dict:
        e = budget.work(size)
        e["obstacle_evals"] = int(size.t.size) * max(1, len(self.obstacles) if self.obstacles is not None else 1)
        return e

    def refuse(self, d: int, torque_limits: bool = False) -> str | None:
        if d != 1:
            return (f"policy {self.name!r} chooses eps on feasible intervals (n = 3); for {d + 2} links the "
                    f"policies are constant, mid-range, manipulability, limits, random-per-sample, Maximize(f)")
        return None


@serial.register
@dataclass(frozen=True)
class Clearance(_Avoiding, Policy):
    """Maximise the smallest link-obstacle clearance along the path, continuous (rate-bounded DP on the free sets).

    Parameters
    ----------
    obstacles : Scene
        Filled in by ``track(..., obstacles=scene)``.
    margin : float
        m, >= 0 (default 0.02): eps is kept where every link capsule is at
        least this far from every obstacle, at every sample where such an eps exists.
    maximize : {"clearance", "manipulability"}
        After the bottleneck pass (the best smallest clearance): maximise the
        sum of the clearance, or, with ``"manipulability"``, skip the bottleneck
        and maximise eq. (45) over the free sets (the clearance floor is ``margin``).
    eps_rate, grid_step, smooth
        As :class:`redkin.planning.policies.CoupledPolicy`: |d eps/dt| bound
        (rad/s, default 1), eps grid (rad, default 1 deg), smoothing width (s).

    Examples
    --------
    >>> from redkin import powercube, paths, Scene, Sphere
    >>> scene = Scene([Sphere((0.2, 0.3, 0.55), 0.05)])
    >>> tr = powercube().track(paths.eq43(), 0.05, "clearance", obstacles=scene, margin=0.02)
    >>> bool(tr.valid.all()), bool(tr.clearance.min() >= 0.02)
    (True, True)
    """

    obstacles: Scene | None = None
    margin: float = DEFAULT_MARGIN
    maximize: str = "clearance"
    eps_rate: float = DEFAULT_EPS_RATE
    grid_step: float = CLEARANCE_GRID_STEP
    smooth: float = DEFAULT_SMOOTH
    #: Unused (kept so that files written before it moved to ``Problem.times`` read back).
    times: tuple | None = field(default=None, repr=False, compare=False)
    name: ClassVar[str] = "clearance"

    def __post_init__(self):
        if self.maximize not in ("clearance", "manipulability"):
            raise ValueError(f"maximize must be 'clearance' or 'manipulability', got {self.maximize!r}")
        step = _number(self.grid_step, "grid_step", "rad")
        eps_grid(step)
        smooth = _number(self.smooth, "smooth", "s")
        if not (math.isfinite(smooth) and smooth >= 0):
            raise ValueError(f"smooth must be >= 0 (s), got {self.smooth!r}")
        _set(self, obstacles=_scene(self.obstacles), margin=check_margin(self.margin), eps_rate=_rate(self.eps_rate),
             grid_step=step, smooth=smooth)

    def cuts(self, problem: Problem) -> dict:
        """``{"obstacles": ...}``: the exact eps sets where every link is ``margin`` off the scene (the arm itself is
        track's ``self_collision`` cut), at the samples' times."""
        k = inverse.branch_index(problem.branch)
        sets, _ = free_sets(problem.arm, problem.points, self.obstacles, self.margin, np.asarray(problem.times, float),
                            branches=[k], self_collision=False)
        return {"obstacles": pack([list(s[k]) for s in sets])}

    def work(self, size: budget.Size) -> dict:
        e = budget.dp_work(size, self.eps_rate, self.grid_step, passes=3)
        e["obstacle_evals"] = _Avoiding.work(self, size)["obstacle_evals"]
        return e

    def choose(self, problem: Problem) -> Choice:
        arm, t, P, feasible, branch = problem.arm, problem.t, problem.points, problem.eps_sets, problem.branch
        if self.obstacles is None:
            raise ValueError("policy 'clearance' needs obstacles: track(..., obstacles=scene)")
        times = np.asarray(problem.times, dtype=float)
        if problem.emptied is None:
            free, empty = free_along(arm, P, self.obstacles, self.margin, times, branch, feasible,
                                     problem.self_collision)
        else:                                          # track combined every constraint, this policy's cut too
            none = np.zeros(t.size, dtype=bool)
            free, empty = feasible, problem.emptied.get("obstacles", none) | problem.emptied.get("self_collision", none)
        IV, n_iv = free
        N = t.size
        eps = np.full(N, np.nan)
        jumps = []
        step = self.grid_step
        g = eps_grid(step)
        rate = self.eps_rate
        dt_med = float(np.median(np.diff(t))) if N > 1 else 1.0
        kk = 1 if not math.isfinite(rate) else max(1, math.ceil(step / (rate * dt_med) - 1e-9))
        for a, b in runs(n_iv > 0):
            knots = np.arange(a, b, kk)
            if knots[-1] != b - 1:
                knots = np.append(knots, b - 1)
            E, C, Mn, mask = _grid(arm, P[knots], times[knots], IV[knots], g, step, branch, self.obstacles,
                                   self.margin, problem.self_collision)
            lost = ~mask.any(axis=1)                   # a sliver thinner than the IK tolerance: left invalid
            mask[lost], C[lost] = True, 0.0
            E[lost] = np.where(np.isnan(E[lost]), g, E[lost])
            if math.isfinite(rate):
                wins = np.floor(rate * np.diff(t[knots]) / step + 1e-9).astype(int)
            else:
                wins = np.full(knots.size - 1, g.size // 2)
            # where eps must jump (no rate-bounded path continues), it may land anywhere in the set: a jump by the
            # least amount can land where the set is cut off again a few samples later (eq. 43 with the arm
            # itself: 0.14 rad at 2.67 s, then 1.1 rad at 2.83 s and 8 steps riding a boundary at 5 rad/s)
            widened = dp.reach(mask, wins, restart=True)
            cfin = np.where(np.isfinite(C), C, 0.0)
            scale = max(float(np.max(np.abs(cfin[mask]))) if mask.any() else 1.0, 1e-12)
            if self.maximize == "clearance":
                fs = np.where(mask, C / scale, -np.inf)
                # the bottleneck over the samples where some eps is collision-free: those where none is
                # (the arm folds onto itself, say) would otherwise set it, and free everything else
                hard = empty[knots][:, None] & mask
                fb = np.where(hard, np.inf, fs)
                mstar = dp.bottleneck(fb, mask, wins)
                sel = mask & (fb >= mstar - 1e-12)
                mmax = max(float(Mn[sel].max()) if sel.any() else 1.0, 1e-300)
                val = np.where(sel, C / scale + 0.1 * Mn / mmax, -np.inf)
            else:
                sel = mask
                mmax = max(float(Mn[sel].max()) if sel.any() else 1.0, 1e-300)
                val = np.where(sel, Mn / mmax + 1e-3 * C / scale, -np.inf)
            cells = dp.viterbi(val, sel, wins, dp.MOVE_PENALTY)
            ek = np.unwrap(E[np.arange(knots.size), cells])
            cuts = [i for i in widened if abs(ek[i] - ek[i - 1]) > rate * (t[knots[i]] - t[knots[i - 1]]) + step]
            jumps += [int(knots[i]) for i in cuts]
            bounds = [a] + [int(knots[i]) for i in cuts] + [b]
            for u0, u1 in zip(bounds[:-1], bounds[1:]):
                sk = (knots >= u0) & (knots < u1)
                tk, ev = t[knots[sk]], ek[sk]
                seg = np.interp(t[u0:u1], tk, ev) if tk.size > 1 else np.full(u1 - u0, ev[0])
                seg = project(seg[:, None], IV[u0:u1])[0][:, 0]
                eps[u0:u1] = dp.smooth_inside(arm, P[u0:u1], seg, IV[u0:u1], int(round(self.smooth / dt_med / 3)),
                                              branch, step=step)
            eps[knots[lost]] = np.nan
        params = {"margin": self.margin, "unavoidable": [int(i) for i in np.flatnonzero(empty & (feasible.counts > 0))]}
        return Choice(eps, tuple(jumps), params)


@serial.register
@dataclass(frozen=True)
class Repulsive(_Avoiding, Policy):
    """The baseline: resolved-rate control with Khatib's virtual repulsive forces in the null space.

    ``q̇ = J⁺ (ṗ_d + K e) + (I − J⁺J) q̇₀``, ``q̇₀ = Σ η (1/ρ − 1/ρ₀) / ρ² ∇_q ρ``
    over the link-obstacle pairs with ρ < ρ₀ (ρ clipped at 1 mm), integrated
    by explicit Euler at the sample step; ``e = p_d − p(q)``, ``ṗ_d`` the
    path's forward difference.

    Parameters
    ----------
    obstacles : Scene
        Filled in by ``track(..., obstacles=scene)``.
    rho0 : float
        Influence distance ρ₀ (m), > 0.
    gain : float
        η, >= 0 (0: plain resolved rate, no avoidance).
    task_gain : float
        K (1/s), >= 0.
    start : float, optional
        eps (rad) of the first configuration (default: the eps of the largest
        clearance at the first sample, on a 0.5 deg grid).
    max_speed : float, optional
        rad/s; the null-space term is scaled down so that no joint exceeds it
        (default the arm's smallest speed limit, or 2 rad/s).
    margin : float
        m; only reported (the clearance floor the other policies use).

    Notes
    -----
    ``params``: ``drift_max``, ``drift_mean`` (m): distance of the integrated
    configuration's end point from the path; ``branch_changes``: samples where
    the integrated q left the branch (q3 changed sign).

    Examples
    --------
    >>> from redkin import powercube, paths, Scene, Sphere
    >>> tr = powercube().track(paths.eq43(), 0.05, "repulsive", obstacles=Scene([Sphere((0.2, 0.3, 0.55), 0.05)]))
    >>> tr.info.values["drift_max"] < 1e-2
    True
    """

    obstacles: Scene | None = None
    rho0: float = DEFAULT_RHO0
    gain: float = DEFAULT_GAIN
    task_gain: float = DEFAULT_TASK_GAIN
    start: float | None = None
    max_speed: float | None = None
    margin: float = DEFAULT_MARGIN
    #: Unused (kept so that files written before it moved to ``Problem.times`` read back).
    times: tuple | None = field(default=None, repr=False, compare=False)
    name: ClassVar[str] = "repulsive"

    def __post_init__(self):
        rho0 = _number(self.rho0, "rho0", "m")
        if not (math.isfinite(rho0) and rho0 > 0):
            raise ValueError(f"rho0 must be a distance > 0 (m), got {self.rho0!r}")
        for name in ("gain", "task_gain"):
            v = _number(getattr(self, name), name, "SI")
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {getattr(self, name)!r}")
            _set(self, **{name: v})
        if self.start is not None:
            s = _number(self.start, "start", "rad")
            if not math.isfinite(s):
                raise ValueError(f"start must be finite (rad), got {self.start!r}")
            _set(self, start=s)
        if self.max_speed is not None:
            _set(self, max_speed=_rate(self.max_speed, "max_speed"))
        _set(self, obstacles=_scene(self.obstacles), rho0=rho0, margin=check_margin(self.margin))

    def _qdot0(self, arm, q, tt, h=1e-7, self_collision=True):
        """Σ η (1/ρ − 1/ρ₀)/ρ² ∇_q ρ at q (4,), ∇ by central differences of the closed-form distances."""
        Q = np.repeat(q[None], 9, axis=0)
        for j in range(4):
            Q[1 + 2 * j, j] += h
            Q[2 + 2 * j, j] -= h
        rho = q_clearances(arm, Q, self.obstacles, np.full(9, tt))
        rho = rho.reshape(9, -1)
        if self_collision:                             # the arm's own pairs and the floor repel like obstacles
            rho = np.concatenate([rho, q_self_clearances(arm, Q, self.obstacles.floor)], axis=1)
        r0 = rho[0]
        act = np.isfinite(r0) & (r0 < self.rho0)
        if not act.any():
            return np.zeros(4), float(np.min(r0)) if r0.size else math.inf
        with np.errstate(invalid="ignore"):
            grad = np.stack([(rho[1 + 2 * j] - rho[2 + 2 * j]) / (2 * h) for j in range(4)], axis=-1)   # (pairs, 4)
        r = np.maximum(r0[act], 1e-3)
        mag = self.gain * (1.0 / r - 1.0 / self.rho0) / r ** 2
        return (mag[:, None] * grad[act]).sum(axis=0), float(np.min(r0))

    def follows_sets(self) -> bool:
        """False: the baseline integrates q itself (the feasible sets give only its start); with
        ``torque_limits=True`` its torques are checked and flagged, not cut."""
        return False

    def choose(self, problem: Problem) -> Choice:
        arm, t, P, feasible, branch = problem.arm, problem.t, problem.points, problem.eps_sets, problem.branch
        if self.obstacles is None:
            raise ValueError("policy 'repulsive' needs obstacles: track(..., obstacles=scene)")
        times = np.asarray(problem.times, dtype=float)
        N = t.size
        eps = np.full(N, np.nan)
        first = np.flatnonzero(feasible.counts > 0)
        if not first.size:
            return Choice(eps, params={"drift_max": math.nan, "drift_mean": math.nan, "branch_changes": []})
        i0 = int(first[0])
        if self.start is None:
            g = eps_grid(DEFAULT_GRID_STEP)
            E, C, _, mask = _grid(arm, P[i0:i0 + 1], times[i0:i0 + 1], feasible.intervals[i0:i0 + 1], g,
                                  DEFAULT_GRID_STEP, branch, self.obstacles, 0.0, problem.self_collision)
            e0 = float(E[0, int(np.argmax(np.where(mask[0], C[0], -np.inf)))])
        else:
            e0 = float(FeasibleSets(feasible.intervals[i0:i0 + 1], feasible.counts[i0:i0 + 1]).nearest(self.start)[0])
        q = inverse.ik(arm, P[i0], e0, base=branch[0], elbow=branch[1]).q.astype(float)
        lim = np.asarray(arm.speed_limits, dtype=float)
        vmax = self.max_speed if self.max_speed is not None else float(np.min(lim)) if np.all(np.isfinite(lim)) else 2.0
        drift = np.full(N, np.nan)
        Q = np.full((N, 4), np.nan)
        changes = []
        elbow0 = branch[1]
        for i in range(i0, N):
            x = forward.position(arm, q)
            drift[i] = float(np.linalg.norm(x - P[i]))
            eps[i] = float(q[1] + q[2] + q[3])
            Q[i] = q
            if (q[2] > 0) != (elbow0 > 0) and abs(q[2]) > 1e-9:
                changes.append(i)
            if i == N - 1:
                break
            h = t[i + 1] - t[i]
            J = forward.jacobian(arm, q)
            Jp = np.linalg.pinv(J)
            v = (P[i + 1] - P[i]) / h + self.task_gain * (P[i] - x)
            qd0, _ = self._qdot0(arm, q, times[i], self_collision=problem.self_collision)
            null = (np.eye(4) - Jp @ J) @ qd0
            task = Jp @ v
            peak = float(np.max(np.abs(null)))
            if peak > vmax:
                null *= vmax / peak
            q = q + h * (task + null)
        d = drift[np.isfinite(drift)]
        params = {"drift_max": float(d.max()) if d.size else math.nan,
                  "drift_mean": float(d.mean()) if d.size else math.nan, "branch_changes": changes[:50],
                  "start_eps": e0, "margin": self.margin}
        return Choice(eps, params=params, hold=np.where(np.isfinite(eps), eps, e0), q=Q)


def free_path_exists(free: FeasibleSets) -> bool:
    """Whether a continuous eps can stay in the sets ``free`` at every sample (decided from the exact intervals).

    Forward reachability over the intervals: at the first sample every interval
    is reachable; at the next, an interval is reachable if it overlaps (as a
    cyclic set) a reachable one of the sample before. False if any sample is empty.

    Examples
    --------
    >>> free_path_exists(pack([[(0.0, 1.0)], [(0.9, 2.0)], [(1.5, 3.0)]]))
    True
    >>> free_path_exists(pack([[(0.0, 1.0)], [(1.5, 2.0)]]))
    False
    """
    if free.counts.size == 0 or np.any(free.counts == 0):
        return False
    reach = free.row(0)
    for i in range(1, free.counts.size):
        nxt = []
        for lo, hi in free.row(i):
            for a, b in reach:
                # cyclic overlap of [lo, hi] and [a, b]
                k = math.floor((a - hi) / (2 * math.pi))
                if any(max(lo + (k + j) * 2 * math.pi, a) <= min(hi + (k + j) * 2 * math.pi, b) for j in range(3)):
                    nxt.append((lo, hi))
                    break
        if not nxt:
            return False
        reach = nxt
    return True



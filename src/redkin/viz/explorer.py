"""The redundancy explorer's state logic, without a browser: what ``redkin view`` shows, from (target, eps, branch).

The viewer (:mod:`redkin.viz.viewer`) keeps one immutable :class:`ViewState`
(the target ``p``, the redundant angle ``eps``, the IK ``branch``, and the
sample of a loaded trajectory) and derives everything it draws from it with
:func:`solve` (or :func:`sample_pose` during playback): a :class:`Pose` with the
joint angles, the chain's points, the feasible eps intervals of the branch
(:func:`redkin.redundancy.redundant_range`), the joint bars, manipulability and
the joint-limit margin. No viser here: every function is tested without a
browser (tests/viz/test_explorer.py).

Units: SI inside (m, rad); the eps slider is in degrees on [-180, 180]
(:func:`eps_from_slider`, :func:`slider_from_eps`).

With a scene (:class:`redkin.Scene`), :func:`solve` also gives the
collision-free eps intervals of the branch (:func:`redkin.obstacles.freeset.free_range`,
``Pose.free_intervals``) and the clearance of the pose
(:func:`redkin.obstacles.clearance`, ``Pose.clearance`` and per body
``Pose.link_clearance``); moving obstacles are where they are at the state's
time ``t`` (s). :func:`translated` and :func:`anchor` are what the viewer's
obstacle gizmos use to move a static obstacle.
"""
from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from .._numeric import TAU, wrap
from ..kinematics import forward, inverse
from ..obstacles import Box, Capsule, Plane, Sphere, clearances
from ..obstacles.freeset import free_range
from ..planning import optimum
from ..planning.objectives import FULL_TURN, margins
from ..redundancy import branch_of, redundant_range

__all__ = ["limit_margin", "ViewState", "Pose", "JointBar", "initial_state", "eps_from_slider", "slider_from_eps", "solve",
           "feasible_intervals", "track_segments", "joint_bars", "best_state", "sample_state", "sample_pose",
           "sample_at", "state_dict", "free_q", "NO_LIMITS", "DEFAULT_TARGET", "DEFAULT_BRANCH", "OBJECTIVE_LABELS",
           "free_intervals", "translated", "anchor", "CLEARANCE_LABEL"]

#: The first target shown: D1 of the paper's Fig. 11 (m).
DEFAULT_TARGET = (0.45, 0.0, 0.35)
#: The first branch shown: the paper's posture of Figs. 5 and 11-13 (base in front, elbow down).
DEFAULT_BRANCH = (+1, -1)
#: The "best eps for ..." buttons: objective name of :func:`redkin.best_eps` -> button text.
OBJECTIVE_LABELS = {"manipulability": "manipulability", "limits": "limit margin"}
#: The extra button with a scene: maximise the clearance (m) over the branch's feasible eps.
CLEARANCE_LABEL = {"clearance": "clearance"}


@dataclasses.dataclass(frozen=True)
class ViewState:
    """What the user chose: target, eps, branch (immutable, equal by value).

    Attributes
    ----------
    p : tuple of 3 float
        Target end point D (m), base frame.
    eps : float
        Redundant angle eps = q2 + q3 + q4 (rad), in (-pi, pi].
    branch : (base, elbow)
        IK branch, each +1 or -1.
    sample : int or None
        The sample of the loaded trajectory shown (playback), None while exploring.
    t : float
        s; the time at which moving obstacles of a scene are placed (the sample's
        time during playback; 0 otherwise unless set).
    """

    p: tuple
    eps: float
    branch: tuple = DEFAULT_BRANCH
    sample: int | None = None
    t: float = 0.0

    def __post_init__(self):
        p = tuple(float(v) for v in np.asarray(self.p, dtype=float).reshape(-1))
        if len(p) != 3 or not all(math.isfinite(v) for v in p):
            raise ValueError(f"p must be 3 finite numbers (m), got {self.p!r}")
        e = float(self.eps)
        if not math.isfinite(e):
            raise ValueError(f"eps must be finite (rad), got {self.eps!r}")
        object.__setattr__(self, "p", p)
        object.__setattr__(self, "eps", float(wrap(e)))
        object.__setattr__(self, "branch", inverse.parse_branch(self.branch))
        t = float(self.t)
        if not math.isfinite(t):
            raise ValueError(f"t must be finite (s), got {self.t!r}")
        object.__setattr__(self, "t", t)


class JointBar(NamedTuple):
    """One joint's bar: its value against its limits (rad); ``fraction`` of the bar, 0 at ``lo``, 1 at ``hi``."""

    name: str
    q: float
    lo: float
    hi: float
    fraction: float
    inside: bool
    limited: bool


@dataclasses.dataclass(frozen=True, eq=False)
class Pose:
    """Everything the page shows for one :class:`ViewState`.

    Attributes
    ----------
    state : ViewState
    q : ndarray, (4,)
        rad; NaN where the IK is invalid.
    ok : bool
    reason : str
        Why the IK is invalid ("" when ok): :func:`redkin.describe` of its status.
    points : ndarray, (5, 3)
        O, A, B, C, D (m); NaN where invalid.
    intervals : tuple of (lo, hi)
        Feasible eps of the branch at the target (rad, :meth:`RedundantRange.intervals`).
    bars : tuple of JointBar
        Of ``q_free``: red (outside) on the joints whose limits make the pose invalid.
    manipulability : float
        m^3, eq. (45); NaN where invalid.
    margin : float
        Smallest distance of a limited joint to its nearest limit (rad); NaN where
        invalid or no joint is limited; negative outside.
    margin_joint : int or None
        The joint (0-3) of ``margin``.
    q_free : ndarray, (4,)
        rad; the joint angles the IK needs with the joint limits ignored (:func:`free_q`):
        ``q`` when valid, finite when only joint limits fail (what the bars show in red
        and the 3-D view draws in red), NaN when out of reach.
    points_free : ndarray, (5, 3)
        O, A, B, C, D of ``q_free`` (m); NaN where out of reach.
    free_intervals : tuple of (lo, hi) or None
        With a scene: the collision-free eps of the branch at the target, clearance
        at least the margin (rad, a subset of ``intervals``); None without a scene.
    clearance : float
        With a scene: the smallest signed distance (m) between the link capsules
        (``arm.link_radii``) and the obstacles at ``q_free``, < 0 in collision; NaN
        without a scene or out of reach.
    link_clearance : ndarray, (4,)
        m; the same per body (column O-A, links A-B, B-C, C-D); NaN as ``clearance``.
    """

    state: ViewState
    q: np.ndarray
    ok: bool
    reason: str
    points: np.ndarray
    intervals: tuple
    bars: tuple
    manipulability: float
    margin: float
    margin_joint: int | None
    q_free: np.ndarray
    points_free: np.ndarray
    free_intervals: tuple | None = None
    clearance: float = math.nan
    link_clearance: np.ndarray = dataclasses.field(default_factory=lambda: np.full(4, np.nan))


#: Limits that limit nothing (a full turn, :data:`redkin.planning.objectives.FULL_TURN`).
NO_LIMITS = ((-math.pi, math.pi),) * 4


def free_q(arm, state) -> np.ndarray:
    """The IK of ``state`` with the joint limits ignored (rad, (4,)); NaN where the target is out of reach.

    Where the pose is invalid only because of joint limits, this is the pose the
    limits forbid: the viewer shows it in red, with the joints out of range.

    Examples
    --------
    >>> from redkin import powercube
    >>> q = free_q(powercube("lwa"), ViewState((0.45, 0.0, 0.35), 1.0, (1, -1)))
    >>> q.round(4).tolist(), bool(abs(q[3]) > 1.97)
    ([0.0, 0.5904, -1.847, 2.2566], True)
    """
    base, elbow = state.branch
    sol = inverse.ik(arm.with_limits(limits=NO_LIMITS, name=arm.name), state.p, state.eps, base=base, elbow=elbow)
    return np.array(sol.q, dtype=float)


def eps_from_slider(value_deg) -> float:
    """The eps (rad, in (-pi, pi]) of the slider's value in degrees.

    Examples
    --------
    >>> round(eps_from_slider(-60.0), 6), eps_from_slider(-180.0) == math.pi
    (-1.047198, True)
    """
    return float(wrap(math.radians(float(value_deg))))


def slider_from_eps(eps) -> float:
    """The slider value (degrees, in [-180, 180]) of an eps (rad, any finite).

    Examples
    --------
    >>> slider_from_eps(-1.0471975511965976), slider_from_eps(7.0)
    (-60.0, 41.0705)
    """
    return round(math.degrees(float(wrap(float(eps)))), 4)


def initial_state(arm, q=None, p=None, branch=None, scene=None, margin=0.0) -> ViewState:
    """The first state: from a configuration ``q`` (rad, (4,)), else the target ``p`` (m) at mid-range eps.

    Without ``q``: the target ``p`` (default :data:`DEFAULT_TARGET`) on ``branch``
    (default :data:`DEFAULT_BRANCH`, else the first branch that reaches it), eps
    the middle of its longest feasible interval (0 if none); with ``scene``, of
    its longest collision-free interval (clearance >= ``margin``, m) where there is one.

    Examples
    --------
    >>> from redkin import powercube
    >>> s = initial_state(powercube("lwa"))
    >>> s.branch, round(s.eps, 4)
    ((1, -1), -1.2479)
    """
    if q is not None:
        q = np.asarray(q, dtype=float)
        return ViewState(tuple(forward.position(arm, q)), float(forward.redundant_angle(arm, q)),
                         branch_of(arm, q))
    p = DEFAULT_TARGET if p is None else p
    order = [inverse.parse_branch(branch or DEFAULT_BRANCH)] + list(inverse.BRANCHES)
    if scene is not None and len(scene):
        free = free_range(arm, p, scene, margin)
        for br in order:
            iv = free.intervals(br)
            if iv:
                lo, hi = max(iv, key=lambda ab: ab[1] - ab[0])
                return ViewState(p, 0.5 * (lo + hi), br)
    rr = redundant_range(arm, p)
    for br in order:
        iv = rr.intervals(br)
        if iv:
            lo, hi = max(iv, key=lambda ab: ab[1] - ab[0])
            return ViewState(p, 0.5 * (lo + hi), br)
    return ViewState(p, 0.0, order[0])


def feasible_intervals(arm, p, branch) -> tuple:
    """The feasible eps intervals (rad) of one branch at ``p``: :func:`redkin.redundancy.redundant_range`.

    The one place the viewer asks for the feasible set (the scene's collision-free
    set, :func:`free_intervals`, is a second layer next to it).
    """
    return tuple(redundant_range(arm, p).intervals(branch))


def free_intervals(arm, p, branch, scene, margin=0.0, t=0.0) -> tuple:
    """The collision-free eps intervals (rad) of one branch at ``p``: feasible and clearance >= ``margin`` (m).

    :func:`redkin.obstacles.freeset.free_range` with the obstacles at time ``t`` (s).

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.obstacles import Scene, Sphere
    >>> iv = free_intervals(powercube("lwa"), (0.45, 0, 0.35), (1, -1), Scene([Sphere((0.3, 0, 0.62), 0.06)]))
    >>> [tuple(round(v, 4) for v in ab) for ab in iv]
    [(-0.8662, -0.6193)]
    """
    return tuple(tuple(float(v) for v in ab) for ab in free_range(arm, p, scene, margin, t=t).intervals(branch))


def anchor(shape) -> np.ndarray:
    """Where an obstacle's gizmo sits (m, (3,)): a sphere's or box's center, a capsule's midpoint, a plane's foot.

    Without the motion: a moving obstacle's anchor at time t is ``anchor + shape.shift(t)``.

    Examples
    --------
    >>> anchor(Capsule((0, 0, 0), (0, 0, 0.5), 0.03)).tolist(), anchor(Plane((0, 0, 1), 0.2)).tolist()
    ([0.0, 0.0, 0.25], [0.0, 0.0, 0.2])
    """
    if isinstance(shape, Capsule):
        return 0.5 * (np.array(shape.p0) + np.array(shape.p1))
    if isinstance(shape, Plane):
        return np.array(shape.normal) * shape.offset
    return np.array(shape.center, dtype=float)


def translated(shape, d):
    """The obstacle moved by ``d`` (m, (3,)): the same shape, size, rotation and motion, shifted (a new value).

    A plane moves along its normal only (its offset grows by ``normal . d``).

    Examples
    --------
    >>> translated(Sphere((0.3, 0, 0.5), 0.05), (0, 0.1, 0)).center
    (0.3, 0.1, 0.5)
    """
    d = np.asarray(d, dtype=float).reshape(3)
    if isinstance(shape, Capsule):
        return dataclasses.replace(shape, p0=tuple(np.array(shape.p0) + d), p1=tuple(np.array(shape.p1) + d))
    if isinstance(shape, Plane):
        return dataclasses.replace(shape, offset=shape.offset + float(np.dot(shape.normal, d)))
    if isinstance(shape, (Sphere, Box)):
        return dataclasses.replace(shape, center=tuple(np.array(shape.center) + d))
    raise TypeError(f"shape must be a Sphere, Capsule, Box or Plane, got {shape!r}")


def track_segments(intervals) -> tuple:
    """The intervals on the slider's track [-pi, pi]: an interval that passes pi is split in two (rad).

    Examples
    --------
    >>> [tuple(round(v, 3) for v in s) for s in track_segments([(3.0, 3.5), (-1.0, 0.5)])]
    [(-3.142, -2.783), (-1.0, 0.5), (3.0, 3.142)]
    """
    out = []
    for lo, hi in intervals:
        lo, hi = float(lo), float(hi)
        if hi - lo >= TAU - 1e-15:
            return ((-math.pi, math.pi),)
        if hi <= math.pi:
            out.append((lo, hi))
        else:
            out.append((lo, math.pi))
            out.append((-math.pi, hi - TAU))
    return tuple(sorted(out))


def joint_bars(arm, q) -> tuple:
    """One :class:`JointBar` per joint: q (rad, wrapped to (-pi, pi] on an unlimited joint) against its limits.

    Examples
    --------
    >>> from redkin import powercube
    >>> [(b.name, round(b.fraction, 3), b.inside) for b in joint_bars(powercube("lwa"), [0, 0.985, -2.0, 0])]
    [('q1', 0.5, True), ('q2', 0.75, True), ('q3', -0.008, False), ('q4', 0.5, True)]
    """
    q = np.asarray(q, dtype=float)
    out = []
    for j in range(len(arm.limits)):
        lo, hi = (float(v) for v in arm.limits[j])
        limited = hi - lo < FULL_TURN
        v = float(q[j]) if limited or not math.isfinite(q[j]) else float(wrap(q[j]))
        frac = (v - lo) / (hi - lo) if math.isfinite(v) else math.nan
        out.append(JointBar(f"q{j + 1}", v, lo, hi, frac, bool(lo <= v <= hi), limited))
    return tuple(out)


def _pose(arm, state, q, ok, reason, intervals, scene=None, margin=0.0) -> Pose:
    q = np.array(q, dtype=float)
    qf = q.copy() if ok else free_q(arm, state)
    pf = forward.joint_positions(arm, qf) if np.isfinite(qf).all() else np.full((5, 3), np.nan)
    free, clear, lc = None, math.nan, np.full(4, np.nan)
    if scene is not None:
        free = free_intervals(arm, state.p, state.branch, scene, margin, state.t)
        if np.isfinite(qf).all() and len(scene):
            lc = clearances(arm, qf, scene, t=state.t).min(axis=-1)
            clear = float(lc.min())
    if ok:
        pts = forward.joint_positions(arm, q)
        man = float(forward.manipulability(arm, q))
        margin, mj = limit_margin(arm, q)
    else:
        q = np.full(4, np.nan)
        pts, man, margin, mj = np.full((5, 3), np.nan), math.nan, math.nan, None
    for a in (q, pts, qf, pf, lc):
        a.setflags(write=False)
    return Pose(state, q, bool(ok), reason, pts, tuple(intervals), joint_bars(arm, qf), man, margin, mj, qf, pf,
                free, clear, lc)


def limit_margin(arm, q):
    """``(margin, joint)``: the smallest distance (rad) of a limited joint of ``q`` to its limits, and that
    joint's index; ``(nan, None)`` when no joint is limited."""
    m = margins(arm, q) * (arm.limits[:, 1] - arm.limits[:, 0])
    if np.isnan(m).all():
        return math.nan, None
    mj = int(np.nanargmin(m))
    return float(m[mj]), mj


def solve(arm, state: ViewState, scene=None, margin=0.0) -> Pose:
    """The pose of a state: the closed-form IK on its branch at its eps (:func:`redkin.kinematics.ik`).

    With ``scene`` (a :class:`redkin.Scene`): also the collision-free intervals
    (clearance >= ``margin``, m) and the clearance of the pose, obstacles at ``state.t``.

    Examples
    --------
    >>> from redkin import powercube
    >>> arm = powercube("lwa")
    >>> pose = solve(arm, ViewState((0.45, 0.0, 0.35), -1.0, (+1, -1)))
    >>> pose.ok, pose.q.round(4).tolist(), [tuple(round(v, 4) for v in iv) for iv in pose.intervals]
    (True, [0.0, 1.3965, -1.6566, -0.7399], [(-1.8766, -0.6193)])
    """
    base, elbow = state.branch
    sol = inverse.ik(arm, state.p, state.eps, base=base, elbow=elbow)
    ok = bool(sol.ok)
    reason = "" if ok else inverse.describe(int(sol.status))
    return _pose(arm, state, sol.q, ok, reason, feasible_intervals(arm, state.p, state.branch), scene, margin)


def best_state(arm, state: ViewState, objective, scene=None, margin=0.0) -> ViewState | None:
    """The state at the best eps of ``objective`` on the state's branch (:func:`redkin.best_eps`); None if none.

    ``objective``: "manipulability", "limits" or, with a scene, "clearance" (the
    largest clearance, m, over the feasible eps of the branch, obstacles at ``state.t``).
    With ``scene`` the other objectives are maximised over the collision-free eps
    only (clearance >= ``margin``, m): None if there is none.

    Examples
    --------
    >>> from redkin import powercube
    >>> s = best_state(powercube("lwa"), ViewState((0.45, 0.0, 0.35), -1.0, (+1, -1)), "limits")
    >>> round(s.eps, 4), s.branch
    (-1.3844, (1, -1))
    """
    k = inverse.branch_index(state.branch)
    if objective == "clearance":
        if scene is None or not len(scene):
            raise ValueError("objective 'clearance' needs a scene with obstacles")
        t = state.t
        objective = lambda arm_, q: clearances(arm_, q, scene, t=t).min(axis=(-2, -1))  # noqa: E731
        ranges = [None]
    elif scene is None:
        ranges = [None]
    else:
        ranges = [None if b - a >= TAU - 1e-12 else (a, b)
                  for a, b in free_intervals(arm, state.p, state.branch, scene, margin, state.t)]
    best = None
    for rng_ in ranges:
        r = optimum.best_eps(arm, state.p, objective, branch=state.branch, eps_range=rng_)
        if math.isfinite(r.value[k]) and (best is None or r.value[k] > best[1]):
            best = (float(r.eps[k]), float(r.value[k]))
    if best is None:
        return None
    return dataclasses.replace(state, eps=best[0], sample=None)


# -- trajectory playback ---------------------------------------------------------------------
def sample_state(traj, i) -> ViewState:
    """The state of sample ``i`` of a :class:`redkin.Trajectory`: its target, eps and branch.

    At an invalid sample (eps NaN) eps is that of the nearest valid sample before it, else 0.
    """
    i = int(i)
    if not 0 <= i < traj.t.size:
        raise ValueError(f"sample must be in [0, {traj.t.size - 1}], got {i}")
    eps = traj.eps[:i + 1][np.isfinite(traj.eps[:i + 1])]
    return ViewState(tuple(traj.p[i]), float(eps[-1]) if eps.size else 0.0, traj.branch, i, float(traj.t[i]))


def sample_pose(arm, traj, i, scene=None, margin=0.0) -> Pose:
    """The pose of sample ``i`` of a trajectory: its own joint angles (not re-solved), its target's intervals.

    With ``scene``: obstacles at the sample's time (as :func:`solve`).
    """
    state = sample_state(traj, i)
    ok = bool(traj.valid[state.sample])
    reason = "" if ok else inverse.describe(int(traj.status[state.sample]))
    return _pose(arm, state, traj.q[state.sample], ok, reason, feasible_intervals(arm, state.p, state.branch),
                 scene, margin)


def sample_at(traj, t) -> int:
    """The sample shown at time ``t`` (s) of a playback that loops: the last sample at or before it.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> tr = powercube().track(paths.eq43(), 0.1, "constant", eps=-0.5)
    >>> sample_at(tr, 0.0), sample_at(tr, 0.25), sample_at(tr, tr.t[-1]), sample_at(tr, tr.t[-1] + 0.1)
    (0, 2, 30, 0)
    """
    t0, t1 = float(traj.t[0]), float(traj.t[-1])
    span = t1 - t0
    t = float(t)
    if span > 0 and t > t1 + 1e-12:
        t = t0 + math.fmod(t - t0, span + float(traj.dt))
    return int(np.clip(np.searchsorted(traj.t, t + 1e-12, side="right") - 1, 0, traj.t.size - 1))


def state_dict(pose: Pose) -> dict:
    """JSON-ready state of the page (SI: m, rad, m^3; None where undefined), full precision.

    Keys: ``p``, ``eps``, ``branch``, ``sample``, ``t``, ``ok``, ``reason``, ``q``, ``end``
    (D from q by forward kinematics), ``intervals``, ``manipulability``, ``margin``,
    ``free_intervals`` (None without a scene), ``clearance`` (m, of the pose drawn:
    ``q_free``; None without a scene or out of reach).
    """
    f = lambda v: float(v) if math.isfinite(v) else None  # noqa: E731
    s = pose.state
    return {"p": list(s.p), "eps": s.eps, "branch": list(s.branch), "sample": s.sample, "ok": pose.ok,
            "reason": pose.reason, "q": [f(v) for v in pose.q], "end": [f(v) for v in pose.points[-1]],
            "intervals": [list(iv) for iv in pose.intervals], "manipulability": f(pose.manipulability),
            "margin": f(pose.margin), "t": s.t,
            "free_intervals": None if pose.free_intervals is None else [list(iv) for iv in pose.free_intervals],
            "clearance": f(pose.clearance)}

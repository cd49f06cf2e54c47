"""The redundancy explorer's state logic, without a browser: what ``redkin view`` shows, from (target, phi, branch).

One state and one pose type for every arm of n planar links (n = 2..11). The
viewer (:mod:`redkin.viz.viewer`) keeps one immutable :class:`ViewState` (the
target ``p``, the n - 2 redundant parameters ``phi``, the IK ``branch``, and the
sample of a loaded trajectory) and derives everything it draws from it with
:func:`solve` (or :func:`sample_pose` during playback): a :class:`Pose` with the
1 + n joint angles, the chain's points, one feasible track per slider, the joint
bars, manipulability and the joint-limit margin. ``phi`` are the absolute angles
of links 3..n (:func:`redkin.kinematics.ik`, ``phi=``); for the paper's arm
(n = 3) ``phi = (eps,)``, eps = q2 + q3 + q4 (``ViewState.eps``). What the
tracks are and how "best" searches is :mod:`redkin.viz.tracks` (exact intervals
for n = 3, sampled tracks otherwise; the one place the arms are told apart). No
viser here: every function is tested without a browser (tests/viz/test_explorer.py).

Units: SI inside (m, rad); the sliders are in degrees on [-180, 180]
(:func:`eps_from_slider`, :func:`slider_from_eps`).

With a scene (:class:`redkin.Scene`, n = 3), :func:`solve` also gives the
collision-free eps intervals of the branch (:func:`redkin.obstacles.freeset.free_range`,
``Pose.free_intervals``) and the clearance of the pose
(:func:`redkin.obstacles.clearance`, ``Pose.clearance`` and per body
``Pose.link_clearance``); moving obstacles are where they are at the state's
time ``t`` (s). The viewer's obstacle gizmos move a static obstacle with the
shape's own ``anchor()`` and ``translated(d)``.
"""
from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from .._numeric import wrap
from ..kinematics import forward, inverse
from ..kinematics.nlink import branch_of_n
from ..obstacles import clearances
from ..planning.objectives import FULL_TURN, margins
from .tracks import feasible_intervals, free_intervals, scene_error, space, track_segments

__all__ = ["limit_margin", "ViewState", "Pose", "JointBar", "initial_state", "eps_from_slider", "slider_from_eps", "solve",
           "feasible_intervals", "track_segments", "joint_bars", "best_state", "sample_state", "sample_pose",
           "sample_at", "state_dict", "free_q", "DEFAULT_TARGET", "DEFAULT_BRANCH", "OBJECTIVE_LABELS",
           "free_intervals", "CLEARANCE_LABEL", "check_scene"]

#: The first target shown: D1 of the paper's Fig. 11 (m).
DEFAULT_TARGET = (0.45, 0.0, 0.35)
#: The first branch shown: the paper's posture of Figs. 5 and 11-13 (base in front, elbow down).
DEFAULT_BRANCH = (+1, -1)
#: The "best ... for" buttons: objective name of :func:`best_state` -> button text.
OBJECTIVE_LABELS = {"manipulability": "manipulability", "limits": "limit margin"}
#: The extra button with a scene: maximise the clearance (m) over the branch's feasible eps.
CLEARANCE_LABEL = {"clearance": "clearance"}


@dataclasses.dataclass(frozen=True)
class ViewState:
    """What the user chose: target, redundant parameters, branch (immutable, equal by value).

    Attributes
    ----------
    p : tuple of 3 float
        Target end point D (m), base frame.
    phi : tuple of float
        The n - 2 redundant parameters (rad, each wrapped to (-pi, pi]): the
        absolute angles of links 3..n; for n = 3 ``(eps,)`` (a scalar is taken
        as that), () for n = 2.
    branch : (base, elbow)
        IK branch, each +1 or -1.
    sample : int or None
        The sample of the loaded trajectory shown (playback), None while exploring.
    t : float
        s; the time at which moving obstacles of a scene are placed (the sample's
        time during playback; 0 otherwise unless set).

    Examples
    --------
    >>> s = ViewState((0.45, 0.0, 0.35), -1.0)
    >>> s.phi, s.eps, s.branch
    ((-1.0,), -1.0, (1, -1))
    """

    p: tuple
    phi: tuple
    branch: tuple = DEFAULT_BRANCH
    sample: int | None = None
    t: float = 0.0

    def __post_init__(self):
        p = tuple(float(v) for v in np.asarray(self.p, dtype=float).reshape(-1))
        if len(p) != 3 or not all(math.isfinite(v) for v in p):
            raise ValueError(f"p must be 3 finite numbers (m), got {self.p!r}")
        phi = np.asarray(self.phi, dtype=float).reshape(-1)
        if not np.isfinite(phi).all():
            raise ValueError(f"phi (eps for 3 links) must be finite (rad), got {self.phi!r}")
        object.__setattr__(self, "p", p)
        object.__setattr__(self, "phi", tuple(float(wrap(v)) for v in phi))
        object.__setattr__(self, "branch", inverse.parse_branch(self.branch))
        t = float(self.t)
        if not math.isfinite(t):
            raise ValueError(f"t must be finite (s), got {self.t!r}")
        object.__setattr__(self, "t", t)

    @property
    def eps(self) -> float:
        """The tool's angle phi_n (rad): for n = 3 the paper's eps = q2 + q3 + q4; NaN for n = 2 (no phi)."""
        return self.phi[-1] if self.phi else math.nan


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
    """Everything the page shows for one :class:`ViewState` of an arm of n links.

    Attributes
    ----------
    state : ViewState
    q : ndarray, (1 + n,)
        rad; NaN where the IK is invalid.
    ok : bool
    reason : str
        Why the IK is invalid ("" when ok): :func:`redkin.describe` of its status.
    points : ndarray, (n + 2, 3)
        O, A, ..., D (m); NaN where invalid.
    tracks : tuple
        Per slider (per phi_k), the feasible values as (lo, hi) rad intervals
        (:mod:`redkin.viz.tracks`: exact for n = 3, sampled with the others held otherwise).
    bars : tuple of JointBar
        Of ``q_free``: red (outside) on the joints whose limits make the pose invalid.
    manipulability : float
        m^3, eq. (45); NaN where invalid.
    margin : float
        Smallest distance of a limited joint to its nearest limit (rad); NaN where
        invalid or no joint is limited; negative outside.
    margin_joint : int or None
        The joint (0..n) of ``margin``.
    q_free : ndarray, (1 + n,)
        rad; the joint angles the IK needs with the joint limits ignored (:func:`free_q`):
        ``q`` when valid, finite when only joint limits fail (what the bars show in red
        and the 3-D view draws in red), NaN when out of reach.
    points_free : ndarray, (n + 2, 3)
        The points of ``q_free`` (m); NaN where out of reach.
    free_tracks : tuple or None
        With a scene: per slider the collision-free values, clearance at least the
        margin (rad, a subset of ``tracks``); None without a scene.
    clearance : float
        With a scene: the smallest signed distance (m) between the link capsules
        (``arm.link_radii``) and the obstacles at ``q_free``, < 0 in collision; NaN
        without a scene or out of reach.
    link_clearance : ndarray, (1 + n,)
        m; the same per body (column O-A, then the links); NaN as ``clearance``.
    """

    state: ViewState
    q: np.ndarray
    ok: bool
    reason: str
    points: np.ndarray
    tracks: tuple
    bars: tuple
    manipulability: float
    margin: float
    margin_joint: int | None
    q_free: np.ndarray
    points_free: np.ndarray
    free_tracks: tuple | None = None
    clearance: float = math.nan
    link_clearance: np.ndarray | None = None

    @property
    def intervals(self) -> tuple:
        """The track of the tool's angle phi_n (rad intervals): for n = 3 the feasible eps of the branch."""
        return self.tracks[-1] if self.tracks else ()

    @property
    def free_intervals(self) -> tuple | None:
        """With a scene: the collision-free eps of the branch (rad intervals); None without one."""
        return None if self.free_tracks is None else self.free_tracks[-1]


def _ik(arm, state):
    base, elbow = state.branch
    return inverse.ik(arm, state.p, base=base, elbow=elbow, phi=state.phi)


def _check(arm, state):
    d = arm.n_links - 2
    if len(state.phi) != d:
        what = "eps or phi of 1 angle" if d == 1 else f"phi of {d} angles (links 3..{arm.n_links})"
        raise ValueError(f"an arm of {arm.n_links} planar links takes {what}, got phi = {state.phi!r}")


def check_scene(arm, scene):
    """Raise ValueError where ``arm`` cannot take ``scene`` (obstacles need 3 planar links); None is fine."""
    if scene is not None and not space(arm).scenes:
        raise scene_error(arm)


def free_q(arm, state) -> np.ndarray:
    """The IK of ``state`` with the joint limits ignored (rad, (1 + n,)); NaN where the target is out of reach.

    Where the pose is invalid only because of joint limits, this is the pose the
    limits forbid: the viewer shows it in red, with the joints out of range.

    Examples
    --------
    >>> from redkin import powercube
    >>> q = free_q(powercube("lwa"), ViewState((0.45, 0.0, 0.35), 1.0, (1, -1)))
    >>> q.round(4).tolist(), bool(abs(q[3]) > 1.97)
    ([0.0, 0.5904, -1.847, 2.2566], True)
    """
    free = arm.with_limits(limits=((-math.pi, math.pi),) * (arm.n_links + 1), name=arm.name)
    return np.array(_ik(free, state).q, dtype=float)


def eps_from_slider(value_deg) -> float:
    """The angle (rad, in (-pi, pi]) of a slider's value in degrees (eps, or one phi_k).

    Examples
    --------
    >>> round(eps_from_slider(-60.0), 6), eps_from_slider(-180.0) == math.pi
    (-1.047198, True)
    """
    return float(wrap(math.radians(float(value_deg))))


def slider_from_eps(eps) -> float:
    """The slider value (degrees, in [-180, 180]) of an angle (rad, any finite).

    Examples
    --------
    >>> slider_from_eps(-1.0471975511965976), slider_from_eps(7.0)
    (-60.0, 41.0705)
    """
    return round(math.degrees(float(wrap(float(eps)))), 4)


def initial_state(arm, q=None, p=None, branch=None, scene=None, margin=0.0) -> ViewState:
    """The first state: from a configuration ``q`` (rad, (1 + n,)), else the target ``p`` (m).

    Without ``q``: the target ``p`` (default :data:`DEFAULT_TARGET`) on ``branch``
    (default :data:`DEFAULT_BRANCH`, else the first branch that reaches it) at
    the first phi of :mod:`redkin.viz.tracks` (n = 3: the middle of the longest
    feasible eps interval, with ``scene`` of the longest collision-free one,
    clearance >= ``margin``, m; otherwise the best manipulability); phi = 0 if
    no branch reaches ``p``. An arm that does not reach the default target (a
    small arm: the SO-100's reach is 0.34 m) starts at the middle of its joint
    limits instead (0 on an unlimited joint), so that the page opens on a valid pose.

    Examples
    --------
    >>> from redkin import powercube
    >>> s = initial_state(powercube("lwa"))
    >>> s.branch, round(s.eps, 4)
    ((1, -1), -1.2479)
    """
    n = arm.n_links
    if q is not None:
        q = np.asarray(q, dtype=float)
        if q.shape != (n + 1,):
            raise ValueError(f"q must be {n + 1} joint angles (rad) for an arm of {n} links, got shape {q.shape}")
        return ViewState(tuple(forward.position(arm, q)), tuple(np.cumsum(q[1:])[2:]), branch_of_n(arm, q))
    check_scene(arm, scene)
    default, p = p is None, DEFAULT_TARGET if p is None else p
    order = [inverse.parse_branch(branch or DEFAULT_BRANCH)] + list(inverse.BRANCHES)
    sp = space(arm)
    for br in order:
        phi = sp.start(arm, p, br, scene, margin)
        if phi is not None:
            return ViewState(p, phi, br)
    if scene is not None and len(scene):                  # no collision-free phi anywhere: the first feasible one
        return initial_state(arm, p=p, branch=branch)
    if default:                                           # out of this arm's reach: the middle of its limits
        lim = np.asarray(arm.limits, dtype=float)
        return initial_state(arm, np.where(np.isfinite(lim).all(axis=1), lim.mean(axis=1), 0.0))
    return ViewState(p, (0.0,) * (n - 2), order[0])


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


def _pose(arm, state, q, ok, reason, scene=None, margin=0.0) -> Pose:
    _check(arm, state)
    check_scene(arm, scene)
    sp, nb = space(arm), arm.n_links + 1
    q = np.array(q, dtype=float)
    qf = q.copy() if ok else free_q(arm, state)
    nan_pts = np.full((nb + 1, 3), np.nan)
    pf = forward.joint_positions(arm, qf) if np.isfinite(qf).all() else nan_pts.copy()
    free, clear, lc = None, math.nan, np.full(nb, np.nan)
    if scene is not None:
        free = sp.free_tracks(arm, state.p, state.branch, scene, margin, state.t)
        if np.isfinite(qf).all() and len(scene):
            lc = clearances(arm, qf, scene, t=state.t).min(axis=-1)
            clear = float(lc.min())
    if ok:
        pts = forward.joint_positions(arm, q)
        man = float(forward.manipulability(arm, q))
        margin, mj = limit_margin(arm, q)
    else:
        q = np.full(nb, np.nan)
        pts, man, margin, mj = nan_pts, math.nan, math.nan, None
    for a in (q, pts, qf, pf, lc):
        a.setflags(write=False)
    tracks = sp.tracks(arm, state.p, state.phi, state.branch)
    return Pose(state, q, bool(ok), reason, pts, tracks, joint_bars(arm, qf), man, margin, mj, qf, pf,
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
    """The pose of a state: the closed-form IK on its branch at its phi (:func:`redkin.kinematics.ik`).

    With ``scene`` (a :class:`redkin.Scene`, n = 3): also the collision-free intervals
    (clearance >= ``margin``, m) and the clearance of the pose, obstacles at ``state.t``.

    Examples
    --------
    >>> from redkin import powercube
    >>> arm = powercube("lwa")
    >>> pose = solve(arm, ViewState((0.45, 0.0, 0.35), -1.0, (+1, -1)))
    >>> pose.ok, pose.q.round(4).tolist(), [tuple(round(v, 4) for v in iv) for iv in pose.intervals]
    (True, [0.0, 1.3965, -1.6566, -0.7399], [(-1.8766, -0.6193)])
    >>> from redkin.models import ArmModel
    >>> four = ArmModel(0.30, (0.30, 0.30, 0.20, 0.15))
    >>> pose = solve(four, ViewState((0.5, 0.1, 0.4), (-0.5, 0.3), (1, 1)))
    >>> pose.ok, bool(np.allclose(pose.points[-1], (0.5, 0.1, 0.4), atol=1e-12)), len(pose.tracks)
    (True, True, 2)
    """
    _check(arm, state)
    sol = _ik(arm, state)
    ok = bool(sol.ok)
    reason = "" if ok else inverse.describe(int(sol.status))
    return _pose(arm, state, sol.q, ok, reason, scene, margin)


def best_state(arm, state: ViewState, objective, scene=None, margin=0.0) -> ViewState | None:
    """The state at the best phi of ``objective`` on the state's branch; None if there is none.

    ``objective``: "manipulability", "limits" or, with a scene (n = 3), "clearance"
    (the largest clearance, m, over the feasible eps of the branch, obstacles at
    ``state.t``). With ``scene`` the other objectives are maximised over the
    collision-free eps only (clearance >= ``margin``, m). The search is
    :mod:`redkin.viz.tracks`' (n = 3: :func:`redkin.best_eps`; otherwise a grid, then Nelder-Mead).

    Examples
    --------
    >>> from redkin import powercube
    >>> s = best_state(powercube("lwa"), ViewState((0.45, 0.0, 0.35), -1.0, (+1, -1)), "limits")
    >>> round(s.eps, 4), s.branch
    (-1.3844, (1, -1))
    """
    _check(arm, state)
    phi = space(arm).best(arm, state.p, state.phi, state.branch, objective, scene, margin, state.t)
    return None if phi is None else dataclasses.replace(state, phi=phi, sample=None)


# -- trajectory playback ---------------------------------------------------------------------
def sample_state(traj, i) -> ViewState:
    """The state of sample ``i`` of a :class:`redkin.Trajectory`: its target, phi (``traj.phi``) and branch.

    At an invalid sample (phi NaN) phi is that of the nearest valid sample before it, else 0.
    """
    i = int(i)
    if not 0 <= i < traj.t.size:
        raise ValueError(f"sample must be in [0, {traj.t.size - 1}], got {i}")
    phi = traj.phi[:i + 1][np.isfinite(traj.phi[:i + 1]).all(axis=1)]
    phi = tuple(phi[-1]) if len(phi) else (0.0,) * traj.phi.shape[1]
    return ViewState(tuple(traj.p[i]), phi, traj.branch, i, float(traj.t[i]))


def sample_pose(arm, traj, i, scene=None, margin=0.0) -> Pose:
    """The pose of sample ``i`` of a trajectory: its own joint angles (not re-solved), its target's tracks.

    With ``scene``: obstacles at the sample's time (as :func:`solve`).
    """
    state = sample_state(traj, i)
    ok = bool(traj.valid[state.sample])
    reason = "" if ok else inverse.describe(int(traj.status[state.sample]))
    return _pose(arm, state, traj.q[state.sample], ok, reason, scene, margin)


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

    Keys: ``p``, ``phi``, ``eps`` (phi_n; None for n = 2), ``branch``, ``sample``,
    ``t``, ``n_links``, ``ok``, ``reason``, ``q``, ``end`` (D from q by forward
    kinematics), ``tracks`` (per slider), ``intervals`` (the last track: the
    feasible eps for n = 3), ``manipulability``, ``margin``, ``free_intervals``
    (None without a scene), ``clearance`` (m, of the pose drawn: ``q_free``; None
    without a scene or out of reach).
    """
    f = lambda v: float(v) if math.isfinite(v) else None  # noqa: E731
    s = pose.state
    ivs = lambda ts: [list(iv) for iv in ts]  # noqa: E731
    return {"p": list(s.p), "phi": list(s.phi), "eps": f(s.eps), "branch": list(s.branch), "sample": s.sample,
            "t": s.t, "n_links": len(pose.q) - 1, "ok": pose.ok, "reason": pose.reason, "q": [f(v) for v in pose.q],
            "end": [f(v) for v in pose.points[-1]], "tracks": [ivs(t) for t in pose.tracks],
            "intervals": ivs(pose.intervals), "manipulability": f(pose.manipulability), "margin": f(pose.margin),
            "free_intervals": None if pose.free_intervals is None else ivs(pose.free_intervals),
            "clearance": f(pose.clearance)}

"""Timed motion in joint space: :func:`joint_move`, a straight move between two configurations (Robotics Toolbox's
``jtraj``), from rest to rest.

All joints follow one time scaling ``s(t)`` (:mod:`redkin.planning.scaling`):
``q(t) = q0 + delta * s(t)``, so they start and stop together and the path in
joint space is a straight line. ``delta`` is ``q1 - q0``, taken the short way
round on a joint without limits (its limits span a full turn) and straight on a
limited joint (a straight line between two values inside the limits stays
inside them). The duration is the shortest that keeps every joint within its
speed and acceleration bounds, unless given (then checked against them).

``profile="jerk"`` is not a shared scaling: each joint gets its own time-optimal
jerk-limited profile from rest to rest (ruckig, https://github.com/pantor/ruckig),
synchronised so that all joints start and finish together, within per-joint
speed, acceleration and jerk bounds (:class:`JerkPath`); the joint path is then
not a straight line, and the move is as short as the slowest joint allows.

Time-scaled Cartesian paths are :func:`redkin.planning.paths.line` and
:func:`redkin.planning.paths.waypoints` with ``profile=``; :func:`redkin.planning.track`
follows them (``start=`` the configuration the arm is in).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .._numeric import as_joints, positive, wrap
from .._numeric.angles import TAU
from .._typing import ArrayLike, FloatArray
from ..models.arm import ArmModel
from ..kinematics import forward
from ..kinematics.inverse import LIMIT_TOL
from ..redundancy import branch_of
from . import serial
from .paths import Path, PathFn
from .policies import Choice, Policy, Problem
from .scaling import Quintic, Trapezoid, profile_name, scaling
from .trajectory import Trajectory

__all__ = ["joint_move", "JointMove", "JointPath", "JerkPath", "JerkMove", "JERK_RAMP"]

_FULL_TURN = TAU - 1e-9
#: s; ``profile="jerk"`` without ``max_jerk``: the acceleration may ramp from 0 to its bound in this time
#: (``max_jerk = max_accel / JERK_RAMP``). A choice, not a module datum (no public source gives the PowerCube's).
JERK_RAMP = 0.1


@serial.register
@dataclass(frozen=True, eq=False)
class JointPath(PathFn):
    """The end point of a joint move: ``position(arm, q0 + delta * scaling(t))`` (m)."""

    arm: ArmModel
    q0: np.ndarray
    delta: np.ndarray
    scaling: Trapezoid | Quintic

    def __post_init__(self):
        for k in ("q0", "delta"):
            a = np.array(getattr(self, k), dtype=float)
            a.flags.writeable = False
            object.__setattr__(self, k, a)

    def q(self, t: ArrayLike) -> FloatArray:
        """Joint angles (..., 4) (rad) at times t (s)."""
        return self.q0 + self.delta * np.asarray(self.scaling(t))[..., None]

    def __call__(self, t: ArrayLike) -> FloatArray:
        return forward.position(self.arm, self.q(t))


@serial.register
@dataclass(frozen=True)
class JointMove(Policy):
    """The "policy" of a :func:`joint_move` trajectory: eps is that of the joint move, ``q2 + q3 + q4`` at each time.

    Not in :data:`redkin.planning.POLICIES`: a joint move is made by
    :func:`joint_move`, not tracked. :meth:`choose` returns the move's eps at
    the sample times, so ``track(arm, traj.path, dt, traj.policy, traj.branch)``
    follows the same move where it stays on one branch.

    Parameters
    ----------
    q0, delta : tuple of 4 float
        rad; the move is ``q0 + delta * scaling(t)``.
    scaling : Trapezoid or Quintic
    eps_rate : float
        The move's largest |d eps/dt| (rad/s), the rate bound its continuity check uses.
    """

    q0: tuple = (0.0, 0.0, 0.0, 0.0)
    delta: tuple = (0.0, 0.0, 0.0, 0.0)
    scaling: Trapezoid | Quintic = None  # type: ignore[assignment]  # None: set by joint_move
    eps_rate: float = 1.0
    name = "joint-move"

    def __post_init__(self):
        object.__setattr__(self, "q0", tuple(float(v) for v in self.q0))
        object.__setattr__(self, "delta", tuple(float(v) for v in self.delta))

    def choose(self, problem: Problem) -> Choice:
        t = problem.t
        e = sum(self.q0[1:]) + sum(self.delta[1:]) * np.asarray(self.scaling(t - t[0]))
        return Choice(wrap(e))


@serial.register
@dataclass(frozen=True, eq=False)
class JerkPath(PathFn):
    """A time-optimal jerk-limited joint move from rest to rest, all joints synchronised (ruckig).

    ``q0``, ``q1`` (nj,) rad; ``max_speed``, ``max_accel``, ``max_jerk`` (nj,) rad/s,
    rad/s^2, rad/s^3 (finite, > 0); ``min_duration`` (s): at least this long.
    ``state(t)`` gives q, qd, qdd; calling it the end point (m). The ruckig
    trajectory is computed once, on first use.
    """

    arm: ArmModel
    q0: np.ndarray
    q1: np.ndarray
    max_speed: np.ndarray
    max_accel: np.ndarray
    max_jerk: np.ndarray
    min_duration: float = 0.0

    def __post_init__(self):
        for k in ("q0", "q1", "max_speed", "max_accel", "max_jerk"):
            a = np.array(getattr(self, k), dtype=float)
            a.flags.writeable = False
            object.__setattr__(self, k, a)
        object.__setattr__(self, "min_duration", float(self.min_duration))

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k != "_ruckig"}

    @functools.cached_property
    def _ruckig(self):
        try:
            from ruckig import InputParameter, Result, Ruckig, Trajectory as RTrajectory
        except ImportError as e:                               # pragma: no cover - the motion extra installs it
            raise ImportError("profile='jerk' needs ruckig: pip install 'redkin[motion]' (or ruckig)") from e
        n = self.q0.size
        inp = InputParameter(n)
        inp.current_position, inp.target_position = self.q0.tolist(), self.q1.tolist()
        inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0] * n
        inp.max_velocity, inp.max_acceleration = self.max_speed.tolist(), self.max_accel.tolist()
        inp.max_jerk = self.max_jerk.tolist()
        if self.min_duration > 0:
            inp.minimum_duration = self.min_duration
        traj = RTrajectory(n)
        result = Ruckig(n).calculate(inp, traj)
        if result not in (Result.Working, Result.Finished):
            raise ValueError(f"ruckig found no jerk-limited move: {result}")
        return traj

    @property
    def duration(self) -> float:
        """s."""
        return float(self._ruckig.duration)

    def state(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(q, qd, qdd)`` at times ``t`` (s), each ``t.shape + (nj,)`` (rad, rad/s, rad/s^2)."""
        t = np.asarray(t, dtype=float)
        tr = self._ruckig
        out = np.array([tr.at_time(float(x)) for x in np.clip(t.ravel(), 0.0, tr.duration)]).reshape(
            t.shape + (3, self.q0.size))
        return out[..., 0, :], out[..., 1, :], out[..., 2, :]

    def q(self, t: ArrayLike) -> FloatArray:
        """Joint angles ``t.shape + (nj,)`` (rad) at times t (s)."""
        return self.state(t)[0]

    def __call__(self, t: ArrayLike) -> FloatArray:
        return forward.position(self.arm, self.q(t))


@serial.register
@dataclass(frozen=True)
class JerkMove(Policy):
    """The "policy" of a ``profile="jerk"`` :func:`joint_move`: eps is the move's ``q2 + q3 + q4`` at each time."""

    move: JerkPath = None  # type: ignore[assignment]  # None: set by joint_move
    eps_rate: float = 1.0
    name = "joint-move"

    def choose(self, problem: Problem) -> Choice:
        t = problem.t
        return Choice(wrap(self.move.q(t - t[0])[..., 1:].sum(axis=-1)))


def _per_joint(v, name, default=None):
    if v is None:
        return default
    a = np.broadcast_to(np.asarray(v, dtype=float), (4,)).copy()
    if np.any(~(a > 0)):
        raise ValueError(f"{name} must be > 0 (one value or 4), got {v!r}")
    return a


def _jerk_move(arm, q0, q1, delta, duration, vmax, amax, max_jerk, dt, name):
    """``joint_move(..., profile="jerk")``: ruckig's synchronised time-optimal jerk-limited move."""
    for what, v in (("max_speed", vmax), ("max_accel", amax)):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"profile='jerk' needs a finite {what} on every joint (give {what}= or set the arm's "
                             f"{'speed' if what == 'max_speed' else 'accel'}_limits), got {v.tolist()}")
    jmax = _per_joint(max_jerk, "max_jerk", amax / JERK_RAMP)
    if not np.all(np.isfinite(jmax)):
        raise ValueError(f"max_jerk must be finite, got {max_jerk!r}")
    fn = JerkPath(arm, q0, q0 + delta, vmax, amax, jmax, 0.0 if duration is None else positive(duration, "duration"))
    T = fn.duration
    if duration is not None and T > float(duration) * (1 + 1e-9) + 1e-12:
        raise ValueError(f"duration {duration:g} s is too short for a jerk-limited move within max_speed "
                         f"{vmax.tolist()}, max_accel {amax.tolist()}, max_jerk {jmax.tolist()}: at least {T:.6g} s")
    if duration is None and T > 0 and math.ceil(T / dt - 1e-9) * dt > T:
        # whole steps of dt (a drive such as the PowerCube's FSTEP takes whole ms): the same move, synchronised to
        # the next multiple of dt (ruckig's minimum_duration), so that the last step is not a sliver
        fn = JerkPath(arm, q0, q0 + delta, vmax, amax, jmax, math.ceil(T / dt - 1e-9) * dt)
        T = fn.duration
    if T <= 0:                                                  # nothing to move: one step at rest
        T = dt
    path = Path(fn, T, 0.0, name)
    t = path.times(dt)
    q, qd, qdd = fn.state(t)
    if fn.duration > 0:
        q[-1], qd[-1], qdd[-1] = fn.q1, 0.0, 0.0
    eps = q[:, 1:].sum(axis=1)
    eps = eps - TAU * np.round((eps[0] - wrap(eps[0])) / TAU)
    eps_rate = float(np.max(np.abs(qd[:, 1:].sum(axis=1)))) or 1.0
    policy = JerkMove(fn, eps_rate)
    params = {"profile": "jerk", "duration": float(T), "max_speed": [float(v) for v in vmax],
              "max_accel": [float(v) for v in amax], "max_jerk": [float(v) for v in jmax],
              "branch_end": list(branch_of(arm, q1)), "eps_rate": eps_rate}
    ok = np.ones(t.size, dtype=bool)
    return Trajectory(t=t, p=forward.position(arm, q), q=q, eps=eps, qd=qd, qdd=qdd, valid=ok,
                      status=np.zeros(t.size, dtype=np.uint8), manipulability=forward.manipulability(arm, q), jumps=(),
                      arm=arm, path=path, policy=policy, branch=branch_of(arm, q0), dt=dt, info=params)


def joint_move(arm: ArmModel, q0: ArrayLike, q1: ArrayLike, duration: float | None = None, *, profile: str = "quintic",
               max_speed: ArrayLike | None = None, max_accel: ArrayLike | None = None,
               max_jerk: ArrayLike | None = None,
               dt: float = 0.01, name: str = "joint_move") -> Trajectory:
    """A straight joint-space move from ``q0`` to ``q1`` from rest to rest (Robotics Toolbox's ``jtraj``).

    Parameters
    ----------
    arm : ArmModel
    q0, q1 : array_like, (4,)
        rad; start and goal, within the joint limits.
    duration : float, optional
        s. Default: the shortest within the bounds.
    profile : {"quintic", "trapezoid", "jerk"}
        The time scaling shared by all joints (:mod:`redkin.planning.scaling`):
        ``"quintic"`` (``jtraj``'s: zero velocity and acceleration at both
        ends) or ``"trapezoid"`` (constant acceleration, cruise, deceleration);
        ``"jerk"``: per joint the time-optimal jerk-limited profile (ruckig),
        synchronised (all joints finish together), zero velocity and acceleration
        at both ends; ``max_accel`` then defaults to ``arm.accel_limits``.
    max_speed : float or (4,), optional
        rad/s per joint; default ``arm.speed_limits`` (where finite).
    max_accel : float or (4,), optional
        rad/s^2 per joint; default none (a trapezoid then needs ``duration`` or
        takes the Toolbox's default shape at ``max_speed``).
    max_jerk : float or (4,), optional
        rad/s^3 per joint, ``profile="jerk"`` only; default ``max_accel / JERK_RAMP``
        (the acceleration ramps up in 0.1 s).
    dt : float
        Sample step (s); samples ``0, dt, ..., duration`` inclusive.
    name : str
        The path's name in reports.

    Returns
    -------
    Trajectory
        ``q`` exactly on the move, ``qd`` and ``qdd`` its analytic derivatives
        (zero at both ends; a trapezoid's acceleration jumps at the blend
        points), ``eps = q2 + q3 + q4``, ``p`` the end point, ``policy`` a
        :class:`JointMove`, ``branch`` that of ``q0`` and ``params`` with
        ``profile``, ``duration`` (s), ``max_speed``, ``max_accel`` and
        ``branch_end`` (the branch of ``q1``: the move may cross branches).

    Examples
    --------
    >>> from redkin import powercube
    >>> arm = powercube()
    >>> tr = joint_move(arm, [0, 0.5, -1.0, 0.2], [0.8, 0.9, -1.4, 0.6], max_speed=1.0)
    >>> round(tr.params["duration"], 4), float(abs(tr.qd).max()) <= 1.0, abs(tr.qd[0]).max(), abs(tr.qd[-1]).max()
    (1.5, True, np.float64(0.0), np.float64(0.0))
    >>> jk = joint_move(arm, [0, 0.5, -1.0, 0.2], [0.8, 0.9, -1.4, 0.6], profile="jerk", max_speed=1.0)
    >>> round(jk.params["duration"], 4), bool(abs(jk.qdd).max() <= 0.8 + 1e-12)   # 2.1025 s, up to whole dt
    (2.11, True)
    """
    q0 = as_joints(q0, name="q0").astype(float)
    q1 = as_joints(q1, name="q1").astype(float)
    if q0.shape != (4,) or q1.shape != (4,):
        raise ValueError(f"q0 and q1 must have shape (4,), got {q0.shape} and {q1.shape}")
    lim = arm.limits
    span = lim[:, 1] - lim[:, 0]
    cont = span >= _FULL_TURN
    for name_q, q in (("q0", q0), ("q1", q1)):
        out = ~cont & ((q < lim[:, 0] - LIMIT_TOL) | (q > lim[:, 1] + LIMIT_TOL))
        if out.any():
            j = int(np.flatnonzero(out)[0])
            raise ValueError(f"{name_q}[{j}] = {q[j]!r} rad is outside the limits of q{j + 1}, "
                             f"[{lim[j, 0]:g}, {lim[j, 1]:g}] rad")
    delta = np.where(cont, wrap(q1 - q0), q1 - q0)
    vmax = _per_joint(max_speed, "max_speed",
                      np.where(np.isfinite(arm.speed_limits), arm.speed_limits, np.inf))
    amax = _per_joint(max_accel, "max_accel", np.full(4, np.inf))
    moving = np.abs(delta) > 0
    with np.errstate(divide="ignore"):
        vn = float(np.min(np.where(moving, vmax / np.abs(delta), np.inf)))
        an = float(np.min(np.where(moving, amax / np.abs(delta), np.inf)))
    if profile == "jerk":
        return _jerk_move(arm, q0, q1, delta, duration, vmax, _per_joint(max_accel, "max_accel", arm.accel_limits),
                          max_jerk, dt, name)
    if max_jerk is not None:
        raise ValueError(f"max_jerk goes with profile='jerk', not {profile!r}")
    prof = profile_name(profile)
    sc = scaling(prof, duration, None if math.isinf(vn) else vn, None if math.isinf(an) else an,
                 1.0 if moving.any() else 0.0)
    T = sc.duration
    fn = JointPath(arm, q0, delta, sc)
    path = Path(fn, T, 0.0, name)
    t = path.times(dt)
    s, sd, sdd = sc(t), sc.velocity(t), sc.acceleration(t)
    q = q0 + delta * s[:, None]
    qd = delta * sd[:, None]
    qdd = delta * sdd[:, None]
    eps0 = float(wrap(q0[1:].sum()))
    eps = eps0 + delta[1:].sum() * s
    ok = np.ones(t.size, dtype=bool)
    status = np.zeros(t.size, dtype=np.uint8)
    M = forward.manipulability(arm, q)
    eps_rate = float(abs(delta[1:].sum()) * sc.peak_speed)
    policy = JointMove(tuple(q0), tuple(delta), sc, eps_rate)
    params = {"profile": prof, "duration": float(T),
              "max_speed": [float(v) if math.isfinite(v) else None for v in vmax],
              "max_accel": [float(v) if math.isfinite(v) else None for v in amax],
              "branch_end": list(branch_of(arm, q1)), "eps_rate": eps_rate}
    return Trajectory(t=t, p=forward.position(arm, q), q=q, eps=eps, qd=qd, qdd=qdd, valid=ok, status=status,
                      manipulability=M, jumps=(), arm=arm, path=path, policy=policy, branch=branch_of(arm, q0),
                      dt=dt, info=params)  # type: ignore[arg-type]  # a mapping: Trajectory makes it a TrackInfo

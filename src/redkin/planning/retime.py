"""Time-optimal retiming of a trajectory along its own joint path (TOPP-RA; issue 22).

:func:`retime` keeps the geometric path a :class:`Trajectory` chose (the
Cartesian path with its eps, or its n - 2 link angles phi) and changes only the
clock: the new timing is the fastest under the joint speed, acceleration and
torque limits, from rest to rest.

How (what is toppra's and what is hand-written):

* **The joint path.** ``q(s)``, ``s`` the joint-space arc length (rad) along the
  samples, is the not-a-knot cubic spline through the trajectory's samples
  (``toppra.SplineInterpolator``; :func:`joint_spline`). TOPP-RA (``toppra.algorithm.TOPPRA``, Seidel
  solver, on the original samples and GRID_REFINE - 1 points between each two as
  gridpoints) parameterizes it under
  ``toppra.constraint.JointVelocityConstraint``,
  ``JointAccelerationConstraint`` and ``JointTorqueConstraint`` with
  redkin's own inverse dynamics (:func:`redkin.dynamics.inverse_dynamics`).
  The torque constraint's coefficients ``a(s), b(s), c(s)`` of
  ``tau = a sdd + b sd^2 + c`` are computed here in three batched RNEA calls
  (:class:`BatchedTorqueConstraint`, a subclass of toppra's) instead of
  toppra's three Python calls per gridpoint: the same numbers, 50x fewer calls.
* **The clock** (hand-written, a few lines: toppra returns the path velocity
  at the gridpoints, not ``s(t)``): constant path acceleration between
  gridpoints, ``dt_i = 2 ds_i / (sd_i + sd_{i+1})`` (toppra's
  ``ParametrizeConstAccel``). The duration is rounded up to a whole number of
  steps ``dt`` by a uniform slow-down (factor <= 1 + dt / T), which keeps every
  limit: speeds scale by 1/k, accelerations by 1/k^2, and the torque
  ``g + (tau - g) / k^2`` stays between the at-rest torque and ``tau``.
* **On the path.** The retimed samples are not read off the spline: at each new
  time the original path is evaluated at the original time of ``s(t)`` (the cubic
  spline of the samples' times over s) and the IK is solved there on
  the trajectory's branch, with eps (phi) interpolated on the spline of the
  original eps (phi) - so the end point is on the Cartesian path to rounding
  (checked: <= 1e-9 m) and the joint path is the IK of (path, eps(s)).
* **Checked on what is written.** ``qd = q'(s) sd`` and ``qdd = q'(s) sdd + q''(s) sd^2``
  are the motion's own rates (zero speed at both ends, like :func:`joint_move`'s);
  the limits are checked on them and on the finite differences of the written q
  (:func:`redkin.planning.trajectory.finite_difference`: what a controller
  differentiating the positions sees), torques by inverse dynamics of both. TOPP-RA
  enforces its constraints at the gridpoints only; where the written samples
  exceed a limit (between gridpoints, where the joint path bends sharply), that
  kind of limit is tightened by the excess at the gridpoints around those samples
  only (:class:`_Weighted`: per-gridpoint fractions of the limits, hand-written, as
  toppra's constraints take one bound for the whole path) and the parameterization
  repeated (at most :data:`MAX_ROUNDS` times) - the result is within every limit on
  every sample, or a ValueError says by how much it is not.

* **Stop points** (hand-written): where the joint path is not C1 (a corner: eps turns back at a boundary of
  its feasible set, or jumps; :func:`stop_points`) every timing within an acceleration limit passes at
  zero speed, and one spline through the corner overshoots it. The path is cut there: each piece has its
  own splines (:class:`Pieces`) and its own TOPP-RA run from rest to rest.
* **Jerk** (``jerk=``; hand-written, as TOPP-RA is second order and has no jerk constraint): a third-order
  parameterization by sequential linear programming (:mod:`redkin.planning.retime_jerk`, after Consolini,
  Locatelli, Minari et al., "Time-optimal path tracking for jerk controlled robots"): on TOPP-RA's gridpoints
  (each piece between stop points cut into at least :data:`LP_MIN_INTERVALS` intervals), with ``x = sd^2``,
  speed, acceleration and torque are linear in x and the jerk bound ``|L(x)| <= J / sqrt(x)`` is linearised on
  the tangent of the convex ``1/sqrt(x)`` (conservative: every iterate feasible); each LP (scipy's HiGHS)
  lowers a linearisation of the duration, from TOPP-RA's profile scaled down. Its knots make a quintic Hermite
  clock (:attr:`Retimed.sdd`, :func:`retime_jerk.clock_knots`); where a written sample still exceeds a limit
  (third finite differences of the written q for the jerk) the limits are tightened around it (tapered: a step
  in the limits kinks the next profile) and the LP solved again (:func:`_jerk_rounds`). What is optimal: the
  SLP's fixed point of the conservative discretised problem, not the continuous optimum; the jerk-free TOPP-RA
  duration is a lower bound. Measured at 2 rad/s^3 (manipulability, ``torque_limits=True``, the presets'
  limits): eq. (43) 14.26 s = 1.43x the jerk-free 9.94 s, eq. (44) 7.63 s = 1.09x of 6.99 s
  (docs/trajectory.md). Where the rounds do not converge (the LP's discretisation misses what the samples see)
  the LP's best clock is slowed down locally (:func:`_warp_pass`, "toppra+jerk-lp-warp"), failing that the
  former pass is used: each piece's clock averaged over a moving window (continuous acceleration, jerk bounded by 2 max|s''| / w;
  :meth:`Retimed.s_of`), then slowed down *locally* (a smooth time warp kappa(r), :func:`_warp_pass`) where the
  written samples exceed a limit and sped up where they have room (eq. (43): 16.21 s, eq. (44): 7.92 s).
  Point-to-point moves with a jerk limit are :func:`redkin.planning.timing.joint_move` with
  ``profile="jerk"`` (ruckig, time-optimal).
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np

from .._numeric import TAU, positive
from ..dynamics import inverse_dynamics
from ..kinematics import forward, inverse
from ..kinematics.nlink import ik_all_n
from . import retime_jerk, serial
from .paths import Path, PathFn
from .._numeric.differences import finite_difference

__all__ = ["retime", "retime_limits", "joint_spline", "joint_path", "JointPathSamples", "toppra_instance",
           "toppra_constraints", "Retimed",
           "MAX_ROUNDS", "PATH_TOL", "GRID_REFINE", "stop_points", "CORNER_ANGLE", "CORNER_RATIO"]

#: How many times the limits are tightened (around the samples that exceed them) and TOPP-RA repeated.
MAX_ROUNDS = 12
#: TOPP-RA's gridpoints: the original samples and GRID_REFINE - 1 points between each two, each an IK
#: solution on the path (:func:`joint_path`). Its constraints hold at the gridpoints only: where the joint path
#: bends sharply its own trajectory exceeds them between gridpoints (by 27 % on a clearance path's sharp eps
#: turn, a finer grid does not remove it), which the local tightening rounds absorb.
GRID_REFINE = 2
#: The largest distance (m) of a retimed sample's end point from the original path.
PATH_TOL = 1e-9
_SLACK = 1e-9              # relative slack of the limit checks (rounding)
#: A stop point of the joint path (:func:`stop_points`): a sample where the path turns by more than CORNER_ANGLE
#: (rad, between the chords to its neighbours) and by more than CORNER_RATIO times the median turn of the
#: samples around it: a corner (one-sided directions that differ), not a bend that finer samples would resolve.
CORNER_ANGLE = 0.1
#: The jerk post-pass's moving-average windows, in units of 2 max|qdd| / jerk (the window that bounds the jerk of
#: the acceleration's switches alone); the shortest result (after its warp) is kept.
JERK_WINDOWS = (0.35, 0.5, 0.7, 1.0)
#: The jerk pass's local slow-down (:func:`_warp_pass`): its nodes per window, how far (nodes either side) a
#: slow-down is spread, the most rounds, how many times it is relaxed where there is room, and the smallest
#: kappa (a speed-up of the windowed clock, where every limit holds).
WARP_NODES_PER_WINDOW = 2
WARP_SPREAD = 1
WARP_ROUNDS = 80
WARP_RELAX = 8
WARP_FLOOR = 0.5
#: The power of a limit ratio that gives the slow-down that meets it (speed ~ 1/k, accel ~ 1/k^2, jerk ~ 1/k^3).
_POWER = {"speed": 1.0, "accel": 0.5, "torque": 0.5, "jerk": 1.0 / 3.0}
CORNER_RATIO = 5.0
#: The jerk LP (:mod:`redkin.planning.retime_jerk`, :func:`_jerk_rounds`): the fraction of every limit it plans
#: within, the fewest intervals of a piece (TOPP-RA's are split), the most tightening rounds, and over how many
#: gridpoints beyond the three either side of an exceeding sample a tightening returns to 1 (:func:`_tightening`).
LP_MARGIN = 0.98
LP_MIN_INTERVALS = 24
LP_ROUNDS = 8
LP_TAPER = 6


@functools.lru_cache(maxsize=None)
def _toppra():
    """toppra, imported and its logging set up once (setup_logging costs ~15 ms a call)."""
    try:
        import toppra
        import toppra.algorithm
        import toppra.constraint
    except ImportError as e:                                   # pragma: no cover - the motion extra installs it
        raise ImportError("retime needs toppra: pip install 'redkin[motion]' (or pip install toppra)") from e
    toppra.setup_logging("WARNING")
    return toppra


def _limit(v, default, name, nj, unit):
    """Per-joint positive limits (nj,), inf = not limited."""
    a = np.broadcast_to(np.asarray(default if v is None else v, dtype=float), (nj,)).copy() \
        if np.ndim(default if v is None else v) <= 1 else None
    if a is None or a.shape != (nj,) or np.any(np.isnan(a)) or np.any(a <= 0):
        raise ValueError(f"{name} must be one positive value or {nj} ({unit}), got {v!r}")
    return a


def retime_limits(traj, speed=None, accel=None, torque=True):
    """The limits :func:`retime` uses: ``(speed (nj,) rad/s, accel (nj,) rad/s^2, torque (nj,) N m or None)``.

    Defaults ``traj.arm.speed_limits``, ``traj.arm.accel_limits`` and, with
    ``torque=True``, ``traj.arm.torque_limits`` (``torque=False``/None: no torque
    constraint; an array: those limits). inf = that joint is not limited.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> tr = powercube().track(paths.eq43(), 0.1, "constant", eps=-0.5)
    >>> [v.tolist() for v in retime_limits(tr, accel=3.0)]
    [[2.0, 2.0, 2.0, 2.0], [3.0, 3.0, 3.0, 3.0], [370.0, 370.0, 176.0, 20.1]]
    """
    arm = traj.arm
    nj = traj.q.shape[-1]
    v = _limit(speed, arm.speed_limits, "speed", nj, "rad/s")
    a = _limit(accel, arm.accel_limits, "accel", nj, "rad/s^2")
    if torque is True:
        tq = _limit(None, arm.torque_limits, "torque", nj, "N m")
    elif torque is False or torque is None:
        tq = None
    else:
        tq = _limit(torque, arm.torque_limits, "torque", nj, "N m")
    return v, a, tq


def joint_spline(traj):
    """The joint path of a trajectory: ``(sigma (K,) rad, keep (K,) sample indices, toppra.SplineInterpolator)``.

    The path parameter ``sigma`` is the joint-space arc length, the cumulative
    ``|q_{i+1} - q_i|`` (2-norm, rad) over the samples; samples that do not move
    (a zero step) are merged into the one before (``keep`` the samples kept). Every
    sample must be valid (ValueError naming the first invalid one). (The original time
    is not used as the parameter: a rest-to-rest trajectory has ``dq/dt = 0`` at its
    ends, where TOPP-RA finds such a path uncontrollable.)

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> sig, keep, sp = joint_spline(powercube().track(paths.eq43(), 0.1, "constant", eps=-0.5))
    >>> keep.size, bool(np.all(np.diff(sig) > 0)), sp.dof
    (31, True, 4)
    """
    tp = _toppra()
    ok = np.asarray(traj.valid)
    if not ok.all():
        bad = np.flatnonzero(~ok)
        raise ValueError(f"retime needs every sample valid; {bad.size} of {ok.size} are not, the first at "
                         f"t = {traj.t[bad[0]]:.6g} s ({inverse.describe(traj.status[bad[0]])}): track a path the "
                         f"arm can follow on one branch, or retime a valid part")
    q = np.asarray(traj.q, dtype=float)
    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    total = float(step.sum())
    keep = np.concatenate([[0], np.flatnonzero(step > 1e-12 * max(total, 1e-300)) + 1])
    if keep.size < 3:
        raise ValueError(f"retime needs a moving joint path of at least 3 distinct samples, got {keep.size}")
    if keep[-1] != q.shape[0] - 1:                             # the last sample is where the path ends
        keep[-1] = q.shape[0] - 1
    sigma = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q[keep], axis=0), axis=1))])
    return sigma, keep, tp.SplineInterpolator(sigma, q[keep])


def _knots(x, y):
    """The knots ``(x, y)`` of a not-a-knot cubic spline through them: through 3 points (a piece between two close
    stop points) that spline is the parabola through them, given here by 4 points of it (the same function to
    rounding): scipy's CubicSpline solves its 3-point case with a dense LAPACK call that costs ~2-20 ms on a loaded
    machine (BLAS threads starting up), 100x the spline's own work."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size != 3:
        return x, y
    i = int(np.argmax(np.diff(x)))
    xm = 0.5 * (x[i] + x[i + 1])
    w = [np.prod([(xm - x[m]) / (x[j] - x[m]) for m in range(3) if m != j]) for j in range(3)]   # Lagrange
    return np.insert(x, i + 1, xm), np.insert(y, i + 1, np.tensordot(w, y, axes=1), axis=0)


def _cubic(x, y):
    """scipy's not-a-knot ``CubicSpline(x, y, axis=0)`` (on :func:`_knots`)."""
    from scipy.interpolate import CubicSpline
    return CubicSpline(*_knots(x, y), axis=0)


def _time_spline(sigma, tau):
    """The original time (s) as a function of the arc length (rad): the not-a-knot cubic spline of ``tau`` over
    ``sigma`` (the q spline's kind, so that their errors cancel), PCHIP (monotone) where it would not increase."""
    from scipy.interpolate import PchipInterpolator
    f = _cubic(sigma, tau)
    return f if np.all(f(sigma, 1) > 0) else PchipInterpolator(sigma, tau)


def stop_points(q: "np.typing.ArrayLike", jumps: "Sequence[int]" = ()) -> np.ndarray:
    """Indices of the corners of a sampled joint path ``q`` (K, nj) rad, where the motion must stop.

    A corner is a sample where the chords to the two neighbours turn by more than
    :data:`CORNER_ANGLE` and by more than :data:`CORNER_RATIO` times the median turn of the
    (up to) three samples on either side: there the joint path is not C1 (e.g. eps
    turns back at a boundary of its feasible set), so its second derivative is not
    bounded and every timing within an acceleration limit passes at zero speed. Both
    ends of each step ``i - 1 -> i`` in ``jumps`` (eps jumped) are stop points too. The
    ends of the path are not listed.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> stop_points(np.column_stack([t, np.abs(t - 0.5)])).tolist()
    [5]
    >>> stop_points(np.column_stack([np.cos(t), np.sin(t)])).tolist()
    []
    """
    q = np.asarray(q, dtype=float)
    d = np.diff(q, axis=0)
    u = d / np.maximum(np.linalg.norm(d, axis=1), 1e-300)[:, None]
    turn = np.arccos(np.clip(np.sum(u[:-1] * u[1:], axis=1), -1.0, 1.0))          # at samples 1 .. K-2
    out = set()
    for j in np.flatnonzero(turn > CORNER_ANGLE):
        around = np.concatenate([turn[max(j - 3, 0):j], turn[j + 1:j + 4]])
        if around.size == 0 or turn[j] > CORNER_RATIO * np.median(around):
            out.add(int(j) + 1)
    for i in jumps:
        out.update({int(i) - 1, int(i)})
    return np.array(sorted(k for k in out if 0 < k < q.shape[0] - 1), dtype=int)


class Pieces:
    """A function of the path parameter made of one spline per piece of the joint path between its stop points.

    ``x`` (K,) increasing, ``breaks`` indices into ``x`` (0, the stop points, K - 1); ``make(lo, hi)``
    returns the piece's callable ``f(x, nu)`` on ``x[lo:hi + 1]``. ``pieces(x, nu)`` evaluates at ``x``
    (any shape; the piece starting at a stop point is used there) the ``nu``-th derivative.
    """

    def __init__(self, x, breaks, make):
        self.x, self.breaks = np.asarray(x, dtype=float), np.asarray(breaks, dtype=int)
        self.fns = [make(int(lo), int(hi)) for lo, hi in zip(self.breaks[:-1], self.breaks[1:])]
        self.dof = getattr(self.fns[0], "dof", None)

    def __call__(self, x, nu=0):
        x = np.asarray(x, dtype=float)
        flat = x.ravel()
        j = np.clip(np.searchsorted(self.x[self.breaks[1:-1]], flat, side="right"), 0, len(self.fns) - 1)
        parts = {int(p): np.asarray(self.fns[p](flat[j == p], nu)) for p in np.unique(j)}
        first = next(iter(parts.values()))
        out = np.empty((flat.size,) + first.shape[1:])
        for p, v in parts.items():
            out[j == p] = v
        return out.reshape(x.shape + first.shape[1:])


def _spline_pieces(x, y, breaks):
    """Piecewise not-a-knot cubic splines of y (K, ...) over x (K,), one per piece (:class:`Pieces`)."""
    return Pieces(x, breaks, lambda lo, hi: _cubic(x[lo:hi + 1], y[lo:hi + 1]))


class JointPathSamples(NamedTuple):
    """The joint path :func:`retime` parameterizes: dense, each point an IK solution on the Cartesian path."""

    sigma: np.ndarray       #: (K,) rad, joint-space arc length
    tau: np.ndarray         #: (K,) s, the original time from the first sample
    phi: np.ndarray         #: (K, n - 2) rad, eps (n = 3) or the link angles
    q: np.ndarray           #: (K, 1 + n) rad
    spline: object          #: q over sigma: :class:`Pieces` of toppra.SplineInterpolator, one per piece
    breaks: np.ndarray      #: indices into sigma: 0, the stop points (:func:`stop_points`), K - 1


def joint_path(traj) -> JointPathSamples:
    """The geometric path of a trajectory, resampled :data:`GRID_REFINE` times denser, every point on the path.

    The path is cut at its stop points (:func:`stop_points`: corners and eps jumps), where it is not C1 and
    the motion stops. On each piece, between the samples, the original time and eps (phi) are cubic splines over
    the joint-space arc length (:func:`joint_spline`), and q is the IK there (the trajectory's branch) on the
    Cartesian path: the spline of these q (over their own arc length, one per piece) and the IK of the retimed
    samples then agree to ~1e-7 rad even where the path bends sharply, so the limits checked on the written
    samples hold with (almost) no tightening. (One spline through a corner overshoots it, and its q'' there is
    an artefact of the spline, not of the path.)

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> jp = joint_path(powercube().track(paths.eq43(), 0.1, "constant", eps=-0.5))
    >>> jp.q.shape, bool(abs(jp.phi + 0.5).max() < 1e-12), jp.breaks.tolist()
    ((61, 4), True, [0, 60])
    """
    sigma0, keep, spline0 = joint_spline(traj)
    tau0 = np.asarray(traj.t, dtype=float)[keep] - float(traj.t[0])
    phi0 = np.asarray(traj.phi, dtype=float)[keep]
    jumps = [int(np.searchsorted(keep, i)) for i in traj.jumps if 0 < i < traj.t.size]
    b0 = np.concatenate([[0], stop_points(np.asarray(traj.q, dtype=float)[keep], jumps), [keep.size - 1]])
    g = np.concatenate([np.linspace(a, b, GRID_REFINE, endpoint=False) for a, b in zip(sigma0[:-1], sigma0[1:])]
                       + [sigma0[-1:]])
    tau = Pieces(sigma0, b0, lambda lo, hi: _time_spline(sigma0[lo:hi + 1], tau0[lo:hi + 1]))(g)
    tau[0], tau[-1] = tau0[0], tau0[-1]
    phi = _spline_pieces(sigma0, phi0, b0)(g) if phi0.shape[1] else np.zeros((g.size, 0))
    P = traj.path(traj.path.start + tau)
    sol = ik_all_n(traj.arm, P, phi, branch=inverse.branch_index(traj.branch))
    if not np.all(sol.ok):
        i = int(np.flatnonzero(~np.asarray(sol.ok))[0])
        raise ValueError(f"the path between the samples leaves the arm's joint limits at t = "
                         f"{traj.t[0] + tau[i]:.6g} s ({inverse.describe(sol.status[i])}): track at a smaller dt")
    q = np.asarray(sol.q, dtype=float)
    q = q + TAU * np.round((spline0(g) - q) / TAU)         # unwrapped joints: next to the samples' values
    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    k = np.concatenate([[0], np.flatnonzero(step > 1e-12 * step.sum()) + 1])
    k[-1] = q.shape[0] - 1
    breaks = np.unique(np.searchsorted(k, GRID_REFINE * b0))  # the stop points among the kept (all move)
    q, tau, phi = q[k], tau[k], phi[k]
    sigma = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    tp = _toppra()
    return JointPathSamples(sigma, tau, phi, q,
                            Pieces(sigma, breaks, lambda lo, hi: tp.SplineInterpolator(*_knots(sigma[lo:hi + 1],
                                                                                               q[lo:hi + 1]))),
                            breaks)


def _batched_torque_constraint(tp):
    base = tp.constraint.JointTorqueConstraint

    class BatchedTorqueConstraint(base):
        """toppra's ``JointTorqueConstraint`` with its coefficients from three batched inverse-dynamics calls."""

        def __init__(self, arm, tau_lim):
            super().__init__(lambda q, qd, qdd: inverse_dynamics(arm, q, qd, qdd), tau_lim,
                             np.zeros(len(tau_lim)), tp.constraint.DiscretizationType.Collocation)
            self.arm = arm

        def compute_constraint_params(self, path, gridpoints):
            p, ps, pss = path.eval(gridpoints), path.evald(gridpoints), path.evaldd(gridpoints)
            dof = path.dof
            zero = np.zeros_like(p)
            c = inverse_dynamics(self.arm, p, zero, zero)
            a = inverse_dynamics(self.arm, p, zero, ps) - c
            b = inverse_dynamics(self.arm, p, ps, pss) - c
            F = np.vstack([np.eye(dof), -np.eye(dof)])
            g = np.concatenate([self.tau_lim[:, 1], -self.tau_lim[:, 0]])
            return a, b, c, F, g, None, None

    return BatchedTorqueConstraint


class _Weighted:
    """A toppra constraint tightened per gridpoint: at gridpoint i its bound is ``w[i]`` times the limit.

    (a, b, c) of the canonical linear form ``F (a u + b x + c) <= g`` are divided by ``w[i]``, a bound on
    ``x = sd^2`` from a speed limit multiplied by ``w[i]^2``. ``memo`` (a dict, optional) keeps the base
    constraint's parameters per path and grid for the next round (they do not change with the weights).
    """

    def __init__(self, base, w, memo=None):
        self.base, self.w, self.memo = base, w, memo

    def __getattr__(self, name):
        return getattr(self.base, name)

    def compute_constraint_params(self, path, gridpoints):
        key = (id(self.base), id(path), np.asarray(gridpoints).tobytes())
        if self.memo is None or key not in self.memo:
            got = self.base.compute_constraint_params(path, gridpoints)
            if self.memo is None:
                a, b, c, F, g, ubound, xbound = got
            else:
                self.memo[key] = got
        if self.memo is not None:
            a, b, c, F, g, ubound, xbound = self.memo[key]
        w = self.w
        if a is not None:
            a, b, c = a / w[:, None], b / w[:, None], c / w[:, None]
        if xbound is not None:
            xbound = np.array(xbound, dtype=float)
            xbound[:, 1] *= w * w
        return a, b, c, F, g, ubound, xbound


def toppra_constraints(arm, speed, accel, torque=None, batched=True):
    """toppra's joint velocity, acceleration and (``torque`` (nj,) N m, not None) torque constraints, a list.

    ``speed``, ``accel`` (nj,) (inf: none); the torque constraint uses redkin's inverse
    dynamics of ``arm`` (``batched=False``: toppra's own ``JointTorqueConstraint`` with a
    per-gridpoint callable, the reference the tests compare with). They do not depend on the
    path: :func:`retime` builds them once for every piece and round (toppra formats its
    arrays for its log on construction, ~10 ms each).
    """
    tp = _toppra()
    big = 1e9                                                  # toppra wants finite bounds: "no limit"
    v = np.where(np.isfinite(speed), speed, big)
    a = np.where(np.isfinite(accel), accel, big)
    cons = [tp.constraint.JointVelocityConstraint(np.column_stack([-v, v])),
            tp.constraint.JointAccelerationConstraint(np.column_stack([-a, a]),
                                                      tp.constraint.DiscretizationType.Interpolation)]
    if torque is not None:
        tl = np.where(np.isfinite(torque), torque, big)
        lim = np.column_stack([-tl, tl])
        if batched:
            cons.append(_batched_torque_constraint(tp)(arm, lim))
        else:
            cons.append(tp.constraint.JointTorqueConstraint(
                lambda q, qd, qdd: inverse_dynamics(arm, q, qd, qdd), lim, np.zeros(len(tl)),
                tp.constraint.DiscretizationType.Collocation))
    return cons


@functools.lru_cache(maxsize=16)
def _shared_constraints(arm, speed, accel, torque):
    """:func:`toppra_constraints` of limit tuples, kept for the next call with the same arm and limits: toppra
    formats every limit array for its log when a constraint is built (~25 ms for the three), and nothing in a
    constraint changes with the path (the per-gridpoint tightening wraps it, :class:`_Weighted`)."""
    return tuple(toppra_constraints(arm, np.array(speed), np.array(accel), None if torque is None else np.array(torque)))


def toppra_instance(arm, path, gridpoints, speed, accel, torque=None, batched=True, weights=None, constraints=None,
                    memo=None):
    """A ``toppra.algorithm.TOPPRA`` problem on ``path`` (a toppra geometric path) under per-joint limits.

    The constraints are :func:`toppra_constraints` of the limits (or ``constraints``, built by it
    already). ``weights``: {"speed"|"accel"|"torque": (K,)} per-gridpoint fractions of the limits
    (default 1); ``memo``: a dict keeping the constraints' parameters on this path and grid for the next
    instance (:class:`_Weighted`).
    """
    tp = _toppra()
    cons = toppra_constraints(arm, speed, accel, torque, batched) if constraints is None else list(constraints)
    if weights:
        cons = [c if weights.get(k) is None else _Weighted(c, weights[k], memo)
                for k, c in zip(("speed", "accel", "torque"), cons)]
    return tp.algorithm.TOPPRA(cons, path, gridpoints=gridpoints, solver_wrapper="seidel")


def _clock(gridpoints, sd, rest=1.0):
    """Knot times (N+1,) s of constant path acceleration between gridpoints with path velocities sd (N+1,).

    ``rest``: the factor on an interval from or to rest (one of its sd 0): 1.5 for a jerk-limited clock, whose
    path acceleration is 0 at rest (s ~ t^3: the interval takes 3 ds / sd, not 2 ds / sd)."""
    ds = np.diff(gridpoints)
    v = sd[:-1] + sd[1:]
    f = np.where((sd[:-1] > 0) & (sd[1:] > 0), 1.0, rest)
    with np.errstate(divide="ignore"):
        dt = np.where(v > 0, 2.0 * f * ds / v, np.inf)
    return np.concatenate([[0.0], np.cumsum(dt)])


@serial.register
@dataclass(frozen=True, eq=False)
class Retimed(PathFn):
    """A path function at a new clock: ``fn(start + tau(s(t)))``, ``s`` of constant acceleration between knots.

    ``fn`` the original path's function and ``start`` its first time (s); ``t``, ``s``,
    ``sd`` (K,) the knots' times (s, new clock), path parameters (the joint-space arc
    length, rad) and path velocities (rad/s); ``k`` >= 1 the uniform slow-down applied after
    (the duration a whole number of steps); ``sigma``, ``tau`` (M,) the arc length at the
    original samples and their original times from ``start`` (s): ``tau(s)`` is their
    not-a-knot cubic spline (PCHIP where that is not increasing at a sample), one per piece between the
    ``breaks`` (indices into ``sigma``: the stop points, :func:`stop_points`; none: one piece); ``window``
    (s, 0 = none) the moving average of each piece's clock that bounds its jerk (:meth:`s_of`); ``warp``
    (M,) or None the local slow-down kappa > 0 of that clock on M equally spaced times (:meth:`s_of`);
    ``sdd`` (K,) or None the knots' path accelerations (rad/s^2): given, ``s(t)`` between knots is the quintic
    Hermite polynomial through (s, sd, sdd) at both (continuous acceleration: the jerk LP's clock,
    :func:`retime_jerk.clock_knots`) instead of constant path acceleration; the knots then need not be
    ``sigma``'s (``breaks`` index ``sigma`` only, ``window`` 0).
    """

    fn: object
    start: float
    t: np.ndarray
    s: np.ndarray
    sd: np.ndarray
    k: float = 1.0
    sigma: np.ndarray | None = None
    tau: np.ndarray | None = None
    breaks: tuple = ()
    window: float = 0.0
    warp: np.ndarray | None = None
    sdd: np.ndarray | None = None

    def __post_init__(self):
        for name in ("t", "s", "sd", "sigma", "tau", "warp", "sdd"):
            if getattr(self, name) is None:
                continue
            a = np.array(getattr(self, name), dtype=float)
            a.flags.writeable = False
            object.__setattr__(self, name, a)
        object.__setattr__(self, "breaks", tuple(int(i) for i in self.breaks))
        object.__setattr__(self, "k", float(self.k))
        object.__setattr__(self, "start", float(self.start))
        object.__setattr__(self, "window", float(self.window))

    @functools.cached_property
    def _quintic(self):
        """The quintic Hermite clock through the knots' (s, sd, sdd), its derivatives and antiderivative (scipy
        PPoly; the coefficients in closed form, as ``BPoly.from_derivatives`` builds them one interval at a time)."""
        from scipy.interpolate import PPoly
        h = np.diff(self.t)
        p0, v0, a0 = self.s[:-1], self.sd[:-1] * h, self.sdd[:-1] * h * h
        p1, v1, a1 = self.s[1:], self.sd[1:] * h, self.sdd[1:] * h * h
        d = p1 - p0
        c5 = 6 * d - 3 * (v0 + v1) + 0.5 * (a1 - a0)
        c4 = -15 * d + 8 * v0 + 7 * v1 + 1.5 * a0 - a1
        c3 = 10 * d - 6 * v0 - 4 * v1 - 1.5 * a0 + 0.5 * a1
        c = np.array([c5 / h ** 5, c4 / h ** 4, c3 / h ** 3, 0.5 * a0 / h ** 2, v0 / h, p0])
        P = PPoly(c, self.t)
        return P, P.derivative(), P.derivative(2), P.antiderivative()

    def _raw(self, u):
        """The knots' clock at times ``u``: ``(s, sd, sdd, S)``, ``S`` = int_0^u s; constant path acceleration
        between knots, or (``sdd`` given) the quintic Hermite polynomial through (s, sd, sdd) at the knots."""
        if self.sdd is not None:
            P, Pd, Pdd, PS = self._quintic
            u = np.clip(u, self.t[0], self.t[-1])
            return np.clip(P(u), self.s[0], self.s[-1]), np.maximum(Pd(u), 0.0), Pdd(u), PS(u)
        i = np.clip(np.searchsorted(self.t, u, side="right") - 1, 0, self.t.size - 2)
        tau = u - self.t[i]
        h = np.diff(self.t)
        acc = np.diff(self.sd) / h
        S_k = np.concatenate([[0.0], np.cumsum(self.s[:-1] * h + self.sd[:-1] * h * h / 2 + acc * h ** 3 / 6)])
        sdd = acc[i]
        s = self.s[i] + self.sd[i] * tau + 0.5 * sdd * tau * tau
        S = S_k[i] + self.s[i] * tau + self.sd[i] * tau * tau / 2 + sdd * tau ** 3 / 6
        return np.clip(np.minimum(s, self.s[i + 1]), self.s[0], self.s[-1]), np.maximum(self.sd[i] + sdd * tau, 0.0), \
            sdd, S

    def s_of(self, t):
        """``(s, ds/dt, d2s/dt2)`` at new times ``t`` (s), each of t's shape: the path parameter (joint-space
        arc length, rad) and its rates (rad/s, rad/s^2).

        With a ``window`` w > 0 s (a jerk limit), each piece's clock (from rest to rest between the stop points,
        where ``sd = 0``) is its moving average over w: ``s~(r) = (1/w) int_{r-w}^{r} s(u) du`` with s held at the
        piece's ends outside it, so ``s~' = (s(r) - s(r - w)) / w``, ``s~'' = (s'(r) - s'(r - w)) / w`` is
        continuous and ``|s~^(3)| <= 2 max|s''| / w``; each piece lasts w longer.

        With a ``warp`` kappa (M,) > 0 (the local slow-down, on M equally spaced times over the smoothed clock's
        length U), that clock ``s~(r)`` runs at ``dr/dt' = 1 / kappa(r)`` (kappa the C2 cubic spline of the
        values): ``t'(r) = int_0^r kappa``, ``ds/dt' = s~' / kappa``, ``d2s/dt'^2 = s~'' / kappa^2 - s~' kappa' /
        kappa^3``; then ``t = k t'``.
        """
        u = np.asarray(t, dtype=float) / self.k
        if self.warp is None:
            s, sd, sdd = self._smoothed(u)
            return s, sd / self.k, sdd / self.k ** 2
        kap, T = self._warp_fns
        r = self._unwarp(u)
        s, sd, sdd = self._smoothed(r)
        kv, kd = kap(r), kap(r, 1)
        return s, sd / (kv * self.k), (sdd / kv ** 2 - sd * kd / kv ** 3) / self.k ** 2

    @property
    def smoothed_duration(self):
        """The smoothed clock's length U (s): the knots' times plus one window per piece."""
        return float(self.t[-1]) + self.window * (len(self.breaks) + 1)

    @functools.cached_property
    def _warp_fns(self):
        """(kappa, t'): the warp's cubic spline over the smoothed clock and its antiderivative (scipy PPoly)."""
        from scipy.interpolate import CubicSpline
        r = np.linspace(0.0, self.smoothed_duration, self.warp.size)
        kap = CubicSpline(r, self.warp)
        return kap, kap.antiderivative()

    def _unwarp(self, tw):
        """The smoothed clock r (s) at warped times ``tw`` (s): t'(r) = tw, by interpolation and Newton steps."""
        kap, T = self._warp_fns
        U = self.smoothed_duration
        rg = np.linspace(0.0, U, 8 * self.warp.size)
        tg = T(rg)
        tw = np.clip(tw, 0.0, tg[-1])
        r = np.interp(tw, tg, rg)
        for _ in range(3):
            r = np.clip(r - (T(r) - tw) / kap(r), 0.0, U)
        return r

    def _smoothed(self, u):
        """The (windowed) knots' clock at times u (s), k = 1 and no warp: ``(s, sd, sdd)``."""
        w = self.window
        if w <= 0.0:
            s, sd, sdd, _ = self._raw(np.clip(u, 0.0, self.t[-1]))
            return s, sd, sdd
        stops = np.asarray([0, *self.breaks, self.t.size - 1])
        A, B = self.t[stops[:-1]], self.t[stops[1:]]           # each piece's span on the knots' clock
        start = A + w * np.arange(A.size)                       # and where it starts on the smoothed clock
        p = np.clip(np.searchsorted(start, u, side="right") - 1, 0, A.size - 1)
        hi = A[p] + np.clip(u - start[p], 0.0, B[p] - A[p] + w)
        lo = hi - w
        a, b = np.clip(hi, A[p], B[p]), np.clip(lo, A[p], B[p])
        sa, sda, sdda, Sa = self._raw(a)
        sb, sdb, sddb, Sb = self._raw(b)
        s = ((Sa + sa * (hi - a)) - (Sb + sb * (lo - b))) / w   # s held at the ends: sd = 0 there
        return np.clip(s, self.s[0], self.s[-1]), np.maximum(sa - sb, 0.0) / w, (sda - sdb) / w

    @property
    def duration(self):
        """The clock's length (s): the smoothed clock's U (warped: ``t'(U)``), times k."""
        U = self.smoothed_duration
        return self.k * (U if self.warp is None else float(self._warp_fns[1](U)))

    @functools.cached_property
    def _original_time(self):
        b = [0, *self.breaks, self.sigma.size - 1]
        return Pieces(self.sigma, b, lambda lo, hi: _time_spline(self.sigma[lo:hi + 1], self.tau[lo:hi + 1]))

    def original_time(self, s):
        """The original time (s, from ``start``) at path parameters ``s`` (rad)."""
        return self._original_time(np.clip(s, self.sigma[0], self.sigma[-1]))

    def __call__(self, t):
        return self.fn(self.start + self.original_time(self.s_of(t)[0]))


def _spread(g, r):
    """``g`` (M,) spread over ``r`` nodes either side: a running max, then a running mean (both of width
    2 r + 1); the result is >= g at every node and has no jump."""
    from scipy.ndimage import maximum_filter1d, uniform_filter1d
    return uniform_filter1d(maximum_filter1d(g, 2 * r + 1, mode="nearest"), 2 * r + 1, mode="nearest")


def _warp_pass(base, dt, sample, window=None):
    """The local slow-down of a windowed clock ``base`` (:class:`Retimed`, k = 1, no warp) under a jerk limit.

    ``kappa`` (:attr:`Retimed.warp`, on :data:`WARP_NODES_PER_WINDOW` nodes per window) starts at 1. Each round
    samples the clock (``sample(fn, steps)``: the limit ratios per kind on the written samples) and takes, at
    each node, the largest slow-down its nearest samples need (the ratio^(1/3) for the jerk, ^(1/2) for
    acceleration and torque, ^1 for speed; 0.2 % more), spread over :data:`WARP_SPREAD` nodes either side
    (:func:`_spread`). While a sample exceeds a limit, kappa is multiplied by that slow-down where it is > 1
    (the clock slows where it must and nowhere else); once every sample meets every limit, kappa is multiplied
    by its square root everywhere (at least :data:`WARP_FLOOR`: it speeds up where there is room) and the slowing repeated, at most
    :data:`WARP_RELAX` times. Returns ``(fn, samples, rounds)``: the shortest clock that met every limit, or None
    if none did in :data:`WARP_ROUNDS` rounds. ``window`` (s, default ``base.window``) sets the nodes' spacing
    (given for the jerk LP's clock, which has no window).
    """
    U = base.smoothed_duration
    M = max(8, math.ceil(WARP_NODES_PER_WINDOW * U / (base.window if window is None else window))) + 1
    h = U / (M - 1)
    kappa = np.ones(M)
    best, relaxed = None, 0
    for rounds in range(WARP_ROUNDS):
        fn = dataclasses.replace(base, warp=kappa)
        D = fn.duration
        steps = max(2, math.ceil(D / dt - 1e-9))
        fn = dataclasses.replace(fn, k=steps * dt / D)
        out = sample(fn, steps)
        need = np.zeros(out["t_new"].size)
        for kind, r in out["ratio"].items():
            need = np.maximum(need, np.nan_to_num(r, nan=1.0) ** _POWER.get(kind, 0.5))
        g = np.zeros(M)
        node = np.clip(np.rint(fn._unwarp(out["t_new"] / fn.k) / h).astype(int), 0, M - 1)
        np.maximum.at(g, node, 1.002 * need)
        f = _spread(np.where(g > 0, g, 1.0), WARP_SPREAD)
        if np.all(need <= 1.0 + _SLACK):
            if best is None or out["t_new"][-1] < best[1]["t_new"][-1]:
                best = (fn, out)
            relaxed += 1
            if relaxed > WARP_RELAX:
                break
            kappa = np.maximum(kappa * np.sqrt(f), WARP_FLOOR)
        else:
            kappa = kappa * np.maximum(f, 1.0)
    return None if best is None else (*best, rounds + 1)


def _jerk_rounds(arm, spline, grid, breaks, sd, speed, accel, torque, jerk, dt, sample, clock):
    """The jerk LP's timing (:mod:`redkin.planning.retime_jerk`), checked on the written samples.

    Each piece between stop points (rest to rest) on TOPP-RA's gridpoints ``grid`` (at least
    :data:`LP_MIN_INTERVALS` intervals a piece) gets :func:`retime_jerk.jerk_profile` from TOPP-RA's ``sd``
    within :data:`LP_MARGIN` of every limit; ``clock(g, sd, sdd, t)`` makes the :class:`Retimed` of its knots
    (:func:`retime_jerk.clock_knots`), rounded up to whole steps dt, and ``sample`` writes it. Where a written
    sample exceeds a limit, every limit is tightened by its excess at the gridpoints around it (hand-written, as
    for TOPP-RA, tapered back to 1 over :data:`LP_TAPER` more gridpoints on either side: a step in the limits
    kinks the next profile at the step, where fine samples see the jerk again) and those pieces are solved again
    from their last profile, at most :data:`LP_ROUNDS` times (fewer where the largest excess has not shrunk for
    two rounds, or where at the pace of its last shrinking it would outlast the rounds: where the LP's
    discretisation misses what the samples see). Returns ``((fn, samples), info)``, or ``(None, info)`` if the
    samples still exceed; ``info["best"]`` is then the clock (k = 1) whose samples exceeded least.
    """
    g, b = retime_jerk.refine(grid, breaks, LP_MIN_INTERVALS)
    x = np.interp(g, grid, sd * sd)
    fns = list(spline.fns)
    coef = {}
    w = np.full(g.size, LP_MARGIN)
    sd_g = np.sqrt(x)
    done = {}
    info = {"rounds": 0, "iterations": 0}
    least = (math.inf, 0)                                      # the smallest largest excess so far, its round
    for rnd in range(LP_ROUNDS):
        for p, (lo, hi) in enumerate(zip(b[:-1], b[1:])):
            part = slice(int(lo), int(hi) + 1)
            key = (p, w[part].tobytes())
            if key in done:
                continue
            if p not in coef:
                coef[p] = retime_jerk.path_coefficients(arm, fns[p], g[part], torque), {}
            (d1, d2, d3, rows), cache = coef[p]
            wp = w[part][:, None]
            rows = [(A, B, C, lim * wp) for (A, B, C), lim in zip(rows, (accel, torque))]
            got = retime_jerk.jerk_profile(g[part], sd_g[part], d1, d2, d3, rows, speed * LP_MARGIN, jerk * wp,
                                           cache)
            sd_g[part] = got.sd
            done[key] = True
            info["iterations"] += got.iterations
        knots, sdd = retime_jerk.clock_knots(g, sd_g, b)
        raw = clock(g, sd_g, sdd, knots)
        D = raw.duration
        steps = max(2, math.ceil(D / dt - 1e-9))
        fn = dataclasses.replace(raw, k=steps * dt / D)
        out = sample(fn, steps)
        info["rounds"] = rnd + 1
        info["lp_duration"] = float(D)
        bad = np.zeros(out["s_new"].size)
        for r in out["ratio"].values():
            bad = np.maximum(bad, r)
        if np.all(bad <= 1.0 + _SLACK):
            return (fn, out), info
        e = float(bad.max()) - 1.0
        if e < least[0]:
            if rnd and e / max(least[0] - e, 1e-300) > LP_ROUNDS - 1 - rnd:
                info["best"] = raw
                break                                          # at this pace the excess outlasts the rounds
            least = (e, rnd)
            info["best"] = raw
        elif rnd - least[1] >= 2:                              # not converging: the largest excess stays
            break
        w = w * _tightening(g, out["s_new"], bad, 0.99, taper=LP_TAPER)
    return None, info


def _tightening(grid, s_new, ratio, keep, taper=0):
    """Per-gridpoint factors (K,) <= 1 of a limit: ``keep / ratio`` at the gridpoints around (three on either
    side) each written sample (path parameter ``s_new``) whose ``ratio`` (|value| / limit) exceeds 1, back to 1
    linearly over ``taper`` more gridpoints on either side (0: a step)."""
    f = np.ones(grid.size)
    ramp = 1.0 - np.arange(1, taper + 1) / (taper + 1)       # the share of the cut on the taper's gridpoints
    for j in np.flatnonzero(ratio > 1.0 + _SLACK):
        i = int(np.searchsorted(grid, s_new[j]))
        idx = slice(max(i - 3, 0), min(i + 3, grid.size))
        cut = 1.0 - keep / ratio[j]
        f[idx] = np.minimum(f[idx], 1.0 - cut)
        for k, share in enumerate(ramp):
            for m in (i - 4 - k, i + 3 + k):
                if 0 <= m < grid.size:
                    f[m] = min(f[m], 1.0 - share * cut)
    return f


def _check(arm, q, qd, qdd, speed, accel, torque):
    """Ratio of |value| to its limit per kind, the largest over the joints, per sample: {kind: (N,)}."""
    out = {"speed": np.max(np.abs(qd) / speed, axis=-1), "accel": np.max(np.abs(qdd) / accel, axis=-1)}
    if torque is not None:
        out["torque"] = np.max(np.abs(inverse_dynamics(arm, q, qd, qdd)) / torque, axis=-1)
    return out


def retime(traj, speed=None, accel=None, torque=True, jerk=None, dt=None):
    """The same geometric path as ``traj`` at the fastest timing within joint speed, acceleration and torque limits.

    Parameters
    ----------
    traj : Trajectory
        Every sample valid (one branch, no gap).
    speed : float or (1 + n,), optional
        rad/s per joint; default ``arm.speed_limits``.
    accel : float or (1 + n,), optional
        rad/s^2 per joint; default ``arm.accel_limits`` (the presets: 0.8 rad/s^2,
        :data:`redkin.models.presets.LWA_ACCEL_LIMIT`).
    torque : bool or (1 + n,)
        True (default): ``|tau| <= arm.torque_limits`` with the arm's inverse dynamics;
        False: no torque constraint; an array: those limits (N m).
    jerk : float or (1 + n,), optional
        rad/s^3 per joint (None: no jerk limit). TOPP-RA is second order: with a jerk limit the
        timing is the jerk LP's (:mod:`redkin.planning.retime_jerk`, sequential linear programming on the
        gridpoints, its limits tightened around written samples that exceed, ``method`` "toppra+jerk-lp"), or
        where that does not converge its best clock slowed down locally ("toppra+jerk-lp-warp", :func:`_warp_pass`),
        failing that the former windowed and warped clock ("toppra+jerk-warp"); either way the third finite differences of the written q are within it (every
        other limit checked again). Optimal for the LP's conservative discretisation, not the continuous
        problem: measured 1.09x the jerk-free optimum (a lower bound) on eq. (44) and 1.43x on eq. (43)
        (manipulability, 2 rad/s^3, the presets' limits).
    dt : float, optional
        Sample step (s) of the result; default ``traj.dt``. The duration is a whole
        number of steps.

    Returns
    -------
    Trajectory
        Starts and ends at rest (``qd = 0`` at both ends) on the same branch, policy
        and eps (phi) path; ``p`` on the original path (<= :data:`PATH_TOL` m);
        ``path`` a :class:`Retimed` of the original; ``params["retime"]``:
        ``duration`` and ``original_duration`` (s), ``ratio`` (new / original),
        ``optimal_duration`` (toppra's, s), the ``limits`` used, ``scales`` (the
        smallest fraction of each kind of limit at a gridpoint, 1 = not tightened),
        ``gridpoints``, ``rounds`` (TOPP-RA runs), ``peak`` (largest |value| / limit per kind on
        the written samples, all <= 1), ``path_error`` (m), ``method``, ``stops`` (stop points),
        ``jerk_free_duration`` (s, the duration without the jerk limit), ``window`` (s), ``warp_max``
        (the largest local slow-down kappa, 1 = none); with the jerk LP also ``lp_rounds`` (LP solves of the
        tightening rounds) and ``lp_iterations`` (LPs solved).

    Raises
    ------
    ValueError
        An invalid sample, a bad limit, or no timing within the limits
        (e.g. gravity alone exceeds a torque limit somewhere on the path).

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> tr = powercube().track(paths.eq43(), 0.01, "manipulability")
    >>> fast = retime(tr)
    >>> r = fast.params["retime"]
    >>> r["original_duration"], r["duration"] > 3.0, max(r["peak"].values()) <= 1.0
    (3.0, True, True)
    >>> float(abs(fast.qd[[0, -1]]).max())
    0.0
    """
    arm = traj.arm
    dt = traj.dt if dt is None else positive(dt, "dt")
    v, a, tq = retime_limits(traj, speed, accel, torque)
    jk = None if jerk is None else _limit(jerk, np.inf, "jerk", v.size, "rad/s^3")
    jp = joint_path(traj)
    s, tau, spline = jp.sigma, jp.tau, jp.spline
    if not (np.isfinite(v).any() or np.isfinite(a).any() or (tq is not None and np.isfinite(tq).any())):
        raise ValueError("nothing limits the timing: give speed=, accel= or torque limits")
    if tq is not None:
        g = inverse_dynamics(arm, traj.q, np.zeros_like(traj.q), np.zeros_like(traj.q))
        over = np.abs(g) > tq
        if over.any():
            i, j = np.argwhere(over)[0]
            raise ValueError(f"no timing is within the torque limits: at rest at t = {traj.t[i]:.6g} s gravity "
                             f"alone needs {abs(g[i, j]):.4g} N m on q{j + 1} > {tq[j]:.4g} N m")
    # the eps (phi) path: splines of the original link angles (one per piece), continuous (unwrapped) already
    br = jp.breaks
    phi_spline = _spline_pieces(s, jp.phi, br) if jp.phi.shape[1] else (lambda x: np.zeros((np.size(x), 0)))
    n_branch = inverse.branch_index(traj.branch)
    grid = s
    weights = {k: np.ones(grid.size) for k in ("speed", "accel", "torque")}
    def sample(fn, steps):
        """The retimed samples of clock ``fn`` at ``steps`` steps: IK on the path, written rates, limit ratios."""
        t_new = dt * np.arange(steps + 1)
        s_new, sd_new, sdd_new = fn.s_of(t_new)
        s_new[-1], sd_new[[0, -1]] = s[-1], 0.0
        t_orig = fn.original_time(s_new)
        P = traj.path(traj.path.start + t_orig)
        phi = phi_spline(s_new)
        sol = ik_all_n(arm, P, phi, branch=n_branch)
        q = np.asarray(sol.q, dtype=float)
        if not np.all(sol.ok):
            i = int(np.flatnonzero(~np.asarray(sol.ok))[0])
            raise ValueError(f"the retimed path leaves the arm's joint limits at t = {t_orig[i]:.6g} s "
                             f"({inverse.describe(sol.status[i])})")
        q_ref = spline(s_new)                                  # unwrapped joints: next to the spline's value
        q = q + TAU * np.round((q_ref - q) / TAU)
        # the written rates: the path's (q' sd, q' sdd + q'' sd^2), zero at both ends; the limits are checked on
        # them and on the finite differences of the written q (what a controller differentiating q sees)
        dq, ddq = spline(s_new, 1), spline(s_new, 2)
        qd = dq * sd_new[:, None]
        qdd = dq * sdd_new[:, None] + ddq * (sd_new ** 2)[:, None]
        ok = np.ones(t_new.size, dtype=bool)
        fd = finite_difference(q, t_new, ok)
        fdd = finite_difference(fd, t_new, ok)
        ratio = {k: np.maximum(x, y) for (k, x), y in zip(_check(arm, q, qd, qdd, v, a, tq).items(),
                                                          _check(arm, q, fd, fdd, v, a, tq).values())}
        if jerk is not None:
            ratio["jerk"] = np.max(np.abs(finite_difference(fdd, t_new, ok)) / jk, axis=-1)
        return dict(t_new=t_new, s_new=s_new, t_orig=t_orig, P=P, phi=phi, sol=sol, q=q, qd=qd, qdd=qdd,
                    ratio=ratio, peak={k: float(r.max()) for k, r in ratio.items()})

    cons = _shared_constraints(arm, tuple(v.tolist()), tuple(a.tolist()), None if tq is None else tuple(tq.tolist()))
    solved = {}                                                # a piece's path velocities by its weights
    params = {}                                                # the constraints' parameters per piece
    for rounds in range(MAX_ROUNDS):
        # TOPP-RA on each piece between stop points, from rest to rest (the path is not C1 at a stop point); a
        # piece whose limits were not tightened since its last run keeps its result
        sd = np.zeros(grid.size)
        for piece, lo, hi in zip(spline.fns, br[:-1], br[1:]):
            part = slice(lo, hi + 1)
            key = (int(lo),) + tuple(weights[k][part].tobytes() for k in sorted(weights))
            if key in solved:
                sd[part] = solved[key]
                continue
            inst = toppra_instance(arm, piece, grid[part], v, a, tq, weights={k: w[part] for k, w in weights.items()},
                                   constraints=cons, memo=params)
            sdd_vec, sd_vec, _v, *_ = inst.compute_parameterization(0.0, 0.0)
            if sd_vec is None or not np.all(np.isfinite(sd_vec)):
                raise ValueError("no timing of this path is within the limits (TOPP-RA found the path "
                                 f"uncontrollable between s = {grid[lo]:.4g} and {grid[hi]:.4g} rad): loosen the "
                                 "limits or change the path")
            sd[part] = solved[key] = np.maximum(sd_vec, 0.0)
        knots = _clock(grid, sd)
        t_opt = float(knots[-1])
        steps = max(2, math.ceil(t_opt / dt - 1e-9))
        fn = Retimed(traj.path.fn, traj.path.start, knots, grid, sd, steps * dt / t_opt, s, tau, tuple(br[1:-1]))
        out = sample(fn, steps)
        ratio, peak = out["ratio"], out["peak"]
        if all(r <= 1.0 + _SLACK for k, r in peak.items() if k != "jerk"):
            break
        # TOPP-RA holds the limits at its gridpoints only: tighten them at the gridpoints around each sample
        # that exceeds (two on either side), by its excess
        for kind, r in ratio.items():
            if kind != "jerk":
                weights[kind] = weights[kind] * _tightening(grid, out["s_new"], r, 0.995)
    else:
        raise ValueError(f"the retimed samples still exceed the limits after {MAX_ROUNDS} rounds: "
                         + ", ".join(f"{k} {100 * (r - 1):.3g}% over" for k, r in peak.items() if r > 1))
    t_free = float(out["t_new"][-1])                           # the duration without a jerk limit
    if jerk is not None:
        # the jerk LP (sequential linear programming on a grid, retime_jerk), its clock checked on the written
        # samples and its limits tightened around those that exceed (and the LP solved again) until every
        # sample meets every limit
        best, lp = _jerk_rounds(arm, spline, grid, br, sd, v, a, tq, jk, dt, sample,
                                lambda g, sd_g, sdd_g, knots_g: Retimed(traj.path.fn, traj.path.start, knots_g, g,
                                                                        sd_g, 1.0, s, tau, tuple(br[1:-1]),
                                                                        sdd=sdd_g))
        method, extra = "toppra+jerk-lp", {}
        if best is not None:
            rounds += lp["rounds"]
            extra = {"lp_rounds": lp["rounds"], "lp_iterations": lp["iterations"]}
        else:
            w0 = float(np.max(2.0 * np.max(np.abs(out["qdd"]), axis=0) / jk))
            # the LP's clock with the least excess, slowed down locally where its samples exceed
            got = _warp_pass(lp["best"], dt, sample, w0 * JERK_WINDOWS[0]) if "best" in lp else None
            if got is not None:
                method, best = "toppra+jerk-lp-warp", got[:2]
                rounds += lp["rounds"] + got[2]
                extra = {"lp_rounds": lp["rounds"], "lp_iterations": lp["iterations"]}
        if best is None:                                       # the former pass: a windowed clock, warped
            method = "toppra+jerk-warp"
            for w in w0 * np.asarray(JERK_WINDOWS):        # the shortest of a few windows
                base = Retimed(traj.path.fn, traj.path.start, knots, grid, sd, 1.0, s, tau, tuple(br[1:-1]), w)
                got = _warp_pass(base, dt, sample)
                if got is None:
                    continue
                rounds += got[2]
                if best is None or got[1]["t_new"][-1] < best[1]["t_new"][-1]:
                    best = got
        if best is None:
            raise ValueError(f"no jerk-limited timing met the limits after {WARP_ROUNDS} rounds")
        fn, out = best[:2]
        ratio, peak = out["ratio"], out["peak"]
    T = float(out["t_new"][-1])
    t_new, t_orig, P, phi, sol, q, qd, qdd = (out[k] for k in ("t_new", "t_orig", "P", "phi", "sol", "q", "qd", "qdd"))
    steps = t_new.size - 1
    err = float(np.max(np.linalg.norm(forward.position(arm, q) - P, axis=-1)))
    if not err <= PATH_TOL:
        raise ValueError(f"the retimed end point is {err:.3g} m from the path (tolerance {PATH_TOL:g} m)")
    eps = phi[:, -1] if phi.shape[1] else q[:, 1:].sum(axis=1)
    path = Path(fn, T, 0.0, traj.path.name)
    jumps = tuple(sorted({int(np.clip(np.searchsorted(t_orig, traj.t[i] - traj.t[0]), 1, steps))
                          for i in traj.jumps}))
    lim = {"speed": [float(x) if math.isfinite(x) else None for x in v],
           "accel": [float(x) if math.isfinite(x) else None for x in a],
           "torque": None if tq is None else [float(x) for x in tq],
           "jerk": None if jk is None else [float(x) if math.isfinite(x) else None for x in jk]}
    info = {"duration": float(T), "original_duration": float(traj.t[-1] - traj.t[0]),
            "ratio": float(T / (traj.t[-1] - traj.t[0])), "optimal_duration": t_opt, "limits": lim,
            "scales": {k: float(w.min()) for k, w in weights.items()}, "gridpoints": int(grid.size),
            "rounds": rounds + 1, "peak": peak,
            "path_error": err, "method": "toppra" if jk is None else method,
            "jerk_free_duration": t_free, "window": float(fn.window), "stops": len(br) - 2,
            "warp_max": 1.0 if fn.warp is None else float(fn.warp.max())}
    if jk is not None:
        info.update(extra)
    params = dict(traj.params, retime=info, rest=True)
    policy = traj.policy
    rate = getattr(policy, "eps_rate", None)
    if rate is not None and math.isfinite(rate) and dataclasses.is_dataclass(policy):
        # eps keeps its path but not its clock: the rate bound of the continuity check scales with the speed-up
        fastest = float(np.max(np.gradient(t_orig, t_new)))
        if fastest > 1.0 and "eps_rate" in {f.name for f in dataclasses.fields(policy)}:
            policy = dataclasses.replace(policy, eps_rate=rate * fastest)
            params["eps_rate"] = float(rate * fastest)
    M = forward.manipulability(arm, q)
    ok = np.ones(t_new.size, dtype=bool)
    status = np.asarray(sol.status).astype(np.uint8) if q.shape[-1] == 4 else np.zeros(t_new.size, np.uint8)
    return type(traj)(t=t_new, p=P, q=q, eps=eps, qd=qd, qdd=qdd, valid=ok, status=status, manipulability=M,
                       jumps=jumps, arm=arm, path=path, policy=policy, branch=traj.branch, dt=dt, info=params,
                       phi=None if q.shape[-1] == 4 else phi)

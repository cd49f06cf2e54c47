"""Closed-loop simulation of a tracked trajectory in MuJoCo: PD or computed-torque control (paper §4's "PD").

:func:`simulate` runs a :class:`redkin.planning.Trajectory` on the arm's MJCF
(:func:`redkin.sim.mjcf.to_mjcf`, the same parameters as :mod:`redkin.dynamics`)
with torque motors saturating at the arm's torque limits. Pinocchio's split:
:class:`SimModel` is the static part (the MuJoCo model of the *true* arm, payload
included, and the controller's :class:`redkin.dynamics.DynamicsModel` of the
arm the trajectory was planned for, which knows no payload); the mutable state
is MuJoCo's ``MjData``, made per run.

Controllers, at ``rate`` Hz (zero-order hold between updates), on the measured
state (optionally delayed by ``delay`` s and with Gaussian noise):

* ``"pd"``: ``tau = Kp (q_d - q) + Kd (qd_d - qd)`` (``+ g(q)`` with ``gravity_comp=True``);
* ``"computed-torque"``: ``tau = M(q) (qdd_d + Kd e' + Kp e) + c(q, qd) + g(q)``, evaluated as one
  inverse-dynamics call at ``(q, qd, qdd_d + Kd e' + Kp e)``.

Both are clipped to the torque limits; the result records where. The
reference ``q_d(t)`` is the cubic spline through the trajectory's samples
(its derivatives are ``qd_d``, ``qdd_d``), so that reference position, speed
and acceleration are consistent at any control rate.

**Divergence is an error.** A run whose controller asks for a non-finite or huge torque (MuJoCo's
"bad control": NaN, inf or beyond ``mjMAXVAL`` = 1e10), or whose state MuJoCo finds unstable
(bad position, speed or acceleration; a singular inertia matrix), stops at that step and raises
:class:`Diverged` (a ``ValueError``) with the time and MuJoCo's warning: MuJoCo zeroes the
controls or resets the state there, so what follows is not the controller's result. MuJoCo's
warnings are captured, never printed.

**Work bound.** :func:`estimate` counts the steps (``duration / dt + 1``) and their memory;
:func:`check_work` refuses a run over :data:`MAX_JOINT_STEPS` steps x joints or
:data:`MAX_BYTES` before anything is computed (``ValueError`` saying what to change).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from types import MappingProxyType
import os
from typing import IO, TYPE_CHECKING, Mapping, Sequence

import numpy as np

from ..models.arm import ArmModel
from .._io import write_text
from .._numeric import as_float, positive, runs
from .._typing import ArrayLike
from ..dynamics import dynamics_model, rnea
from .mjcf import to_mjcf

if TYPE_CHECKING:
    from ..planning import Trajectory

__all__ = ["simulate", "SimModel", "SimResult", "CONTROLLERS", "DEFAULT_KP", "DEFAULT_KD", "sim_model", "Diverged",
           "estimate", "check_work", "MAX_JOINT_STEPS", "MAX_BYTES", "MAX_FRAMES"]

CONTROLLERS = ("pd", "computed-torque")
#: Default gains: 400 1/s^2 and 40 1/s (computed torque: a critically damped 20 rad/s error loop); for PD the
#: same numbers in N m/rad and N m s/rad.
DEFAULT_KP, DEFAULT_KD = 400.0, 40.0


#: The most simulation steps x joints of one run: 4e6 (10^6 steps of the 4-joint arm, 17 s at the measured
#: 17 us per step; ``redkin simulate eq43 --dt 1e-6 --rate 1e6``, 3e6 steps, ran 52 s).
MAX_JOINT_STEPS = 4_000_000
#: The most memory (bytes) a run may plan to use (as :data:`redkin.planning.budget.MAX_BYTES`): 2 GiB.
MAX_BYTES = 2 * 1024 ** 3
#: Memory per step and joint (bytes): the result's arrays, the reference and the CSV text, measured about 170
#: (``redkin simulate eq43 --duration 10`` and ``--duration 100 --out D``: 0.45 and 0.51 GB peak), rounded up.
BYTES_PER_JOINT_STEP = 256
#: The most frames of a rendered animation (``redkin simulate --frames``), about 190-230 KB each.
MAX_FRAMES = 500
BYTES_PER_FRAME = 320 * 240 * 3


class Diverged(ValueError):
    """The simulation diverged at time ``t`` (s): ``warnings`` holds MuJoCo's messages (captured, not printed)."""

    def __init__(self, t: float, warnings: Sequence[str] = (), why: str = ""):
        self.t, self.warnings = float(t), tuple(warnings)
        detail = why or (self.warnings[0] if self.warnings else "")
        super().__init__(f"the simulation diverged at t = {self.t:.4g} s (lower the gains or the timestep)"
                         + (f": {detail}" if detail else ""))


def estimate(duration, dt, joints, frames=0) -> dict:
    """The work of a run: ``steps`` (a float, may be inf), ``joint_steps``, ``bytes`` (planned peak), ``frames``.

    Examples
    --------
    >>> e = estimate(3.0, 0.001, 4)
    >>> e["steps"], e["joint_steps"]
    (3001.0, 12004.0)
    """
    with np.errstate(over="ignore", divide="ignore"):
        steps = math.floor(float(duration) / float(dt) + 0.5) + 1.0 if math.isfinite(float(duration) / float(dt)) \
            else math.inf
    return {"steps": float(steps), "joint_steps": float(steps) * joints, "frames": int(frames),
            "bytes": float(steps) * joints * BYTES_PER_JOINT_STEP + frames * BYTES_PER_FRAME}


def check_work(duration, dt, joints, frames=0) -> int:
    """Refuse a run over the work bound (ValueError saying what to change); returns its number of steps."""
    e = estimate(duration, dt, joints, frames)
    if frames > MAX_FRAMES:
        raise ValueError(f"an animation has at most {MAX_FRAMES} frames, got {frames}")
    if e["joint_steps"] > MAX_JOINT_STEPS or e["bytes"] > MAX_BYTES:
        many = f"{e['steps']:.3g} steps" if math.isfinite(e["bytes"]) else "more than 1e308 steps"
        size = f"about {e['bytes'] / 1024 ** 3:.3g} GiB" if math.isfinite(e["bytes"]) else "unbounded memory"
        raise ValueError(f"simulating {duration:g} s at dt = {dt:g} s is {many} of {joints} joints "
                         f"({size}); the bound is {MAX_JOINT_STEPS:,} steps x joints "
                         f"and {MAX_BYTES / 1024 ** 3:g} GiB: choose a larger dt or a shorter duration")
    return int(e["steps"])


def _mujoco():
    import mujoco
    return mujoco


class _Captured:
    """MuJoCo's warnings while a run is active: collected (for :class:`Diverged`), not printed."""

    def __init__(self, mj):
        self.mj, self.messages = mj, []

    def __enter__(self):
        self.old = self.mj.get_mju_user_warning()
        self.mj.set_mju_user_warning(self.messages.append)
        return self.messages

    def __exit__(self, *exc):
        self.mj.set_mju_user_warning(self.old)


@dataclass(frozen=True, eq=False)
class SimModel:
    """The static part of a simulation: the true arm's MuJoCo model and the controller's dynamics model.

    Attributes
    ----------
    arm : ArmModel
        The simulated arm (payload included).
    mjcf : str
        Its MJCF text.
    mj_model : mujoco.MjModel
    control_model : DynamicsModel
        What the computed-torque controller believes (the planned arm, no payload).
    """

    arm: ArmModel
    mjcf: str
    mj_model: object
    control_model: object


def sim_model(arm: ArmModel, control_arm: ArmModel | None = None, payload: float = 0.0, timestep: float = 0.001,
              damping: ArrayLike = 0.0, armature: ArrayLike = 0.0,
              integrator: str = "Euler", energy: bool = False) -> SimModel:
    """A :class:`SimModel`: ``arm`` with ``payload`` kg at its end point, the controller knowing ``control_arm``.

    Examples
    --------
    >>> from redkin import powercube
    >>> sm = sim_model(powercube(), payload=1.0)
    >>> sm.mj_model.nu, round(float(sm.mj_model.body_mass.sum()), 4)
    (4, 26.1015)
    """
    mj = _mujoco()
    true_arm = arm.with_dynamics(payload=payload) if payload else arm
    xml = to_mjcf(true_arm, timestep=timestep, damping=damping, armature=armature, integrator=integrator,
                  energy=energy)
    return SimModel(true_arm, xml, mj.MjModel.from_xml_string(xml), dynamics_model(control_arm or arm))


def _gain(v, name, n):
    if isinstance(v, bool):
        raise TypeError(f"{name} must be a number or {n} numbers, got {v!r}")
    a = np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy() if np.ndim(v) <= 1 else None
    if a is None or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"{name} must be >= 0 (one value or {n}), got {v!r}")
    return a


@dataclass(frozen=True, eq=False)
class SimResult:
    """What :func:`simulate` returns (arrays read-only; one row per simulation step, M rows).

    Attributes
    ----------
    t : (M,) s
    q, qd : (M, n + 1) rad, rad/s
        Simulated joint state at t.
    q_ref, qd_ref : (M, n + 1)
        The reference (spline through the trajectory) at t.
    tau : (M, n + 1) N m
        Torque applied by the motors over the step from t.
    tau_cmd : (M, n + 1) N m
        What the controller asked for (before clipping).
    saturated : (M, n + 1) bool
        The command exceeded the torque limit (it was clipped).
    p, p_ref : (M, 3) m
        Simulated end point (MuJoCo's site ``end``) and the path's target at t.
    error : (M,) m
        |p - p_ref|.
    joint_error : (M, n + 1) rad
        q_ref - q.
    controller : str
    params : mapping
        Gains, rate, payload, noise, delay, timestep, wall time.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    tau: np.ndarray
    tau_cmd: np.ndarray
    saturated: np.ndarray
    p: np.ndarray
    p_ref: np.ndarray
    error: np.ndarray
    joint_error: np.ndarray
    controller: str
    arm: ArmModel
    trajectory: object
    params: Mapping = field(default_factory=dict)

    def __post_init__(self):
        for k in ("t", "q", "qd", "q_ref", "qd_ref", "tau", "tau_cmd", "saturated", "p", "p_ref", "error",
                  "joint_error"):
            a = np.array(getattr(self, k), copy=True)
            a.flags.writeable = False
            object.__setattr__(self, k, a)
        object.__setattr__(self, "params", MappingProxyType(dict(self.params)))

    def report(self, settle: float = 0.1) -> dict:
        """Tracking and effort, JSON-ready (SI): end-point error max/RMS (all, and after ``settle`` s), per
        joint the largest |joint error|, peak |tau|, saturated time and the spans ``{joint, t_start, t_end}``
        where the command was clipped; energy ``sum |tau . qd| dt`` (J); the
        real-time factor.
        """
        dt = float(self.params["timestep"])
        after = self.t >= self.t[0] + settle
        e = self.error
        ea = e[after] if after.any() else e
        power = np.abs(np.sum(self.tau * self.qd, axis=1))
        return {
            "controller": self.controller, "samples": int(self.t.size), "duration": float(self.t[-1] - self.t[0]),
            "error_max": float(e.max()), "error_rms": float(np.sqrt(np.mean(e ** 2))),
            "settle": float(settle), "error_max_after_settle": float(ea.max()),
            "error_rms_after_settle": float(np.sqrt(np.mean(ea ** 2))),
            "joint_error_max": [float(v) for v in np.abs(self.joint_error).max(axis=0)],
            "peak_torque": [float(v) for v in np.abs(self.tau).max(axis=0)],
            "torque_limits": [float(v) for v in self.arm.torque_limits],
            "saturated_time": [float(v) * dt for v in self.saturated.sum(axis=0)],
            "saturated_spans": [{"joint": f"q{j + 1}", "t_start": float(self.t[a]), "t_end": float(self.t[b - 1])}
                                for j in range(self.saturated.shape[1]) for a, b in runs(self.saturated[:, j])],
            "energy": float(power.sum() * dt),
            "params": {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.params.items()},
        }

    def to_csv(self, file: str | os.PathLike | IO[str]) -> None:
        """Write ``t, q*, qd*, q_ref*, tau*, saturated*, x, y, z, error`` (units in the headers), atomically."""
        n = self.q.shape[1]
        cols = [("t [s]", self.t)]
        for name, arr, unit in (("q", self.q, "rad"), ("qd", self.qd, "rad/s"), ("q_ref", self.q_ref, "rad"),
                                ("tau", self.tau, "N m"), ("saturated", self.saturated, None)):
            cols += [(f"{name}{j + 1}" + (f" [{unit}]" if unit else ""), arr[:, j]) for j in range(n)]
        cols += [(f"{c} [m]", self.p[:, k]) for k, c in enumerate("xyz")] + [("error [m]", self.error)]
        lines = [",".join(h for h, _ in cols)]
        data = [a for _, a in cols]
        for i in range(self.t.size):
            lines.append(",".join(str(int(a[i])) if a.dtype == bool else repr(float(a[i])) for a in data))
        text = "\n".join(lines) + "\n"
        write_text(file, text, newline="")

    def __repr__(self):
        r = self.report()
        return (f"SimResult({self.controller!r}, samples={self.t.size}, error_max={r['error_max'] * 1e3:.3g} mm, "
                f"after {r['settle']:g} s {r['error_max_after_settle'] * 1e3:.3g} mm)")


def reference(traj, t):
    """q_d, qd_d, qdd_d (M, n + 1) at times t (s): the cubic spline through the trajectory's samples."""
    from scipy.interpolate import CubicSpline
    if not np.all(traj.valid):
        bad = np.flatnonzero(~traj.valid)
        raise ValueError(f"the trajectory has {bad.size} invalid samples (first at t = {traj.t[bad[0]]:g} s): "
                         "it cannot be run")
    s = CubicSpline(traj.t, traj.q, axis=0, bc_type="not-a-knot")
    tt = np.clip(t, traj.t[0], traj.t[-1])
    return s(tt), s(tt, 1), s(tt, 2)


def simulate(traj: Trajectory, controller: str = "pd", kp: ArrayLike = DEFAULT_KP, kd: ArrayLike = DEFAULT_KD, *,
             rate: float = 1000.0, dt: float = 0.001, payload: float = 0.0,
             gravity_comp: bool = False, noise: float = 0.0, noise_qd: float = 0.0, delay: float = 0.0, seed: int | None = None, damping: ArrayLike = 0.0, armature: ArrayLike = 0.0,
             duration: float | None = None, model: SimModel | None = None) -> SimResult:
    """Run a trajectory on the simulated arm in MuJoCo under PD or computed-torque control.

    Parameters
    ----------
    traj : Trajectory
        From :func:`redkin.track` (every sample valid); its ``arm`` is what the
        controller knows.
    controller : {"pd", "computed-torque"}
    kp, kd : float or (n + 1,) array_like
        >= 0. Computed torque: 1/s^2 and 1/s; PD: N m/rad and N m s/rad.
    rate : float
        Controller rate (Hz), > 0; ``1 / rate`` must be at least ``dt``.
    dt : float
        Simulation timestep (s), > 0 (default 1 ms).
    payload : float
        kg held at the end point, unknown to the controller.
    gravity_comp : bool
        PD only: add g(q) of the controller's model.
    noise, noise_qd : float
        Std of Gaussian measurement noise on q (rad) and qd (rad/s), >= 0.
    delay : float
        Measurement delay (s), >= 0, rounded to whole timesteps.
    seed : int, optional
        Seed of the noise.
    damping, armature : float
        Joint damping (N m s/rad) and armature (kg m^2) of the simulated arm, unknown to the controller.
    duration : float, optional
        s; default the trajectory's.
    model : SimModel, optional
        Reuse a :func:`sim_model` (the other model options are then ignored).

    Returns
    -------
    SimResult

    Raises
    ------
    Diverged
        (a ValueError) The simulation went unstable at some time (module docstring); nothing is returned.
    ValueError
        Bad options, or a run over the work bound (:func:`check_work`).

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> tr = powercube().track(paths.eq43(), 0.01)
    >>> r = simulate(tr, "computed-torque", duration=0.5)
    >>> bool(r.report()["error_max_after_settle"] < 1e-3)
    True
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {', '.join(CONTROLLERS)}, got {controller!r}")
    arm = traj.arm
    n = len(arm.links) + 1
    kp, kd = _gain(kp, "kp", n), _gain(kd, "kd", n)
    rate = positive(rate, "rate", "Hz")
    dt = positive(dt, "dt", "s")
    if dt > 1.0 / rate * (1 + 1e-9):
        raise ValueError(f"dt ({dt:g} s) must not exceed the controller period 1/rate ({1.0 / rate:g} s)")
    payload = as_float(payload, "payload", "kg", lo=0.0)
    noise, noise_qd = as_float(noise, "noise", "rad", lo=0.0), as_float(noise_qd, "noise_qd", "rad/s", lo=0.0)
    delay = as_float(delay, "delay", "s", lo=0.0)
    T = float(traj.t[-1] - traj.t[0]) if duration is None else positive(duration, "duration", "s")
    steps = check_work(T, dt, n)
    mj = _mujoco()
    with _Captured(mj) as warned, np.errstate(over="ignore", invalid="ignore"):   # finiteness is checked
        sm = model or sim_model(arm, payload=payload, timestep=dt, damping=damping, armature=armature)
        return _run(traj, sm, mj, warned, controller, kp, kd, rate, dt, payload, gravity_comp, noise, noise_qd,
                    delay, seed, damping, armature, T, steps)


def _run(traj, sm, mj, warned, controller, kp, kd, rate, dt, payload, gravity_comp, noise, noise_qd, delay, seed,
         damping, armature, T, steps):
    arm = traj.arm
    n = len(arm.links) + 1
    m = sm.mj_model
    d = mj.MjData(m)
    t = traj.t[0] + dt * np.arange(steps)
    q_ref, qd_ref, qdd_ref = reference(traj, t)
    q_ref = np.ascontiguousarray(q_ref)
    d.qpos[:] = q_ref[0]
    d.qvel[:] = qd_ref[0]
    mj.mj_forward(m, d)
    if warned:
        raise Diverged(t[0], warned)
    lim = np.asarray(arm.torque_limits, dtype=float)
    cm = sm.control_model
    rng = np.random.default_rng(seed)
    lag = int(round(delay / dt))
    period = 1.0 / rate
    Q, QD = np.empty((steps, n)), np.empty((steps, n))
    CMD = np.empty((steps, n))
    P = np.empty((steps, 3))
    site = m.site("end").id
    buf_q, buf_v, buf_a, out = np.empty((1, n)), np.empty((1, n)), np.empty((1, n)), np.empty((1, n))
    zero = np.zeros((1, n))
    cmd = np.zeros(n)
    next_ctrl = -1e-12
    wall = time.perf_counter()
    ct = controller == "computed-torque"
    for k in range(steps):
        Q[k], QD[k] = d.qpos, d.qvel
        if t[k] - t[0] >= next_ctrl - 1e-9 * dt:
            j = max(0, k - lag)
            qm, vm = Q[j], QD[j]
            if noise:
                qm = qm + rng.normal(0.0, noise, n)
            if noise_qd:
                vm = vm + rng.normal(0.0, noise_qd, n)
            e, ed = q_ref[k] - qm, qd_ref[k] - vm
            if ct:
                buf_q[0], buf_v[0], buf_a[0] = qm, vm, qdd_ref[k] + kd * ed + kp * e
                cmd = rnea(cm, buf_q, buf_v, buf_a, out)[0].copy()
            else:
                cmd = kp * e + kd * ed
                if gravity_comp:
                    buf_q[0] = qm
                    cmd = cmd + rnea(cm, buf_q, zero, zero, out)[0]
            next_ctrl += period
        CMD[k] = cmd
        if not np.isfinite(cmd).all():
            raise Diverged(t[k], warned, "the controller asked for a non-finite torque")
        d.ctrl[:] = cmd                                # the motors' forcerange clips it at the limits
        if k < steps - 1:
            mj.mj_step(m, d)
            if warned:                                 # MuJoCo zeroed a bad control or reset an unstable state
                raise Diverged(t[k], warned)
    wall = time.perf_counter() - wall
    SAT = np.abs(CMD) > lim
    TAU = np.clip(CMD, -lim, lim)                      # what the motors applied (MuJoCo's forcerange)
    # the end point of each recorded state by MuJoCo's forward kinematics (after mj_step, site_xpos still
    # holds the state before the step)
    dk = mj.MjData(m)
    for k in range(steps):
        dk.qpos[:] = Q[k]
        mj.mj_kinematics(m, dk)
        P[k] = dk.site_xpos[site]
    p_ref = traj.path(np.clip(t, traj.path.start, traj.path.start + traj.path.duration))
    err = np.linalg.norm(P - p_ref, axis=1)
    params = {"kp": tuple(float(v) for v in kp), "kd": tuple(float(v) for v in kd), "rate": rate, "timestep": dt,
              "payload": payload, "gravity_comp": bool(gravity_comp), "noise": noise, "noise_qd": noise_qd,
              "delay": lag * dt, "seed": seed, "damping": float(np.max(damping)), "armature": float(np.max(armature)),
              "wall_time": wall, "real_time_factor": (T / wall) if wall > 0 else math.inf}
    return SimResult(t, Q, QD, q_ref, qd_ref, TAU, CMD, SAT, P, p_ref, err, q_ref - Q, controller, sm.arm, traj,
                     params)

"""A chain of SCHUNK PowerCube modules on a CAN bus: reset, home, read, move, and play a trajectory safely.

:class:`PowerCubeChain` drives modules over any python-can :class:`can.BusABC` (``socketcan``,
``pcan``, ``kvaser``, ... or :class:`redkin.hardware.SimulatedBus`). Its fixed settings are a frozen
:class:`ChainConfig`; what changes while it runs (the limits read back, the last states, the frame
log, the last report) is a :class:`ChainState` (Pinocchio's model/data split).

Every request waits for its ACK within ``ack_timeout`` and checks it; a module that does not answer
raises :class:`HardwareError` naming it. :meth:`PowerCubeChain.play` streams a trajectory as FSTEP
commands (position + time, one per sample and module, started together by START_MOTION_ALL in
sync-motion mode) after :mod:`redkin.hardware.safety` has passed the whole trajectory, and stops
everything (HALT broadcast, then HALT to each module) on the first fault: a missing ACK, an error
bit, a following error above the bound, Ctrl-C or an exception. The modules' watchdog is enabled
and served (every cycle while playing, from a thread otherwise), so modules stop by themselves if
the host dies. See docs/hardware.md.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np

import can

from .._numeric import check_fields, positive
from .._typing import ArrayLike, FloatArray, IntArray
from ..models.arm import ArmModel
from ..models import presets
from . import protocol as P
from . import safety
from .clock import REAL, RealClock, VirtualClock

if TYPE_CHECKING:
    from ..planning import Trajectory
from .log import FrameLog, message

__all__ = ["ChainConfig", "ChainState", "PowerCubeChain", "PlayReport", "Fault", "HardwareError", "step_frames",
           "stream_frames", "MAX_FOLLOWING_ERROR", "MAX_ACK_TIMEOUT", "APPROACH_DT"]

#: rad: the largest following-error bound a chain accepts (a bound above it would let a module stray
#: by more than a quarter turn's worth of a link before the stream stops: the check would mean nothing).
MAX_FOLLOWING_ERROR = 0.5
#: s: the longest ACK timeout a chain accepts (a silent module must be detected within about a second;
#: a longer wait would outlast the modules' own watchdog, and a fault would go unnoticed that long).
MAX_ACK_TIMEOUT = 1.0
#: Sample step (s) of the jerk-limited approach move (``move_to(..., profile="jerk")``) streamed as FSTEP.
APPROACH_DT = 0.01


class HardwareError(RuntimeError):
    """A module did not answer, reported a fault, or did not reach where it was sent: ``module_id``, ``kind``."""

    def __init__(self, message: str, module_id: int | None = None, kind: str | None = None):
        super().__init__(message)
        self.module_id, self.kind = module_id, kind


#: The checks of ChainConfig's numeric fields (redkin._numeric.checks): each > 0, in its unit.
_FIELDS = {"ack_timeout": partial(positive, unit="s"), "following_error": partial(positive, unit="rad"),
           "start_tolerance": partial(positive, unit="rad"), "approach_speed": partial(positive, unit="rad/s"),
           "watchdog_period": partial(positive, unit="s"), "home_timeout": partial(positive, unit="s")}


@dataclass(frozen=True)
class ChainConfig:
    """The fixed settings of a chain (SI units).

    Attributes
    ----------
    module_ids : tuple of int
        CAN ids (1..31) of the modules of joints 1..4, distinct.
    ack_timeout : float
        s to wait for each ACK (default 0.1; at most :data:`MAX_ACK_TIMEOUT` = 1 s).
    following_error : float
        rad: the bound on |reported - expected position| during play (default 0.05; at most
        :data:`MAX_FOLLOWING_ERROR` = 0.5 rad).
    start_tolerance : float
        rad: how far the modules may be from the trajectory's first sample (default 0.01).
    approach_speed : float
        rad/s of the fastest joint when moving to the start (``approach=True``) (default 0.2).
    watchdog_period : float
        s between WATCHDOG broadcasts when not playing (default 0.02).
    home_timeout : float
        s to wait for homing (default 30).
    offsets, directions : tuple of 4 floats
        Module coordinates ``directions * q + offsets`` (rad) of the joint angles q; directions +-1.
        Default the joint angles themselves (module zero = the paper's zero).
    """

    module_ids: tuple
    ack_timeout: float = 0.1
    following_error: float = 0.05
    start_tolerance: float = 0.01
    approach_speed: float = 0.2
    watchdog_period: float = 0.02
    home_timeout: float = 30.0
    offsets: tuple = (0.0, 0.0, 0.0, 0.0)
    directions: tuple = (1.0, 1.0, 1.0, 1.0)

    def __post_init__(self):
        ids = self.module_ids
        if isinstance(ids, (str, bytes)) or not hasattr(ids, "__len__"):
            raise TypeError(f"module_ids must be a sequence of 4 integers 1..31, got {ids!r}")
        ids = tuple(P.check_module_id(m) for m in ids)
        if len(ids) != 4:
            raise ValueError(f"module_ids must name the 4 modules of joints 1..4, got {len(ids)}: {ids}")
        if len(set(ids)) != len(ids):
            raise ValueError(f"module_ids must be distinct, got {ids}")
        object.__setattr__(self, "module_ids", ids)
        check_fields(self, _FIELDS)
        for name, top, unit in (("ack_timeout", MAX_ACK_TIMEOUT, "s"), ("following_error", MAX_FOLLOWING_ERROR, "rad")):
            if getattr(self, name) > top:
                raise ValueError(f"{name} must be at most {top:g} {unit} (a larger bound switches the runtime check "
                                 f"off), got {getattr(self, name)!r}")
        off = tuple(float(v) for v in np.broadcast_to(np.asarray(self.offsets, dtype=float), (4,)))
        dirs = tuple(float(v) for v in np.broadcast_to(np.asarray(self.directions, dtype=float), (4,)))
        if not all(math.isfinite(v) for v in off):
            raise ValueError(f"offsets must be finite (rad), got {self.offsets!r}")
        if not all(v in (1.0, -1.0) for v in dirs):
            raise ValueError(f"directions must be +1 or -1, got {self.directions!r}")
        object.__setattr__(self, "offsets", off)
        object.__setattr__(self, "directions", dirs)

    def to_module(self, q: ArrayLike) -> FloatArray:
        """Module coordinates (rad) of joint angles ``q`` (..., 4)."""
        return np.asarray(self.directions) * np.asarray(q, dtype=float) + np.asarray(self.offsets)

    def to_joint(self, m: ArrayLike) -> FloatArray:
        """Joint angles (rad) of module coordinates ``m`` (..., 4)."""
        return (np.asarray(m, dtype=float) - np.asarray(self.offsets)) / np.asarray(self.directions)


@dataclass
class ChainState:
    """What changes while a chain runs: limits read back, last state words, the frame log, the last report."""

    log: FrameLog = field(default_factory=FrameLog)
    limits: safety.ModuleLimits | None = None
    states: dict = field(default_factory=dict)
    streaming: bool = False
    last_report: "PlayReport | None" = None
    last_approach: object = None          # the jerk-limited approach move last streamed (a Trajectory)


@dataclass(frozen=True)
class Fault:
    """What stopped a run: ``kind`` ("ack timeout", "module error", "following error", "interrupted",
    "exception"), ``message``, the ``module_id`` and ``sample`` (index of the step's target) where known,
    ``time`` (s since the epoch) when it was detected."""

    kind: str
    message: str
    module_id: int | None = None
    sample: int | None = None
    time: float | None = None

    def __str__(self):
        return f"{self.kind}: {self.message}"


@dataclass(frozen=True)
class PlayReport:
    """The outcome of :meth:`PowerCubeChain.play`.

    Attributes
    ----------
    ok : bool
        Every sample was sent and acknowledged, no fault, the end reached within the bound.
    fault : Fault or None
    max_following_error : float
        rad: the largest |reported - expected position| over the ACKs and the end.
    following_error : ndarray (steps, 4)
        rad per step and module (NaN where not received).
    samples : int
        Samples of the trajectory.
    steps_started : int
        Steps started (START_MOTION_ALL sent).
    start_times : ndarray
        s since the first step's START_MOTION_ALL of every START_MOTION_ALL sent.
    lateness : ndarray
        s after its due time (the previous START + the previous step's time) that each step's
        START_MOTION_ALL was handed to the bus: the host's scheduling precision.
    halt_time : float or None
        s from the fault's detection to the HALT broadcast.
    log : FrameLog
        Every frame sent and received during the run (and before, on this chain).
    slip : float
        s by which the last START came later than the trajectory's own timing (the sum of the
        lateness: a late step delays the rest, it is never caught up).
    """

    ok: bool
    fault: Fault | None
    max_following_error: float
    following_error: np.ndarray
    samples: int
    steps_started: int
    start_times: np.ndarray
    lateness: np.ndarray
    halt_time: float | None
    log: FrameLog
    slip: float = 0.0

    def summary(self) -> str:
        """A few lines: outcome, following error, timing."""
        head = "ok" if self.ok else f"STOPPED — {self.fault}"
        lines = [f"play: {head}",
                 f"steps started: {self.steps_started} of {max(self.samples - 1, 0)}",
                 f"max following error: {self.max_following_error:.3g} rad"]
        if self.start_times.size > 1:
            d = np.diff(self.start_times)
            lines.append(f"step period: mean {d.mean() * 1e3:.3f} ms, std {d.std() * 1e3:.3f} ms; "
                         f"max lateness {self.lateness.max() * 1e3:.3f} ms, slip {self.slip * 1e3:.3f} ms")
        if self.halt_time is not None:
            lines.append(f"HALT sent {self.halt_time * 1e3:.2f} ms after the fault was detected")
        lines.append(f"frames: {len(self.log)}")
        return "\n".join(lines)

    __str__ = summary


def step_frames(config: ChainConfig, m, ms) -> list:
    """The frames of one streaming step: FSTEP_EXT to each module (module coordinates ``m`` (4,), ``ms``
    ms), START_MOTION_ALL, WATCHDOG."""
    return [P.move_step(mid, float(v), int(ms)) for mid, v in zip(config.module_ids, m)] + \
        [P.start_motion_all(), P.watchdog_all()]


def stream_frames(config: ChainConfig, t: ArrayLike, q: ArrayLike) -> list[tuple[float, P.Frame]]:
    """Every frame :meth:`PowerCubeChain.play` sends for trajectory (t (N,), q (N, 4)), with its time (s from
    the first): ``[(time, Frame), ...]`` (what ``redkin play --dry-run`` prints; no check, no bus)."""
    t = np.asarray(t, dtype=float)
    ms = safety.step_times_ms(t)
    m = config.to_module(q)
    return [(float(t[i - 1] - t[0]), f) for i in range(1, t.size) for f in step_frames(config, m[i], ms[i - 1])]


def _expected(prev, t_lo, t_hi):
    """The range (lo, hi) of positions (4,) a module following its commands can be at, some time in [t_lo, t_hi].

    ``prev`` is the step running: START handed to the bus between ``s0`` and ``s1``, from a position in
    ``[a_lo, a_hi]`` (where the module was then) to ``b`` in ``dur`` s, along a straight line (FSTEP: from
    where it is to the target in the given time), no faster than ``vmax`` (the module's FMAXVEL: a step
    that needs more takes longer). The range is over every timing the host's clock allows; the position
    is monotone in the start position and in time, so the corners bound it.
    """
    s0, s1, a_lo, a_hi, b, dur, vmax = prev
    corners = []
    for a in (a_lo, a_hi):
        d = b - a
        for s in (max(0.0, t_lo - s1), max(0.0, t_hi - s0)):
            corners.append(a + np.sign(d) * np.minimum(np.abs(d) * min(1.0, s / dur), vmax * s))
    corners = np.stack(corners)
    return corners.min(axis=0), corners.max(axis=0)


def _step_end(prev):
    """s from the latest START of step ``prev`` until a module following it has surely arrived."""
    s0, s1, a_lo, a_hi, b, dur, vmax = prev
    need = np.maximum(np.abs(b - a_lo), np.abs(b - a_hi)) / vmax
    return s1 + max(dur, float(np.max(need)))


def _is_ready(state) -> bool:
    return bool(state & P.STATE["HOME_OK"]) and not state & P.FAULT_BITS


class PowerCubeChain:
    """PowerCube modules of the 4 joints on a python-can bus.

    Parameters
    ----------
    bus : can.BusABC
        An open bus (yours: close it yourself, e.g. with ``with can.Bus(...) as bus:``).
    module_ids : sequence of 4 int
        CAN ids (1..31) of the modules of joints 1..4.
    arm : ArmModel, optional
        Its position, speed, acceleration and torque limits are checked before anything moves
        (default ``redkin.models.powercube("lwa")``).
    clock : RealClock or VirtualClock, optional
        What the chain times itself by (:mod:`redkin.hardware.clock`); default the bus's own clock
        (a :class:`~redkin.hardware.SimulatedBus` has one: the chain and the modules then share it),
        else the real clock.
    scene : redkin.Scene, optional
        Obstacles every motion is checked against (``margin`` m at the samples, never touched between them) and
        the floor of the self-collision check; default none, the floor z = 0. The arm's own body is always
        checked, along the whole motion (:func:`redkin.hardware.safety.check_motion`).
    margin : float
        m; the clearance to the scene's obstacles at every sample (default 0).
    **options
        :class:`ChainConfig` fields (``ack_timeout``, ``following_error``, ``start_tolerance``, ...).

    Notes
    -----
    Use it as a context manager: entering only *reads* every module's state, limits (FMINPOS,
    FMAXPOS, FMAXVEL, FMAXACC) and configuration, so that a trajectory can be checked against them
    before anything changes on a module. The first command (``reset``, ``home``, ``move_to``,
    ``play`` once its checks pass) enables sync motion and the watchdog and starts serving it.
    Leaving stops serving it; leaving on an exception halts every module first, if the chain had
    commanded any.

    Examples
    --------
    >>> import redkin
    >>> from redkin.hardware import SimulatedBus, VirtualClock
    >>> arm = redkin.powercube("lwa")
    >>> with SimulatedBus((3, 4, 5, 6), arm, clock=VirtualClock()) as bus, \\
    ...         PowerCubeChain(bus, (3, 4, 5, 6), arm) as chain:
    ...     chain.reset(); chain.home()
    ...     q = chain.move_to([0.2, 0.1, -0.1, 0.3], speed=1.0)
    >>> q.round(3).tolist()
    [0.2, 0.1, -0.1, 0.3]
    """

    def __init__(self, bus: can.BusABC, module_ids: Sequence[int] = (3, 4, 5, 6), arm: ArmModel | None = None,
                 clock: RealClock | VirtualClock | None = None, scene: Any = None, margin: float = 0.0,
                 **options: Any):
        self.bus = bus
        self.arm = presets.powercube("lwa") if arm is None else arm
        self.scene, self.margin = scene, float(margin)
        self.config = ChainConfig(tuple(module_ids) if not isinstance(module_ids, (str, bytes)) else module_ids,  # type: ignore[arg-type]
                                  **options)
        own = getattr(bus, "clock", None)
        if clock is not None and own is not None and clock is not own:
            raise ValueError("the chain and its simulated modules must run on one clock: give the bus's clock "
                             "(or none)")
        self.clock = clock or own or REAL
        self.data = ChainState()
        self._send_lock = threading.Lock()
        self._watchdog = None
        self._armed = False
        self._end_error = None

    # -- frames --------------------------------------------------------------------------------
    @property
    def log(self) -> FrameLog:
        """Every frame sent and received on this chain."""
        return self.data.log

    def _send(self, frame):
        """Send and log one frame; its time (s since the epoch, taken just before it is handed to the bus)."""
        return self._send_timed(frame)[0]

    def _send_timed(self, frame):
        """Send and log one frame; (time before, time after) handing it to the bus: when it went out."""
        msg = message(frame)
        with self._send_lock:
            msg.timestamp = self.clock.time()
            self.bus.send(msg)
            after = self.clock.time()
            self.data.log.append_message(msg)
        return msg.timestamp, after

    def _await(self, keys, deadline):
        """Receive until every ACK key (module id, command, param) is in, or the deadline (clock time) passes.

        An ACK counts if it reached the bus by the deadline (its timestamp), also when the host itself
        was late to look (a stalled host drains what is already there before it gives up): a host's
        own delay is not a module's missing answer.
        """
        got = {}
        want = set(keys)
        while want:
            left = deadline - self.clock.time()
            msg = self.bus.recv(timeout=max(0.0, left))
            if msg is None:
                break
            if not msg.is_rx:
                msg.is_rx = True
            self.data.log.append_message(msg)
            if left <= 0 and float(msg.timestamp) > deadline:
                continue                                      # came after the deadline: late, not counted
            try:
                ack = P.decode_ack(msg)
            except ValueError:
                continue
            for key in ((ack.module_id, ack.command, ack.param), (ack.module_id, ack.command, None)):
                if key in want:
                    want.discard(key)
                    got[key] = (ack, msg)
                    break
        return got

    def _transact(self, frames_keys, what, tries=2):
        """Send each (frame, ACK key) and wait for all ACKs; retry the missing ones; HardwareError if still missing."""
        pending = list(frames_keys)
        got = {}
        for _ in range(tries):
            for frame, _key in pending:
                self._send(frame)
            got.update(self._await([k for _, k in pending], self.clock.time() + self.config.ack_timeout))
            pending = [(f, k) for f, k in pending if k not in got]
            if not pending:
                return got
        mid = pending[0][1][0]
        raise HardwareError(f"module {mid} did not answer {what} within {self.config.ack_timeout * 1e3:g} ms "
                            f"({tries} tries)", module_id=mid, kind="ack timeout")

    def _get_all(self, param, name):
        ids = self.config.module_ids
        got = self._transact([(P.get_param(m, param), (m, P.CMD["GET_EXTENDED"], param)) for m in ids],
                             f"GET {name}")
        return [got[(m, P.CMD["GET_EXTENDED"], param)][0] for m in ids]

    def _set_all(self, param, values, name, u32=False):
        ids = self.config.module_ids
        enc = P.set_param_u32 if u32 else P.set_param_float
        self._transact([(enc(m, param, v), (m, P.CMD["SET_EXTENDED"], param)) for m, v in zip(ids, values)],
                       f"SET {name}")

    # -- life cycle -----------------------------------------------------------------------------
    def open(self) -> PowerCubeChain:
        """Read every module's state, limits and configuration (GET only: nothing changes on a module)."""
        self.states()
        R = P.PARAM
        lim = [[P.ack_float(a) for a in self._get_all(R[k], k)]
               for k in ("ACT_FMINPOS", "ACT_FMAXPOS", "ACT_FMAXVEL", "ACT_FMAXACC")]
        self.data.limits = safety.ModuleLimits(self.config.module_ids, *lim)  # type: ignore[arg-type]  # lists: tuples there
        self._config_words = [P.ack_u32(a) for a in self._get_all(R["ACT_CONFIG"], "ACT_CONFIG")]
        return self

    def _arm(self):
        """Before the first command: enable sync motion and the watchdog in ACT_CONFIG, start serving the watchdog."""
        if self._armed:
            return
        if self.data.limits is None:
            self.open()
        want = P.CONFIG["SYNC_MOTION"] | P.CONFIG["WATCHDOG_ENABLE"]
        self._armed = True                                    # from here on, leaving on an exception halts
        self._set_all(P.PARAM["ACT_CONFIG"], [c | want for c in self._config_words], "ACT_CONFIG", u32=True)
        self._send(P.watchdog_all())
        self._watchdog = self.clock.every(self.config.watchdog_period, self._serve_watchdog, "redkin-watchdog")

    def close(self) -> None:
        """Stop serving the watchdog (the modules then stop by themselves after their watchdog timeout)."""
        if self._watchdog is not None:
            self._watchdog.cancel()
        self._watchdog = None

    def __enter__(self):
        return self.open()

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is not None and self._armed:
                self.halt()
        finally:
            self.close()

    def _serve_watchdog(self):
        if not self.data.streaming:
            self._send(P.watchdog_all())

    # -- queries --------------------------------------------------------------------------------
    def states(self) -> dict:
        """The ACT_STATE word of every module, ``{module_id: int}`` (names: :func:`protocol.state_names`)."""
        acks = self._get_all(P.PARAM["ACT_STATE"], "ACT_STATE")
        self.data.states = {a.module_id: P.ack_u32(a) for a in acks}
        return dict(self.data.states)

    def positions(self) -> np.ndarray:
        """ACT_FPOS of every module as joint angles (4,) rad."""
        acks = self._get_all(P.PARAM["ACT_FPOS"], "ACT_FPOS")
        return self.config.to_joint([P.ack_float(a) for a in acks])

    def _require_ready(self, what):
        for mid, s in self.states().items():
            if not _is_ready(s):
                names = "|".join(P.state_names(s)) or "0"
                need = "reset() then home()" if s & P.FAULT_BITS else "home()"
                raise HardwareError(f"module {mid} is not ready to {what} (state {names}); call {need}",
                                    module_id=mid, kind="not ready")

    # -- commands -------------------------------------------------------------------------------
    def halt(self) -> float:
        """HALT broadcast, then HALT to each module (ACKs awaited, not required). Returns the broadcast's time."""
        t = self._send(P.halt_all())
        for m in self.config.module_ids:
            self._send(P.command(m, "HALT"))
        self._await([(m, P.CMD["HALT"], None) for m in self.config.module_ids],
                    self.clock.time() + self.config.ack_timeout)
        return t

    def reset(self) -> None:
        """RESET every module (clears ERROR and HALTED) and check that the fault bits are clear."""
        self._arm()
        c = P.CMD["RESET"]
        self._transact([(P.command(m, "RESET"), (m, c, None)) for m in self.config.module_ids], "RESET")
        for mid, s in self.states().items():
            if s & P.FAULT_BITS:
                raise HardwareError(f"module {mid} still reports {'|'.join(P.state_names(s & P.FAULT_BITS))} "
                                    f"after RESET", module_id=mid, kind="module error")

    def home(self, force: bool = False, timeout: float | None = None) -> None:
        """HOME the modules that are not homed (all with ``force``); wait until each reports HOME_OK, or halt.

        ``timeout`` s (default ``home_timeout``); HardwareError naming the module on an error bit or timeout.
        """
        timeout = self.config.home_timeout if timeout is None else positive(timeout, "timeout", "s")
        states = self.states()
        todo = [m for m in self.config.module_ids if force or not states[m] & P.STATE["HOME_OK"]]
        for mid in todo:
            if states[mid] & P.FAULT_BITS:
                raise HardwareError(f"module {mid} is in {'|'.join(P.state_names(states[mid] & P.FAULT_BITS))}; "
                                    f"call reset() before home()", module_id=mid, kind="module error")
        if not todo:
            return
        self._arm()
        c = P.CMD["HOME"]
        self._transact([(P.command(m, "HOME"), (m, c, None)) for m in todo], "HOME")
        self._wait(lambda s: s & P.STATE["HOME_OK"] and not s & P.STATE["MOTION"], timeout, "homing")

    def _wait(self, done, timeout, what, poll=0.01):
        end = self.clock.time() + timeout
        while True:
            states = self.states()
            for mid, s in states.items():
                if s & P.FAULT_BITS:
                    self.halt()
                    raise HardwareError(f"module {mid} reported {'|'.join(P.state_names(s & P.FAULT_BITS))} "
                                        f"during {what}; all modules halted", module_id=mid, kind="module error")
            if all(done(s) for s in states.values()):
                return
            if self.clock.time() > end:
                mid = next(m for m, s in states.items() if not done(s))
                self.halt()
                raise HardwareError(f"module {mid} did not finish {what} within {timeout:g} s; all modules halted",
                                    module_id=mid, kind="timeout")
            self.clock.sleep(poll)

    def check(self, trajectory: Trajectory) -> IntArray:
        """Check-before-send of a whole trajectory (:func:`redkin.hardware.safety.check_trajectory`) against the
        arm, the limits read back from the modules, the arm's own body and the floor along the whole motion and
        the chain's ``scene`` (reads only: call it before anything moves); returns the FSTEP times (ms), raises
        SafetyError."""
        c = self.config
        if self.data.limits is None:
            self.open()
        return safety.check_trajectory(self.arm, trajectory.t, trajectory.q, self.data.limits, c.offsets,
                                       c.directions, ok=getattr(trajectory, "ok", None), scene=self.scene,
                                       margin=self.margin)

    def move_to(self, q_target: ArrayLike, speed: float = 0.5, accel: float | None = None,
                timeout: float | None = None, profile: str = "ramp") -> np.ndarray:
        """Move every joint to ``q_target`` (4,) rad, all arriving together; returns the positions reached.

        ``speed`` rad/s of the joint that moves farthest (capped at the arm's speed limit and FMAXVEL),
        ``accel`` rad/s^2 (default the smallest FMAXACC, capped at the arm's ``accel_limits``). The
        target is checked against the limits first.

        ``profile="ramp"`` (default): each module's own FRAMP, the ramp speed and acceleration set on
        each module before it (Device.cpp ``moveRamp``). ``profile="jerk"``: the time-optimal
        jerk-limited move of :func:`redkin.planning.timing.joint_move` (ruckig, synchronised, from rest
        to rest, jerk ``accel / JERK_RAMP``) sampled every :data:`APPROACH_DT` s, checked whole
        (:meth:`plan_move`) before its first frame and streamed as FSTEP like :meth:`play`: what
        ``play(..., approach=True)`` uses (``redkin play --approach``). A fault halts every module and
        raises HardwareError.
        """
        c = self.config
        q_target = np.asarray(q_target, dtype=float)
        if profile not in ("ramp", "jerk"):
            raise ValueError(f"profile must be 'ramp' or 'jerk', got {profile!r}")
        if self.data.limits is None:
            self.open()
        safety.check_target(self.arm, q_target, self.data.limits, c.offsets, c.directions)
        speed = positive(speed, "speed", "rad/s")
        vcap, acap = self._caps()
        accel = float(np.min(acap)) if accel is None else positive(accel, "accel", "rad/s^2")
        if profile == "jerk":
            self._require_ready("move")
            mv = self.plan_move(self.positions(), q_target, speed, accel)
            return self.positions() if mv is None else self._run_move(mv)
        self._require_ready("move")
        q_now = self.positions()
        safety.check_move(self.arm, q_now, q_target, 0.0, self.scene, "the move")   # the ramp, before it
        self._arm()
        m_now = c.to_module(q_now)
        m_goal = c.to_module(q_target)
        d = np.abs(m_goal - m_now)
        if d.max() <= 1e-9:
            return self.positions()
        ratio = np.maximum(d / d.max(), 1e-3)
        v = np.minimum(speed * ratio, vcap)
        v = np.min(v / ratio) * ratio                         # one speed scale for all joints: arrive together
        a = np.minimum(accel * ratio, acap)
        a = np.min(a / ratio) * ratio
        R = P.PARAM
        self._set_all(R["ACT_FRAMPVEL"], v, "ACT_FRAMPVEL")
        self._set_all(R["ACT_FRAMPACC"], a, "ACT_FRAMPACC")
        cm = P.CMD["SET_MOTION"]
        self._transact([(P.move_ramp(mid, g), (mid, cm, P.MOTION["FRAMP"])) for mid, g in zip(c.module_ids, m_goal)],
                       "FRAMP")
        self._send(P.start_motion_all())
        vm, am = float(v.max() / ratio.max()), float(a.max() / ratio.max())
        T = d.max() / vm + vm / am
        self._wait(lambda s: not s & P.STATE["MOTION"], 2 * T + 1.0 if timeout is None else timeout, "the move")
        q = self.positions()
        err = np.abs(c.to_module(q) - m_goal)
        if err.max() > c.start_tolerance:
            j = int(np.argmax(err))
            raise HardwareError(f"module {c.module_ids[j]} stopped {err[j]:.3g} rad from its target",
                                module_id=c.module_ids[j], kind="not reached")
        return q

    def _caps(self) -> tuple[np.ndarray, np.ndarray]:
        """Per joint (4,): the speed (rad/s) and acceleration (rad/s^2) caps, the arm's and the modules' read back."""
        if self.data.limits is None:
            self.open()
        lim: Any = self.data.limits
        return (np.minimum(np.asarray(self.arm.speed_limits, dtype=float), np.asarray(lim.max_vel)),
                np.minimum(np.asarray(self.arm.accel_limits, dtype=float), np.asarray(lim.max_acc)))

    def plan_move(self, q_from: ArrayLike, q_target: ArrayLike, speed: float, accel: float | None = None,
                  what: str = "the move") -> Trajectory | None:
        """The jerk-limited move (ruckig, :func:`redkin.planning.timing.joint_move`) from ``q_from`` (4,) rad (where
        the modules are) to ``q_target``, at most ``speed`` rad/s and ``accel`` rad/s^2 (default the smallest
        cap) per joint, sampled every :data:`APPROACH_DT` s, and checked whole like a trajectory (:meth:`check`:
        every limit, the arm itself, the scene's obstacles at ``margin`` at every sample, ``q_from`` included,
        and between them) with its first step from ``q_from``: reads only, nothing is sent. None if there is no
        distance to go; SafetyError (its message led by ``what``) if the move is not proven safe."""
        from ..planning.timing import joint_move
        q_from, q_target = np.asarray(q_from, dtype=float), np.asarray(q_target, dtype=float)
        if np.max(np.abs(q_target - q_from)) <= 1e-9:
            return None
        vcap, acap = self._caps()
        accel = float(np.min(acap)) if accel is None else accel
        mv = joint_move(self.arm, q_from, q_target, profile="jerk", max_speed=np.minimum(speed, vcap),
                        max_accel=np.minimum(accel, acap), dt=APPROACH_DT, name="approach")
        try:
            ms = self.check(mv)                               # the whole move, before its first frame
            safety.check_first_step(self.arm, q_from, mv.q[1], ms[0], self.data.limits, self.config.module_ids)
        except safety.SafetyError as e:
            msg = str(e).removeprefix("the trajectory: ")     # check_motion's name of what check() checks
            raise safety.SafetyError(f"{what}: {msg}", e.sample, e.joint, e.module_id, e.limit) from None
        return mv

    def _run_move(self, mv: Trajectory) -> np.ndarray:
        """Stream a move :meth:`plan_move` checked (from where the modules are, which it checks again: they must
        not have moved since it was read); the positions reached. HardwareError if a fault stopped it."""
        self._require_ready("move")
        q_now = self.positions()
        safety.check_start(q_now, mv.q[0], self.config.start_tolerance, self.config.module_ids)
        self._arm()
        self.data.last_approach = mv
        report = self._stream(np.asarray(mv.t, dtype=float), np.asarray(mv.q, dtype=float),
                              safety.step_times_ms(mv.t), self.config.to_module(q_now), None)
        if report.fault is not None:
            f = report.fault
            raise HardwareError(f"the approach move stopped: {f.message}", module_id=f.module_id, kind=f.kind)
        return self.positions()

    # -- streaming ------------------------------------------------------------------------------
    def play(self, trajectory: Trajectory, approach: bool = False,
             on_sample: Callable[..., object] | None = None) -> PlayReport:
        """Stream ``trajectory`` (``t`` (N,) s, ``q`` (N, 4) rad, ``ok``) as FSTEP commands; a :class:`PlayReport`.

        Before any frame that moves or changes a module, the whole motion from where the modules are
        (:meth:`prepare`, SafetyError): the trajectory (:meth:`check`), the posture read back, and within
        ``start_tolerance`` of the first sample — or, with ``approach=True``, the jerk-limited move there at
        ``approach_speed``, planned and checked whole, then streamed — and the first step, from where they
        are, within the speed limits; the modules must be homed without fault bits (HardwareError).

        Then step i = 1..N-1: FSTEP_EXT (target ``q[i]``, time ``t[i] - t[i-1]``) to every module, each ACK
        awaited within ``ack_timeout`` and checked (state bits; the reported position against the range the
        host's timing allows, ``following_error``), then START_MOTION_ALL and WATCHDOG at the step's time:
        ``t[i-1] - t[0]`` after the first START, and never before the step running has had its own time (a
        late host delays the rest of the trajectory, ``report.slip``; it never asks a module to catch up
        faster than the checked speeds). The first fault halts every module (HALT broadcast, then HALT to
        each) and no further motion frame is sent; the report names the fault, the module and the sample.
        Ctrl-C and exceptions (also from ``on_sample(i)``, called after step i starts) halt the same way and
        are re-raised; the report is then in ``chain.data.last_report``.
        """
        c = self.config
        t = np.asarray(trajectory.t, dtype=float)
        q = np.asarray(trajectory.q, dtype=float)
        ms, mv = self.prepare(trajectory, approach)           # nothing is sent that moves before this passes
        self._require_ready("play")
        q_now = self.positions()
        if mv is not None:
            q_now = self._run_move(mv)
        safety.check_start(q_now, q[0], c.start_tolerance, c.module_ids)
        safety.check_first_step(self.arm, q_now, q[1], ms[0], self.data.limits, c.module_ids)
        self._arm()
        return self._stream(t, q, ms, c.to_module(q_now), on_sample)

    def check_posture(self, t0: float = 0.0) -> np.ndarray:
        """Where the modules are (read back, (4,) rad), refused (SafetyError) if that posture hits the arm itself or
        the floor or is within ``margin`` of the scene's obstacles (where they are at time ``t0``): no motion
        starts from there. Reads only."""
        q_now = self.positions()
        safety.check_motion(self.arm, [float(t0)], q_now[None], self.scene, self.margin,
                            what="where the modules are (the posture read back)")
        return q_now

    def prepare(self, trajectory: Trajectory, approach: bool = False) -> tuple[IntArray, Trajectory | None]:
        """Everything :meth:`play` will send, checked from where the modules are now, by reads only: call it before
        any command (``reset`` too: RESET re-enables the drives of a module in error). The trajectory
        (:meth:`check`); the posture read back (:meth:`check_posture`); with ``approach``, unless the modules are
        within ``start_tolerance`` of the first sample, the jerk-limited move from that posture to it
        (:meth:`plan_move`: every limit, the arm itself, the scene's margin); else the start tolerance and the
        first step as the modules will run it, from where they are. Returns the FSTEP times (ms) and the
        approach move (None without one); raises SafetyError."""
        c = self.config
        t = np.asarray(trajectory.t, dtype=float)
        q = np.asarray(trajectory.q, dtype=float)
        ms = self.check(trajectory)
        q_now = self.check_posture(t[0])
        if approach and not np.all(np.abs(q_now - q[0]) <= c.start_tolerance):
            return ms, self.plan_move(q_now, q[0], c.approach_speed, what="the approach move (--approach)")
        safety.check_start(q_now, q[0], c.start_tolerance, c.module_ids)
        safety.check_first_step(self.arm, q_now, q[1], ms[0], self.data.limits, c.module_ids)
        safety.check_motion(self.arm, t[:2], np.stack([q_now, q[1]]), self.scene, self.margin,
                            what="the first step from where the modules are")
        return ms, None

    def _stream(self, t, q, ms, m_now, on_sample):
        c = self.config
        clock = self.clock
        ids = c.module_ids
        n = t.size
        m = c.to_module(q)
        m32 = m.astype(np.float32).astype(float)
        vmax = np.asarray(self.data.limits.max_vel, dtype=float)
        ferr = np.full((n - 1, 4), np.nan)
        lateness = np.zeros(n - 1)
        starts = []
        fault = None
        halt_time = None
        key_param = P.MOTION_EXTENDED["FSTEP"]
        cm = P.CMD["SET_MOTION"]
        rest = np.asarray(m_now, dtype=float)
        prev = (-np.inf, -np.inf, rest, rest, rest, 1.0, vmax)   # the step running: at rest where the modules are
        started = 0
        self.data.streaming = True
        try:
            for i in range(1, n):
                frames = step_frames(c, m[i], ms[i - 1])
                tx = [self._send(f) for f in frames[:4]]     # buffered (sync motion) until START_MOTION_ALL
                got = self._await([(mid, cm, key_param) for mid in ids], clock.time() + c.ack_timeout)
                for j, mid in enumerate(ids):
                    if (mid, cm, key_param) not in got:
                        fault = Fault("ack timeout", f"module {mid} did not acknowledge FSTEP of sample {i} within "
                                      f"{c.ack_timeout * 1e3:g} ms", mid, i, clock.time())
                        break
                    ack, msg = got[(mid, cm, key_param)]
                    pos, state, _ = P.decode_extended_ack(ack)
                    lo, hi = _expected(prev, tx[j], float(msg.timestamp))
                    ferr[i - 1, j] = max(0.0, lo[j] - pos, pos - hi[j])
                    if state & P.STATE["ERROR"]:
                        fault = Fault("module error", f"module {mid} reported {'|'.join(P.state_names(state))} in "
                                      f"its ACK of sample {i} (t = {t[i]:.6g} s)", mid, i, clock.time())
                        break
                    if ferr[i - 1, j] > c.following_error:
                        fault = Fault("following error", f"at the FSTEP of sample {i}, module {mid} (q{j + 1}) is "
                                      f"{ferr[i - 1, j]:.4g} rad from where it should be "
                                      f"(bound {c.following_error:g} rad)",
                                      mid, i, clock.time())
                        break
                if fault is not None:
                    break
                # the step's time: the previous START + the previous step's time (the first: now); a late START
                # shifts every later one, so no step starts before the one running has had its own time
                due = clock.time() if i == 1 else prev[0] + ms[i - 2] / 1000.0
                self._sleep_until(due)
                ts, ts_after = self._send_timed(frames[4])   # START_MOTION_ALL: every module starts the step
                self._send(frames[5])                         # WATCHDOG
                starts.append(ts)
                lateness[i - 1] = ts - due
                started = i
                a_lo, a_hi = _expected(prev, ts, ts_after)    # where the modules are as this step starts
                prev = (ts, ts_after, a_lo, a_hi, m32[i], ms[i - 1] / 1000.0, vmax)
                if on_sample is not None:
                    on_sample(i)
            if fault is None and started == n - 1:
                self._sleep_until(_step_end(prev))
                self.data.streaming = False
                fault = self._check_end(m32[-1], ferr, n)
        except BaseException as e:
            kind = "interrupted" if isinstance(e, KeyboardInterrupt) else "exception"
            fault = Fault(kind, f"{type(e).__name__}: {e}" if str(e) else type(e).__name__, None, started,
                          clock.time())
            halt_time = self._safe_halt(fault)
            self.data.last_report = self._report(fault, ferr, n, started, starts, lateness, halt_time, t)
            raise
        finally:
            self.data.streaming = False
        if fault is not None:
            halt_time = self._safe_halt(fault)
        report = self._report(fault, ferr, n, started, starts, lateness, halt_time, t)
        self.data.last_report = report
        return report

    def _sleep_until(self, due):
        """Wait until ``due`` (clock time), serving the watchdog every ``watchdog_period`` meanwhile
        (steps longer than the period: the streaming loop serves it, not the periodic job)."""
        period = self.config.watchdog_period
        while True:
            left = due - self.clock.time()
            if left <= 0:
                return
            if left > period:
                self.clock.sleep(period)
                self._send(P.watchdog_all())
            else:
                self.clock.sleep_until(due)
                return

    def _safe_halt(self, fault):
        try:
            return self.halt() - (fault.time or self.clock.time())
        except Exception:                                     # the bus itself failed: nothing more to send
            return None

    def _check_end(self, m_end, ferr, n):
        """After the last step: every module's state and position against the last sample."""
        c = self.config
        try:
            states = self.states()
            pos = np.array([P.ack_float(a) for a in self._get_all(P.PARAM["ACT_FPOS"], "ACT_FPOS")])
        except HardwareError as e:
            return Fault("ack timeout", str(e), e.module_id, n - 1, self.clock.time())
        for mid, s in states.items():
            if s & P.FAULT_BITS:
                return Fault("module error", f"module {mid} reported {'|'.join(P.state_names(s & P.FAULT_BITS))} "
                             f"at the end", mid, n - 1, self.clock.time())
        err = np.abs(pos - m_end)
        self._end_error = err
        j = int(np.argmax(err))
        if err[j] > c.following_error:
            return Fault("following error", f"module {c.module_ids[j]} ended {err[j]:.4g} rad from the last "
                         f"sample (bound {c.following_error:g} rad)", c.module_ids[j], n - 1, self.clock.time())
        return None

    def _report(self, fault, ferr, n, started, starts, lateness, halt_time, t):
        end = getattr(self, "_end_error", None)
        self._end_error = None
        vals = ferr[np.isfinite(ferr)]
        mx = float(vals.max()) if vals.size else 0.0
        if end is not None:
            mx = max(mx, float(np.max(end)))
        st = np.asarray(starts, dtype=float)
        slip = float(st[-1] - st[0] - (t[st.size - 1] - t[0])) if st.size else 0.0
        return PlayReport(ok=fault is None and started == n - 1, fault=fault, max_following_error=mx,
                          following_error=ferr, samples=n, steps_started=started,
                          start_times=st - st[0] if st.size else st, lateness=lateness[:max(started, 1)],
                          halt_time=halt_time, log=self.data.log, slip=slip)

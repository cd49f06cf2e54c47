"""Simulated PowerCube modules on python-can's virtual bus: the same frames, answered as a module would.

:class:`SimulatedBus` is a :class:`can.BusABC`: the host side of a private ``virtual`` channel
(unique per instance, so tests never cross-talk). A thread on the other side of the channel runs
one :class:`SimulatedModule` per id; it reads every frame the host sends, decodes it with
:mod:`redkin.hardware.protocol` and answers with the ACKs of the protocol. Use it wherever a
``can.Bus`` goes::

    with SimulatedBus(module_ids=(3, 4, 5, 6), arm=redkin.powercube("lwa")) as bus, \\
            PowerCubeChain(bus, (3, 4, 5, 6), arm) as chain: ...

The module model (per module, :class:`ModuleSpec` static + :class:`SimulatedModule` state):

* **State machine.** Power-on: not homed (``HOME_OK`` clear) unless ``homed=True``; HOME moves to
  ``home_position`` in ``home_time`` and sets ``HOME_OK``; HALT stops at once and sets ``HALTED``;
  any fault sets ``ERROR`` and stops; RESET clears ``ERROR``, ``HALTED``, ``BEYOND_SOFT`` and
  ``COMM_ERROR``. A motion command while not homed, halted or in error is not executed (a module
  not homed also sets ``ERROR``). A target beyond FMINPOS/FMAXPOS is refused with ``ERROR |
  BEYOND_SOFT``.
* **Motion.** FRAMP: a trapezoid at ACT_FRAMPVEL / ACT_FRAMPACC (capped at FMAXVEL / FMAXACC);
  FSTEP: straight to the target in the given time (linear interpolation; slower if that needs more
  than FMAXVEL); FVEL: constant speed, stopped with ``ERROR | BEYOND_SOFT`` at a soft limit; FCUR
  is acknowledged and not executed (no current model). With ``SYNC_MOTION`` in ACT_CONFIG a motion
  command waits for START_MOTION_ALL.
* **Feedback.** ACT_FPOS (and the extended ACKs' position) is the modelled position plus a uniform
  measurement noise of +-``noise`` rad, as float32; ``history`` records (time, position) at every
  frame and tick.
* **Watchdog.** With ``WATCHDOG_ENABLE`` in ACT_CONFIG, the first WATCHDOG broadcast arms it; no
  WATCHDOG for ``watchdog_timeout`` s then stops the module with ``ERROR | COMM_ERROR``.
* **Faults** (:class:`Faults`), all from the module's first motion on (the first motion command
  it executes; in sync-motion mode the first START_MOTION_ALL), so that connecting, reading the
  limits and homing work: ``drop`` a seeded fraction of the frames addressed to the module (no
  action, no ACK; broadcasts always arrive; ``dropped`` records when), ``ack_delay`` every ACK by
  that many s, ``error_at`` s later set ``ERROR`` (and stop), ``silent_at`` s later stop answering
  (and acting), ``drift`` rad/s of position drift.

This is a model for tests and demos, not SCHUNK's firmware: the answers follow the frame layouts
of libm5api (docs/hardware.md); the timing, the behaviour on faults and the values of
``home_time``, ``noise``, ``watchdog_timeout`` and FMAXACC are this model's choices.
"""
from __future__ import annotations

import heapq
import itertools
import math
import numbers
import threading
import uuid
from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Sequence

import can
import numpy as np

from . import protocol as P
from .._typing import ArrayLike
from ..models.arm import ArmModel
from .clock import REAL, RealClock, VirtualClock
from .log import message

__all__ = ["Faults", "ModuleSpec", "SimulatedModule", "SimulatedBus", "DEFAULT_MAX_ACC"]

#: FMAXACC of a simulated module (rad/s^2): a model value (no public source gives the LWA's).
DEFAULT_MAX_ACC = 10.0
#: s from a frame to its ACK on a virtual clock (two 8-byte frames at 1 Mbit/s take about 0.25 ms).
DEFAULT_LATENCY = 2.5e-4

_F32 = np.float32


@dataclass(frozen=True)
class Faults:
    """Faults injected into one simulated module, active from its first motion on (times in s after it).

    ``drop`` a fraction in [0, 1]; ``ack_delay`` s in [0, 60]; ``error_at`` and ``silent_at`` None or s in
    [0, 1e6]; ``drift`` rad/s in [-100, 100]; ``seed`` an integer >= 0. Every field is checked (a number,
    finite, in its range): ``ValueError``/``TypeError`` otherwise.
    """

    drop: float = 0.0
    ack_delay: float = 0.0
    error_at: float | None = None
    silent_at: float | None = None
    drift: float = 0.0
    seed: int = 0

    def __post_init__(self):
        for name, lo, hi, unit, optional in (("drop", 0.0, 1.0, "(a fraction)", False),
                                             ("ack_delay", 0.0, 60.0, "s", False),
                                             ("error_at", 0.0, 1e6, "s", True), ("silent_at", 0.0, 1e6, "s", True),
                                             ("drift", -100.0, 100.0, "rad/s", False)):
            v = getattr(self, name)
            if v is None and optional:
                continue
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise TypeError(f"{name} must be a number{' or None' if optional else ''}, got {v!r}")
            v = float(v)
            if not (math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"{name} must be finite, in [{lo:g}, {hi:g}] {unit}, got {v!r}")
            object.__setattr__(self, name, v)
        if isinstance(self.seed, bool) or not isinstance(self.seed, numbers.Integral) or self.seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")


@dataclass(frozen=True)
class ModuleSpec:
    """A simulated module's fixed data: id, soft limits (rad, rad/s, rad/s^2), power-on state, model values."""

    module_id: int
    min_pos: float = -math.pi
    max_pos: float = math.pi
    max_vel: float = 2.0
    max_acc: float = DEFAULT_MAX_ACC
    position: float = 0.0
    homed: bool = False
    home_position: float = 0.0
    home_time: float = 0.05
    noise: float = 1e-5
    watchdog_timeout: float = 1.0
    faults: Faults = field(default_factory=Faults)

    def __post_init__(self):
        P.check_module_id(self.module_id)
        if not self.min_pos <= self.position <= self.max_pos:
            raise ValueError(f"module {self.module_id}: power-on position {self.position} rad is outside "
                             f"[{self.min_pos}, {self.max_pos}]")


def _trapezoid(d, v, a):
    """Times (accel end, cruise end, total) of a rest-to-rest move of distance d >= 0 at speed v, accel a."""
    if d <= 0:
        return 0.0, 0.0, 0.0
    ta = v / a
    if a * ta * ta >= d:                       # triangle: never reaches v
        ta = math.sqrt(d / a)
        return ta, ta, 2 * ta
    tc = (d - a * ta * ta) / v
    return ta, ta + tc, 2 * ta + tc


class _Motion:
    """One motion from (t0, p0): kind "step", "ramp", "vel", "home" or "hold"."""

    def __init__(self, kind, t0, p0, target=None, duration=0.0, v=0.0, a=0.0):
        self.kind, self.t0, self.p0, self.target = kind, t0, p0, target
        self.v, self.a = v, a
        if kind == "ramp":
            self.times = _trapezoid(abs(target - p0), v, a)
            self.duration = self.times[2]
        else:
            self.duration = duration

    def pos(self, t):
        s = t - self.t0
        if self.kind == "hold" or s <= 0:
            return self.p0
        if self.kind == "vel":
            return self.p0 + self.v * s
        if self.kind in ("step", "home"):
            f = 1.0 if self.duration <= 0 else min(1.0, s / self.duration)
            return self.p0 + (self.target - self.p0) * f
        ta, tc, T = self.times                               # ramp
        sign = 1.0 if self.target >= self.p0 else -1.0
        if s >= T:
            return self.target
        vpk = self.a * ta
        if s < ta:
            d = 0.5 * self.a * s * s
        elif s < tc:
            d = 0.5 * self.a * ta * ta + vpk * (s - ta)
        else:
            r = T - s
            d = abs(self.target - self.p0) - 0.5 * self.a * r * r
        return self.p0 + sign * d

    def done(self, t):
        return self.kind == "hold" or (self.kind != "vel" and t - self.t0 >= self.duration)


class SimulatedModule:
    """The state of one simulated module (mutable); :class:`ModuleSpec` holds its fixed data."""

    def __init__(self, spec: ModuleSpec, t0: float):
        self.spec = spec
        self.min_pos, self.max_pos = _F32(spec.min_pos), _F32(spec.max_pos)
        self.max_vel, self.max_acc = _F32(spec.max_vel), _F32(spec.max_acc)
        self.ramp_vel, self.ramp_acc = self.max_vel, self.max_acc
        self.config = 0
        self.homed = bool(spec.homed)
        self.error = self.halted = self.beyond_soft = self.comm_error = False
        self.motion = _Motion("hold", t0, float(spec.position))
        self.pending = None
        self.watchdog_last: float | None = None
        self.first_motion = None
        self.error_fired = False
        self.history = [(t0, float(spec.position))]
        self.received: list = []               # (time, Request) of every frame the module acted on
        self.dropped: list[float] = []         # times of the frames it dropped (fault injection)
        self._rng = np.random.default_rng(spec.faults.seed)
        self._noise_rng = np.random.default_rng(spec.module_id)

    # -- model --------------------------------------------------------------------------------
    def true_position(self, t: float) -> float:
        p = self.motion.pos(t)
        if self.first_motion is not None and self.spec.faults.drift:
            p += self.spec.faults.drift * (t - self.first_motion)
        return p

    def measured(self, t: float) -> float:
        n = self.spec.noise
        return float(_F32(self.true_position(t) + (self._noise_rng.uniform(-n, n) if n else 0.0)))

    def state(self, t: float) -> int:
        s = 0
        moving = not self.motion.done(t)
        for flag, name in ((self.error, "ERROR"), (self.homed, "HOME_OK"), (self.halted, "HALTED"),
                           (self.comm_error, "COMM_ERROR"), (self.beyond_soft, "BEYOND_SOFT"),
                           (moving, "MOTION"), (not moving, "RAMP_END")):
            if flag:
                s |= P.STATE[name]
        return s

    def silent(self, t: float) -> bool:
        f = self.spec.faults
        return f.silent_at is not None and self.first_motion is not None and t >= self.first_motion + f.silent_at

    def _stop(self, t):
        self.motion = _Motion("hold", t, self.motion.pos(t))
        self.pending = None

    def _fault(self, t, *names):
        self.error = True
        for n in names:
            setattr(self, n, True)
        self._stop(t)

    def tick(self, t: float) -> None:
        """Advance to time t: the watchdog, the timed faults, soft limits of a velocity move, the homing end."""
        f = self.spec.faults
        # timed events act at their own time, however late this thread notices them
        if (self.watchdog_last is not None and self.config & P.CONFIG["WATCHDOG_ENABLE"]
                and t - self.watchdog_last > self.spec.watchdog_timeout and not self.error):
            self._fault(self.watchdog_last + self.spec.watchdog_timeout, "comm_error")
        if f.error_at is not None and self.first_motion is not None and not self.error_fired \
                and t >= self.first_motion + f.error_at:
            self.error_fired = True
            self._fault(self.first_motion + f.error_at)
        if self.motion.kind == "vel":
            p = self.motion.pos(t)
            if p < self.min_pos or p > self.max_pos:
                self.motion = _Motion("hold", t, float(np.clip(p, self.min_pos, self.max_pos)))
                self._fault(t, "beyond_soft")
        if self.motion.kind == "home" and self.motion.done(t):
            self.homed = True
            self.motion = _Motion("hold", t, self.motion.target)
        self.history.append((t, self.true_position(t)))

    def _start(self, t, m):
        if self.first_motion is None:
            self.first_motion = t
        self.motion = m

    def _motion(self, t, mode, value, time_ms):
        """A motion command: the _Motion to start (now, or on START_MOTION_ALL), or None if refused."""
        base = {v: k for k, v in P.MOTION.items()} | {v: k for k, v in P.MOTION_EXTENDED.items()}
        kind = base.get(mode)
        if kind is None or self.error or self.halted:
            return None
        if not self.homed:
            self._fault(t)
            return None
        p0 = self.motion.pos(t)
        if kind in ("FRAMP", "FSTEP") and not self.min_pos <= _F32(value) <= self.max_pos:
            self._fault(t, "beyond_soft")
            return None
        if kind == "FRAMP":
            return _Motion("ramp", t, p0, float(value), v=float(min(self.ramp_vel, self.max_vel)),
                           a=float(min(self.ramp_acc, self.max_acc)))
        if kind == "FSTEP":
            T = max(time_ms / 1000.0, abs(value - p0) / float(self.max_vel))
            m = _Motion("step", t, p0, float(value), duration=T)
            m.step_time = time_ms / 1000.0
            return m
        if kind == "FVEL":
            return _Motion("vel", t, p0, v=float(np.clip(value, -self.max_vel, self.max_vel)))
        return _Motion("hold", t, p0)                       # FCUR: no current model

    def handle(self, req: P.Request, t: float) -> bytes | None:
        """Act on a host request at time t; the ACK data to send, or None (broadcast, dropped, silent)."""
        if self.silent(t):
            return None
        if req.kind != "all" and self.spec.faults.drop and self.first_motion is not None \
                and self._rng.random() < self.spec.faults.drop:
            self.dropped.append(t)
            return None
        self.received.append((t, req))
        c = req.command
        if req.kind == "all":
            if c == P.CMD["HALT"]:
                self.halted = True
                self._stop(t)
            elif c == P.CMD["WATCHDOG"]:
                self.watchdog_last = t
            elif c == P.CMD["START_MOTION_ALL"] and self.pending is not None:
                m, self.pending = self.pending, None
                m.t0, m.p0 = t, self.motion.pos(t)
                if m.kind == "ramp":
                    m.times = _trapezoid(abs(m.target - m.p0), m.v, m.a)
                    m.duration = m.times[2]
                elif m.kind == "step":                      # from where it is now, in the step's own time
                    m.duration = max(m.step_time, abs(m.target - m.p0) / float(self.max_vel))
                self._start(t, m)
            elif c == P.CMD["RESET"]:
                self._reset(t)
            return None
        if req.kind == "get":
            if c != P.CMD["GET_EXTENDED"] or req.param is None:
                return None
            return bytes((c, req.param)) + self._read(req.param, t)
        # set
        if c in (P.CMD["RESET"], P.CMD["HOME"], P.CMD["HALT"]) and req.param is None:
            if c == P.CMD["RESET"]:
                self._reset(t)
            elif c == P.CMD["HALT"]:
                self.halted = True
                self._stop(t)
            elif not (self.error or self.halted):
                self.motion = _Motion("home", t, self.motion.pos(t), self.spec.home_position,
                                      duration=self.spec.home_time)
            return bytes((c,))
        if c == P.CMD["SET_EXTENDED"] and req.param is not None and len(req.payload) >= 4:
            self._write(req.param, req.payload[:4])
            return bytes((c, req.param))
        if c == P.CMD["SET_MOTION"] and req.param is not None and len(req.payload) >= 4:
            p_before = self.measured(t)
            value = float(np.frombuffer(req.payload[:4], "<f4")[0])
            time_ms = int(np.frombuffer(req.payload[4:6], "<i2")[0]) if len(req.payload) >= 6 else 0
            m = self._motion(t, req.param, value, time_ms)
            if m is not None:
                if self.config & P.CONFIG["SYNC_MOTION"]:
                    self.pending = m
                else:
                    self._start(t, m)
            data = bytes((c, req.param))
            if req.param in P.MOTION_EXTENDED.values():
                data += np.float32(p_before).tobytes() + bytes((P.state_to_short_state(self.state(t)), 0))
            return data
        return None

    def _reset(self, t):
        self.error = self.halted = self.beyond_soft = self.comm_error = False
        self.watchdog_last = None
        self._stop(t)

    def _read(self, param, t) -> bytes:
        R = P.PARAM
        if param == R["ACT_STATE"]:
            return int(self.state(t)).to_bytes(4, "little")
        if param == R["ACT_CONFIG"]:
            return int(self.config).to_bytes(4, "little")
        vals = {R["ACT_FPOS"]: lambda: self.measured(t), R["ACT_FMINPOS"]: lambda: self.min_pos,
                R["ACT_FMAXPOS"]: lambda: self.max_pos, R["ACT_FMAXVEL"]: lambda: self.max_vel,
                R["ACT_FMAXACC"]: lambda: self.max_acc,
                R["ACT_FVEL"]: lambda: (self.motion.pos(t + 1e-4) - self.motion.pos(t)) / 1e-4}
        return np.float32(vals[param]() if param in vals else 0.0).tobytes()

    def _write(self, param, raw):
        R = P.PARAM
        if param == R["ACT_CONFIG"]:
            self.config = int.from_bytes(raw, "little")
            return
        v = np.frombuffer(raw, "<f4")[0]
        attr = {R["ACT_FMINPOS"]: "min_pos", R["ACT_FMAXPOS"]: "max_pos", R["ACT_FMAXVEL"]: "max_vel",
                R["ACT_FMAXACC"]: "max_acc", R["ACT_FRAMPVEL"]: "ramp_vel", R["ACT_FRAMPACC"]: "ramp_acc"}.get(param)
        if attr is not None and math.isfinite(float(v)):
            setattr(self, attr, _F32(v))


class SimulatedBus(can.BusABC):
    """Simulated PowerCube modules behind a python-can bus: ``send``/``recv`` as any ``can.Bus``.

    Parameters
    ----------
    module_ids : sequence of int
        Module ids (1..31), in chain order (joint 1 first).
    arm : ArmModel, optional
        Sets each module's FMINPOS/FMAXPOS (``arm.limits``) and FMAXVEL (``arm.speed_limits``) in
        joint coordinates; default +-pi rad and 2 rad/s.
    positions : (n,) rad, optional
        Power-on positions (default 0).
    homed : bool
        Modules power on homed (absolute encoders) or not (default).
    faults : dict {module_id: Faults}, optional
    channel : str, optional
        The virtual channel (default a fresh unique name; real clock only).
    tick : float
        s between the model's ticks when no frame arrives (default 2 ms).
    clock : RealClock or VirtualClock, optional
        The modules' clock (:mod:`redkin.hardware.clock`). Default the real clock: the modules are a
        thread on the far side of a python-can ``virtual`` channel. On a :class:`VirtualClock` there is
        no thread: every frame is answered when it is sent, its ACK delivered ``latency`` s (virtual)
        later, and the modules tick every ``tick`` s of virtual time; a
        :class:`~redkin.hardware.PowerCubeChain` on this bus takes the same clock, so frames and
        timing are the same on every run.
    latency : float
        s from a frame to its ACK on a virtual clock (default :data:`DEFAULT_LATENCY`); on the real
        clock the thread's own.
    **spec
        Other :class:`ModuleSpec` fields for every module (``noise``, ``watchdog_timeout``,
        ``home_time``, ``max_acc``, ``min_pos``/``max_pos``/``max_vel`` as (n,) sequences ...).

    Notes
    -----
    ``modules`` maps id -> :class:`SimulatedModule` (read them under ``with bus.lock:``);
    ``time()`` is the model's clock (s since the epoch, as python-can's timestamps).

    Examples
    --------
    >>> import redkin
    >>> from redkin.hardware import protocol as P
    >>> with SimulatedBus((3,), redkin.powercube("lwa")) as bus:
    ...     bus.send(can.Message(arbitration_id=0x0C3, data=bytes([0x0A, 0x46]), is_extended_id=False))
    ...     ack = P.decode_ack(bus.recv(timeout=1.0))
    >>> round(P.ack_float(ack), 6)          # FMAXPOS of joint 1 (LWA: 3.1415 rad)
    3.1415
    """

    def __init__(self, module_ids: Sequence[int] = (3, 4, 5, 6), arm: ArmModel | None = None, *,
                 positions: ArrayLike | None = None, homed: bool = False,
                 faults: Mapping[int, Faults] | None = None,
                 channel: str | None = None, tick: float = 0.002, clock: RealClock | VirtualClock | None = None, latency: float = DEFAULT_LATENCY, **spec: Any):
        ids = tuple(P.check_module_id(m) for m in module_ids)
        if len(set(ids)) != len(ids):
            raise ValueError(f"module ids must be distinct, got {ids}")
        self.clock = REAL if clock is None else clock
        if self.clock.virtual and channel is not None:
            raise ValueError("a virtual clock needs no channel: the modules answer in the sender's thread")
        self.latency = float(latency)
        if not (math.isfinite(self.latency) and 0 <= self.latency <= 1.0):
            raise ValueError(f"latency must be in [0, 1] s, got {latency!r}")
        n = len(ids)
        per: dict[str, np.ndarray] = {}
        if arm is not None and n > 4:
            raise ValueError(f"an arm has 4 joints; {n} module ids given: {ids}")
        if arm is not None:
            lim = np.asarray(arm.limits)
            per.update(min_pos=lim[:n, 0], max_pos=lim[:n, 1], max_vel=np.asarray(arm.speed_limits)[:n])
        if positions is not None:
            per["position"] = np.asarray(positions, dtype=float).reshape(n)
        for k in ("min_pos", "max_pos", "max_vel", "max_acc", "position"):
            if k in spec and np.ndim(spec[k]) == 1:
                per[k] = np.asarray(spec.pop(k), dtype=float)
        faults = dict(faults or {})
        unknown = set(faults) - set(ids)
        if unknown:
            raise ValueError(f"faults given for modules {sorted(unknown)} that are not on the bus {ids}")
        t0 = self.clock.time()
        self.modules = {}
        for k, mid in enumerate(ids):  # type: ignore[assignment]  # a new k
            kw = {key: float(v[k]) for key, v in per.items()}
            self.modules[mid] = SimulatedModule(ModuleSpec(mid, **{**spec, **kw, "homed": homed,
                                                                   "faults": faults.get(mid, Faults())}), t0)
        self.lock = threading.RLock()
        self.module_ids = ids
        self.tick = float(tick)
        self._last = t0                                     # the modules' time never goes back
        self._pending: list = []                              # (send time, message) of delayed ACKs (real clock)
        self._outbox: list = []                              # heap (delivery time, seq, message) (virtual clock)
        self._seq = itertools.count()
        self._thread = self._ticks = None
        if self.clock.virtual:
            self.channel_name = channel = f"redkin-sim-virtual-{uuid.uuid4().hex}"
            self._host = self._side = None
            self._ticks = self.clock.every(self.tick, self._tick_all, "redkin-sim")
            self.channel_info = f"redkin simulated PowerCube modules {ids} on a virtual clock"
        else:
            self.channel_name = channel or f"redkin-sim-{uuid.uuid4().hex}"
            self._host = can.Bus(interface="virtual", channel=self.channel_name)
            self._side = can.Bus(interface="virtual", channel=self.channel_name)
            self._running = True
            self._thread = threading.Thread(target=self._run, name=f"redkin-sim-{ids}", daemon=True)
            self.channel_info = f"redkin simulated PowerCube modules {ids} on virtual channel {self.channel_name}"
        super().__init__(channel=self.channel_name)
        if self._thread is not None:
            self._thread.start()

    def time(self) -> float:
        """The model's clock (s since the epoch)."""
        return self.clock.time()

    def set_faults(self, module_id: int, **faults: Any) -> None:
        """Replace some :class:`Faults` fields of one module now (e.g. ``error_at=0.2``)."""
        with self.lock:
            m = self.modules[module_id]
            m.spec = replace(m.spec, faults=replace(m.spec.faults, **faults))

    # -- can.BusABC ---------------------------------------------------------------------------
    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if self._host is not None:
            self._host.send(msg, timeout)
            return
        if self._is_shutdown:
            raise can.CanOperationError("the simulated bus is shut down")
        with self.lock:                                     # virtual clock: answered now, ACK queued
            t = self._advance(self.clock.time())
            if not msg.is_error_frame and not msg.is_extended_id:
                self._handle(msg, t)

    def recv(self, timeout: float | None = None) -> can.Message | None:
        if self._host is not None:
            return super().recv(timeout)
        clock = self.clock                                  # virtual clock: wait (virtually) for the next ACK
        deadline = math.inf if timeout is None else clock.time() + max(0.0, float(timeout))
        while True:
            with self.lock:
                if self._outbox and self._outbox[0][0] <= clock.time():
                    return heapq.heappop(self._outbox)[2]
                nxt = self._outbox[0][0] if self._outbox else math.inf
            until = min(nxt, deadline)
            if until == math.inf or clock.time() >= deadline:
                return None
            clock.sleep_until(until)

    def _recv_internal(self, timeout):
        return self._host.recv(timeout), False

    def shutdown(self) -> None:
        if self._is_shutdown:
            return
        if self._ticks is not None:
            self._ticks.cancel()
        if self._thread is not None:
            self._running = False
            if self._thread.is_alive() and self._thread is not threading.current_thread():
                self._thread.join(timeout=2.0)
            self._host.shutdown()  # type: ignore[union-attr]  # a real clock (a thread): set
            self._side.shutdown()  # type: ignore[union-attr]
        super().shutdown()

    # -- the modules' side --------------------------------------------------------------------
    def _advance(self, t):
        """Tick every module to ``t`` (never back: a frame noticed late acts when the modules saw it)."""
        t = max(self._last, float(t))
        self._last = t
        for m in self.modules.values():
            m.tick(t)
        return t

    def _tick_all(self):
        with self.lock:
            self._advance(self.clock.time())

    def _run(self):
        now = self.clock.time
        while self._running:
            wait = self.tick
            if self._pending:
                wait = max(0.0, min(wait, min(ts for ts, _ in self._pending) - now()))
            try:
                msg = self._side.recv(timeout=wait)
            except can.CanError:
                return
            # a frame acts at its bus time (python-can's timestamp when it was sent), so that a delay of
            # this thread changes when ACKs leave, not what the modelled module did
            with self.lock:
                t = self._advance(now() if msg is None else float(msg.timestamp))
                if msg is not None and not msg.is_error_frame and not msg.is_extended_id:
                    self._handle(msg, t)
                due = [item for item in self._pending if item[0] <= now()]
                for item in due:
                    self._pending.remove(item)
            for _, out in due:
                self._transmit(out)

    def _handle(self, msg, t):
        try:
            req = P.decode_request(msg)
        except ValueError:
            return
        targets = self.modules.values() if req.kind == "all" else \
            [self.modules[req.module_id]] if req.module_id in self.modules else []
        for m in targets:
            data = m.handle(req, t)
            if data is None:
                continue
            delay = m.spec.faults.ack_delay if m.first_motion is not None else 0.0
            if self._host is None:
                at = t + self.latency + delay
                heapq.heappush(self._outbox, (at, next(self._seq),
                                              message(P.ack_frame(m.spec.module_id, data), timestamp=at, rx=True)))
                continue
            out = message(P.ack_frame(m.spec.module_id, data))
            if delay > 0:
                self._pending.append((t + delay, out))
            else:
                self._transmit(out)

    def _transmit(self, out):
        try:
            self._side.send(out)
        except can.CanError:
            pass

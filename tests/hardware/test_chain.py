"""PowerCubeChain on simulated modules: reset/home/move, playing eq. (43), every fault -> HALT, refusals.

The chain and the simulated modules run on one VirtualClock (hardware.cases.sim_chain): the frames and
their times are the same on every run, however loaded the machine, so the timing is asserted exactly.
The real-time measurements (lateness, fault-to-HALT latency on the real clock) are in
benchmarks/bench_hardware.py.
"""
from types import SimpleNamespace

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.hardware import Faults, HardwareError, PowerCubeChain, SafetyError, SimulatedBus, VirtualClock
from redkin.hardware import protocol as P
from redkin.hardware.log import message
from redkin.planning.paths import Path

from hardware.cases import ARM, EQ43_MAX_ACC, IDS, sim_chain

S = P.STATE
DT = 0.01
EQ43 = dict(max_acc=EQ43_MAX_ACC)


def head(traj, n):
    """The first n samples of a trajectory (an object with t, q, ok)."""
    return SimpleNamespace(t=traj.t[:n], q=traj.q[:n], ok=traj.valid[:n])


def motion_received(bus, after=None):
    """(time, module, request) of every motion frame the simulated modules received (the bus side)."""
    out = []
    with bus.lock:
        for mid, m in bus.modules.items():
            for t, r in m.received:
                moves = r.command == P.CMD["SET_MOTION"] or (r.kind == "all" and r.command == P.CMD["START_MOTION_ALL"])
                if moves and (after is None or t > after):
                    out.append((t, mid, r))
    return out


def commands_received(bus):
    """Every request but a GET that reached a module: anything that could move or change it."""
    with bus.lock:
        return [(mid, r) for mid, m in bus.modules.items() for _, r in m.received if r.kind != "get"]


# -- life cycle -----------------------------------------------------------------------------------
def test_opening_only_reads_then_reset_home_positions_move_to():
    clock = VirtualClock()
    with SimulatedBus(IDS, ARM, home_time=0.05, noise=0.0, clock=clock) as bus, \
            PowerCubeChain(bus, IDS, ARM) as chain:
        assert chain.clock is clock
        assert chain.log.commands() == [] and commands_received(bus) == []      # open: GETs only
        assert chain.data.limits.max_pos == (np.float32(3.1415), np.float32(1.97), np.float32(1.97), np.float32(1.97))
        assert chain.data.limits.max_acc == (10.0,) * 4
        with pytest.raises(HardwareError, match=r"module 3 is not ready to move .*call home\(\)"):
            chain.move_to([0.3, -0.2, 0.1, 0.4])
        assert chain.log.motion_frames() == [] and chain.log.commands() == []
        chain.reset()                                     # the first command enables sync motion and the watchdog
        with bus.lock:
            conf = [m.config for m in bus.modules.values()]
        assert all(c & P.CONFIG["SYNC_MOTION"] and c & P.CONFIG["WATCHDOG_ENABLE"] for c in conf)
        chain.home()
        assert all(s & S["HOME_OK"] for s in chain.states().values())
        target = [0.3, -0.2, 0.1, 0.4]
        q = chain.move_to(target, speed=1.0)
        assert np.allclose(q, target, atol=1e-6)
        with bus.lock:                                   # one START, one speed scale: every joint arrives together
            ends = [m.motion.t0 + m.motion.duration for m in bus.modules.values()]
            speeds = [m.ramp_vel for m in bus.modules.values()]
        assert max(ends) - min(ends) < 1e-6                              # float32 ramp speeds
        assert speeds == pytest.approx([0.75, 0.5, 0.25, 1.0], rel=1e-6)     # |d| / max|d| * 1.0 rad/s
        with pytest.raises(SafetyError, match="above the upper limit 1.97"):
            chain.move_to([0, 2.5, 0, 0])


def test_one_clock_for_the_chain_and_its_modules():
    with SimulatedBus((3,), clock=VirtualClock()) as bus:
        with pytest.raises(ValueError, match="one clock"):
            PowerCubeChain(bus, IDS, ARM, clock=VirtualClock())


def test_the_chain_serves_the_watchdog_and_modules_stop_when_the_host_dies():
    clock = VirtualClock()
    with SimulatedBus(IDS, ARM, homed=True, watchdog_timeout=0.2, clock=clock) as bus:
        chain = PowerCubeChain(bus, IDS, ARM).open()
        chain.reset()                                    # enables the watchdog and starts serving it
        clock.sleep(0.5)                                 # idle 2.5x the watchdog timeout: served by the periodic job
        assert not any(s & S["ERROR"] for s in chain.states().values())
        bus.send(message(P.move_velocity(3, 0.5), timestamp=clock.time()))
        bus.send(message(P.start_motion_all(), timestamp=clock.time()))
        chain.close()                                    # the host "dies": nobody serves the watchdog
        clock.sleep(0.4)
        with bus.lock:
            m = bus.modules[3]
            s, t_stop, served = m.state(clock.time()), m.motion.t0, m.watchdog_last
        assert s & S["ERROR"] and s & S["COMM_ERROR"] and not s & S["MOTION"]
        assert t_stop - served == pytest.approx(0.2, abs=1e-9)
        wd = [m.timestamp for m in chain.log.sent() if m.arbitration_id == 0x100 and m.data[0] == P.CMD["WATCHDOG"]]
        assert np.diff(wd).max() == pytest.approx(chain.config.watchdog_period, abs=1e-9)


def test_steps_longer_than_the_watchdog_timeout_keep_it_served():
    t = np.array([0.0, 0.4, 0.8])
    q = np.array([[0.0, 0.0, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0], [0.2, 0.05, 0.0, 0.0]])
    with sim_chain(np.zeros(4), sim_options=dict(watchdog_timeout=0.2)) as (bus, chain):
        rep = chain.play(SimpleNamespace(t=t, q=q))                 # 0.4 s steps, twice the watchdog timeout
    assert rep.ok, rep.summary()
    wd = [m.timestamp for m in rep.log.sent() if m.arbitration_id == 0x100 and m.data[0] == P.CMD["WATCHDOG"]]
    # every period, give or take one ACK's latency (the step's FSTEPs are acknowledged before the wait)
    assert np.max(np.diff(wd)) <= chain.config.watchdog_period + bus.latency + 1e-9 < 0.2


# -- playing eq. (43) -----------------------------------------------------------------------------
def snapshot(bus):
    with bus.lock:
        return {mid: SimpleNamespace(history=np.array(m.history), first=m.first_motion, received=list(m.received),
                                     noise=m.spec.noise) for mid, m in bus.modules.items()}


@pytest.fixture(scope="module")
def played(traj):
    with sim_chain(traj.q[0], sim_options=EQ43) as (bus, chain):
        rep = chain.play(traj)
        mods = snapshot(bus)
    return rep, mods


def test_play_eq43_follows_the_trajectory(played, traj):
    rep, mods = played
    assert rep.ok and rep.fault is None and rep.steps_started == traj.t.size - 1, rep.summary()
    # each ACK reports the position it was at (noise 1e-5 rad, float32): nothing the timing cannot explain
    assert rep.max_following_error < 3e-5
    # the modules' recorded positions against the trajectory, on the modules' clock from their first step:
    # straight lines between the float32 targets, each step started on time (one clock: no lateness)
    t_rel = traj.t - traj.t[0]
    for j, mid in enumerate(IDS):
        h = mods[mid].history
        h = h[(h[:, 0] >= mods[mid].first) & (h[:, 0] <= mods[mid].first + t_rel[-1])]
        targets = np.r_[traj.q[0, j], traj.q[1:, j].astype(np.float32)]   # from where it was, to float32 targets
        want = np.interp(h[:, 0] - mods[mid].first, t_rel, targets)
        assert h.shape[0] > 1000
        assert np.max(np.abs(h[:, 1] - want)) < 1e-9, mid
    end = [mods[mid].history[-1, 1] for mid in IDS]
    assert np.allclose(end, traj.q[-1], atol=1e-6)


def test_play_fstep_frames_and_timing(played, traj):
    rep, mods = played
    n = traj.t.size
    for j, mid in enumerate(IDS):
        steps = [r for _, r in mods[mid].received if r.command == P.CMD["SET_MOTION"]]
        assert len(steps) == n - 1 and all(r.param == 0x10 for r in steps)
        pos = np.array([np.frombuffer(r.payload[:4], "<f4")[0] for r in steps])
        ms = [int(np.frombuffer(r.payload[4:6], "<i2")[0]) for r in steps]
        assert np.array_equal(pos, traj.q[1:, j].astype(np.float32)) and set(ms) == {10}
        starts = [t for t, r in mods[mid].received if r.kind == "all" and r.command == P.CMD["START_MOTION_ALL"]]
        assert len(starts) == n - 1
        assert np.allclose(np.array(starts) - starts[0], traj.t[:-1] - traj.t[0], rtol=0, atol=1e-9)
    # each step's FSTEPs precede its START_MOTION_ALL; the STARTs are exactly the trajectory's times apart
    sent = [m for m in rep.log.sent() if P.is_motion(m)]
    kinds = ["S" if m.arbitration_id == 0x100 else "F" for m in sent]
    assert "".join(kinds) == "FFFFS" * (n - 1)
    assert np.allclose(rep.start_times, traj.t[:-1] - traj.t[0], rtol=0, atol=1e-9)
    assert np.all(rep.lateness == 0) and abs(rep.slip) < 1e-9
    wd = [m for m in rep.log.sent() if m.arbitration_id == 0x100 and m.data[0] == P.CMD["WATCHDOG"]]
    assert len(wd) >= n - 1


def test_a_late_host_delays_the_rest_and_never_asks_for_more_speed(traj):
    """P4: the host stalls (40 ms, three times: a loaded machine). The rest of the trajectory is delayed, each
    step still gets its own time (START i >= START i-1 + dt), so the modules never move faster than the
    checked step speeds and nothing is reported as a following error."""
    clock = VirtualClock()
    stalls = {30: 0.04, 31: 0.04, 120: 0.025}

    def stall(i):
        clock.sleep(stalls.get(i, 0.0))
    with sim_chain(traj.q[0], sim_options=EQ43, clock=clock) as (bus, chain):
        rep = chain.play(traj, on_sample=stall)
        mods = snapshot(bus)
    assert rep.ok, rep.summary()
    assert rep.max_following_error < 3e-5
    assert np.all(np.diff(rep.start_times) >= DT - 1e-9)
    # a stall longer than the step running delays every later step by the difference (+ the FSTEPs' ACK time)
    assert rep.slip == pytest.approx(sum(s - DT + bus.latency for s in stalls.values()), abs=1e-9)
    sent = np.vstack([traj.q[:1], traj.q[1:].astype(np.float32)])      # the targets as sent (float32)
    step_speed = np.abs(np.diff(sent, axis=0)).max(axis=0) / DT
    for j, mid in enumerate(IDS):
        h = mods[mid].history
        h = h[h[:, 0] >= mods[mid].first]
        dt = np.diff(h[:, 0])
        v = np.abs(np.diff(h[:, 1]))[dt > 1e-9] / dt[dt > 1e-9]       # records at one time: several frames then
        assert v.max() <= step_speed[j] * (1 + 1e-6), mid


# -- faults -> HALT -------------------------------------------------------------------------------
FAULTS = {
    "drop": (Faults(drop=0.2, seed=3), "ack timeout"),
    "delay": (Faults(ack_delay=0.6), "ack timeout"),
    "error": (Faults(error_at=0.2), "module error"),
    "silent": (Faults(silent_at=0.2), "ack timeout"),
    "drift": (Faults(drift=0.5), "following error"),
}
ACK = 0.1


def injected_at(name, m):
    """When the fault began on the module (its clock): what the HALT time is measured from."""
    return {"drop": lambda: m.dropped[0], "delay": lambda: m.first_motion, "error": lambda: m.first_motion + 0.2,
            "silent": lambda: m.first_motion + 0.2, "drift": lambda: m.first_motion + 0.05 / 0.5}[name]()


@pytest.mark.parametrize("name", list(FAULTS))
def test_each_fault_halts_every_module_in_time_and_is_named(name, traj):
    fault, kind = FAULTS[name]
    with sim_chain(traj.q[0], faults={5: fault}, sim_options=EQ43, ack_timeout=ACK, following_error=0.05) \
            as (bus, chain):
        rep = chain.play(traj)
        chain.clock.sleep(0.05)
        with bus.lock:
            t0 = injected_at(name, bus.modules[5])
            halted = {mid: m.halted for mid, m in bus.modules.items()}
    assert not rep.ok and rep.fault.kind == kind and rep.fault.module_id == 5, rep.summary()
    assert "module 5" in rep.fault.message and 1 <= rep.fault.sample < traj.t.size
    assert f"sample {rep.fault.sample}" in rep.fault.message
    halts = [m for m in rep.log.sent() if P.decode_request(m).command == P.CMD["HALT"]]
    t_halt = halts[0].timestamp
    assert halts[0].arbitration_id == 0x100                            # the broadcast first ...
    assert sorted(m.arbitration_id for m in halts[1:]) == [0x0E0 + i for i in IDS]   # ... then each module
    # stated: HALT within one step period plus the ACK timeout of the fault's start, at once on detection
    assert t0 <= t_halt <= t0 + DT + ACK + 1e-9, (t_halt - t0)
    assert rep.halt_time == 0.0 and rep.fault.time == t_halt
    assert all(halted[mid] for mid in IDS if not (name == "silent" and mid == 5))
    assert rep.log.motion_frames(after=t_halt) == []                   # the host sent nothing that moves
    assert motion_received(bus, after=t_halt) == []                    # and nothing that moves reached a module


def test_the_faults_halt_at_the_same_times_on_every_run(traj):
    runs = []
    for _ in range(2):
        with sim_chain(traj.q[0], faults={4: Faults(drop=0.1, seed=7)}, sim_options=EQ43) as (bus, chain):
            rep = chain.play(traj)
        runs.append([(m.timestamp - rep.log[0].timestamp, m.arbitration_id, bytes(m.data)) for m in rep.log])
    assert runs[0] == runs[1] and len(runs[0]) > 100


@pytest.mark.parametrize("exc, kind", [(KeyboardInterrupt, "interrupted"), (RuntimeError("camera lost"), "exception")])
def test_ctrl_c_and_exceptions_halt_and_propagate(exc, kind, traj):
    def on_sample(i):
        if i == 20:
            raise exc
    with sim_chain(traj.q[0], sim_options=EQ43) as (bus, chain):
        with pytest.raises(type(exc) if isinstance(exc, BaseException) else exc):
            chain.play(traj, on_sample=on_sample)
        rep = chain.data.last_report
        chain.clock.sleep(0.03)
        with bus.lock:
            assert all(m.halted for m in bus.modules.values())
    assert rep.fault.kind == kind and rep.steps_started == 20 and not rep.ok
    if kind == "exception":
        assert "camera lost" in rep.fault.message
    t_halt = next(m.timestamp for m in rep.log.sent() if m.arbitration_id == 0x100 and m.data[0] == P.CMD["HALT"])
    assert rep.log.motion_frames(after=t_halt) == [] and motion_received(bus, after=t_halt) == []


# -- refusals: nothing moves, nothing changes -----------------------------------------------------
def refused(traj_like, q0, match, sim_options=None, arm=None, **play):
    with sim_chain(q0, sim_options={**EQ43, **(sim_options or {})}, **({} if arm is None else {"arm": arm})) \
            as (bus, chain):
        with pytest.raises(SafetyError, match=match) as e:
            chain.play(traj_like, **play)
        chain.clock.sleep(0.02)
        assert chain.log.commands() == []                              # only reads, counted on the host ...
        assert commands_received(bus) == []                            # ... and at the modules
    return e.value


#: Two self-collision-free samples whose 2 s step swings the tool through the floor (12.8 cm deep at mid-step by
#: dense sampling: tests/hardware/test_safety.py), and a turn of the base from the same start with the tool up.
SWING = np.array([[0.0, 0.35, -1.76, 1.29], [0.0, 0.35, -1.76, -1.93]])
UP = np.array([1.0, 0.35, -1.76, 1.8])


def test_play_refuses_a_motion_through_the_arm_itself_between_clear_samples():
    """Issue 21: chain.play (no scene) proves the whole motion clear of the arm itself and the floor before any
    frame: the swing through the floor is refused (nothing but reads, nothing at the modules); the base turn
    plays, and move_to (the modules' own ramp) refuses the swing too."""
    from redkin.obstacles import self_clearance
    s = np.linspace(0.0, 1.0, 2001)[:, None]
    assert self_clearance(ARM, SWING).min() > 0.04 and self_clearance(ARM, SWING[0] + s * (SWING[1] - SWING[0])).min() < -0.1
    e = refused(SimpleNamespace(t=[0.0, 2.0], q=SWING), SWING[0], r"the motion from sample 0 \(t = 0 s\) to sample 1 "
                r"\(t = 2 s\) hits itself: the clearance of link C-D \(l4\) / floor")
    assert (e.sample, e.limit) == (1, "self_collision")
    with sim_chain(SWING[0], sim_options=EQ43) as (bus, chain):
        with pytest.raises(SafetyError, match=r"the move: the motion from sample 0 .* hits itself"):
            chain.move_to(SWING[1], speed=0.5)
        assert chain.log.commands() == [] and commands_received(bus) == []
        assert self_clearance(ARM, SWING[0] + s * (UP - SWING[0])).min() > 0.01
        rep = chain.play(SimpleNamespace(t=[0.0, 2.0], q=np.stack([SWING[0], UP])))
    assert rep.ok
    # the approach move (play(..., approach=True)) from the swing's start to its end: refused before its first frame
    e = refused(SimpleNamespace(t=[0.0, 1.0], q=np.stack([SWING[1], SWING[1]])), SWING[0],
                r"hits itself: .*link C-D \(l4\) / floor", approach=True)
    assert e.limit == "self_collision"


def test_a_trajectory_over_the_arm_limit_is_refused_with_zero_motion_frames(traj):
    over = redkin.powercube().track(paths.eq43(), 0.01, "manipulability")          # the paper's arm: q3 past 1.97
    e = refused(over, traj.q[0], r"sample 0 .*q3 = 2.* above the upper limit 1.97 rad \(arm limits\)")
    assert (e.sample, e.joint) == (0, 2)


def test_a_trajectory_over_the_speed_limit_is_refused(traj):
    fast = ARM.track(Path(paths.eq43().fn, 2.0, 0.3, "eq43"), 0.01, "limits", (1, 1))   # period 3 s: 2.46 rad/s
    assert fast.valid.all()
    e = refused(fast, fast.q[0], r"q\d \(joint \d\) would move at [\d.]+ rad/s, above its limit 2 rad/s")
    assert e.limit == "arm speed"


def test_eq43_is_refused_by_modules_of_the_default_fmaxacc(traj):
    # q2 accelerates at up to 12.8 rad/s^2, the modules allow 10 (read back)
    e = refused(traj, traj.q[0], r"module 4 \(q2\) would accelerate at .* rad/s\^2, above the module's FMAXACC 10",
                sim_options=dict(max_acc=10.0))
    assert (e.module_id, e.limit) == (4, "FMAXACC")
    # second differences, independently: the largest over the module's 10 rad/s^2 is where it is refused
    v = np.diff(traj.q, axis=0) / DT
    a = np.abs(np.diff(v, axis=0)) / DT
    assert e.sample == 1 + int(np.argmax((a > 10.0).any(axis=1)))


def test_the_arm_acceleration_limits_are_enforced(traj):
    # q2 accelerates at up to 12.8 rad/s^2 (three-point second differences): an arm limit of 10 refuses it where
    # the second differences, computed here independently, first exceed 10 rad/s^2
    weak = ARM.with_limits(accel_limits=[10.0] * 4)
    a = np.abs(np.diff(np.diff(traj.q, axis=0) / DT, axis=0)) / DT
    i, j = np.argwhere(a > 10.0)[0]
    e = refused(traj, traj.q[0], rf"q{j + 1} \(joint {j + 1}\) would accelerate at .* above its limit 10 rad/s\^2 "
                                 r"\(arm acceleration limit\)", arm=weak)
    assert (e.sample, e.joint, e.limit) == (i + 1, j, "arm acceleration")


def test_a_trajectory_over_a_torque_limit_is_refused_with_zero_motion_frames(traj):
    # q2's limit just under the peak torque of the trajectory (Trajectory.tau, the planning layer's torques)
    peak = np.nanmax(np.abs(traj.tau), axis=0)
    weak = ARM.with_dynamics(torque_limits=[*peak[:1] + 1, 0.95 * peak[1], *peak[2:] + 1])
    e = refused(traj, traj.q[0], r"q2 \(joint 2\) needs .* N m, beyond its torque limit", arm=weak)
    assert (e.joint, e.limit) == (1, "torque")


def test_the_modules_own_limits_are_read_back_and_enforced(traj):
    # q3 of the trajectory goes down to 1.813 rad; module 5 allows 1.85 and up only
    e = refused(traj, traj.q[0], r"module 5 as 1.84\d* rad, below the module's FMINPOS 1.85 rad",
                sim_options=dict(min_pos=[-3.1415, -1.97, 1.85, -1.97]))
    assert (e.module_id, e.limit) == (5, "FMINPOS")
    e = refused(traj, traj.q[0], r"module 3 \(q1\) would move at 1.\d* rad/s, above the module's FMAXVEL 1 rad/s",
                sim_options=dict(max_vel=[1.0, 2.0, 2.0, 2.0]))
    assert (e.module_id, e.limit) == (3, "FMAXVEL")


def test_nan_sample_is_refused(traj):
    q = np.array(traj.q[:30])
    q[12, 1] = np.nan
    refused(SimpleNamespace(t=traj.t[:30], q=q), traj.q[0], r"sample 12 .*q2 is nan")


def test_start_must_be_near_the_first_sample_unless_approach(traj):
    short = head(traj, 20)
    e = refused(short, np.zeros(4), r"module 3 \(q1\) is at .* from the trajectory's first sample")
    assert e.limit == "start"
    with sim_chain(np.zeros(4), sim_options=EQ43, approach_speed=2.0) as (bus, chain):
        rep = chain.play(short, approach=True)
        assert rep.ok and np.allclose(chain.positions(), traj.q[19], atol=1e-4)


def test_approach_is_the_jerk_limited_ruckig_move_checked_before_it_starts(traj):
    """Issue 22: --approach streams arm.joint_move(profile="jerk") (ruckig) as FSTEP, no FRAMP; every sample of
    the approach within the speed, FMAXACC and jerk bounds (finite differences of what was streamed), the
    modules where the trajectory starts, then the trajectory."""
    short = head(traj, 20)
    with sim_chain(np.zeros(4), sim_options=EQ43, approach_speed=1.0) as (bus, chain):
        rep = chain.play(short, approach=True)
        mv = chain.data.last_approach
        assert rep.ok and mv.params["profile"] == "jerk" and np.allclose(chain.positions(), traj.q[19], atol=1e-4)
        assert np.allclose(mv.q[0], 0.0, atol=1e-4) and np.allclose(mv.q[-1], traj.q[0], atol=1e-12)
        kinds = {r.param for _, _, r in motion_received(bus) if r.command == P.CMD["SET_MOTION"]}
        assert kinds == {P.MOTION_EXTENDED["FSTEP"]} and P.MOTION["FRAMP"] not in kinds      # FSTEP only, no FRAMP
        q, t = np.asarray(mv.q), np.asarray(mv.t)
        v = np.diff(q, axis=0) / np.diff(t)[:, None]
        a = np.diff(v, axis=0) / DT
        j = np.diff(a, axis=0) / DT
        amax = np.minimum(ARM.accel_limits, EQ43_MAX_ACC)
        vmax = np.minimum(ARM.speed_limits, 1.0)
        assert np.all(np.abs(v) <= vmax * (1 + 1e-9)) and np.all(np.abs(a) <= amax * (1 + 1e-6))
        jerk = np.asarray(mv.params["max_jerk"])
        assert np.all(np.abs(j) <= jerk * (1 + 1e-6) + 1e-9)
        # the modules received FSTEP targets of the approach before those of the trajectory
        steps = [r for _, _, r in motion_received(bus) if r.command == P.CMD["SET_MOTION"]]
        assert len(steps) == 4 * ((t.size - 1) + (short.t.size - 1))


def test_a_fault_during_the_approach_halts_and_plays_nothing(traj):
    short = head(traj, 20)
    with sim_chain(np.zeros(4), faults={5: Faults(error_at=0.2)}, sim_options=EQ43, approach_speed=1.0) as (bus, chain):
        with pytest.raises(HardwareError, match="the approach move stopped: module 5 reported"):
            chain.play(short, approach=True)
        rep, mv = chain.data.last_report, chain.data.last_approach
        assert rep.fault.kind == "module error" and rep.fault.module_id == 5 and rep.halt_time is not None
        assert 0 < rep.steps_started < mv.t.size - 1                   # stopped inside the approach
        steps = [r for _, _, r in motion_received(bus) if r.command == P.CMD["SET_MOTION"]]
        assert len(steps) <= 4 * (rep.steps_started + 1)               # no frame of the trajectory


def test_the_first_step_from_where_the_modules_are_is_speed_checked(traj):
    # within a (generous) start tolerance of 0.05 rad, but 0.04 rad off: the first 10 ms step would need 4 rad/s
    q0 = traj.q[0] + np.array([0.0, 0.04, 0.0, 0.0])
    with sim_chain(q0, sim_options=EQ43, start_tolerance=0.05) as (bus, chain):
        with pytest.raises(SafetyError, match=r"the first step, from where module 4 \(q2\) is .* above 2 rad/s"):
            chain.play(traj)
        assert chain.log.commands() == [] and commands_received(bus) == []


def test_a_module_in_error_refuses_play_before_any_motion(traj):
    with sim_chain(traj.q[0], sim_options=EQ43) as (bus, chain):
        with bus.lock:
            bus.modules[6].error = True
        with pytest.raises(HardwareError, match=r"module 6 is not ready to play \(state ERROR.*reset\(\) then home"):
            chain.play(traj)
        assert commands_received(bus) == []


def test_a_module_that_does_not_answer_is_named():
    with SimulatedBus((3, 4, 5), ARM, clock=VirtualClock()) as bus:
        with pytest.raises(HardwareError, match="module 6 did not answer GET ACT_STATE within 50 ms"):
            PowerCubeChain(bus, IDS, ARM, ack_timeout=0.05).open()


def test_the_real_clock_chain_plays_on_threaded_modules(traj):
    """The default (real clock, the modules a thread behind python-can's virtual channel) works end to end;
    nothing about its timing is asserted here (that is benchmarks/bench_hardware.py)."""
    short = head(traj, 30)
    with SimulatedBus(IDS, ARM, positions=traj.q[0], homed=True, **EQ43) as bus, \
            PowerCubeChain(bus, IDS, ARM, ack_timeout=1.0, following_error=0.5) as chain:
        assert not chain.clock.virtual
        rep = chain.play(short)
    assert rep.steps_started == 29 and rep.ok, rep.summary()


@pytest.mark.parametrize("ids, err, match", [
    ((3, 4, 5, 32), ValueError, "1..31"), ((0, 4, 5, 6), ValueError, "1..31"), ((3, 4, 5), ValueError, "4 modules"),
    ((3, 3, 5, 6), ValueError, "distinct"), ((3, 4, 5, 6.0), TypeError, "integer"), ("3456", TypeError, "sequence")])
def test_bad_module_ids(ids, err, match):
    with SimulatedBus((3,), clock=VirtualClock()) as bus:
        with pytest.raises(err, match=match):
            PowerCubeChain(bus, ids, ARM)


@pytest.mark.parametrize("options, match", [
    (dict(ack_timeout=0), "ack_timeout"), (dict(ack_timeout=1e9), "ack_timeout must be at most 1 s"),
    (dict(following_error=1e308), "following_error must be at most 0.5 rad"),
    (dict(following_error=float("nan")), "following_error"), (dict(directions=(1, 1, 2, 1)), "directions")])
def test_bad_options(options, match):
    with SimulatedBus((3,), clock=VirtualClock()) as bus:
        with pytest.raises(ValueError, match=match):
            PowerCubeChain(bus, IDS, ARM, **options)


def test_prepare_reads_only_and_refuses_a_start_inside_the_margin():
    """``chain.prepare`` (what ``redkin play`` calls before RESET) checks the whole motion from the posture read back
    by reads only: a start 1 cm from a sphere with a 2 cm margin is refused naming the obstacle, nothing sent; 5 cm
    off, the approach is planned (a jerk-limited move from that posture, checked) and nothing is sent either."""
    from redkin.kinematics import joint_positions
    start, first = np.array([0.3, 0.2, -0.4, 0.3]), np.array([0.4, 0.2, -0.4, 0.3])
    tr = SimpleNamespace(t=[0.0, 0.5, 1.0], q=np.stack([first] * 3))
    P_ = np.asarray(joint_positions(ARM, start))
    side = np.array([np.sin(start[0]), -np.cos(start[0]), 0.0])          # beside link l4's end, away from q1 > 0.3
    for gap, ok in ((0.01, False), (0.05, True)):
        scene = redkin.Scene([redkin.Sphere(P_[4] + side * (float(ARM.link_radii[3]) + 0.04 + gap), 0.04)])
        with sim_chain(start, sim_options=EQ43, scene=scene, margin=0.02) as (bus, chain):
            if ok:
                ms, mv = chain.prepare(tr, approach=True)
                assert np.allclose(mv.q[0], start, atol=1e-4) and np.allclose(mv.q[-1], first)
            else:
                with pytest.raises(SafetyError, match=r"where the modules are \(the posture read back\): sample 0 "
                                                      r"\(t = 0 s\): link C-D \(l4\) is 0\.0099\d* m from obstacle 0"):
                    chain.prepare(tr, approach=True)
            chain.clock.sleep(0.02)
            assert chain.log.commands() == [] and commands_received(bus) == []

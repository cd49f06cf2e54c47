"""PowerCubeChain on simulated modules: reset/home/move, playing eq. (43), every fault -> HALT, refusals."""
import time
from types import SimpleNamespace

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.hardware import Faults, HardwareError, PowerCubeChain, SafetyError, SimulatedBus
from redkin.hardware import protocol as P
from redkin.hardware.log import message
from redkin.planning.paths import Path

from hardware.cases import ARM, IDS, SLOW_ACK, sim_chain

S = P.STATE
DT = 0.01
#: Slack on the stated HALT time for the test machine's scheduling (the simulated modules are a
#: thread of this process, on a shared machine).
SLACK = 0.05
#: Slack on the detection time (fault start -> HALT): the chain's streaming thread and the simulated
#: modules' thread share two cores with the rest of the test run; 50 ms was seen exceeded under load.
DETECT_SLACK = 0.25


def head(traj, n):
    """The first n samples of a trajectory (an object with t, q, ok)."""
    return SimpleNamespace(t=traj.t[:n], q=traj.q[:n], ok=traj.ok[:n])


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


# -- life cycle -----------------------------------------------------------------------------------
def test_reset_home_positions_move_to():
    with SimulatedBus(IDS, ARM, home_time=0.05, noise=0.0) as bus, \
            PowerCubeChain(bus, IDS, ARM, ack_timeout=SLOW_ACK) as chain:
        with bus.lock:
            conf = [m.config for m in bus.modules.values()]
        assert all(c & P.CONFIG["SYNC_MOTION"] and c & P.CONFIG["WATCHDOG_ENABLE"] for c in conf)
        assert chain.data.limits.max_pos == (np.float32(3.1415), np.float32(1.97), np.float32(1.97), np.float32(1.97))
        with pytest.raises(HardwareError, match=r"module 3 is not ready to move .*call home\(\)"):
            chain.move_to([0.3, -0.2, 0.1, 0.4])
        assert chain.log.motion_frames() == []
        chain.reset()
        chain.home()
        assert all(s & S["HOME_OK"] for s in chain.states().values())
        target = [0.3, -0.2, 0.1, 0.4]
        q = chain.move_to(target, speed=1.0)
        assert np.allclose(q, target, atol=1e-6)
        with bus.lock:                                   # one START, one speed scale: every joint arrives together
            ends = [m.motion.t0 + m.motion.duration for m in bus.modules.values()]
            speeds = [m.ramp_vel for m in bus.modules.values()]
        assert max(ends) - min(ends) < 1e-6
        assert speeds == pytest.approx([0.75, 0.5, 0.25, 1.0], rel=1e-6)     # |d| / max|d| * 1.0 rad/s
        with pytest.raises(SafetyError, match="above the upper limit 1.97"):
            chain.move_to([0, 2.5, 0, 0])


def test_the_chain_serves_the_watchdog_and_modules_stop_when_the_host_dies():
    with SimulatedBus(IDS, ARM, homed=True, watchdog_timeout=0.2) as bus:
        chain = PowerCubeChain(bus, IDS, ARM, ack_timeout=SLOW_ACK).open()
        time.sleep(0.5)                                  # idle 2.5x the watchdog timeout: served by the thread
        assert not any(s & S["ERROR"] for s in chain.states().values())
        bus.send(message(P.move_velocity(3, 0.5)))
        bus.send(message(P.start_motion_all()))
        chain.close()                                    # the host "dies": nobody serves the watchdog
        time.sleep(0.4)
        with bus.lock:
            m = bus.modules[3]
            s, t_stop, served = m.state(time.time()), m.motion.t0, m.watchdog_last
        assert s & S["ERROR"] and s & S["COMM_ERROR"] and not s & S["MOTION"]
        assert t_stop - served == pytest.approx(0.2, abs=1e-6)


def test_steps_longer_than_the_watchdog_timeout_keep_it_served():
    t = np.array([0.0, 0.4, 0.8])
    q = np.array([[0.0, 0.0, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0], [0.2, 0.05, 0.0, 0.0]])
    with sim_chain(np.zeros(4), sim_options=dict(watchdog_timeout=0.2), ack_timeout=SLOW_ACK) as (bus, chain):
        rep = chain.play(SimpleNamespace(t=t, q=q))                 # 0.4 s steps, twice the watchdog timeout
    assert rep.ok, rep.summary()
    wd = [m.timestamp for m in rep.log.sent() if m.arbitration_id == 0x100 and m.data[0] == P.CMD["WATCHDOG"]]
    assert np.max(np.diff(wd)) < 0.2


# -- playing eq. (43) -----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def played(traj):
    with sim_chain(traj.q[0], ack_timeout=SLOW_ACK) as (bus, chain):
        rep = chain.play(traj)
        with bus.lock:
            mods = {mid: SimpleNamespace(history=np.array(m.history), first=m.first_motion, received=list(m.received),
                                         noise=m.spec.noise) for mid, m in bus.modules.items()}
    return rep, mods


def test_play_eq43_follows_the_trajectory(played, traj):
    rep, mods = played
    assert rep.ok and rep.fault is None and rep.steps_started == traj.t.size - 1, rep.summary()
    assert rep.max_following_error < 0.05
    vmax = float(np.max(np.abs(np.diff(traj.q, axis=0)) / DT))
    # the modules' recorded positions against the trajectory, on the modules' clock from their first step:
    # the model is exact up to its noise, float32 and the host's lateness (a late step holds the module
    # at the previous sample for that long)
    tol = 1e-5 + 1e-6 + vmax * (float(rep.lateness.max()) + 2e-3)
    t_rel = traj.t - traj.t[0]
    for j, mid in enumerate(IDS):
        h = mods[mid].history
        h = h[(h[:, 0] >= mods[mid].first) & (h[:, 0] <= mods[mid].first + t_rel[-1])]
        want = np.interp(h[:, 0] - mods[mid].first, t_rel, traj.q[:, j])
        assert h.shape[0] > 500
        assert np.max(np.abs(h[:, 1] - want)) < tol, (mid, tol)
    end = [mods[mid].history[-1, 1] for mid in IDS]
    assert np.allclose(end, traj.q[-1], atol=1e-5)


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
    # each step's FSTEPs precede its START_MOTION_ALL; the STARTs are 10 ms apart on the host's schedule
    sent = [m for m in rep.log.sent() if P.is_motion(m)]
    kinds = ["S" if m.arbitration_id == 0x100 else "F" for m in sent]
    assert "".join(kinds) == "FFFFS" * (n - 1)
    d = np.diff(rep.start_times)
    assert np.median(d) == pytest.approx(DT, abs=5e-4)
    assert rep.start_times[-1] == pytest.approx(t_rel_end := traj.t[-2] - traj.t[0], abs=0.02 + rep.lateness.max())
    assert np.all(rep.start_times >= (traj.t[:-1] - traj.t[0]) - rep.lateness[0] - 1e-3)   # never early
    wd = [m for m in rep.log.sent() if m.arbitration_id == 0x100 and m.data[0] == P.CMD["WATCHDOG"]]
    assert len(wd) >= n - 1 and t_rel_end > 2.5


# -- faults -> HALT -------------------------------------------------------------------------------
FAULTS = {
    "drop": (Faults(drop=0.2, seed=3), "ack timeout"),
    "delay": (Faults(ack_delay=0.6), "ack timeout"),
    "error": (Faults(error_at=0.2), "module error"),
    "silent": (Faults(silent_at=0.2), "ack timeout"),
    "drift": (Faults(drift=0.5), "following error"),
}
#: ACK timeout of the fault runs: long enough that a loaded machine does not time out a healthy module.
ACK = 0.3


def injected_at(name, m):
    """When the fault began on the module (its clock): what the HALT time is measured from."""
    return {"drop": lambda: m.dropped[0], "delay": lambda: m.first_motion, "error": lambda: m.first_motion + 0.2,
            "silent": lambda: m.first_motion + 0.2, "drift": lambda: m.first_motion + 0.05 / 0.5}[name]()


@pytest.mark.parametrize("name", list(FAULTS))
def test_each_fault_halts_every_module_in_time_and_is_named(name, traj):
    fault, kind = FAULTS[name]
    with sim_chain(traj.q[0], faults={5: fault}, ack_timeout=ACK, following_error=0.05) as (bus, chain):
        rep = chain.play(traj)
        time.sleep(0.05)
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
    # stated: HALT within one step period plus the ACK timeout of the fault's start
    assert t0 <= t_halt <= t0 + DT + ACK + DETECT_SLACK, (t_halt - t0)
    assert rep.halt_time is not None and 0 <= rep.halt_time < SLACK   # microseconds unless the host is preempted
    assert all(halted[mid] for mid in IDS if not (name == "silent" and mid == 5))
    assert rep.log.motion_frames(after=t_halt) == []                   # the host sent nothing that moves
    assert rep.log.motion_frames(after=rep.fault.time) == []
    assert motion_received(bus, after=t_halt) == []                    # and nothing that moves reached a module


@pytest.mark.parametrize("exc, kind", [(KeyboardInterrupt, "interrupted"), (RuntimeError("camera lost"), "exception")])
def test_ctrl_c_and_exceptions_halt_and_propagate(exc, kind, traj):
    def on_sample(i):
        if i == 20:
            raise exc
    with sim_chain(traj.q[0], ack_timeout=SLOW_ACK) as (bus, chain):
        with pytest.raises(type(exc) if isinstance(exc, BaseException) else exc):
            chain.play(traj, on_sample=on_sample)
        rep = chain.data.last_report
        time.sleep(0.03)
        with bus.lock:
            assert all(m.halted for m in bus.modules.values())
    assert rep.fault.kind == kind and rep.steps_started == 20 and not rep.ok
    if kind == "exception":
        assert "camera lost" in rep.fault.message
    t_halt = next(m.timestamp for m in rep.log.sent() if m.arbitration_id == 0x100 and m.data[0] == P.CMD["HALT"])
    assert rep.log.motion_frames(after=t_halt) == [] and motion_received(bus, after=t_halt) == []


# -- refusals: nothing moves ----------------------------------------------------------------------
def refused(traj_like, q0, match, sim_options=None, arm=None, **play):
    with sim_chain(q0, sim_options=sim_options, ack_timeout=SLOW_ACK, **({} if arm is None else {"arm": arm})) \
            as (bus, chain):
        with pytest.raises(SafetyError, match=match) as e:
            chain.play(traj_like, **play)
        time.sleep(0.02)
        assert chain.log.motion_frames() == []                         # counted on the host ...
        assert motion_received(bus) == []                              # ... and on the bus
    return e.value


def test_a_trajectory_over_the_arm_limit_is_refused_with_zero_motion_frames(traj):
    over = redkin.powercube().track(paths.eq43(), 0.01, "manipulability")          # the paper's arm: q3 past 1.97
    e = refused(over, traj.q[0], r"sample 0 .*q3 = 2.* above the upper limit 1.97 rad \(arm limits\)")
    assert (e.sample, e.joint) == (0, 2)


def test_a_trajectory_over_the_speed_limit_is_refused(traj):
    fast = ARM.track(Path(paths.eq43().fn, 2.0, 0.3, "eq43"), 0.01, "limits", (1, 1))   # period 3 s: 2.46 rad/s
    assert fast.ok.all()
    e = refused(fast, fast.q[0], r"q1 \(joint 1\) would move at 2.0\d* rad/s, above its limit 2 rad/s")
    assert e.limit == "arm speed"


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
    e = refused(short, None if False else np.zeros(4), r"module 3 \(q1\) is at .* from the trajectory's first sample")
    assert e.limit == "start"
    with sim_chain(np.zeros(4), ack_timeout=SLOW_ACK, approach_speed=2.0) as (bus, chain):
        rep = chain.play(short, approach=True)
        assert rep.ok and np.allclose(chain.positions(), traj.q[19], atol=1e-4)


def test_a_module_in_error_refuses_play_before_any_motion(traj):
    with sim_chain(traj.q[0], ack_timeout=SLOW_ACK) as (bus, chain):
        with bus.lock:
            bus.modules[6].error = True
        with pytest.raises(HardwareError, match=r"module 6 is not ready to play \(state ERROR.*reset\(\) then home"):
            chain.play(traj)
        assert motion_received(bus) == []


def test_a_module_that_does_not_answer_is_named():
    with SimulatedBus((3, 4, 5), ARM) as bus:
        with pytest.raises(HardwareError, match="module 6 did not answer GET ACT_STATE within 50 ms"):
            PowerCubeChain(bus, IDS, ARM, ack_timeout=0.05).open()


@pytest.mark.parametrize("ids, err, match", [
    ((3, 4, 5, 32), ValueError, "1..31"), ((0, 4, 5, 6), ValueError, "1..31"), ((3, 4, 5), ValueError, "4 modules"),
    ((3, 3, 5, 6), ValueError, "distinct"), ((3, 4, 5, 6.0), TypeError, "integer"), ("3456", TypeError, "sequence")])
def test_bad_module_ids(ids, err, match):
    with SimulatedBus((3,)) as bus:
        with pytest.raises(err, match=match):
            PowerCubeChain(bus, ids, ARM)


def test_bad_options():
    with SimulatedBus((3,)) as bus:
        with pytest.raises(ValueError, match="ack_timeout"):
            PowerCubeChain(bus, IDS, ARM, ack_timeout=0)
        with pytest.raises(ValueError, match="directions"):
            PowerCubeChain(bus, IDS, ARM, directions=(1, 1, 2, 1))

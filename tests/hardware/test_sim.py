"""The simulated module (redkin.hardware.sim), tested as a real module would be: raw frames in, ACKs out.

Expected values are worked out by hand from the model stated in the module docstring (trapezoid
ramp, linear step, constant velocity), not by calling the model's own functions.
"""
import time

import can
import numpy as np
import pytest

from redkin.hardware import Faults, SimulatedBus
from redkin.hardware import protocol as P
from redkin.hardware.log import message

from hardware.cases import ARM

R = P.PARAM
S = P.STATE


def ask(bus, frame, timeout=1.0):
    """Send one frame and return the decoded ACK of its module (None if none arrives in time)."""
    bus.send(message(frame))
    end = time.time() + timeout
    while time.time() < end:
        msg = bus.recv(timeout=max(0.0, end - time.time()))
        if msg is not None:
            return P.decode_ack(msg)
    return None


def state(bus, mid):
    return P.ack_u32(ask(bus, P.get_param(mid, R["ACT_STATE"])))


def pos(bus, mid):
    return P.ack_float(ask(bus, P.get_param(mid, R["ACT_FPOS"])))


def test_each_bus_has_its_own_virtual_channel():
    with SimulatedBus((3,)) as a, SimulatedBus((3,)) as b:
        assert a.channel_name != b.channel_name
        a.send(message(P.get_param(3, R["ACT_STATE"])))
        assert a.recv(timeout=1.0) is not None and b.recv(timeout=0.05) is None


def test_limits_read_back_are_the_arms_in_float32():
    with SimulatedBus((3, 4, 5, 6), ARM) as bus:
        assert P.ack_float(ask(bus, P.get_param(4, R["ACT_FMAXPOS"]))) == np.float32(1.97)
        assert P.ack_float(ask(bus, P.get_param(3, R["ACT_FMINPOS"]))) == np.float32(-3.1415)
        assert P.ack_float(ask(bus, P.get_param(6, R["ACT_FMAXVEL"]))) == 2.0
        assert ask(bus, P.get_param(7, R["ACT_FPOS"]), timeout=0.05) is None      # no module 7


def test_state_machine_home_halt_reset():
    with SimulatedBus((3,), home_time=0.05) as bus:
        s = state(bus, 3)
        assert not s & S["HOME_OK"] and not s & S["ERROR"]
        ack = ask(bus, P.move_step(3, 0.5, 10))                    # not homed: refused, ERROR set
        assert ack.command == 0x0B and ack.param == 0x10
        assert state(bus, 3) & S["ERROR"] and pos(bus, 3) == pytest.approx(0.0, abs=1e-4)
        assert ask(bus, P.command(3, "HOME")).command == 0x01      # refused while in error: still not homed
        time.sleep(0.1)
        assert not state(bus, 3) & S["HOME_OK"]
        assert ask(bus, P.command(3, "RESET")) == P.Ack(3, 0x00, None, b"")
        assert not state(bus, 3) & S["ERROR"]
        ask(bus, P.command(3, "HOME"))
        time.sleep(0.15)
        s = state(bus, 3)
        assert s & S["HOME_OK"] and s & S["RAMP_END"] and not s & S["MOTION"]
        ask(bus, P.move_velocity(3, 0.5))
        time.sleep(0.05)
        assert state(bus, 3) & S["MOTION"]
        bus.send(message(P.halt_all()))                             # broadcast: no ACK
        time.sleep(0.02)
        p = pos(bus, 3)
        time.sleep(0.05)
        assert pos(bus, 3) == pytest.approx(p, abs=1e-4)            # stopped
        assert state(bus, 3) & S["HALTED"]
        ask(bus, P.move_velocity(3, 0.5))                           # halted: not executed
        time.sleep(0.03)
        assert pos(bus, 3) == pytest.approx(p, abs=1e-4)
        ask(bus, P.command(3, "RESET"))
        assert not state(bus, 3) & (S["HALTED"] | S["ERROR"])


def test_ramp_is_a_trapezoid_at_the_ramp_speed_and_acceleration():
    # 1 rad at v = 2 rad/s, a = 8 rad/s^2: 0.25 s accelerating (0.25 rad), 0.25 s cruising, 0.25 s braking
    with SimulatedBus((4,), homed=True, noise=0.0, max_acc=10.0) as bus:
        ask(bus, P.set_param_float(4, R["ACT_FRAMPVEL"], 2.0))
        ask(bus, P.set_param_float(4, R["ACT_FRAMPACC"], 8.0))
        ask(bus, P.move_ramp(4, 1.0))
        t0 = bus.modules[4].first_motion
        for at, want in ((0.125, 0.0625), (0.375, 0.5), (0.9, 1.0)):
            time.sleep(max(0.0, t0 + at - time.time()))
            with bus.lock:
                got = bus.modules[4].true_position(t0 + at)
            assert got == pytest.approx(want, abs=1e-9)
        assert pos(bus, 4) == pytest.approx(1.0, abs=1e-6)
        assert state(bus, 4) & S["RAMP_END"]


def test_step_is_linear_in_the_given_time_and_capped_at_fmaxvel():
    with SimulatedBus((5,), homed=True, noise=0.0) as bus:
        a = ask(bus, P.move_step(5, 0.2, 200))                      # 1 rad/s, under FMAXVEL 2
        p_before, st, _ = P.decode_extended_ack(a)
        assert p_before == 0.0 and st & S["MOTION"]
        m = bus.modules[5]
        t0 = m.first_motion
        with bus.lock:
            assert m.true_position(t0 + 0.05) == pytest.approx(0.05)
            assert m.true_position(t0 + 0.2) == pytest.approx(0.2)
        time.sleep(0.25)
        ask(bus, P.move_step(5, 1.2, 100))                          # 10 rad/s asked: 0.5 s at FMAXVEL 2 rad/s
        t1 = m.motion.t0
        with bus.lock:
            assert m.true_position(t1 + 0.25) == pytest.approx(0.7, abs=1e-6)


def test_sync_motion_waits_for_start_motion_all():
    with SimulatedBus((3, 4), homed=True, noise=0.0) as bus:
        for mid in (3, 4):
            ask(bus, P.set_param_u32(mid, R["ACT_CONFIG"], P.CONFIG["SYNC_MOTION"]))
            ask(bus, P.move_step(mid, 0.1, 50))
        time.sleep(0.08)
        assert pos(bus, 3) == 0.0 and pos(bus, 4) == 0.0             # waiting
        bus.send(message(P.start_motion_all()))
        time.sleep(0.1)
        assert pos(bus, 3) == pytest.approx(0.1) and pos(bus, 4) == pytest.approx(0.1)
        assert bus.modules[3].motion.t0 == bus.modules[4].motion.t0  # the same START frame


def test_soft_limits_refuse_targets_and_stop_velocity_moves():
    with SimulatedBus((4,), ARM.with_limits([(-0.1, 0.1), (-3, 3), (-3, 3), (-3, 3)]), homed=True) as bus:
        ask(bus, P.move_ramp(4, 0.5))
        assert state(bus, 4) & (S["ERROR"] | S["BEYOND_SOFT"]) == S["ERROR"] | S["BEYOND_SOFT"]
        ask(bus, P.command(4, "RESET"))
        ask(bus, P.move_velocity(4, 1.0))
        time.sleep(0.2)
        assert state(bus, 4) & S["BEYOND_SOFT"] and pos(bus, 4) == pytest.approx(0.1, abs=1e-4)


def test_watchdog_stops_a_module_when_the_host_goes_silent():
    # the host enables the watchdog, serves it once, starts a velocity move and "dies"
    with SimulatedBus((3,), homed=True, watchdog_timeout=0.1) as bus:
        ask(bus, P.set_param_u32(3, R["ACT_CONFIG"], P.CONFIG["WATCHDOG_ENABLE"]))
        bus.send(message(P.watchdog_all()))
        ask(bus, P.move_velocity(3, 0.5))
        time.sleep(0.3)
        s = state(bus, 3)
        assert s & S["ERROR"] and s & S["COMM_ERROR"] and not s & S["MOTION"]
        m = bus.modules[3]
        t_stop = m.motion.t0                                        # where the watchdog stopped it
        assert t_stop - m.watchdog_last == pytest.approx(0.1, abs=1e-6)
        assert pos(bus, 3) == pytest.approx(0.05, abs=0.012)       # 0.5 rad/s for ~0.1 s, then stopped


def test_faults_drop_delay_error_silent_drift():
    f = {3: Faults(drop=1.0), 4: Faults(ack_delay=0.1), 5: Faults(error_at=0.05), 6: Faults(silent_at=0.05, drift=0.5)}
    with SimulatedBus((3, 4, 5, 6), homed=True, faults=f, noise=0.0) as bus:
        for mid in (3, 4):
            assert pos(bus, mid) == 0.0                                             # no fault before motion
            ask(bus, P.move_step(mid, 0.0, 10))                                     # the first motion
        assert ask(bus, P.get_param(3, R["ACT_FPOS"]), timeout=0.1) is None        # every frame dropped now
        assert len(bus.modules[3].dropped) == 1
        bus.send(message(P.get_param(4, R["ACT_FPOS"])))
        t0 = time.time()
        msg = bus.recv(timeout=1.0)
        assert 0.1 <= msg.timestamp - t0 <= 0.2                                     # delayed ACK
        ask(bus, P.move_velocity(5, 0.1))
        assert not state(bus, 5) & S["ERROR"]
        time.sleep(0.1)
        assert state(bus, 5) & S["ERROR"]                                           # raised 0.05 s later
        ask(bus, P.move_step(6, 0.0, 1000))                                         # first motion: drift starts
        time.sleep(0.02)
        fm, ta = bus.modules[6].first_motion, time.time()
        p = pos(bus, 6)
        assert 0.5 * (ta - fm) - 1e-4 <= p <= 0.5 * (time.time() - fm) + 1e-4                # drifting
        time.sleep(0.05)
        assert ask(bus, P.get_param(6, R["ACT_FPOS"]), timeout=0.1) is None        # silent now


def test_bad_arguments():
    with pytest.raises(ValueError, match="distinct"):
        SimulatedBus((3, 3))
    with pytest.raises(ValueError, match="1..31"):
        SimulatedBus((0,))
    with pytest.raises(ValueError, match="not on the bus"):
        SimulatedBus((3,), faults={4: Faults()})
    with pytest.raises(ValueError, match="drop"):
        Faults(drop=1.5)
    assert isinstance(can.BusABC, type) and issubclass(SimulatedBus, can.BusABC)

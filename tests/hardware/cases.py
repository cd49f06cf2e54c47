"""Shared cases of the hardware tests (imported as hardware.cases): the LWA arm, the eq. (43) trajectory
it can play, simulated chains on one virtual clock."""
from __future__ import annotations

import contextlib

import redkin
from redkin import paths
from redkin.hardware import PowerCubeChain, SimulatedBus, VirtualClock
from redkin.planning.paths import Path

#: The LWA arm without the preset's acceleration limit (0.8 rad/s^2, the LWA driver's configured value, which
#: eq. (43) exceeds unless retimed: tests/planning/test_retime.py): these tests exercise the modules' FMAXACC.
ARM = redkin.powercube("lwa").with_limits(accel_limits=[float("inf")] * 4, name="powercube-lwa")
IDS = (3, 4, 5, 6)
#: FMAXACC (rad/s^2) of the simulated modules that play eq. (43): it asks up to 12.8 rad/s^2 of q2
#: (three-point second differences at dt = 0.01 s), over the model's default 10 rad/s^2
#: (``test_eq43_is_refused_by_modules_of_the_default_fmaxacc``).
EQ43_MAX_ACC = 100.0


def eq43_lwa(period=4.0):
    """Eq. (43) on the LWA-limited arm, the span every branch-(+1, +1) sample is feasible (erratum E30).

    With the paper's period of 3 s the base joint needs 2.46 rad/s (over the LWA's 2.0 rad/s) and the
    path is feasible only on 0.29-2.31 s; at period 4 s the span 0.4-3.0 s is feasible with q1 at most
    1.84 rad/s. Policy "limits" (largest joint-limit margin, continuous eps), branch (-1, +1), dt = 0.01 s: 261 samples.
    """
    s = period / 4.0
    path = Path(paths.eq43(period, period).fn, 2.6 * s, 0.4 * s, "eq43-lwa")
    # the driver's tests need a trajectory within every joint limit and clear of the arm itself along the whole
    # motion (play proves it): branch (+1, +1) starts with link l2 in the floor and its self-collision cut makes
    # eps jump at 0.61 s (q2 at 2.8 rad/s); branch (-1, +1) (elbow the other way) is clear everywhere
    return ARM.track(path, 0.01, "limits", (-1, 1))


@contextlib.contextmanager
def sim_chain(q0=None, faults=None, sim_options=None, arm=ARM, clock=None, **chain_options):
    """A SimulatedBus (modules homed at ``q0``) and an open PowerCubeChain of ``arm`` on it, both on one
    VirtualClock (a fresh one unless given): the same frames at the same times on every run."""
    clock = VirtualClock() if clock is None else clock
    with SimulatedBus(IDS, ARM, positions=q0, homed=q0 is not None, faults=faults, clock=clock,
                      **(sim_options or {})) as bus, PowerCubeChain(bus, IDS, arm, **chain_options) as chain:
        yield bus, chain

"""The clocks a chain and its simulated modules run on: the real one, or one virtual clock shared by both.

A clock gives the time (s since the epoch, as python-can's timestamps), waits, and runs periodic
jobs (the chain's watchdog service, the simulated modules' ticks):

* :data:`REAL` (:class:`RealClock`, the default everywhere): ``time.time()``, sleeping threads;
  a wait ends with a short spin so that a step starts within microseconds of its time;
* :class:`VirtualClock`: time moves only when someone waits on it (``sleep``, ``sleep_until``,
  a :class:`~redkin.hardware.SimulatedBus` ``recv`` with a timeout); periodic jobs run in the
  waiting thread at their exact times. A :class:`~redkin.hardware.PowerCubeChain` and a
  :class:`~redkin.hardware.SimulatedBus` on the same virtual clock exchange the same frames at
  the same (virtual) times on every run, however loaded the machine: what the tests use.

Examples
--------
>>> clock = VirtualClock(start=100.0)
>>> ticks = []
>>> job = clock.every(0.25, lambda: ticks.append(clock.time()))
>>> clock.sleep(1.0)
>>> ticks, clock.time()
([100.25, 100.5, 100.75, 101.0], 101.0)
>>> job.cancel(); clock.sleep(1.0); len(ticks)
4
"""
from __future__ import annotations

import heapq
import itertools
import math
import threading
import time
from typing import Callable

__all__ = ["RealClock", "VirtualClock", "REAL"]

#: s before a deadline where :meth:`RealClock.sleep_until` stops sleeping and spins (the OS's sleep overshoots
#: by 50-100 us; a spin of this length costs < 3 % of a core at 100 Hz).
SPIN = 2e-4


class _Job:
    def __init__(self, cancel):
        self._cancel = cancel

    def cancel(self):
        """Stop the periodic job (it does not run again)."""
        self._cancel()


class RealClock:
    """Wall-clock time (``time.time()``), real sleeps, periodic jobs on daemon threads."""

    #: Frames on this clock travel through real queues and threads (a SimulatedBus runs its modules in a thread).
    virtual = False

    def time(self) -> float:
        """s since the epoch."""
        return time.time()

    def sleep(self, dt: float) -> None:
        """Wait ``dt`` s."""
        if dt > 0:
            time.sleep(dt)

    def sleep_until(self, t: float) -> None:
        """Wait until ``time() >= t``: sleep, then spin the last :data:`SPIN` s."""
        while True:
            left = t - time.time()
            if left <= 0:
                return
            if left > SPIN:
                time.sleep(left - SPIN)

    def every(self, period: float, fn: Callable[[], object], name: str = "redkin-clock") -> _Job:
        """Call ``fn()`` every ``period`` s from a daemon thread until the returned job is cancelled."""
        stop = threading.Event()

        def run():
            while not stop.wait(period):
                try:
                    fn()
                except Exception:                                    # the job's resource went away
                    return
        th = threading.Thread(target=run, name=name, daemon=True)
        th.start()

        def cancel():
            stop.set()
            if th is not threading.current_thread():
                th.join(timeout=1.0)
        return _Job(cancel)

    def __repr__(self):
        return "RealClock()"


#: The real clock (the default of every chain and simulated bus).
REAL = RealClock()


class VirtualClock:
    """A virtual clock: starts at ``start`` (s; default 0, where a double resolves 1e-16 s, not the epoch's 2e-7 s)
    and moves only when waited on.

    Periodic jobs (:meth:`every`) run, in time order, inside the wait that passes their time, with
    :meth:`time` equal to their due time. Thread-safe (one lock), but meant for one thread of
    control: a chain and its simulated modules, driven by the test.
    """

    virtual = True

    def __init__(self, start: float = 0.0):
        start = float(start)
        if not math.isfinite(start):
            raise ValueError(f"start must be a finite time (s), got {start!r}")
        self._now = start
        self._jobs: list = []                                           # heap of (due, seq, period, fn, alive)
        self._seq = itertools.count()
        self._lock = threading.RLock()

    def time(self) -> float:
        """The virtual time (s since the epoch)."""
        return self._now

    def sleep(self, dt: float) -> None:
        """Advance by ``dt`` s (running the periodic jobs due meanwhile)."""
        if dt > 0:
            self.sleep_until(self._now + dt)

    def sleep_until(self, t: float) -> None:
        """Advance to ``t`` (no-op if already past), running every periodic job due up to ``t`` at its time."""
        t = float(t)
        with self._lock:
            while self._jobs and self._jobs[0][0] <= t:
                due, _, period, fn, alive = heapq.heappop(self._jobs)
                if not alive[0]:
                    continue
                self._now = max(self._now, due)
                heapq.heappush(self._jobs, (due + period, next(self._seq), period, fn, alive))
                fn()
            self._now = max(self._now, t)

    def every(self, period: float, fn: Callable[[], object], name: str | None = None) -> _Job:
        """Call ``fn()`` every ``period`` s of virtual time (first at ``time() + period``) until cancelled."""
        period = float(period)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be a positive number of s, got {period!r}")
        alive = [True]
        with self._lock:
            heapq.heappush(self._jobs, (self._now + period, next(self._seq), period, fn, alive))

        def cancel():
            alive[0] = False
        return _Job(cancel)

    def __repr__(self):
        return f"VirtualClock(t = {self._now:.6f})"

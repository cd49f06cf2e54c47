"""Real-time playing (issue 21 item 4): what the test suite no longer asserts, measured on the real clock.

The tests run the chain and the simulated modules on one VirtualClock (exact, load-independent); this
benchmark runs them on the real clock (the modules a thread behind python-can's virtual channel, in this
process) and reports:

* eq. (43) on the LWA arm (261 samples, dt = 10 ms), ``--repeat`` runs: how many played without a stop, the
  step period (mean, std), the lateness of the STARTs (median, p99, max), the slip (how much later the last
  START came than the trajectory's timing), and the max following error against its bound (0.05 rad);
* the same with the host stalled 40 ms at three samples (``on_sample`` sleeps: a loaded host): still played,
  the slip is the stalls, the following error stays at the noise (P4: a late host is never caught up);
* fault to HALT: for each injected fault (drop, delayed ACK, error bit, silent module, drift) the time from
  the fault's start on the module to the HALT broadcast, against the stated bound dt + ``ack_timeout``, and
  from the detection to the HALT (``report.halt_time``); every module halted;
* the virtual-clock run of the same trajectory (what the tests do): wall time, for scale.

Run: ``.venv/bin/python benchmarks/bench_play_realtime.py [--repeat R]``.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import print_table  # noqa: E402

import redkin  # noqa: E402
from redkin import paths  # noqa: E402
from redkin.hardware import Faults, PowerCubeChain, SimulatedBus, VirtualClock  # noqa: E402
from redkin.hardware import protocol as P  # noqa: E402
from redkin.planning.paths import Path  # noqa: E402

IDS = (3, 4, 5, 6)
#: The LWA arm without the preset's acceleration limit (0.8 rad/s^2, the LWA driver's configured value, which
#: eq. (43) exceeds unless retimed), as tests/hardware/cases.py: this benchmark times the stream, and the modules'
#: FMAXACC (MAX_ACC) still bounds every step.
ARM = redkin.powercube("lwa").with_limits(accel_limits=[float("inf")] * 4, name="powercube-lwa")
MAX_ACC = 100.0          # the modules' FMAXACC for eq. (43)'s eps steps (tests/hardware/cases.py)
ACK = 0.1
DT = 0.01


def eq43_lwa():
    return ARM.track(Path(paths.eq43(4.0, 4.0).fn, 2.6, 0.4, "eq43-lwa"), DT, "limits", (-1, 1))   # clear of itself


def play(tr, clock=None, faults=None, on_sample=None):
    with SimulatedBus(IDS, ARM, positions=tr.q[0], homed=True, faults=faults, clock=clock, max_acc=MAX_ACC) as bus, \
            PowerCubeChain(bus, IDS, ARM, ack_timeout=ACK) as chain:
        w0 = time.perf_counter()
        rep = chain.play(tr, on_sample=on_sample)
        wall = time.perf_counter() - w0
        chain.clock.sleep(0.05)
        with bus.lock:
            mods = {mid: (m.first_motion, list(m.dropped), m.halted) for mid, m in bus.modules.items()}
    return rep, mods, wall


def ms(v):
    return f"{v * 1e3:.3f} ms"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="real-clock runs of eq. (43)")
    args = ap.parse_args(argv)
    tr = eq43_lwa()

    rows = []
    reps = [play(tr)[0] for _ in range(args.repeat)]
    ok = sum(r.ok for r in reps)
    late = np.concatenate([r.lateness for r in reps])
    per = np.concatenate([np.diff(r.start_times) for r in reps])
    rows.append(["eq. (43), 260 steps of 10 ms, real clock", f"{args.repeat} runs", f"{ok}/{args.repeat} ok",
                 "; ".join(str(r.fault) for r in reps if not r.ok) or "no stop"])
    rows.append(["  step period mean / std", "", ms(per.mean()), f"std {ms(per.std())}"])
    rows.append(["  START lateness median / p99 / max", "", ms(float(np.median(late))),
                 f"p99 {ms(float(np.percentile(late, 99)))}, max {ms(float(late.max()))}"])
    rows.append(["  slip (last START vs the trajectory's time), max", "", ms(max(r.slip for r in reps)), ""])
    rows.append(["  max following error / bound", "", f"{max(r.max_following_error for r in reps):.2e} rad",
                 "bound 0.05 rad"])
    stalls = {30: 0.04, 31: 0.04, 120: 0.04}
    rep, _, _ = play(tr, on_sample=lambda i: time.sleep(stalls.get(i, 0.0)))
    rows.append(["host stalled 40 ms at 3 samples (P4)", "", f"ok={rep.ok}",
                 f"slip {ms(rep.slip)} (>= stalls - 3 steps = 90 ms), max following error "
                 f"{rep.max_following_error:.2e} rad" + ("" if rep.ok else f"; stopped: {rep.fault}")])
    t0 = time.perf_counter()
    rep_v, _, wall_v = play(tr, clock=VirtualClock())
    rows.append(["the same on a VirtualClock (the tests)", "", f"wall {wall_v:.2f} s",
                 f"ok={rep_v.ok}, plays {tr.t[-1] - tr.t[0]:.1f} s of motion; lateness 0, slip {rep_v.slip:.1e} s"])
    print_table("Playing eq. (43) on simulated modules (python-can virtual bus, 4 modules)",
                ["case", "size", "result", "note"], rows)

    faults = {"drop": Faults(drop=0.2, seed=3), "delay": Faults(ack_delay=0.6), "error": Faults(error_at=0.2),
              "silent": Faults(silent_at=0.2), "drift": Faults(drift=0.5)}
    rows = []
    for name, f in faults.items():
        rep, mods, _ = play(tr, faults={5: f})
        first, dropped, _ = mods[5]
        start = {"drop": (dropped or [np.nan])[0], "delay": first, "error": first + 0.2, "silent": first + 0.2,
                 "drift": first + 0.05 / 0.5}[name]
        halt = next(m.timestamp for m in rep.log.sent()
                    if m.arbitration_id == 0x100 and m.data[0] == P.CMD["HALT"])
        halted = all(h for mid, (_, _, h) in mods.items() if not (name == "silent" and mid == 5))
        rows.append([f"{name}: {rep.fault.kind if rep.fault else 'no stop'}", f"sample {rep.fault.sample}",
                     ms(halt - start), f"bound {ms(DT + ACK)}; detection -> HALT {rep.halt_time * 1e6:.0f} us; "
                                       f"all halted: {halted}"])
    print_table("Fault to HALT broadcast on the real clock (module 5 faulted, ack_timeout 0.1 s)",
                ["fault", "detected at", "fault -> HALT", "note"], rows)
    print(f"(virtual-clock run set up and played in {time.perf_counter() - t0:.2f} s)")


if __name__ == "__main__":
    main()

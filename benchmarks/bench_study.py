"""Design-study benchmarks (issue 15): targets/s in this process vs a LocalCluster, chunk-size overhead, scale-out.

Run: ``.venv/bin/python benchmarks/bench_study.py [--resolution R] [--workers W] [--repeat N] [--links-only]``.

Rows:

* the per-target cost of the whole statistics (``chunk_statistics``) on ONE core for
  candidates of n = 3, 4, 5 links measured in the same run (n = 3 exact, n = 4, 5 on the
  phi samples of the default ``phi_samples`` and a coarser and a finer set), their ratio to
  n = 3, and for n = 4 the sampled measure's error against the exact slices of
  :class:`redkin.redundancy.RedundantRegion` (720 slices) on a few targets;

* the per-target cost on ONE core (Numba held to one thread), split into the redundancy
  map and the sampled manipulability: the number the scale-out estimate multiplies;
* targets/s of the same study in this process (the baseline: Numba's threads on all
  cores) and on a ``LocalCluster`` of W single-threaded worker processes (warm: after
  one run that loads the kernels in the workers), and their ratio; the cluster's
  start-up time on its own row;
* targets/s on the cluster against the chunk size, the Dask overhead per task (a
  no-op task's round trip, measured in the same run) and its share of a task, which is
  how the default chunk size is chosen;
* the scale-out estimate: a 10^9-target, 500-candidate study in core-hours, and the
  cores that make it a 10-hour (overnight) job at the cluster efficiency measured here.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import best_time, print_table  # noqa: E402

from redkin.analysis import Box, DesignStudy, grid  # noqa: E402
from redkin.analysis.statistics import (chunk_statistics, phi_samples_for, target_manipulability,  # noqa: E402
                                        target_measures)
from redkin.analysis.study import DEFAULT_CHUNK  # noqa: E402

BOX = Box((0.2, -0.3, 0.1), (0.6, 0.3, 0.6))          # the example region
CANDS = grid([0.3], [(0.3, 0.3, 0.2), (0.3, 0.4, 0.2), (0.3, 0.2, 0.3), (0.3, 0.3, 0.1)], limits="lwa")
NIGHT_H = 10.0
#: One candidate per link count for the n-link rows (docs/study.md's example families).
FAMILIES = grid([0.3], [(0.3, 0.3, 0.2), (0.3, 0.25, 0.15, 0.1), (0.3, 0.2, 0.15, 0.1, 0.1)], limits="lwa")


def best_cpu(fn, repeat):
    """Best CPU time (s) of this process for one call of ``fn()`` (after a warm-up call): the cost on one core,
    whatever else the machine runs (wall time on a shared machine counts the other processes' turns)."""
    fn()
    runs = []
    for _ in range(max(repeat, 3)):
        t0 = time.process_time()
        fn()
        runs.append(time.process_time() - t0)
    return min(runs)


def _noop(x):
    return x


def links_table(repeat, targets=2048):
    """Per-target cost of the statistics on one core for n = 3, 4, 5, and the n = 4 sampling error."""
    import numba
    import numpy as np
    from redkin.redundancy import redundant_set
    P = BOX.targets(0.012, 0, BOX.count(0.012))[::7][:targets]          # spread over the box
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    rows, base = [], None
    try:
        for arm in FAMILIES:
            n = len(arm.links)
            grids = [None] if n == 3 else [phi_samples_for(n) // 2, None, phi_samples_for(n) * 2 if n == 4 else None]
            for R in dict.fromkeys(grids):
                sub = P if n == 3 or (R or phi_samples_for(n)) ** (n - 2) <= 1000 else P[:targets // 4]
                t = best_cpu(lambda: chunk_statistics(arm, sub, phi_samples=R), repeat) / sub.shape[0]
                base = t if n == 3 else base
                Rn = phi_samples_for(n, R)
                how = "exact eps sets + 16 eps" if n == 3 else (
                    f"phi: {Rn}^{n - 2} = {Rn ** (n - 2)} Kronecker points (~{360 / Rn:g} deg)"
                    + (" default" if R is None else ""))
                rows.append([f"n = {n}: {arm.name}", how, f"{t * 1e6:.1f} us/target", f"{t / base:.1f}x n = 3",
                             f"{1 / t:,.0f} targets/s"])
    finally:
        numba.set_num_threads(threads)
    arm4 = FAMILIES[1]
    Q = P[::max(1, len(P) // 12)][:12]
    exact = np.array([max(redundant_set(arm4, p, slices=720).area(b) for b in range(4)) for p in Q])
    err = {}
    for R in (phi_samples_for(4) // 2, phi_samples_for(4), 2 * phi_samples_for(4), 4 * phi_samples_for(4)):
        mu = target_measures(arm4, Q, phi_samples=R)
        err[R] = np.abs(mu - exact) / (2 * np.pi) ** 2
    print_table(f"Per-target cost of the statistics on one core (CPU time, best of {max(repeat, 3)}), by link count",
                ["candidate", "method", "cost", "ratio", "rate"], rows)
    print_table(f"n = 4: sampled measure vs the exact slices (RedundantRegion, 720 slices), {len(Q)} targets, "
                f"error as a share of (2 pi)^2", ["phi samples", "mean |error|", "max |error|"],
                [[f"{R}^2" + (" (default)" if R == phi_samples_for(4) else ""), f"{e.mean():.4f}", f"{e.max():.4f}"]
                 for R, e in err.items()])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", type=float, default=0.012, help="m (default 0.012: 71,400 targets/candidate)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--links-only", action="store_true", help="only the n = 3, 4, 5 per-target table")
    args = ap.parse_args(argv)
    links_table(args.repeat)
    if args.links_only:
        return
    import numba
    from dask.distributed import Client, LocalCluster

    load0 = os.getloadavg()[0]
    n = BOX.count(args.resolution)
    total = n * len(CANDS)
    rows = []

    # -- per-target cost on one core ---------------------------------------------------------
    P = BOX.targets(args.resolution, 0, DEFAULT_CHUNK)
    arm = CANDS[0]
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        t_map = best_cpu(lambda: target_measures(arm, P), args.repeat)
        t_w = best_cpu(lambda: target_manipulability(arm, P), args.repeat)
    finally:
        numba.set_num_threads(threads)
    per_target = (t_map + t_w) / P.shape[0]
    rows.append(["one core: redundancy map (max over branches)", f"{P.shape[0]} targets",
                 f"{t_map / P.shape[0] * 1e6:.2f} us/target", ""])
    rows.append(["one core: sampled manipulability (16 eps x 4 branches)", f"{P.shape[0]} targets",
                 f"{t_w / P.shape[0] * 1e6:.2f} us/target", ""])
    rows.append(["one core: per-target cost (sum; CPU time, load-independent)", "",
                 f"{per_target * 1e6:.2f} us/target", f"{1 / per_target:,.0f} targets/s"])

    # -- this process vs a LocalCluster ------------------------------------------------------
    study = DesignStudy(BOX, CANDS, args.resolution)
    t_proc = best_time(lambda: study.run(client="process"), repeat=args.repeat)
    rows.append([f"this process ({threads} Numba threads), baseline", f"{len(CANDS)} x {n} targets",
                 f"{total / t_proc:,.0f} targets/s", f"{t_proc:.2f} s"])
    t0 = time.perf_counter()
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                      env={"NUMBA_NUM_THREADS": "1"}) as cluster, Client(cluster) as client:
        t_start = time.perf_counter() - t0
        ref = study.run(client="process")
        assert study.run(client=client) == ref                # warm-up, and the same numbers
        t_dask = best_time(lambda: study.run(client=client), repeat=args.repeat)
        rows.append([f"LocalCluster, {args.workers} workers x 1 thread", f"{len(CANDS)} x {n} targets",
                     f"{total / t_dask:,.0f} targets/s", f"{t_dask:.2f} s"])
        rows.append(["ratio: LocalCluster / this process", "", f"{t_proc / t_dask:.2f}x", ""])
        rows.append(["cluster start-up (once per run)", "", f"{t_start:.2f} s", ""])
        eff = (1 / per_target) * args.workers
        rows.append(["cluster efficiency: its rate / (workers x one-core rate)", "",
                     f"{total / t_dask / eff:.2f}", ""])
        print_table(f"Design study, Box {BOX.lo}-{BOX.hi} m at {args.resolution:g} m, {len(CANDS)} candidates "
                    f"(best of {args.repeat}), {os.cpu_count()} cores, load average {load0:.1f} at the start, "
                    f"{os.getloadavg()[0]:.1f} now", ["case", "size", "rate", "note"],
                    rows)

        # -- chunk size ----------------------------------------------------------------------
        def noop_round():
            futs = client.map(_noop, range(200), pure=False)
            client.gather(futs)
        t_task = best_time(noop_round, repeat=args.repeat) / 200 * args.workers   # worker-seconds per task
        crow = []
        for c in (1024, 4096, 16384, 65536):
            s = DesignStudy(BOX, CANDS, args.resolution, chunk_size=c)
            t = best_time(lambda: s.run(client=client), repeat=args.repeat)
            task = c * per_target
            crow.append([f"{c}", f"{len(s.chunks()) * len(CANDS)}", f"{total / t:,.0f}",
                         f"{task * 1e3:.1f} ms", f"{100 * t_task / (t_task + task):.1f} %",
                         "default" if c == DEFAULT_CHUNK else ""])
        print_table(f"Chunk size on the LocalCluster ({args.workers} workers); Dask overhead per task "
                    f"(no-op round trip) {t_task * 1e3:.2f} ms of worker time", ["chunk (targets)", "tasks",
                                                                                 "targets/s", "task compute",
                                                                                 "overhead share", ""], crow)

    # -- scale-out on paper ----------------------------------------------------------------------
    # work = targets x candidates x the one-core cost; the per-task overhead measured above, at a chunk of
    # BIG targets, is the only loss counted (workers do not share state: the work divides evenly)
    big = 1 << 18
    work = 1e9 * 500 * per_target
    task = big * per_target
    eff_c = task / (task + t_task)
    cores = work / (NIGHT_H * 3600 * eff_c)
    print_table("Scale-out estimate: 10^9 targets x 500 candidates", ["quantity", "value"], [
        ["measured per-target cost (one core)", f"{per_target * 1e6:.2f} us"],
        ["total work", f"{work / 3600:,.0f} core-hours"],
        ["chunk for the cluster run", f"{big} targets: {task:.1f} s a task, {1e9 * 500 / big:,.0f} tasks"],
        ["efficiency (task / (task + measured Dask overhead))", f"{eff_c:.4f}"],
        [f"cores for a {NIGHT_H:g}-hour run", f"{cores:,.0f}"],
        ["scheduler load at that size", f"{cores / task:,.0f} tasks/s"],
        [f"the same at the default chunk ({DEFAULT_CHUNK})",
         f"{cores / (DEFAULT_CHUNK * per_target):,.0f} tasks/s, {1e9 * 500 / DEFAULT_CHUNK:,.0f} tasks"],
    ])


if __name__ == "__main__":
    main()

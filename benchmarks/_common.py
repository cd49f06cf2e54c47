"""Shared timing and table helpers for the benchmarks (run them all with `make bench`)."""
from __future__ import annotations

import argparse
import json
import os
import statistics
import time

#: Every table :func:`print_table` printed in this process, as ``{"title", "header", "rows"}`` dicts (cells as
#: printed), for ``run.py --json`` / ``--markdown`` and ``compare.py``. With ``REDKIN_BENCH_JSON=<file>`` in the
#: environment, each table is also appended to that file as one JSON line.
TABLES = []


def _per_call(fn, calls, repeat):
    """Mean time (s) of one call in each of ``repeat`` runs of ``calls`` calls, after one warm-up call."""
    fn()
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        runs.append((time.perf_counter() - t0) / calls)
    return runs


def best_time(fn, repeat=5, number=1):
    """Best wall time (s) of one call of ``fn()``: the fastest of ``repeat`` runs of ``number`` calls."""
    return min(_per_call(fn, number, repeat))


def median_latency(fn, calls=2000, repeat=5):
    """Median over ``repeat`` runs of the mean time (s) of one call, ``calls`` calls a run."""
    return statistics.median(_per_call(fn, calls, repeat))


def print_table(title, header, rows):
    """Print a plain-text table: ``rows`` are sequences of already formatted cells."""
    cells = [list(map(str, header))] + [list(map(str, r)) for r in rows]
    TABLES.append({"title": str(title), "header": cells[0], "rows": cells[1:]})
    if os.environ.get("REDKIN_BENCH_JSON"):
        with open(os.environ["REDKIN_BENCH_JSON"], "a", encoding="utf-8") as f:
            f.write(json.dumps(TABLES[-1]) + "\n")
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    line = "  ".join("-" * w for w in widths)
    print(f"\n{title}\n{line}")
    for k, r in enumerate(cells):
        print("  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))))
        if k == 0:
            print(line)
    print(line)


def options(doc, argv=None, **defaults):
    """The parsed command line of a benchmark: ``--name`` (``_`` written ``-``) of the type of its default.

    ``doc`` is the benchmark's module docstring (its first line is ``--help``'s description).
    """
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    for name, value in defaults.items():
        ap.add_argument("--" + name.replace("_", "-"), type=type(value), default=value)
    return ap.parse_args(argv)


def interleaved_min(fns, calls=1000, rounds=40, clock=time.perf_counter):
    """Per-call time (s) of each of ``fns``: the minimum over ``rounds`` runs of ``calls`` calls, the runs of
    the functions interleaved so that the machine's load hits all of them alike (one warm-up call each);
    ``clock`` the timer (``time.process_time``: CPU time)."""
    for fn in fns:
        fn()
    best = [float("inf")] * len(fns)
    for _ in range(rounds):
        for k, fn in enumerate(fns):
            t0 = clock()
            for _ in range(calls):
                fn()
            best[k] = min(best[k], (clock() - t0) / calls)
    return best


def machine_load():
    """The 1-minute load average and the CPU count, as a phrase for a table title."""
    import os
    try:
        return f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    except OSError:                      # pragma: no cover - no getloadavg on this platform
        return f"{os.cpu_count()} cores"


def pinocchio_urdf(arm):
    """``(pin, model, data, frame id of the end frame)`` of ``arm`` written by redkin's ``to_urdf`` and read by
    Pinocchio's own URDF parser; ImportError without ``pin``."""
    import os
    import tempfile
    import pinocchio as pin
    with tempfile.TemporaryDirectory() as tmp:
        path = arm.to_urdf(os.path.join(tmp, "arm.urdf"))
        model = pin.buildModelFromUrdf(str(path))
    return pin, model, model.createData(), model.nframes - 1

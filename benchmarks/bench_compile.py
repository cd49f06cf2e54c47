"""Cold ``redkin compile`` (issue 23 goal 4: <= 20 s wall on 2 idle cores), from an empty Numba cache.

Run: ``.venv/bin/python benchmarks/bench_compile.py [--jobs J]``.

Runs ``python -m redkin compile --jobs J`` (default: 2 worker processes) in a fresh
``NUMBA_CACHE_DIR`` (a temporary directory, removed after), then again on the cache it filled
(every kernel loaded: about 1 s). Prints the wall and CPU seconds of each kernel (the command's
own table: its worker's CPU time) and of both runs (CPU: the command and its workers, from
``getrusage``), with the load average, since the machine may be shared.
"""
from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import options, print_table  # noqa: E402

import redkin  # noqa: E402


def run_compile(cache, jobs):
    """``redkin compile --jobs jobs`` in a child process with NUMBA_CACHE_DIR=cache: (wall s, CPU s, stdout)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache,
               PYTHONPATH=os.pathsep.join([str(Path(redkin.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "redkin", "compile", "--jobs", str(jobs)], env=env, check=True,
                         capture_output=True, text=True).stdout
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, out


def main(argv=None):
    a = options(__doc__, argv, jobs=2)
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="redkin-numba-") as cache:
        cold = run_compile(cache, a.jobs)
        warm = run_compile(cache, a.jobs)
    rows = []
    for line in cold[2].splitlines():
        name, wall, _, cpu, _, _ = line.rsplit(None, 5)          # "name  wall s  cpu s CPU"
        if not name.startswith("all "):
            rows.append((name.strip(), wall, cpu))
    print_table(f"redkin compile --jobs {a.jobs}, cold (empty cache), per kernel and compiled path",
                ("kernel / path", "wall s", "CPU s"), rows)
    print_table(f"redkin compile --jobs {a.jobs} (load average {load:.1f} at the start, "
                f"{os.getloadavg()[0]:.1f} at the end, {os.cpu_count()} CPUs)",
                ("run", "wall s", "CPU s", "target"),
                [("cold: empty cache", f"{cold[0]:.1f}", f"{cold[1]:.1f}", "<= 20 s wall on 2 idle cores"),
                 ("warm: every kernel loaded", f"{warm[0]:.1f}", f"{warm[1]:.1f}", "about 1 s")])


if __name__ == "__main__":
    main()

"""Compare the benchmarks of two source trees on this machine, interleaved: before/after a change.

Run: ``.venv/bin/python benchmarks/compare.py BEFORE_DIR AFTER_DIR`` or ``benchmarks/compare.py --before REV``
(a temporary ``git worktree`` of REV; the after tree defaults to the checkout holding this file), with
``[--rounds 3] [--only bench_kinematics bench_trajectory ...] [--quick] [--clock cpu] [--json FILE]``.

Each tree runs its OWN ``benchmarks/bench_*.py`` (an old benchmark may not run on new code) with its own
``PYTHONPATH=<tree>/src`` and this same Python, one process per run. The runs alternate between the trees
(A B, then B A, ...: ``--rounds`` of each benchmark per tree), so that the shared machine's load hits both
alike. Each tree's Numba cache is filled first (``redkin compile``; an older tree's compile may not cover
every kernel: its first round then compiles the rest, the best-of and the median keep that round out).

The tables the benchmarks print (``_common.print_table``) are captured, and every cell that is a time
(``s``, ``ms``, ``us``/``µs``, ``ns`` in the cell or its header) or a rate (``.../s``) becomes a row of the
comparison: ``benchmark / table / row / column``. Counts, ratios and other derived cells are not compared.
Per tree the best of the rounds is kept (the least time, the highest rate), and the noise of a row is the larger
of the two trees' median / best - 1 over the rounds, at least ``--min-noise``. The verdict compares the time ratio
after / before (a rate's inverse ratio) with that noise: ``slower``, ``faster`` or ``same``. A benchmark, table
or row present in one tree only is listed as such; a run that fails is listed with its exit status and the last
line of its output. ``--clock cpu`` makes the benchmarks' ``time.perf_counter`` read the process's CPU time
(every thread; not for the real-clock benchmarks of :data:`REAL_CLOCK`): on a machine shared with other jobs
it measures the work, not the queue for a core.

``--quick`` passes each benchmark the small sizes in :data:`QUICK` (both trees' benchmarks accept them);
the table says so.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: Small sizes per benchmark for ``--quick`` (options both 942ed3e's and today's benchmarks accept).
QUICK = {
    "bench_kinematics": ["--n", "200000", "--no-validate"],
    "bench_redundancy": ["--targets", "200000", "--subset", "20000"],
    "bench_trajectory": ["--dt", "0.002", "--repeat", "3"],
    "bench_ntrack": ["--repeat", "2"],
    "bench_nlink": ["--n", "100000", "--no-checks"],
    "bench_viewer": ["--calls", "100", "--repeat", "3"],
    "bench_obstacles": ["--quick", "--parts", "1,2,3"],
    "bench_dynamics": ["--samples", "200000"],
}

#: Benchmarks that time the real clock itself (sleeps, deadlines): ``--clock cpu`` leaves their clock alone.
REAL_CLOCK = {"bench_play_realtime", "bench_hardware"}

TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9}
NUMBER = re.compile(r"^\s*([-+]?(?:\d[\d,]*)?\.?\d+(?:[eE][-+]?\d+)?)\s*(.*)$")


def run_one(tree, bench, out, args, clock):
    """In a child process: run ``tree``'s benchmark ``bench`` and write the tables it printed to ``out`` (JSON).

    ``clock`` "cpu": the benchmark's ``time.perf_counter`` reads this process's CPU time (``time.process_time``,
    every thread), so that other jobs on a shared machine do not count; "wall": the real clock.
    """
    bdir = str(Path(tree) / "benchmarks")
    sys.path[0] = bdir                                  # the tree's own _common and bench modules, not ours
    import _common
    tables = []
    printed = _common.print_table

    def capture(title, header, rows):
        rows = [list(map(str, r)) for r in rows]
        tables.append({"title": str(title), "header": list(map(str, header)), "rows": rows})
        printed(title, header, rows)
    _common.print_table = capture                       # works for trees whose _common has no recording hook
    load0, t0 = os.getloadavg()[0], time.perf_counter()
    mod = __import__(bench)
    if clock == "cpu" and bench not in REAL_CLOCK:
        shim = types.SimpleNamespace(**{k: getattr(time, k) for k in dir(time) if not k.startswith("__")})
        shim.perf_counter = time.process_time
        for m in (_common, mod):
            if getattr(m, "time", None) is time:
                m.time = shim
    mod.main(args)
    Path(out).write_text(json.dumps({"tables": tables, "wall": time.perf_counter() - t0,
                                     "load": [load0, os.getloadavg()[0]]}))


def table_key(title):
    """A table's title without its numbers and parenthesised notes (sizes and notes change between trees)."""
    t = re.sub(r"\d[\d,.]*(?:e[-+]?\d+)?", "#", title)
    return t.split(" (")[0].strip()


def unit_of(text):
    """``("time", seconds per unit)`` or ``("rate", 1.0)`` for a unit string, or None."""
    text = text.strip()
    if not text:
        return None
    first = re.split(r"[\s/(;,]", text, maxsplit=1)[0]
    if first in TIME_UNITS:
        return "time", TIME_UNITS[first]
    if re.search(r"\b(rad|m|mm|cm|deg|°)\s*/\s*s", text):     # a speed, not a rate of work
        return None
    if "/s" in text or text.endswith("per s"):
        return "rate", 1e6 if text.startswith("M ") else 1e3 if text.startswith("k ") else 1.0
    return None


def header_unit(header):
    """The unit a column header names (``ms``, ``us / call``, ``paper arm us``, ``M solutions/s``), or None."""
    if "duration" in header:                            # a trajectory's duration: a result, not a run time
        return None
    par = re.findall(r"[(\[]([^()\[\]]*)[)\]]\s*$", header)
    if par:                                             # "time (s)", "time [s]", "max error after 0.1 s (mm)"
        return unit_of(par[0])
    if "/s" in header:
        return unit_of(header)
    for w in header.replace("/", " / ").split():
        if w in TIME_UNITS:
            return "time", TIME_UNITS[w]
    return None


def measurements(tables):
    """``{(table, row, column): (kind, value in SI)}`` of every time or rate cell of a benchmark's tables."""
    out = {}
    for tab in tables:
        tkey, head = table_key(tab["title"]), tab["header"]
        seen = {}
        for r in tab["rows"]:
            label = r[0].strip()
            seen[label] = seen.get(label, 0) + 1
            if seen[label] > 1:
                label += f" #{seen[label]}"
            for col, cell in zip(head[1:], r[1:]):
                m = NUMBER.match(cell)
                if not m:
                    continue
                u = unit_of(m.group(2)) if m.group(2) else header_unit(col)
                if u is None:
                    continue
                kind, scale = u
                if re.search(r"\bratio\b", col.lower()) or col.strip().startswith("x "):
                    continue
                out[(tkey, label, col)] = (kind, float(m.group(1).replace(",", "")) * scale)
    return out


def spread_of(values, kind):
    """The relative spread of one tree's rounds: median / best - 1 (a time; a rate: best / median - 1).

    The median, not the worst: one round slowed by a burst of load (or a first-run compile) does not widen it.
    """
    v = sorted(values)
    med = (v[(len(v) - 1) // 2] + v[len(v) // 2]) / 2
    r = med / v[0] if kind == "time" else v[-1] / med
    return r - 1 if v[0] > 0 else 0.0


def fmt(kind, v):
    """A time in s, ms, µs or ns, or a rate with k/M."""
    if v is None:
        return "-"
    if kind == "rate":
        for s, f in (("M/s", 1e6), ("k/s", 1e3)):
            if v >= f:
                return f"{v / f:.3g} {s}"
        return f"{v:.3g} /s"
    for s, f in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6)):
        if v >= f:
            return f"{v / f:.3g} {s}"
    return f"{v / 1e-9:.3g} ns"


def benches(tree):
    return {f.stem for f in (Path(tree) / "benchmarks").glob("bench_*.py")}


def compile_cache(tree, python):
    """Fill the tree's Numba cache once (``redkin compile``), so that no timed run compiles."""
    env = dict(os.environ, PYTHONPATH=str(Path(tree) / "src"))
    subprocess.run([python, "-m", "redkin", "compile", "-q"], cwd=tree, env=env, check=False,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def run(tree, bench, args, python, logdir, tag, timeout, clock):
    """One benchmark run in its own process; returns the captured result or ``{"error": ...}``."""
    out = Path(logdir) / f"{tag}.json"
    env = dict(os.environ, PYTHONPATH=str(Path(tree) / "src"), PYTHONHASHSEED="0")
    env.pop("REDKIN_BENCH_JSON", None)
    with open(Path(logdir) / f"{tag}.log", "w") as log:
        try:
            p = subprocess.run([python, str(Path(__file__).resolve()), "--run-one", str(tree), bench, str(out),
                                clock, "--", *args], cwd=tree, env=env, stdout=log, stderr=subprocess.STDOUT,
                               timeout=timeout)
            rc = p.returncode
        except subprocess.TimeoutExpired:
            rc = "timeout"
    if rc != 0 or not out.exists():
        lines = (Path(logdir) / f"{tag}.log").read_text(errors="replace").strip().splitlines()
        return {"error": f"exit {rc}: {lines[-1] if lines else ''}"[:160]}
    return json.loads(out.read_text())


def compare(trees, names, rounds, quick, python, logdir, timeout, clock, progress):
    """Run every benchmark ``rounds`` times per tree, alternating the trees; returns the per-run results."""
    results = {name: ([], []) for name in names}
    present = [benches(t) for t in trees]
    for name in names:
        args = QUICK.get(name, []) if quick else []
        for r in range(rounds):
            order = (0, 1) if r % 2 == 0 else (1, 0)
            for k in order:
                if name not in present[k]:
                    continue
                t0 = time.perf_counter()
                res = run(trees[k], name, args, python, logdir, f"{name}-{'AB'[k]}{r}", timeout, clock)
                results[name][k].append(res)
                progress(f"{name} {'before' if k == 0 else 'after'} round {r + 1}/{rounds}: "
                         f"{time.perf_counter() - t0:.1f} s{' ' + res['error'] if 'error' in res else ''}")
    return results, present


def summarise(results, present, min_noise):
    """The comparison rows: (benchmark, table, row, column, before, after, ratio, noise, verdict)."""
    rows = []
    for name, (ra, rb) in results.items():
        if name not in present[0] or name not in present[1]:
            rows.append((name, "", "(whole benchmark)", "", "-", "-", "", "",
                         "missing before" if name not in present[0] else "missing after"))
            continue
        errs = [f"{w}: {x['error']}" for w, rr in (("before", ra), ("after", rb)) for x in rr if "error" in x]
        ma = [measurements(x["tables"]) for x in ra if "error" not in x]
        mb = [measurements(x["tables"]) for x in rb if "error" not in x]
        if not ma or not mb:
            rows.append((name, "", "(whole benchmark)", "", "-", "-", "", "", "failed: " + "; ".join(errs[:2])))
            continue
        keys = list(dict.fromkeys([k for m in ma + mb for k in m]))
        for key in keys:
            va = [m[key] for m in ma if key in m]
            vb = [m[key] for m in mb if key in m]
            kind = (va or vb)[0][0]
            best = min if kind == "time" else max
            a = best(v for _, v in va) if va else None
            b = best(v for _, v in vb) if vb else None
            if a is None or b is None:
                rows.append((name, *key, fmt(kind, a), fmt(kind, b), "", "",
                             "missing before" if a is None else "missing after"))
                continue
            spread = [spread_of([v for _, v in vs], kind) for vs in (va, vb)]
            noise = max(min_noise, *spread)
            slow = (b / a if kind == "time" else a / b) if a > 0 and b > 0 else math.nan
            verdict = "n/a" if math.isnan(slow) else \
                "slower" if slow > 1 + noise else "faster" if slow < 1 / (1 + noise) else "same"
            rows.append((name, *key, fmt(kind, a), fmt(kind, b), f"{slow:.2f}", f"{noise:.0%} ({len(va)}+{len(vb)})",
                         verdict))
        for e in errs:
            rows.append((name, "", "(a run failed)", "", "", "", "", "", e))
    return rows


def from_logs(logdir):
    """The per-run results kept by ``--logs DIR`` (``<bench>-<A|B><round>.json``), to summarise again."""
    results, present = {}, [set(), set()]
    for f in sorted(Path(logdir).glob("bench_*-[AB]*.log")):
        name, tag = f.stem.rsplit("-", 1)
        k = "AB".index(tag[0])
        present[k].add(name)
        js = f.with_suffix(".json")
        res = json.loads(js.read_text()) if js.exists() else {"error": "no tables (failed or still running)"}
        results.setdefault(name, ([], []))[k].append(res)
    for name in results:                    # a benchmark run by one tree only is missing in the other
        for k in (0, 1):
            if not results[name][k]:
                present[k].discard(name)
    return results, present


def print_rows(rows):
    header = ("benchmark", "table", "row", "column", "before", "after", "time after/before", "noise (runs)", "verdict")
    cells = [header] + [tuple(str(c) for c in r) for r in rows]
    cells = [tuple(c if len(c) <= 60 else c[:57] + "..." for c in r) for r in cells]
    w = [max(len(r[i]) for r in cells) for i in range(len(header))]
    for k, r in enumerate(cells):
        print("  ".join(c.ljust(w[i]) if i < 4 or i == 8 else c.rjust(w[i]) for i, c in enumerate(r)))
        if k == 0:
            print("  ".join("-" * x for x in w))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--run-one":
        tree, bench, out, clock = argv[1:5]
        run_one(tree, bench, out, argv[6:], clock)
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trees", nargs="*", help="BEFORE_DIR AFTER_DIR (source trees with src/ and benchmarks/)")
    ap.add_argument("--before", help="a git revision for the before tree (a temporary worktree)")
    ap.add_argument("--after", help="the after tree's directory (default: the checkout holding this file)")
    ap.add_argument("--rounds", type=int, default=3, help="runs of each benchmark per tree (default 3)")
    ap.add_argument("--only", nargs="+", help="benchmark names (bench_kinematics ...); default: all")
    ap.add_argument("--quick", action="store_true", help="the small sizes of QUICK")
    ap.add_argument("--clock", choices=("cpu", "wall"), default="wall",
                    help="cpu: the benchmarks' perf_counter reads the process's CPU time (a loaded machine)")
    ap.add_argument("--min-noise", type=float, default=0.05, help="the least relative noise (default 0.05)")
    ap.add_argument("--timeout", type=float, default=1800, help="seconds a run may take (default 1800)")
    ap.add_argument("--json", help="also write the comparison rows to this file")
    ap.add_argument("--logs", help="keep each run's output and tables in this directory")
    ap.add_argument("--from-logs", help="only summarise the runs an earlier --logs DIR kept (no new runs)")
    a = ap.parse_args(argv)
    if a.from_logs:
        rows = summarise(*from_logs(a.from_logs), a.min_noise)
        print(f"summary of the runs kept in {a.from_logs}; noise at least {a.min_noise:.0%}")
        print_rows(rows)
        return
    python = sys.executable
    tmp = None
    if a.before:
        if a.trees:
            ap.error("give BEFORE_DIR AFTER_DIR or --before REV, not both")
        tmp = tempfile.mkdtemp(prefix="redkin-before-")
        subprocess.run(["git", "-C", str(HERE.parent), "worktree", "add", "--detach", "-q", tmp, a.before],
                       check=True)
        trees = [Path(tmp), Path(a.after or HERE.parent).resolve()]
    elif len(a.trees) == 2:
        trees = [Path(t).resolve() for t in a.trees]
    else:
        ap.error("give BEFORE_DIR AFTER_DIR or --before REV")
    logdir = a.logs or tempfile.mkdtemp(prefix="redkin-compare-")
    os.makedirs(logdir, exist_ok=True)
    try:
        names = sorted(benches(trees[0]) | benches(trees[1]))
        if a.only:
            names = [n for n in names if n in a.only] + [n for n in a.only if n not in names]
        revs = [subprocess.run(["git", "-C", str(t), "rev-parse", "--short", "HEAD"], capture_output=True,
                               text=True).stdout.strip() or "?" for t in trees]
        load0, t0 = os.getloadavg(), time.perf_counter()
        for t in trees:
            compile_cache(t, python)
        results, present = compare(trees, names, a.rounds, a.quick, python, logdir, a.timeout,
                                   a.clock, lambda s: print(s, file=sys.stderr, flush=True))
        rows = summarise(results, present, a.min_noise)
        load1 = os.getloadavg()
        runs = [x for ra, rb in results.values() for x in ra + rb if "error" not in x]
        mean_load = sum(sum(x["load"]) / 2 for x in runs) / max(len(runs), 1)
        print(f"before: {trees[0]} ({revs[0]}); after: {trees[1]} ({revs[1]}); python {python}")
        print(f"{a.rounds} interleaved rounds per benchmark and tree{', --quick sizes' if a.quick else ''}, "
              f"{a.clock} clock; best of the rounds; noise = the larger of the two trees' median / best - 1, at "
              f"least {a.min_noise:.0%}")
        print(f"load average (1 min): {load0[0]:.1f} at the start, {load1[0]:.1f} at the end, {mean_load:.1f} mean "
              f"over the runs; {os.cpu_count()} cores; {time.perf_counter() - t0:.0f} s in all")
        print_rows(rows)
        counts = {v: sum(r[-1] == v for r in rows) for v in ("faster", "same", "slower")}
        print(f"\n{counts['faster']} faster, {counts['same']} same within noise, {counts['slower']} slower; "
              f"{len(rows) - sum(counts.values())} other (missing or failed)")
        if a.json:
            Path(a.json).write_text(json.dumps({"trees": [str(t) for t in trees], "revs": revs,
                                                "rows": rows, "load": [load0[0], load1[0], mean_load]}, indent=1))
    finally:
        if tmp:
            subprocess.run(["git", "-C", str(HERE.parent), "worktree", "remove", "--force", tmp], check=False)
        if not a.logs:
            shutil.rmtree(logdir, ignore_errors=True)


if __name__ == "__main__":
    main()

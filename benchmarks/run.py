"""Run every benchmark (``make bench``): each benchmarks/bench_*.py module's main(), in name order.

    .venv/bin/python benchmarks/run.py                      # every benchmark, its tables on stdout
    .venv/bin/python benchmarks/run.py --only bench_retime  # some of them
    .venv/bin/python benchmarks/run.py --json out.json      # also every table as JSON (cells as printed)
    PYTHONPATH=src .venv/bin/python benchmarks/run.py --markdown   # the README's Performance section

``--markdown`` runs bench_kinematics, bench_redundancy and bench_trajectory at their default sizes (their
tables go to stderr) and prints on stdout the README's "Performance" section body, verbatim: the machine and
load line, the tables (units in every header) and the notes, every number from this run. No network, no
browser: every benchmark runs offline.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import json
import math
import os
import sys
import time
from pathlib import Path

here = Path(__file__).resolve().parent
sys.path.insert(0, str(here))

#: The benchmarks the README's Performance section reads.
README_BENCHES = ("bench_kinematics", "bench_redundancy", "bench_trajectory")


def run(names, argv=()):
    """Run the benchmarks ``names`` (module names) in this process; returns ``{name: [table, ...]}``."""
    import _common
    out = {}
    for name in names:
        print(f"\n===== {name} =====", flush=True)
        t0 = time.perf_counter()
        k = len(_common.TABLES)
        importlib.import_module(name).main(list(argv))
        out[name] = _common.TABLES[k:]
        print(f"({name}: {time.perf_counter() - t0:.1f} s)", flush=True)
    return out


def machine_line():
    """numba_info's one line about the machine and the compiled paths."""
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        import numba_info  # noqa: F401
    return buf.getvalue().strip()


def _num(cell):
    """The leading number of a printed cell ("43.1", "1,234 targets/s", "25.3 µs/call", "8.0x")."""
    return float(cell.split()[0].replace(",", "").rstrip("x"))


def _find(tables, title, label, col):
    """The cell at row ``label`` (a prefix of its first cell), column ``col`` of the table whose title starts
    with ``title``; a KeyError naming them when a benchmark no longer prints it."""
    for tab in tables:
        if tab["title"].startswith(title) and col in tab["header"]:
            for r in tab["rows"]:
                if r[0].strip().startswith(label.strip()):
                    return r[tab["header"].index(col)]
    raise KeyError(f"no row {label!r}, column {col!r} in a table {title!r}: update run.py's markdown()")


def _g(v, digits=2):
    """A number to ``digits`` significant digits, plain notation (43, 0.105, 2.3, 675)."""
    if v == 0 or math.isnan(v):
        return f"{v:g}"
    s = f"{v:.{digits}g}"
    return f"{float(s):,.0f}" if "e" in s or float(s) >= 10 ** digits else s


def markdown(results, machine, loads, wall):
    """The README's Performance section body from the tables of ``README_BENCHES``."""
    K, R, T = (results[n] for n in README_BENCHES)
    k = lambda *a: _find(K, *a)  # noqa: E731
    r = lambda *a: _find(R, *a)  # noqa: E731
    t = lambda *a: _find(T, *a)  # noqa: E731
    ik = "Batch IK on"
    n_ik = int(k(ik, "redkin ik_all, 4", "solutions").replace(",", "")) // 4
    base_ms, all_ms = _num(k(ik, "NumPy transcription", "ms")), _num(k(ik, "redkin ik_all, 4", "ms"))
    out_ms, floor_ms = _num(k(ik, "redkin ik_all(..., out=", "ms")), _num(k(ik, "floor", "ms"))
    fk = "Batch forward kinematics"
    n_fk = int(next(tab for tab in K if tab["title"].startswith(fk))["title"].split()[4].replace(",", ""))
    red = "Redundant space"
    n_map = int(next(x[0] for x in next(tab for tab in R if tab["title"].startswith(red))["rows"]
                     if x[0].startswith("redundancy_map")).split()[1].replace(",", ""))
    map_rate = _num(r(red, "redundancy_map", "result"))
    samp_rate = _num(r(red, "dense sampling", "result"))
    lat = "Single-target latency"
    lat_us = lambda label: _num(k(lat, label, "us / call"))  # noqa: E731
    tr = "Trajectory tracking"
    n_tr = int(t(tr, "track eq43, manipulability", "size").split()[0])
    naive = _num(t(tr, "baseline: per-sample loop", "wall time"))
    dt_ms = next(tab for tab in T if tab["title"].startswith(tr))["title"].split("dt = ")[1].split(" s")[0]
    dt_ms = _g(float(dt_ms) * 1e3)
    valid = next((tab for tab in K if tab["title"].startswith("ik_all validity")), None)

    lines = [
        f"From `PYTHONPATH=src .venv/bin/python benchmarks/run.py --markdown` (this section is its output, verbatim; "
        f"{wall / 60:.0f} min) on {machine.removeprefix('machine: ')}.",
        f"Load average (1 min) {loads[0]:.1f} at the start and {loads[1]:.1f} at the end, on "
        f"{os.cpu_count()} cores. The rows come from `benchmarks/bench_kinematics.py` (IK, FK, validity), "
        "`bench_redundancy.py` (redundant space) and `bench_trajectory.py` (tracking), each printing its baselines "
        "measured in the same run. Times are wall-clock, so they grow with the load (other jobs' share of the cores); "
        "the batch rows move most (the baselines run on one core, the compiled kernels on every core)."
        + (" The load was above the core count: these are the times of a shared machine, not of an idle one."
           if max(loads) > (os.cpu_count() or 1) else ""),
        "",
        "| batch call | inputs | time (ms) | rate (M/s) | baseline in the same run | baseline time (ms) "
        "| baseline rate (M/s) | speed-up (×) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
        f"| `ik_all`, all 4 branches + limit checks | {n_ik:,} targets | {_g(all_ms)} | "
        f"{_g(4 * n_ik / all_ms / 1e3)} solutions | NumPy transcription of eqs. (19)-(39), one branch "
        "(speed-up per solution) | "
        f"{_g(base_ms)} | {_g(n_ik / base_ms / 1e3)} solutions | {_g(4 * base_ms / all_ms)} |",
        f"| the same with `out=` (the buffers of an earlier result) | {n_ik:,} targets | {_g(out_ms)} | "
        f"{_g(4 * n_ik / out_ms / 1e3)} solutions | | | | |",
        f"| floor: allocating and writing `ik_all`'s output alone | {n_ik:,} targets | {_g(floor_ms)} | | | | | |",
    ]
    for label, name in (("position(q)", "`position(q)`, eq. (12)"), ("fk(q)", "`fk(q)` 4×4, eq. (11)"),
                        ("jacobian(q)", "`jacobian(q)`"), ("manipulability(q)", "`manipulability(q)`, eq. (45)")):
        lines.append(f"| {name} | {n_fk:,} configurations | {_g(_num(k(fk, label, 'ms')))} | "
                     f"{_g(_num(k(fk, label, 'M configurations/s')))} | | | | |")
    lines += [
        f"| `redundancy_map` | {n_map:,} targets | {_g(n_map / map_rate * 1e3)} | {_g(map_rate / 1e6)} targets | "
        f"sampling eps at 1° (360 `ik_all` per target; "
        f"{_num(r(red, 'sampling error', 'result').split()[1].rstrip('°')):.1f}° wrong at most) | "
        f"{_g(n_map / samp_rate * 1e3)} | {_g(samp_rate / 1e6)} targets | {_g(map_rate / samp_rate)} |",
        "",
        "| single call | time (µs per call) | baseline in the same run | baseline time (µs per call) | speed-up (×) |",
        "| --- | --- | --- | --- | --- |",
    ]
    one = lat_us("baseline transcription")
    for label, name in (("ik_all(p list", "`ik_all(p, eps)`, p a list, eps a float"),
                        ("ik_all(p (3,) array", "`ik_all(p, eps)`, p a (3,) array"),
                        ("ik(p (3,)", "`ik(p, eps, base, elbow)`")):
        lines.append(f"| {name} | {_g(lat_us(label))} | the transcription on one target | {_g(one)} | "
                     f"{_g(one / lat_us(label))} |")
    pos, pos1 = lat_us("position(q) of one"), lat_us("position(q) of a batch of one")
    lines.append(f"| `position(q)`, q a (4,) array | {_g(pos)} | the batch path, q (1, 4) | {_g(pos1)} | "
                 f"{_g(pos1 / pos)} |")
    for preset in ("lwa", "paper"):
        a = _num(r(red, f"redundant_range, 1 target ({preset}", "result"))
        b = _num(r(red, f"  baseline: sampling eps at 1°, 1 target ({preset}", "result"))
        lines.append(f"| `redundant_range`, one target ({preset} limits) | {_g(a)} | sampling eps at 1° "
                     f"(one `ik_all` on 360 eps), inexact | {_g(b)} | {_g(b / a)} |")
    lines += [
        "",
        "`track` cuts the feasible eps sets by the arm's self-collision by default (`self_collision=True`).",
        "",
        f"| tracking eq. (43), dt = {dt_ms} ms | samples | time (s) | baseline in the same run | baseline time (s) "
        "| speed-up (×) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    tracks = [("track eq43, manipulability", '`track(..., "manipulability")`', True),
              ("track eq43, manipulability, no rate bound",
               '`track(..., "manipulability", eps_rate=inf)` (the per-sample optimum)', True),
              ("track eq43, limits", '`track(..., "limits")`', False),
              ("track eq43, mid-range", '`track(..., "mid-range")`', False),
              ("track eq43, constant", '`track(..., "constant", eps=-0.5)`', False)]
    if any(x[0].startswith("track eq43, manipulability, self_collision=False") for tab in T for x in tab["rows"]):
        tracks.insert(1, ("track eq43, manipulability, self_collision=False",
                        '`track(..., "manipulability", self_collision=False)` (no self-collision cut)', True))
    for label, name, vs in tracks:
        s = _num(t(tr, label, "wall time"))
        lines.append(f"| {name} | {n_tr} | {_g(s)} | "
                     + (f"per-sample loop, 1° grid + `minimize_scalar` | {_g(naive)} | {_g(naive / s)} |" if vs
                        else "| | |"))
    lines += [
        "",
        f"A fresh batch IK result takes {_num(k(ik, 'redkin ik_all, 4', 'x floor')):.2f}x the floor's time, into "
        f"the buffers of an earlier result (`out=`) {_num(k(ik, 'redkin ik_all(..., out=', 'x floor')):.2f}x: the "
        f"{_g(all_ms - out_ms)} ms between the two is allocating and first touching the "
        f"{n_ik * (16 * 8 + 4) / 1e6:.0f} MB of a new result.",
    ]
    if valid is not None:
        cfg = valid["rows"][0][1]
        lines.append(f"`ik_all` against an independent reference (D-H product, law of cosines), {cfg} configurations "
                     f"and random (p, eps) per arm, {len(valid['rows'])} arms: "
                     f"{sum(int(x[2]) for x in valid['rows'])} missed, {sum(int(x[3]) for x in valid['rows'])} "
                     "false valid.")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", help="benchmark module names (default: every bench_*.py)")
    ap.add_argument("--json", help="also write every table printed, per benchmark, to this file")
    ap.add_argument("--markdown", action="store_true",
                    help="print the README's Performance section (bench_kinematics, _redundancy, _trajectory)")
    ap.add_argument("--from-json", help="with --markdown: the section from the tables an earlier --json run wrote")
    a = ap.parse_args(argv)
    if a.markdown and a.from_json:
        results = json.loads(Path(a.from_json).read_text())
        run_info = results.pop("_run")
        print(markdown(results, run_info["machine"], run_info["loads"], run_info["wall"]))
        return
    names = list(README_BENCHES) if a.markdown else a.only or sorted(f.stem for f in here.glob("bench_*.py"))
    if not a.markdown:
        print(machine_line(), flush=True)
        results = run(names)
    else:
        machine = machine_line()
        loads, t0 = [os.getloadavg()[0]], time.perf_counter()
        with contextlib.redirect_stdout(sys.stderr):        # the benchmarks' tables to stderr, the section to stdout
            results = run(names)
        loads.append(os.getloadavg()[0])
        wall = time.perf_counter() - t0
        print(markdown(results, machine, loads, wall))
        results["_run"] = {"machine": machine, "loads": loads, "wall": wall}
    if a.json:
        Path(a.json).write_text(json.dumps(results, indent=1, ensure_ascii=False))


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    main()

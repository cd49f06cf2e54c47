"""``redkin study``: a modular design study from a TOML file, on Dask or in this process, resumable.

The TOML file (SI units: m, rad; docs/study.md)::

    resolution = 0.02                 # m, target spacing of a box region
    chunk_size = 16384                # optional, targets per task
    dead_below = 0.1745               # optional, rad
    eps_samples = 16                  # optional, eps samples of the manipulability (3 links)
    phi_samples = 24                  # optional, samples per redundant angle (n != 3 links; default by n)

    [region]                          # exactly one of: lo + hi (a box), points, csv, path (+ dt),
    lo = [0.2, -0.3, 0.1]             # workspace (+ floor, and base, tip, lock for a URDF)
    hi = [0.6, 0.3, 0.6]

    # [region]
    # workspace = "robot.urdf"        # the cells this arm reaches ("paper" / "lwa": the PowerCube presets),
    # lock = { arm_3_joint = 0.0 }    # at `resolution`; floor = 0.0 cuts them below z = 0 m

    [candidates]
    base_height = [0.30]
    l2 = [0.30]                       # l2, l3, l4 (, l5 ...): every combination; or
    l3 = [0.20, 0.30, 0.40]           # links = [[l2, l3, l4], [l2, l3, l4, l5], ...] (any n >= 2, mixed)
    l4 = [0.10, 0.20, 0.30]
    limits = "lwa"                    # or "paper" (extended to 1 + n joints), or [[lo, hi], x (1 + n)] (rad)

The output folder holds ``study.json`` (the study as read), ``store/`` (one file per finished
candidate, written as it finishes), ``results.csv`` and ``pareto.png``. A rerun into the same
folder skips the candidates already in ``store/``.
"""
from __future__ import annotations

import contextlib
import itertools
import json
import math
import sys
import time
from pathlib import Path

import click
import numpy as np

from .._io import atomic_file, package_version
from ..analysis import Box, DesignStudy, Points, ResultStore, Workspace, grid, path_points
from ..analysis.candidates import check_count
from ..analysis.study import MAX_CORE_HOURS, max_workers
from .common import CTX, checkpoint, emit, fmt_num, json_ready, main

__all__ = ["load_study", "STUDY_FILE"]

#: The marker and description of a study output folder.
STUDY_FILE = "study.json"
_TOP = {"resolution", "chunk_size", "dead_below", "eps_samples", "phi_samples", "region", "candidates"}
_REGION = {"lo", "hi", "points", "csv", "path", "dt", "workspace", "floor", "base", "tip", "lock", "tol"}
_LINK_KEYS = tuple(f"l{k}" for k in range(2, 14))          # l2 .. l13: up to MAX_LINKS = 11 pitch links
_CANDIDATES = {"base_height", "links", "limits", *_LINK_KEYS}


def _unknown(table, allowed, where):
    extra = sorted(set(table) - allowed)
    if extra:
        raise ValueError(f"{where}: unknown key{'s' if len(extra) > 1 else ''} {', '.join(map(repr, extra))}; "
                         f"allowed: {', '.join(sorted(allowed))}")


def _table(doc, name, where):
    t = doc.get(name)
    if not isinstance(t, dict):
        raise ValueError(f"{where}: [{name}] table is missing")
    return t


def _list(v, name):
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return [v]
    if not isinstance(v, list) or not v:
        raise ValueError(f"{name} must be a number or a non-empty list of numbers (m), got {v!r}")
    return v


def _workspace(t, base, where, resolution):
    import warnings

    from ..arm import powercube
    from ..models import PRESET_LIMITS
    from ..models.structure import PlaceholderInertiaWarning
    from ..models.urdf import from_urdf
    if resolution is None:
        raise ValueError(f"{where}: resolution (m) is required for a workspace region")
    src = t["workspace"]
    if not isinstance(src, str):
        raise ValueError(f"{where} [region]: workspace must be a preset name or a URDF file, got {src!r}")
    extra = {k: t[k] for k in ("base", "tip", "lock", "tol") if k in t}
    if src in PRESET_LIMITS:
        if extra:
            raise ValueError(f"{where} [region]: {', '.join(extra)} apply to a URDF workspace, not the preset {src!r}")
        arm = powercube(src)
    else:
        f = Path(src) if Path(src).is_absolute() else base / src
        if not f.is_file():
            raise ValueError(f"{where} [region]: workspace must be {' or '.join(map(repr, PRESET_LIMITS))} or a "
                             f"URDF file; no file {str(f)!r}")
        lock = extra.get("lock", {})
        if not isinstance(lock, dict):
            raise ValueError(f"{where} [region]: lock must be a table {{joint = value (rad)}}, got {lock!r}")
        try:
            with warnings.catch_warnings():             # a workspace has no dynamics: placeholder inertials are fine
                warnings.simplefilter("ignore", PlaceholderInertiaWarning)
                arm = from_urdf(f, base=extra.get("base"), tip=extra.get("tip"), lock=lock, tol=extra.get("tol"))
        except ValueError as e:                       # the URDF's refusal, one line naming the study file
            raise ValueError(f"{where} [region] workspace: {e}") from None
    floor = t.get("floor")
    if floor is not None and (isinstance(floor, bool) or not isinstance(floor, (int, float))):
        raise ValueError(f"{where} [region]: floor must be a height (m), got {floor!r}")
    return Workspace(arm, resolution, floor=floor)


def _region(t, base, where, resolution=None):
    _unknown(t, _REGION, f"{where} [region]")
    kinds = [k for k in ("lo", "points", "csv", "path", "workspace") if k in t]
    if "hi" in t and "lo" not in t:
        kinds.append("hi")
    if len(kinds) != 1:
        raise ValueError(f"{where} [region]: give exactly one of lo + hi (a box), points, csv, path, workspace; "
                         f"got {', '.join(kinds) or 'none'}")
    kind = kinds[0]
    if kind != "workspace" and ({"floor", "base", "tip", "lock", "tol"} & set(t)):
        raise ValueError(f"{where} [region]: floor, base, tip, lock and tol belong to a workspace region")
    if kind == "workspace":
        return _workspace(t, base, where, resolution)
    if kind in ("lo", "hi"):
        if "lo" not in t or "hi" not in t:
            raise ValueError(f"{where} [region]: a box needs both lo and hi (m)")
        return Box(t["lo"], t["hi"])
    if kind == "points":
        return Points(t["points"], name="points")
    if kind == "csv":
        f = Path(t["csv"]) if Path(t["csv"]).is_absolute() else base / t["csv"]
        if not f.is_file():
            raise ValueError(f"{where} [region]: no file {str(f)!r}")
        try:
            pts = np.loadtxt(f, delimiter=",", ndmin=2, comments="#")
        except ValueError as e:
            raise ValueError(f"{where} [region]: {f} is not a CSV of x,y,z rows (m): {e}") from None
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise ValueError(f"{where} [region]: {f} must have three columns x,y,z (m), got shape {pts.shape}")
        return Points(pts, name=f.stem)
    from ..planning import paths as P
    if t["path"] not in ("eq43", "eq44"):
        raise ValueError(f"{where} [region]: path must be 'eq43' or 'eq44', got {t['path']!r}")
    dt = t.get("dt", 0.01)
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"{where} [region]: dt must be a positive number (s), got {dt!r}")
    return path_points(getattr(P, t["path"])(), float(dt))


def _candidates(t, where):
    _unknown(t, _CANDIDATES, f"{where} [candidates]")
    per = [k for k in _LINK_KEYS if k in t]
    if ("links" in t) == bool(per):
        raise ValueError(f"{where} [candidates]: give either links = [[l2, l3, l4, ...], ...] or l2, l3, l4 (, l5 ...) "
                         f"lists")
    if per and (len(per) < 3 or per != list(_LINK_KEYS[:len(per)])):
        need = [k for k in _LINK_KEYS[:max(3, int(per[-1][1:]) - 1)] if k not in t]
        raise ValueError(f"{where} [candidates]: give l2, l3, l4 and any further links in order (m), missing "
                         f"{', '.join(need)}")
    heights = _list(t.get("base_height", [0.30]), "base_height")
    if "links" in t:
        links = t["links"]
        if not isinstance(links, list) or not links:
            raise ValueError(f"{where} [candidates]: links must be a non-empty list of [l2, l3, l4, ...] (m)")
        check_count(len(heights), len(links))
    else:
        lists = [_list(t[k], k) for k in per]
        check_count(len(heights), *map(len, lists))                 # before the product is built
        links = list(itertools.product(*lists))
    for k, lk in enumerate(links):
        if not isinstance(lk, (list, tuple)) or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                        for v in lk):
            raise ValueError(f"{where} [candidates]: links[{k}] must be a list of lengths (m), got {lk!r}")
    return grid(heights, links, limits=t.get("limits", "lwa"))


def load_study(path) -> tuple:
    """``(DesignStudy, document)`` from a TOML file; ValueError (one line, naming the file) on bad input."""
    if sys.version_info >= (3, 11):
        import tomllib
    else:                                   # Python 3.10: tomllib's backport
        import tomli as tomllib
    path = Path(path)
    where = str(path)
    if path.is_dir():
        raise ValueError(f"{where} is a folder, not a study TOML file")
    if not path.is_file():
        raise ValueError(f"no study file {where!r}")
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise ValueError(f"{where}: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{where}: bad TOML: {e}") from None
    _unknown(doc, _TOP, where)
    res = doc.get("resolution")
    try:
        region = _region(_table(doc, "region", where), path.parent, where,
                         res if isinstance(res, (int, float)) and not isinstance(res, bool) else None)
        cands = _candidates(_table(doc, "candidates", where), where)
    except TypeError as e:                                   # a value of the wrong kind: bad input, one line
        raise ValueError(f"{where}: {e}") from None
    except ValueError as e:                                  # named with the file once
        raise ValueError(str(e) if str(e).startswith(where) else f"{where}: {e}") from None
    opts = {k: doc[k] for k in ("resolution", "chunk_size", "dead_below", "eps_samples", "phi_samples") if k in doc}
    for k, v in opts.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{where}: {k} must be a number, got {v!r}")
    if isinstance(region, Box) and "resolution" not in opts:
        raise ValueError(f"{where}: resolution (m) is required for a box region")
    try:
        study = DesignStudy(region, cands, **opts)
    except (ValueError, TypeError) as e:
        raise ValueError(f"{where}: {e}") from None
    return study, doc


def _check_out(out: Path):
    if out.exists():
        if not out.is_dir():
            raise ValueError(f"{out} exists and is a file; give a folder name for --out")
        if any(out.iterdir()) and not (out / STUDY_FILE).is_file():
            raise ValueError(f"{out} is a non-empty folder that is not a redkin study folder (no {STUDY_FILE}); "
                             f"choose a new or empty folder")


def _bars(study):
    from tqdm import tqdm
    n = len(study.candidates)
    overall = tqdm(total=n * study.targets, desc="targets", unit="target", unit_scale=True, disable=None,
                   position=0, leave=False)
    cands = tqdm(total=n, desc="candidates", unit="cand", disable=None, position=1, leave=False)
    seen = {}

    def progress(i, targets, finished):
        checkpoint()
        overall.update(targets)
        seen[i] = seen.get(i, 0) + targets
        cands.set_postfix_str(f"{study.candidates[i].name}: {100 * seen[i] / study.targets:.0f}%", refresh=False)
        if finished:
            cands.update(1)
    return (overall, cands), progress


#: How long ``--scheduler`` waits for the scheduler (Dask's Client timeout).
SCHEDULER_TIMEOUT = "10s"
_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")


def _connect(address):
    """A Client of the scheduler at ``address`` (checked first: scheme://host:port); a usage error otherwise."""
    scheme, sep, rest = str(address).partition("://")
    host, colon, port = rest.rpartition(":")
    if not sep or scheme not in _SCHEMES or not colon or not host or not port.isascii() or not port.isdigit() \
            or not 0 < int(port) < 65536 or (host.startswith("[") != host.endswith("]")):
        raise click.UsageError(f"--scheduler must be a Dask scheduler address {' / '.join(s + '://' for s in _SCHEMES)}"
                               f"host:port (e.g. tcp://host:8786), got {address!r}")
    from dask.distributed import Client
    try:
        return Client(address, timeout=SCHEDULER_TIMEOUT)
    except Exception as e:                               # noqa: BLE001 - any failure to connect is the address's
        first = str(e).splitlines()[0] if str(e) else "no detail"
        raise click.UsageError(f"--scheduler {address}: cannot connect ({type(e).__name__}: {first})") from None


@main.command("study", context_settings=CTX)
@click.argument("toml_file", metavar="STUDY.toml")
@click.option("--scheduler", default=None, help="A Dask scheduler address (tcp://host:8786); default: a "
                                                "LocalCluster on this machine.")
@click.option("--workers", type=click.IntRange(min=0), default=None,
              help="Workers of the LocalCluster [default: the cores]; 0: run in this process without Dask.")
@click.option("--out", "out", default=None, help="Output folder [default: STUDY-study in the current folder].")
@click.option("--max-core-hours", "max_core_hours", type=click.FloatRange(min=0, min_open=True, max=1e9),
              default=MAX_CORE_HOURS, show_default=True,
              help="Refuse a study estimated above this many core-hours (raise it for a cluster).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def study_cmd(toml_file, scheduler, workers, out, max_core_hours, as_json):
    """Run the design study of STUDY.toml (docs/study.md): per candidate arm (any number of links) the reachable
    share, mean and min feasible redundant-angle measure and share, min manipulability and dead-spot volume over
    the region. Ranks by mean_measure, or by mean_share when the candidates' link counts differ. Resumable:
    finished candidates are written as they finish, and a rerun into the same --out skips them.
    """
    study, doc = load_study(toml_file)
    if scheduler is not None and workers is not None:
        raise click.UsageError("give --scheduler or --workers, not both")
    if workers is not None and workers > max_workers():
        raise click.UsageError(f"--workers must be at most {max_workers()} (4 per core of this machine), got {workers}")
    try:
        study.check_work(max_core_hours)                     # before anything is written
    except ValueError as e:
        raise ValueError(f"{toml_file}: {e}") from None
    out = Path(out) if out is not None else Path(f"{Path(toml_file).stem}-study")
    _check_out(out)
    with contextlib.ExitStack() as stack:
        client = stack.enter_context(_connect(scheduler)) if scheduler is not None else None   # before the folder
        store = ResultStore(out / "store")
        before = set(store.keys())
        out.mkdir(parents=True, exist_ok=True)
        with atomic_file(out / STUDY_FILE) as fh:
            json.dump(json_ready({"study": doc, "file": str(toml_file), "redkin": package_version(),
                                  "targets_per_candidate": study.targets, "candidates": len(study.candidates)}),
                      fh, indent=1)
        bars, progress = _bars(study)
        t0 = time.perf_counter()
        kw = dict(store=store, progress=progress, max_core_hours=max_core_hours)
        try:
            if workers == 0:
                result = study.run(client="process", **kw)
            elif client is not None:
                result = study.run(client=client, **kw)
            else:
                result = study.run(n_workers=workers, **kw)
        finally:
            for b in bars:
                b.close()
    seconds = time.perf_counter() - t0
    checkpoint()
    from ..viz.canvas import save_figure
    from ..viz.study import plot_pareto
    result.to_csv(out / "results.csv")
    save_figure(plot_pareto(result), out / "pareto.png")
    skipped = sum(1 for a in study.candidates if study.key(a) in before)
    front = result.pareto()
    rank = result.rank_column
    mu = result.measure_unit()
    rep = {"candidates": len(result), "computed": len(result) - skipped, "skipped": skipped,
           "targets_per_candidate": study.targets, "seconds": seconds, "link_counts": list(result.link_counts),
           "ranked_by": rank, "pareto_objectives": list(result.default_objectives),
           "pareto": [r["name"] for r in front], "table": result.table(sort=rank),
           "files": [str(out / n) for n in ("results.csv", "pareto.png", STUDY_FILE)],
           "units": {"length": "m", "angle": "rad", "measure": mu, "share": "share of (2 pi)^(n-2)",
                     "volume": "m^3", "manipulability": "m^3"}}
    what = (f"mean feasible-eps measure ({mu})" if rank == "mean_measure" and mu == "rad" else
            f"mean feasible measure of the redundant angles ({mu})" if rank == "mean_measure" else
            "mean_share, the mean feasible share of the redundant-angle torus (link counts "
            f"{', '.join(map(str, result.link_counts))}: measures in rad^(n-2) are not comparable)")
    lines = [f"study: {len(result)} candidates x {study.targets} targets; computed {rep['computed']}, "
             f"skipped {skipped} (already in {out / 'store'}); {seconds:.1f} s",
             f"best by {what}:"]
    for r in rep["table"][:5]:
        lines.append(f"  {r['name']}: reachable {fmt_num(r['reachable'], 4)}, mean {fmt_num(r['mean_measure'], 4)} "
                     f"{'rad^' + str(r['n_links'] - 2) if r['n_links'] != 3 else 'rad'}, "
                     f"share {fmt_num(r['mean_share'], 4)}, min {fmt_num(r['min_measure'], 4)}, "
                     f"min manipulability {fmt_num(r['min_manipulability'], 4)} "
                     f"m^3, dead volume {fmt_num(r['dead_volume'], 4)} m^3")
    lines.append(f"pareto ({', '.join(result.default_objectives)}): " + "; ".join(rep["pareto"]))
    lines += [f"wrote {f}" for f in rep["files"]]
    emit(rep, as_json, "\n".join(lines))

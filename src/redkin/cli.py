"""The ``redkin`` command line (also ``python -m redkin``).

Conventions shared by every command:

* ``--unit cm|mm|m`` sets the length unit of inputs *and* outputs (default m);
  ``--deg`` makes angles degrees in and out (default rad).
* ``--limits paper|lwa`` picks the PowerCube preset (see :func:`redkin.powercube`).
* ``--json`` prints one JSON object with stable keys; its ``units`` key says
  which units the numbers are in.
* Bad input exits with status 2 and one line on stderr, ``redkin: error: ...``.
* ``--out DIR`` folders are written whole or not at all (:class:`redkin._io.OutputDir`:
  built in a hidden staging folder, a ``manifest.json`` with the files, their SHA-256, the
  command line and the version, then swapped in); single files (``--plot``) are written
  under a temporary name and renamed. A failed or interrupted run leaves the previous
  results as they were and creates nothing.
* Ctrl-C stops cleanly: exit status 130 and one line ``redkin: interrupted``.
* JSON output never holds NaN or infinity (``null`` where a value does not exist).

Exit status: 0 success, 2 bad input (anything the command line, an input file, the
output folder or the size of the work is to blame for: ValueError, OSError, MemoryError,
click's usage errors), 130 interrupted, 1 an internal error: any other exception is a bug
in redkin, reported as one line ``redkin: internal error: ...``; set ``REDKIN_DEBUG=1`` to
get its traceback. Numerical RuntimeWarnings are not printed (results are checked
instead: a non-finite result is an error); other warnings print as one line each,
``redkin: warning: ...``, after a successful run.

Numbers may be negative (``redkin fk 0 -1.2 0.5 0``).
"""
from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import shlex
import sys
import warnings
from pathlib import Path

import click
import numpy as np

from . import redundancy
from ._io import OutputDir, package_version
from .arm import powercube
from .kinematics import forward, inverse
from .models import PRESET_LIMITS
from .planning import paths as P
from .planning import tracking as T
from .planning.policies import POLICIES, policy_from

_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
_CTX = dict(ignore_unknown_options=True, help_option_names=["-h", "--help"])


class _Group(click.Group):
    """The command group: Ctrl-C inside a command becomes :class:`Interrupted` (click would print a blank line)."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt:
            raise Interrupted() from None


class Interrupted(BaseException):
    """Ctrl-C during a command (outputs already cleaned up by the context managers)."""


_INTERRUPTED = [False]


def _on_sigint(signum, frame):
    _INTERRUPTED[0] = True
    raise KeyboardInterrupt


def _checkpoint():
    """Stop here if Ctrl-C was pressed and swallowed (raised inside a finalizer or a library's handler).

    Called by the progress callbacks and before an output folder is swapped in.
    """
    if _INTERRUPTED[0]:
        raise Interrupted()


@contextlib.contextmanager
def _interrupts():
    """Ctrl-C is remembered as well as raised, so that it stops the run even where Python swallows it.

    A KeyboardInterrupt raised while Python runs a finalizer or a weakref callback is only
    printed ("Exception ignored in ...") and the program goes on. The SIGINT handler
    here also sets a flag that :func:`_checkpoint` acts on, and such swallowed
    interrupts are not printed.
    """
    import signal
    import threading
    _INTERRUPTED[0] = False
    old_hook = sys.unraisablehook

    def hook(u):
        if u.exc_type is None or not issubclass(u.exc_type, KeyboardInterrupt):
            old_hook(u)
    sys.unraisablehook = hook
    old = None
    if threading.current_thread() is threading.main_thread() and \
            signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        old = signal.signal(signal.SIGINT, _on_sigint)
    try:
        yield
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)
        sys.unraisablehook = old_hook


class Units:
    """Conversions between the user's units and SI."""

    def __init__(self, unit="m", deg=False):
        self.unit, self.deg = unit, deg
        self.length = _UNITS[unit]

    def len_in(self, v):
        return np.asarray(v, dtype=float) * self.length

    def len_out(self, v):
        return np.asarray(v, dtype=float) / self.length

    def ang_in(self, v):
        v = np.asarray(v, dtype=float)
        return np.radians(v) if self.deg else v

    def ang_out(self, v):
        v = np.asarray(v, dtype=float)
        return np.degrees(v) if self.deg else v

    def as_dict(self):
        return {"length": self.unit, "angle": "deg" if self.deg else "rad"}


def common_options(f):
    """--unit, --deg, --limits, --json; the command receives ``units``, ``arm`` and ``as_json``."""
    @click.option("--unit", type=click.Choice(sorted(_UNITS)), default="m", show_default=True,
                  help="Length unit of inputs and outputs.")
    @click.option("--deg", is_flag=True, help="Angles in degrees (inputs and outputs).")
    @click.option("--limits", "limits", type=click.Choice(list(PRESET_LIMITS)), default="paper", show_default=True,
                  help="Joint-limit preset of the PowerCube arm.")
    @click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
    @functools.wraps(f)
    def wrapper(unit, deg, limits, as_json, **kw):
        return f(units=Units(unit, deg), arm=powercube(limits), as_json=as_json, **kw)
    return wrapper


def _floats(values, names):
    out = []
    for name, v in zip(names, values):
        try:
            x = float(v)
        except ValueError:
            raise click.UsageError(f"{name} must be a number, got {v!r}") from None
        if not math.isfinite(x):
            raise click.UsageError(f"{name} must be finite, got {v!r}")
        out.append(x)
    return out


def _json_ready(obj):
    """``obj`` with every non-finite float replaced by None (JSON has no NaN or infinity)."""
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_ready(v) for v in obj]
    return obj


def _emit(obj, as_json, text):
    if as_json:
        click.echo(json.dumps(_json_ready(obj), indent=2, sort_keys=False, allow_nan=False))
    else:
        click.echo(text)



def _command():
    """The command line of this run, for the manifest of an output folder."""
    ctx = click.get_current_context(silent=True)
    argv = (ctx.obj or {}).get("argv") if ctx is not None and isinstance(ctx.obj, dict) else None
    return shlex.join(["redkin", *(sys.argv[1:] if argv is None else argv)])


def _output_dir(out):
    """The whole-run output folder ``out`` (refused here, before any work, if it cannot be used)."""
    return OutputDir(out, _command(), package_version())


def _progress(desc):
    """A tqdm bar on stderr (terminals only, after 1 s) and the ``progress(text)`` callback that advances it."""
    from tqdm import tqdm
    bar = tqdm(desc=desc, unit="step", disable=None, delay=1.0, file=sys.stderr, leave=False,
               bar_format="{desc} [{elapsed}]{postfix}")

    def progress(text):
        _checkpoint()
        bar.set_postfix_str(text, refresh=False)
        bar.update(1)
    return bar, progress
def _num(x, nd=6) -> str:
    """A number for the text output: ``nd`` significant digits, no ``-0`` (JSON keeps full precision)."""
    s = f"{float(x):.{nd}g}"
    return "0" if s in ("-0", "-0.0") else s


def _fmt(v, nd=6):
    return "[" + ", ".join(_num(x, nd) for x in np.atleast_1d(v)) + "]"


def _invalid_detail(arm, p, e, base, elbow, q1_hint, units):
    """An invalid branch's :func:`redkin.kinematics.shortfall`, JSON-ready in the output units.

    ``raw_q`` (the angles before the limits; None out of reach), ``out_of_limits``
    ({joint: excess} of the joints outside their limits) and ``reach_excess``.
    """
    s = inverse.shortfall(arm, p, e, base, elbow, q1_hint)
    return {"raw_q": None if s.q is None else units.ang_out(s.q).tolist(),
            "out_of_limits": {f"q{j + 1}": float(units.ang_out(d)) for j, d in enumerate(s.limit_excess) if d > 0},
            "reach_excess": None if s.reach_excess is None else float(units.len_out(s.reach_excess))}


@click.group(cls=_Group, context_settings=_CTX, invoke_without_command=True)
@click.version_option(package_name="redkin")
@click.pass_context
def main(ctx):
    """redkin: closed-form kinematics and redundant-space analysis of the 4-DOF PowerCube arm."""
    if ctx.invoked_subcommand is None:
        click.echo(ctx.get_help())


def _hint(value, units, name="--q1"):
    """An optional angle option (None if not given), converted to rad."""
    return None if value is None else float(units.ang_in(_floats([value], [name])[0]))


@main.command(context_settings=_CTX)
@click.argument("q", nargs=4)
@common_options
def fk(q, units, arm, as_json):
    """Forward kinematics of joint angles Q1 Q2 Q3 Q4 (eqs. 11-12)."""
    q = units.ang_in(_floats(q, ("Q1", "Q2", "Q3", "Q4")))
    T = forward.fk(arm, q)
    pts = forward.joint_positions(arm, q)
    if not (np.all(np.isfinite(T)) and np.all(np.isfinite(pts)) and np.isfinite(q[1:].sum())):
        raise click.UsageError("Q1..Q4 are too large: the forward kinematics is not finite (the angle sums "
                               "overflow); give angles of a meaningful size")
    obj = {
        "q": units.ang_out(q).tolist(),
        "position": units.len_out(T[:3, 3]).tolist(),
        "rotation": T[:3, :3].tolist(),
        "eps": float(units.ang_out(inverse.wrap(q[1:].sum()))),
        "joint_positions": {k: units.len_out(p).tolist() for k, p in zip("OABCD", pts)},
        "manipulability": float(forward.manipulability(arm, q)) / units.length ** 3,
        "units": units.as_dict(),
    }
    text = "\n".join([f"position D = {_fmt(obj['position'])} {units.unit}",
                      f"eps = q2+q3+q4 = {_num(obj['eps'])} {units.as_dict()['angle']}",
                      "points: " + ", ".join(f"{k}={_fmt(v, 4)}" for k, v in obj["joint_positions"].items()),
                      f"manipulability (eq. 45) = {_num(obj['manipulability'])} {units.unit}^3",
                      "rotation =\n" + np.array2string(T[:3, :3], precision=6, suppress_small=True)])
    _emit(obj, as_json, text)


@main.command(context_settings=_CTX)
@click.argument("xyz", nargs=3)
@click.option("--eps", "eps", required=True, help="Redundant angle eps = q2+q3+q4.")
@click.option("--q1", "q1_hint", default=None, help="q1 to use if the target is on the base axis.")
@common_options
def ik(xyz, eps, q1_hint, units, arm, as_json):
    """Inverse kinematics of a target X Y Z at --eps: every branch, with validity and reason."""
    p = units.len_in(_floats(xyz, ("X", "Y", "Z")))
    (e,) = _floats([eps], ["--eps"])
    e = float(units.ang_in(e))
    hint = _hint(q1_hint, units)
    sols = inverse.ik_all(arm, p, e, q1_hint=hint)
    ang, ln = units.as_dict()["angle"], units.unit
    branches = []
    for k, (b, el) in enumerate(sols.branches):
        ok = bool(sols.ok[k])
        br = {"base": b, "elbow": el, "ok": ok, "status": int(sols.status[k]),
              "reason": inverse.describe(sols.status[k]),
              "q": units.ang_out(sols.q[k]).tolist() if ok else None}
        br.update(_invalid_detail(arm, p, e, b, el, hint, units) if not ok else
                  {"raw_q": None, "out_of_limits": {}, "reach_excess": None})
        branches.append(br)
    obj = {"target": units.len_out(p).tolist(), "eps": float(units.ang_out(e)), "branches": branches,
           "units": units.as_dict()}
    lines = [f"target {_fmt(obj['target'])} {ln}, eps = {_num(obj['eps'])} {ang}"]
    lim = units.ang_out(arm.limits)
    for br in branches:
        head = f"  ({br['base']:+d}, {br['elbow']:+d}): "
        if br["ok"]:
            lines.append(head + f"valid   q = {_fmt(br['q'])} {ang}  ({br['reason']})")
        elif br["raw_q"] is None:
            by = "" if br["reach_excess"] is None else f" by {_num(br['reach_excess'], 4)} {ln}"
            lines.append(head + f"invalid q = -  ({br['reason']}{by})")
        else:
            why = []
            for name, d in br["out_of_limits"].items():
                j = int(name[1]) - 1
                v = br["raw_q"][j]
                side = "below" if abs(v - lim[j, 0]) <= abs(v - lim[j, 1]) else "above"
                edge = lim[j, 0] if side == "below" else lim[j, 1]
                why.append(f"{name} = {_num(v)} is {_num(d, 4)} {ang} {side} its limit {_num(edge)}")
            lines.append(head + f"invalid q = {_fmt(br['raw_q'])} {ang} before the limits: " + "; ".join(why))
    _emit(obj, as_json, "\n".join(lines))


@main.command("range", context_settings=_CTX)
@click.argument("xyz", nargs=3)
@click.option("--q1", "q1_hint", default=None, help="q1 to use if the target is on the base axis.")
@click.option("--plot", "plot_file", default=None, metavar="FILE.png", help="Also draw the sets into FILE.png.")
@common_options
def range_(xyz, q1_hint, plot_file, units, arm, as_json):
    """Exact feasible set of eps for a target X Y Z, per IK branch, and its measure (paper §3).

    Intervals are closed, [lo, hi] with lo in (-180, 180] deg (-pi, pi] rad and
    hi <= lo + 360 deg; one through +-180 deg has hi > 180; the full circle is
    [180, 540] deg. An unreachable target gives empty sets (exit status 0).
    """
    p = units.len_in(_floats(xyz, ("X", "Y", "Z")))
    if plot_file is not None and Path(plot_file).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise click.UsageError(f"--plot must name a .png, .pdf or .svg file, got {plot_file!r}")
    rr = redundancy.redundant_range(arm, p, q1_hint=_hint(q1_hint, units))
    ang = units.as_dict()["angle"]
    branches = [{"base": b, "elbow": e, "intervals": [units.ang_out(iv).tolist() for iv in rr.intervals(k)],
                 "measure": float(units.ang_out(mu)), "full": rr.intervals(k) == [redundancy.FULL_CIRCLE]}
                for k, ((b, e), mu) in enumerate(zip(rr.branches, rr.measure()))]
    obj = {"target": units.len_out(p).tolist(), "arm": arm.name, "branches": branches, "empty": rr.empty,
           "units": units.as_dict()}
    if plot_file is not None:
        from .viz.arm import save_figure
        from .viz.redundancy import range_plot
        fig = range_plot(arm, p)
        _checkpoint()
        save_figure(fig, plot_file)
        obj["plot"] = plot_file
    lines = [f"target {_fmt(obj['target'])} {units.unit}, {arm.name}: feasible eps per branch ({ang})"]
    for br in branches:
        ivs = ("all (full circle)" if br["full"] else
               ", ".join(f"[{_num(lo)}, {_num(hi)}]" for lo, hi in br["intervals"]) or "none")
        lines.append(f"  ({br['base']:+d}, {br['elbow']:+d}): {ivs}  measure {_num(br['measure'])} {ang}")
    if p[0] == 0 and p[1] == 0:
        lines.append("note: target on the base axis: q1 is free, taken from --q1 (default 0); base -1 uses q1 + pi")
    if plot_file:
        lines.append(f"plot: {plot_file}")
    _emit(obj, as_json, "\n".join(lines))


@main.command(context_settings=_CTX)
@click.option("--out", "out", default="out", show_default=True, help="Output folder.")
@click.option("--limits", "limits", type=click.Choice(list(PRESET_LIMITS)), default="paper", show_default=True)
@click.option("--quiet", is_flag=True, help="No progress bar.")
def report(out, limits, quiet):
    """Write the full analysis report, OUT/report.html, for the PowerCube arm."""
    from .report.build import build_report
    with _output_dir(out) as stage:                   # the whole report appears at once, or nothing changes
        build_report(powercube(limits), stage, quiet=True if quiet else None)   # None: a bar on terminals only
        _checkpoint()
    click.echo(str(Path(out) / "report.html"))


@main.command("track", context_settings=_CTX)
@click.argument("path")
@click.option("--policy", type=click.Choice(list(POLICIES)),
              default="manipulability", show_default=True, help="How eps is chosen (docs/trajectory.md).")
@click.option("--branch", default="%+d,%+d" % inverse.DEFAULT_BRANCH, show_default=True,
              help="IK branch BASE,ELBOW, each +1 or -1.")
@click.option("--dt", default="0.01", show_default=True, help="Sample step (s).")
@click.option("--eps", "eps", default=None,
              help="constant: the eps (else one seeded random draw); mid-range: the start value.")
@click.option("--seed", type=click.IntRange(min=0), default=None,
              help="Seed of the random draws (constant, random-per-sample), >= 0.")
@click.option("--eps-rate", "eps_rate", default=None,
              help="Bound on |d eps/dt| (rad/s, deg/s with --deg) of mid-range, manipulability and limits "
                   "[default: 1.0]; inf: the per-sample optimum of manipulability and limits.")
@click.option("--out", "out", default=None, help="Folder for q.csv, the figures and the animation.")
@click.option("--no-animation", "no_anim", is_flag=True, help="Do not write the GIF.")
@common_options
def track_cmd(path, policy, branch, dt, eps, seed, eps_rate, out, no_anim, units, arm, as_json):
    """Track PATH (eq43, eq44 or a CSV file t,x,y,z) with a chosen eps (paper §4, eqs. 43-47).

    --unit is the length unit of a CSV file, --deg the unit of --eps and --eps-rate;
    q.csv and the printed report are always SI (s, m, rad, rad/s).
    """
    if path in ("eq43", "eq44"):
        pth = getattr(P, path)()
    else:
        if os.path.isdir(path):
            raise click.UsageError(f"PATH must be eq43, eq44 or a CSV file t,x,y,z; {path!r} is a folder")
        if not os.path.isfile(path):
            raise click.UsageError(f"PATH must be eq43, eq44 or a CSV file t,x,y,z; no file {path!r}")
        pth = P.from_csv(path, scale=units.length)
    parts = branch.replace(" ", "").split(",")
    try:
        br = inverse.parse_branch(tuple(int(v) for v in parts))
    except ValueError:
        raise click.UsageError(f"--branch must be BASE,ELBOW with each +1 or -1, got {branch!r}") from None
    (dt_v,) = _floats([dt], ["--dt"])
    # each option given goes to the policy's parameter of that meaning; --eps is mid-range's start
    given = {}
    if eps is not None:
        given["--eps"] = ("start" if policy == "mid-range" else "eps",
                          float(units.ang_in(_floats([eps], ["--eps"])[0])))
    if seed is not None:
        given["--seed"] = ("seed", seed)
    takes = POLICIES[policy].options()
    if eps_rate is not None or "eps_rate" in takes:
        rate = "1.0" if eps_rate is None else eps_rate          # the default is 1.0 in the angle unit
        given["--eps-rate"] = ("eps_rate", math.inf if rate.strip().lower() == "inf"
                               else float(units.ang_in(_floats([rate], ["--eps-rate"])[0])))
    for opt, (name, _) in given.items():
        if name not in takes:
            raise click.UsageError(f"{opt} does not apply to --policy {policy}")
    pol = policy_from(policy, **dict(given.values()))
    files = []
    with contextlib.ExitStack() as stack:
        d = stack.enter_context(_output_dir(out)) if out is not None else None   # all files at once, or none
        bar, progress = _progress("track")
        stack.enter_context(bar)
        tr = T.track(arm, pth, dt_v, pol, br, progress=progress)
        progress("report")
        rep = tr.report()
        if d is not None:
            from .viz import trajectory as PT
            from .viz.arm import save_figure
            progress("writing files")
            tr.to_csv(d / "q.csv")
            save_figure(PT.plot_path_3d(tr), d / "path_3d.png")
            save_figure(PT.plot_joints(tr), d / "joints.png")
            names = ["q.csv", "path_3d.png", "joints.png"]
            if not no_anim:
                progress("animation")
                PT.animate(tr, d / "animation.gif", frames=40)
                names.append("animation.gif")
            files = [str(Path(out) / name) for name in names]
        _checkpoint()
    rep["files"] = files
    rep["units"] = {"length": "m", "angle": "rad"}
    _emit(rep, as_json, tr.summary() + "".join(f"\nwrote {f}" for f in files))


def _one_line(msg) -> str:
    """``msg`` as one printable line: line breaks escaped, unencodable characters backslash-escaped."""
    msg = str(msg)
    for ch in ("\r\n", "\n", "\r", "\v", "\f", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"):
        msg = msg.replace(ch, repr(ch)[1:-1])
    return msg.encode("utf-8", "backslashreplace").decode("utf-8")


def _error(msg):
    click.echo(f"redkin: error: {_one_line(msg)}", err=True)
    return 2


def run(argv=None):
    """Run the CLI; returns the exit status (see the module docstring).

    Bad input exits 2 with one line ``redkin: error: ...`` on stderr; Ctrl-C exits 130
    with ``redkin: interrupted``; any other exception is a bug: one line
    ``redkin: internal error: ...`` and status 1 (``REDKIN_DEBUG=1``: the traceback).
    """
    args = sys.argv[1:] if argv is None else list(argv)
    with warnings.catch_warnings(record=True) as caught, np.errstate(all="ignore"), _interrupts():
        warnings.simplefilter("always")
        warnings.simplefilter("ignore", RuntimeWarning)          # numerical noise: results are checked instead
        try:
            rv = main.main(args=args, prog_name="redkin", standalone_mode=False, obj={"argv": args})
            _checkpoint()
        except click.exceptions.Exit as e:
            return e.exit_code
        except (Interrupted, KeyboardInterrupt):
            click.echo("redkin: interrupted", err=True)
            return 130
        except click.Abort as e:
            if isinstance(e.__context__, KeyboardInterrupt):
                click.echo("redkin: interrupted", err=True)
                return 130
            click.echo("redkin: aborted", err=True)
            return 1
        except click.ClickException as e:
            return _error(e.format_message())
        except ValueError as e:
            return _error(e)
        except OSError as e:
            where = f": {e.filename}" if e.filename else ""
            return _error(f"{e.strerror or e}{where}")
        except MemoryError:
            return _error("out of memory: choose a larger --dt or a shorter path")
        except Exception as e:                                   # a bug: visible, distinct status, one line
            if os.environ.get("REDKIN_DEBUG"):
                raise
            click.echo(f"redkin: internal error: {type(e).__name__}: {_one_line(e)} (a bug in redkin; "
                       f"REDKIN_DEBUG=1 shows the traceback)", err=True)
            return 1
    seen = set()
    for w in caught:
        text = _one_line(w.message)
        if issubclass(w.category, UserWarning) and text not in seen:
            seen.add(text)
            click.echo(f"redkin: warning: {text}", err=True)
    return rv if isinstance(rv, int) else 0


def entry():
    """Console-script entry point."""
    code = run()
    if code == 130:
        # A KeyboardInterrupt that once left an exec() of a string (some libraries run code that way)
        # makes CPython kill itself with SIGINT at exit even though it was handled; exit 130 as stated.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    sys.exit(code)

"""The ``redkin`` command line (also ``python -m redkin``).

Conventions shared by every command:

* ``--unit cm|mm|m`` sets the length unit of inputs *and* outputs (default m);
  ``--deg`` makes angles degrees in and out (default rad).
* ``--limits paper|lwa`` picks the PowerCube preset (see :func:`redkin.powercube`).
* ``--json`` prints one JSON object with stable keys; its ``units`` key says
  which units the numbers are in.
* Bad input exits with status 2 and one line on stderr, ``redkin: error: ...``.

Numbers may be negative (``redkin fk 0 -1.2 0.5 0``).
"""
from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path

import click
import numpy as np

from . import redundancy
from .arm import powercube
from .kinematics import forward, inverse
from .models import PRESET_LIMITS
from .planning import paths as P
from .planning import tracking as T
from .planning.policies import POLICIES, policy_from

_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
_CTX = dict(ignore_unknown_options=True, help_option_names=["-h", "--help"])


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


def _emit(obj, as_json, text):
    if as_json:
        click.echo(json.dumps(obj, indent=2, sort_keys=False))
    else:
        click.echo(text)


def _num(x, nd=6) -> str:
    """A number for the text output: ``nd`` significant digits, no ``-0`` (JSON keeps full precision)."""
    s = f"{float(x):.{nd}g}"
    return "0" if s in ("-0", "-0.0") else s


def _fmt(v, nd=6):
    return "[" + ", ".join(_num(x, nd) for x in np.atleast_1d(v)) + "]"


def _invalid_detail(arm, p, e, base, elbow, status, q1_hint, units):
    """What an invalid branch would need: its raw angles and how far each failing joint is out of its limits.

    Returns a JSON-ready dict (output units, full precision): ``raw_q`` (the angles wrapped to
    (-pi, pi], before the limits; None out of reach), ``out_of_limits`` ({joint: excess}) and
    ``reach_excess`` (how far the wrist is out of reach, length unit; None if reachable).
    """
    l2, l3, _ = arm.links
    st = int(status)
    out = {"raw_q": None, "out_of_limits": {}, "reach_excess": None}
    if st & int(inverse.Status.TOO_FAR | inverse.Status.TOO_NEAR):
        m = base * math.hypot(p[0], p[1])
        n = p[2] - arm.base_height
        S = math.hypot(m - arm.links[2] * math.cos(e), n - arm.links[2] * math.sin(e))
        excess = S - (l2 + l3) if st & int(inverse.Status.TOO_FAR) else abs(l2 - l3) - S
        out["reach_excess"] = float(units.len_out(excess))
        return out
    q234 = inverse.planar_ik(arm, p, e, base=base, elbow=elbow)
    if p[0] == 0 and p[1] == 0:
        q1 = arm.default_hints[0] if q1_hint is None else q1_hint
    else:
        q1 = math.atan2(p[1], p[0])
    q1 += 0.0 if base > 0 else math.pi
    q = inverse.wrap(np.concatenate([[q1], q234]))
    out["raw_q"] = units.ang_out(q).tolist()
    for j, bit in enumerate((inverse.Status.Q1_LIMIT, inverse.Status.Q2_LIMIT, inverse.Status.Q3_LIMIT,
                             inverse.Status.Q4_LIMIT)):
        if st & int(bit):
            lo, hi = arm.limits[j]
            cands = q[j] + 2 * math.pi * np.arange(-2, 3)
            d = np.maximum(0.0, np.maximum(lo - cands, cands - hi))
            out["out_of_limits"][f"q{j + 1}"] = float(units.ang_out(d.min()))
    return out


@click.group(context_settings=_CTX, invoke_without_command=True)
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
        br.update(_invalid_detail(arm, p, e, b, el, sols.status[k], hint, units) if not ok else
                  {"raw_q": None, "out_of_limits": {}, "reach_excess": None})
        branches.append(br)
    obj = {"target": units.len_out(p).tolist(), "eps": float(units.ang_out(e)), "branches": branches,
           "units": units.as_dict()}
    lines = [f"target {_fmt(obj['target'])} {ln}, eps = {_num(obj['eps'])} {ang}"]
    lim = units.ang_out(arm.limits)
    for br in branches:
        head = f"  base {br['base']:+d} elbow {br['elbow']:+d}: "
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
    if plot_file and Path(plot_file).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise click.UsageError(f"--plot must name a .png, .pdf or .svg file, got {plot_file!r}")
    rr = redundancy.redundant_range(arm, p, q1_hint=_hint(q1_hint, units))
    ang = units.as_dict()["angle"]
    branches = [{"base": b, "elbow": e, "intervals": [units.ang_out(iv).tolist() for iv in rr.intervals(k)],
                 "measure": float(units.ang_out(mu)), "full": rr.intervals(k) == [redundancy.FULL_CIRCLE]}
                for k, ((b, e), mu) in enumerate(zip(rr.branches, rr.measure()))]
    obj = {"target": units.len_out(p).tolist(), "arm": arm.name, "branches": branches, "empty": rr.empty,
           "units": units.as_dict()}
    if plot_file:
        from .viz.arm import save_figure
        from .viz.redundancy import range_plot
        save_figure(range_plot(arm, p), plot_file)
        obj["plot"] = plot_file
    lines = [f"target {_fmt(obj['target'])} {units.unit}, {arm.name}: feasible eps per branch ({ang})"]
    for br in branches:
        ivs = ("all (full circle)" if br["full"] else
               ", ".join(f"[{_num(lo)}, {_num(hi)}]" for lo, hi in br["intervals"]) or "none")
        lines.append(f"  base {br['base']:+d} elbow {br['elbow']:+d}: {ivs}  measure {_num(br['measure'])} {ang}")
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
    path = build_report(powercube(limits), out, quiet=quiet)
    click.echo(str(path))


@main.command("track", context_settings=_CTX)
@click.argument("path")
@click.option("--policy", type=click.Choice(list(POLICIES)),
              default="manipulability", show_default=True, help="How eps is chosen (docs/trajectory.md).")
@click.option("--branch", default="%+d,%+d" % inverse.DEFAULT_BRANCH, show_default=True,
              help="IK branch BASE,ELBOW, each +1 or -1.")
@click.option("--dt", default="0.01", show_default=True, help="Sample step (s).")
@click.option("--eps", "eps", default=None,
              help="constant: the eps (else one seeded random draw); mid-range: the start value.")
@click.option("--seed", type=int, default=None, help="Seed of the random draws (constant, random-per-sample).")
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
        import os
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
    tr = T.track(arm, pth, dt_v, policy_from(policy, **dict(given.values())), br)
    files = []
    if out is not None:
        from pathlib import Path as _P
        from .viz import trajectory as PT
        from .viz.arm import save_figure
        d = _P(out)
        d.mkdir(parents=True, exist_ok=True)
        tr.to_csv(d / "q.csv")
        files = [str(d / "q.csv"), str(save_figure(PT.plot_path_3d(tr), d / "path_3d.png")),
                 str(save_figure(PT.plot_joints(tr), d / "joints.png"))]
        if not no_anim:
            files.append(PT.animate(tr, d / "animation.gif", frames=40))
    rep = tr.report()
    rep["files"] = files
    rep["units"] = {"length": "m", "angle": "rad"}
    _emit(rep, as_json, tr.summary() + "".join(f"\nwrote {f}" for f in files))


def run(argv=None):
    """Run the CLI; bad input exits 2 with one line ``redkin: error: ...`` on stderr."""
    try:
        rv = main.main(args=argv, prog_name="redkin", standalone_mode=False)
    except click.exceptions.Exit as e:
        return e.exit_code
    except click.Abort:
        click.echo("redkin: aborted", err=True)
        return 1
    except click.ClickException as e:
        click.echo(f"redkin: error: {e.format_message()}", err=True)
        return 2
    except ValueError as e:
        click.echo(f"redkin: error: {e}", err=True)
        return 2
    except OSError as e:
        where = f": {e.filename}" if e.filename else ""
        click.echo(f"redkin: error: {e.strerror or e}{where}", err=True)
        return 2
    return rv if isinstance(rv, int) else 0


def entry():
    """Console-script entry point."""
    sys.exit(run())

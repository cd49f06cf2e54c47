"""What every ``redkin`` command shares: the command group, units, number parsing and printing,
output folders, progress bars and Ctrl-C handling (the conventions are in :mod:`redkin.cli`)."""
from __future__ import annotations

import contextlib
import functools
import json
import math
import shlex
import sys

import click
import numpy as np

from .._io import OutputDir, package_version
from ..arm import powercube
from ..models import PRESET_LIMITS

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
CTX = dict(ignore_unknown_options=True, help_option_names=["-h", "--help"])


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


def checkpoint():
    """Stop here if Ctrl-C was pressed and swallowed (raised inside a finalizer or a library's handler).

    Called by the progress callbacks and before an output folder is swapped in.
    """
    if _INTERRUPTED[0]:
        raise Interrupted()


@contextlib.contextmanager
def interrupts():
    """Ctrl-C is remembered as well as raised, so that it stops the run even where Python swallows it.

    A KeyboardInterrupt raised while Python runs a finalizer or a weakref callback is only
    printed ("Exception ignored in ...") and the program goes on. The SIGINT handler
    here also sets a flag that :func:`checkpoint` acts on, and such swallowed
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
        self.length = UNITS[unit]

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
    @click.option("--unit", type=click.Choice(sorted(UNITS)), default="m", show_default=True,
                  help="Length unit of inputs and outputs.")
    @click.option("--deg", is_flag=True, help="Angles in degrees (inputs and outputs).")
    @click.option("--limits", "limits", type=click.Choice(list(PRESET_LIMITS)), default="paper", show_default=True,
                  help="Joint-limit preset of the PowerCube arm.")
    @click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
    @functools.wraps(f)
    def wrapper(unit, deg, limits, as_json, **kw):
        return f(units=Units(unit, deg), arm=powercube(limits), as_json=as_json, **kw)
    return wrapper


def parse_floats(values, names):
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


def parse_locks(values):
    """``NAME=VALUE`` pairs (rad) of ``--lock`` as a dict; a usage error otherwise."""
    out = {}
    for v in values:
        name, eq, val = v.partition("=")
        if not eq or not name:
            raise click.UsageError(f"--lock must be NAME=VALUE (rad), got {v!r}")
        out[name] = parse_floats([val], [f"--lock {name}"])[0]
    return out


def parse_tol(value, option="--tol"):
    """``--tol`` (rad and m) as a float, or None when not given; a usage error otherwise."""
    if value is None:
        return None
    (t,) = parse_floats([value], [option])
    if not 0 <= t < 1:
        raise click.UsageError(f"{option} must be in [0, 1) (rad and m), got {value}")
    return t


def load_urdf_arm(urdf_file, base, tip, lock, tol, option="--urdf"):
    """The arm of ``--urdf`` (redkin.from_urdf) for report and view: every refusal one usage line (exit 2).

    The reader is redkin's own (strict, silent): nothing but this line reaches stderr.
    """
    import os
    import warnings

    from ..arm import from_urdf
    if os.path.isdir(urdf_file) or not os.path.isfile(urdf_file):
        raise click.UsageError(f"{option}: no URDF file {urdf_file!r}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            arm = from_urdf(urdf_file, base=base, tip=tip, lock=parse_locks(lock), tol=parse_tol(tol))
        except ValueError as e:                    # URDFStructureError: the structure, the file, the XML
            raise click.UsageError(f"{option}: {e}") from None
    for w in caught:                               # the placeholder-inertia warning: one line, not a traceback
        click.echo(f"redkin: warning: {w.message}", err=True)
    return arm


def describe_loaded(arm, path):
    """One line on a loaded arm: links, the offsets, the model error (printed by report --urdf and view --urdf)."""
    parts = [f"{path}: {arm.name}, {arm.n_links} planar links ({', '.join(f'{v:.6g}' for v in arm.links)} m), "
             f"l1 = {arm.base_height:.6g} m"]
    if arm.radial_offset != 0.0:
        parts.append(f"radial offset a = {arm.radial_offset:.6g} m (the shoulder in front of the yaw axis)")
    parts.append(f"lateral offset d = {arm.lateral_offset:.6g} m")
    T = arm.base_transform
    if T is None:
        parts.append("no base transform")
    else:
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, float(T[2, 2])))))
        parts.append(f"base transform: the yaw axis at ({T[0, 3]:.6g}, {T[1, 3]:.6g}, {T[2, 3]:.6g}) m, "
                     f"tilted {tilt:.6g} deg")
    parts.append(f"model error {arm.model_error:.3g} m" + (" (exact)" if arm.model_error == 0 else " (within tol)"))
    return "; ".join(parts)


def convention_option(default):
    """``--convention model|robot``: the joint convention of a joint file written or read."""
    return click.option("--convention", "convention", type=click.Choice(["model", "robot"]), default=default,
                        show_default=default is not None,
                        help="Joint convention of the q file: model (q1.., redkin's zeros and signs) or robot (the "
                             "URDF's joint names, signs and zeros; the PowerCube's modules use the model's)"
                             + ("" if default else "; default: the file's header"))


def json_ready(obj):
    """``obj`` with every non-finite float replaced by None (JSON has no NaN or infinity)."""
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    return obj


def emit(obj, as_json, text):
    if as_json:
        click.echo(json.dumps(json_ready(obj), indent=2, sort_keys=False, allow_nan=False))
    else:
        click.echo(text)



def command_line():
    """The command line of this run, for the manifest of an output folder."""
    ctx = click.get_current_context(silent=True)
    argv = (ctx.obj or {}).get("argv") if ctx is not None and isinstance(ctx.obj, dict) else None
    return shlex.join(["redkin", *(sys.argv[1:] if argv is None else argv)])


def output_dir(out):
    """The whole-run output folder ``out`` (refused here, before any work, if it cannot be used)."""
    return OutputDir(out, command_line(), package_version())


def progress_bar(desc):
    """A tqdm bar on stderr (terminals only, after 1 s) and the ``progress(text)`` callback that advances it."""
    from tqdm import tqdm
    bar = tqdm(desc=desc, unit="step", disable=None, delay=1.0, file=sys.stderr, leave=False,
               bar_format="{desc} [{elapsed}]{postfix}")

    def progress(text):
        checkpoint()
        bar.set_postfix_str(text, refresh=False)
        bar.update(1)
    return bar, progress
def fmt_num(x, nd=6) -> str:
    """A number for the text output: ``nd`` significant digits, no ``-0`` (JSON keeps full precision)."""
    s = f"{float(x):.{nd}g}"
    return "0" if s in ("-0", "-0.0") else s


def fmt_vec(v, nd=6):
    return "[" + ", ".join(fmt_num(x, nd) for x in np.atleast_1d(v)) + "]"


@click.group(cls=_Group, context_settings=CTX, invoke_without_command=True)
@click.version_option(package_name="redkin")
@click.pass_context
def main(ctx):
    """redkin: closed-form kinematics and redundant-space analysis of the 4-DOF PowerCube arm."""
    if ctx.invoked_subcommand is None:
        click.echo(ctx.get_help())


def angle_option(value, units, name="--q1"):
    """An optional angle option (None if not given), converted to rad."""
    return None if value is None else float(units.ang_in(parse_floats([value], [name])[0]))



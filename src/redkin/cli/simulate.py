"""``redkin simulate``: run a trajectory in MuJoCo under PD or computed-torque control.

The trajectory is eq. (43) or (44) tracked here, or a file ``redkin track`` wrote (q.csv, or a
:meth:`Trajectory.to_json` file), refused where any ``ok``/``ok_*`` flag is 0 as ``redkin play`` refuses it.
"""
from __future__ import annotations

import contextlib
import os
from pathlib import Path

import click
import numpy as np

from ..planning import paths as P
from .. import planning as T
from ..sim import CONTROLLERS, DEFAULT_KD, DEFAULT_KP, simulate
from ..sim.simulate import MAX_FRAMES, check_work
from .common import (CTX, checkpoint, common_options, convention_option, emit, main, output_dir, parse_floats,
                     progress_bar)


#: The paths ``redkin simulate`` tracks itself; any other PATH is a trajectory file.
PATHS = ("eq43", "eq44")


def trajectory_file(file, arm, convention=None):
    """The :class:`Trajectory` in ``file`` (q.csv of ``arm``, or .json with its own arm), refused (one line)
    where any ``ok``/``ok_*`` flag is 0: :func:`redkin.hardware.safety.check_flags` on the flags
    :func:`redkin.cli.play.read_q_csv` reads, as ``redkin play`` does. ``convention`` ("model", "robot" or
    None: the header's) is the q.csv's joint convention, as ``redkin play --convention`` takes it
    (:meth:`Trajectory.from_csv` converts the robot's signs and zeros to the model's)."""
    from ..hardware import safety
    from ..planning import Trajectory
    from .play import read_q_csv
    if os.path.isdir(file):
        raise click.UsageError(f"FILE must be a trajectory file (q.csv or .json); {file!r} is a folder")
    if not os.path.isfile(file):
        raise click.UsageError(f"PATH must be {' or '.join(PATHS)} or a trajectory file (q.csv or .json); no file "
                               f"{file!r}")
    if file.lower().endswith(".json"):
        if convention is not None:
            raise click.UsageError("--convention is the joint convention of a q.csv; a .json trajectory holds the "
                                   "model's joint angles")
        try:
            tr = Trajectory.from_json(file)
        except (ValueError, KeyError, TypeError) as e:                   # JSON syntax, or not a trajectory
            raise click.UsageError(f"FILE: {e}") from None
        t, flags = tr.t, {"ok": tr.ok, **{f"ok_{k}": v for k, v in tr.flags.items()}}
    else:
        try:
            t, _, flags = read_q_csv(file, "FILE")
        except ValueError as e:
            raise click.UsageError(str(e)) from None
        tr = None
    safety.check_flags(t, {k: np.asarray(v, dtype=float) for k, v in flags.items()}, "FILE")
    if tr is None:
        try:
            tr = Trajectory.from_csv(file, arm, convention=convention)
        except (ValueError, TypeError) as e:
            raise click.UsageError(str(e)) from None
    return tr


@main.command("simulate", context_settings=CTX)
@click.argument("path", metavar="PATH|FILE")
@click.option("--controller", type=click.Choice(list(CONTROLLERS)), default="computed-torque", show_default=True)
@click.option("--kp", default=str(DEFAULT_KP), show_default=True, help="Position gain (1/s^2; PD: N m/rad), >= 0.")
@click.option("--kd", default=str(DEFAULT_KD), show_default=True, help="Velocity gain (1/s; PD: N m s/rad), >= 0.")
@click.option("--rate", default="1000", show_default=True, help="Controller rate (Hz).")
@click.option("--dt", default="0.001", show_default=True, help="Simulation timestep (s), at most 1/rate.")
@click.option("--payload", default="0", show_default=True, help="Payload (kg) the controller does not know.")
@click.option("--gravity-comp", "gravity_comp", is_flag=True, help="PD: add gravity compensation.")
@click.option("--duration", default=None, help="Simulated time (s); default the path's.")
@click.option("--torque-limits", "torque_limits", is_flag=True, help="Choose eps within the torque limits (eq. 47).")
@click.option("--frames", type=click.IntRange(1, MAX_FRAMES), default=20, show_default=True, help="Frames of sim.gif.")
@click.option("--out", "out", default=None, help="Folder for sim.csv, the MJCF, the figures and the GIF.")
@convention_option(None)
@common_options
def simulate_cmd(path, controller, kp, kd, rate, dt, payload, gravity_comp, duration, torque_limits, frames, out,
                 convention, units, arm, as_json):
    """Run PATH (eq43 or eq44, tracked here with the manipulability policy) or FILE in MuJoCo (SI units in
    every output).

    FILE is a trajectory ``redkin track --out`` wrote (q.csv: joint angles of the --limits preset arm, as
    ``redkin track`` and ``redkin play`` take it; give the one it was tracked with) or a ``Trajectory.to_json``
    file (.json: the arm it holds); ``--convention robot``: the q.csv's joints in the robot's signs and zeros, as
    ``redkin play --convention robot`` reads them. A file with any ok / ok_*
    flag 0 is refused as ``redkin play`` refuses it (exit 2, one line). The outputs (--out) appear together
    or not at all.
    """
    kp_v, kd_v, rate_v, dt_v, pl_v = parse_floats([kp, kd, rate, dt, payload],
                                                  ["--kp", "--kd", "--rate", "--dt", "--payload"])
    dur = None if duration is None else parse_floats([duration], ["--duration"])[0]
    if path in PATHS:
        if convention is not None:
            raise click.UsageError(f"--convention is the joint convention of a q.csv FILE; {path} is tracked here")
        pth, tr, name = getattr(P, path)(), None, path
        length = pth.duration
    else:
        if torque_limits:
            raise click.UsageError(f"--torque-limits chooses eps while tracking {' or '.join(PATHS)}; a FILE is "
                                   f"tracked already")
        tr = trajectory_file(path, arm, convention)
        arm, name, length = tr.arm, os.path.basename(path), float(tr.t[-1] - tr.t[0])
    if dt_v > 0 and (dur is None or dur > 0):              # the work bound, before any work (simulate checks the rest)
        try:
            check_work(length if dur is None else dur, dt_v, len(arm.links) + 1, frames if out else 0)
        except ValueError as e:
            raise click.UsageError(str(e).replace(" dt ", " --dt ").replace("a shorter duration",
                                                                            "a shorter --duration")) from None
    files = []
    with contextlib.ExitStack() as stack:
        d = stack.enter_context(output_dir(out)) if out is not None else None
        bar, progress = progress_bar("simulate")
        stack.enter_context(bar)
        if tr is None:
            progress("track")
            tr = T.track(arm, pth, 0.01, "manipulability", torque_limits=torque_limits)
        progress("simulate")
        try:
            r = simulate(tr, controller, kp_v, kd_v, rate=rate_v, dt=dt_v, payload=pl_v, gravity_comp=gravity_comp,
                         duration=dur)
        except (ValueError, TypeError) as e:
            raise click.UsageError(str(e)) from None
        rep = r.report()
        if d is not None:
            from ..sim.render import render_frames
            from ..viz import dynamics as VD
            from ..viz.canvas import save_figure
            progress("writing files")
            r.to_csv(d / "sim.csv")
            from .._io import atomic_file
            from ..sim.mjcf import to_mjcf
            with atomic_file(d / "arm.xml", "w") as fh:
                fh.write(to_mjcf(r.arm))
            save_figure(VD.plot_torques([tr], ["planned"], f"τ(t), {name}"), d / "tau.png")
            save_figure(VD.plot_tracking([r], [controller], f"tracking {name}"), d / "tracking.png")
            imgs = render_frames(r, frames=frames)
            rep["animation"] = "mujoco" if imgs is not None else "matplotlib (no OpenGL backend for MuJoCo)"
            VD.write_gif(imgs if imgs is not None else VD.plot_arm_frames(r, frames), d / "sim.gif")
            files = [str(Path(out) / n) for n in ("sim.csv", "arm.xml", "tau.png", "tracking.png", "sim.gif")]
        checkpoint()
    rep["files"] = files
    text = (f"{name}, {controller}: end-point error max {rep['error_max'] * 1e3:.3g} mm, after 0.1 s "
            f"{rep['error_max_after_settle'] * 1e3:.3g} mm, RMS {rep['error_rms'] * 1e3:.3g} mm; peak |tau| "
            + ", ".join(f"{v:.3g}" for v in rep["peak_torque"]) + " N m; saturated "
            + ", ".join(f"{v:.3g}" for v in rep["saturated_time"]) + " s; real-time factor "
            + f"{rep['params']['real_time_factor']:.1f}x" + "".join(f"\nwrote {f}" for f in files))
    emit(rep, as_json, text)

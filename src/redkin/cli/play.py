"""``redkin play``: send a joint trajectory (``redkin track --out`` q.csv) to PowerCube modules over CAN.

The order is the safety design (docs/hardware.md): every option and the ``--log`` path are checked,
then the whole file (its flag columns, the arm's position, speed, acceleration and torque limits,
finite values, step times, the scene with ``--obstacles``) — all before a bus is opened. With the bus
open, the modules are only read (state, FMINPOS/FMAXPOS/FMAXVEL/FMAXACC, positions) and the whole motion is
checked against those, from the posture read back (``PowerCubeChain.prepare``: the approach too); only then does
a frame go out that can move or change a module (RESET, HOME, ...).
"""
from __future__ import annotations

import contextlib
import math
import os
import re

from types import SimpleNamespace

import click
import numpy as np

from ..models import PRESET_LIMITS
from ..models import presets
from ..models.convention import from_robot
from .common import CTX, convention_option, emit, main, parse_floats

#: Exit status of a run the driver stopped (a fault during motion, a module that does not answer), or whose
#: log could not be saved after frames were sent (the report is printed, the reason on stderr).
EXIT_STOPPED = 3
#: The most memory (bytes) reading, checking and streaming a file may plan to use: 2 GiB (as ``track``).
MAX_BYTES = 2 * 1024 ** 3
#: Memory per sample (bytes) of the play path (the file's columns, the check's temporaries with the
#: inverse dynamics, the stream's arrays), rounded up from the measured 0.6-0.8 KB.
BYTES_PER_SAMPLE = 1024
#: The most samples a file may have: MAX_BYTES / BYTES_PER_SAMPLE (2,097,152: 5.8 h at 10 ms steps).
MAX_SAMPLES = MAX_BYTES // BYTES_PER_SAMPLE
#: Log suffixes python-can both writes and reads back (FrameLog.save / FrameLog.load).
LOG_SUFFIXES = (".log", ".asc", ".blf", ".csv", ".trc")

_IDS = re.compile(r"[0-9]{1,2}", re.ASCII)
_CELL = re.compile(r"^\s*([A-Za-z_][A-Za-z_0-9]*(?:\.[A-Za-z]+)?)\s*(?:\[\s*([^\]]*?)\s*\])?\s*$")


def _ids(text):
    from ..hardware import protocol
    parts = [p.strip(" ") for p in text.split(",")]
    if len(parts) != 4 or not all(_IDS.fullmatch(p) for p in parts):
        raise click.UsageError(f"--ids must be 4 module ids 1..31 in ASCII digits, separated by commas, "
                               f"got {text!r}")
    ids = tuple(int(p) for p in parts)
    for m in ids:
        if not protocol.MIN_MODULE_ID <= m <= protocol.MAX_MODULE_ID:
            raise click.UsageError(f"--ids: module id {m} is outside 1..31")
    if len(set(ids)) != 4:
        raise click.UsageError(f"--ids must be 4 distinct module ids (joints 1..4), got {text!r}")
    return ids


def _bounded(value, name, top, unit):
    if not 0 < value <= top:
        raise click.UsageError(f"{name} must be in (0, {top:g}] {unit} (a larger bound switches the runtime check "
                               f"off), got {value:g}")
    return value


def _log_path(log_file):
    """Refuse a --log that cannot be written, before anything is sent."""
    if log_file is None:
        return None
    if not log_file.strip():
        raise click.UsageError("--log needs a file name, got ''")
    if os.path.isdir(log_file):
        raise click.UsageError(f"--log {log_file!r} is a folder; give a file name such as run.log")
    suffix = os.path.splitext(log_file)[1].lower()
    if suffix not in LOG_SUFFIXES:
        raise click.UsageError(f"--log {log_file!r}: unknown log format {suffix or '(no suffix)'!r}; use one of "
                               f"{', '.join(LOG_SUFFIXES)}")
    parent = os.path.dirname(os.path.abspath(log_file))
    if not os.path.isdir(parent):
        raise click.UsageError(f"--log {log_file!r}: no folder {parent!r}")
    if not os.access(parent, os.W_OK) or (os.path.exists(log_file) and not os.access(log_file, os.W_OK)):
        raise click.UsageError(f"--log {log_file!r}: not writable")
    return log_file


def _count_rows(path):
    """Lines in the file (a bound on its rows), read in blocks: bounded memory and about 0.1 s per 100 MB."""
    n, last = 0, b"\n"
    with open(path, "rb") as fh:
        while True:
            block = fh.read(1 << 20)
            if not block:
                break
            n += block.count(b"\n")
            last = block[-1:]
    return n + (last != b"\n")


def read_q_csv(path, label="Q_CSV"):
    """t (N,) s, q (N, J) rad and the flag columns ``{name: (N,)}`` (``ok``, ``ok_*``) of a trajectory file.

    q has every joint column the file has, q1..qJ (J >= 4; an arm of more links has more: the caller refuses
    what it cannot play). Reads only those columns (the header's units: ``[s]`` for t, ``[rad]``/``[deg]`` for q), refuses a file
    with more than :data:`MAX_SAMPLES` rows before parsing it, and one whose times are not finite and
    strictly increasing.
    """
    rows = _count_rows(path)
    if rows - 1 > MAX_SAMPLES:
        raise ValueError(f"{label} has about {rows - 1:,} samples: checking and playing it would take about "
                         f"{(rows - 1) * BYTES_PER_SAMPLE / 1024 ** 3:.1f} GiB of memory; the bound is "
                         f"{MAX_BYTES / 1024 ** 3:g} GiB ({MAX_SAMPLES:,} samples): split the trajectory or "
                         f"choose a larger --dt")
    with open(path, newline="", encoding="utf-8-sig") as fh:
        header = ""
        for line in fh:
            if line.strip() and not line.lstrip().startswith("#"):
                header = line
                break
        if not header:
            raise ValueError(f"{label}: empty file; expected a header such as t [s],q1 [rad],...")
        cols, factors, names = [], [], []
        for k, cell in enumerate(header.rstrip("\r\n").split(",")):
            m = _CELL.match(cell)
            if not m:
                raise ValueError(f"{label}: header cell {cell!r} is not 'name [unit]'")
            name, unit = m.group(1), (m.group(2) or "")
            if name in names:
                raise ValueError(f"{label}: column {name!r} appears twice")
            if re.fullmatch(r"q[1-9][0-9]?", name, re.ASCII):
                if unit and not (unit.startswith("rad") or unit.startswith("deg")):
                    raise ValueError(f"{label}: column {name}: unit {unit!r} is neither rad nor deg")
                f = math.pi / 180.0 if unit.startswith("deg") else 1.0
            elif name == "t":
                if unit not in ("", "s"):
                    raise ValueError(f"{label}: column t: unit {unit!r} is not s")
                f = 1.0
            elif name == "ok" or name.startswith("ok_"):
                f = 1.0
            else:
                continue
            cols.append(k)
            factors.append(f)
            names.append(name)
        for need in ("t", "q1", "q2", "q3", "q4"):
            if need not in names:
                raise ValueError(f"{label}: the header has no column {need!r}")
        try:
            data = np.loadtxt(fh, delimiter=",", usecols=cols, ndmin=2, comments="#", dtype=float,
                              encoding=None)
        except ValueError as e:
            raise ValueError(f"{label}: {str(e).splitlines()[0]}") from None
    if data.shape[0] == 0:
        raise ValueError(f"{label}: no data rows")
    col = {n: data[:, i] * f if f != 1.0 else data[:, i] for i, (n, f) in enumerate(zip(names, factors))}
    t = col["t"]
    if not np.isfinite(t).all():
        i = int(np.argmax(~np.isfinite(t)))
        raise ValueError(f"{label}: sample {i}: the time is {float(t[i])!r}")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        i = int(np.argmax(~(np.diff(t) > 0)))
        raise ValueError(f"{label}: times must be strictly increasing (sample {i + 1}: {t[i + 1]:g} s after "
                         f"{t[i]:g} s)")
    J = 4
    while f"q{J + 1}" in col:
        J += 1
    extra = sorted(n for n in col if re.fullmatch(r"q[0-9]+", n) and int(n[1:]) > J)
    if extra:
        raise ValueError(f"{label}: a column {extra[0]!r} without q{J + 1}: the joint columns must be q1..qJ")
    q = np.stack([col[f"q{j}"] for j in range(1, J + 1)], axis=1)
    flags = {n: col[n] for n in names if n == "ok" or n.startswith("ok_")}
    return t, q, flags


def _report_dict(rep, log_file):
    d = {"ok": rep.ok, "samples": rep.samples, "steps_started": rep.steps_started,
         "max_following_error": rep.max_following_error,
         "fault": None if rep.fault is None else {"kind": rep.fault.kind, "message": rep.fault.message,
                                                  "module_id": rep.fault.module_id, "sample": rep.fault.sample},
         "halt_time": rep.halt_time, "frames": len(rep.log), "log": log_file,
         "units": {"angle": "rad", "time": "s"}}
    if rep.start_times.size > 1:
        dt = np.diff(rep.start_times)
        d["step_period"] = {"mean": float(dt.mean()), "std": float(dt.std()),
                            "max_lateness": float(rep.lateness.max()), "slip": float(rep.slip)}
    return d


def _simulated_bus(module_ids, arm):
    """The bus of ``--sim``: simulated modules, powered on not homed at 0 rad, on the real clock."""
    from ..hardware import sim as S
    return S.SimulatedBus(module_ids, arm)


def _open_bus(interface, channel, bitrate):
    """A python-can bus (the hardware)."""
    import can
    return can.Bus(interface=interface, channel=channel, bitrate=int(bitrate))


@main.command("play", context_settings=CTX)
@click.argument("csv_file", metavar="Q_CSV")
@click.option("--interface", default="socketcan", show_default=True, help="python-can interface.")
@click.option("--channel", default="can0", show_default=True, help="python-can channel.")
@click.option("--bitrate", type=click.Choice(["125000", "250000", "500000", "1000000"]), default="1000000",
              show_default=True, help="CAN bitrate (bit/s) of the modules.")
@click.option("--ids", "ids", default="3,4,5,6", show_default=True, help="CAN ids of the modules of joints 1..4.")
@click.option("--limits", "limits", type=click.Choice(list(PRESET_LIMITS)), default="lwa", show_default=True,
              help="Joint-limit preset checked before sending.")
@click.option("--home", "do_home", is_flag=True, help="HOME the modules that are not homed first (they move).")
@click.option("--approach", is_flag=True, help="Move to the first sample first (at --approach-speed).")
@click.option("--approach-speed", default="0.2", show_default=True, help="rad/s of the approach move.")
@click.option("--following-error", "following_error", default="0.05", show_default=True,
              help="Bound (rad, at most 0.5) on the following error during motion.")
@click.option("--ack-timeout", "ack_timeout", default="0.1", show_default=True,
              help="s (at most 1) to wait for each ACK.")
@click.option("--obstacles", "scene_file", default=None, metavar="SCENE.json",
              help="Refuse a trajectory whose links come within --margin of an obstacle of this scene at a "
                   "sample, or not proven clear of it between the samples and on the --approach move (the arm "
                   "itself is always checked; the scene's floor replaces z = 0).")
@click.option("--margin", "margin", default=None, help="Clearance (m) with --obstacles [default: 0.02].")
@click.option("--dry-run", "dry_run", is_flag=True, help="Check and print the frames it would send; send none.")
@click.option("--sim", is_flag=True, help="Run against simulated modules on python-can's virtual bus.")
@click.option("--log", "log_file", default=None, help="Save every frame to this file (.log, .asc, .blf, .csv, .trc).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@convention_option(None)
def play_cmd(csv_file, interface, channel, bitrate, ids, limits, do_home, approach, approach_speed, following_error,
             ack_timeout, scene_file, margin, dry_run, sim, log_file, as_json, convention):
    """Play Q_CSV (t and q1..q4 columns, as ``redkin track --out`` writes) on PowerCube modules.

    Before a bus is opened, the whole file is checked: every ok / ok_* flag column (1 = meets, 0 =
    violates), finite values, whole-ms steps, the arm's position, speed, acceleration and torque
    limits, the arm itself and the floor (always, whatever flags the file has: no link touches the
    column, another link or the floor at a sample or between the samples: a Lipschitz bound of the
    links' motion, halving the steps where it does not suffice), and with --obstacles the clearance of
    every sample (>= --margin) and of the motion between the samples to the scene. With the bus open the
    modules are only read (state, FMINPOS/FMAXPOS/FMAXVEL/FMAXACC, ACT_FPOS) and the whole motion is
    checked before the first command (RESET too: it re-enables a module's drive): the trajectory
    against the modules' limits, the posture read back (clear of the arm itself and the floor,
    --margin from the scene), and with --approach the jerk-limited move from it to the first sample,
    planned and checked whole (every limit, the arm itself, the scene); then the modules are RESET,
    HOMEd only with --home (--sim: the modules not homed; the approach from where homing leaves them
    is checked after HOME, before its first frame), moved to the first sample only with --approach,
    and the trajectory is streamed as FSTEP commands, every ACK checked; the first fault halts every
    module. --log is written whatever the outcome, once the file is read. A file of an arm of more
    joints (q5, ...) is refused.

    Exit status 0: played; 2: bad input or refused by a check (no frame that moves or changes a
    module was sent); 3: stopped by a fault or a module that does not answer, or the log could not
    be saved (report printed); 130: Ctrl-C (modules halted).
    """
    from ..hardware import chain as C
    from ..hardware import safety
    from ..hardware.log import FrameLog

    module_ids = _ids(ids)
    speed, ferr, tmo = parse_floats([approach_speed, following_error, ack_timeout],
                                    ["--approach-speed", "--following-error", "--ack-timeout"])
    _bounded(ferr, "--following-error", C.MAX_FOLLOWING_ERROR, "rad")
    _bounded(tmo, "--ack-timeout", C.MAX_ACK_TIMEOUT, "s")
    if os.path.isdir(csv_file):
        raise click.UsageError(f"Q_CSV must be a CSV file; {csv_file!r} is a folder")
    if not os.path.isfile(csv_file):
        raise click.UsageError(f"Q_CSV: no file {csv_file!r}")
    if dry_run and sim:
        raise click.UsageError("--dry-run sends nothing; --sim sends to simulated modules: give one")
    if dry_run and log_file is not None:
        raise click.UsageError("--dry-run sends nothing: there is no --log to write")
    log_file = _log_path(log_file)
    margin_v = None
    if margin is not None:
        if scene_file is None:
            raise click.UsageError("--margin goes with --obstacles")
        margin_v = parse_floats([margin], ["--margin"])[0]
        if margin_v < 0:
            raise click.UsageError(f"--margin must be >= 0 m, got {margin_v:g}")
    scene = None
    margin_c = 0.02 if margin_v is None else margin_v
    if scene_file is not None:
        from ..obstacles import Scene
        scene = Scene.from_json(scene_file)
    arm = presets.powercube(limits)
    options = dict(approach_speed=speed, following_error=ferr, ack_timeout=tmo)
    config = C.ChainConfig(module_ids, **options)
    t, q, flags = read_q_csv(csv_file)
    if convention == "robot" and q.shape[1] == 4:   # the robot's signs and zeros (the built-in PowerCube's: the model's)
        q = from_robot(arm, q)
    log = FrameLog()
    saved = [False]

    def save_log():
        if log_file is not None and not saved[0]:
            saved[0] = True
            log.save(log_file)

    # the whole check needs no bus: nothing goes out before it passes
    try:
        safety.check_flags(t, flags, "Q_CSV")
        if q.shape[1] != 4:
            raise safety.SafetyError(f"Q_CSV has {q.shape[1]} joint columns (q1..q{q.shape[1]}): a trajectory of an arm "
                                     f"of {q.shape[1] - 1} links; the PowerCube chain has 4 joints (q1..q4)")
        safety.check_trajectory(arm, t, q, scene=scene, margin=margin_c)
    except safety.SafetyError:
        save_log()                                          # the record of the session: no frame
        raise
    if dry_run:
        from ..hardware import protocol
        frames = C.stream_frames(config, t, q)
        if as_json:
            emit({"dry_run": True, "frames": [{"t": tt, "id": f.arbitration_id, "data": f.data.hex()}
                                              for tt, f in frames], "units": {"time": "s"}}, True, "")
        else:
            for tt, f in frames:
                click.echo(f"{tt:9.3f} {f.arbitration_id:03X}#{f.data.hex().upper():<16}  {protocol.describe_frame(f)}")
            click.echo(f"dry run: {len(frames)} frames for {t.size - 1} steps checked against the {limits} "
                       f"limits; nothing sent (the modules' own limits are read and checked when connected)")
        return 0
    import can

    tr = SimpleNamespace(t=t, q=q, ok=None)                # what PowerCubeChain.play reads
    rep = None
    try:
        with contextlib.ExitStack() as stack:
            try:
                bus = _simulated_bus(module_ids, arm) if sim else _open_bus(interface, channel, bitrate)
            except (can.CanError, OSError, ImportError) as e:
                raise ValueError(f"cannot open the CAN bus {interface}:{channel}: {e}") from None
            stack.enter_context(bus)
            try:
                chain = C.PowerCubeChain(bus, module_ids, arm, scene=scene, margin=margin_c, **options)
                chain.data.log = log
                stack.enter_context(chain)                  # reads only: state, limits, configuration
                # every check before the first command: RESET re-enables a module's drive (and reset() first sets
                # SYNC_MOTION / WATCHDOG_ENABLE), HOME moves it
                from ..hardware import protocol
                unhomed = [mid for mid, st in chain.states().items() if not st & protocol.STATE["HOME_OK"]]
                if unhomed and not (do_home or sim):
                    raise ValueError(f"module {unhomed[0]} is not homed; --home homes the modules that are not "
                                     f"(they move)")
                if unhomed:                                 # homing moves them: the approach is known after HOME
                    chain.check(tr)
                    chain.check_posture(float(t[0]))
                else:                                       # the whole motion, from the posture read back
                    chain.prepare(tr, approach)
                chain.reset()
                if unhomed:
                    chain.home()
                rep = chain.play(tr, approach=approach)
            except (C.HardwareError, can.CanError) as e:
                click.echo(f"redkin: error: {e}", err=True)
                raise click.exceptions.Exit(EXIT_STOPPED) from None
    finally:                                                # the chain is closed: the log is complete
        try:
            save_log()
        except (OSError, ValueError) as e:
            if not log.commands():                          # nothing but reads went out: a plain refusal
                raise
            if rep is not None:
                emit(_report_dict(rep, None), as_json, rep.summary())
            what = "the trajectory was played" if rep is not None and rep.ok else "frames were sent"
            click.echo(f"redkin: error: {what}, but the log could not be saved to {log_file!r}: "
                       f"{getattr(e, 'strerror', None) or e}", err=True)
            raise click.exceptions.Exit(EXIT_STOPPED) from None
    emit(_report_dict(rep, log_file), as_json, rep.summary() + (f"\nwrote {log_file}" if log_file else ""))
    if not rep.ok:
        raise click.exceptions.Exit(EXIT_STOPPED)
    return 0

"""CLI ``redkin play`` (issues 13, 21): dry run, simulated run, refusals before any frame, bad input -> exit 2.

``--sim`` runs here on simulated modules on a VirtualClock (``vsim``: the CLI's bus factory patched), so that
the runs are deterministic on a loaded machine; every bus made is kept, to count what reached the modules
(a wrapped SimulatedBus). The real-clock ``--sim`` is benchmarks/bench_hardware.py's.
"""
import json
import os
import uuid

import can
import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.cli import play as play_cli
from redkin.cli import run
from redkin.hardware import FrameLog, SimulatedBus, VirtualClock
from redkin.hardware import protocol as P

LWA = redkin.powercube("lwa")
HEADER = "t [s],q1 [rad],q2 [rad],q3 [rad],q4 [rad]"


def cli(capsys, *args):
    code = run([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def vsim(monkeypatch):
    """``--sim`` (and the hardware bus) on a VirtualClock; returns the list of buses made."""
    made = []

    def factory(module_ids, arm, **kw):
        bus = SimulatedBus(module_ids, arm, clock=VirtualClock(), **kw)
        made.append(bus)
        return bus
    monkeypatch.setattr(play_cli, "_simulated_bus", factory)
    return made


def commands_received(bus):
    """Every request but a GET that reached a simulated module."""
    with bus.lock:
        return [r for m in bus.modules.values() for _, r in m.received if r.kind != "get"]


def write(path, rows, header=HEADER):
    path.write_text(header + "\n" + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n")
    return path


@pytest.fixture(scope="module")
def csv_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("play")
    # starts where homing ends (0 rad); peak acceleration 0.45 rad/s^2, under the LWA preset's 0.8 rad/s^2
    LWA.joint_move([0, 0, 0, 0], [0.2, 0.1, -0.1, 0.15], 1.6, dt=0.01).to_csv(d / "short.csv")
    # the same move in 1.3 s: up to 0.68 rad/s^2 on q1, within the arm's 0.8 but over modules of FMAXACC 0.5
    LWA.joint_move([0, 0, 0, 0], [0.2, 0.1, -0.1, 0.15], 1.3, dt=0.01).to_csv(d / "accel.csv")
    # over the LWA limits; without the flag columns (the paper arm's own flags, ok_accel = 0 under its 0.8 rad/s^2,
    # would refuse it first): the arm checks of play find the limit
    redkin.powercube().track(paths.eq43(), 0.05, "manipulability").to_csv(d / "paper.csv", columns=("t", "q", "eps"))
    (d / "cols.csv").write_text("t [s],x [m],y [m],z [m]\n0,0,0,0\n0.01,0,0,0\n")
    (d / "nan.csv").write_text(f"{HEADER}\n0,0,0,0,0\n0.01,0,nan,0,0\n0.02,0,0,0,0\n")
    far = LWA.joint_move([0.5, 0, 0, 0], [0.6, 0, 0, 0], 1.6, dt=0.01)
    far.to_csv(d / "far.csv")
    q = np.loadtxt(d / "short.csv", delimiter=",", skiprows=1, usecols=range(5))
    ok = np.ones(q.shape[0], int)
    ok[17] = 0
    write(d / "ok0.csv", np.column_stack([q, ok]), HEADER + ",ok")
    fl = np.ones((q.shape[0], 2), int)
    fl[30:, 0] = 0
    write(d / "flags.csv", np.column_stack([q, np.ones(q.shape[0], int), fl]), HEADER + ",ok,ok_speed,ok_accel")
    write(d / "flags_self.csv", np.column_stack([q, np.r_[np.ones(40, int), np.zeros(q.shape[0] - 40, int)]]),
          HEADER + ",ok_self_collision")
    return d


# -- dry run --------------------------------------------------------------------------------------
def test_dry_run_prints_the_frames_and_sends_none(capsys, csv_files):
    channel = f"redkin-test-{uuid.uuid4().hex}"
    with can.Bus(interface="virtual", channel=channel) as listener:
        code, out, err = cli(capsys, "play", csv_files / "short.csv", "--interface", "virtual", "--channel", channel,
                             "--dry-run")
        assert listener.recv(timeout=0.05) is None
    assert code == 0 and err == ""
    lines = out.splitlines()
    n = np.loadtxt(csv_files / "short.csv", delimiter=",", skiprows=1).shape[0]
    assert len(lines) == 6 * (n - 1) + 1
    assert lines[0].split()[1].startswith("0E3#0B10") and lines[0].endswith("t=10 ms")
    assert "100#0F00" in lines[4] and "START_MOTION_ALL" in lines[4] and "100#0700" in lines[5]
    assert lines[-1].startswith(f"dry run: {6 * (n - 1)} frames for {n - 1} steps")


def test_dry_run_refuses_a_trajectory_over_the_limits(capsys, csv_files):
    code, out, err = cli(capsys, "play", csv_files / "paper.csv", "--dry-run")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith("redkin: error: sample 0 (t = 0 s): q3 = ") and "above the upper limit 1.97 rad" in err


# -- simulated runs -------------------------------------------------------------------------------
def test_sim_run_plays_and_reports(capsys, csv_files, tmp_path, vsim):
    log = tmp_path / "run.log"
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--sim", "--json", "--log", log)
    assert code == 0, err
    rep = json.loads(out)
    assert rep["ok"] and rep["fault"] is None and rep["steps_started"] == rep["samples"] - 1
    assert rep["max_following_error"] < 3e-5 and rep["log"] == str(log)
    assert rep["step_period"]["max_lateness"] == 0.0 and abs(rep["step_period"]["slip"]) < 1e-9
    back = FrameLog.load(log)
    assert len(back) == rep["frames"]
    with vsim[0].lock:                                     # the modules end at the last sample
        end = [m.true_position(vsim[0].time()) for m in vsim[0].modules.values()]
    assert np.allclose(end, [0.2, 0.1, -0.1, 0.15], atol=1e-6)


def test_sim_run_needs_approach_when_the_start_is_far(capsys, csv_files, vsim):
    code, out, err = cli(capsys, "play", csv_files / "far.csv", "--sim")
    assert code == 2 and err.count("\n") == 1 and "module 3 (q1) is at" in err and "--approach" in err
    code, out, err = cli(capsys, "play", csv_files / "far.csv", "--sim", "--approach", "--approach-speed", "2")
    assert code == 0 and out.startswith("play: ok"), err


def test_a_fault_during_the_run_halts_and_exits_3(capsys, csv_files, monkeypatch, tmp_path):
    from redkin.hardware import Faults

    made = []

    def factory(module_ids, arm):
        made.append(SimulatedBus(module_ids, arm, clock=VirtualClock(), faults={5: Faults(silent_at=0.1)}))
        return made[-1]
    monkeypatch.setattr(play_cli, "_simulated_bus", factory)
    log = tmp_path / "f.log"
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--sim", "--log", log)
    assert code == 3 and out.startswith("play: STOPPED — ack timeout: module 5 did not acknowledge FSTEP"), out
    halts = [m for m in FrameLog.load(log).sent() if P.decode_request(m).command == P.CMD["HALT"]]
    assert [m.arbitration_id for m in halts] == [0x100, 0x0E3, 0x0E4, 0x0E5, 0x0E6]
    with made[0].lock:
        assert [m.halted for mid, m in made[0].modules.items() if mid != 5] == [True] * 3


def test_modules_that_do_not_answer_exit_3(capsys, csv_files):
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--interface", "virtual",
                         "--channel", f"redkin-test-{uuid.uuid4().hex}")
    assert code == 3 and err.strip() == "redkin: error: module 3 did not answer GET ACT_STATE within 100 ms (2 tries)"


def test_unhomed_modules_are_not_homed_without_home(capsys, csv_files, monkeypatch):
    # modules that power on not homed, reached as hardware (not --sim): the CLI must not home them unasked
    made = []

    def hardware(interface, channel, bitrate):
        made.append(SimulatedBus((3, 4, 5, 6), LWA, clock=VirtualClock()))
        return made[-1]
    monkeypatch.setattr(play_cli, "_open_bus", hardware)
    code, out, err = cli(capsys, "play", csv_files / "short.csv")
    assert code == 2 and err.strip() == "redkin: error: module 3 is not homed; --home homes the modules that are not " \
                                        "(they move)"
    with made[0].lock:
        assert [r for m in made[0].modules.values() for _, r in m.received if r.command == P.CMD["HOME"]] == []
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--home")
    assert code == 0 and out.startswith("play: ok"), err


# -- refusals before any frame (P2, flags, accelerations, scenes) ---------------------------------
def refused(capsys, vsim, tmp_path, file, *args, match):
    """Exit 2, one line matching ``match``; from the --log and at the modules: no frame but reads."""
    log = tmp_path / f"{uuid.uuid4().hex}.log"
    code, out, err = cli(capsys, "play", file, "--sim", "--approach", "--log", log, *args)
    assert code == 2 and out == "" and err.count("\n") == 1 and match in err, err
    sent = FrameLog.load(log).sent()
    assert [m for m in sent if not P.is_read(m)] == []                   # the --log: reads only (or nothing)
    assert all(commands_received(b) == [] for b in vsim)                 # the modules: nothing but GETs
    return sent, err


def test_a_trajectory_refused_by_the_arm_checks_sends_nothing_at_all(capsys, csv_files, tmp_path, vsim):
    """P2: refused before the bus is even opened (no RESET, HOME, HALT or SET before the refusal)."""
    over = tmp_path / "over.csv"
    redkin.powercube("paper").joint_move([0, 0, 0, 0], [0, 2.5, 0, 0], 4.0, dt=0.01).to_csv(
        over, columns=("t", "q", "eps"))                       # no flag columns: the arm checks refuse it
    sent, err = refused(capsys, vsim, tmp_path, over,
                        match="sample 267 (t = 2.67 s): q2 = 1.97839 rad is above the upper limit 1.97 rad")
    assert sent == [] and vsim == []


@pytest.mark.parametrize("rows, match", [
    ([[0, 0, 0, 0, 0], [0.01, 0, 0, 0, 0], [0.02, float("inf"), 0, 0, 0]], "sample 2 (t = 0.02 s): q1 is inf"),
    ([[0, 0, 0, 0, 0], [0.01, 0, 1e308, 0, 0]], "q2 = 1e+308 rad is above the upper limit"),
    ([[0, 0, 0, 0, 0], [40.0, 0, 0, 0, 0]], "an FSTEP time must be a whole number of ms in 1..32767"),
    ([[0, 0, 0, 0, 0], [0.0005, 0, 0, 0, 0]], "dt = 0.5 ms"),
    ([[0, 0, 0, 0, 0]], "a trajectory needs at least 2 samples"),
    ([[0, 0, 0, 0, 0], [0.01, 0.5, 0, 0, 0]], "would move at 50 rad/s"),
    ([[0, 0, 0, 0, 0], [0.01, 0, 0, 0, 0], [0.02, 0, 0, 0, float("nan")]], "sample 2 (t = 0.02 s): q4 is nan"),
])
def test_every_trajectory_level_refusal_sends_nothing(capsys, tmp_path, vsim, rows, match):
    sent, _ = refused(capsys, vsim, tmp_path, write(tmp_path / "bad.csv", rows), match=match)
    assert sent == []


@pytest.mark.parametrize("name, match", [
    ("ok0.csv", "Q_CSV marks sample 17 (t = 0.17 s) as violating: ok = 0"),
    ("flags.csv", "Q_CSV marks sample 30 (t = 0.3 s) as violating: ok_speed = 0 (a speed limit); "
                  "flagged samples: ok_speed 131"),      # samples 30 .. 160 of the 1.6 s move
    ("flags_self.csv", "marks sample 40 (t = 0.4 s) as violating: ok_self_collision = 0 (a self-collision)"),
])
def test_a_file_with_a_flag_0_is_refused_before_a_frame(capsys, csv_files, tmp_path, vsim, name, match):
    sent, err = refused(capsys, vsim, tmp_path, csv_files / name, match=match)
    assert sent == [] and "never sent" in err


def test_over_the_modules_fmaxacc_is_refused_after_reads_only(capsys, csv_files, tmp_path, vsim, monkeypatch):
    """Accelerations (issue 22 item 4): 0.68 rad/s^2 (within the arm's 0.8) against modules whose FMAXACC, read
    back, is 0.5; the log shows the reads (GET ACT_STATE, the limits, ACT_CONFIG) and nothing else."""
    def factory(module_ids, arm, **kw):
        bus = SimulatedBus(module_ids, arm, clock=VirtualClock(), max_acc=[0.5] * 4, **kw)
        vsim.append(bus)
        return bus
    monkeypatch.setattr(play_cli, "_simulated_bus", factory)
    sent, err = refused(capsys, vsim, tmp_path, csv_files / "accel.csv", match="module 3 (q1) would accelerate at")
    assert "above the module's FMAXACC 0.5 rad/s^2" in err
    assert {P.decode_request(m).param for m in sent} == {P.PARAM[k] for k in (
        "ACT_STATE", "ACT_FMINPOS", "ACT_FMAXPOS", "ACT_FMAXVEL", "ACT_FMAXACC", "ACT_CONFIG")}


def test_a_scene_refuses_a_trajectory_within_the_margin(capsys, csv_files, tmp_path, vsim):
    # a sphere at the elbow B of the first sample (q = 0: B = (l2, 0, l1) on the LWA): colliding
    from redkin.kinematics import joint_positions
    b = np.asarray(joint_positions(LWA, np.zeros(4)))[2]
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps({"obstacles": [{"type": "sphere", "center": b.tolist(), "radius": 0.03}]}))
    sent, err = refused(capsys, vsim, tmp_path, csv_files / "short.csv", "--obstacles", scene,
                        match="sample 0 (t = 0 s): link")
    assert "colliding the margin 0.02 m; --obstacles" in err and sent == []
    far = tmp_path / "far.json"
    far.write_text(json.dumps({"obstacles": [{"type": "sphere", "center": [2.0, 2.0, 2.0], "radius": 0.1}]}))
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--sim", "--obstacles", far, "--margin", "0.05")
    assert code == 0 and out.startswith("play: ok"), err
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--dry-run", "--margin", "0.05")
    assert code == 2 and "--margin goes with --obstacles" in err


def _between_scene(tmp_path, angle, name="between.json"):
    """A sphere 0.45 m out at the shoulder's height, at yaw ``angle``: swept by the stretched-out arm turning past it."""
    from redkin.kinematics import joint_positions
    z = float(np.asarray(joint_positions(LWA, np.zeros(4)))[1, 2])
    scene = tmp_path / name
    scene.write_text(json.dumps({"obstacles": [{"type": "sphere", "radius": 0.04,
                                                "center": [0.45 * np.cos(angle), 0.45 * np.sin(angle), z]}]}))
    return scene


def test_samples_clear_but_the_motion_between_them_colliding_is_refused(capsys, tmp_path, vsim):
    """Issue 21: --obstacles checked the samples only; a 1 s step turning the arm through a sphere was played."""
    f = write(tmp_path / "turn.csv", [[0.0, 0, 0, 0, 0], [1.0, 1.0, 0, 0, 0], [2.0, 2.0, 0, 0, 0]])
    hit = _between_scene(tmp_path, 0.5)                                     # between samples 0 and 1
    q = np.array([[0.0, 0, 0, 0], [1.0, 0, 0, 0], [2.0, 0, 0, 0]])
    scene = redkin.Scene.from_json(hit)
    assert np.all(redkin.obstacles.clearance(LWA, q, scene, self_collision=False) > 0.1)   # every sample clear
    sent, err = refused(capsys, vsim, tmp_path, f, "--obstacles", hit,
                        match="the motion from sample 0 (t = 0 s) to sample 1 (t = 1 s) hits obstacle 0")
    assert sent == [] and vsim == []                                        # refused before the bus opened
    aside = _between_scene(tmp_path, -1.0, "aside.json")                    # not swept: played
    code, out, err = cli(capsys, "play", f, "--sim", "--obstacles", aside)
    assert code == 0 and out.startswith("play: ok"), err


def test_a_motion_through_itself_between_clear_samples_is_refused(capsys, tmp_path, vsim):
    """Issue 21: with --obstacles the motion between the samples is proven clear of the arm itself too: a 2 s swing
    of the tool through the floor (the samples 4.8 and 5.4 cm clear; 12.8 cm deep at mid-step by dense sampling) is
    refused with exit 2 and no frame; a turn of the base with the tool raised plays."""
    s = np.linspace(0.0, 1.0, 2001)[:, None]
    qa, qb, up = np.array([0.0, 0.35, -1.76, 1.29]), np.array([0.0, 0.35, -1.76, -1.93]), np.array([1.0, 0.35, -1.76, 1.8])
    assert redkin.obstacles.self_clearance(LWA, np.stack([qa, qb])).min() > 0.04
    assert redkin.obstacles.self_clearance(LWA, qa + s * (qb - qa)).min() < -0.1
    assert redkin.obstacles.self_clearance(LWA, qa + s * (up - qa)).min() > 0.01
    empty = tmp_path / "empty.json"
    empty.write_text(json.dumps({"obstacles": []}))
    swing = write(tmp_path / "swing.csv", [[0.0, *qa], [2.0, *qb]])
    sent, err = refused(capsys, vsim, tmp_path, swing, "--obstacles", empty,
                        match="the motion from sample 0 (t = 0 s) to sample 1 (t = 2 s) hits itself: the clearance of "
                              "link C-D (l4) / floor")
    assert sent == [] and vsim == []                                        # refused before the bus opened
    code, out, err = cli(capsys, "play", write(tmp_path / "up.csv", [[0.0, *qa], [2.0, *up]]), "--sim", "--approach",
                         "--obstacles", empty)
    assert code == 0 and out.startswith("play: ok"), err


def test_the_approach_move_is_checked_against_the_scene(capsys, tmp_path, vsim):
    """--approach from where the modules are (0 rad after homing: not homed, its start is known only after HOME) to
    a first sample at q1 = 1 rad turns the arm through the sphere: refused before the approach move, no motion frame
    sent; without the sphere it plays."""
    f = write(tmp_path / "far.csv", [[0.0, 1.0, 0, 0, 0], [0.5, 1.0, 0, 0, 0], [1.0, 1.0, 0, 0, 0]])
    hit = _between_scene(tmp_path, 0.5)
    log = tmp_path / "run.log"
    code, out, err = cli(capsys, "play", f, "--sim", "--approach", "--obstacles", hit, "--log", log)
    assert code == 2 and err.count("\n") == 1 and "the approach move (--approach): sample " in err, err
    assert "from obstacle 0 (within the margin 0.02 m" in err, err
    motion = {P.CMD["SET_MOTION"]}
    sent = [P.decode_request(m) for m in FrameLog.load(log).sent()]
    assert not [r for r in sent if r.command in motion]                    # no FRAMP, no FSTEP
    code, out, err = cli(capsys, "play", f, "--sim", "--approach", "--obstacles", _between_scene(tmp_path, -1.0, "a.json"))
    assert code == 0 and out.startswith("play: ok"), err


@pytest.fixture
def vhomed(monkeypatch):
    """``--sim`` on a VirtualClock with modules that power on homed (absolute encoders: HOME sends nothing) at
    ``opts["positions"]``, with ``opts["faults"]``; returns (the buses made, opts)."""
    made, opts = [], {}

    def factory(module_ids, arm, **kw):
        bus = SimulatedBus(module_ids, arm, clock=VirtualClock(), homed=True, **{**opts, **kw})
        made.append(bus)
        return bus
    monkeypatch.setattr(play_cli, "_simulated_bus", factory)
    return made, opts


def _sphere_scene(tmp_path, q, link, gap, name="near.json"):
    """A sphere of radius 0.04 m ``gap`` m from capsule ``link``'s surface at configuration q: beside the capsule's
    far end, pushed out sideways (against the link frame's y direction at yaw q1: a larger q1 turns away)."""
    from redkin.kinematics import joint_positions
    P_ = np.asarray(joint_positions(LWA, np.asarray(q, float)))
    side = np.array([np.sin(q[0]), -np.cos(q[0]), 0.0])
    c = P_[link + 1] + side * (float(LWA.link_radii[link]) + 0.04 + gap)
    scene = tmp_path / name
    scene.write_text(json.dumps({"obstacles": [{"type": "sphere", "radius": 0.04, "center": c.tolist()}]}))
    return scene


def test_a_start_posture_inside_the_margin_is_refused_before_any_command(capsys, tmp_path, vhomed):
    """Issue 21: where the modules are (read back) is checked against the scene's margin and the arm itself before
    any command (RESET re-enables a module's drive): exit 2, one line naming the obstacle or the pair, and no frame
    but reads at the modules; the same start 3 cm clear plays."""
    made, opts = vhomed
    start = np.array([0.3, 0.2, -0.4, 0.3])
    first = np.array([0.4, 0.2, -0.4, 0.3])
    f = write(tmp_path / "t.csv", [[0.0, *first], [0.5, *first], [1.0, *first]])
    near = _sphere_scene(tmp_path, start, 3, 0.01)
    scene = redkin.Scene.from_json(near)
    c = redkin.obstacles.clearance(LWA, start, scene, self_collision=False)
    assert 0.005 < c < 0.015 and redkin.obstacles.clearance(LWA, first, scene, self_collision=False) > 0.02
    opts["positions"] = start
    sent, err = refused(capsys, made, tmp_path, f, "--obstacles", near,
                        match="where the modules are (the posture read back): sample 0 (t = 0 s): link C-D (l4) is ")
    assert "from obstacle 0 (within the margin 0.02 m; --obstacles)" in err and len(made) == 1 and sent != []
    # a start posture through the floor (the tool swung down): the pair named, nothing but reads
    down = np.array([0.0, 0.35, -1.76, -0.32])
    assert redkin.obstacles.self_clearance(LWA, down) < -0.05
    opts["positions"] = down
    empty = tmp_path / "empty.json"
    empty.write_text(json.dumps({"obstacles": []}))
    refused(capsys, made, tmp_path, f, "--obstacles", empty,
            match="where the modules are (the posture read back): sample 0 (t = 0 s): the arm hits itself: "
                  "link C-D (l4) / floor overlap by")
    opts["positions"] = start
    code, out, err = cli(capsys, "play", f, "--sim", "--approach", "--obstacles", _sphere_scene(tmp_path, start, 3, 0.03))
    assert code == 0 and out.startswith("play: ok"), err


def test_an_approach_through_an_obstacle_between_clear_ends_is_refused_before_reset(capsys, tmp_path, vhomed):
    """The approach move from the posture read back (homed modules: nothing to home, so its start is known) is
    planned and checked whole before the first command: a turn of the stretched arm from q1 = 0 to q1 = 1 rad
    through a sphere at q1 = 0.5 rad (both ends 10 cm clear) is refused with exit 2 and no RESET, no SET, no
    motion frame."""
    made, opts = vhomed
    opts["positions"] = np.zeros(4)
    f = write(tmp_path / "far.csv", [[0.0, 1.0, 0, 0, 0], [0.5, 1.0, 0, 0, 0], [1.0, 1.0, 0, 0, 0]])
    hit = _between_scene(tmp_path, 0.5)
    scene = redkin.Scene.from_json(hit)
    ends = np.array([[0.0, 0, 0, 0], [1.0, 0, 0, 0]])
    assert np.all(redkin.obstacles.clearance(LWA, ends, scene, self_collision=False) > 0.1)
    sent, err = refused(capsys, made, tmp_path, f, "--obstacles", hit, "--margin", "0", "--approach-speed", "1",
                        match="the approach move (--approach): sample ")
    assert "from obstacle 0 (colliding the margin 0 m; --obstacles)" in err, err


def test_a_module_fault_during_the_approach_stops_all_motion(capsys, tmp_path, vhomed):
    """A module error 0.2 s into the approach: exit 3, one line naming the module, HALT to every module, no FSTEP
    of the trajectory, and every module stays where it stopped."""
    made, opts = vhomed
    opts["positions"] = np.zeros(4)
    opts["faults"] = {5: redkin.hardware.Faults(error_at=0.2)}
    f = write(tmp_path / "far.csv", [[0.0, 0.5, 0, 0, 0], [0.5, 0.5, 0, 0, 0], [1.0, 0.5, 0, 0, 0]])
    log = tmp_path / "run.log"
    code, out, err = cli(capsys, "play", f, "--sim", "--approach", "--approach-speed", "1", "--log", log)
    assert code == 3 and err.count("\n") == 1 and "the approach move stopped: module 5 reported ERROR" in err, err
    sent = [P.decode_request(m) for m in FrameLog.load(log).sent()]
    halts = [k for k, r in enumerate(sent) if r.command == P.CMD["HALT"]]
    assert halts and {r.module_id for r in sent if r.command == P.CMD["HALT"]} >= {0, 3, 4, 5, 6}
    steps = [(k, r) for k, r in enumerate(sent) if r.command == P.CMD["SET_MOTION"]]
    assert steps and max(k for k, _ in steps) < halts[0]                          # no motion frame after the HALT
    assert all(abs(struct_f32(r.payload) - 0.5) > 1e-6 for _, r in steps if r.module_id == 3)   # never q[0] = 0.5
    bus = made[0]
    with bus.lock:
        t = bus.time()
        assert all(abs(m.true_position(t + 5.0) - m.true_position(t)) == 0.0 for m in bus.modules.values())
        assert all(m.true_position(t) < 0.5 for m in [bus.modules[3]])


def struct_f32(payload):
    """The float32 target of an FSTEP_EXT request's payload (its first 4 bytes)."""
    import struct
    return struct.unpack("<f", payload[:4])[0]


def test_a_file_of_an_arm_of_more_joints_is_refused(capsys, tmp_path, vsim):
    """A q.csv of a 4-link arm (q1..q5) was played with q5 dropped: refused with exit 2 before a bus opens; a
    joint column after a gap (q6 without q5) too."""
    five = write(tmp_path / "five.csv", [[0.0, 0, 0, 0, 0, 0.3], [0.01, 0, 0, 0, 0, 0.3]], HEADER + ",q5 [rad]")
    code, out, err = cli(capsys, "play", five, "--sim")
    assert code == 2 and out == "" and err.count("\n") == 1 and "has 5 joint columns (q1..q5)" in err, err
    gap = write(tmp_path / "gap.csv", [[0.0, 0, 0, 0, 0, 0.3], [0.01, 0, 0, 0, 0, 0.3]], HEADER + ",q6 [rad]")
    code, out, err = cli(capsys, "play", gap, "--sim")
    assert code == 2 and err.count("\n") == 1 and "a column 'q6' without q5" in err, err
    assert vsim == []


# -- the log (P1) ---------------------------------------------------------------------------------
@pytest.mark.parametrize("log, match", [("run.xyz", "unknown log format '.xyz'"), ("", "--log needs a file name"),
                                        ("nodir/run.log", "no folder"), (".", "is a folder")])
def test_a_bad_log_is_refused_before_the_bus_opens(capsys, csv_files, tmp_path, vsim, monkeypatch, log, match):
    monkeypatch.chdir(tmp_path)
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--sim", "--approach", "--log", log)
    assert code == 2 and out == "" and err.count("\n") == 1 and match in err, err
    assert vsim == [] and os.listdir(tmp_path) == []


def test_a_log_that_fails_to_save_after_motion_prints_the_report_and_exits_3(capsys, csv_files, tmp_path, vsim,
                                                                              monkeypatch):
    def broken(self, file):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(FrameLog, "save", broken)
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--sim", "--log", tmp_path / "run.log")
    assert code == 3 and out.startswith("play: ok") and "frames:" in out
    assert err.strip() == f"redkin: error: the trajectory was played, but the log could not be saved to " \
                          f"{str(tmp_path / 'run.log')!r}: No space left on device"
    assert "nothing" not in err


# -- bounded input (P3) ---------------------------------------------------------------------------
def test_a_file_over_the_sample_bound_is_refused_before_it_is_parsed(capsys, tmp_path, monkeypatch, vsim):
    monkeypatch.setattr(play_cli, "MAX_SAMPLES", 100)
    rows = [[i / 100, 0, 0, 0, 0] for i in range(150)] + [["not a number", 0, 0, 0, 0]]
    code, out, err = cli(capsys, "play", write(tmp_path / "big.csv", rows), "--dry-run")
    assert code == 2 and err.count("\n") == 1 and "Q_CSV has about 151 samples" in err and "bound is 2 GiB" in err
    assert "split the trajectory" in err and vsim == []


def test_a_nan_sample_is_named_as_nan_not_as_invalid(capsys, tmp_path):
    rows = [[i / 100, 0, 0, 0, 0] for i in range(999)] + [[99999.99, "nan", 0, 0, 0]]
    code, out, err = cli(capsys, "play", write(tmp_path / "r.csv", rows), "--dry-run")
    assert code == 2 and err.strip() == "redkin: error: sample 999 (t = 99999.99 s): q1 is nan"


def test_the_sample_bound_is_the_memory_bound():
    assert play_cli.MAX_SAMPLES * play_cli.BYTES_PER_SAMPLE == play_cli.MAX_BYTES == 2 * 1024 ** 3


# -- options (P5) ---------------------------------------------------------------------------------
@pytest.mark.parametrize("args, msg", [
    (["--ids", "3,4,5,32"], "--ids: module id 32 is outside 1..31"),
    (["--ids", "0,4,5,6"], "--ids: module id 0 is outside 1..31"),
    (["--ids", "3,4,5"], "--ids must be 4 module ids 1..31 in ASCII digits"),
    (["--ids", "3,4,a,6"], "--ids must be 4 module ids"),
    (["--ids", "1_0,4,5,6"], "--ids must be 4 module ids 1..31 in ASCII digits"),
    (["--ids", "\u0663,4,5,6"], "--ids must be 4 module ids 1..31 in ASCII digits"),
    (["--ids", "+3,4,5,6"], "--ids must be 4 module ids"),
    (["--ids", "3,3,5,6"], "--ids must be 4 distinct"),
    (["--dry-run", "--sim"], "give one"),
    (["--following-error", "nan"], "--following-error must be finite"),
    (["--following-error", "1e308"], "--following-error must be in (0, 0.5] rad"),
    (["--following-error", "0"], "--following-error must be in (0, 0.5] rad"),
    (["--ack-timeout", "1e9"], "--ack-timeout must be in (0, 1] s"),
    (["--ack-timeout", "-1"], "--ack-timeout must be in (0, 1] s"),
])
def test_bad_options_exit_2_with_one_line(capsys, csv_files, args, msg):
    extra = [] if "--sim" in args else ["--dry-run"]
    code, out, err = cli(capsys, "play", csv_files / "short.csv", *extra, *args)
    assert code == 2 and err.count("\n") == 1 and msg in err, err


def test_spaces_around_ids_are_fine(capsys, csv_files):
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--dry-run", "--ids", "3, 4, 5, 6")
    assert code == 0, err


@pytest.mark.parametrize("name, msg", [("cols.csv", "the header has no column 'q1'"),
                                       ("nan.csv", "sample 1 (t = 0.01 s): q2 is nan"),
                                       ("missing.csv", "no file"), (".", "is a folder")])
def test_bad_files_exit_2_with_one_line(capsys, csv_files, name, msg):
    code, out, err = cli(capsys, "play", csv_files / name, "--dry-run")
    assert code == 2 and err.count("\n") == 1 and msg in err, err


def test_play_sim_refuses_the_original_and_plays_the_retimed_file(capsys, tmp_path, vsim):
    """Issue 22: a fast line tracked as given exceeds the LWA's 0.8 rad/s^2 (track exits 3, files kept);
    ``redkin play --sim`` refuses that file before any frame (exit 2, no command reached a module); the
    ``--retime`` track of the same line (exit 0) plays (``--approach``: the jerk-limited move to its start)."""
    q_now = np.array([0.0, 1.2, -1.5, -0.5])
    p0 = LWA.position(q_now)
    t = np.arange(51) * 0.01
    pts = p0 + (t / 0.5)[:, None] * np.array([-0.05, 0.1, 0.05])
    line = tmp_path / "line.csv"
    write(line, np.column_stack([t, pts]), "t,x,y,z")
    code, out, err = cli(capsys, "track", line, "--limits", "lwa", "--out", tmp_path / "o", "--no-animation")
    assert code == 3 and "violate a constraint (accel" in err
    code, out, err = cli(capsys, "play", tmp_path / "o" / "q.csv", "--sim", "--approach")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "accel" in err, err
    assert all(commands_received(bus) == [] for bus in vsim)                    # nothing moved, nothing changed
    code, out, err = cli(capsys, "track", line, "--limits", "lwa", "--retime", "--out", tmp_path / "r",
                         "--no-animation")
    assert code == 0 and "retimed: 0.500 s -> " in out, err
    code, out, err = cli(capsys, "play", tmp_path / "r" / "q.csv", "--sim", "--approach", "--json")
    assert code == 0, err
    rep = json.loads(out)
    assert rep["ok"] is True, rep
    rt = np.loadtxt(tmp_path / "r" / "q.csv", delimiter=",", skiprows=1)
    played = [r for r in commands_received(vsim[-1]) if r.command == P.CMD["SET_MOTION"]]
    assert len(played) >= 4 * (rt.shape[0] - 1)                                 # every sample streamed


# -- the arm itself, always (issue 21): without --obstacles, whatever flag columns the file carries ---------------
FOLD = np.array([0.0, 2.57, 2.65, 0.55])       # straight up -> folded: link l4 in the column (paper limits)


def test_a_file_without_a_self_collision_flag_through_the_column_is_refused(capsys, tmp_path, vsim):
    """Issue 21: a file carrying no ok_self_collision column (as ``--no-self-collision`` writes) whose arm folds
    link l4 into the column is refused without --obstacles: exit 2, one line naming the pair, no frame but reads
    in the --log and none at the modules."""
    arm = redkin.powercube()
    there = arm.joint_move(np.zeros(4), FOLD, 6.0, dt=0.02)
    f = tmp_path / "fold.csv"
    there.to_csv(f)
    assert "ok_self_collision" not in f.read_text().splitlines()[0]
    from redkin.obstacles.selfcollision import self_names
    c = redkin.obstacles.self_clearances(arm, there.q)                         # the samples, independently
    i, k = np.argwhere(c < 0)[0]
    assert self_names(3)[k] == "link C-D (l4) / column O-A" and c[:, k].min() < -0.05
    sent, err = refused(capsys, vsim, tmp_path, f, "--limits", "paper",
                        match=f"sample {i} (t = {there.t[i]:.10g} s): the arm hits itself: link C-D (l4) / column O-A")
    assert sent == [] and vsim == []                                        # refused before the bus opened
    half = arm.joint_move(np.zeros(4), 0.8 * FOLD, 6.0, dt=0.02)              # folded less: clear, played
    assert redkin.obstacles.self_clearance(arm, half.q).min() > 0.02
    half.to_csv(tmp_path / "half.csv")
    code, out, err = cli(capsys, "play", tmp_path / "half.csv", "--sim", "--limits", "paper")
    assert code == 0 and out.startswith("play: ok"), err


def test_a_step_through_the_floor_between_clear_samples_is_refused_without_obstacles(capsys, tmp_path, vsim):
    """Issue 21: without --obstacles the motion between the samples is proven clear of the arm itself too: two
    clear samples (4.8 and 5.4 cm) whose 2 s step swings the tool 12.8 cm deep through the floor (dense sampling of
    the segment, 2001 points) are refused, no frame sent; the same start turning the base with the tool up plays."""
    s = np.linspace(0.0, 1.0, 2001)[:, None]
    qa, qb, up = np.array([0.0, 0.35, -1.76, 1.29]), np.array([0.0, 0.35, -1.76, -1.93]), np.array([1.0, 0.35, -1.76, 1.8])
    assert redkin.obstacles.self_clearance(LWA, np.stack([qa, qb])).min() > 0.04
    assert redkin.obstacles.self_clearance(LWA, qa + s * (qb - qa)).min() < -0.1
    assert redkin.obstacles.self_clearance(LWA, qa + s * (up - qa)).min() > 0.01
    swing = write(tmp_path / "swing.csv", [[0.0, *qa], [2.0, *qb]])
    sent, err = refused(capsys, vsim, tmp_path, swing, match="the motion from sample 0 (t = 0 s) to sample 1 (t = 2 s) "
                                                              "hits itself: the clearance of link C-D (l4) / floor")
    assert sent == [] and vsim == []
    code, out, err = cli(capsys, "play", write(tmp_path / "up.csv", [[0.0, *qa], [2.0, *up]]), "--sim", "--approach")
    assert code == 0 and out.startswith("play: ok"), err

"""CLI ``redkin play`` (issue 13): dry run, simulated run, bad input -> exit 2 with one line."""
import json
import uuid

import can
import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.cli import run

LWA = redkin.powercube("lwa")


def cli(capsys, *args):
    code = run([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def csv_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("play")
    # starts where homing ends (0 rad)
    LWA.joint_move([0, 0, 0, 0], [0.2, 0.1, -0.1, 0.15], 0.3, dt=0.01).to_csv(d / "short.csv")
    redkin.powercube().track(paths.eq43(), 0.05, "manipulability").to_csv(d / "paper.csv")   # over the LWA limits
    (d / "cols.csv").write_text("t [s],x [m],y [m],z [m]\n0,0,0,0\n0.01,0,0,0\n")
    (d / "nan.csv").write_text("t [s],q1 [rad],q2 [rad],q3 [rad],q4 [rad]\n0,0,0,0,0\n0.01,0,nan,0,0\n0.02,0,0,0,0\n")
    far = LWA.joint_move([0.5, 0, 0, 0], [0.6, 0, 0, 0], 0.2, dt=0.01)
    far.to_csv(d / "far.csv")
    return d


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


def test_sim_run_plays_and_reports(capsys, csv_files, tmp_path):
    log = tmp_path / "run.log"
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--sim", "--ack-timeout", "0.5", "--json",
                         "--log", log)
    assert code == 0, err
    rep = json.loads(out)
    assert rep["ok"] and rep["fault"] is None and rep["steps_started"] == rep["samples"] - 1
    assert rep["max_following_error"] < 0.05 and rep["log"] == str(log)
    assert len(redkin.hardware.FrameLog.load(log)) == rep["frames"]


def test_sim_run_needs_approach_when_the_start_is_far(capsys, csv_files):
    code, out, err = cli(capsys, "play", csv_files / "far.csv", "--sim", "--ack-timeout", "0.5")
    assert code == 2 and err.count("\n") == 1 and "module 3 (q1) is at" in err and "--approach" in err
    code, out, err = cli(capsys, "play", csv_files / "far.csv", "--sim", "--approach", "--approach-speed", "2",
                         "--ack-timeout", "0.5")
    assert code == 0 and out.startswith("play: ok"), err


def test_modules_that_do_not_answer_exit_3(capsys, csv_files):
    code, out, err = cli(capsys, "play", csv_files / "short.csv", "--interface", "virtual",
                         "--channel", f"redkin-test-{uuid.uuid4().hex}")
    assert code == 3 and err.strip() == "redkin: error: module 3 did not answer GET ACT_STATE within 100 ms (2 tries)"


@pytest.mark.parametrize("args, msg", [
    (["--ids", "3,4,5,32"], "--ids: module id 32 is outside 1..31"),
    (["--ids", "0,4,5,6"], "--ids: module id 0 is outside 1..31"),
    (["--ids", "3,4,5"], "--ids must be 4 distinct module ids"),
    (["--ids", "3,4,a,6"], "--ids must be 4 integers"),
    (["--ids", "3,3,5,6"], "--ids must be 4 distinct"),
    (["--dry-run", "--sim"], "give one"),
    (["--following-error", "nan"], "--following-error must be finite"),
])
def test_bad_options_exit_2_with_one_line(capsys, csv_files, args, msg):
    extra = [] if "--sim" in args else ["--dry-run"]
    code, out, err = cli(capsys, "play", csv_files / "short.csv", *extra, *args)
    assert code == 2 and err.count("\n") == 1 and msg in err, err


@pytest.mark.parametrize("name, msg", [("cols.csv", "the header has no column 'q1'"),
                                       ("nan.csv", "sample 1 (t = 0.01 s) is invalid"),
                                       ("missing.csv", "no file"), (".", "is a folder")])
def test_bad_files_exit_2_with_one_line(capsys, csv_files, name, msg):
    code, out, err = cli(capsys, "play", csv_files / name, "--dry-run")
    assert code == 2 and err.count("\n") == 1 and msg in err, err


def test_unhomed_modules_are_not_homed_without_home(capsys, csv_files):
    # modules on a virtual channel that power on not homed; the CLI talks to them as to real hardware
    from redkin.hardware import SimulatedBus
    channel = f"redkin-test-{uuid.uuid4().hex}"
    with SimulatedBus((3, 4, 5, 6), LWA, channel=channel) as bus:
        code, out, err = cli(capsys, "play", csv_files / "short.csv", "--interface", "virtual", "--channel", channel,
                             "--ack-timeout", "0.5")
        with bus.lock:
            homes = [r for m in bus.modules.values() for _, r in m.received if r.command == 0x01]
    assert code == 2 and err.strip() == "redkin: error: module 3 is not homed; --home homes the modules that are not " \
                                        "(they move)"
    assert homes == []
    with SimulatedBus((3, 4, 5, 6), LWA, channel=channel) as bus:
        code, out, err = cli(capsys, "play", csv_files / "short.csv", "--interface", "virtual", "--channel", channel,
                             "--ack-timeout", "0.5", "--home")
    assert code == 0 and out.startswith("play: ok"), err

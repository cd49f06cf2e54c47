"""CLI ``redkin simulate`` (issue 11)."""
import json

import numpy as np

from redkin.cli import run


def cli(capsys, *args):
    code = run(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_json_and_files(capsys, tmp_path):
    out_dir = tmp_path / "sim"
    code, out, err = cli(capsys, "simulate", "eq43", "--controller", "computed-torque", "--duration", "0.5",
                         "--frames", "2", "--out", str(out_dir), "--json")
    assert code == 0, err
    rep = json.loads(out)
    assert rep["controller"] == "computed-torque" and rep["error_max_after_settle"] < 1e-3
    for name in ("sim.csv", "arm.xml", "tau.png", "tracking.png", "sim.gif", "manifest.json"):
        assert (out_dir / name).stat().st_size > 0
    assert (out_dir / "sim.csv").read_text().splitlines()[0].startswith("t [s],q1 [rad]")
    assert "<mujoco" in (out_dir / "arm.xml").read_text()


def test_simulate_text(capsys):
    code, out, _ = cli(capsys, "simulate", "eq44", "--controller", "pd", "--gravity-comp", "--duration", "0.3")
    assert code == 0 and out.startswith("eq44, pd: end-point error max")


def test_simulate_bad_input_exits_2_with_one_line(capsys, tmp_path):
    for args in (["--kp", "-1"], ["--dt", "0.01"], ["--payload", "x"], ["--controller", "lqr"]):
        code, out, err = cli(capsys, "simulate", "eq43", "--duration", "0.1", *args)
        assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, (args, err)
    code, _, err = cli(capsys, "simulate", "eq45")
    assert code == 2


def test_diverging_or_oversized_runs_exit_2_with_one_line_and_no_files(capfd, tmp_path):
    """Audit M1-M3: exit 2, one line (MuJoCo's warnings not printed, even at the C level), no output folder."""
    cases = [(["--kp", "1e308"], "diverged at t = "), (["--kp", "1e12"], "diverged"),
             (["--kd", "1e308", "--controller", "pd"], "diverged"), (["--payload", "1e6"], "diverged"),
             (["--dt", "0.1", "--rate", "10"], "diverged"), (["--payload", "1e308"], "diverged at t = 0 s"),
             (["--duration", "1e308"], "more than 1e308 steps"), (["--dt", "1e-300", "--rate", "1e300"], "steps"),
             (["--dt", "1e-6", "--rate", "1e6"], "3e+06 steps"), (["--duration", "1e5"], "1e+08 steps"),
             (["--frames", "100000"], "--frames")]
    for args, words in cases:
        out_dir = tmp_path / "D"
        code = run(["simulate", "eq43", *args, "--out", str(out_dir)])
        out, err = capfd.readouterr()
        assert code == 2 and out == "", (args, code, out, err)
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("redkin: error: ") and words in lines[0], (args, err)
        assert list(tmp_path.iterdir()) == [], (args, list(tmp_path.iterdir()))


# -- redkin simulate FILE: a trajectory redkin track wrote ------------------------------------------------------

import pytest                                                                    # noqa: E402

import redkin                                                                    # noqa: E402
from redkin import paths                                                         # noqa: E402


@pytest.fixture(scope="module")
def track_files(tmp_path_factory):
    """q.csv of ``redkin track eq44 --retime --no-self-collision`` (every flag 1), of ``redkin track eq43`` (speed
    and acceleration flags 0) and a Trajectory.to_json file of the retimed eq. (44)."""
    d = tmp_path_factory.mktemp("tracks")
    assert run(["track", "eq44", "--retime", "--no-self-collision", "--no-animation", "--out", str(d / "ok")]) == 0
    assert run(["track", "eq43", "--no-animation", "--out", str(d / "bad")]) == 3
    tr = redkin.powercube().track(paths.eq44(), 0.01, "manipulability", self_collision=False, retime=True)
    assert tr.ok.all()
    tr.to_json(d / "eq44.json")
    return {"csv": d / "ok" / "q.csv", "bad": d / "bad" / "q.csv", "json": d / "eq44.json"}


def test_simulate_file(capsys, tmp_path, track_files):
    code, out, err = cli(capsys, "simulate", str(track_files["csv"]), "--duration", "0.5")
    assert code == 0, err
    assert out.startswith("q.csv, computed-torque: end-point error max") and "saturated 0, 0, 0, 0 s" in out
    out_dir = tmp_path / "S"
    code, out, err = cli(capsys, "simulate", str(track_files["json"]), "--duration", "0.5", "--frames", "2",
                         "--controller", "pd", "--gravity-comp", "--out", str(out_dir), "--json")
    assert code == 0, err
    rep = json.loads(out)
    assert rep["controller"] == "pd" and rep["duration"] == 0.5 and rep["error_max"] < 0.01
    assert [f.split("/")[-1] for f in rep["files"]] == ["sim.csv", "arm.xml", "tau.png", "tracking.png", "sim.gif"]
    for name in ("sim.csv", "arm.xml", "tau.png", "tracking.png", "sim.gif", "manifest.json"):
        assert (out_dir / name).stat().st_size > 0
    # the simulated reference is the file's own samples: the first simulated q is the file's first sample
    first = [float(x) for x in (out_dir / "sim.csv").read_text().splitlines()[1].split(",")[1:5]]
    q0 = redkin.Trajectory.from_json(track_files["json"]).q[0]
    assert max(abs(a - b) for a, b in zip(first, q0)) < 1e-9


def test_simulate_refuses_a_flagged_file_as_play_does(capfd, tmp_path, track_files):
    """Exit 2 and play's one line (the flags named, the first sample), no output folder."""
    bad = str(track_files["bad"])
    code = run(["simulate", bad, "--out", str(tmp_path / "S")])
    out, err = capfd.readouterr()
    assert code == 2 and out == "" and len(err.splitlines()) == 1 and "Traceback" not in err
    assert "ok_speed = 0" in err and "ok_accel = 0" in err and not (tmp_path / "S").exists()
    code = run(["play", bad, "--sim"])
    _, err_play = capfd.readouterr()
    assert code == 2 and err_play.replace("Q_CSV", "FILE") == err


def test_simulate_bad_files_exit_2_with_one_line_and_no_output(capfd, tmp_path, track_files):
    good = track_files["csv"].read_text()
    header, *rows = good.splitlines()
    cases = {"missing.csv": None, "folder": "dir", "empty.csv": "", "header.csv": "a,b\n1,2\n",
             "text.csv": header + "\n" + rows[0].replace(",", ",x", 1) + "\n",
             "flag2.csv": "\n".join([header] + [r[:-1] + "2" for r in rows[:3]]) + "\n",
             "garbage.json": "{not json", "other.json": '{"a": 1}', "list.json": "[1, 2]"}
    for name, text in cases.items():
        f = tmp_path / name
        if text == "dir":
            f.mkdir()
        elif text is not None:
            f.write_text(text)
        out_dir = tmp_path / "S"
        code = run(["simulate", str(f), "--out", str(out_dir)])
        out, err = capfd.readouterr()
        assert code == 2 and out == "", (name, code, out, err)
        assert len(err.splitlines()) == 1 and err.startswith("redkin: error: ") and "Traceback" not in err, (name, err)
        assert not out_dir.exists(), name
    code = run(["simulate", str(track_files["csv"]), "--torque-limits"])
    _, err = capfd.readouterr()
    assert code == 2 and "--torque-limits" in err and len(err.splitlines()) == 1


def test_simulate_robot_convention_file_as_play_reads_it(capsys, tmp_path, track_files):
    """A q.csv in the robot's joint convention (``to_csv(convention="robot")``: NAME, NAME.vel, NAME.acc columns)
    simulates exactly as the model-convention file with ``--convention robot`` (and with the header's default);
    ``redkin play``'s reader reads the same joints from it."""
    arm = redkin.powercube()
    robot = tmp_path / "robot.csv"
    redkin.Trajectory.from_csv(track_files["csv"], arm).to_csv(robot, convention="robot")
    assert ".vel [rad/s]" in robot.read_text().splitlines()[0]
    reps = []
    for f, extra in ((track_files["csv"], []), (robot, ["--convention", "robot"]), (robot, [])):
        code, out, err = cli(capsys, "simulate", str(f), "--duration", "0.3", "--json", *extra)
        assert code == 0, err
        reps.append(json.loads(out))
    for r in reps[1:]:
        assert r["error_max"] == reps[0]["error_max"] and r["peak_torque"] == reps[0]["peak_torque"]
        assert r["saturated_time"] == reps[0]["saturated_time"]
    # play's reader takes the same file (its NAME.vel columns skipped): the same times and joints
    from redkin.cli.play import read_q_csv
    (t0, q0, _), (t1, q1, _) = read_q_csv(track_files["csv"]), read_q_csv(robot)
    assert np.array_equal(t0, t1) and np.allclose(q0, q1, rtol=0, atol=1e-12)


def test_simulate_convention_bad_input_exits_2_with_one_line(capfd, tmp_path, track_files):
    named = tmp_path / "named.csv"                      # no q1..q4 columns: neither convention's header
    named.write_text(track_files["csv"].read_text().replace("q1 [rad]", "a1 [rad]", 1))
    for args in (["eq43", "--convention", "robot"], [str(track_files["json"]), "--convention", "robot"],
                 [str(named), "--convention", "robot"], [str(track_files["csv"]), "--convention", "urdf"]):
        code = run(["simulate", *args, "--duration", "0.1"])
        out, err = capfd.readouterr()
        assert code == 2 and out == "" and len(err.splitlines()) == 1 and "Traceback" not in err, (args, err)

"""CLI ``redkin track`` (issue 4); the trajectory report section is tested in tests/report."""
import json
import math

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.cli import run


def cli(capsys, *args):
    code = run(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_track_json_matches_the_api(capsys):
    code, out, err = cli(capsys, "track", "eq43", "--policy", "manipulability", "--dt", "0.02", "--json")
    assert code == 3 and len(err.splitlines()) == 1        # written, with eq. (43)'s speed excess: exit 3
    rep = json.loads(out)
    tr = redkin.powercube().track(paths.eq43(), dt=0.02, policy="manipulability")
    assert rep["samples"] == 151 and rep["policy"] == "manipulability" and rep["branch"] == [1, 1]
    assert rep["manipulability"]["mean"] == pytest.approx(tr.manipulability.mean(), rel=1e-12)
    assert rep["units"] == {"length": "m", "angle": "rad"} and rep["files"] == []


def test_track_text_prints_the_table(capsys):
    code, out, _ = cli(capsys, "track", "eq44", "--policy", "limits", "--branch", "+1,-1", "--dt", "0.05")
    assert code == 3                                       # eq. (44) also exceeds the joint speed limits
    assert "eq44: policy limits, branch (+1, -1)" in out and "peak|qd|" in out and "q4" in out


def test_track_constant_eps_in_degrees_and_negative_values(capsys):
    code, out, _ = cli(capsys, "track", "eq43", "--policy", "constant", "--eps", "-30", "--deg",
                       "--branch", "-1,+1", "--dt", "0.1", "--json")
    assert code == 3                                          # a constraint violated: exit 3, files kept
    rep = json.loads(out)
    assert rep["params"]["eps"] == pytest.approx(np.radians(-30))
    assert rep["branch"] == [-1, 1]


def test_track_lwa_reports_gaps(capsys):
    code, out, _ = cli(capsys, "track", "eq43", "--limits", "lwa", "--dt", "0.02")
    assert code == 3                                          # a constraint violated: exit 3, files kept
    assert "invalid 0.000-" in out and "q3 outside its limits" in out


def test_track_writes_csv_figures_and_animation(capsys, tmp_path):
    code, out, _ = cli(capsys, "track", "eq43", "--dt", "0.05", "--out", str(tmp_path))
    assert code == 3                                          # a constraint violated: exit 3, files kept
    for name in ("q.csv", "path_3d.png", "joints.png", "animation.gif"):
        assert (tmp_path / name).stat().st_size > 0, name
        assert f"wrote {tmp_path / name}" in out
    head = (tmp_path / "q.csv").read_text().splitlines()[0].split(",")
    assert head[:6] == ["t [s]", "q1 [rad]", "q2 [rad]", "q3 [rad]", "q4 [rad]", "eps [rad]"]     # units in the header
    A = np.genfromtxt(tmp_path / "q.csv", delimiter=",", skip_header=1)
    assert A.shape[0] == 61
    np.testing.assert_allclose(redkin.powercube().position(A[:, 1:5]), paths.eq43()(A[:, 0]), atol=1e-9)


def test_track_csv_path_in_cm(capsys, tmp_path):
    f = tmp_path / "p.csv"
    t = np.linspace(0, 1, 11)
    rows = "\n".join(f"{a},{40 + 0 * a},{10 * a},{30 + 0 * a}" for a in t)
    f.write_text("t,x,y,z\n" + rows + "\n")
    code, out, _ = cli(capsys, "track", str(f), "--unit", "cm", "--policy", "mid-range", "--dt", "0.1",
                       "--no-animation", "--out", str(tmp_path / "o"), "--json")
    assert code == 3                  # the preset's 0.8 rad/s^2 is exceeded where the motion starts: exit 3, files kept
    rep = json.loads(out)
    assert rep["path"] == "p" and rep["valid_fraction"] == 1.0
    A = np.genfromtxt(tmp_path / "o" / "q.csv", delimiter=",", skip_header=1)
    np.testing.assert_allclose(redkin.powercube().position(A[:, 1:5])[-1], [0.4, 0.1, 0.3], atol=1e-9)


@pytest.mark.parametrize("args, match", [
    (["--dt", "0"], "dt must be > 0"),
    (["--dt", "x"], "--dt must be a number"),
    (["--branch", "1,0"], "--branch"),
    (["--eps-rate", "-1"], "eps_rate"),
])
def test_track_bad_options_exit_2(capsys, args, match):
    code, out, err = cli(capsys, "track", "eq43", *args)
    assert code == 2 and out == ""
    assert err.startswith("redkin: error:") and match in err and len(err.strip().splitlines()) == 1


def test_track_bad_csv_names_the_line(capsys, tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0.1,0.3\n0.5,0.4,0.2,0.3\n")
    code, _, err = cli(capsys, "track", str(f))
    assert code == 2 and "line 4" in err and "strictly increasing" in err
    f.write_text("t,x,y,z\n0,0.4,0,0.3\n1,0.4,NaN,0.3\n")
    code, _, err = cli(capsys, "track", str(f))
    assert code == 2 and "line 3: column y" in err
    code, _, err = cli(capsys, "track", str(tmp_path / "missing.csv"))
    assert code == 2 and "no file" in err


def test_track_retime_prints_the_new_duration_and_writes_it(capsys, tmp_path):
    code, out, err = cli(capsys, "track", "eq43", "--dt", "0.02", "--retime", "--out", str(tmp_path / "r"),
                         "--no-animation")
    # exit 3, one line: eq. (43) self-collides where no eps avoids it (errata E44), retimed or not
    assert code == 3 and err.count("\n") == 1 and "self_collision" in err
    tr = redkin.track(redkin.powercube(), paths.eq43(), 0.02, "manipulability", retime=True)
    d = tr.params["retime"]["duration"]
    assert f"retimed: 3.000 s -> {d:.3f} s" in out and d > 3.0
    back = redkin.Trajectory.from_csv(tmp_path / "r" / "q.csv", redkin.powercube())
    assert np.array_equal(back.q, tr.q) and back.t[-1] == pytest.approx(d)
    code, out, _ = cli(capsys, "track", "eq43", "--dt", "0.02", "--retime", "--json")
    assert code == 3 and json.loads(out)["params"]["retime"]["duration"] == pytest.approx(d)


def test_track_retime_jerk_in_rad_or_deg_per_s3(capsys):
    """--jerk (with --retime): rad/s^3, deg/s^3 with --deg (the same timing; --eps-rate in deg/s too), slower
    than without."""
    got = []
    for args in (("--jerk", "2"), ("--jerk", repr(math.degrees(2.0)), "--eps-rate", repr(math.degrees(1.0)), "--deg")):
        code, out, err = cli(capsys, "track", "eq43", "--dt", "0.02", "--retime", *args, "--json")
        r = json.loads(out)["params"]["retime"]
        assert code == 3 and r["limits"]["jerk"] == pytest.approx([2.0] * 4, rel=1e-12)
        assert r["duration"] > r["jerk_free_duration"] and r["peak"]["jerk"] <= 1 + 1e-9
        got.append(r["duration"])
    assert got[0] == pytest.approx(got[1], rel=1e-9)
    for args, msg in ((("--jerk", "2"), "--jerk goes with --retime"),
                      (("--retime", "--jerk", "0"), "--jerk must be one positive value or 4"),
                      (("--retime", "--jerk", "1,2"), "--jerk must be one positive value or 4")):
        code, out, err = cli(capsys, "track", "eq43", "--dt", "0.05", *args)
        assert code == 2 and out == "" and err.count("\n") == 1 and msg in err, err


def test_track_retime_of_an_invalid_trajectory_exits_2(capsys):
    code, out, err = cli(capsys, "track", "eq43", "--dt", "0.05", "--retime", "--limits", "lwa")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and "every sample valid" in err

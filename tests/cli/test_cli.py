"""CLI: fk, ik, report, and the exit-2 one-line errors (issue 2)."""
import json
import subprocess
import sys

import numpy as np
import pytest

import redkin
from redkin.cli import run


def cli(capsys, *args):
    code = run(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_fk_json_matches_api(capsys):
    code, out, err = cli(capsys, "fk", "0.1", "-0.5", "1.2", "-0.3", "--json")
    assert code == 0 and err == ""
    obj = json.loads(out)
    arm = redkin.powercube()
    q = [0.1, -0.5, 1.2, -0.3]
    np.testing.assert_allclose(obj["position"], arm.position(q), atol=1e-15)
    np.testing.assert_allclose(obj["rotation"], arm.fk(q)[:3, :3], atol=1e-15)
    np.testing.assert_allclose(obj["joint_positions"]["D"], arm.position(q), atol=1e-15)
    assert obj["eps"] == pytest.approx(0.4)
    assert obj["units"] == {"length": "m", "angle": "rad"}
    assert set(obj) == {"q", "position", "rotation", "eps", "joint_positions", "manipulability", "units"}


def test_fk_units_and_degrees(capsys):
    _, out, _ = cli(capsys, "fk", "0", "30", "-60", "10", "--deg", "--unit", "cm", "--json")
    obj = json.loads(out)
    p = redkin.powercube().position(np.radians([0, 30, -60, 10])) * 100
    np.testing.assert_allclose(obj["position"], p, atol=1e-12)
    assert obj["eps"] == pytest.approx(-20.0)
    assert obj["units"] == {"length": "cm", "angle": "deg"}


def test_ik_json_every_branch(capsys):
    code, out, _ = cli(capsys, "ik", "45", "0", "35", "--eps", "-60", "--deg", "--unit", "cm", "--json")
    assert code == 0
    obj = json.loads(out)
    assert [(b["base"], b["elbow"]) for b in obj["branches"]] == list(redkin.BRANCHES)
    sols = redkin.powercube().ik_all([0.45, 0, 0.35], np.radians(-60))
    for b, ok, q in zip(obj["branches"], sols.ok, sols.q):
        assert b["ok"] == bool(ok)
        np.testing.assert_allclose(b["q"], np.degrees(q), atol=1e-9)
        assert b["reason"] == "ok"


def test_ik_invalid_branches_have_reasons(capsys):
    code, out, _ = cli(capsys, "ik", "0.45", "0", "0.35", "--eps", "-1.0", "--limits", "lwa", "--json")
    obj = json.loads(out)
    assert code == 0
    bad = [b for b in obj["branches"] if not b["ok"]]
    assert bad and all(b["q"] is None and "limits" in b["reason"] for b in bad)
    code, out, _ = cli(capsys, "ik", "5", "5", "5", "--eps", "0")
    assert code == 0 and out.count("out of reach") == 4


def test_ik_negative_numbers_are_arguments(capsys):
    code, out, _ = cli(capsys, "ik", "-0.3", "-0.2", "0.5", "--eps", "-0.7", "--json")
    assert code == 0
    obj = json.loads(out)
    assert obj["target"] == [-0.3, -0.2, 0.5]


@pytest.mark.parametrize("args, word", [
    (["ik", "45", "0", "x", "--eps", "1"], "Z must be a number"),
    (["ik", "0.3", "0", "0.3"], "--eps"),
    (["ik", "0.3", "0", "0.3", "--eps", "nan"], "finite"),
    (["fk", "1", "2", "3"], "4 values"),
    (["fk", "1", "2", "3", "inf"], "finite"),
    (["fk", "0", "0", "0", "0", "--unit", "km"], "km"),
    (["nosuch"], "nosuch"),
])
def test_bad_input_exits_2_with_one_line(capsys, args, word):
    code, out, err = cli(capsys, *args)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("redkin: error:") and word in lines[0]


def test_console_script_exit_status():
    """The installed entry point (python -m redkin) exits 2 on bad input, 0 on good, no traceback."""
    bad = subprocess.run([sys.executable, "-m", "redkin", "fk", "a", "0", "0", "0"], capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
    good = subprocess.run([sys.executable, "-m", "redkin", "fk", "0", "0", "0", "0"], capture_output=True, text=True)
    assert good.returncode == 0 and "0.8" in good.stdout


def test_report_command_writes_the_page_for_the_chosen_preset(capsys, tmp_path, monkeypatch):
    """``redkin report --out DIR --limits lwa`` runs every section on the LWA arm and prints the page's path."""
    seen = []

    def section(arm, out, progress):
        seen.append((arm, out))
        return "Only section", "<p>ok</p>"
    monkeypatch.setattr("redkin.report.build.SECTIONS", [section])
    code, out, err = cli(capsys, "report", "--out", str(tmp_path / "r"), "--limits", "lwa", "--quiet")
    assert code == 0 and err == "" and out.strip() == str(tmp_path / "r" / "report.html")
    assert len(seen) == 1 and seen[0][0] == redkin.powercube("lwa")
    assert seen[0][1].parent == tmp_path and seen[0][1] != tmp_path / "r"   # built in a staging folder, then swapped
    assert "Only section" in (tmp_path / "r" / "report.html").read_text(encoding="utf-8")


@pytest.mark.parametrize("args", [
    ["range", "45", "0", "35", "--unit", "cm", "--plot", "/nonexistent/dir/x.png"],
    ["track", "eq43", "--out", "/proc/redkin-x", "--no-animation"],
    ["report", "--out", "/proc/redkin-x", "--quiet"],
])
def test_write_errors_exit_2_with_one_line(capsys, args):
    code, out, err = cli(capsys, *args)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "redkin: error:" in err


def test_plot_needs_an_image_suffix(capsys):
    code, _, err = cli(capsys, "range", "0.45", "0", "0.35", "--plot", "/tmp/no_suffix")
    assert code == 2 and ".png" in err


def test_no_command_prints_help(capsys):
    code, out, _ = cli(capsys)
    assert code == 0 and "Commands:" in out and "track" in out


def test_tiny_dt_is_refused_not_oom(capsys):
    code, _, err = cli(capsys, "track", "eq43", "--dt", "1e-9")
    assert code == 2 and "samples" in err


def test_non_utf8_csv_names_the_file(capsys, tmp_path):
    f = tmp_path / "bad.csv"
    f.write_bytes(b"t,x,y,z\n0,\xff,0,0\n")
    code, _, err = cli(capsys, "track", str(f))
    assert code == 2 and "bad.csv" in err and "UTF-8" in err


def test_track_csv_in_cm(capsys, tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("t,x,y,z\n0,40,0,30\n1,40,10,30\n")
    code, out, _ = cli(capsys, "track", str(f), "--unit", "cm", "--dt", "0.5", "--json")
    obj = json.loads(out)
    assert code == 0 and obj["valid_fraction"] == 1.0 and obj["units"]["length"] == "m"


def test_default_hints_respect_limits():
    """On the base axis q1 is free: the default hint is 0 clipped into q1's limits, so the branch stays valid."""
    arm = redkin.Arm(0.3, (0.3, 0.3, 0.2), [(2.0, 3.0)] + [(-3.1, 3.1)] * 3)
    sols = arm.ik_all([0.0, 0.0, 0.6], 1.0)
    assert sols.ok[0] and sols.q[0, 0] == 2.0
    assert arm.redundant_range([0.0, 0.0, 0.6]).measure()[0] > 6.0


def test_near_singular_steps_are_counted_not_hidden():
    import math
    tr = redkin.powercube().track(redkin.paths.eq44(), 0.01, "constant", eps=math.radians(-30))
    c = tr.report()["continuity"]
    assert c["near_singular_steps"] > 0 and c["near_singular_max_step"] > 0.3
    assert "next to a singularity" in tr.summary()

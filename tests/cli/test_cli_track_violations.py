"""CLI: ``redkin track`` exits 3 with one line when the trajectory it wrote violates a constraint (issue 21)."""
import csv
import json

import pytest

from redkin.cli import run

SCENE = {"obstacles": [{"type": "sphere", "center": [-0.0015, 0.0195, 0.3703], "radius": 0.04}]}
PATH = "t,x,y,z\n0,0.45,-0.10,0.35\n1,0.45,0.00,0.40\n2,0.45,0.10,0.35\n"


def _rows(f):
    with open(f, newline="") as fh:
        return list(csv.DictReader(fh))


def test_unavoidable_sphere_exits_3_with_ok_0_rows(capsys, tmp_path):
    """The issue's example: a sphere at the shoulder that no eps avoids."""
    (tmp_path / "s.json").write_text(json.dumps(SCENE))
    (tmp_path / "p.csv").write_text(PATH)
    out = tmp_path / "o"
    code = run(["track", str(tmp_path / "p.csv"), "--limits", "lwa", "--policy", "clearance", "--obstacles",
                str(tmp_path / "s.json"), "--margin", "0.01", "--dt", "0.01", "--out", str(out), "--no-animation"])
    text, err = capsys.readouterr()
    assert code == 3
    assert len(err.splitlines()) == 1 and err.startswith("redkin: track: 201 of 201 samples violate a constraint")
    assert "collision 201" in err and "files kept" in err
    rows = _rows(out / "q.csv")
    assert len(rows) == 201 and all(r["ok"] == "0" and r["ok_collision"] == "0" for r in rows)
    assert all(r["ok_limits"] == "1" for r in rows)                   # the configurations themselves exist
    assert {"ok_speed", "ok_accel", "ok_self_collision"} <= set(rows[0])   # the lwa preset's 0.8 rad/s^2: checked
    man = json.loads((out / "manifest.json").read_text())
    assert man["trajectory"]["ok"] is False and man["trajectory"]["violating_samples"]["collision"] == 201
    assert "collision: column O-A / obstacle 0 (sphere)" in text


def test_eq43_speed_excess_exits_3(capsys, tmp_path):
    code = run(["track", "eq43", "--dt", "0.02", "--json"])
    out, err = capsys.readouterr()
    assert code == 3 and len(err.splitlines()) == 1 and "speed" in err
    rep = json.loads(out)
    assert rep["constraints"]["ok"] is False
    speed = [v for v in rep["constraints"]["violations"] if v["kind"] == "speed"]
    assert speed and speed[0]["where"] == "q1" and speed[0]["worst"] > speed[0]["limit"] == 2.0


def test_a_trajectory_meeting_everything_exits_0(capsys, tmp_path):
    (tmp_path / "p.csv").write_text("t,x,y,z\n0,0.45,-0.05,0.35\n2,0.45,0.05,0.35\n")
    code = run(["track", str(tmp_path / "p.csv"), "--dt", "0.05", "--out", str(tmp_path / "o"), "--no-animation"])
    _, err = capsys.readouterr()
    assert code == 0 and err == ""
    rows = _rows(tmp_path / "o" / "q.csv")
    assert all(r["ok"] == "1" for r in rows)
    assert json.loads((tmp_path / "o" / "manifest.json").read_text())["trajectory"]["ok"] is True


def test_the_summary_says_which_constraint_emptied_which_samples(capsys, tmp_path):
    """Issue 22: the unavoidable sphere empties every sample's set by "obstacles"; the text and the JSON say so."""
    (tmp_path / "s.json").write_text(json.dumps(SCENE))
    (tmp_path / "p.csv").write_text(PATH)
    args = ["track", str(tmp_path / "p.csv"), "--limits", "lwa", "--policy", "clearance", "--obstacles",
            str(tmp_path / "s.json"), "--margin", "0.01", "--dt", "0.01"]
    assert run(args) == 3
    text, _ = capsys.readouterr()
    line = next(x for x in text.splitlines() if x.startswith("no eps meets every constraint"))
    assert "obstacles 201 (t 0-2 s)" in line
    assert run(args + ["--json"]) == 3
    rep = json.loads(capsys.readouterr().out)
    assert rep["constraints"]["emptied"]["obstacles"] == 201

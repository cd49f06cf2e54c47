"""Trajectory files (issue 9): pickle, CSV with units in the header and clean times (round trip to the precision
written), JSON (exact round trip), atomic writes; the built-in paths are picklable values."""
from __future__ import annotations

import io
import json
import math
import pickle

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.planning import Maximize, Recorded, Trajectory, joint_move, track

ARRAYS = ("t", "p", "q", "eps", "qd", "qdd", "ok", "status", "manipulability")


def _cases(arms, eq_paths):
    lwa = arms["lwa"]
    yield "manip-lwa", track(lwa, eq_paths["eq43"], 0.05, "manipulability")            # with invalid spans
    yield "limits", track(arms["2.2"], eq_paths["eq44"], 0.05, "limits", prefer=(3.0, 0.2))
    yield "constant-drawn", track(arms["paper"], eq_paths["eq43"], 0.05, "constant", seed=4)
    yield "mid-range", track(arms["paper"], paths.circle([0.4, 0, 0.3], 0.1, 2.0), 0.05, "mid-range")
    yield "random", track(arms["2.2"], eq_paths["eq43"], 0.05, "random-per-sample", seed=1)
    yield "inf-rate", track(arms["paper"], eq_paths["eq44"], 0.05, "manipulability", eps_rate=math.inf)
    yield "timed-line", track(lwa, paths.line([0.3, 0.1, 0.4], [0.35, -0.1, 0.3], profile="trapezoid",
                                               max_speed=0.1, max_accel=0.2), 0.03, "limits", branch="auto")
    yield "waypoints", track(arms["paper"], paths.waypoints([[0.4, 0, 0.3], [0.4, 0.2, 0.3], [0.3, 0.2, 0.4]],
                                                            duration=2.0, smooth=True), 0.05)
    yield "joint-move", joint_move(lwa, [0.2, 0.5, -1.0, 0.2], [-0.6, 1.1, -1.5, 0.9], max_accel=3.0)
    yield "start", track(arms["paper"], paths.line([0.35, 0.1, 0.35], [0.3, -0.15, 0.45], 1.0), 0.05,
                         start=[0.3, 0.4, 1.0, -0.4])


@pytest.fixture(scope="module")
def cases():
    arms = {"paper": redkin.powercube(), "lwa": redkin.powercube("lwa"),
            "2.2": redkin.powercube().with_limits([(-math.pi, math.pi)] + [(-2.2, 2.2)] * 3, name="powercube-2.2")}
    return dict(_cases(arms, {"eq43": paths.eq43(), "eq44": paths.eq44()}))


NAMES = ["manip-lwa", "limits", "constant-drawn", "mid-range", "random", "inf-rate", "timed-line", "waypoints",
         "joint-move", "start"]


@pytest.mark.parametrize("name", NAMES)
def test_pickle_round_trip_is_equal(cases, name):
    tr = cases[name]
    back = pickle.loads(pickle.dumps(tr))
    assert back == tr and back.path == tr.path and back.report() == tr.report()
    np.testing.assert_array_equal(back.path(tr.t), tr.path(tr.t))


@pytest.mark.parametrize("name", NAMES)
def test_json_round_trip_is_exact(cases, name, tmp_path):
    tr = cases[name]
    text = tr.to_json()
    json.loads(text, parse_constant=lambda c: pytest.fail(f"not strict JSON: {c}"))
    back = Trajectory.from_json(text, tr.arm)
    assert back == tr                                         # every array bit for bit, arm, path, policy, params
    assert back.report() == tr.report() and back.summary() == tr.summary()
    tr.to_json(tmp_path / "t.json")
    assert Trajectory.from_json(tmp_path / "t.json", tr.arm) == tr
    plain = Trajectory.from_json(text)                        # without the arm: an ArmModel of the same numbers
    assert type(plain.arm) is redkin.ArmModel and plain.arm.links == tr.arm.links
    for k in ARRAYS:
        np.testing.assert_array_equal(getattr(plain, k), getattr(tr, k))


def test_json_of_a_user_function_keeps_what_it_can(arms):
    arm = arms["paper"]
    fn = lambda t: np.stack([0.4 + 0 * t, 0.1 * t, 0.3 + 0 * t], -1)  # noqa: E731
    tr = track(arm, fn, 0.1, lambda arm, q: -q[..., 3] ** 2, duration=1.0)
    assert isinstance(tr.policy, Maximize)
    back = Trajectory.from_json(tr.to_json(), arm)
    for k in ARRAYS:
        np.testing.assert_array_equal(getattr(back, k), getattr(tr, k))
    assert isinstance(back.policy, Recorded) and back.policy.name == tr.policy.name
    assert back.policy.eps_rate == tr.policy.eps_rate and back.report()["policy"] == tr.report()["policy"]
    np.testing.assert_allclose(back.path(tr.t), tr.p, atol=1e-15)          # the path as its samples
    with pytest.raises(ValueError, match="file's arm"):
        Trajectory.from_json(tr.to_json(), arms["lwa"])
    with pytest.raises(ValueError, match="not a trajectory"):
        Trajectory.from_json('{"a": 1}')


@pytest.mark.parametrize("name", NAMES)
def test_csv_round_trip_to_the_precision_written(cases, name, tmp_path):
    """Radians: every value bit for bit (repr), the times as rounded to the dt grid's decimals."""
    tr = cases[name]
    f = tmp_path / "q.csv"
    tr.to_csv(f, columns=["t", "p", "q", "eps", "qd", "qdd", "manipulability", "ok", "status"])
    back = Trajectory.from_csv(f, tr.arm)
    for k in ARRAYS[1:]:
        np.testing.assert_array_equal(getattr(back, k), getattr(tr, k), err_msg=k)
    np.testing.assert_allclose(back.t, tr.t, rtol=0, atol=1e-12)
    assert back.branch == tr.branch and back.policy == Recorded("csv") and back.path.name == "q"
    d = tmp_path / "deg.csv"
    tr.to_csv(d, unit="deg")
    deg = Trajectory.from_csv(d, tr.arm)
    for k in ("q", "eps", "qd", "qdd"):
        np.testing.assert_allclose(getattr(deg, k), getattr(tr, k), rtol=4e-16, atol=1e-15, err_msg=k)
    np.testing.assert_array_equal(deg.valid, tr.valid)


def test_csv_header_has_units_and_clean_times(cases):
    tr = cases["manip-lwa"]                                   # dt = 0.05: 0.15000000000000002 in t
    assert repr(float(tr.t[3])) == "0.15000000000000002"
    buf = io.StringIO()
    tr.to_csv(buf)
    lines = buf.getvalue().splitlines()
    assert lines[0].split(",")[:15] == ("t [s],q1 [rad],q2 [rad],q3 [rad],q4 [rad],eps [rad],qd1 [rad/s],"
                                        "qd2 [rad/s],qd3 [rad/s],qd4 [rad/s],qdd1 [rad/s^2],qdd2 [rad/s^2],"
                                        "qdd3 [rad/s^2],qdd4 [rad/s^2],ok").split(",")
    assert all(c.startswith("ok_") for c in lines[0].split(",")[15:])      # one flag per constraint checked
    assert [ln.split(",")[0] for ln in lines[1:6]] == ["0.0", "0.05", "0.1", "0.15", "0.2"]
    assert lines[-1].split(",")[0] == "3.0"
    col = lines[0].split(",").index("ok_limits")
    bad = [ln for ln in lines[1:] if ln.split(",")[col] == "0"]
    assert bad and all(",nan," in ln and ln.split(",")[14] == "0" for ln in bad)   # invalid: ok = 0, nan angles
    buf = io.StringIO()
    tr.to_csv(buf, unit="deg", columns=("t", "q2", "qd"), digits=6)
    head, first = buf.getvalue().splitlines()[:2]
    assert head == "t [s],q2 [deg],qd1 [deg/s],qd2 [deg/s],qd3 [deg/s],qd4 [deg/s]"
    assert first.split(",")[1] == f"{math.degrees(tr.q[0, 1]):.6g}"
    uneven = track(redkin.powercube(), paths.eq43(duration=2.995), 0.01, "constant", eps=-0.5)
    b2 = io.StringIO()
    uneven.to_csv(b2, columns=["t"])
    assert b2.getvalue().splitlines()[-2:] == ["2.99", "2.995"]


def test_csv_columns_and_bad_options(cases):
    tr = cases["constant-drawn"]
    with pytest.raises(ValueError, match="unknown column"):
        tr.to_csv(io.StringIO(), columns=["t", "speed"])
    with pytest.raises(ValueError, match="unit"):
        tr.to_csv(io.StringIO(), unit="grad")
    with pytest.raises(ValueError, match="digits"):
        tr.to_csv(io.StringIO(), digits=0)


def test_csv_from_a_minimal_file_derives_the_rest():
    arm = redkin.powercube()
    tr = track(arm, paths.eq43(), 0.05, "constant", eps=-0.5)
    buf = io.StringIO()
    tr.to_csv(buf, columns=["t", "q"])
    back = Trajectory.from_csv(io.StringIO(buf.getvalue()), arm)
    np.testing.assert_array_equal(back.q, tr.q)
    np.testing.assert_allclose(back.eps, tr.eps, atol=1e-12)
    np.testing.assert_allclose(back.qd, tr.qd, atol=1e-9)
    np.testing.assert_allclose(back.p, tr.p, atol=1e-12)
    assert back.valid.all() and back.dt == 0.05
    old = "t,q1,q2,q3,q4\n0,0,0.5,-1,0.2\n0.1,0,0.5,-1,0.2\n"                 # the former header: SI
    np.testing.assert_array_equal(Trajectory.from_csv(io.StringIO(old), arm).q[1], [0, 0.5, -1, 0.2])
    with pytest.raises(ValueError, match="no column 'q3'"):
        Trajectory.from_csv(io.StringIO("t,q1,q2\n0,0,0\n"), arm)
    with pytest.raises(ValueError, match="row 3"):
        Trajectory.from_csv(io.StringIO("t,q1,q2,q3,q4\n0,0,0,0,0\n0.1,0,x,0,0\n"), arm)
    with pytest.raises(ValueError, match="neither rad nor deg"):
        Trajectory.from_csv(io.StringIO("t [s],q1 [grad],q2,q3,q4\n0,0,0,0,0\n"), arm)


def test_csv_is_written_atomically(cases, tmp_path, monkeypatch):
    tr = cases["constant-drawn"]
    f = tmp_path / "q.csv"
    f.write_text("old")
    monkeypatch.setattr(Trajectory, "_csv_columns", lambda *a: (_ for _ in ()).throw(RuntimeError("disk full")))
    with pytest.raises(RuntimeError):
        tr.to_csv(f)
    assert f.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["q.csv"]
    monkeypatch.undo()
    tr.to_csv(f)
    assert f.read_text().startswith("t [s],") and sorted(p.name for p in tmp_path.iterdir()) == ["q.csv"]


@pytest.mark.parametrize("make", [paths.eq43, paths.eq44, lambda: paths.line([0.4, 0, 0.3], [0.4, 0.2, 0.3], 2.0),
                                  lambda: paths.circle([0.4, 0, 0.3], 0.1, 4.0, normal=(1, 1, 0), turns=2),
                                  lambda: paths.waypoints([[0.4, 0, 0.3], [0.4, 0.2, 0.3]], duration=1.0),
                                  lambda: paths.waypoints([[0.4, 0, 0.3], [0.4, 0.2, 0.3]], duration=1.0, smooth=True),
                                  lambda: paths.line([0.4, 0, 0.3], [0.4, 0.2, 0.3], profile="quintic", max_speed=0.2),
                                  lambda: paths.from_csv(io.StringIO("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0.1,0.3\n"))])
def test_built_in_paths_are_picklable_values(make):
    p = make()
    q = pickle.loads(pickle.dumps(p))
    t = np.linspace(p.start, p.end, 11)
    assert q == p and hash(q) == hash(p) and make() == p
    np.testing.assert_array_equal(q(t), p(t))

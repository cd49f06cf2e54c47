"""The Trajectory value: immutable, equal by value (NaN equal to NaN), CSV out."""
from __future__ import annotations

import copy
import dataclasses
import io

import numpy as np
import pytest

from redkin.planning import Constant, Manipulability, Trajectory, track


def _fields(tr, **change):
    kw = {f.name: getattr(tr, f.name) for f in dataclasses.fields(tr)}
    kw.update(change)
    return kw


def test_equal_by_value_with_nan(arms, eq_paths):
    a = track(arms["lwa"], eq_paths["eq43"], 0.05, "manipulability")
    b = track(arms["lwa"], eq_paths["eq43"], 0.05, Manipulability())
    assert np.isnan(a.q).any()                              # invalid samples: NaN compares equal to NaN
    assert a == b and hash(a) == hash(b) and a is not b
    assert Trajectory(**_fields(a)) == a


@pytest.mark.parametrize("change", [
    lambda tr: dict(q=np.where(np.isnan(tr.q), np.nan, tr.q + 1e-15)),
    lambda tr: dict(valid=~tr.valid), lambda tr: dict(jumps=(3,)), lambda tr: dict(branch=(1, -1)),
    lambda tr: dict(policy=Manipulability(eps_rate=0.5)), lambda tr: dict(info={"eps_rate": 2.0}),
    lambda tr: dict(dt=0.1), lambda tr: dict(arm=tr.arm.with_limits([(-3, 3)] * 4)),
    lambda tr: dict(status=tr.status.astype(np.int64)),
])
def test_any_difference_makes_it_unequal(arms, eq_paths, change):
    a = track(arms["lwa"], eq_paths["eq43"], 0.05, "manipulability")
    assert Trajectory(**_fields(a, **change(a))) != a


def test_the_path_is_compared_by_value_and_a_callable_by_identity(arms):
    """Built-in paths are values (issue 9: picklable, written to JSON); a user's callable is compared by identity."""
    from redkin import paths
    assert track(arms["paper"], paths.eq43(), 0.1, "constant", eps=-0.5) == \
        track(arms["paper"], paths.eq43(), 0.1, "constant", eps=-0.5)
    assert track(arms["paper"], paths.eq43(), 0.1, "constant", eps=-0.5) != \
        track(arms["paper"], paths.eq43(period=3.5), 0.1, "constant", eps=-0.5)
    fn = lambda t: np.stack([0.4 + 0 * t, 0.1 * t, 0.3 + 0 * t], -1)  # noqa: E731
    same = paths.from_callable(fn, 1.0)
    assert track(arms["paper"], same, 0.1, "constant", eps=-0.5) == \
        track(arms["paper"], same, 0.1, "constant", eps=-0.5)
    assert track(arms["paper"], same, 0.1, "constant", eps=-0.5) != \
        track(arms["paper"], paths.from_callable(lambda t: fn(t), 1.0, name="fn"), 0.1, "constant", eps=-0.5)


def test_nothing_can_change_it(arms, eq_paths):
    tr = track(arms["2.2"], eq_paths["eq43"], 0.05, "constant", eps=2.5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        tr.q = tr.q.copy()
    for name in ("t", "p", "q", "eps", "qd", "qdd", "ok", "status", "manipulability"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(tr, name)[0] = 0
    with pytest.raises(TypeError):
        tr.params["eps"] = 0.0
    assert copy.deepcopy(tr) is tr and copy.copy(tr) is tr


def _line(t):
    return np.stack([0.4 + 0 * t, 0.1 * t, 0.3 + 0 * t], -1)


def test_it_pickles_when_its_path_does(arms):
    import pickle

    from redkin import paths
    tr = track(arms["lwa"], paths.from_callable(_line, 1.0), 0.1, "limits")
    back = pickle.loads(pickle.dumps(tr))
    assert back.policy == tr.policy and back.params == tr.params and back.report() == tr.report()
    assert all(np.array_equal(getattr(back, k), getattr(tr, k), equal_nan=True) for k in ("q", "eps", "ok"))
    assert not back.q.flags.writeable


def test_it_does_not_alias_the_arrays_it_is_built_from(arms, eq_paths):
    tr = track(arms["2.2"], eq_paths["eq43"], 0.05, "constant", eps=2.5)
    q = np.array(tr.q)
    params = dict(tr.params)
    other = Trajectory(**_fields(tr, q=q, info=params))
    q[:] = 0.0
    params["eps"] = 0.0
    assert other == tr and q.flags.writeable


def test_report_is_derived_and_fresh_each_time(arms, eq_paths):
    tr = track(arms["2.2"], eq_paths["eq43"], 0.05, "limits")
    twin = track(arms["2.2"], eq_paths["eq43"], 0.05, "limits")
    rep = tr.report()
    rep["max_step"][0] = 99.0
    rep["params"]["eps_rate"] = 99.0
    assert tr.report() != rep and tr.report() == twin.report()
    assert tr == twin and str(tr) == tr.summary() == twin.summary()


def test_policy_must_be_a_policy_object(arms, eq_paths):
    tr = track(arms["paper"], eq_paths["eq43"], 0.1, Constant(eps=-0.5))
    with pytest.raises(TypeError, match="Policy"):
        Trajectory(**_fields(tr, policy="constant"))


def test_repr(run):
    tr = run("2.2", "eq43", "limits")
    assert repr(tr) == "Trajectory('eq43', policy='limits', branch=(+1, +1), samples=301, dt=0.01 s, valid=301/301, ok=0/301)"


def test_to_csv_round_trip(tmp_path, run):
    tr = run("lwa", "eq43", "manipulability")
    f = tmp_path / "q.csv"
    tr.to_csv(f)
    head = f.read_text().splitlines()[0]
    assert head.split(",")[:15] == ("t [s],q1 [rad],q2 [rad],q3 [rad],q4 [rad],eps [rad],qd1 [rad/s],qd2 [rad/s],"
                                    "qd3 [rad/s],qd4 [rad/s],qdd1 [rad/s^2],qdd2 [rad/s^2],qdd3 [rad/s^2],"
                                    "qdd4 [rad/s^2],ok").split(",")
    assert all(c.startswith("ok_") for c in head.split(",")[15:])          # one flag per constraint checked
    A = np.genfromtxt(f, delimiter=",", skip_header=1)
    np.testing.assert_allclose(A[:, 0], tr.t, rtol=0, atol=1e-15)       # rounded to the dt grid's decimals
    np.testing.assert_array_equal(A[:, 1:5], tr.q)
    np.testing.assert_array_equal(A[:, 5], tr.eps)
    np.testing.assert_array_equal(A[:, 6:10], tr.qd)
    np.testing.assert_array_equal(A[:, 10:14], tr.qdd)
    np.testing.assert_array_equal(A[:, 14].astype(bool), tr.ok)             # ok: every constraint
    np.testing.assert_array_equal(A[:, 15].astype(bool), tr.valid)          # ok_limits: a valid configuration
    buf = io.StringIO()
    tr.to_csv(buf, velocities=False)
    assert buf.getvalue().splitlines()[0].startswith("t [s],q1 [rad],q2 [rad],q3 [rad],q4 [rad],eps [rad],ok,ok_limits")


def test_track_info_is_frozen_and_the_files_keep_their_params(arms, eq_paths):
    """Issue 19: TrackInfo instead of a free params dict; the JSON's "params" are its to_dict(), old files read."""
    import json

    from redkin.planning.trajectory import TrackInfo
    tr = track(arms["lwa"], eq_paths["eq43"], 0.05, "constant", branch="auto", eps=-0.5)
    assert tr.info.branch_choice["feasible_samples"] == [41, 18, 41, 6] and tr.info.values == {"eps": -0.5}
    assert tr.info.eps_rate == 1.0 and tr.info.start is None and tr.info.torque is None
    doc = json.loads(tr.to_json())
    assert set(doc["params"]["$dict"]) == {"eps_rate", "grid_step", "smooth", "branch_choice", "eps",
                                             "self_collision", "emptied"}
    assert set(tr.info.emptied) == {"limits"} and not tr.valid[tr.info.emptied["limits"]].any()   # out of reach
    assert dict(tr.params) == tr.info.to_dict() and TrackInfo.from_dict(tr.info.to_dict()) == tr.info
    with pytest.raises(dataclasses.FrozenInstanceError):
        tr.info.margin = 1.0
    with pytest.raises(TypeError):
        Trajectory(tr.t, tr.p, tr.q)                                         # by keyword only
    old = TrackInfo.from_dict({"eps_rate": 1.0, "torque_limits": {"ok": True}, "unavoidable": [3, 4], "drift_max": 0.1})
    assert old.torque == {"ok": True} and old.unavoidable == (3, 4) and old.values == {"drift_max": 0.1}
    assert old.to_dict() == {"eps_rate": 1.0, "torque_limits": {"ok": True}, "unavoidable": [3, 4], "drift_max": 0.1}

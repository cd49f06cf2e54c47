"""Every violation travels with the trajectory: flags, violations(), the files' ok columns (issue 21)."""
import io
import math

import numpy as np
import pytest

from redkin import Scene, Sphere, Trajectory, paths, powercube
from redkin.obstacles import self_clearance
from redkin.planning.violations import KINDS, checked, flags, violations


def _paper():
    """The paper's arm without main's preset acceleration limits (0.8 rad/s^2): the kinds these tests count."""
    return powercube().with_limits(accel_limits=np.full(4, np.inf))


def _csv(tr, **kw):
    buf = io.StringIO()
    tr.to_csv(buf, **kw)
    return buf.getvalue()


def test_speed_excess_is_flagged_against_an_independent_check():
    arm = _paper()
    tr = arm.track(paths.eq43(), 0.02, "constant", eps=-0.5)
    over = np.any(np.abs(tr.qd) > np.asarray(arm.speed_limits), axis=1) & tr.valid
    assert over.any()
    assert np.array_equal(~tr.flags["speed"], over)
    v = [x for x in tr.violations() if x.kind == "speed"]
    assert sum(x.samples for x in v) == int(over.sum())
    worst = max(x.worst for x in v)
    assert worst == pytest.approx(float(np.nanmax(np.abs(tr.qd[:, 0]))), rel=0, abs=1e-12)
    assert not tr.ok[over].any()


def test_accel_is_checked_only_against_finite_limits():
    arm = _paper()
    tr = arm.track(paths.eq43(), 0.05, "manipulability")
    assert "accel" not in checked(tr)                                   # default inf: nothing flagged
    lim = np.full(4, 5.0)
    tight = arm.with_limits(accel_limits=lim)
    tr2 = tight.track(paths.eq43(), 0.05, "manipulability")
    assert "accel" in checked(tr2)
    ref = np.any(np.abs(tr2.qdd) > lim, axis=1) & tr2.valid
    assert ref.any() and np.array_equal(~tr2.flags["accel"], ref)
    assert "ok_accel" in _csv(tr2).splitlines()[0]


def test_self_collision_flags_match_the_clearance():
    arm = _paper()
    tr = arm.track(paths.eq43(), 0.02, "constant", eps=-0.5)           # a given eps is kept: it collides
    c = self_clearance(arm, tr.q)
    assert np.array_equal(~tr.flags["self_collision"], c < 0)
    assert (c < 0).any()
    names = {v.where for v in tr.violations() if v.kind == "self_collision"}
    assert "link C-D (l4) / link A-B (l2)" in names
    off = arm.track(paths.eq43(), 0.02, "constant", eps=-0.5, self_collision=False)
    assert "self_collision" not in off.flags


def test_collision_and_margin():
    arm = _paper()
    scene = Scene([Sphere((0.0, 0.3, 0.2), 0.06)])
    tr = arm.track(paths.eq43(), 0.05, "constant", eps=1.5, obstacles=scene, margin=0.02)
    c = tr.clearance
    assert np.array_equal(~tr.flags["collision"], np.nan_to_num(c, nan=np.inf) < 0.02)
    for v in tr.violations():
        if v.kind == "collision":
            assert v.limit == 0.02 and v.worst < 0.02


def test_files_carry_every_flag_and_read_back():
    arm = _paper()
    tr = arm.track(paths.eq43(), 0.05, "constant", eps=-0.5)
    text = _csv(tr)
    head = text.splitlines()[0].split(",")
    assert head[-4:] == ["ok", "ok_limits", "ok_speed", "ok_self_collision"]
    rows = [r.split(",") for r in text.splitlines()[1:]]
    assert [int(r[-4]) for r in rows] == tr.ok.astype(int).tolist()
    back = Trajectory.from_csv(io.StringIO(text), arm)
    assert np.array_equal(back.q, tr.q)                                  # ok = 0 rows keep their q
    assert np.array_equal(back.ok, tr.ok) and np.array_equal(back.valid, tr.valid)
    assert np.array_equal(tr.meets, tr.ok) and not tr.ok.any() and tr.valid.all()   # meets: the former name
    # an old file with only ok (then: a valid configuration) still reads
    old = "\n".join(",".join(r[:-4] + [r[-3]]) for r in [head[:-3]] + rows) + "\n"
    assert Trajectory.from_csv(io.StringIO(old), arm).valid.all()
    j = tr.to_json()
    assert Trajectory.from_json(j, arm) == tr
    import json
    doc = json.loads(j)
    assert doc["ok"] == tr.ok.astype(int).tolist() and set(doc["flags"]) == {"ok_limits", "ok_speed",
                                                                                 "ok_self_collision"}


def test_kinds_order_and_limits_runs():
    arm = powercube("lwa")
    tr = arm.track(paths.eq43(), 0.05, "constant", eps=1.0)
    assert list(tr.flags) == [k for k in KINDS if k in tr.flags]
    lim = [v for v in violations(tr) if v.kind == "limits"]
    assert sum(v.samples for v in lim) == int((~tr.valid).sum()) > 0 and all(math.isnan(v.worst) for v in lim)
    assert np.array_equal(flags(tr)["limits"], tr.valid)

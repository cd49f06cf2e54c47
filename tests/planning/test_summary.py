"""The report dict and text table of a trajectory (redkin.planning.summary)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

import redkin

from redkin.kinematics.inverse import Status
from redkin.planning import summary, track


def test_report_keys_and_json(run):
    tr = run("2.2", "eq43", "limits")
    rep = tr.report()
    assert list(rep) == ["path", "policy", "branch", "dt", "samples", "duration", "valid_fraction", "invalid_spans",
                         "jumps", "max_step", "peak_speed", "peak_accel", "speed_limit", "speed_exceeded",
                         "accel_limit", "accel_exceeded", "min_margin", "margin_min", "manipulability", "eps", "continuity", "torque", "params"]
    assert rep["policy"] == "limits" and rep["path"] == "eq43" and rep["branch"] == [1, 1]
    assert rep["min_margin"][0] is None and rep["min_margin"][1] > 0
    json.dumps(rep)
    assert summary.report(tr) == rep
    assert "joint" in str(tr) and "q4" in tr.summary()


def test_report_numbers_from_the_arrays(run):
    tr = run("paper", "eq44", "manipulability")
    rep = tr.report()
    assert rep["peak_accel"][1] == pytest.approx(np.max(np.abs(tr.qdd[:, 1])))
    assert rep["max_step"] == pytest.approx(np.max(np.abs(np.diff(tr.q, axis=0)), axis=0).tolist())
    assert rep["manipulability"]["mean"] == pytest.approx(tr.manipulability.mean())
    assert rep["eps"]["max_rate"] == pytest.approx(np.max(np.abs(np.diff(tr.eps)) / 0.01))


def test_speed_limits_are_checked(run):
    tr = run("paper", "eq43", "manipulability")
    rep = tr.report()
    assert rep["speed_limit"] == [2.0] * 4
    ex = [s for s in rep["speed_exceeded"] if s["joint"] == "q1"]
    assert ex and all(s["peak"] > 2.0 for s in ex)                       # q1 must turn at ~2.46 rad/s
    speed = np.abs(tr.qd[:, 0])
    over = tr.t[speed > 2.0]
    assert all(any(s["t_start"] <= t <= s["t_end"] for s in ex) for t in over)
    assert rep["peak_speed"][0] == pytest.approx(np.nanmax(speed))
    assert "speed limit exceeded: q1" in tr.summary()


def test_accel_limits_are_checked(run):
    tr = run("paper", "eq43", "manipulability")
    rep = tr.report()
    assert rep["accel_limit"] == [0.8] * 4
    for j in range(4):
        ex = [s for s in rep["accel_exceeded"] if s["joint"] == f"q{j + 1}"]
        acc = np.abs(tr.qdd[:, j])
        over = tr.t[acc > 0.8]
        assert all(s["peak"] > 0.8 and s["limit"] == 0.8 for s in ex)
        assert all(any(s["t_start"] <= t <= s["t_end"] for s in ex) for t in over)
        assert bool(ex) == bool(over.size)
        assert all(np.max(acc[(tr.t >= s["t_start"]) & (tr.t <= s["t_end"])]) == s["peak"] for s in ex)
    assert "acceleration limit exceeded: q1" in tr.summary()
    free = redkin.track(tr.arm.with_limits(accel_limits=[np.inf] * 4), tr.path, 0.01, "manipulability")
    assert free.report()["accel_exceeded"] == [] and free.report()["accel_limit"] == [None] * 4


def test_summary_text(arms, eq_paths):
    tr = track(arms["paper"], eq_paths["eq44"], 0.05, "limits", (1, -1))
    lines = tr.summary().splitlines()
    assert lines[0] == "eq44: policy limits, branch (+1, -1), dt 0.05 s, 61 samples, valid 100.0%"
    assert lines[2].split() == ["joint", "max|dq|", "rad", "peak|qd|", "rad/s", "limit", "rad/s", "peak|qdd|",
                                "rad/s^2", "limit", "rad/s^2", "min", "margin"]
    assert lines[4].split()[5] == "0.8"                                   # the preset's acceleration limit
    assert [ln.split()[0] for ln in lines[4:8]] == ["q1", "q2", "q3", "q4"]


def test_invalid_spans_and_their_reasons(run):
    tr = run("lwa", "eq43", "manipulability")
    rep = tr.report()
    assert sum(s["samples"] for s in rep["invalid_spans"]) == (~tr.valid).sum()
    assert rep["invalid_spans"][0]["t_start"] == 0.0
    assert f"invalid 0.000-{rep['invalid_spans'][0]['t_end']:.3f} s" in tr.summary()


def test_span_reason_counts_each_condition():
    q3, q4 = int(Status.Q3_LIMIT), int(Status.Q4_LIMIT)
    assert summary.span_reason(np.array([q3, q3 | q4, q3], dtype=np.uint8)) == \
        "q3 outside its limits; q4 outside its limits (1 of 3 samples)"
    assert summary.span_reason(np.zeros(2, dtype=np.uint8)) == "no feasible eps on this branch"


def test_near_singular_steps_are_counted_not_tested(arms, eq_paths):
    tr = track(arms["paper"], eq_paths["eq44"], 0.01, "constant", eps=math.radians(-30))
    c = tr.report()["continuity"]
    assert c["near_singular_steps"] > 0 and c["near_singular_max_step"] > 0.3
    assert "next to a singularity" in tr.summary()

"""Paths for trajectory tracking: the paper's eqs. (43)-(44) in metres, shapes, CSV validation."""
from __future__ import annotations

import io
import math

import numpy as np
import pytest

from redkin import paths


def test_eq43_is_the_paper_path_in_metres():
    t = np.linspace(0, 3, 31)
    w = 2 * math.pi / 3
    expect = np.stack([10 * np.sin(w * t), 5 * np.sin(w * t) + 10, -10 * np.cos(w * t) + 40], -1) / 100
    np.testing.assert_allclose(paths.eq43()(t), expect, atol=1e-15)
    assert paths.eq43().duration == 3.0


def test_eq44_is_the_paper_path_in_metres():
    t = np.linspace(0, 3, 31)
    w = 2 * math.pi / 3
    expect = np.stack([10 * np.sin(w * t), 5 * np.sin(w * t) + 10, 30 - 20 * t], -1) / 100
    np.testing.assert_allclose(paths.eq44()(t), expect, atol=1e-15)


def test_call_keeps_the_shape_of_t():
    p = paths.eq43()
    assert p(0.5).shape == (3,)
    assert p(np.zeros((2, 5))).shape == (2, 5, 3)


def test_times_are_inclusive_and_end_exactly():
    t = paths.eq43().times(0.01)
    assert t.size == 301 and t[0] == 0.0 and t[-1] == 3.0
    np.testing.assert_allclose(np.diff(t), 0.01, atol=1e-12)
    t = paths.eq43().times(0.7)                      # 3 / 0.7 is not whole: last step shorter
    assert t[-1] == 3.0 and np.all(np.diff(t) > 0) and t.size == 6


@pytest.mark.parametrize("dt", [0, -0.1, float("nan"), "x"])
def test_times_rejects_bad_dt(dt):
    with pytest.raises(ValueError, match="dt"):
        paths.eq43().times(dt)


def test_line_and_circle():
    ln = paths.line([0.4, 0, 0.3], [0.4, 0.2, 0.5], 2.0)
    np.testing.assert_allclose(ln(np.array([0.0, 1.0, 2.0])), [[0.4, 0, 0.3], [0.4, 0.1, 0.4], [0.4, 0.2, 0.5]])
    c = paths.circle([0.3, 0.1, 0.4], 0.1, 3.0, normal=(1, 1, 0))
    pts = c(np.linspace(0, 3, 50))
    np.testing.assert_allclose(np.linalg.norm(pts - [0.3, 0.1, 0.4], axis=1), 0.1, atol=1e-12)
    np.testing.assert_allclose((pts - [0.3, 0.1, 0.4]) @ np.array([1, 1, 0]), 0, atol=1e-12)
    np.testing.assert_allclose(c(0.0), c(3.0), atol=1e-12)
    with pytest.raises(ValueError, match="radius"):
        paths.circle([0, 0, 0], -1, 1.0)
    with pytest.raises(ValueError, match="p0"):
        paths.line([0, 0], [1, 1, 1], 1.0)


def test_waypoints_linear_and_smooth():
    P = [[0.4, 0, 0.3], [0.4, 0.2, 0.3], [0.3, 0.2, 0.4]]
    lin = paths.waypoints(P, times=[0, 1, 3])
    np.testing.assert_allclose(lin(np.array([0.0, 1.0, 3.0])), P)
    np.testing.assert_allclose(lin(2.0), [0.35, 0.2, 0.35])
    sm = paths.waypoints(P, times=[0, 1, 3], smooth=True)
    np.testing.assert_allclose(sm(np.array([0.0, 1.0, 3.0])), P, atol=1e-12)
    assert sm.speed(np.array([0.0]))[0] < 1e-3            # clamped: starts at rest
    with pytest.raises(ValueError, match=r"times\[2\]"):
        paths.waypoints(P, times=[0, 1, 1])
    with pytest.raises(ValueError, match="shape"):
        paths.waypoints([[0, 0, 0]], duration=1.0)


def test_from_callable_checks_shape():
    p = paths.from_callable(lambda t: np.stack([0.4 + 0 * t, 0.1 * t, 0.3 + 0 * t], -1), 2.0, name="ramp")
    assert p.name == "ramp" and p(2.0)[1] == pytest.approx(0.2)
    bad = paths.Path(lambda t: np.zeros(2), 1.0)
    with pytest.raises(ValueError, match="shape"):
        bad(np.zeros(4))
    with pytest.raises(ValueError, match="callable"):
        paths.from_callable(3, 1.0)
    with pytest.raises(ValueError, match="duration"):
        paths.from_callable(lambda t: t, 0.0)


def test_from_csv_reads_and_interpolates(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("# a comment\nt,x,y,z,extra\n0,0.4,0.0,0.3,a\n\n1,0.4,0.2,0.3,b\n2,0.3,0.2,0.3,c\n")
    p = paths.from_csv(f)
    assert p.name == "p" and p.start == 0 and p.duration == 2
    np.testing.assert_allclose(p(0.5), [0.4, 0.1, 0.3])
    q = paths.from_csv(io.StringIO("z,y,x,t\n0.3,0,0.4,0\n0.3,0.2,0.4,1\n"))   # any column order
    np.testing.assert_allclose(q(1.0), [0.4, 0.2, 0.3])


@pytest.mark.parametrize("text, match", [
    ("x,y,z\n0,0,0\n", r"line 1: header .* missing t"),
    ("t,x,y,z\n0,0.4,0,0.3\n1,0.4,nan,0.3\n", r"line 3: column y is nan"),
    ("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0,0.3\n0.5,0.4,0,0.3\n", r"line 4: time t=0.5 is not greater .* \(line 3\)"),
    ("t,x,y,z\n0,0.4,0,0.3\n0,0.4,0,0.3\n", r"line 3: time"),
    ("t,x,y,z\n0,0.4,0,0.3\n1,abc,0,0.3\n", r"line 3: column x is not a number"),
    ("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0\n", r"line 3: missing column z"),
    ("t,x,y,z\n0,0.4,0,0.3\n", r"at least two data lines"),
    ("", r"empty"),
])
def test_from_csv_errors_name_the_line(text, match):
    with pytest.raises(ValueError, match=match):
        paths.from_csv(io.StringIO(text))


def test_repr():
    assert repr(paths.eq44()) == "Path('eq44', start=0 s, duration=3 s)"

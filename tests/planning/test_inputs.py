"""Hostile inputs of paths and track (issue 8, part 3): clear ValueErrors, copies, BOMs, long fields."""
import io
import math
import warnings

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.planning import track


def test_subnormal_dt_is_a_value_error():
    """--dt 5e-324 raised OverflowError (3 / 5e-324 = inf samples)."""
    with pytest.raises(ValueError, match="samples"):
        paths.eq43().times(5e-324)


def test_lo_equal_hi_limits_constant_matches_the_other_policies():
    """On an arm with lo == hi pitch limits, "constant" at the exact feasible eps gave 0/5 valid samples.

    The feasible set is one zero-width interval (up to rounding, ~1e-13 wide). ``project``
    moves values EDGE = 1e-9 inside an interval and onto the midpoint of a narrower one;
    "constant" tested ``distance == 0`` to that shrunk set, so only the midpoint itself
    (not the eps asked for, 1e-16 away) passed. It now tests membership of the closed set
    (as ``RedundantRange.contains``) and lets the IK decide, like the other policies.
    """
    pc = redkin.powercube()
    arm = redkin.Arm(pc.base_height, pc.links, [(-math.pi, math.pi), (0.5, 0.5), (-1.0, -1.0), (0.3, 0.3)])
    q1 = np.linspace(0.0, 0.4, 5)
    P = arm.position(np.stack([q1, 0.5 + 0 * q1, -1.0 + 0 * q1, 0.3 + 0 * q1], -1))
    path = paths.waypoints(P, duration=1.0)
    eps = 0.5 - 1.0 + 0.3
    valid = {}
    for policy in ("constant", "manipulability", "mid-range"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            opts = {"constant": {"eps": eps}, "mid-range": {"start": eps}}.get(policy, {})
            tr = track(arm, path, 0.25, policy, branch=(1, -1), **opts)
        valid[policy] = int(tr.valid.sum())
        np.testing.assert_allclose(tr.q[tr.valid, 1:], np.broadcast_to([0.5, -1.0, 0.3], (valid[policy], 3)), atol=1e-9)
    assert valid == {"constant": 5, "manipulability": 5, "mid-range": 5}
    tr = track(arm, path, 0.25, "constant", branch=(1, -1), eps=eps + 1e-6)    # off the set: invalid
    assert not tr.valid.any()


@pytest.mark.parametrize("fn", [paths.eq43, paths.eq44])
@pytest.mark.parametrize("period", [0, 0.0, -3.0, math.nan, math.inf, "x", None])
def test_paper_paths_name_a_bad_period(fn, period):
    """eq43(period=0) raised ZeroDivisionError."""
    with pytest.raises(ValueError, match="period"):
        fn(period=period)


def test_other_zero_division_paths_name_the_argument():
    with pytest.raises(ValueError, match="duration"):
        paths.eq43(duration=0)
    with pytest.raises(ValueError, match="turns"):
        paths.circle([0.4, 0, 0.3], 0.1, 2.0, turns=math.inf)
    with pytest.raises(ValueError, match="phase"):
        paths.circle([0.4, 0, 0.3], 0.1, 2.0, phase=math.nan)
    with pytest.raises(ValueError, match="h must be"):
        paths.eq43().speed([1.0], h=0)
    with pytest.raises(ValueError, match="scale"):
        paths.from_csv(io.StringIO("t,x,y,z\n0,0,0,0\n1,0,0,1\n"), scale="cm")


def test_waypoints_copy_what_they_are_given():
    """paths.waypoints kept the caller's arrays: changing them changed the frozen Path and its checked times."""
    P = np.array([[0.4, 0.0, 0.3], [0.4, 0.1, 0.3], [0.4, 0.2, 0.3]])
    T = np.array([0.0, 1.0, 2.0])
    for smooth in (False, True):
        p = paths.waypoints(P, times=T, smooth=smooth)
        before = p(np.array([0.5, 1.5]))
        P[:] = 9.0
        T[:] = [0.0, 2.0, 1.0]                             # not increasing any more
        np.testing.assert_array_equal(p(np.array([0.5, 1.5])), before)
        P[:] = [[0.4, 0.0, 0.3], [0.4, 0.1, 0.3], [0.4, 0.2, 0.3]]
        T[:] = [0.0, 1.0, 2.0]
    d = paths.waypoints(P.tolist(), duration=2.0)
    assert d.duration == 2.0


BOM = "\ufeff"


def test_csv_with_a_byte_order_mark_is_read(tmp_path):
    """Spreadsheets write a UTF-8 BOM; it was read as part of the first column name ('\\ufefft')."""
    f = tmp_path / "sheet.csv"
    f.write_bytes((BOM + "t,x,y,z\r\n0,0.4,0,0.3\r\n1,0.4,0.1,0.3\r\n").encode("utf-8"))
    p = paths.from_csv(f)
    np.testing.assert_allclose(p(0.5), [0.4, 0.05, 0.3])
    q = paths.from_csv(io.StringIO(BOM + "t,x,y,z\n0,0.4,0,0.3\n1,0.4,0.1,0.3\n"))
    np.testing.assert_allclose(q(0.5), [0.4, 0.05, 0.3])


def test_csv_over_128_kb_with_a_stray_quote_names_the_file_and_line(tmp_path):
    """A field over the csv module's 128 KB limit gave a traceback (_csv.Error: field larger than field limit)."""
    f = tmp_path / "big.csv"
    f.write_text("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0.05,\"0.3\n" + "2,0.4,0.1,0.3\n" * 12_000)
    assert f.stat().st_size > 128 * 1024
    with pytest.raises(ValueError, match=r"big\.csv line 3: .*unbalanced quote"):
        paths.from_csv(f)
    small = tmp_path / "small.csv"
    small.write_text("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0.05,\"0.3\n2,0.4,0.1,0.3\n")
    with pytest.raises(ValueError, match=r"small\.csv line 3: column z .*unbalanced quote"):
        paths.from_csv(small)


@pytest.mark.parametrize("data, words", [
    ("t,x,y,z\n0,0.4,0,0.3\n".encode("utf-16"), ["UTF-16", "save the file as UTF-8"]),
    ("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0.1,0.3 # café\n".encode("latin-1"), ["line 3", "not a UTF-8 text file"]),
    (bytes(range(256)), ["not a UTF-8 text file"]),
])
def test_other_encodings_are_refused_clearly(tmp_path, data, words):
    f = tmp_path / "enc.csv"
    f.write_bytes(data)
    with pytest.raises(ValueError) as e:
        paths.from_csv(f)
    assert "enc.csv" in str(e.value) and all(w in str(e.value) for w in words), str(e.value)
    assert len(str(e.value)) < 200


def test_header_errors_are_short(tmp_path):
    f = tmp_path / "h.csv"
    f.write_text("a" * 100_000 + ",b\n1,2\n")
    with pytest.raises(ValueError, match="missing t,x,y,z") as e:
        paths.from_csv(f)
    assert len(str(e.value)) < 200

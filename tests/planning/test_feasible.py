"""The feasible eps sets along sampled points, the eps grid on them, and uniform draws."""
from __future__ import annotations

import math

import numpy as np
import pytest

import redkin
from redkin import paths, redundancy
from redkin.planning import objectives
from redkin.planning.feasible import (FeasibleSets, draw, edge_distance, eps_grid, feasible_sets, intersect_sets, on_grid, pack,
                                      window)

PI = math.pi


def test_feasible_sets_are_the_redundant_ranges_padded():
    arm = redkin.powercube().with_limits([(-PI, PI)] + [(-2.2, 2.2)] * 3)
    P = paths.eq44()(np.linspace(0, 3, 40))
    fs = feasible_sets(arm, P, (1, 1))
    rr = redundancy.redundant_ranges(arm, P)
    assert fs.intervals.shape == (40, fs.counts.max(), 2)
    for iv, n, r in zip(fs.intervals, fs.counts, rr):
        assert n == len(r.intervals((1, 1)))
        np.testing.assert_array_equal(iv[:n], np.array(r.intervals((1, 1))).reshape(-1, 2))
        assert np.all(np.isnan(iv[n:]))
    assert feasible_sets(arm, P, 0).counts.tolist() == fs.counts.tolist()   # branch index 0 is (+1, +1)
    empty = feasible_sets(arm, [[2.0, 0.0, 0.3]])
    assert empty.counts.tolist() == [0] and empty.intervals.shape == (1, 1, 2)


def test_eps_grid():
    g = eps_grid(math.radians(0.5))
    assert g.size == 720 and g[0] == -PI and g[-1] == pytest.approx(PI - math.radians(0.5))
    assert np.any(np.isclose(g, math.radians(-30), atol=1e-12))          # holds the multiples of 15 deg
    for bad in (0.7, 0.0, -0.1, math.inf, PI / 2):
        with pytest.raises(ValueError, match="grid_step"):
            eps_grid(bad)


def test_nearest_and_draw_on_hand_made_sets():
    iv = np.array([[[0.0, 1.0], [2.0, 2.5]], [[np.nan, np.nan], [np.nan, np.nan]], [[PI, 3 * PI], [np.nan, np.nan]]])
    fs = FeasibleSets(iv, np.array([2, 0, 1]))
    np.testing.assert_allclose(fs.nearest([1.4, 0.0, -3.0])[[0, 2]], [1.0 - 1e-9, -3.0])
    assert np.isnan(fs.nearest(0.0)[1])
    e = np.array([draw(fs, np.random.default_rng(s)) for s in range(4000)])
    assert np.all(np.isnan(e[:, 1]))
    first = e[:, 0]
    assert np.all(((first >= 0) & (first <= 1)) | ((first >= 2) & (first <= 2.5)))
    # uniform over the set: the two intervals hold 1.0 and 0.5 rad, so 2/3 and 1/3 of the draws
    assert np.mean(first <= 1) == pytest.approx(2 / 3, abs=0.03)
    assert np.all((e[:, 2] > -PI) & (e[:, 2] <= PI))


def test_window_and_edge_distance():
    iv = np.array([[[0.0, 1.0]], [[PI, 3 * PI]]])
    a, b = window(np.array([0.95, 0.0]), 0.2, iv)
    np.testing.assert_allclose(a, [0.75, -0.2])
    np.testing.assert_allclose(b, [1.0 - 1e-9, 0.2])
    d, side = edge_distance(np.array([0.9, 0.0]), iv)
    np.testing.assert_allclose(d[0], 0.1) and side[0] == 1
    assert d[1] == np.inf


def test_on_grid_snaps_cells_near_the_set_and_drops_the_rest():
    arm = redkin.powercube().with_limits([(-PI, PI)] + [(-2.2, 2.2)] * 3)
    P = paths.eq43()(np.linspace(0.0, 3.0, 20))
    fs = feasible_sets(arm, P)
    step = math.radians(0.5)
    E, f, mask, (m,) = on_grid(arm, P, fs.intervals, eps_grid(step), step, (1, 1), objectives.LimitMargin(),
                               extra=(objectives.Manipulability(),))
    lo, hi = fs.intervals[:, 0, 0], fs.intervals[:, 0, 1]
    g = eps_grid(step)
    snapped = 0
    for i in range(P.shape[0]):
        u = np.mod(g - lo[i], 2 * PI)                                   # cyclic position past lo
        inside = u <= hi[i] - lo[i]
        near = ~inside & (np.minimum(u - (hi[i] - lo[i]), 2 * PI - u) <= step / 2)
        snapped += near.sum()
        assert np.array_equal(np.isfinite(E[i]), inside | near)
        np.testing.assert_allclose(E[i, inside], g[inside])
        assert np.all(np.mod(E[i, near] - lo[i], 2 * PI) <= hi[i] - lo[i])
        assert np.array_equal(mask[i], np.isfinite(E[i])) and np.all(f[i, ~mask[i]] == -np.inf)
        q = arm.ik(P[i], E[i, mask[i]]).q
        np.testing.assert_allclose(f[i, mask[i]], objectives.LimitMargin()(arm, q))
        np.testing.assert_allclose(m[i, mask[i]], arm.manipulability(q))
    assert snapped > 0


def _dense(fs, g):
    """Membership (N, G) of the grid g in each sample's set (closed intervals, any turn)."""
    from redkin._numeric.intervals import contains as _contains
    return np.stack([_contains(g, np.broadcast_to(fs.intervals[i], (g.size,) + fs.intervals.shape[1:]))
                     for i in range(fs.counts.size)])


def _random_sets(rng, n):
    from redkin.planning.feasible import pack as _pack
    rows = []
    for _ in range(n):
        k = rng.integers(0, 3)
        lo = np.sort(rng.uniform(-np.pi, np.pi, k))
        rows.append([(float(a), float(a + rng.uniform(0.05, 0.8))) for a in lo] if k else [])
    return _pack([sorted(r) for r in rows])


def _reach_dense(M, d, step):
    """Forward reachability on the grid (``d`` its circular distances, (G, G)): the samples where no member is
    within ``step`` (rad) of the reach."""
    out = np.zeros(M.shape[0], bool)
    reach = M[0]
    for i in range(1, M.shape[0]):
        if M[i].any() and reach.any():
            x = M[i] & (d[:, reach] <= step).any(axis=1)
            out[i] = not x.any()
            reach = x if x.any() else M[i]
        else:
            reach = M[i]
    return out


def test_rate_reachable_matches_dense_sampling():
    """Issue 22: the eps-rate bound's forward reachability on the exact intervals against a 0.25 deg grid,
    where the grid's answer does not change within two cells of the step (borderline cases skipped)."""
    from redkin.planning.feasible import rate_reachable
    rng = np.random.default_rng(7)
    g = np.linspace(-np.pi, np.pi, 1440, endpoint=False)
    cell = g[1] - g[0]
    d = np.abs(np.angle(np.exp(1j * (g[:, None] - g[None, :]))))
    checked = 0
    for _ in range(40):
        fs = _random_sets(rng, 12)
        t = np.cumsum(rng.uniform(0.05, 0.2, 12))
        rate = float(rng.uniform(0.5, 4.0))
        M = _dense(fs, g)
        step = rate * float(np.median(np.diff(t)))
        t = t[0] + step / rate * np.arange(12)                  # one step for the grid check
        lo, hi = _reach_dense(M, d, step - 2 * cell), _reach_dense(M, d, step + 2 * cell)
        got = rate_reachable(fs, t, rate)
        same = lo == hi
        assert np.array_equal(got[same], lo[same])
        checked += int(same.sum())
    assert checked > 300


def test_combine_blames_the_first_kind_that_empties_and_keeps_hard_cuts_empty():
    from redkin.planning.feasible import combine
    rng = np.random.default_rng(3)
    g = np.linspace(-np.pi, np.pi, 3600, endpoint=False)
    for _ in range(20):
        base, a, b = (_random_sets(rng, 15) for _ in range(3))
        sets, emptied = combine(base, [("eps_range", a), ("torque", b)])
        Mb, Ma, Mc = _dense(base, g), _dense(a, g), _dense(b, g)
        for i in range(15):
            if not Mb[i].any():
                continue
            # emptiness decided on the exact sets; the grid (0.1 deg) agrees except on slivers
            after_a = Mb[i] & Ma[i]
            assert emptied["eps_range"][i] == (intersect_sets(pack([base.row(i)]), pack([a.row(i)])).counts[0] == 0)
            if emptied["eps_range"][i]:
                assert sets.counts[i] == 0                        # hard: no eps left, the sample is invalid
                continue
            if emptied["torque"][i]:
                assert set(sets.row(i)) == set(intersect_sets(pack([base.row(i)]), pack([a.row(i)])).row(0))
            else:
                both = after_a & Mc[i]
                assert np.array_equal(_dense(pack([sets.row(i)]), g)[0], both) or both.sum() <= 2

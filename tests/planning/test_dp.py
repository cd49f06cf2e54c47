"""The grid DP pieces against brute force on small instances, and the smoothing filter's properties."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from redkin.planning import dp

G = 7


def _moves_ok(cells, wins):
    return all(min((b - a) % G, (a - b) % G) <= w for a, b, w in zip(cells, cells[1:], wins))


def _paths(mask, wins):
    K = mask.shape[0]
    for cells in itertools.product(range(G), repeat=K):
        if all(mask[i, c] for i, c in enumerate(cells)) and _moves_ok(cells, wins):
            yield cells


def _instance(seed, K=5):
    rng = np.random.default_rng(seed)
    f = rng.random((K, G))
    mask = rng.random((K, G)) > 0.3
    mask[:, rng.integers(G)] = True                 # some path exists
    wins = rng.integers(0, 3, K - 1)
    return f, mask, wins


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("lam", [0.0, 0.05])
def test_viterbi_is_optimal_on_small_instances(seed, lam):
    f, mask, wins = _instance(seed)

    def score(cells):
        moves = sum(min((b - a) % G, (a - b) % G) for a, b in zip(cells, cells[1:]))
        return sum(f[i, c] for i, c in enumerate(cells)) - lam * moves

    best = max(score(c) for c in _paths(mask, wins))
    got = tuple(int(c) for c in dp.viterbi(f, mask, wins, lam))
    assert all(mask[i, c] for i, c in enumerate(got)) and _moves_ok(got, wins)
    assert score(got) == pytest.approx(best)


@pytest.mark.parametrize("seed", range(4))
def test_bottleneck_is_the_best_minimum_over_paths(seed):
    f, mask, wins = _instance(seed)
    best = max(min(f[i, c] for i, c in enumerate(cells)) for cells in _paths(mask, wins))
    assert dp.bottleneck(f, mask, wins) == pytest.approx(best)


def test_bottleneck_without_a_path_is_minus_infinity():
    mask = np.array([[True, False, False, False, False, False, False], [False, False, False, True, False, False, False]])
    assert dp.bottleneck(np.ones((2, G)), mask, np.array([1])) == -np.inf


@pytest.mark.parametrize("seed", range(6))
def test_reach_widens_each_blocked_step_by_the_least_amount(seed):
    rng = np.random.default_rng(seed)
    K = 5
    mask = rng.random((K, G)) > 0.75
    mask[np.arange(K), rng.integers(G, size=K)] = True  # every knot has a cell, but paths may be blocked
    wins0 = rng.integers(0, 2, K - 1)
    wins = wins0.copy()
    widened = dp.reach(mask, wins)
    assert np.all(wins >= wins0) and widened == [i for i in range(1, K) if wins[i - 1] != wins0[i - 1]]
    assert any(True for _ in _paths(mask, wins))      # now a path exists
    for i in widened:                                 # one cell less at a widened step: no path to knot i
        less = wins.copy()
        less[i - 1] -= 1
        assert not any(True for _ in _paths(mask[:i + 1], less[:i]))


def test_box3_keeps_lines_and_constants_and_never_steepens(rng):
    t = np.linspace(0, 1, 50)
    np.testing.assert_allclose(dp.box3(2.0 - 3.0 * t, 9), 2.0 - 3.0 * t, atol=1e-12)
    np.testing.assert_allclose(dp.box3(np.full(20, 0.7), 5), 0.7, atol=1e-15)
    x = np.cumsum(rng.normal(size=200))
    y = dp.box3(x, 7)
    assert y.shape == x.shape
    assert np.abs(np.diff(y)).max() <= np.abs(np.diff(x)).max() + 1e-12
    assert np.abs(np.diff(y, 2)).sum() < 0.2 * np.abs(np.diff(x, 2)).sum()        # much smoother
    assert dp.box3(x, 1) is x


def test_smooth_inside_stays_in_the_interval_and_smooths():
    import redkin
    from redkin import paths
    from redkin.planning.feasible import feasible_sets
    arm = redkin.powercube().with_limits([(-np.pi, np.pi)] + [(-2.2, 2.2)] * 3)
    path = paths.eq43()
    t = path.times(0.01)
    P = path(t)
    fs = feasible_sets(arm, P, (1, 1))
    lo, hi = fs.intervals[:, 0, 0], fs.intervals[:, 0, 1]
    zig = lo + (hi - lo) * (0.5 + 0.45 * np.sign(np.sin(40 * t)))   # a square wave inside the interval
    out = dp.smooth_inside(arm, P, zig, fs.intervals, 7, (1, 1))
    assert np.all((out >= lo) & (out <= hi))
    assert np.abs(np.diff(out)).max() < 0.5 * np.abs(np.diff(zig)).max()
    before = zig.copy()
    dp.smooth_inside(arm, P, zig, fs.intervals, 7, (1, 1))
    assert np.array_equal(zig, before)


def test_coupled_is_nan_where_the_set_is_empty():
    import redkin
    from redkin import paths
    from redkin.planning import objectives
    from redkin.planning.feasible import feasible_sets
    arm = redkin.powercube("lwa")
    path = paths.eq43()
    t = path.times(0.02)
    P = path(t)
    fs = feasible_sets(arm, P, (1, 1))
    eps, jumps = dp.coupled(arm, t, P, fs, (1, 1), objectives.Manipulability(), 1.0)
    assert np.all(np.isnan(eps[fs.counts == 0])) and np.all(np.isfinite(eps[fs.counts > 0])) and jumps == []

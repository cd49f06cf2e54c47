"""Cyclic interval sets and runs (redkin._numeric.intervals) against brute-force references.

Each reference is written from the definition (membership of a point round the circle, the
nearest point of a set, a loop over samples), not from the implementation; inputs are random.
"""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from redkin._numeric import FULL_CIRCLE, clip_range, merge_arcs, merge_runs, project, runs
from redkin._numeric.intervals import EDGE
from conftest import angdiff

PI, TAU = math.pi, 2 * math.pi


def in_cyclic(x, lo, hi):
    """Whether angle x (any real) is in the closed cyclic interval [lo, hi] (hi - lo <= 2 pi)."""
    return (x - lo) % TAU <= hi - lo


def check_convention(iv):
    """The set convention: lo in (-pi, pi], lo <= hi <= lo + 2 pi, sorted, disjoint and not touching."""
    assert iv == sorted(iv)
    for lo, hi in iv:
        assert -PI < lo <= PI and lo <= hi <= lo + TAU
    if len(iv) > 1:
        gaps = [iv[k + 1][0] - iv[k][1] for k in range(len(iv) - 1)] + [iv[0][0] + TAU - iv[-1][1]]
        assert min(gaps) > 0, iv


# -- merge_arcs ------------------------------------------------------------------------------------
@st.composite
def circles(draw, min_arc=1e-9):
    """Consecutive arcs round the circle (lo, hi, flags): cuts in [-pi, pi) at least ``min_arc``
    apart, the last arc wrapping round to the first cut."""
    # cuts within a few ulp of -pi are test_merge_arcs_start_just_above_minus_pi's (a known defect)
    cut = st.one_of(st.just(-PI), st.floats(-PI + 1e-15, PI, exclude_max=True))
    raw = sorted(draw(st.lists(cut, min_size=1, max_size=12)))
    cuts = [raw[0]]
    for c in raw[1:]:
        if c - cuts[-1] >= min_arc and cuts[0] + TAU - c >= min_arc:
            cuts.append(c)
    flags = draw(st.lists(st.booleans(), min_size=len(cuts), max_size=len(cuts)))
    return cuts, cuts[1:] + [cuts[0] + TAU], flags


@given(circles())
def test_merge_arcs_is_the_union_of_the_flagged_arcs(circle):
    lo, hi, flags = circle
    out = merge_arcs(lo, hi, flags)
    if not any(flags):
        assert out == []
        return
    if all(flags):
        assert out == [FULL_CIRCLE]
        return
    check_convention(out)
    # every arc's midpoint is in the result exactly when the arc is flagged
    for a, b, f in zip(lo, hi, flags):
        mid = 0.5 * (a + b)
        assert any(in_cyclic(mid, x, y) for x, y in out) == f, (a, b, f, out)
    # the measure is the flagged length, and every end is a cut point
    assert abs(sum(y - x for x, y in out) - sum(b - a for a, b, f in zip(lo, hi, flags) if f)) < 1e-12
    for x, y in out:
        for end in (x, y):
            assert min(abs(angdiff(end, c)) for c in lo) < 1e-12


@given(circles(min_arc=0.0))
def test_merge_arcs_keeps_the_measure_with_vanishing_arcs(circle):
    """Arcs far narrower than rounding (1e-237 rad) may vanish into their neighbours; the
    measure and the convention (up to touching ends) are kept."""
    lo, hi, flags = circle
    out = merge_arcs(lo, hi, flags)
    assert abs(sum(y - x for x, y in out) - sum(b - a for a, b, f in zip(lo, hi, flags) if f)) < 1e-12
    for x, y in out:
        assert -PI < x <= PI and x <= y <= x + TAU


def test_merge_arcs_start_just_above_minus_pi():
    a = np.nextafter(-PI, 0.0)
    out = merge_arcs([a, 0.0], [0.0, a + TAU], [True, False])
    check_convention(out)


# -- clip_range ------------------------------------------------------------------------------------
@st.composite
def sets_and_ranges(draw):
    lo, hi, flags = draw(circles())
    iv = merge_arcs(lo, hi, flags)
    e0 = draw(st.floats(-12.0, 12.0))
    e1 = e0 + draw(st.floats(0.0, 3 * TAU))
    return iv, e0, e1


def covered_length(iv, e0, e1):
    """The length of [e0, e1] inside the cyclic set, copy by copy over the turns."""
    total = 0.0
    for lo, hi in iv:
        if hi - lo >= TAU:                                       # the full circle
            return e1 - e0
        for k in range(math.floor((e0 - hi) / TAU) - 1, math.ceil((e1 - lo) / TAU) + 2):
            total += max(0.0, min(e1, hi + k * TAU) - max(e0, lo + k * TAU))
    return total


@given(sets_and_ranges(), st.lists(st.floats(0.0, 1.0), min_size=20, max_size=20))
def test_clip_range_is_the_set_inside_the_range(case, fractions):
    iv, e0, e1 = case
    out = clip_range(iv, e0, e1)
    assert out == sorted(out)
    for a, b in out:
        assert e0 <= a <= b <= e1
    for (a, b), (c, d) in zip(out, out[1:]):
        assert c > b                                             # merged: no two pieces touch
    assert abs(sum(b - a for a, b in out) - covered_length(iv, e0, e1)) < 1e-9
    # membership of random points of the range, away from the ends (within 1e-9 either answer is right)
    for f in fractions:
        t = e0 + f * (e1 - e0)
        near = min([abs(angdiff(t, x)) for pair in iv for x in pair] + [abs(t - e0), abs(t - e1)])
        if near > 1e-9:
            assert any(a <= t <= b for a, b in out) == any(in_cyclic(t, x, y) for x, y in iv), (t, iv, out)


def test_clip_range_examples():
    assert clip_range([], -1.0, 1.0) == []
    assert clip_range([FULL_CIRCLE], -10.0, 10.0) == [(-10.0, 10.0)]
    assert clip_range([(3.0, 3.5)], -3.2, 0.0) == [(-3.2, 3.5 - TAU)]
    assert clip_range([(0.0, 0.0)], -TAU, TAU) == [(-TAU, -TAU), (0.0, 0.0), (TAU, TAU)]     # points are kept


# -- project -----------------------------------------------------------------------------------------
def project_reference(e, ivs):
    """(value, distance) of the nearest point to angle e in the shrunk cyclic intervals ivs."""
    best = (math.nan, math.inf)
    for lo, hi in ivs:
        w = hi - lo
        if w >= TAU - 4 * EDGE:
            return e, 0.0
        s = EDGE if w > 4 * EDGE else 0.5 * w
        a, b = lo + s, hi - s
        if in_cyclic(e, a, b):
            return e, 0.0
        for end in (a, b):
            d = abs(float(angdiff(end, e)))
            if d < best[1]:
                best = (e + float(angdiff(end, e)), d)
    return best


def random_interval_rows(rng, n, width):
    """(n, width, 2) NaN-padded rows of disjoint cyclic intervals (some rows empty, some full, some narrow)."""
    IV = np.full((n, width, 2), np.nan)
    for i in range(n):
        kind = rng.integers(0, 10)
        if kind == 0:
            continue                                            # no interval: distance inf
        if kind == 1:
            IV[i, 0] = FULL_CIRCLE
            continue
        k = rng.integers(1, width + 1)
        cuts = np.sort(rng.uniform(-PI, PI, 2 * k))
        if kind == 2:
            cuts[1] = cuts[0] + rng.uniform(0, 3 * EDGE)       # a very narrow one: its midpoint
        IV[i, :k] = cuts.reshape(k, 2)
    return IV


def test_project_is_the_nearest_point():
    rng = np.random.default_rng(11)
    n, G = 3000, 3
    IV = random_interval_rows(rng, n, 4)
    e = rng.uniform(-3 * PI, 3 * PI, (n, G))
    value, dist = project(e, IV)
    assert value.shape == dist.shape == (n, G)
    for i in range(n):
        ivs = [tuple(r) for r in IV[i] if not np.isnan(r[0])]
        for g in range(G):
            v_ref, d_ref = project_reference(e[i, g], ivs)
            if math.isinf(d_ref):
                assert math.isinf(dist[i, g]) and np.isnan(value[i, g])
                continue
            assert abs(dist[i, g] - d_ref) <= 1e-12, (ivs, e[i, g], dist[i, g], d_ref)
            assert abs(abs(value[i, g] - e[i, g]) - d_ref) <= 1e-12    # e's unwrapping is kept
            assert abs(float(angdiff(value[i, g], v_ref))) <= 1e-12 or abs(dist[i, g] - d_ref) <= 1e-12


def test_project_narrow_interval_gives_its_midpoint():
    IV = np.array([[[1.0, 1.0 + 2 * EDGE]]])
    v, d = project(np.array([[0.0, 1.0 + EDGE, 2.0 + TAU]]), IV)
    np.testing.assert_allclose(v, [[1.0 + EDGE, 1.0 + EDGE, 1.0 + EDGE + TAU]], rtol=0, atol=1e-15)


# -- runs, merge_runs ----------------------------------------------------------------------------------
def runs_reference(mask):
    out, start = [], None
    for i, v in enumerate(mask):
        if v and start is None:
            start = i
        if not v and start is not None:
            out.append((start, i))
            start = None
    if start is not None:
        out.append((start, len(mask)))
    return out


@given(st.lists(st.booleans(), max_size=60))
def test_runs_by_a_loop(mask):
    assert runs(mask) == runs_reference(mask)
    assert runs(np.array(mask, dtype=bool)) == runs_reference(mask)


@given(st.lists(st.booleans(), max_size=60), st.integers(0, 6))
def test_merge_runs_fills_gaps_of_at_most_gap_samples(mask, gap):
    """Merging the runs of a mask = the runs of the mask with every hole of <= gap samples
    between two runs filled."""
    filled = list(mask)
    spans = runs_reference(mask)
    for (a, b), (c, d) in zip(spans, spans[1:]):
        if c - b <= gap:
            filled[b:c] = [True] * (c - b)
    assert merge_runs(spans, gap) == runs_reference(filled)
    assert merge_runs([], gap) == []

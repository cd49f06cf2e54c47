"""Statistics of a study against a direct computation, and the exact merge (issue 15).

The direct computation does not use ``redundancy_map`` or the interval code: it sweeps eps
on a fine grid, keeps the IK solutions whose joints are within the limits and whose forward
position is the target, and measures the feasible set by counting; manipulability is
``sqrt(det(J J^T))`` of the Jacobian by NumPy's determinant.
"""
from fractions import Fraction
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import redkin
from redkin.analysis import Box, ChunkStats, DesignStudy, ExactSum, chunk_statistics, finish, grid
from redkin.kinematics import forward, inverse

SWEEP = 3600                                     # eps samples of the direct measure: 0.1 deg apart
STEP = 2 * math.pi / SWEEP


def direct(arm, P, dead_below, eps_samples):
    """Per target: measure of the best branch by counting eps samples, and the best sampled manipulability."""
    eps = np.linspace(-math.pi, math.pi, SWEEP, endpoint=False)
    sol = inverse.ik_all(arm, P[:, None, :], eps)
    q = sol.q                                                 # (targets, SWEEP, 4 branches, 4)
    qz = np.nan_to_num(q)
    lim = arm.limits
    within = ((qz >= lim[:, 0] - 1e-9) & (qz <= lim[:, 1] + 1e-9)).all(-1)
    hit = np.linalg.norm(forward.position(arm, qz) - P[:, None, None, :], axis=-1) < 1e-9
    ok = np.isfinite(q).all(-1) & within & hit
    mu = ok.sum(1).max(-1) * STEP
    es = np.linspace(-math.pi, math.pi, eps_samples, endpoint=False)
    sol = inverse.ik_all(arm, P[:, None, :], es)
    J = forward.jacobian(arm, np.nan_to_num(sol.q))           # (targets, K, 4, 3, 4)
    det = np.linalg.det(J @ np.swapaxes(J, -1, -2))
    w = np.where(sol.ok, np.sqrt(np.maximum(det, 0.0)), -np.inf).reshape(len(P), -1).max(-1)
    return mu, w


@pytest.fixture(scope="module")
def small():
    arm = grid([0.3], [(0.3, 0.3, 0.2)], limits="lwa")[0]
    box = Box((0.05, -0.3, 0.0), (0.75, 0.3, 0.9))             # reaches past the arm and into its folded zone
    res = 0.15
    P = box.targets(res, 0, box.count(res))
    return arm, box, res, P, direct(arm, P, math.radians(10), 16)


def test_per_target_values_match_the_direct_sweep(small):
    from redkin.analysis.statistics import target_manipulability, target_measures
    arm, box, res, P, (mu, w) = small
    assert 0 < (mu > 0).sum() < len(P)                        # both reachable and unreachable targets
    np.testing.assert_allclose(target_measures(arm, P), mu, atol=8 * STEP)
    got = target_manipulability(arm, P, 16)
    assert np.array_equal(np.isfinite(got), np.isfinite(w))
    np.testing.assert_allclose(got[np.isfinite(w)], w[np.isfinite(w)], rtol=1e-9, atol=1e-12)


def test_study_row_matches_the_direct_statistics(small):
    arm, box, res, P, (mu_d, w_d) = small
    row = DesignStudy(box, [arm], res, chunk_size=7).run(client="process").table()[0]
    from redkin.analysis.statistics import target_measures
    mu = target_measures(arm, P)                              # the exact per-target values ...
    reach = mu > 0
    assert reach.tolist() == (mu_d > 0).tolist()              # ... reach as the sweep sees it
    nx, ny, nz = 5, 4, 6                                       # 0.7/0.15, 0.6/0.15, 0.9/0.15 rounded up
    assert row["targets"] == nx * ny * nz == len(P)
    assert row["reachable"] == reach.sum() / len(P)
    assert row["mean_measure"] == float(sum(map(Fraction, mu[reach])) / int(reach.sum()))  # exact mean
    assert abs(row["mean_measure"] - mu_d[reach].mean()) < 8 * STEP
    assert row["min_measure"] == mu[reach].min()
    dead = mu_d < math.radians(10)
    assert row["dead_share"] == dead.sum() / len(P)
    cell = (0.7 / nx) * (0.6 / ny) * (0.9 / nz)
    assert row["dead_volume"] == pytest.approx(dead.sum() * cell, rel=1e-12)
    assert row["min_manipulability"] == pytest.approx(w_d[np.isfinite(w_d)].min(), rel=1e-9)


def test_no_reachable_target_gives_nan_not_zero():
    arm = redkin.powercube("lwa")
    row = finish(chunk_statistics(arm, [[3.0, 0, 0], [0, 3.0, 0]]), 1e-6)
    assert row["reachable"] == 0.0 and row["dead_share"] == 1.0
    assert all(math.isnan(row[k]) for k in ("mean_measure", "min_measure", "min_manipulability"))


floats = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False) | st.floats(0, 1e-300) | \
    st.floats(0, 7.0) | st.sampled_from([5e-324, -0.0, 0.0, 2.2250738585072014e-308])


@given(st.lists(floats, max_size=60), st.integers(0, 60), st.integers(0, 60))
def test_exact_sum_is_the_exact_sum_in_any_grouping(values, i, j):
    v = np.array(values, dtype=float)
    exact = sum(map(Fraction, values), Fraction(0))
    a, b = sorted((min(i, len(v)), min(j, len(v))))
    parts = [ExactSum.of(v[:a]), ExactSum.of(v[a:b]), ExactSum.of(v[b:])]
    assert ExactSum.of(v).fraction() == exact
    assert ((parts[0] + parts[1]) + parts[2]) == (parts[2] + (parts[0] + parts[1])) == ExactSum.of(v)
    assert float(ExactSum.of(v)) == float(exact)


def test_merge_is_associative_and_the_empty_stats_are_its_identity():
    arm = redkin.powercube("lwa")
    P = Box((0.1, -0.4, 0.0), (0.7, 0.4, 0.8)).targets(0.1, 0, 384)
    whole = chunk_statistics(arm, P)
    parts = [chunk_statistics(arm, P[a:a + 50]) for a in range(0, len(P), 50)]
    left = ChunkStats()
    for s in parts:
        left = left + s
    right = ChunkStats()
    for s in reversed(parts):
        right = s + right
    assert left == right == whole
    assert whole.targets == 384 and 0 < whole.reachable < 384


def test_bad_chunk():
    with pytest.raises(ValueError, match="at most"):
        ExactSum.of(np.zeros((1 << 24) + 1))


def test_e35_the_joint_limits_flip_the_ranking_of_assemblies():
    """E35: over the issue's task box, unlimited joints favour the longer links, the LWA limits the shorter."""
    from redkin.analysis import Box
    box = Box((0.2, -0.3, 0.1), (0.6, 0.3, 0.6))
    links = [(0.3, 0.3, 0.2), (0.3, 0.2, 0.1), (0.3, 0.4, 0.3)]
    mean = {}
    for limits in ("paper", "lwa"):
        res = DesignStudy(box, grid([0.3], links, limits=limits), 0.05).run(client="process")
        mean[limits] = [r["mean_measure"] for r in res.table()]
    assert max(range(3), key=lambda k: mean["paper"][k]) == 2          # (0.3, 0.4, 0.3) with [-pi, pi]
    assert max(range(3), key=lambda k: mean["lwa"][k]) == 1            # (0.3, 0.2, 0.1) with the LWA limits
    assert min(range(3), key=lambda k: mean["lwa"][k]) == 2
    assert round(math.degrees(mean["paper"][2])) == 266 and round(math.degrees(mean["lwa"][2])) == 52


# -- n != 3 links: the sampled phi-grid measure against a direct computation ----------------------------------

def direct_n(arm, P, R):
    """Per target, the valid-point count of the best branch at the phi samples, and the best manipulability.

    The samples: R^(n-2) points of the R_d Kronecker sequence, written out here from its definition
    (alpha_k = g^-k, g the root of g^(d+1) = g + 1 by bisection). Then: peel links 3..n at those angles, the two-link cosine law by ``acos``, the
    joints wrapped to [-pi, pi) and checked against the limits, the end point checked by the
    modified D-H product (``redkin.models.dh``), manipulability by NumPy's determinant of J J^T.
    """
    from redkin.models.dh import Chain, DHRow
    n = len(arm.links)
    L = np.array(arm.links)
    rows = [DHRow(0.0, 0.0, arm.base_height, 0), DHRow(0.0, math.pi / 2, 0.0, 1)]
    rows += [DHRow(L[k], 0.0, 0.0, k + 2) for k in range(n - 1)] + [DHRow(L[-1], 0.0, 0.0, None)]
    chain = Chain(tuple(rows))
    d = n - 2
    lo, hi = 1.0, 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid ** (d + 1) < mid + 1 else (lo, mid)
    alpha = lo ** -np.arange(1.0, d + 1)
    phi = -math.pi + 2 * math.pi * np.mod(0.5 + np.arange(R ** d)[:, None] * alpha, 1.0)       # (G, n - 2)
    counts, best = np.zeros(len(P), int), np.full(len(P), -np.inf)
    for i, (x, y, z) in enumerate(P):
        c = []
        for b in (1.0, -1.0):
            xp = b * math.hypot(x, y) - np.cos(phi) @ L[2:]
            yp = (z - arm.base_height) - np.sin(phi) @ L[2:]
            D = (xp ** 2 + yp ** 2 - L[0] ** 2 - L[1] ** 2) / (2 * L[0] * L[1])
            for e in (1.0, -1.0):
                q3 = e * np.arccos(np.clip(D, -1, 1))
                q2 = np.arctan2(yp, xp) - np.arctan2(L[1] * np.sin(q3), L[0] + L[1] * np.cos(q3))
                absolute = np.column_stack([q2, q2 + q3, phi])
                q = np.column_stack([np.full(len(phi), math.atan2(y, x) + (0 if b > 0 else math.pi)),
                                     q2, np.diff(absolute, axis=1)])
                q = np.mod(q + math.pi, 2 * math.pi) - math.pi
                ok = (np.abs(D) <= 1) & ((q >= arm.limits[:, 0] - 1e-9) & (q <= arm.limits[:, 1] + 1e-9)).all(-1)
                ok &= np.linalg.norm(chain.fk(q)[:, :3, 3] - (x, y, z), axis=-1) < 1e-9
                c.append(int(ok.sum()))
                if ok.any():
                    J = forward.jacobian(arm, q[ok])
                    best[i] = max(best[i], float(np.sqrt(np.maximum(np.linalg.det(J @ np.swapaxes(J, -1, -2)),
                                                                   0)).max()))
        counts[i] = max(c)
    return counts, best


@pytest.mark.parametrize("links, R", [((0.3, 0.25, 0.15, 0.1), 8), ((0.3, 0.2, 0.15, 0.1, 0.1), 4),
                                     ((0.3, 0.3), 1), ((0.25, 0.2, 0.15, 0.1, 0.1, 0.1), 3)])
def test_nlink_statistics_match_the_direct_computation(links, R):
    from redkin.analysis.statistics import sampled_measures
    arm = grid([0.3], [links], limits="lwa")[0]
    n = len(links)
    box = Box((0.05, -0.3, 0.0), (0.75, 0.3, 0.9))
    res = 0.15
    P = box.targets(res, 0, box.count(res))
    c_d, w_d = direct_n(arm, P, R)
    assert 0 < (c_d > 0).sum() < len(P) and len(set(c_d.tolist())) > min(5, R ** (n - 2))   # reached, unreached, many
    c, w = sampled_measures(arm, P, R)
    assert c.tolist() == c_d.tolist()
    assert np.array_equal(np.isfinite(w), np.isfinite(w_d))
    np.testing.assert_allclose(w[np.isfinite(w)], w_d[np.isfinite(w_d)], rtol=1e-9, atol=1e-12)
    d = math.radians(10)
    row = DesignStudy(box, [arm], res, chunk_size=7, phi_samples=R).run(client="process").table()[0]
    cell, full = (2 * math.pi / R) ** (n - 2), R ** (n - 2)
    reach = c_d > 0
    assert row["n_links"] == n and row["targets"] == len(P)
    assert row["reachable"] == reach.mean()
    assert row["mean_measure"] == pytest.approx(c_d[reach].mean() * cell, rel=1e-15)
    assert row["min_measure"] == c_d[reach].min() * cell
    assert row["mean_share"] == pytest.approx(c_d[reach].mean() / full, rel=1e-14)
    assert row["min_share"] == pytest.approx(c_d[reach].min() / full, rel=1e-14)
    assert row["dead_share"] == (c_d / full < d / (2 * math.pi)).mean()
    assert row["min_manipulability"] == pytest.approx(w_d[np.isfinite(w_d)].min(), rel=1e-9)


def test_nlink_chunked_equals_one_shot_exactly():
    cands = grid([0.3], [(0.3, 0.25, 0.15, 0.1), (0.3, 0.3, 0.2)], limits="lwa")
    box = Box((0.05, -0.3, 0.0), (0.75, 0.3, 0.9))
    one = DesignStudy(box, cands, 0.1, chunk_size=1 << 24).run(client="process")
    assert DesignStudy(box, cands, 0.1, chunk_size=13).run(client="process") == one
    r3 = DesignStudy(box, cands[1:], 0.1).run(client="process").table()[0]   # n = 3 alone: the same row
    assert {k: v for k, v in one.table()[1].items() if k != "l5"} == r3 and math.isnan(one.table()[1]["l5"])

"""Candidate ends of the feasible eps sets and the arcs between them (redkin._backend.candidates).

Each candidate must solve one of the closed-form conditions it comes from, checked here
with the geometry computed independently (distances in the arm plane); the compiled kernels
must agree with their NumPy twins; the arcs must partition the circle.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import redkin
from redkin._backend import COMPILED
from redkin._backend import candidates as C
from redkin.redundancy.ranges import candidate_params

PI, TAU = math.pi, 2 * math.pi
needs_numba = pytest.mark.skipif(not COMPILED, reason="Numba kernels not in use: the comparison would be NumPy "
                                                      "against itself")
ARMS = [redkin.powercube("lwa"), redkin.powercube(),
        redkin.Arm(0.25, (0.40, 0.25, 0.15), limits=[(-2.5, 2.0), (-1.2, 2.2), (-2.6, 1.1), (-1.9, 0.7)])]


def targets(n, seed):
    pts = np.random.default_rng(seed).uniform(-0.8, 0.8, (n, 3))
    pts[:3, :2] = 0.0                                    # on the base axis
    return pts


def run(arm, pts, full, twin=False):
    args = (pts, arm.base_height, *arm.links, *candidate_params(arm, full), full)
    return (C.candidates_numpy if twin else C.candidates)(*args)


def residuals(arm, P, cand, full):
    """For every candidate eps: the smallest residual over the conditions it may solve (m^2 or rad).

    (a) |AC|^2 = rho2 (reach, q3 at a limit); (b) q2 = alpha: |C - l2 (cos, sin) alpha| = l3;
    (c) |BD|^2 = delta2: some B with |AB| = l2, |BD|^2 = delta2 has |BC| = l3; (d) A, C, D aligned:
    eps = the direction of AD or its opposite; and with ``full`` (e) A, B, D aligned: (b) with
    alpha = the direction of AD or its opposite."""
    l1, (l2, l3, l4) = arm.base_height, arm.links
    rho2, alpha, delta2 = candidate_params(arm, full)
    out = np.full(cand.shape, np.inf)
    r = np.hypot(P[:, 0], P[:, 1])
    for b, sb in enumerate((1.0, -1.0)):
        m, n = sb * r, P[:, 2] - l1
        th = np.arctan2(n, m)
        e = cand[:, b]                                               # (N, K)
        cx, cy = m[:, None] - l4 * np.cos(e), n[:, None] - l4 * np.sin(e)
        res = [np.abs(cx**2 + cy**2 - rho2[:, None, None]).min(0) if rho2.size else np.inf]
        per_target = [th, th + PI] if full else []                   # (full) A, B, D aligned: q4 stationary
        for a in [np.full_like(th, a) for a in alpha] + per_target:
            res.append(np.abs(np.hypot(cx - l2 * np.cos(a)[:, None], cy - l2 * np.sin(a)[:, None]) - l3))
        R = np.hypot(m, n)
        for d2 in delta2:                                            # B on circle(A, l2) and circle(D, sqrt(d2))
            with np.errstate(invalid="ignore", divide="ignore"):
                ca = np.clip((R**2 + l2**2 - d2) / (2 * l2 * R), -1.0, 1.0)
            for sgn in (1.0, -1.0):
                ang = th + sgn * np.arccos(ca)
                bx, by = l2 * np.cos(ang), l2 * np.sin(ang)
                res.append(np.abs(np.hypot(cx - bx[:, None], cy - by[:, None]) - l3)
                           + np.abs((m - bx)**2 + (n - by)**2 - d2)[:, None])
        d_th = np.abs(np.angle(np.exp(1j * (e - th[:, None]))))
        res.append(np.minimum(d_th, PI - d_th))                      # eps = th or th + pi
        out[:, b] = np.min(np.broadcast_arrays(*res), axis=0)
    return out


@pytest.mark.parametrize("twin", [False, True], ids=["default", "numpy"])
@pytest.mark.parametrize("full", [False, True])
def test_every_candidate_solves_its_condition(twin, full):
    for arm in ARMS:
        P = targets(200, 3)
        cand = run(arm, P, full, twin)
        fin = np.isfinite(cand)
        assert fin.sum() > 1000
        assert np.all((cand[fin] >= -PI) & (cand[fin] < PI))
        res = residuals(arm, P, cand, full)[fin]
        assert np.all(res < 1e-7), (arm.name, res.max())


@needs_numba
@pytest.mark.parametrize("n", [300, 1500], ids=["serial", "parallel"])
def test_numpy_candidates_match_compiled(n):
    arm = redkin.powercube("lwa")
    pts = targets(n, 2)
    for full in (False, True):
        a = np.sort(run(arm, pts, full, twin=True), axis=-1)
        b = np.sort(run(arm, pts, full), axis=-1)
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        np.testing.assert_allclose(a, b, atol=1e-6, equal_nan=True)


def arcs_reference(c):
    """The arcs of every row by a plain loop: the circle cut at the row's distinct candidates."""
    out = []
    for i in range(c.shape[0]):
        for b in range(2):
            v = sorted(x for x in c[i, b] if x == x)
            if not v:
                out.append((-PI, PI, 2 * i + b))
                continue
            cuts = v + [v[0] + TAU]
            out += [(x, y, 2 * i + b) for x, y in zip(cuts[:-1], cuts[1:]) if y > x]
    return out


def test_arcs_partition_the_circle():
    rng = np.random.default_rng(5)
    c = rng.uniform(-PI, PI, (200, 2, 9))
    c[rng.random(c.shape) < 0.3] = np.nan                          # missing candidates
    c[:, :, 8] = c[:, :, 0]                                        # repeated ones
    c[:5] = np.nan                                                 # rows without any: the whole circle
    c = np.sort(c, axis=-1)
    for impl in (C.arcs, C.arcs_numpy):
        lo, hi, rows = impl(c)
        assert list(zip(lo.tolist(), hi.tolist(), rows.tolist())) == arcs_reference(c)
        np.testing.assert_allclose(np.bincount(rows, hi - lo, minlength=400), TAU, rtol=0, atol=1e-12)
        assert np.all(hi > lo)


def test_one_targets_sort_is_ndarray_sort():
    """range_point's insertion sort (NaN last) against numpy's sort: numbers, NaNs, signed zeros and ties."""
    rng = np.random.default_rng(5)
    for t in range(400):
        n = int(rng.integers(0, 30))
        if t % 2:
            c = rng.choice([np.nan, 0.0, -0.0, 1.0, -2.0, 3.5], n)
        else:
            c = np.where(rng.uniform(size=n) < 0.3, np.nan, rng.normal(size=n))
        got = c.copy()
        C.sort_nan_last(got)
        np.testing.assert_array_equal(got, np.sort(c))

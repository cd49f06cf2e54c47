"""The exact eps sets, joint ranges, maps, nearest IK and n-link slices of arms with a lateral offset d and a base
transform (issue 20), against dense scans of eps whose valid configurations are fed back through the transform
product of tests/offset_arms.py (independent of redkin's FK)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from redkin import kinematics as K
from redkin.kinematics import BRANCHES
from redkin.models import ArmModel
from redkin.redundancy import (joint_ranges, ik_nearest, redundancy_map, redundant_range, redundant_ranges,
                               region_slices)

from offset_arms import ARMS, T_FLAT, configs, ref_points, ref_position

PI, TAU = math.pi, 2 * math.pi
LIMITED = ArmModel(0.3, (0.3, 0.3, 0.2), limits=[(-2.9, 2.9), (-1.9, 2.1), (-2.5, 2.5), (-2.0, 2.0)],
                   lateral_offset=0.08, base_transform=ARMS["d<0, T"].base_transform)
OFFSET_ARMS = {"LIMITED": LIMITED, **{k: ARMS[k] for k in ("d", "d<0, T", "d, T, limits", "a", "a<0, d, T, limits")},
               "LIMITED, a": ArmModel(0.3, (0.3, 0.3, 0.2), limits=LIMITED.limits, radial_offset=0.0306,
                                      lateral_offset=0.08, base_transform=LIMITED.base_transform)}


def ends(rr, j):
    """(end, inward direction, length) of every interval end of branch j (none for the full circle)."""
    return [e for lo, hi in rr.intervals(j) if hi - lo < TAU for e in ((lo, 1.0, hi - lo), (hi, -1.0, hi - lo))]


def bisect_transitions(arm, p, rr, delta=1e-9, iters=48):
    """Bisect the IK validity across every interval end: |transition - end| (rad) where the bracket is clean."""
    rows = [(j, e, s, ln) for j in range(4) for e, s, ln in ends(rr, j)]
    if not rows:
        return np.zeros(0)
    j, e, s, ln = (np.array(v) for v in zip(*rows))
    h = np.minimum(delta, ln / 3)
    a, b = e + s * h, e - s * h
    idx = np.arange(j.size)
    good = K.ik_all(arm, p, a).ok[idx, j] & ~K.ik_all(arm, p, b).ok[idx, j]
    a, b, j, e = a[good], b[good], j[good], e[good]
    idx = np.arange(j.size)
    for _ in range(iters):
        m = 0.5 * (a + b)
        v = K.ik_all(arm, p, m).ok[idx, j]
        a, b = np.where(v, m, a), np.where(v, b, m)
    return np.abs(0.5 * (a + b) - e)


def scan(arm, p, n):
    """Validity of every branch on n eps samples, each valid configuration checked by the reference FK."""
    eps = np.linspace(-PI, PI, n, endpoint=False)
    sol = K.ik_all(arm, p, eps)
    for k in range(4):
        for qk in sol.q[sol.ok[:, k], k][:: max(1, n // 200)]:
            assert np.linalg.norm(ref_points(arm, qk)[0][-1] - p) <= 1e-9
    return eps, sol.ok


def targets(arm, seed):
    """Reachable targets (from configurations in the limits), one near the offset cylinder, one inside it (for d = 0
    both on the yaw axis: q1 free)."""
    p = list(ref_position(arm, configs(arm, 4, seed)))
    T = np.eye(4) if arm.base_transform is None else arm.base_transform
    d = abs(arm.lateral_offset)
    for r in (1.0001 * d, 0.5 * d):
        p.append(T[:3, :3] @ [r * math.cos(0.3), r * math.sin(0.3), 0.5] + T[:3, 3])
    return p


@pytest.mark.parametrize("name", sorted(OFFSET_ARMS))
def test_exact_sets_agree_with_a_dense_scan(name):
    arm = OFFSET_ARMS[name]
    n = 200_000
    step = TAU / n
    for i, p in enumerate(targets(arm, 1)):
        rr = redundant_range(arm, p)
        eps, ok = scan(arm, p, n)
        got = rr.contains(eps)
        for j in range(4):
            bad = eps[ok[:, j] != got[:, j]]
            e = np.array([x for x, _, _ in ends(rr, j)])
            if bad.size:
                assert e.size, (name, i, j, bad.size)
                dist = np.abs((bad[:, None] - e[None, :] + PI) % TAU - PI).min(axis=1)
                assert dist.max() <= 2 * step, (name, i, j, dist.max())
            assert abs(ok[:, j].mean() * TAU - rr.measure()[j]) <= (len(e) + 1) * step
        if i == 5 and arm.lateral_offset != 0.0:       # inside the offset cylinder: nothing (d = 0: on the axis)
            assert rr.empty
        err = bisect_transitions(arm, p, rr)
        assert np.all(err <= 1e-12), (name, i, err.max() if err.size else None)


@pytest.mark.parametrize("name", sorted(OFFSET_ARMS))
def test_batch_sets_and_the_map(name):
    arm = OFFSET_ARMS[name]
    rng = np.random.default_rng(2)
    P = np.concatenate([ref_position(arm, configs(arm, 300, 3)), rng.uniform(-0.8, 0.8, (300, 3))])
    rrs = redundant_ranges(arm, P)                      # 600 targets: the vectorised pipeline
    small = redundant_ranges(arm, P[:100])              # the fused kernel
    assert all(a == b for a, b in zip(rrs, small))
    assert all(rrs[i] == redundant_range(arm, P[i]) for i in range(0, 600, 37))
    np.testing.assert_allclose(redundancy_map(arm, P), np.array([r.measure() for r in rrs]), atol=1e-12)


@pytest.mark.parametrize("name", sorted(OFFSET_ARMS))
def test_joint_ranges_against_dense_sampling(name):
    """Min/max of every joint against dense samples of each feasible piece (and points geometrically close to
    its ends, where a joint can move fast)."""
    arm = OFFSET_ARMS[name]
    span = arm.limits[:, 1] - arm.limits[:, 0]
    near = np.logspace(-14, -3, 200)
    checked = 0
    for p in targets(arm, 4)[:4]:
        jr = joint_ranges(arm, p, (-2.0, 1.5))
        for k in range(4):
            es = [np.concatenate([np.linspace(a, b, 50_001), a + near[near < b - a], b - near[near < b - a]])
                  for a, b in jr.pieces[k]]
            if not es:
                assert np.isnan(jr.lo[k]).all()
                continue
            sol = K.ik(arm, p, np.concatenate(es), *BRANCHES[k])
            q = sol.q[sol.ok]
            for j in range(4):
                if span[j] >= TAU:                       # the reported value may jump at +-pi: not comparable
                    continue
                np.testing.assert_allclose([jr.lo[k, j], jr.hi[k, j]], [q[:, j].min(), q[:, j].max()], atol=1e-6)
                checked += 1
    assert checked or (span >= TAU).all()


@pytest.mark.parametrize("name", sorted(OFFSET_ARMS))
def test_nearest_ik_is_a_solution_no_farther_than_any_sample(name):
    arm = OFFSET_ARMS[name]
    q = configs(arm, 12, 5)
    p = ref_position(arm, q)
    seeds = q + np.random.default_rng(6).normal(0, 0.3, q.shape)
    seeds = np.clip(seeds, arm.limits[:, 0], arm.limits[:, 1])
    sol = ik_nearest(arm, p, seeds)
    eps = np.linspace(-PI, PI, 20_001)
    for i in range(q.shape[0]):
        assert sol.ok[i]
        assert np.linalg.norm(ref_points(arm, sol.q[i])[0][-1] - p[i]) <= 1e-9
        s = K.ik_all(arm, p[i], eps, q1_hint=seeds[i, 0], q2_hint=seeds[i, 1])
        dq = s.q - seeds[i]
        span = arm.limits[:, 1] - arm.limits[:, 0]
        dq = np.where(span >= TAU, np.remainder(dq + PI, TAU) - PI, dq)
        best = np.nanmin(np.where(s.ok, np.linalg.norm(dq, axis=-1), np.inf))
        assert sol.distance[i] <= best + 1e-9


def test_four_link_slices_with_offsets():
    arm = ArmModel(0.3, (0.3, 0.25, 0.2, 0.15), lateral_offset=0.04, base_transform=T_FLAT)
    p = ref_position(arm, configs(arm, 1, 7))[0]
    phi4 = np.array([-1.0, 0.3, 2.0])
    sl = region_slices(arm, p, phi4)
    e3 = np.linspace(-PI, PI, 100_000, endpoint=False)
    for k, f4 in enumerate(phi4):
        sol = K.ik_all(arm, p, phi=np.stack([e3, np.full_like(e3, f4)], axis=-1))
        for b in range(4):
            inside = np.zeros(e3.size, dtype=bool)
            for lo, hi in sl[k][b]:
                inside |= lo + np.mod(e3 - lo, TAU) <= hi
            bad = e3[inside != sol.ok[:, b]]
            assert bad.size <= 4 * (len(sl[k][b]) + 1), (k, b, bad.size)

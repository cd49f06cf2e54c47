"""ik_all against an independent reference on 10^5 random targets (issue 8).

Independent of redkin's IK and of forward.py: positions come from the D-H
product of the arm's Table-1 chain (``arm.chain()``, redkin.models.dh, eqs. 5-11);
reach and the joints come from the law of cosines with arccos, written here; limits
are checked with a tolerance here. ``benchmarks/bench_kinematics.py --validate``
runs the same checks on 10^6 targets.

* completeness: for random q within the limits, p = D-H(q) and eps = q2 + q3 + q4,
  some branch is valid with q equal to the generating q mod 2 pi;
* soundness: for random (p, eps) in a box round the workspace, every valid branch
  reproduces p (D-H) and eps, within the limits; every invalid branch is out of
  reach or has a joint with no equivalent inside its limits (by the reference),
  except for the few cases the reference cannot decide (within its tolerances of
  a boundary), which are counted and bounded.
"""
from __future__ import annotations

import numpy as np
import pytest

import redkin
from redkin import Arm
from redkin.kinematics import BRANCHES

N = 100_000
PI, TAU = np.pi, 2 * np.pi


def dh_position(arm, q):
    """End point by the product of the D-H transforms (arm.chain(), independent of forward.py)."""
    return arm.chain().fk(q)[..., :3, 3]


def angdiff(a, b):
    return np.pi - np.mod(np.pi - (a - b), TAU)


def distance_to_limits(arm, q):
    """Signed distance (rad) of each joint angle's nearest equivalent (mod 2 pi) to its limit interval:
    <= 0 inside, > 0 outside. q (..., 4)."""
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    best = np.full(q.shape, np.inf)
    for k in range(-3, 4):                    # limits span at most 4 pi: these equivalents are enough
        v = q + k * TAU
        best = np.minimum(best, np.maximum(lo - v, v - hi))
    return best


def reference_branches(arm, p, eps):
    """Per branch: (c3, q (N, 4)) by the law of cosines with arccos (written here, independent of redkin)."""
    l1 = arm.base_height
    l2, l3, l4 = arm.links
    r = np.hypot(p[:, 0], p[:, 1])
    out = []
    for base, elbow in BRANCHES:
        xp = base * r - l4 * np.cos(eps)
        yp = p[:, 2] - l1 - l4 * np.sin(eps)
        c3 = (xp ** 2 + yp ** 2 - l2 ** 2 - l3 ** 2) / (2 * l2 * l3)
        q3 = elbow * np.arccos(np.clip(c3, -1, 1))
        q2 = np.arctan2(yp, xp) - np.arctan2(l3 * np.sin(q3), l2 + l3 * np.cos(q3))
        q1 = np.arctan2(p[:, 1], p[:, 0]) + (PI if base < 0 else 0.0)
        out.append((c3, np.stack([q1, q2, q3, eps - q2 - q3], axis=-1)))
    return out


ARMS = {
    "paper": redkin.powercube(),
    "lwa": redkin.powercube("lwa"),
    "odd": Arm(0.21, (0.37, 0.22, 0.13), limits=[(-2.5, 1.0), (-0.3, 2.9), (-2.8, -0.1), (0.2, 6.0)], name="odd"),
}


@pytest.mark.parametrize("name", sorted(ARMS))
def test_every_configuration_is_found(name):
    check_complete(ARMS[name], N, seed=8)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_valid_means_valid_and_invalid_means_invalid(name):
    undecided = check_sound(ARMS[name], N, seed=88)
    print(f"{name}: {undecided} of {4 * N} branch checks undecided by the reference")
    assert undecided <= 0.01 * 4 * N, undecided


def check_complete(arm, n, seed):
    """Completeness on n random configurations within the limits (asserts); returns n."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (n, 4))
    p = dh_position(arm, q)
    eps = q[:, 1:].sum(axis=1)
    sol = arm.ik_all(p, eps)
    d = np.abs(angdiff(sol.q, q[:, None, :])).max(axis=-1)            # (N, 4) per branch, NaN if invalid
    d = np.where(sol.ok, d, np.inf)
    best = d.min(axis=1)
    # near full stretch or fold (|sin q3| small) the branches meet, and near the base axis (m small) q1 is
    # ill-conditioned in p: there the angles may differ more, and the end point must still be p
    m = np.hypot(p[:, 0], p[:, 1])
    ill = (np.abs(np.sin(q[:, 2])) < 1e-4) | (m < 1e-4)
    assert best[~ill].max() <= 1e-9, f"worst {best[~ill].max():.3g} rad at q={q[~ill][best[~ill].argmax()]}"
    assert np.isfinite(best).all()            # a valid branch for every configuration: 0 missed
    i = np.flatnonzero(ill)
    k = d[i].argmin(axis=1)
    np.testing.assert_allclose(dh_position(arm, sol.q[i, k]), p[i], rtol=0, atol=1e-12)
    assert best[i].max(initial=0) <= 1e-5
    return n


def check_sound(arm, n, seed):
    """Soundness on n random (p, eps) (asserts); returns the number of branch checks the reference leaves undecided."""
    rng = np.random.default_rng(seed)
    R = arm.reach
    p = rng.uniform([-R, -R, arm.base_height - R], [R, R, arm.base_height + R], (n, 3)) * 1.05
    eps = rng.uniform(-PI, PI, n)
    sol = arm.ik_all(p, eps)
    ref = reference_branches(arm, p, eps)
    undecided = 0
    for k, (c3, qr) in enumerate(ref):
        ok = sol.ok[:, k]
        qk = sol.q[:, k]
        # valid: p by the D-H product, eps, limits (clipped onto them: exactly inside)
        v = np.flatnonzero(ok)
        np.testing.assert_allclose(dh_position(arm, qk[v]), p[v], rtol=0, atol=1e-12)
        assert np.abs(angdiff(qk[v, 1:].sum(-1), eps[v])).max(initial=0) <= 1e-12
        assert np.all((qk[v] >= arm.limits[:, 0]) & (qk[v] <= arm.limits[:, 1]))
        assert np.isnan(qk[~ok]).all()
        # invalid: out of reach, or some joint with no equivalent inside its limits (reference)
        reach_margin = np.abs(c3) - 1.0                                  # > 0 out of reach
        lim_margin = distance_to_limits(arm, qr).max(axis=-1)            # > 0 some joint out of limits
        sure_out = (reach_margin > 1e-9) | ((reach_margin < -1e-9) & (lim_margin > 1e-6))
        sure_in = (reach_margin < -1e-9) & (lim_margin < -1e-6)
        r = np.hypot(p[:, 0], p[:, 1])
        sure_in &= r > 1e-9                                              # (the base axis: q1 from the hint)
        missed = sure_in & ~ok
        false = sure_out & ok
        assert not missed.any(), f"branch {BRANCHES[k]}: {missed.sum()} reachable targets marked invalid"
        assert not false.any(), f"branch {BRANCHES[k]}: {false.sum()} unreachable targets marked valid"
        undecided += int((~sure_out & ~sure_in).sum())
        # the invalid ones say why
        st = sol.status[~ok, k]
        assert np.all(st >= int(redkin.Status.TOO_FAR))
    return undecided

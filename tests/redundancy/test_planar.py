"""Redundant sets of n-link arms (redundancy/planar.py): the n = 4 region against dense sampling of the
IK (disagreements only next to a slice end, the area within its stated error and the Monte-Carlo
error), n = 3 as today's exact intervals, the sampled set for n >= 5. (10^6 samples: benchmarks/bench_nlink.py.)"""
from __future__ import annotations

import math

import numpy as np
import pytest

import redkin
from redkin.kinematics import ik_all_n
from redkin.redundancy import RedundantRegion, SampledSet, redundant_set

LIM4 = [(-3.1415, 3.1415)] + [(-1.97, 1.97)] * 4
ARM4 = redkin.YawPlanarArm(0.30, (0.30, 0.30, 0.20, 0.15), LIM4, name="lwa4")
TARGETS = [(0.5, 0.0, 0.4), (0.2, 0.3, 0.9), (-0.3, 0.1, 0.1)]


def distance_to_ends(region, phi3, phi4, branch):
    """The phi3-distance of each sample to the nearest end of its own exact slice (rad)."""
    out = np.full(phi3.shape, np.inf)
    for i, (e, f) in enumerate(zip(phi3, phi4)):
        for lo, hi in region.slice(f, branch):
            for end in (lo, hi):
                out[i] = min(out[i], abs((e - end + math.pi) % (2 * math.pi) - math.pi))
    return out


@pytest.mark.parametrize("p", TARGETS)
def test_region_against_sampling(p, rng):
    reg = redundant_set(ARM4, p, slices=360)
    assert isinstance(reg, RedundantRegion)
    N = 20_000
    phi = rng.uniform(-math.pi, math.pi, (N, 2))
    phi[: N // 2, 1] = reg.phi4[rng.integers(0, 360, N // 2)]            # half on the stored slices
    ok = ik_all_n(ARM4, p, phi).ok
    inside = reg.contains(phi[:, 0], phi[:, 1])
    for b in range(4):
        bad = np.flatnonzero(ok[:, b] != inside[:, b])
        if bad.size:                                                     # only next to the boundary
            assert distance_to_ends(reg, phi[bad, 0], phi[bad, 1], b).max() < 1e-9
        mc = ok[:, b].mean() * (2 * math.pi) ** 2
        se = math.sqrt(max(ok[:, b].mean() * (1 - ok[:, b].mean()), 1e-12) / N) * (2 * math.pi) ** 2
        assert abs(reg.area(b) - mc) <= 4 * se + 2 * reg.area_error(b) + 1e-9
        assert reg.area_error(b) < 0.01 * (2 * math.pi) ** 2


def test_slices_boundary_and_empty():
    reg = redundant_set(ARM4, TARGETS[0], slices=120)
    k = 40
    exact = reg.slice(reg.phi4[k], (1, 1))
    assert exact == list(reg.slices[k][0])
    bd = reg.boundary((1, 1))
    assert bd.shape[1] == 2 and len(bd) > 100 and np.all(np.abs(bd) <= math.pi)
    # boundary points are where the IK validity changes along phi3
    e = 1e-7
    for f3, f4 in bd[::17]:
        a, b = ik_all_n(ARM4, TARGETS[0], [(f3 - e, f4), (f3 + e, f4)]).ok[:, 0]
        assert a != b
    far = redundant_set(ARM4, (2.0, 0.0, 0.3), slices=36)
    assert far.empty and far.area(0) == 0.0


def test_n3_and_n5():
    arm = redkin.powercube("lwa")
    assert redundant_set(arm, [0.45, 0, 0.35]) == redkin.redundant_range(arm, [0.45, 0, 0.35])
    s = redundant_set(ARM4, TARGETS[0], slices=180)
    samp = redkin.redundancy.sampled_set(ARM4, TARGETS[0], resolution=180)   # n = 4 sampled: the same area
    assert isinstance(samp, SampledSet) and math.degrees(samp.resolution) == 2.0
    np.testing.assert_allclose(samp.volume(), [s.area(b) for b in range(4)], atol=0.15)
    arm5 = redkin.YawPlanarArm(0.3, (0.3, 0.25, 0.2, 0.15, 0.1), [(-3.1415, 3.1415)] + [(-1.97, 1.97)] * 5)
    s5 = redundant_set(arm5, [0.5, 0.1, 0.4], resolution=24)
    assert isinstance(s5, SampledSet) and s5.mask.shape == (24, 24, 24, 4)
    assert 0 < s5.fraction()[0] < 1
    with pytest.raises(ValueError, match="no redundant parameter"):
        redundant_set(redkin.YawPlanarArm(0.3, (0.3, 0.3)), [0.3, 0, 0.3])

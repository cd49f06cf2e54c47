"""The n-link self-clearance kernel (redkin._backend.nlink_distance) against coal on capsules placed by an
independent FK (the transform product of tests/offset_arms.py), against its NumPy twin, and its bound-skipping
decision (self_free_q) against the exact test, for arms of 3 to 6 links with offsets, base transforms and floors."""
import math

import numpy as np
import pytest

from offset_arms import T_TILT, ref_points
from redkin._backend import COMPILED
from redkin._backend import nlink_distance as K
from redkin.models import ArmModel
from redkin.obstacles import FLOOR, Plane
from redkin.obstacles.selfcollision import (chain_points, nlink_pack, numpy_self_clearances, pack_floor,
                                            q_self_clearances, self_pairs, self_rates)

pytestmark = pytest.mark.skipif(not COMPILED, reason="the compiled kernels (Numba) are not in use")

ARMS = {
    "n4": ArmModel(0.3, (0.3, 0.3, 0.2, 0.15), link_radii=[0.05] * 5),
    "n4 d": ArmModel(0.3, (0.3, 0.3, 0.2, 0.15), lateral_offset=0.04, link_radii=[0.05, 0.04, 0.04, 0.03, 0.03]),
    "n5 a, d, T": ArmModel(0.3, (0.3, 0.25, 0.2, 0.15, 0.1), lateral_offset=0.03, radial_offset=-0.02,
                           base_transform=T_TILT, link_radii=[0.045, 0.04, 0.04, 0.035, 0.03, 0.03]),
    "n6 a": ArmModel(0.25, (0.2, 0.2, 0.15, 0.15, 0.1, 0.1), radial_offset=0.03),
    "n3 a, d, T": ArmModel(0.25, (0.3, 0.25, 0.15), radial_offset=0.04, lateral_offset=-0.05, base_transform=T_TILT,
                           link_radii=(0.03, 0.025, 0.02, 0.015)),
}
IDS = sorted(ARMS)
FLOORS = {"z <= 0": FLOOR, "tilted": Plane((0.1, -0.2, 1.0), 0.03), "none": None}


def postures(arm, count, seed):
    """Random postures, and folded ones (every planar joint within 0.3 rad of +-pi, or some of them)."""
    rng = np.random.default_rng(seed)
    n = len(arm.links)
    q = rng.uniform(-math.pi, math.pi, (2 * count, 1 + n))
    fold = rng.choice([-1.0, 1.0], (count, n)) * (math.pi - rng.uniform(0.0, 0.3, (count, n)))
    pick = rng.random((count, n)) < 0.5
    pick[:, 1] = True
    q[count:, 1:] = np.where(pick, fold, q[count:, 1:])
    return q


def coal_self(arm, q, floor):
    """The self-clearances of one configuration by coal: the column (O-C and C-A with an offset) and the links
    as capsules on :func:`ref_points`, every pair sharing no joint, then each link against the floor."""
    coal = pytest.importorskip("coal")
    from coal_oracle import capsule, distance, frame
    pts = ref_points(arm, q)[0]
    T = np.eye(4) if arm.base_transform is None else arm.base_transform
    top = (T @ np.array([0.0, 0.0, arm.base_height, 1.0]))[:3]
    offset = arm.radial_offset != 0.0 or arm.lateral_offset != 0.0
    segs = [[(pts[0], top), (top, pts[1])] if offset else [(pts[0], pts[1])]]
    segs += [[(pts[k], pts[k + 1])] for k in range(1, len(pts) - 1)]
    r = arm.link_radii
    n = len(arm.links)
    out = [min(distance(*capsule(*sa, r[a]), *capsule(*sb, r[b])) for sa in segs[a] for sb in segs[b])
           for a, b in self_pairs(n)]
    for k in range(1, n + 1):
        if floor is None:
            out.append(math.inf)
        else:
            out.append(distance(*capsule(*segs[k][0], r[k]), coal.Halfspace(np.array(floor.normal), floor.offset),
                                frame()))
    return np.array(out)


@pytest.mark.parametrize("name", IDS)
def test_against_coal(name):
    pytest.importorskip("coal")
    arm = ARMS[name]
    q = postures(arm, 40, 1)
    for fname, floor in FLOORS.items():
        ours = q_self_clearances(arm, q, floor)
        ref = np.array([coal_self(arm, qi, floor) for qi in q])
        assert ours.shape == ref.shape
        fin = np.isfinite(ref)
        assert np.array_equal(fin, np.isfinite(ours))
        pos = fin & (ref > 1e-6)
        assert np.count_nonzero(ref < -1e-6) > 20 and pos.sum() > 0.3 * fin.sum(), (name, fname)   # both sides
        assert np.abs(ours - ref)[pos].max() <= 1e-9, (name, fname)
        deep = fin & (np.abs(ref) > 1e-6)
        assert np.all(np.sign(ours[deep]) == np.sign(ref[deep])), (name, fname)
        assert np.abs(ours - ref)[fin & (ref < -1e-6)].max() <= 1e-6, (name, fname)


@pytest.mark.parametrize("name", IDS)
def test_compiled_kernel_is_the_numpy_twin(name):
    arm = ARMS[name]
    q = postures(arm, 300, 2)
    bad = q.copy()
    bad[5, 1] = np.nan                                     # a failed IK's row: NaN out (the twin refuses NaN)
    for floor in FLOORS.values():
        got = K.self_clearances_q(bad, *nlink_pack(arm, pack_floor(floor)))
        ref = numpy_self_clearances(arm, chain_points(arm, q), floor)
        keep = np.arange(q.shape[0]) != 5
        np.testing.assert_allclose(got[keep], ref[keep], rtol=0, atol=1e-12)
        assert np.isnan(got[5]).all()


@pytest.mark.parametrize("name", IDS)
def test_self_free_decides_as_the_exact_test(name):
    """self_free_q: exactly ``ok`` and min(clearances) >= 0 on lines through the collision boundary, shuffled
    lines and points scattered near earlier ones (its known configurations, kept in ``par`` from call to call),
    and it computes fewer clearances than it decides; a free configuration decided again is not computed again."""
    arm = ARMS[name]
    floor = Plane((0.1, -0.2, 1.0), 0.03)
    par, pairs = nlink_pack(arm, pack_floor(floor), self_rates(arm), 4)
    rng = np.random.default_rng(7)
    nj = 1 + len(arm.links)
    decided = computed = 0
    for _ in range(30):
        a, b = rng.uniform(-math.pi, math.pi, (2, nj))
        line = a + np.linspace(0.0, 0.25, int(rng.integers(1, 2000)))[:, None] * (b - a)
        for q in (line, line[rng.permutation(line.shape[0])], line[:1] + rng.normal(0, 0.01, (7, nj))):
            q = np.ascontiguousarray(q)
            ok = rng.random(q.shape[0]) < 0.9
            want = ok & (q_self_clearances(arm, q, floor).min(axis=-1) >= 0.0)
            before = K.computed(par)
            assert np.array_equal(K.self_free_q(q, ok, par, pairs), want)
            if q is line:                              # in order: the last one computed bounds the next ones
                decided += int(ok.sum())
                computed += K.computed(par) - before
    assert 0 < computed < 0.5 * decided
    clear = q_self_clearances(arm, line, floor).min(axis=-1)
    one = np.ascontiguousarray(line[np.argmax(clear)][None])
    if clear.max() > 0:
        K.self_free_q(one, np.ones(1, bool), par, pairs)
        before = K.computed(par)
        assert K.self_free_q(one, np.ones(1, bool), par, pairs)[0] and K.computed(par) == before


def test_one_signature_whatever_the_layout():
    """Strided and read-only inputs are normalised by the wrappers: one compiled version."""
    arm = ARMS["n5 a, d, T"]
    q = postures(arm, 20, 3)
    view = np.repeat(q, 2, axis=0)[::2]
    view.flags.writeable = False
    a = K.self_clearances_q(view, *nlink_pack(arm, pack_floor(FLOOR)))
    np.testing.assert_array_equal(a, q_self_clearances(arm, q, FLOOR))
    assert len(K._self_q.signatures) == 1

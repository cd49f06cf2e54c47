"""Arms without offsets (radial_offset = lateral_offset = 0, base_transform None) give the numbers of the code before
the offsets, bit for bit (issue 20, Build 1): every array of tests/kinematics/data/make_reference.py,
stored by running that script on main at 92bf3b5, recomputed now and compared exactly (equal values,
NaN where NaN, the same sign of zero)."""
from __future__ import annotations

import os
import sys

import numpy as np
import pytest

from redkin._backend import COMPILED

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
sys.path.insert(0, HERE)
import make_reference as M  # noqa: E402

REF = np.load(os.path.join(HERE, f"reference_no_offset_{'numba' if COMPILED else 'numpy'}.npz"))


@pytest.fixture(scope="module")
def now():
    return M.compute(M.arms())


def test_the_reference_arms_have_no_offsets():
    for arm in M.arms():
        assert arm.lateral_offset == 0.0 and arm.radial_offset == 0.0 and arm.base_transform is None
        assert not arm.has_offsets and arm.packed.shape == (3 + 3 * arm.n_links,)


def test_zero_offsets_given_explicitly_are_the_arm_without_them():
    """radial_offset = 0.0 (and -0.0) is the paper's arm: equal, the same packed geometry, so the same kernels."""
    import dataclasses
    for arm in M.arms():
        for z in (0.0, -0.0):
            b = dataclasses.replace(arm, radial_offset=z, lateral_offset=z)
            assert b == arm and np.array_equal(b.packed, arm.packed) and b.packed.shape == arm.packed.shape


#: The joint ranges (``*_jr_lo``/``*_jr_hi``) are no longer hulls: since issue 21 they are cyclic interval sets
#: (arcs through +-pi, unions of pieces), checked against dense sampling in tests/redundancy/test_joints.py.
CHANGED_BY_DESIGN = {k for k in REF.files if "_jr_" in k}


#: With Numba, position, fk and jacobian of a batch come from the one forward kernel since issue 23
#: (redkin/_backend/forward.py, the same path as one configuration): its link sums run in link order, the
#: operations of the one-configuration path stored here (``*_position1``, still bit for bit), where the
#: stored batch took a NumPy dot product that rounds differently (by at most 1 ulp: 2.2e-16 m for values < 2 m).
ONE_PATH = {f"{arm}_{what}" for arm in ("paper", "lwa", "five") for what in ("position", "fk", "jacobian")
            if f"{arm}_{what}" in REF.files} if COMPILED else set()


@pytest.mark.parametrize("key", sorted(ONE_PATH))
def test_one_path_batch_within_an_ulp_and_equal_to_the_one_configuration_path(now, key):
    a, b = np.asarray(now[key]), REF[key]
    assert a.shape == b.shape and a.dtype == b.dtype, key
    np.testing.assert_allclose(a, b, rtol=0, atol=2.3e-16)
    one = key.replace("_position", "_position1")
    if one != key and one in REF.files:
        assert np.array_equal(a[:len(REF[one])], REF[one]), key


@pytest.mark.parametrize("key", sorted(set(REF.files) - CHANGED_BY_DESIGN - ONE_PATH))
def test_bit_for_bit(now, key):
    a, b = np.asarray(now[key]), REF[key]
    assert a.shape == b.shape and a.dtype == b.dtype, key
    assert np.array_equal(a, b, equal_nan=True), key
    if a.dtype.kind == "f":
        assert np.array_equal(np.signbit(a), np.signbit(b)), key

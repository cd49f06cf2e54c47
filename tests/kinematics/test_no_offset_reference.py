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


@pytest.mark.parametrize("key", sorted(set(REF.files) - CHANGED_BY_DESIGN))
def test_bit_for_bit(now, key):
    a, b = np.asarray(now[key]), REF[key]
    assert a.shape == b.shape and a.dtype == b.dtype, key
    assert np.array_equal(a, b, equal_nan=True), key
    if a.dtype.kind == "f":
        assert np.array_equal(np.signbit(a), np.signbit(b)), key

"""Shared fixtures and hypothesis strategies for the redkin test suite.

Hypothesis runs with a modest example budget and no deadline (the first call of
the Numba kernel compiles it; no test here is a timing test). Select another
profile with ``--hypothesis-profile=thorough`` for a longer search.

Strategies are importable from test modules: ``from conftest import joint_angles``.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

import redkin
from redkin import Arm

settings.register_profile(
    "redkin", max_examples=100, deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
settings.register_profile("thorough", max_examples=1000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.load_profile("redkin")

PI = math.pi
TAU = 2 * math.pi

#: Link lengths of the paper's Table 2 (cm -> m): l1, l2, l3, l4.
L1, L2, L3, L4 = 0.30, 0.30, 0.30, 0.20


def angle(lo=-PI, hi=PI):
    """A finite float angle in [lo, hi] (rad)."""
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def joint_angles(lo=-PI, hi=PI):
    """A (4,) array of joint angles, each in [lo, hi] (rad); lo/hi may be (4,) sequences."""
    los = lo if np.ndim(lo) else [lo] * 4
    his = hi if np.ndim(hi) else [hi] * 4
    return st.tuples(*(angle(a, b) for a, b in zip(los, his))).map(np.array)


def angdiff(a, b):
    """Signed difference a - b of angles wrapped to (-pi, pi] (elementwise)."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return np.pi - np.mod(np.pi - d, TAU)


@pytest.fixture
def arm():
    """The paper's PowerCube arm (Table 2), limits [-pi, pi]."""
    return redkin.powercube()


@pytest.fixture
def lwa():
    """The PowerCube with the SCHUNK LWA URDF limits (pitch joints +-1.97 rad)."""
    return redkin.powercube("lwa")


@pytest.fixture
def asym():
    """An arm with l2 != l3, so the reach has an inner boundary |l2 - l3| > 0."""
    return Arm(base_height=0.25, links=(0.40, 0.25, 0.15), name="asym")


@pytest.fixture
def rng():
    """A seeded generator: vectorised checks over many random q are reproducible."""
    return np.random.default_rng(20261213)

"""Shared fixtures and hypothesis strategies for the redkin test suite.

Hypothesis runs with a modest example budget, no deadline (the first call of
the Numba kernel compiles it; no test here is a timing test) and derandomized:
each test draws the same examples on every run and machine (seeded from the
test's name), so the suite is deterministic and a fresh clone meets no example
an earlier run did not. The known weak points are explicit ``@example``s and
sampled edge values in the tests. Select ``--hypothesis-profile=thorough`` for a
longer, random search (new examples each run, as a hunt for counterexamples).

Strategies and shared references are importable from test modules:
``from conftest import joint_angles, fd_jacobian``. The references are independent of
redkin's implementation: typed out from the paper, or computed another way.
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
    "redkin", max_examples=100, deadline=None, derandomize=True, print_blob=True,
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


def random_limits(rng, kind):
    """A (4, 2) set of joint limits (rad) of one kind: "paper", "lwa", "wide" (wider than 2 pi),
    "offset" (within a 2 pi span but not inside (-pi, pi]) or "tight" (random, narrower)."""
    if kind == "paper":
        return [(-PI, PI)] * 4
    if kind == "lwa":
        return redkin.powercube("lwa").limits
    if kind == "wide":
        return [(-4.0, 4.5)] * 4
    if kind == "offset":
        lo = rng.uniform(-2 * PI, PI, 4)
        return np.stack([lo, lo + rng.uniform(0.5, 5.5, 4)], axis=1)
    lo = rng.uniform(-PI, PI * 0.8, 4)
    return np.stack([lo, lo + rng.uniform(0.3, 2.5, 4)], axis=1)


def ik_at(arm, p, eps, q1=None):
    """``ik_all`` at one target for many eps (p given explicit leading unit axes): the core's
    validity, the reference of every redundant-space test."""
    e = np.asarray(eps, dtype=float)
    return redkin.kinematics.ik_all(arm, np.reshape(p, (1,) * e.ndim + (3,)), e, q1_hint=q1)


def ok_at(arm, p, eps, q1=None):
    """``ik_at(...).ok``: (..., 4) validity per branch."""
    return ik_at(arm, p, eps, q1).ok


# -- elementary transforms, eqs. (1)-(4) of the paper, typed out -------------------------------
def rot_x(al):
    """Eq. (1): rotation about x by alpha."""
    c, s = math.cos(al), math.sin(al)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], float)


def trans_x(a):
    """Eq. (2): translation along x by a."""
    return np.array([[1, 0, 0, a], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)


def rot_z(q):
    """Eq. (3): rotation about z by theta."""
    c, s = math.cos(q), math.sin(q)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)


def trans_z(d):
    """Eq. (4): translation along z by d."""
    return np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, d], [0, 0, 0, 1]], float)


#: Central-difference step (rad). Truncation error ~ h^2 |p'''| / 6 ~ 1e-11 m and rounding
#: error ~ 1e-16 m / h ~ 1e-11 m for |p| ~ 1 m: both far below the 1e-7 tolerance.
FD_STEP = 1e-5


def fd_jacobian(f, q, h=FD_STEP):
    """Central differences of f: (..., 4) -> (..., 3); returns (..., 3, 4)."""
    q = np.asarray(q, float)
    cols = []
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        cols.append((f(q + e) - f(q - e)) / (2 * h))
    return np.stack(cols, axis=-1)


# -- IK inputs shared by the kinematics tests and the kernel-vs-twin tests ---------------------
#: The arms the IK tests run on.
IK_ARMS = {
    "paper": redkin.powercube(),
    "lwa": redkin.powercube("lwa"),
    "asym": Arm(0.25, (0.40, 0.25, 0.15), name="asym"),
}
#: Wider-than-(-pi, pi] and off-centre windows: equivalent angles must be returned inside them.
WIDE = Arm(0.30, (0.30, 0.30, 0.20), limits=[(0, TAU), (-TAU, 0), (PI / 2, 3 * PI / 2), (0, TAU)],
           name="wide")
ALL_IK_ARMS = {**IK_ARMS, "wide": WIDE}


def ik_edge_inputs():
    """(P, eps, q1 hint, q2 hint) arrays covering every IK status of the paper arm and the others:
    the base axis, the wrist at the shoulder, full stretch, out of reach, large eps, stretched and
    folded targets of each arm, and 40 random rows."""
    rows = [
        ([0.0, 0.0, 0.7], 0.4, 0.9, 0.0),           # base axis
        ([-0.0, 0.0, 0.5], -0.3, 0.0, 0.0),         # base axis, negative zero
        ([0.2, 0.0, 0.3], 0.0, 0.0, 0.7),           # wrist exactly at the shoulder (base +1)
        ([0.2 * math.cos(0.4) * math.cos(1.1), 0.2 * math.cos(0.4) * math.sin(1.1),
          0.3 + 0.2 * math.sin(0.4)], 0.4, 0.0, -2.0),    # wrist at the shoulder up to rounding
        ([0.0, 0.0, 0.3 + 0.2], PI / 2, 0.5, 0.4),  # base axis and shoulder
        ([0.8, 0.0, 0.3], 0.0, 0.0, 0.0),           # full stretch
        ([0.0, 0.0, 1.1], PI / 2, 0.0, 0.0),        # full stretch, straight up (base axis)
        ([2.0, 0.0, 0.3], 0.0, 0.0, 0.0),           # too far
        ([0.5, 0.0, 0.3], 0.0, 0.0, 0.0),           # base -1 too far only
        ([0.3, -0.4, 0.1], 25.0, 0.0, 0.0),         # large eps
        ([-0.3, 0.2, 0.6], -17.0, 0.0, 0.0),
        ([0.1, 0.1, -0.2], -PI, 0.0, 0.0),
        ([0.15, 0.0, 0.25], 0.0, 0.0, 0.0),         # asym: wrist at A, too near (base +1)
        ([0.0, 0.35, 0.25], 0.0, 0.0, 0.0),
        ([0.35, 0.0, 0.3 - 0.35], -PI / 2, 0.0, 0.0),
    ]
    gen = np.random.default_rng(7)
    for _ in range(40):
        rows.append((gen.uniform(-0.9, 0.9, 3).tolist(), float(gen.uniform(-4, 4)),
                     float(gen.uniform(-PI, PI)), float(gen.uniform(-PI, PI))))
    for a in IK_ARMS.values():                       # stretched and folded targets of each arm
        for q3 in (0.0, PI, -PI):
            q = np.array([0.7, 0.3, q3, -0.9])
            rows.append((a.position(q).tolist(), float(q[1] + q[2] + q[3]), 0.0, 0.0))
    P = np.array([r[0] for r in rows], float)
    return P, np.array([r[1] for r in rows]), np.array([r[2] for r in rows]), np.array([r[3] for r in rows])

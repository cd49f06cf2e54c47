"""ArmModel and Arm: validation, immutability, value semantics, and the methods' wiring.

The presets are in test_presets.py (Table 2 itself: tests/paper/test_figures_numbers.py).
"""
from __future__ import annotations

import copy
import dataclasses
import math
import pickle

import numpy as np
import pytest

import redkin
from redkin import Arm, ArmModel, kinematics, powercube, redundancy

PI = math.pi


def test_arm_defaults():
    arm = Arm(0.1, (0.2, 0.3, 0.4))
    np.testing.assert_array_equal(arm.limits, [[-PI, PI]] * 4)
    assert np.all(np.isinf(arm.speed_limits))
    assert arm.links == (0.2, 0.3, 0.4) and all(type(v) is float for v in arm.links)
    assert arm.reach == pytest.approx(0.9)
    assert Arm(0, [1, 2, 3]).base_height == 0.0          # ints and lists are converted


@pytest.mark.parametrize("links", [(0.3,), (0.1,) * 12, ((0.3, 0.3),), (0.3, 0.0, 0.2), (-0.3, 0.3, 0.2),
                                   (0.3, np.nan, 0.2), (0.3, 0.3, np.inf)])
def test_bad_links_raise(links):
    with pytest.raises(ValueError):
        Arm(0.3, links)


@pytest.mark.parametrize("h", [np.nan, np.inf, -np.inf])
def test_bad_base_height_raises(h):
    with pytest.raises(ValueError):
        Arm(h, (0.3, 0.3, 0.2))


@pytest.mark.parametrize("limits", [
    [(-1, 1)] * 3,                          # 3 joints
    [(-1, 1, 0)] * 4,                       # triples
    [(-1, 1)] * 3 + [(1, -1)],              # lo > hi
    [(-1, 1)] * 3 + [(np.nan, 1)],          # NaN
    [(-1, 1)] * 3 + [(-np.inf, np.inf)],    # unbounded
    [(-1, 1)] * 3 + [(-7.0, 7.0)],          # wider than 4 pi
])
def test_bad_limits_raise(limits):
    with pytest.raises(ValueError):
        Arm(0.3, (0.3, 0.3, 0.2), limits=limits)


def test_limits_edge_values_accepted():
    Arm(0.3, (0.3, 0.3, 0.2), limits=[(0.5, 0.5)] * 4)                  # lo == hi
    Arm(0.3, (0.3, 0.3, 0.2), limits=[(-2 * PI, 2 * PI)] * 4)           # exactly 4 pi wide


@pytest.mark.parametrize("speed", [[1.0] * 3, [1.0, 1.0, 1.0, 0.0], [1.0, -1.0, 1.0, 1.0],
                                   [1.0, np.nan, 1.0, 1.0], 2.0])
def test_bad_speed_limits_raise(speed):
    with pytest.raises(ValueError):
        Arm(0.3, (0.3, 0.3, 0.2), speed_limits=speed)


def test_with_limits_copies():
    arm = powercube()
    lim = [(-1, 1)] * 4
    a = arm.with_limits(lim)
    np.testing.assert_array_equal(a.limits, lim)
    np.testing.assert_array_equal(a.speed_limits, arm.speed_limits)
    assert a.links == arm.links and a.name == arm.name + "*"
    assert arm.with_limits(lim, name="tight").name == "tight"
    np.testing.assert_array_equal(arm.limits, [[-PI, PI]] * 4)            # original unchanged
    b = arm.with_limits(speed_limits=[1, 2, 3, 4])
    np.testing.assert_array_equal(b.speed_limits, [1, 2, 3, 4])
    np.testing.assert_array_equal(b.limits, arm.limits)
    with pytest.raises(ValueError):
        arm.with_limits([(1, -1)] * 4)


def test_repr_is_informative():
    r = repr(powercube("lwa"))
    for piece in ("powercube-lwa", "l1=0.3 m", "links=(0.3, 0.3, 0.2) m", "[-3.142, 3.142]", "[-1.97, 1.97]",
                  "speed_limits=[2, 2, 2, 2] rad/s"):
        assert piece in r, (piece, r)
    assert "inf" in repr(Arm(0.1, (0.2, 0.3, 0.4), name="x")) and "'x'" in repr(Arm(0.1, (0.2, 0.3, 0.4), name="x"))




# -- value semantics ------------------------------------------------------------------------------
GEOMETRY = dict(base_height=0.3, links=(0.3, 0.3, 0.2))
#: One change of every field, each giving a different value.
CHANGES = {
    "base_height": dict(base_height=0.31),
    "links": dict(links=(0.3, 0.3, 0.21)),
    "limits": dict(limits=[(-PI, PI)] * 3 + [(-1.0, 1.0)]),
    "speed_limits": dict(speed_limits=[2.0, 2.0, 2.0, 1.0]),
    "name": dict(name="other"),
}


@pytest.mark.parametrize("cls", [ArmModel, Arm])
def test_equal_by_value_and_hashable(cls):
    a = cls(**GEOMETRY, limits=[(-PI, PI)] * 4, speed_limits=[2.0] * 4, name="x")
    b = cls(0.3, [0.3, 0.3, 0.2], np.array([[-PI, PI]] * 4), (2, 2, 2, 2), "x")     # same numbers, other types
    assert a == b and not (a != b) and hash(a) == hash(b)
    assert a is not b and len({a, b}) == 1 and {a: 1}[b] == 1
    for field, change in CHANGES.items():
        c = cls(**{**GEOMETRY, "limits": [(-PI, PI)] * 4, "speed_limits": [2.0] * 4, "name": "x", **change})
        assert c != a, field
    assert (a == "x") is False and a != object()


def test_presets_are_equal_values():
    assert powercube() == powercube() and hash(powercube()) == hash(powercube())
    assert powercube() != powercube("lwa")
    assert redkin.models.powercube("lwa") == redkin.models.powercube("lwa")


def test_equal_by_value_with_signed_zero_limits():
    a = Arm(**GEOMETRY, limits=[(0.0, 1.0)] * 4)
    b = Arm(**GEOMETRY, limits=[(-0.0, 1.0)] * 4)
    np.testing.assert_array_equal(a.limits, b.limits)          # the same numbers
    assert a == b and hash(a) == hash(b)


@pytest.mark.parametrize("make", [lambda: powercube("lwa"), lambda: redkin.models.powercube("lwa"),
                                  lambda: Arm(0.25, (0.4, 0.25, 0.15), limits=[(-1, 2)] * 4, name="asym")])
def test_pickle_and_deepcopy_round_trip(make):
    arm = make()
    for other in (pickle.loads(pickle.dumps(arm)), copy.deepcopy(arm), copy.copy(arm)):
        assert type(other) is type(arm) and other == arm and hash(other) == hash(arm)
        for name in ("limits", "speed_limits", "packed"):
            assert not getattr(other, name).flags.writeable, name
        assert other.default_hints == arm.default_hints
        np.testing.assert_array_equal(kinematics.position(other, [0.1, 0.2, 0.3, 0.4]),
                                      kinematics.position(arm, [0.1, 0.2, 0.3, 0.4]))


@pytest.mark.parametrize("cls", [ArmModel, Arm])
def test_with_limits_keeps_the_class(cls):
    arm = cls(**GEOMETRY, name="x")
    for copy_ in (arm.with_limits([(-1, 1)] * 4), arm.with_limits(speed_limits=[1, 1, 1, 1]), arm.with_limits()):
        assert type(copy_) is cls
        assert copy_.links == arm.links and copy_.base_height == arm.base_height
        assert not copy_.limits.flags.writeable and not copy_.packed.flags.writeable
    assert arm.with_limits() == arm                            # nothing changed: the same value, the same name
    assert arm.with_limits([(-1, 1)] * 4) != arm


def test_arrays_read_only():
    arm = Arm(**GEOMETRY, limits=[(-1, 1)] * 4, speed_limits=[1, 2, 3, 4])
    for name in ("limits", "speed_limits", "packed"):
        a = getattr(arm, name)
        assert not a.flags.writeable, name
        with pytest.raises(ValueError):
            a[0] = 0.0
    np.testing.assert_array_equal(arm.packed, [0.3, 0.3, 0.3, 0.2, -1, 1, -1, 1, -1, 1, -1, 1])


@pytest.mark.parametrize("cls", [ArmModel, Arm])
def test_no_attribute_can_be_rebound(cls):
    arm = cls(**GEOMETRY)
    for name in ("base_height", "links", "limits", "speed_limits", "name", "packed", "default_hints"):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(arm, name, None)


def test_inputs_not_modified_nor_aliased():
    lim = np.array([[-1.0, 1.0]] * 4)
    spd = np.array([1.0, 2.0, 3.0, 4.0])
    links = [0.3, 0.3, 0.2]
    arm = Arm(0.3, links, limits=lim, speed_limits=spd)
    assert lim.flags.writeable and spd.flags.writeable            # the caller's arrays stay writable
    np.testing.assert_array_equal(lim, [[-1.0, 1.0]] * 4)
    lim[0, 0], spd[0], links[0] = -0.5, 9.0, 0.9                    # and later changes do not reach the arm
    assert arm.limits[0, 0] == -1.0 and arm.speed_limits[0] == 1.0 and arm.links[0] == 0.3
    assert arm.packed[4] == -1.0
    # the methods do not write into their arguments either
    q = np.array([[0.1, 0.2, -0.3, 0.4]] * 3)
    p, e, h = np.array([[0.0, 0.0, 0.6], [0.4, 0.1, 0.3], [0.2, 0.0, 0.3]]), np.array([0.1, -0.2, 0.0]), np.zeros(3)
    saved = [v.copy() for v in (q, p, e, h)]
    arm.position(q), arm.jacobian(q), arm.null_space(q), arm.ik_all(p, e, q1_hint=h, q2_hint=h)
    arm.redundant_range(p[0]), arm.joint_ranges(p[1], np.array([-0.5, 0.5])), arm.redundancy_map(p)
    for v, w in zip((q, p, e, h), saved):
        np.testing.assert_array_equal(v, w)


def test_arm_is_an_arm_model_with_methods():
    arm = powercube()
    assert isinstance(arm, ArmModel) and type(redkin.models.powercube()) is ArmModel
    # every layer function takes the plain model too
    plain = redkin.models.powercube()
    np.testing.assert_array_equal(kinematics.position(plain, np.zeros(4)), arm.position(np.zeros(4)))


def test_methods_pass_their_arguments_through():
    """One delegation check: every argument reaches the layer function. The arguments are chosen
    where they change the answer (free-joint hints on the base axis and at the shoulder, a
    branch other than the default), so a dropped or swapped argument shows."""
    arm = powercube("lwa")
    q = np.array([0.2, 0.3, -0.5, 0.9])
    for name in ("fk", "position", "joint_positions", "jacobian", "manipulability", "null_space"):
        np.testing.assert_array_equal(getattr(arm, name)(q), getattr(kinematics, name)(arm, q), err_msg=name)
    free = powercube()
    axis, shoulder = [0.0, 0.0, 0.6], [0.2, 0.0, 0.3]
    kw = dict(q1_hint=1.0, q2_hint=0.5)
    for p in (axis, shoulder):
        np.testing.assert_array_equal(free.ik_all(p, 0.0, **kw).q, kinematics.ik_all(free, p, 0.0, **kw).q)
        np.testing.assert_array_equal(free.ik(p, 0.0, -1, -1, **kw).q, kinematics.ik(free, p, 0.0, -1, -1, **kw).q)
        np.testing.assert_array_equal(free.ik(p, 0.0, elbow=-1, **kw).q,
                                      kinematics.ik(free, p, 0.0, base=1, elbow=-1, **kw).q)
        assert free.ik_all(p, 0.0, **kw).ok.any()
    assert free.ik_all(axis, 0.0, **kw).q[0, 0] == 1.0 and free.ik_all(axis, 0.0).q[0, 0] == 0.0
    assert free.ik_all(shoulder, 0.0, **kw).q[0, 1] == 0.5 and free.ik_all(shoulder, 0.0).q[0, 1] == 0.0
    # redundancy: on the base axis of the LWA arm the q1 hint decides whether base -1 is feasible
    assert arm.redundant_range(axis, q1_hint=1.0).sets == redundancy.redundant_range(arm, axis, q1_hint=1.0).sets
    assert arm.redundant_range(axis, q1_hint=1.0).sets != arm.redundant_range(axis).sets
    np.testing.assert_array_equal(arm.redundancy_map([axis], q1_hint=1.0), redundancy.redundancy_map(arm, [axis], 1.0))
    er = (-1.0, 1.0)
    np.testing.assert_array_equal(arm.joint_ranges(axis, er, q1_hint=1.0).lo,
                                  redundancy.joint_ranges(arm, axis, er, 1.0).lo)
    eps = np.linspace(-1, 1, 5)
    np.testing.assert_array_equal(arm.self_motion(axis, eps, q1_hint=1.0).q,
                                  redundancy.self_motion(arm, axis, eps, 1.0).q)

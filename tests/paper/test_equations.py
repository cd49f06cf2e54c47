"""The paper's equations where they are right: redkin against literal transcriptions.

Eqs. (1)-(4) and (6)-(10) (modified D-H, Table 1), eq. (11) (with the corrected "where"
clause, docs/errata.md E2) and eqs. (12)-(15) (the end point). Every expected value is typed
out here from the paper's printed equations; nothing is taken from redkin except the object
under test. Where the paper is wrong: test_errata.py.
"""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import redkin
from redkin.kinematics import forward
from redkin.models.dh import dh_transform
from conftest import angle, joint_angles, rot_x, rot_z, trans_x, trans_z

c, s = math.cos, math.sin
H = math.pi / 2
lengths = st.floats(-2.0, 2.0, allow_nan=False)


# -- eqs. (1)-(4): one modified D-H step -------------------------------------------------------
@given(a=lengths, al=angle(-4, 4), d=lengths, q=angle(-7, 7))
def test_dh_transform_is_product_of_eqs_1_to_4(a, al, d, q):
    expected = rot_x(al) @ trans_x(a) @ rot_z(q) @ trans_z(d)
    np.testing.assert_allclose(dh_transform(a, al, d, q), expected, rtol=0, atol=1e-12)


# -- Table 1 and eqs. (6)-(10) ----------------------------------------------------------------------
def test_dh_table_is_table_1(arm):
    assert arm.dh_table() == [(0.0, 0.0, 0.30, 0), (0.0, H, 0.0, 1), (0.30, 0.0, 0.0, 2),
                              (0.30, 0.0, 0.0, 3), (0.20, 0.0, 0.0, None)]


@given(q=joint_angles())
def test_eqs_6_to_10_equal_table_1_rows(q):
    arm = redkin.powercube()
    l1, (l2, l3, l4) = arm.base_height, arm.links
    q1, q2, q3, q4 = q
    printed = [
        np.array([[c(q1), -s(q1), 0, 0], [s(q1), c(q1), 0, 0], [0, 0, 1, l1], [0, 0, 0, 1]]),    # (6)
        np.array([[c(q2), -s(q2), 0, 0], [0, 0, -1, 0], [s(q2), c(q2), 0, 0], [0, 0, 0, 1]]),    # (7)
        np.array([[c(q3), -s(q3), 0, l2], [s(q3), c(q3), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),    # (8)
        np.array([[c(q4), -s(q4), 0, l3], [s(q4), c(q4), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),    # (9)
        np.array([[1, 0, 0, l4], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),                     # (10)
    ]
    for (a, al, d, j), P in zip(arm.dh_table(), printed):
        theta = 0.0 if j is None else q[j]
        np.testing.assert_allclose(dh_transform(a, al, d, theta), P, atol=1e-15)
    frames = arm.chain().frames(q)
    np.testing.assert_allclose(frames[-1], np.linalg.multi_dot(printed), atol=1e-12)


# -- eq. (11), with the "where" clause corrected (E2) ------------------------------------------------
def eq11_literal(l1, l2, l3, l4, q1, q2, q3, q4):
    """Eq. (11) as printed, with s234 = sin(q2+q3+q4) etc. (not the where clause's s12, s123)."""
    c1, s1, c2, s2 = c(q1), s(q1), c(q2), s(q2)
    c23, s23, c234, s234 = c(q2 + q3), s(q2 + q3), c(q2 + q3 + q4), s(q2 + q3 + q4)
    r = l4 * c234 + l3 * c23 + l2 * c2
    return np.array([
        [c1 * c234, -c1 * s234, s1, r * c1],
        [s1 * c234, -s1 * s234, -c1, r * s1],
        [s234, c234, 0, l4 * s234 + l3 * s23 + l2 * s2 + l1],
        [0, 0, 0, 1]])


@given(q=joint_angles(-7, 7))
def test_eq11_literal_equals_chain_and_fk(q):
    arm = redkin.powercube()
    T = eq11_literal(arm.base_height, *arm.links, *q)
    np.testing.assert_allclose(arm.chain().fk(q), T, atol=1e-12)
    np.testing.assert_allclose(arm.fk(q), T, atol=1e-12)


def test_chain_fk_equals_closed_form_fk(arm, rng):
    """Chain of arm.dh_table() (eqs. 6-10 multiplied) = closed form eq. (11), all four columns."""
    q = rng.uniform(-2 * np.pi, 2 * np.pi, size=(1000, 4))
    np.testing.assert_allclose(arm.chain().fk(q), arm.fk(q), rtol=0, atol=1e-12)
    other = redkin.Arm(0.11, (0.7, 0.05, 0.33))
    np.testing.assert_allclose(other.chain().fk(q), other.fk(q), rtol=0, atol=1e-12)


# -- eqs. (12)-(15): the end point --------------------------------------------------------------
def eq12(l1, l2, l3, l4, q):
    """Eq. (12) (= eq. 15) typed out from the paper."""
    q1, q2, q3, q4 = np.moveaxis(np.asarray(q, float), -1, 0)
    r = l2 * np.cos(q2) + l3 * np.cos(q2 + q3) + l4 * np.cos(q2 + q3 + q4)
    return np.stack([r * np.cos(q1), r * np.sin(q1),
                     l1 + l2 * np.sin(q2) + l3 * np.sin(q2 + q3) + l4 * np.sin(q2 + q3 + q4)], axis=-1)


@given(q=joint_angles(-7, 7))
def test_position_is_eq12(q):
    arm = redkin.powercube()
    np.testing.assert_allclose(arm.position(q), eq12(arm.base_height, *arm.links, q), rtol=0, atol=1e-14)


def test_position_is_eq12_batch_other_geometry(rng):
    arm = redkin.Arm(-0.05, (0.12, 0.9, 0.31))
    q = rng.uniform(-7, 7, size=(1000, 4))
    np.testing.assert_allclose(arm.position(q), eq12(arm.base_height, *arm.links, q), rtol=0, atol=1e-14)


@given(q=joint_angles(-7, 7))
def test_planar_position_is_eq13_and_eq14(q):
    arm = redkin.powercube()
    l1, (l2, l3, l4) = arm.base_height, arm.links
    q1, q2, q3, q4 = q
    m = l2 * c(q2) + l3 * c(q2 + q3) + l4 * c(q2 + q3 + q4)
    n = l2 * s(q2) + l3 * s(q2 + q3) + l4 * s(q2 + q3 + q4)
    np.testing.assert_allclose(forward.planar_position(arm, q), [m, n], atol=1e-14)
    np.testing.assert_allclose(arm.position(q), [m * c(q1), m * s(q1), l1 + n], atol=1e-14)   # eq. (14)

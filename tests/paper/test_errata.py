"""The paper's faults (docs/errata.md E1-E10): each printed equation taken literally is wrong,
and redkin's correction is right.

The numbers the errata quote (1000 random q, uniform in [-pi, pi]^4, seed 0, the paper arm)
are asserted here at the precision they are printed with, so the document cannot drift from
the code. E11 (Fig. 11) is in test_figures_numbers.py; E12-E14 (trajectories) are in
tests/planning/test_tracking.py.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given

import redkin
from redkin import Status
from redkin.kinematics import forward
from redkin.models.dh import dh_transform
from conftest import PI, angdiff, angle, fd_jacobian, rot_x, rot_z, trans_x, trans_z

c, s = math.cos, math.sin
ARM = redkin.powercube()


def random_configs(arm=ARM, n=1000, seed=0):
    """The errata's sample: q, end points p, m (eq. 13), eps (eq. 33), the wrist (x', y') (eqs. 38-39)."""
    q = np.random.default_rng(seed).uniform(-PI, PI, size=(n, 4))
    p = arm.position(q)
    m = forward.planar_position(arm, q)[:, 0]
    eps = q[:, 1:].sum(-1)
    l1, l4 = arm.base_height, arm.links[2]
    xw, yw = m - l4 * np.cos(eps), (p[:, 2] - l1) - l4 * np.sin(eps)
    return q, p, m, eps, xw, yw


# -- E1: eq. (5), sign of the (3,4) entry -----------------------------------------------------------
def eq5_as_printed(a, al, d, q):
    """Eq. (5) exactly as printed, including its (3,4) entry ``-d cos(alpha)``."""
    return np.array([
        [c(q), -s(q), 0, a],
        [s(q) * c(al), c(q) * c(al), -s(al), -d * s(al)],
        [s(q) * s(al), c(q) * s(al), c(al), -d * c(al)],
        [0, 0, 0, 1]], float)


@given(a=angle(-2, 2), al=angle(-4, 4), d=angle(-2, 2), q=angle(-7, 7))
def test_eq5_as_printed_has_wrong_sign_in_entry_34(a, al, d, q):
    """E1: the printed eq. (5) equals the product of eqs. (1)-(4) except T[2,3] = -d cos(alpha)."""
    product = rot_x(al) @ trans_x(a) @ rot_z(q) @ trans_z(d)
    printed = eq5_as_printed(a, al, d, q)
    diff = printed - product
    np.testing.assert_allclose(np.delete(diff.ravel(), 11), 0, atol=1e-12)
    np.testing.assert_allclose(diff[2, 3], -2 * d * c(al), atol=1e-12)
    corrected = printed.copy()
    corrected[2, 3] = +d * c(al)
    np.testing.assert_allclose(corrected, product, atol=1e-12)


def test_eq5_as_printed_contradicts_eq6():
    """E1: row 1 of Table 1 (alpha=0, d=l1): printed eq. (5) gives z = -l1, eq. (6) and redkin +l1."""
    assert eq5_as_printed(0, 0, 0.3, 0.4)[2, 3] == pytest.approx(-0.3)
    assert dh_transform(0, 0, 0.3, 0.4)[2, 3] == pytest.approx(+0.3)


def test_eq5_as_printed_chained_puts_every_end_point_2_l1_too_low():
    """E1's number: Table 1 chained with eq. (5) as printed gives z - z(eq. 12) = -0.6000 m for all q."""
    q, p, *_ = random_configs()
    T = np.eye(4)
    for a, al, d, j in ARM.dh_table():
        theta = np.zeros(len(q)) if j is None else q[:, j]
        T = T @ np.array([eq5_as_printed(a, al, d, t) for t in theta])
    dz = T[:, 2, 3] - p[:, 2]
    np.testing.assert_allclose(dz, -2 * ARM.base_height, atol=1e-12)
    np.testing.assert_allclose(T[:, :2, 3], p[:, :2], atol=1e-12)        # only z is wrong


# -- E3: eq. (16), the end-point velocity ----------------------------------------------------------
def eq16_as_printed(l2, l3, q):
    """The paper's eq. (16) transcribed literally, as a 3x4 matrix of qdot coefficients."""
    q1, q2, q3, q4 = np.moveaxis(np.asarray(q, float), -1, 0)
    A = l2 * np.sin(q2) + l3 * np.sin(q2 + q3)          # the bracket multiplying qdot1
    Bm = l2 * np.cos(q2) + l3 * np.cos(q2 + q3)         # qdot2 coefficient inside the second bracket
    z = np.zeros_like(q1)
    c1, s1, c23 = np.cos(q1), np.sin(q1), np.cos(q2 + q3)
    return np.stack([
        np.stack([-A * s1, c1 * Bm, c1 * l3 * c23, z], -1),                    # xdot
        np.stack([A * c1, s1 * Bm, s1 * l3 * c23, z], -1),                     # ydot
        np.stack([z, -l2 * np.sin(q2) - l3 * c23, -l3 * c23, z], -1),          # zdot
    ], axis=-2)


def test_eq16_as_printed_is_wrong():
    """E3: eq. (16) is far from the true Jacobian (central differences of eq. 12) for generic q:
    max 1.222, median 0.617 m/rad over the errata's sample, whose largest entry of J is 0.789."""
    q, *_ = random_configs()
    l2, l3 = ARM.links[:2]
    J16, J_fd = eq16_as_printed(l2, l3, q), fd_jacobian(ARM.position, q)
    err = np.abs(J16 - J_fd).max(axis=(-2, -1))
    assert round(err.max(), 3) == 1.222 and round(float(np.median(err)), 3) == 0.617
    assert round(np.abs(J_fd).max(), 3) == 0.789
    # the l4 terms are dropped: the q4 column is identically zero, the true one has norm l4
    assert np.all(J16[..., 3] == 0)
    np.testing.assert_allclose(np.linalg.norm(J_fd[..., 3], axis=-1), ARM.links[2], atol=1e-8)
    # and redkin's Jacobian is the true one (E3's 2.7e-11 m/rad)
    assert np.abs(ARM.jacobian(q) - J_fd).max() < 1e-10


def test_eq16_terms_are_derivatives_of_a_swapped_position(arm, rng):
    """E3: which terms are wrong. Apart from the zdot row's l3 term, eq. (16) is exactly the
    Jacobian of eq. (12) with sin and cos swapped in (m, n) and l4 dropped, i.e.
    x = (l2 s2 + l3 s23) c1, y = (l2 s2 + l3 s23) s1, z = l1 + l2 c2 + l3 c23."""
    l1, (l2, l3, l4) = arm.base_height, arm.links
    q = rng.uniform(-np.pi, np.pi, size=(200, 4))

    def swapped(qq):
        q1, q2, q3 = qq[..., 0], qq[..., 1], qq[..., 2]
        m = l2 * np.sin(q2) + l3 * np.sin(q2 + q3)
        return np.stack([m * np.cos(q1), m * np.sin(q1), l1 + l2 * np.cos(q2) + l3 * np.cos(q2 + q3)], -1)

    J16, J_sw = eq16_as_printed(l2, l3, q), fd_jacobian(swapped, q)
    np.testing.assert_allclose(J16[..., :2, :], J_sw[..., :2, :], atol=1e-8)     # xdot, ydot rows
    np.testing.assert_allclose(J16[..., 2, 0], J_sw[..., 2, 0], atol=1e-8)
    # zdot: -l3 c23 is printed where the swapped derivative has -l3 s23
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    c23, s23 = np.cos(q2 + q3), np.sin(q2 + q3)
    np.testing.assert_allclose(J16[..., 2, 1] - J_sw[..., 2, 1], -l3 * c23 + l3 * s23, atol=1e-8)
    # the corrected Jacobian of docs/errata.md E3, typed out, is redkin's
    e = q[..., 1:].sum(-1)
    m = l2 * np.cos(q2) + l3 * c23 + l4 * np.cos(e)
    dm = [-(l2 * np.sin(q2) + l3 * s23 + l4 * np.sin(e)), -(l3 * s23 + l4 * np.sin(e)), -l4 * np.sin(e)]
    dn = [l2 * np.cos(q2) + l3 * c23 + l4 * np.cos(e), l3 * c23 + l4 * np.cos(e), l4 * np.cos(e)]
    J = arm.jacobian(q)
    np.testing.assert_allclose(J[..., :, 0], np.stack([-m * np.sin(q1), m * np.cos(q1), 0 * m], -1), atol=1e-14)
    for j in range(3):
        np.testing.assert_allclose(J[..., :, j + 1], np.stack([np.cos(q1) * dm[j], np.sin(q1) * dm[j], dn[j]], -1),
                                   atol=1e-14)


def test_eq16_wrong_even_at_simple_configuration(arm):
    """E3: at q = 0 (arm straight out along x) dz/dq2 is +0.8 m/rad; eq. (16) gives -0.3."""
    J16 = eq16_as_printed(*arm.links[:2], np.zeros(4))
    assert J16[2, 1] == pytest.approx(-0.3)
    assert arm.jacobian(np.zeros(4))[2, 1] == pytest.approx(0.8)
    assert J16[1, 0] == pytest.approx(0.0) and arm.jacobian(np.zeros(4))[1, 0] == pytest.approx(0.8)


# -- E4: eqs. (19) and (35), arctan for atan2; the base axis ------------------------------------
def test_paper_eq35_and_eq19_arctan_lose_the_quadrant():
    """E4: q1 = arctan(y/x) (35) and phi = arctan(y'/x') (19) are off by pi when x < 0: wrong q1
    for 50.1% of the errata's sample, x' < 0 for 46.4%. atan2 with the base-branch sign is right."""
    q, p, m, eps, xw, yw = random_configs()
    x, y = p[:, 0], p[:, 1]
    wrong = np.abs(angdiff(np.arctan(y / x), q[:, 0])) > 1e-9
    assert round(wrong.mean(), 3) == 0.501
    q1 = np.where(m >= 0, np.arctan2(y, x), np.arctan2(y, x) + PI)
    assert np.abs(angdiff(q1, q[:, 0])).max() < 1e-9
    phi_wrong = np.abs(angdiff(np.arctan(yw / xw), np.arctan2(yw, xw))) > 1e-9
    np.testing.assert_array_equal(phi_wrong, xw < 0)
    assert round(phi_wrong.mean(), 3) == 0.464


def test_base_axis_q1_undefined_taken_from_hint():
    """E4: on the base axis (x = y = 0, where eq. 35 is 0/0) every q1 reaches the target; redkin
    takes it from the hint (base -1: hint + pi), and says so with Status.BASE_AXIS."""
    p = np.array([0.0, 0.0, 0.6])
    for hint in (-2.0, 0.0, 1.3):
        sol = ARM.ik_all(p, -0.4, q1_hint=hint)
        assert sol.ok.all() and np.all(sol.status & Status.BASE_AXIS)
        np.testing.assert_allclose(angdiff(sol.q[:, 0], [hint, hint, hint + PI, hint + PI]), 0, atol=1e-15)
        # any q1 with the same planar joints reaches p: q1 is really free
        for q1 in (hint, hint + 2.0):
            np.testing.assert_allclose(ARM.position(np.r_[q1, sol.q[0, 1:]]), p, atol=1e-12)
    off = ARM.ik_all([1e-3, 0.0, 0.6], -0.4, q1_hint=1.3)       # off the axis q1 is determined
    assert not np.any(off.status & Status.BASE_AXIS) and off.q[0, 0] == 0.0


# -- E5: eqs. (30)-(31), the elbow angle q3 --------------------------------------------------------
def test_paper_eqs_30_31_literal_are_wrong():
    """E5: (30) uses arctan, (30)-(31) have -x'^2 + y'^2; corrected, (31) gives |q3| only.
    Errata numbers: (30) off by up to 3.14 rad; (31) NaN for 50.3%, median error 0.23 rad
    elsewhere; q3 < 0 in 52.1% of the sample."""
    l2, l3 = ARM.links[:2]
    q, p, m, eps, xw, yw = random_configs()
    typo = (l2**2 + l3**2 - xw**2 + yw**2) / (2 * l2 * l3)
    q3_30 = PI - np.arctan(typo)
    assert round(np.abs(angdiff(q3_30, np.abs(q[:, 2]))).max(), 2) == 3.14
    with np.errstate(invalid="ignore"):
        q3_31 = PI - np.arccos(typo)
    assert round(np.isnan(q3_31).mean(), 3) == 0.503                  # argument outside [-1, 1]
    assert round(float(np.nanmedian(np.abs(q3_31 - np.abs(q[:, 2])))), 2) == 0.23
    fixed = PI - np.arccos((l2**2 + l3**2 - xw**2 - yw**2) / (2 * l2 * l3))
    np.testing.assert_allclose(fixed, np.abs(q[:, 2]), atol=1e-6)     # = arccos(c3) = |q3|
    assert round(np.mean(q[:, 2] < 0), 3) == 0.521
    # the other elbow is -q3, paired with the other sign of eq. (28): q2 = phi - sign(q3) alpha
    alpha = np.arccos((xw**2 + yw**2 + l2**2 - l3**2) / (2 * np.hypot(xw, yw) * l2))   # eq. (27)
    q2 = np.arctan2(yw, xw) - np.sign(q[:, 2]) * alpha
    assert np.abs(angdiff(q2, q[:, 1])).max() < 1e-6


# -- E6: eq. (32), eps is a free parameter --------------------------------------------------------
def test_paper_eq32_is_not_the_redundant_angle():
    """E6: eps = arctan(y''/x'') (32) is the direction of AD, not q2 + q3 + q4 (33): median
    |arctan(y''/x'') - eps| 1.65 rad, |atan2(y'', x'') - eps| 0.81 rad. Any eps in [-75, -45] deg
    reaches the same target: eps is the free parameter."""
    q, p, m, eps, xw, yw = random_configs()
    n = p[:, 2] - ARM.base_height
    assert round(float(np.median(np.abs(angdiff(np.arctan(n / m), eps)))), 2) == 1.65
    assert round(float(np.median(np.abs(angdiff(np.arctan2(n, m), eps)))), 2) == 0.81
    p0 = np.broadcast_to([0.45, 0.0, 0.35], (7, 3))
    sol = ARM.ik(p0, np.radians(np.linspace(-75, -45, 7)))
    assert sol.ok.all()
    np.testing.assert_allclose(ARM.position(sol.q), p0, atol=1e-12)


# -- E7: eq. (36), the sign of x'' and the second base branch -------------------------------------
def test_paper_eq36_plus_sqrt_covers_one_base_branch():
    """E7: x'' = +sqrt(x^2 + y^2) (36) reaches only configurations with m >= 0; 49.3% of the
    sample has m < 0 and needs x'' = -sqrt(x^2 + y^2), q1 = atan2(y, x) + pi (base = -1)."""
    q, p, m, eps, xw, yw = random_configs()
    assert round(np.mean(m < 0), 3) == 0.493
    sol = ARM.ik_all(p, eps)
    back = m < -1e-6
    k = np.where(back, 2, 0) + (q[:, 2] < 0)
    got = sol.q[np.arange(len(q)), k]
    good = np.abs(np.sin(q[:, 2])) > 1e-3
    assert np.abs(angdiff(got[good], q[good])).max() < 1e-8
    # the same configurations are not found among the base = +1 branches
    for i in np.nonzero(back & good)[0][:50]:
        assert not any(sol.ok[i, j] and np.abs(angdiff(sol.q[i, j], q[i])).max() < 1e-6 for j in (0, 1))
    # and the two readings of (36) differ: x / cos(arctan(y/x)) = sign(x) sqrt(x^2 + y^2)
    x, y = p[:, 0], p[:, 1]
    np.testing.assert_allclose(x / np.cos(np.arctan(y / x)), np.sign(x) * np.hypot(x, y), rtol=1e-12)


# -- E8: eq. (46), singular values, not eigenvalues ------------------------------------------------
def test_eq46_holds_for_singular_values_the_smallest_vanishing_at_a_singularity():
    """E8: J is 3x4, so eq. (46) cannot mean its eigenvalues. redkin's ``singular_values`` are the
    square roots of the eigenvalues of J J^T (computed here without SVD), their product is M
    (eq. 45), and approaching a singularity (links aligned: q3 = t, q4 = 0) the smallest one goes
    to 0 linearly in t while the other two stay of the order of the links."""
    q, *_ = random_configs()
    J = ARM.jacobian(q)
    assert J.shape == (1000, 3, 4)
    sv = forward.singular_values(ARM, q)
    eig = np.linalg.eigvalsh(J @ np.swapaxes(J, -1, -2))[:, ::-1]          # descending
    np.testing.assert_allclose(sv, np.sqrt(np.clip(eig, 0, None)), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(sv.prod(-1), ARM.manipulability(q), rtol=1e-9, atol=1e-15)
    ts = np.array([1e-2, 1e-3, 1e-4, 1e-5])
    near = forward.singular_values(ARM, np.stack([np.full(4, 0.4), np.full(4, 0.3), ts, np.zeros(4)], -1))
    ratio = near[:, 2] / ts
    assert np.ptp(ratio) < 1e-3 * ratio[0] and ratio[0] > 0.1          # sigma_3 ~ 0.1675 t
    assert np.all(near[:, 1] > 0.7) and np.all(near[:, 0] > 0.9)
    assert ARM.manipulability([0.4, 0.3, 0.0, 0.0]) == pytest.approx(0, abs=1e-15)


# -- E10: §4, eps chosen "randomly" ----------------------------------------------------------------
def test_random_eps_gives_no_continuity():
    """E10: the path of eq. (43) with eps drawn at random per sample (as in §4) jumps: 0.359 rad
    per 0.01 s; with eps constant at -60 deg the joint path is smooth: 0.025 rad per 0.01 s."""
    t = np.linspace(0, 3, 301)
    w = 2 * PI / 3
    P = np.stack([0.10 * np.sin(w * t), 0.05 * np.sin(w * t) + 0.10, -0.10 * np.cos(w * t) + 0.40], -1)
    smooth = ARM.ik(P, np.radians(-60.0), base=1, elbow=1)
    rand = ARM.ik(P, np.radians(np.random.default_rng(0).uniform(-75, -45, t.size)), base=1, elbow=1)
    assert smooth.ok.all() and rand.ok.all()
    step_smooth = np.abs(angdiff(smooth.q[1:], smooth.q[:-1])).max()
    step_rand = np.abs(angdiff(rand.q[1:], rand.q[:-1])).max()
    assert round(step_smooth, 3) == 0.025 and round(step_rand, 3) == 0.359


# -- the document itself ------------------------------------------------------------------------------
def test_every_evidence_reference_is_a_test():
    """Each ``tests/<path>::<test>`` (and each following ``::<test>`` of the same file) in the
    Evidence paragraphs of docs/errata.md names a test function that exists, and every entry
    (E1-E14 and later ones, in increasing order) cites at least one."""
    import ast
    import pathlib
    import re

    root = pathlib.Path(__file__).resolve().parents[2]
    text = (root / "docs" / "errata.md").read_text(encoding="utf-8")
    entries = re.split(r"^## (E\d+):", text, flags=re.M)[1:]
    cited = {}
    for name, body in zip(entries[::2], entries[1::2]):
        evidence = body.split("**Evidence.**", 1)[1].split("```", 1)[0]
        current, refs = None, []
        for path, test in re.findall(r"`(tests/[\w/]+\.py)?::(\w+)", evidence):
            current = path or current
            assert current, f"{name}: ::{test} without a file before it"
            refs.append((current, test))
        cited[name] = refs
    numbers = [int(e[1:]) for e in cited]                 # E1-E14, then each session's reserved numbers
    assert numbers == sorted(set(numbers)) and set(range(1, 15)) <= set(numbers)
    missing = []
    for name, refs in cited.items():
        assert refs, f"{name} cites no test"
        for path, test in refs:
            file = root / path
            defs = set() if not file.exists() else {
                n.name for n in ast.parse(file.read_text(encoding="utf-8")).body if isinstance(n, ast.FunctionDef)}
            if test not in defs:
                missing.append(f"{name}: {path}::{test}")
    assert not missing, missing

"""The sliders of arms of n != 3 links (viz/tracks.py: sampled tracks, best phi) through the one explorer state
(viz/explorer.py), against independent derivations.

The end point is checked with the DH chain (redkin.models.dh, not the IK's
forward code); the sampled tracks against a two-link cosine-law IK written here;
the "best phi" buttons against a dense grid of that IK.
"""
import math

import numpy as np
import pytest

import redkin
from redkin.kinematics import branch_index
from redkin.kinematics.nlink import ik_all_n
from redkin.models.urdf import DATA, from_urdf
from redkin.viz import explorer as X
from redkin.viz import tracks as T

FIVE = from_urdf(DATA / "powercube_5link.urdf")
FOUR = from_urdf(DATA / "powercube_5link.urdf", lock={"arm_6_joint": 0.0})


def dh_end(arm, q):
    return arm.chain().fk(np.asarray(q, dtype=float))[:3, 3]


def brute_q(arm, p, phi, branch):
    """Independent IK (cosine law), fitted into the limits; None where out of reach or a joint cannot fit."""
    base, elbow = branch
    L = np.asarray(arm.links)
    x, y, z = p
    r, h = base * math.hypot(x, y), z - arm.base_height
    wx = r - sum(L[k + 2] * math.cos(f) for k, f in enumerate(phi))
    wy = h - sum(L[k + 2] * math.sin(f) for k, f in enumerate(phi))
    d2 = wx * wx + wy * wy
    c3 = (d2 - L[0] ** 2 - L[1] ** 2) / (2 * L[0] * L[1])
    if abs(c3) > 1:
        return None
    q3 = elbow * math.acos(c3)
    q2 = math.atan2(wy, wx) - math.atan2(L[1] * math.sin(q3), L[0] + L[1] * math.cos(q3))
    q1 = math.atan2(y, x) + (0.0 if base > 0 else math.pi)
    absolute = [q2, q2 + q3] + list(phi)
    q = [q1, q2] + [absolute[k] - absolute[k - 1] for k in range(1, len(absolute))]
    out = []
    for v, (lo, hi) in zip(q, arm.limits):
        fits = [w for w in (v + 2 * math.pi * k for k in range(-2, 3)) if lo <= w <= hi]
        if not fits:
            return None
        out.append(fits[0])
    return np.array(out)


@pytest.mark.parametrize("arm", [FOUR, FIVE], ids=["4link", "5link"])
def test_phi_sliders_keep_the_end_point(arm):
    s = X.initial_state(arm)
    pose = X.solve(arm, s)
    assert pose.ok and len(pose.tracks) == arm.n_links - 2 and len(pose.bars) == arm.n_links + 1
    assert pose.points.shape == (arm.n_links + 2, 3)
    moved = 0
    for k, track in enumerate(pose.tracks):
        for lo, hi in track:
            for v in np.linspace(lo, hi, 7):
                phi = list(s.phi)
                phi[k] = v
                pz = X.solve(arm, X.ViewState(s.p, phi, s.branch))
                assert pz.ok, (k, v)
                assert np.linalg.norm(dh_end(arm, pz.q) - np.array(s.p)) < 1e-9
                assert np.linalg.norm(pz.points[-1] - np.array(s.p)) < 1e-9
                moved += np.abs(pz.q - pose.q).max() > 1e-3
    assert moved > 5                                      # the joints do change


@pytest.mark.parametrize("arm,p", [(FOUR, (0.45, 0.1, 0.35)), (FIVE, (0.5, -0.2, 0.45))], ids=["4link", "5link"])
@pytest.mark.parametrize("branch", [(1, -1), (1, 1), (-1, 1)])
def test_tracks_match_brute_force(arm, p, branch):
    rng = np.random.default_rng(3)
    phi = tuple(rng.uniform(-1.2, 0.4, arm.n_links - 2))
    tracks = T.phi_tracks(arm, p, phi, branch)
    g = -math.pi + T.TRACK_STEP * np.arange(720)
    for k, track in enumerate(tracks):
        brute = np.zeros(g.size, bool)
        for i, v in enumerate(g):
            f = list(phi)
            f[k] = v
            brute[i] = brute_q(arm, p, f, branch) is not None
        assert T.run_intervals(g, brute) == track


def test_brute_force_ik_agrees_with_the_solver():
    s = X.ViewState((0.5, -0.2, 0.45), (-0.4, -0.9, 0.2), (1, -1))
    q = brute_q(FIVE, s.p, s.phi, s.branch)
    assert np.allclose(X.solve(FIVE, s).q, q, atol=1e-12)


@pytest.mark.parametrize("objective", ["manipulability", "limits"])
@pytest.mark.parametrize("arm,step", [(FOUR, 2.0), (FIVE, 6.0)], ids=["4link", "5link"])
def test_best_beats_a_dense_grid(arm, step, objective):
    p, branch = (0.45, 0.05, 0.35), (1, -1)
    s = X.best_state(arm, X.ViewState(p, (0.0,) * (arm.n_links - 2), branch), objective)
    pose = X.solve(arm, s)
    assert pose.ok and np.linalg.norm(dh_end(arm, pose.q) - np.array(p)) < 1e-9
    best = T.objective_values(arm, pose.q, objective)
    m = arm.n_links - 2
    g = np.radians(np.arange(-180.0, 180.0, step))
    PHI = np.stack(np.meshgrid(*([g] * m), indexing="ij"), axis=-1).reshape(-1, m)
    sol = ik_all_n(arm, p, PHI, branch=branch_index(branch))     # checked against brute_q above
    ok = sol.ok & np.isfinite(sol.q).all(axis=-1)
    vals = T.objective_values(arm, np.where(ok[:, None], sol.q, 0.0), objective)[ok]
    assert ok.any() and best >= vals.max() - 1e-12


def test_two_links_have_no_slider():
    arm = redkin.ArmModel(0.3, (0.3, 0.25))
    s = X.initial_state(arm, p=(0.3, 0.1, 0.4))
    pose = X.solve(arm, s)
    assert s.phi == () and pose.tracks == () and pose.ok and len(pose.bars) == 3
    assert np.linalg.norm(dh_end(arm, pose.q) - np.array(s.p)) < 1e-9
    assert X.best_state(arm, s, "manipulability") == s


def test_state_from_q_and_bad_input():
    q = np.array([0.3, 1.0, -0.8, -0.5, 0.2, -0.1])
    s = X.initial_state(FIVE, q=q)
    assert np.allclose(X.solve(FIVE, s).q, q, atol=1e-12)
    with pytest.raises(ValueError, match="6 joint angles"):
        X.initial_state(FIVE, q=[0, 0, 0, 0])
    with pytest.raises(ValueError, match="phi .* must be finite"):
        X.ViewState((0.4, 0, 0.3), (math.nan, 0.0))
    with pytest.raises(ValueError, match="3 planar links takes eps or phi of 1 angle"):
        X.solve(redkin.powercube(), X.ViewState((0.4, 0, 0.3), (0.0, 0.0)))
    with pytest.raises(ValueError, match="5 planar links takes phi of 3 angles"):
        X.solve(FIVE, X.ViewState((0.4, 0, 0.3), 0.0))
    with pytest.raises(ValueError, match="scene: obstacles need an arm of 3 planar links"):
        X.solve(FIVE, s, redkin.Scene([redkin.Sphere((0.3, 0, 0.6), 0.05)]))
    with pytest.raises(ValueError, match="objective"):
        X.best_state(FIVE, s, "speed")

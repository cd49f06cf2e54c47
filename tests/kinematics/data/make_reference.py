"""Reference values for the bit-for-bit check of arms without offsets (issue 20; tests/kinematics/test_offsets.py).

Run ONCE with the code from before the offsets were implemented (main at 92bf3b5):

    PYTHONPATH=/work/main/src .venv/bin/python tests/kinematics/data/make_reference.py

and once more with ``REDKIN_NO_NUMBA=1`` (the NumPy twins' numbers may differ from the compiled
kernels' in the last bit). It writes ``reference_no_offset_numba.npz`` (or ``_numpy.npz``) beside this file: FK, Jacobian, manipulability, null space,
joint points, IK (batch, single target, one branch, n links), exact eps sets (single and batch),
the redundancy map, joint ranges, inverse dynamics and clearances of the paper's arm (and an n-link
arm) on seeded random inputs. The test recomputes every array with the current code on arms with
``lateral_offset = 0`` and no ``base_transform`` and asserts exact equality (bit patterns, NaN included).
"""
from __future__ import annotations

import os

import numpy as np

import redkin
from redkin import kinematics as K, redundancy as R, dynamics as D
from redkin.models import ArmModel
from redkin.obstacles import Scene, Sphere, Box, clearances


def inputs():
    rng = np.random.default_rng(20)
    q = rng.uniform(-np.pi, np.pi, (400, 4))
    P = np.column_stack([rng.uniform(-0.9, 0.9, 400), rng.uniform(-0.9, 0.9, 400), rng.uniform(-0.5, 1.1, 400)])
    P[:5, :2] = 0.0                                        # on the base axis
    E = rng.uniform(-np.pi, np.pi, 400)
    q5 = rng.uniform(-np.pi, np.pi, (200, 5))
    phi5 = rng.uniform(-np.pi, np.pi, (200, 2))
    qd = rng.normal(size=(200, 4))
    qdd = rng.normal(size=(200, 4))
    return q, P, E, q5, phi5, qd, qdd


def compute(arms):
    """Every reference array, from the arms ``arms = (paper, lwa, five)``."""
    paper, lwa, five = arms
    q, P, E, q5, phi5, qd, qdd = inputs()
    out = {}
    for name, arm in (("paper", paper), ("lwa", lwa)):
        out[f"{name}_position"] = K.position(arm, q)
        out[f"{name}_position1"] = np.stack([K.position(arm, v) for v in q[:50]])
        out[f"{name}_fk"] = K.fk(arm, q)
        out[f"{name}_joints"] = K.joint_positions(arm, q)
        out[f"{name}_jacobian"] = K.jacobian(arm, q)
        out[f"{name}_manip"] = K.manipulability(arm, q)
        out[f"{name}_null"] = K.null_space(arm, q)
        s = K.ik_all(arm, P, E)
        out[f"{name}_ik_q"], out[f"{name}_ik_st"] = s.q, s.status
        s1 = [K.ik_all(arm, P[i].tolist(), float(E[i])) for i in range(60)]
        out[f"{name}_ik1_q"] = np.stack([v.q for v in s1])
        out[f"{name}_ik1_st"] = np.stack([v.status for v in s1])
        sb = K.ik(arm, P, E, base=-1, elbow=-1)
        out[f"{name}_ikb_q"], out[f"{name}_ikb_st"] = sb.q, sb.status
        out[f"{name}_planar_ik"] = K.planar_ik(arm, P, E, -1, 1)
        rr = R.redundant_ranges(arm, P[:300])
        out[f"{name}_ranges"] = np.array([[len(iv) for iv in r.sets] for r in rr])
        out[f"{name}_range_ends"] = np.array([v for r in rr for iv in r.sets for ab in iv for v in ab])
        r1 = [R.redundant_range(arm, P[i]) for i in range(40)]
        out[f"{name}_range1_ends"] = np.array([v for r in r1 for iv in r.sets for ab in iv for v in ab])
        out[f"{name}_map"] = R.redundancy_map(arm, P)
        jr = [R.joint_ranges(arm, P[i], (-2.0, 1.5)) for i in range(5, 25)]
        out[f"{name}_jr_lo"] = np.stack([j.lo for j in jr])
        out[f"{name}_jr_hi"] = np.stack([j.hi for j in jr])
        # the vectorised search (the only one at 92bf3b5): the compiled kernel of issue 23 visits the cells in
        # another order: it agrees within the certified gap, not bit for bit (tests/redundancy/test_nearest_kernel.py)
        ns = R.ik_nearest(arm, P[5:45], q[5:45], _twin=True)
        out[f"{name}_nearest_q"], out[f"{name}_nearest_eps"] = ns.q, ns.eps
        out[f"{name}_tau"] = D.inverse_dynamics(arm, q[:200], qd, qdd)
        out[f"{name}_mass"] = D.mass_matrix(arm, q[:50])
        scene = Scene([Sphere((0.4, 0.1, 0.5), 0.08), Box((0.2, -0.3, 0.2), (0.1, 0.05, 0.2))])
        out[f"{name}_clear"] = clearances(arm, q, scene)
    s5 = K.ik_all(five, P[:200], phi=phi5)
    out["five_ik_q"], out["five_ik_st"] = s5.q, s5.status
    out["five_position"] = K.position(five, q5)
    out["five_jacobian"] = K.jacobian(five, q5)
    out["five_joints"] = K.joint_positions(five, q5)
    out["five_tau"] = D.inverse_dynamics(five, q5, np.ones((200, 5)), np.zeros((200, 5)))
    return out


def arms():
    return (redkin.powercube(), redkin.powercube("lwa"),
            ArmModel(0.3, (0.3, 0.25, 0.2, 0.15), limits=[(-3, 3), (-2.5, 2.5), (-2.8, 2.8), (-2, 2), (-3, 3)]))


if __name__ == "__main__":
    from redkin._backend import COMPILED
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                        f"reference_no_offset_{'numba' if COMPILED else 'numpy'}.npz")
    np.savez_compressed(path, **compute(arms()))
    print("wrote", path)

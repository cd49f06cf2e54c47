"""Shared checks of the planning tests (imported as planning.cases): MuJoCo's inverse dynamics, and which
constraint empties a sample's feasible eps set by dense sampling (independent of the exact sets)."""
from __future__ import annotations

import numpy as np


def mujoco_torques(arm, q, qd, qdd):
    """MuJoCo's ``mj_inverse`` on the arm's MJCF at each row of q, qd, qdd (N, nj): (N, nj) N m."""
    import mujoco
    m = mujoco.MjModel.from_xml_string(arm.to_mjcf())
    d = mujoco.MjData(m)
    out = np.empty_like(q)
    for i in range(q.shape[0]):
        d.qpos[:], d.qvel[:], d.qacc[:] = q[i], qd[i], qdd[i]
        mujoco.mj_inverse(m, d)
        out[i] = d.qfrc_inverse
    return out


def dense_blame(arm, path, t0, dt, scene, margin, torque_scale=None, branch=(1, 1), cells=1440):
    """Which constraint empties the feasible eps set at time ``t0`` (s), by dense sampling of eps, independently
    of the exact sets: (kind or None, count of sampled eps left).

    ``cells`` eps on the circle; each is checked for the IK within the joint limits (at t0 - dt, t0, t0 + dt),
    the arm off itself and the scene's floor, every link ``margin`` off ``scene`` and, with ``torque_scale``,
    the held-eps torque (central differences of the IK, MuJoCo's ``mj_inverse``) within that fraction of the
    limits; in the order of :data:`redkin.planning.feasible.CUT_ORDER`, a kind that leaves no sampled eps is
    blamed and skipped (the set before it kept), as :func:`redkin.planning.feasible.combine` does.
    Returns ``{kind: True where it emptied the set}`` and the number of eps meeting every unblamed kind.
    """
    from redkin.kinematics import inverse
    from redkin.obstacles.clearance import q_clearances
    from redkin.obstacles.selfcollision import q_self_clearances
    E = np.linspace(-np.pi, np.pi, cells, endpoint=False)
    sols = [inverse.ik(arm, np.broadcast_to(path(t0 + k * dt), (E.size, 3)), E, base=branch[0], elbow=branch[1])
            for k in (-1, 0, 1)]
    ok = sols[0].ok & sols[1].ok & sols[2].ok
    q = [np.where(ok[:, None], s.q, 0.0) for s in sols]
    good = {"self_collision": q_self_clearances(arm, q[1], scene.floor).min(axis=-1) >= 0,
            "obstacles": q_clearances(arm, q[1], scene).reshape(E.size, -1).min(axis=-1) >= margin}
    if torque_scale is not None:
        qd, qdd = (q[2] - q[0]) / (2 * dt), (q[2] - 2 * q[1] + q[0]) / dt ** 2
        good["torque"] = np.zeros(E.size, bool)
        good["torque"][ok] = np.all(np.abs(mujoco_torques(arm, q[1][ok], qd[ok], qdd[ok]))
                                    <= torque_scale * arm.torque_limits, axis=1)
    have, blamed = ok.copy(), {}
    for kind, g in good.items():
        left = have & g
        blamed[kind] = not left.any()
        if left.any():
            have = left
    return blamed, int(have.sum())

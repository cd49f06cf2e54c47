"""Arms with a radial offset a, a lateral offset d and base transforms, and a reference FK written out independently of redkin
(issue 20): shared by tests/kinematics/test_offsets.py, tests/redundancy/test_offset_ranges.py and the dynamics,
obstacle and export tests of the offsets.

The reference FK is the product of homogeneous transforms with the offset written out:
``T @ Rz(q1) @ Trans(a, d, l1) @ Ry(-q2) @ Trans(l2, 0, 0) @ Ry(-q3) @ ...`` (the pitch axes are -y, a
positive angle raises the link).
"""
from __future__ import annotations

import math

import numpy as np

from redkin.models import ArmModel

TAU = 2 * math.pi


def rot(axis, a):
    c, s = math.cos(a), math.sin(a)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def hom(R=np.eye(3), t=(0.0, 0.0, 0.0)):
    H = np.eye(4)
    H[:3, :3], H[:3, 3] = R, t
    return H


#: A base transform that turns, tilts and moves the base (an arm mounted on a slanted plate).
T_TILT = hom(rot("z", 0.7) @ rot("x", 0.25) @ rot("y", -0.4), (0.012, -0.045, 0.08))
#: A base transform about z only (a yaw axis 12 mm beside the base link origin, as OpenManipulator-X).
T_FLAT = hom(rot("z", -0.3), (0.012, 0.0, 0.077))

LIMITS = [(-2.9, 2.9), (-1.9, 2.1), (-2.5, 2.5), (-2.0, 2.0)]
ARMS = {
    "d": ArmModel(0.30, (0.30, 0.30, 0.20), lateral_offset=0.06),
    "d<0, T": ArmModel(0.30, (0.30, 0.30, 0.20), lateral_offset=-0.11, base_transform=T_TILT),
    "d, T, limits": ArmModel(0.25, (0.35, 0.25, 0.15), limits=LIMITS, lateral_offset=0.0052, base_transform=T_FLAT),
    "T only": ArmModel(0.30, (0.30, 0.30, 0.20), base_transform=T_TILT),
    # the shoulder in front of / behind the yaw axis along the arm (SO-100 / SO-101: ~30.5 mm)
    "a": ArmModel(0.30, (0.30, 0.30, 0.20), radial_offset=0.0306),
    "a<0, d, T, limits": ArmModel(0.25, (0.35, 0.25, 0.15), limits=LIMITS, radial_offset=-0.04,
                                  lateral_offset=0.0052, base_transform=T_FLAT),
    "a, d<0, T": ArmModel(0.30, (0.30, 0.30, 0.20), radial_offset=0.05, lateral_offset=-0.11, base_transform=T_TILT),
}
ARM_IDS = sorted(ARMS)


def ref_points(arm, q):
    """Every chain point (O, A, ..., D) of one configuration q (1 + n,) by the transform product (link frame)."""
    T = hom() if arm.base_transform is None else arm.base_transform
    H = T @ hom(rot("z", q[0])) @ hom(t=(arm.radial_offset, arm.lateral_offset, arm.base_height))
    pts = [T[:3, 3], H[:3, 3]]
    for qj, lj in zip(q[1:], arm.links):
        H = H @ hom(rot("y", -qj)) @ hom(t=(lj, 0.0, 0.0))
        pts.append(H[:3, 3])
    return np.array(pts), H


def _rot_many(axis, a):
    """:func:`rot` of every angle of ``a`` (...,): (..., 3, 3)."""
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(c), np.zeros_like(c)
    rows = {"y": ((c, z, s), (z, o, z), (-s, z, c)), "z": ((c, -s, z), (s, c, z), (z, z, o))}[axis]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def _hom_many(R):
    """:func:`hom` of a stack of rotations R (..., 3, 3): (..., 4, 4)."""
    H = np.zeros(R.shape[:-2] + (4, 4))
    H[..., :3, :3], H[..., 3, 3] = R, 1.0
    return H


def ref_position(arm, q):
    """The end point of every configuration of q (..., 1 + n) by the transform product of :func:`ref_points`,
    taken for the whole stack at once: (..., 3)."""
    q = np.asarray(q, dtype=float)
    T = hom() if arm.base_transform is None else arm.base_transform
    H = T @ _hom_many(_rot_many("z", q[..., 0])) @ hom(t=(arm.radial_offset, arm.lateral_offset, arm.base_height))
    for j, lj in enumerate(arm.links):
        H = H @ _hom_many(_rot_many("y", -q[..., j + 1])) @ hom(t=(lj, 0.0, 0.0))
    return H[..., :3, 3]


def configs(arm, n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (n, len(arm.links) + 1))

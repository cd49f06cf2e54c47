"""The static dynamics model of an arm (Pinocchio's ``Model``): its inertial parameters packed for the kernels.

:func:`dynamics_model` packs an arm once (cached by the arm's value): per body
mass, centre of mass, inertia about it and the body origin in its parent's
frame, the payload merged into the last link (parallel-axis theorem). The
functions of :mod:`redkin.dynamics.rnea` and the simulator read it; it holds
no state (the simulator's mutable state lives in its own data object).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..models.arm import ArmModel

__all__ = ["GRAVITY", "DynamicsModel", "dynamics_model", "merged_bodies"]

#: Gravity (m/s^2) along -z: MuJoCo's default, so that the simulated arm and the model agree.
GRAVITY = 9.81


@dataclass(frozen=True, eq=False)
class DynamicsModel:
    """Packed inertial parameters of an arm.

    Attributes
    ----------
    packed : ndarray, (B, 13), read-only
        Per body ``mass, cx, cy, cz, ixx, iyy, izz, ixy, ixz, iyz, px, py, pz``
        (kg, m, kg m^2, m): see :mod:`redkin._backend.rnea`.
    n_joints : int
        B = number of links + 1.
    gravity : float
        m/s^2 along -z.
    """

    packed: np.ndarray
    n_joints: int
    gravity: float = GRAVITY


def merged_bodies(arm):
    """``(mass, com (3,), inertia (3, 3))`` per body (kg, m, kg m^2, body frames), the payload merged into the last.

    Examples
    --------
    >>> from redkin import powercube
    >>> m, c, I = merged_bodies(powercube().with_dynamics(payload=1.0))[-1]
    >>> round(m, 6), [round(float(v), 6) for v in c]
    (4.178054, [0.123935, 0.0, 0.0])
    """
    out = [(b.mass, np.array(b.com), b.matrix) for b in arm.inertia.bodies]
    pl = arm.inertia.payload
    if pl is not None:
        m1, c1, I1 = out[-1]
        m2, c2, I2 = pl.mass, np.array(pl.com) + [arm.links[-1], 0.0, 0.0], pl.matrix
        m = m1 + m2
        c = (m1 * c1 + m2 * c2) / m
        shift = lambda mi, d: mi * (d @ d * np.eye(3) - np.outer(d, d))  # noqa: E731
        out[-1] = (m, c, I1 + shift(m1, c1 - c) + I2 + shift(m2, c2 - c))
    return out


#: A base transform may tilt the yaw axis by at most this much (rad) for the dynamics, whose gravity is along -z
#: of the base frame O (CAD rounding of a vertical axis is ~1e-5 rad: a relative error of that size in g).
MAX_TILT = 1e-4


@functools.lru_cache(maxsize=64)
def _packed(arm):
    rows = []
    T = arm.base_transform
    if T is not None:
        tilt = math.acos(min(1.0, max(-1.0, float(T[2, 2]))))
        if tilt > MAX_TILT:
            raise ValueError(f"the dynamics take gravity along -z of the arm's base frame; this arm's base_transform "
                             f"tilts the yaw axis by {tilt:.6g} rad from the vertical (at most {MAX_TILT:g})")
    # the first pitch body sits at (0, d, l1) in body 0: the chain plane at the lateral offset d (issue 20)
    origins = [(0.0, 0.0, 0.0), (0.0, arm.lateral_offset, arm.base_height)] + [(v, 0.0, 0.0) for v in arm.links[:-1]]
    for (m, c, I), p in zip(merged_bodies(arm), origins):
        rows.append([m, *c, I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2], *p])
    P = np.ascontiguousarray(rows, dtype=float)
    P.setflags(write=False)
    return DynamicsModel(P, len(arm.links) + 1)


def dynamics_model(arm: ArmModel) -> DynamicsModel:
    """The packed :class:`DynamicsModel` of ``arm`` (cached by value).

    Examples
    --------
    >>> from redkin import powercube
    >>> dynamics_model(powercube()).packed.shape
    (4, 13)
    """
    if isinstance(arm, DynamicsModel):
        return arm
    return _packed(arm)

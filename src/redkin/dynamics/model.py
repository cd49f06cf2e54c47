"""The static dynamics model of an arm (Pinocchio's ``Model``): its inertial parameters packed for the kernels.

:func:`dynamics_model` packs an arm once (cached by the arm's value): per body
mass, centre of mass, inertia about it and the body origin in its parent's
frame, the payload merged into the last link (parallel-axis theorem). The
functions of :mod:`redkin.dynamics.rnea` and the simulator read it; it holds
no state (the simulator's mutable state lives in its own data object).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..models.arm import ArmModel, joint_origins

__all__ = ["GRAVITY", "DynamicsModel", "dynamics_model", "merged_bodies"]

#: Gravity (m/s^2) along -z: MuJoCo's default, so that the simulated arm and the model agree.
GRAVITY = 9.81


#: The kernels' base acceleration without gravity.
NO_GRAVITY = np.zeros(3)
NO_GRAVITY.setflags(write=False)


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
        m/s^2, along -``up``.
    up : ndarray (3,), read-only
        The world's vertical (unit) in the arm's base frame O: ``R^T (0, 0, 1)`` for a
        ``base_transform`` of rotation R (the base link frame's z is the vertical, as
        MuJoCo's world z in :func:`redkin.sim.to_mjcf`); (0, 0, 1) without one.
    """

    packed: np.ndarray
    n_joints: int
    gravity: float = GRAVITY
    up: np.ndarray = None  # type: ignore[assignment]  # None: (0, 0, 1), set in __post_init__

    def __post_init__(self):
        if self.up is None:
            up = np.array([0.0, 0.0, 1.0])
            up.setflags(write=False)
            object.__setattr__(self, "up", up)
        g = self.gravity * self.up
        g.setflags(write=False)
        object.__setattr__(self, "_g", g)
        # private writable copies for the one-sample call: Numba's dispatcher types read-only arrays by a slower path
        object.__setattr__(self, "_kernel_args", (np.array(self.packed), np.array(g), np.array(NO_GRAVITY)))

    def base_acceleration(self, gravity: bool = True) -> np.ndarray:
        """The kernels' ``g`` (3,): the base's upward acceleration in O, ``gravity * up`` (m/s^2), or zeros."""
        return self._g if gravity else NO_GRAVITY  # type: ignore[attr-defined]  # set in __post_init__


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


@functools.lru_cache(maxsize=64)
def _packed(arm):
    rows = []
    # the first pitch body sits at (a, d, l1) in body 0: the radial and lateral offsets (issue 20)
    origins = joint_origins(arm)
    for (m, c, I), p in zip(merged_bodies(arm), origins):
        rows.append([m, *c, I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2], *p])
    P = np.ascontiguousarray(rows, dtype=float)
    P.setflags(write=False)
    T = arm.base_transform
    up = np.array([0.0, 0.0, 1.0]) if T is None else np.array(T[2, :3], dtype=float)   # R^T e_z: the vertical in O
    up.setflags(write=False)
    return DynamicsModel(P, len(arm.links) + 1, up=up)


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
    hit = arm.__dict__.get("_dynamics_model")         # cached on the (immutable) arm: no hash of its value per call
    if hit is None:
        hit = _packed(arm)
        arm.__dict__["_dynamics_model"] = hit         # beside its fields, as functools.cached_property stores
    return hit

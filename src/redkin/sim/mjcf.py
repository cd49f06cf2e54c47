"""The MJCF (MuJoCo's model format) of an arm, generated from the same numbers as :mod:`redkin.dynamics`.

:func:`to_mjcf` writes one body per joint with its ``<inertial>`` from
:func:`redkin.dynamics.model.merged_bodies` (the payload merged into the last
link, or, with ``payload=False``, left out), hinge joints (q1 about z, the
pitch joints about -y, frames as :mod:`redkin.models.inertia`), torque motors
with ``forcerange`` = the arm's torque limits, a site ``end`` at the end point
D, and capsules for the picture only (no mass, no contacts). Gravity 9.81 m/s^2
along -z, timestep 1 ms. The offsets (issue 20): body 1 (the first pitch body)
sits at ``(0, d, l1)`` in body 0 (the lateral offset d), and body 0 at the
arm's ``base_transform`` in the world (the frame of targets and results), so
the site ``end`` is where :func:`redkin.kinematics.position` puts the end point.
"""
from __future__ import annotations

import math

import numpy as np

from .._typing import ArrayLike
from ..dynamics.model import GRAVITY, merged_bodies
from ..models.arm import ArmModel, joint_origins

__all__ = ["to_mjcf", "JOINT_NAMES"]

#: Link radius (m) of the drawn capsules (drawing only).
DRAW_RADIUS = 0.035


def JOINT_NAMES(arm):
    """``q1, q2, ...``: the MJCF joint (and actuator) names of ``arm``."""
    return [f"q{j + 1}" for j in range(len(arm.links) + 1)]


def _f(v):
    return repr(float(v))


def _vec(v):
    return " ".join(_f(x) for x in v)


def _quat(R):
    """The unit quaternion (w, x, y, z) of a rotation matrix R (3, 3) (Shepperd's method: the largest pivot)."""
    t = np.trace(R)
    k = int(np.argmax([t, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        w = math.sqrt(1.0 + t) / 2
        q = (w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w))
    else:
        i, j, m = k - 1, k % 3, (k + 1) % 3
        v = math.sqrt(1.0 + R[i, i] - R[j, j] - R[m, m]) / 2
        q = [(R[m, j] - R[j, m]) / (4 * v), 0.0, 0.0, 0.0]
        q[1 + i], q[1 + j], q[1 + m] = v, (R[j, i] + R[i, j]) / (4 * v), (R[m, i] + R[i, m]) / (4 * v)
    q = np.array(q, dtype=float)
    return q / np.linalg.norm(q)


def to_mjcf(arm: ArmModel, timestep: float = 0.001, damping: ArrayLike = 0.0, armature: ArrayLike = 0.0,
            limits: bool = True, payload: bool = True, integrator: str = "Euler",
            energy: bool = False) -> str:
    """The MJCF text of ``arm`` for MuJoCo.

    Parameters
    ----------
    arm : ArmModel
    timestep : float
        s, > 0 (default 1 ms).
    damping, armature : float or (n + 1,) array_like
        Joint viscous damping (N m s/rad) and motor inertia (kg m^2), >= 0. The
        controller's model (:mod:`redkin.dynamics`) has neither.
    limits : bool
        Joint position limits from ``arm.limits`` on the joints whose range is
        less than a full turn; False: none (the inverse-dynamics checks).
    payload : bool
        Include ``arm.inertia.payload``.
    integrator : {"Euler", "RK4", "implicit", "implicitfast"}
    energy : bool
        Let MuJoCo compute the energy (``data.energy``).

    Examples
    --------
    >>> from redkin import powercube
    >>> xml = to_mjcf(powercube())
    >>> xml.count("<joint "), 'forcerange="-370.0 370.0"' in xml
    (4, True)
    """
    n = len(arm.links) + 1
    if not (isinstance(timestep, (int, float)) and not isinstance(timestep, bool) and timestep > 0
            and math.isfinite(timestep)):
        raise ValueError(f"timestep must be > 0 (s), got {timestep!r}")
    if integrator not in ("Euler", "RK4", "implicit", "implicitfast"):
        raise ValueError(f"integrator must be Euler, RK4, implicit or implicitfast, got {integrator!r}")
    damp = np.broadcast_to(np.asarray(damping, dtype=float), (n,))
    arma = np.broadcast_to(np.asarray(armature, dtype=float), (n,))
    for name, v in (("damping", damp), ("armature", arma)):
        if not (np.all(np.isfinite(v)) and np.all(v >= 0)):
            raise ValueError(f"{name} must be >= 0, got {v.tolist()}")
    src = arm if payload or arm.inertia.payload is None else arm.with_dynamics(
        inertia=type(arm.inertia)(arm.inertia.bodies, None))
    bodies = merged_bodies(src)
    origins = joint_origins(arm)
    names = JOINT_NAMES(arm)
    flag = '\n    <flag energy="enable"/>' if energy else ""
    lines = [f'<mujoco model="{arm.name}">',
             '  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>',
             f'  <option timestep="{_f(timestep)}" gravity="0 0 {_f(-GRAVITY)}" integrator="{integrator}">{flag}',
             '  </option>',
             '  <visual><global offwidth="640" offheight="480"/><quality shadowsize="0"/>'
             '<headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6"/><rgba haze="0.85 0.9 0.95 1"/></visual>',
             '  <default><geom contype="0" conaffinity="0" rgba="0.85 0.55 0.2 1"/></default>',
             '  <worldbody>',
             '    <light pos="0 -1 2" dir="0 0.5 -1"/>',
             '    <geom name="floor" type="plane" size="1.2 1.2 0.01" rgba="0.9 0.9 0.9 1"/>']
    ind = "    "
    for k in range(n):
        m, c, I = bodies[k]
        if k == 0 and arm.base_transform is not None:         # body 0 at T in the world (the link frame)
            T = arm.base_transform
            lines.append(f'{ind}<body name="body0" pos="{_vec(T[:3, 3])}" quat="{_vec(_quat(T[:3, :3]))}">')
        else:
            lines.append(f'{ind}<body name="body{k}" pos="{_vec(origins[k])}">')
        ind2 = ind + "  "
        lines.append(f'{ind2}<inertial pos="{_vec(c)}" mass="{_f(m)}" '
                     f'fullinertia="{_vec([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])}"/>')
        axis = "0 0 1" if k == 0 else "0 -1 0"
        lo, hi = arm.limits[k]
        rng = f' range="{_f(lo)} {_f(hi)}"' if limits and hi - lo < 2 * math.pi - 1e-12 else ""
        lines.append(f'{ind2}<joint name="{names[k]}" type="hinge" axis="{axis}" damping="{_f(damp[k])}" '
                     f'armature="{_f(arma[k])}"{rng}/>')
        if k == 0:
            lines.append(f'{ind2}<geom type="cylinder" fromto="0 0 0 0 0 {_f(arm.base_height)}" '
                         f'size="{_f(1.3 * DRAW_RADIUS)}" rgba="0.3 0.3 0.35 1"/>')
            if arm.lateral_offset != 0.0 or arm.radial_offset != 0.0:
                lines.append(f'{ind2}<geom type="capsule" fromto="0 0 {_f(arm.base_height)} '
                             f'{_vec(origins[1])}" size="{_f(DRAW_RADIUS)}" rgba="0.3 0.3 0.35 1"/>')
        else:
            lines.append(f'{ind2}<geom type="capsule" fromto="0 0 0 {_f(arm.links[k - 1])} 0 0" '
                         f'size="{_f(DRAW_RADIUS)}"/>')
        ind = ind2
    lines.append(f'{ind}<site name="end" pos="{_f(arm.links[-1])} 0 0" size="0.02" rgba="0.1 0.4 0.9 1"/>')
    if payload and arm.inertia.payload is not None:
        pc = np.array(arm.inertia.payload.com) + [arm.links[-1], 0, 0]
        lines.append(f'{ind}<geom name="payload" type="sphere" pos="{_vec(pc)}" size="0.045" rgba="0.2 0.6 0.2 1"/>')
    for k in range(n - 1, -1, -1):
        ind = ind[:-2]
        lines.append(f'{ind}  </body>')
    lines.append('  </worldbody>')
    lines.append('  <actuator>')
    for k in range(n):
        t = float(arm.torque_limits[k])
        lines.append(f'    <motor name="{names[k]}" joint="{names[k]}" gear="1" ctrllimited="false" '
                     f'forcerange="{_f(-t)} {_f(t)}"/>' if math.isfinite(t) else
                     f'    <motor name="{names[k]}" joint="{names[k]}" gear="1"/>')
    lines.append('  </actuator>')
    lines.append('</mujoco>')
    return "\n".join(lines) + "\n"

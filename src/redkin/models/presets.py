"""Presets: the paper's SCHUNK PowerCube arm, with the paper's limits or those of SCHUNK's LWA URDF.

Every LWA-limited arm in redkin is built here, by :func:`powercube`.
"""
from __future__ import annotations

import math

from .arm import ArmModel, ArmT

__all__ = ["powercube", "PRESET_LIMITS", "LWA_PITCH_LIMIT", "LWA_ROLL_LIMIT", "LWA_SPEED_LIMIT", "LWA_ACCEL_LIMIT",
           "POWERCUBE_BASE_HEIGHT", "POWERCUBE_LINKS"]

#: l1 (m), paper Table 2.
POWERCUBE_BASE_HEIGHT = 0.30
#: l2, l3, l4 (m), paper Table 2.
POWERCUBE_LINKS = (0.30, 0.30, 0.20)
#: Pitch-joint position limit (rad) of SCHUNK's LWA, from the public URDF
#: ``schunk_description/urdf/lwa/lwa.urdf.xacro`` (ipa320/schunk_modular_robotics):
#: joints 2, 4, 6 have ``lower="-1.97" upper="1.97"``.
LWA_PITCH_LIMIT = 1.97
#: Roll/yaw-joint position limit (rad) in the same URDF: ``lower="-3.1415" upper="3.1415"``.
LWA_ROLL_LIMIT = 3.1415
#: Joint speed limit (rad/s) of every joint in the same URDF: ``velocity="2.0"``.
LWA_SPEED_LIMIT = 2.0
#: Joint acceleration limit (rad/s^2) of every joint: the ``MaxAcc`` the IPA powercube_chain driver set on the
#: PowerCube modules of Care-O-bot 3's LWA (7 joints), ``MaxAcc: [0.8,0.8,0.8,0.8,0.8,0.8,0.8]`` in
#: ``ros/launch/arm.yaml`` of ipa320/schunk_modular_robotics, commit a751712d94ce864330198cd0d1c640899160d0c6
#: (2010-03-30; the file left the repository on 2010-04-06). It is a configured FMAXACC (the m5api's
#: ``PCube_setMaxAcc``), not a hardware maximum: no public source gives the modules' (docs/dynamics.md).
LWA_ACCEL_LIMIT = 0.8
#: The limit sets of :func:`powercube` (rad), by name.
PRESET_LIMITS = {
    "paper": ((-math.pi, math.pi),) * 4,
    "lwa": ((-LWA_ROLL_LIMIT, LWA_ROLL_LIMIT),) + ((-LWA_PITCH_LIMIT, LWA_PITCH_LIMIT),) * 3,
}


def powercube(limits: str = "paper", cls: type[ArmT] = ArmModel) -> ArmT:  # type: ignore[assignment]
    """The paper's SCHUNK PowerCube arm with joints 4 and 6 locked (Table 2).

    l1 = l2 = l3 = 0.30 m, l4 = 0.20 m.

    Parameters
    ----------
    limits : {"paper", "lwa"}
        ``"paper"`` (default): [-pi, pi] on every joint, as the paper's
        simulation assumes (its path, eq. 43, needs the links to fold past
        +-113 deg). ``"lwa"``: the limits of SCHUNK's LWA public URDF
        (``schunk_description/urdf/lwa/lwa.urdf.xacro``, ipa320/schunk_modular_robotics):
        +-3.1415 rad on the base joint (a roll/yaw joint there), +-1.97 rad on
        the pitch joints q2-q4. Both presets carry that URDF's joint speed limit
        of 2.0 rad/s on every joint and the acceleration limit 0.8 rad/s^2 the
        Care-O-bot 3 LWA driver configured (:data:`LWA_ACCEL_LIMIT`).
    cls : type
        The class to build: :class:`ArmModel` here; :func:`redkin.powercube`
        passes :class:`redkin.Arm`.

    Examples
    --------
    >>> powercube().links
    (0.3, 0.3, 0.2)
    >>> powercube("lwa").limits[1].tolist()
    [-1.97, 1.97]
    >>> powercube().accel_limits.tolist()
    [0.8, 0.8, 0.8, 0.8]
    """
    if limits not in PRESET_LIMITS:
        raise ValueError(f"limits must be one of {', '.join(map(repr, PRESET_LIMITS))}, got {limits!r}")
    return cls(POWERCUBE_BASE_HEIGHT, POWERCUBE_LINKS, PRESET_LIMITS[limits], [LWA_SPEED_LIMIT] * 4,
               name=f"powercube-{limits}", accel_limits=[LWA_ACCEL_LIMIT] * 4)

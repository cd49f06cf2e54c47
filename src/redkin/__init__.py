"""redkin: closed-form kinematics and redundant-space analysis of yaw + planar-chain redundant arms.

>>> import redkin
>>> arm = redkin.powercube()
>>> sols = arm.ik_all([0.45, 0.0, 0.35], eps=-1.0)
>>> sols.ok.tolist()
[True, True, True, True]
"""
__version__ = "0.1.0"

from . import dh, forward, inverse
from .inverse import BRANCHES, IKSolution, Status, describe, wrap
from .model import Arm, powercube
from . import paths, trajectory
from .trajectory import Trajectory, track

__all__ = ["Arm", "powercube", "dh", "forward", "inverse", "IKSolution", "Status", "BRANCHES", "describe", "wrap"]
__all__ += ["paths", "trajectory", "Trajectory", "track"]
from . import redundancy
from .redundancy import (JointRanges, RedundantRange, joint_ranges, redundancy_map, redundant_range,
                         redundant_ranges, self_motion)
__all__ += ["redundancy", "RedundantRange", "JointRanges", "redundant_range", "redundant_ranges", "self_motion",
            "joint_ranges", "redundancy_map"]

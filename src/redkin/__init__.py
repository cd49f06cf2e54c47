"""redkin: closed-form kinematics and redundant-space analysis of yaw + planar-chain redundant arms.

The curated public API (what the README shows). The layers, bottom to top:
``_numeric``/``_backend`` -> ``models`` -> ``kinematics`` -> ``redundancy`` ->
``planning`` -> :class:`Arm` -> ``viz`` -> ``report`` -> ``cli``
(docs/architecture.md).

>>> import redkin
>>> arm = redkin.powercube()
>>> sols = arm.ik_all([0.45, 0.0, 0.35], eps=-1.0)
>>> sols.ok.tolist()
[True, True, True, True]
"""
__version__ = "0.1.0"

from . import kinematics, models, planning, redundancy
from .arm import Arm, powercube
from .kinematics import BRANCHES, DEFAULT_BRANCH, IKSolution, Status, describe, wrap
from .models import ArmModel, dh
from .planning import BestEps, Trajectory, best_eps, joint_move, paths, track
from .redundancy import (JointRanges, NearestSolution, RedundantRange, ik_nearest, joint_ranges, redundancy_map,
                         redundant_range, redundant_ranges, self_motion)
from . import analysis  # design studies (issue 15)

__all__ = ["Arm", "ArmModel", "powercube", "dh", "kinematics", "models", "planning",
           "IKSolution", "Status", "BRANCHES", "DEFAULT_BRANCH", "describe", "wrap", "paths",
           "Trajectory", "track", "joint_move", "best_eps", "BestEps", "redundancy", "RedundantRange",
           "JointRanges", "redundant_range", "redundant_ranges", "self_motion", "joint_ranges", "redundancy_map",
           "ik_nearest", "NearestSolution", "analysis"]

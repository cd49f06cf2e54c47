"""Planning (paper §4): Cartesian paths, what is maximised (objectives), how eps is chosen along a path
(policies, the DP), track, the Trajectory value, timed motion and the best eps of a target.

Modules: :mod:`.paths`, :mod:`.scaling` (rest-to-rest time scalings), :mod:`.feasible` (the feasible eps set per
sample and the eps grid), :mod:`.objectives`, :mod:`.dp`, :mod:`.policies`, :mod:`.tracking` (:func:`track`),
:mod:`.trajectory` (:class:`Trajectory`), :mod:`.summary` (its report and text table), :mod:`.timing`
(:func:`joint_move`), :mod:`.optimum` (:func:`best_eps` of one target, every branch), :mod:`.serial` (JSON values).
"""
from . import avoidance, dp, feasible, objectives, optimum, paths, policies, scaling, serial, timing
from .avoidance import Clearance, Repulsive
from .objectives import margins, min_margin
from .optimum import BestEps, best_eps
from .paths import Path
from .policies import (POLICIES, Choice, Constant, CoupledPolicy, LimitMargin, Manipulability, Maximize, MidRange,
                       Policy, RandomPerSample, policy_from)
from .timing import JointMove, joint_move
from .tracking import track
from .trajectory import Recorded, Trajectory

__all__ = ["paths", "scaling", "feasible", "objectives", "dp", "policies", "timing", "optimum", "serial", "Path",
           "POLICIES", "Policy", "Choice", "Constant", "MidRange", "CoupledPolicy", "Manipulability", "LimitMargin",
           "Maximize", "RandomPerSample", "policy_from", "best_eps", "BestEps", "margins", "min_margin", "Trajectory",
           "Recorded", "track", "joint_move", "JointMove", "avoidance", "Clearance", "Repulsive"]

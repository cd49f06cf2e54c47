"""Planning (paper §4): Cartesian paths, what is maximised (objectives), how eps is chosen along a path
(policies, the DP), track, and the Trajectory value.

Modules: :mod:`.paths`, :mod:`.feasible` (the feasible eps set per sample and the eps grid),
:mod:`.objectives`, :mod:`.dp`, :mod:`.policies`, :mod:`.tracking` (:func:`track`),
:mod:`.trajectory` (:class:`Trajectory`), :mod:`.summary` (its report and text table).
"""
from . import dp, feasible, objectives, paths, policies
from .objectives import best_eps, margins, min_margin
from .paths import Path
from .policies import (POLICIES, Choice, Constant, CoupledPolicy, LimitMargin, Manipulability, MidRange, Policy,
                       RandomPerSample, policy_from)
from .tracking import track
from .trajectory import Trajectory

__all__ = ["paths", "feasible", "objectives", "dp", "policies", "Path", "POLICIES", "Policy", "Choice", "Constant",
           "MidRange", "CoupledPolicy", "Manipulability", "LimitMargin", "RandomPerSample", "policy_from", "best_eps",
           "margins", "min_margin", "Trajectory", "track"]

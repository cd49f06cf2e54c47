"""Redundant space (paper §3): exact feasible eps sets, self-motion, joint ranges, maps.

Every function takes the arm first and calls the kinematics layer's IK; the
interval ends come from closed forms (:mod:`redkin._backend.candidates`).
"""
from .._numeric import FULL_CIRCLE
from .joints import JointRanges, joint_ranges
from .nearest import NearestSolution, branch_of, ik_nearest
from .ranges import RedundantRange, redundancy_map, redundant_range, redundant_ranges, self_motion
from .planar import RedundantRegion, SampledSet, nlink_redundancy_map, redundant_set, region_slices, sampled_set

__all__ = ["RedundantRange", "JointRanges", "redundant_range", "redundant_ranges", "self_motion",
           "joint_ranges", "redundancy_map", "FULL_CIRCLE", "ik_nearest", "NearestSolution", "branch_of",
           "redundant_set", "RedundantRegion", "SampledSet", "region_slices", "sampled_set", "nlink_redundancy_map"]

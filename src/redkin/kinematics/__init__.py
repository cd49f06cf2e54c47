"""Kinematics (paper §2): forward kinematics, Jacobian, manipulability, null space, and the closed-form IK."""
from .forward import fk, jacobian, joint_positions, manipulability, null_space, planar_jacobian, planar_position, \
    position, redundant_angle, singular_values
from .inverse import BRANCHES, DEFAULT_BRANCH, IKSolution, Status, branch_index, describe, ik, ik_all, \
    Shortfall, parse_branch, planar_ik, shortfall, wrap
from .nlink import ik_all_n, planar_ik_n

__all__ = ["fk", "position", "planar_position", "joint_positions", "jacobian", "planar_jacobian", "manipulability",
           "singular_values", "null_space", "redundant_angle", "ik", "ik_all", "planar_ik", "shortfall", "Shortfall", "IKSolution", "Status", "BRANCHES",
           "DEFAULT_BRANCH", "branch_index", "parse_branch", "describe", "wrap", "ik_all_n", "planar_ik_n"]

"""Dynamics (paper eq. 47's torque bounds): inertial parameters, inverse dynamics, mass matrix, torque limits.

Between :mod:`redkin.kinematics` and :mod:`redkin.redundancy`. Every function
takes the arm first (its ``inertia`` and ``torque_limits``, see
:class:`redkin.models.ArmModel`); joint arrays are ``(..., n + 1)``.
"""
from ..models.inertia import Inertia, LinkInertia, estimate
from .model import GRAVITY, DynamicsModel, dynamics_model
from .rnea import bias_torque, gravity_torque, inverse_dynamics, kinetic_energy, mass_matrix, potential_energy, rnea
from .limits import TorqueCheck, torque_check

__all__ = ["Inertia", "LinkInertia", "estimate", "GRAVITY", "DynamicsModel", "dynamics_model", "inverse_dynamics",
           "mass_matrix", "gravity_torque", "bias_torque", "kinetic_energy", "potential_energy", "TorqueCheck",
           "torque_check", "rnea"]

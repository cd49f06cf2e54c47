""":class:`Arm`: the arm model with the library's functions as methods, and the :func:`powercube` preset.

:class:`Arm` is :class:`redkin.models.ArmModel` (the same immutable value:
geometry, limits, equal by value) plus methods, each one line calling a
function of a layer below (kinematics, redundancy, planning) with the arm as its first
argument. The functions are the reference; the methods are for convenience.
"""
from __future__ import annotations

import dataclasses

from . import kinematics, redundancy
from .kinematics.inverse import DEFAULT_BRANCH
from .models import presets
from .models.arm import ArmModel
from .planning import tracking as _tracking

__all__ = ["Arm", "powercube"]


@dataclasses.dataclass(frozen=True, eq=False, repr=False)   # frozen on the subclass too; ArmModel's eq and repr
class Arm(ArmModel):
    """A yaw + three-parallel-link redundant arm (paper Fig. 2), with methods.

    Parameters as :class:`redkin.models.ArmModel`: ``base_height`` (m),
    ``links`` (l2, l3, l4) (m), ``limits`` (4, 2) (rad), ``speed_limits`` (4,)
    (rad/s), ``name``.

    Examples
    --------
    >>> arm = Arm(base_height=0.30, links=(0.30, 0.30, 0.20))
    >>> arm.position([0, 0, 0, 0])
    array([0.8, 0. , 0.3])
    """

    # -- forward kinematics (redkin.kinematics.forward) ---------------------------------------
    def fk(self, q):
        """End-effector transform (..., 4, 4), eq. (11); see :func:`redkin.kinematics.fk`."""
        return kinematics.fk(self, q)

    def position(self, q):
        """End point D (..., 3) (m), eqs. (12)/(15); see :func:`redkin.kinematics.position`."""
        return kinematics.position(self, q)

    def joint_positions(self, q):
        """Points O, A, B, C, D (..., 5, 3) (m); see :func:`redkin.kinematics.joint_positions`."""
        return kinematics.joint_positions(self, q)

    def jacobian(self, q):
        """Position Jacobian (..., 3, 4) (corrected eq. 16-17); see :func:`redkin.kinematics.jacobian`."""
        return kinematics.jacobian(self, q)

    def manipulability(self, q):
        """Yoshikawa manipulability (...) (m^3), eq. (45); see :func:`redkin.kinematics.manipulability`."""
        return kinematics.manipulability(self, q)

    def null_space(self, q):
        """Unit self-motion direction (..., 4), ker J; see :func:`redkin.kinematics.null_space`."""
        return kinematics.null_space(self, q)

    # -- inverse kinematics (redkin.kinematics.inverse) ---------------------------------------
    def ik(self, p, eps, base=+1, elbow=+1, q1_hint=None, q2_hint=None):
        """One IK branch, eqs. (19)-(39): q (..., 4), ok, status; see :func:`redkin.kinematics.ik`."""
        return kinematics.ik(self, p, eps, base=base, elbow=elbow, q1_hint=q1_hint, q2_hint=q2_hint)

    def ik_all(self, p, eps, q1_hint=None, q2_hint=None, *, out=None):
        """All four IK branches: q (..., 4, 4), ok, status (..., 4); see :func:`redkin.kinematics.ik_all`."""
        return kinematics.ik_all(self, p, eps, q1_hint=q1_hint, q2_hint=q2_hint, out=out)

    # -- redundant space (redkin.redundancy) --------------------------------------------------
    def redundant_range(self, p, q1_hint=None):
        """Exact feasible eps set of one end point, per branch (§3); see :func:`redkin.redundancy.redundant_range`."""
        return redundancy.redundant_range(self, p, q1_hint=q1_hint)

    def self_motion(self, p, eps, q1_hint=None):
        """Configurations along eps with the end point fixed; see :func:`redkin.redundancy.self_motion`."""
        return redundancy.self_motion(self, p, eps, q1_hint=q1_hint)

    def joint_ranges(self, p, eps_range, q1_hint=None):
        """Min/max of each joint over an eps range (Figs. 12-13); see :func:`redkin.redundancy.joint_ranges`."""
        return redundancy.joint_ranges(self, p, eps_range, q1_hint=q1_hint)

    def redundancy_map(self, points, q1_hint=None):
        """Measure of the feasible eps set per branch, (..., 4); see :func:`redkin.redundancy.redundancy_map`."""
        return redundancy.redundancy_map(self, points, q1_hint=q1_hint)

    # -- trajectories (redkin.planning) -------------------------------------------------------
    def track(self, path, dt=0.01, policy="manipulability", branch=DEFAULT_BRANCH, **options):
        """Track a Cartesian path with a chosen eps (§4, eqs. 43-47): a Trajectory; see :func:`redkin.planning.track`.

        ``policy`` is a :class:`redkin.planning.Policy` or its name with ``**options``.
        """
        return _tracking.track(self, path, dt, policy, branch, **options)


def powercube(limits: str = "paper") -> Arm:
    """The paper's SCHUNK PowerCube arm as an :class:`Arm`: :func:`redkin.models.powercube` with methods.

    ``limits`` is ``"paper"`` ([-pi, pi] on every joint) or ``"lwa"`` (SCHUNK's
    LWA URDF: +-3.1415 rad on q1, +-1.97 rad on q2-q4); 2.0 rad/s on every joint.

    >>> powercube("lwa").limits[1].tolist()
    [-1.97, 1.97]
    """
    return presets.powercube(limits, cls=Arm)

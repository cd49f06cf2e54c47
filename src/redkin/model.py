"""The arm: a base yaw joint and a planar chain of three parallel pitch links.

:class:`Arm` is a small immutable value holding the geometry (paper Table 2),
the joint position limits and the joint speed limits. Its methods are thin
wrappers over the functions of :mod:`redkin.forward`, :mod:`redkin.inverse`,
:mod:`redkin.redundancy` and :mod:`redkin.trajectory`, which take the arm as
their first argument.

Conventions (paper Figs. 2-3): the base frame O has z vertical; joint 1 (q1)
turns about z; the shoulder A sits at height ``base_height`` (l1); the pitch
joints q2, q3, q4 turn about parallel horizontal axes; in the arm plane the
end point D has coordinates (m, n) (eq. 13) with m along the direction q1 and
n up from A. ``eps = q2 + q3 + q4`` is the angle of the last link to the
horizontal (eq. 33).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import dh, forward, inverse, redundancy

__all__ = ["Arm", "powercube", "LWA_PITCH_LIMIT", "LWA_ROLL_LIMIT", "LWA_SPEED_LIMIT"]

#: Pitch-joint position limit (rad) of SCHUNK's LWA, from the public URDF
#: ``schunk_description/urdf/lwa/lwa.urdf.xacro`` (ipa320/schunk_modular_robotics):
#: joints 2, 4, 6 have ``lower="-1.97" upper="1.97"``.
LWA_PITCH_LIMIT = 1.97
#: Roll/yaw-joint position limit (rad) in the same URDF: ``lower="-3.1415" upper="3.1415"``.
LWA_ROLL_LIMIT = 3.1415
#: Joint speed limit (rad/s) of every joint in the same URDF: ``velocity="2.0"``.
LWA_SPEED_LIMIT = 2.0


def _as_limits(limits, n=4):
    lim = np.array(limits, dtype=float)
    if lim.shape != (n, 2):
        raise ValueError(f"limits must be {n} (lo, hi) pairs, got shape {lim.shape}")
    if np.any(np.isnan(lim)) or np.any(lim[:, 0] > lim[:, 1]):
        raise ValueError(f"each joint limit must satisfy lo <= hi, got {lim.tolist()}")
    if np.any(lim[:, 1] - lim[:, 0] > 2 * math.tau):
        raise ValueError("a joint's limits may span at most 4*pi")
    return lim


@dataclass(frozen=True, eq=False)
class Arm:
    """A yaw + three-parallel-link redundant arm (paper Fig. 2).

    Parameters
    ----------
    base_height : float
        l1, height of the shoulder axis above the base (m).
    links : (float, float, float)
        l2, l3, l4, lengths of the three planar links (m).
    limits : (4, 2) array_like, optional
        Joint position limits ``(lo, hi)`` (rad), inclusive. Default
        ``[-pi, pi]`` on every joint, i.e. no limit.
    speed_limits : (4,) array_like, optional
        Joint speed limits (rad/s), used by the trajectory checks. Default inf.
    name : str
        A label for reports.

    Examples
    --------
    >>> arm = Arm(base_height=0.30, links=(0.30, 0.30, 0.20))
    >>> arm.position([0, 0, 0, 0])
    array([0.8, 0. , 0.3])
    """

    base_height: float
    links: tuple[float, float, float]
    limits: np.ndarray = field(default=None)
    speed_limits: np.ndarray = field(default=None)
    name: str = "arm"

    def __post_init__(self):
        links = tuple(float(v) for v in self.links)
        if len(links) != 3 or not all(math.isfinite(v) and v > 0 for v in links):
            raise ValueError(f"links must be three positive lengths (m), got {self.links!r}")
        h = float(self.base_height)
        if not math.isfinite(h):
            raise ValueError(f"base_height must be finite, got {self.base_height!r}")
        lim = _as_limits([(-math.pi, math.pi)] * 4 if self.limits is None else self.limits)
        spd = np.full(4, np.inf) if self.speed_limits is None else np.array(self.speed_limits, dtype=float)
        if spd.shape != (4,) or np.any(~(spd > 0)):
            raise ValueError(f"speed_limits must be 4 positive values (rad/s), got {self.speed_limits!r}")
        lim.setflags(write=False)
        spd.setflags(write=False)
        object.__setattr__(self, "links", links)
        object.__setattr__(self, "base_height", h)
        object.__setattr__(self, "limits", lim)
        object.__setattr__(self, "speed_limits", spd)
        # (l1, l2, l3, l4, lo1, hi1, ..., lo4, hi4): the packed form the IK kernel reads
        object.__setattr__(self, "_geometry", np.concatenate([[h], links, lim.ravel()]))
        # free-joint hints of the IK (q1 on the base axis, q2 at the shoulder): 0, or the nearest limit
        object.__setattr__(self, "_default_hints", tuple(np.asarray(float(np.clip(0.0, *lim[j]))) for j in (0, 1)))

    # -- geometry -----------------------------------------------------------------------------
    @property
    def reach(self) -> float:
        """l2 + l3 + l4: the largest distance from the shoulder A to the end point D (m)."""
        return sum(self.links)

    def dh_table(self):
        """Table 1 rows ``(a_{i-1}, alpha_{i-1}, d_i, joint index or None)``, SI units.

        >>> powercube().dh_table()[1]
        (0.0, 1.5707963267948966, 0.0, 1)
        """
        l2, l3, l4 = self.links
        h = math.pi / 2
        return [(0.0, 0.0, self.base_height, 0), (0.0, h, 0.0, 1), (l2, 0.0, 0.0, 2), (l3, 0.0, 0.0, 3), (l4, 0.0, 0.0, None)]

    def chain(self) -> dh.Chain:
        """The :class:`redkin.dh.Chain` of :meth:`dh_table` (eqs. 6-10)."""
        return dh.Chain(tuple(dh.DHRow(a, al, d, j) for a, al, d, j in self.dh_table()))

    def with_limits(self, limits=None, speed_limits=None, name=None) -> "Arm":
        """A copy with other position and/or speed limits, named ``name`` (default: this name + "*")."""
        changed = limits is not None or speed_limits is not None
        return Arm(self.base_height, self.links, self.limits if limits is None else limits,
                   self.speed_limits if speed_limits is None else speed_limits,
                   name if name is not None else self.name + ("*" if changed else ""))

    def __repr__(self) -> str:
        l2, l3, l4 = self.links
        lim = ", ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in self.limits)
        spd = ", ".join(f"{v:.4g}" for v in self.speed_limits)
        return (f"Arm({self.name!r}, l1={self.base_height:g} m, links=({l2:g}, {l3:g}, {l4:g}) m, "
                f"limits=[{lim}] rad, speed_limits=[{spd}] rad/s)")

    # -- forward kinematics (redkin.forward) --------------------------------------------------
    def fk(self, q):
        """End-effector transform, eq. (11). See :func:`redkin.forward.fk`."""
        return forward.fk(self, q)

    def position(self, q):
        """End point D, eqs. (12)/(15). See :func:`redkin.forward.position`."""
        return forward.position(self, q)

    def joint_positions(self, q):
        """Points O, A, B, C, D. See :func:`redkin.forward.joint_positions`."""
        return forward.joint_positions(self, q)

    def jacobian(self, q):
        """Position Jacobian (corrected eq. 16-17). See :func:`redkin.forward.jacobian`."""
        return forward.jacobian(self, q)

    def manipulability(self, q):
        """Yoshikawa manipulability, eq. (45). See :func:`redkin.forward.manipulability`."""
        return forward.manipulability(self, q)

    def null_space(self, q):
        """Unit self-motion direction, ker J. See :func:`redkin.forward.null_space`."""
        return forward.null_space(self, q)

    # -- inverse kinematics (redkin.inverse) --------------------------------------------------
    def ik(self, p, eps, base=+1, elbow=+1, q1=None, q2=None):
        """One IK branch, eqs. (19)-(39). See :func:`redkin.inverse.ik`."""
        return inverse.ik(self, p, eps, base=base, elbow=elbow, q1=q1, q2=q2)

    def ik_all(self, p, eps, q1=None, q2=None):
        """All four IK branches. See :func:`redkin.inverse.ik_all`."""
        return inverse.ik_all(self, p, eps, q1=q1, q2=q2)

    # -- redundant space (redkin.redundancy) --------------------------------------------------
    def redundant_range(self, p, q1=None):
        """Exact feasible eps set of one end point, per branch (§3). See :func:`redkin.redundancy.redundant_range`."""
        return redundancy.redundant_range(self, p, q1=q1)

    def self_motion(self, p, eps, q1=None):
        """Configurations along eps with the end point fixed. See :func:`redkin.redundancy.self_motion`."""
        return redundancy.self_motion(self, p, eps, q1=q1)

    def joint_ranges(self, p, eps_range, q1=None):
        """Min/max of each joint over an eps range (Figs. 12-13). See :func:`redkin.redundancy.joint_ranges`."""
        return redundancy.joint_ranges(self, p, eps_range, q1=q1)

    def redundancy_map(self, points, q1=None):
        """Measure of the feasible eps set per branch, (..., 4). See :func:`redkin.redundancy.redundancy_map`."""
        return redundancy.redundancy_map(self, points, q1=q1)

    # -- trajectories (redkin.trajectory) -----------------------------------------------------
    def track(self, path, dt=0.01, policy="manipulability", branch=(+1, +1), **kwargs):
        """Track a Cartesian path with a chosen eps (§4, eqs. 43-47). See :func:`redkin.trajectory.track`."""
        from . import trajectory
        return trajectory.track(self, path, dt, policy, branch, **kwargs)


def powercube(limits: str = "paper") -> Arm:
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
        of 2.0 rad/s on every joint.

    Examples
    --------
    >>> powercube().links
    (0.3, 0.3, 0.2)
    >>> powercube("lwa").limits[1].tolist()
    [-1.97, 1.97]
    """
    speed = [LWA_SPEED_LIMIT] * 4
    if limits == "paper":
        lim = [(-math.pi, math.pi)] * 4
    elif limits == "lwa":
        lim = [(-LWA_ROLL_LIMIT, LWA_ROLL_LIMIT)] + [(-LWA_PITCH_LIMIT, LWA_PITCH_LIMIT)] * 3
    else:
        raise ValueError(f"limits must be 'paper' or 'lwa', got {limits!r}")
    return Arm(0.30, (0.30, 0.30, 0.20), lim, speed, name=f"powercube-{limits}")

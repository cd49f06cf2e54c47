"""Structure detection: a kinematic tree read from a robot description, fitted as a yaw + planar-chain arm.

One algorithm for every description format: :mod:`redkin.models.urdf` (URDF,
read by redkin's strict reader) and :mod:`redkin.models.mjcf` (MJCF, compiled by MuJoCo) each
turn their file into a :class:`Tree` of :class:`JointSpec` and link inertials,
and :func:`detect` walks it from ``base`` to ``tip``, turns the ``lock``-ed
joints into fixed transforms, and fits the model (paper Fig. 2, eqs. 40-42) at
the description's zero configuration:

* the first moving joint is the yaw joint. Its axis may lie anywhere in the
  base link frame, in any orientation: the model's base frame O (z on the yaw
  axis, origin at the point of the axis nearest the base link origin, x the
  base link's x turned by the smallest rotation taking z onto the yaw axis)
  becomes ``ArmModel.base_transform`` (None when O is the base link frame);
* the other moving joints are the pitch joints: their axes must be
  perpendicular to the yaw axis and parallel to one another; the first one
  (the shoulder) may pass in front of or behind the yaw axis, along the arm:
  its distance is ``ArmModel.radial_offset`` a (SO-100 / SO-101: ~30.5 mm);
* the chain's plane may lie beside the yaw axis: the end point's distance from
  the yaw axis along the pitch axes is ``ArmModel.lateral_offset`` d (joint
  origins displaced along the pitch axes only move the chain along its own
  axes; so only the end point's displacement counts);
* each joint's sign and zero (model ``q = sign * q_robot + offset``) and the
  locked joints are the arm's :class:`~redkin.models.convention.JointConvention`.

Tolerances: strict by default (axes within :data:`AXIS_TOL` rad, points within
:data:`POINT_TOL` m). With ``tol`` (rad and m) the structure is accepted within
it (CAD-rounded angles such as ``rpy="1.5708"``): the model then takes the
pitch axis projected perpendicular to the yaw axis and the links' in-plane
components, and ``ArmModel.model_error`` records the measured worst distance
between the description's end point and the model's over the joint limits
(:func:`model_error`). A refusal (:class:`StructureError`, a ValueError) names
the joint and the test; when every misfit of the file is below 1e-4 it says
which ``tol=`` would load it; an extra joint's refusal suggests ``lock=``.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .._typing import ArrayLike, FloatArray

from .arm import MAX_LINKS, ArmModel
from .convention import JointConvention
from .inertia import Inertia, LinkInertia, estimate

__all__ = ["StructureError", "JointSpec", "Tree", "LoadedChain", "detect", "model_error", "AXIS_TOL", "POINT_TOL",
           "PLACEHOLDER_MASS", "PlaceholderInertiaWarning"]

#: Axes count as parallel / perpendicular when within this angle (rad), without ``tol``.
AXIS_TOL = 1e-9
#: Points count as on an axis when within this distance (m), without ``tol``.
POINT_TOL = 1e-9
#: Offsets (m) and base tilts (rad) this small are the rounding of exact files (rotations by pi/2 in floats): zero.
SNAP = 1e-12
#: A link lighter than this (kg), or with a zero inertia tensor, has a placeholder-looking inertial.
PLACEHOLDER_MASS = 0.05
#: Misfits below this are offered a ``tol=`` in the refusal (CAD rounding); larger ones are structure.
SUGGEST_BELOW = 1e-4

MOVING = ("revolute", "continuous")


class StructureError(ValueError):
    """The description's chain is not a yaw + planar-chain arm; the message names the joint and the failed test."""


class PlaceholderInertiaWarning(UserWarning):
    """Links whose inertials look like placeholders (below 0.05 kg, or a zero inertia tensor)."""


@dataclass(frozen=True, eq=False)
class JointSpec:
    """One joint of a description, in the description's own terms.

    ``origin`` (4, 4): the joint frame in the parent link's frame; the child link's
    frame is ``origin @ motion(value)``. ``axis`` (3,) in the joint frame (zero
    allowed for fixed joints). ``type``: ``revolute``, ``continuous``,
    ``prismatic``, ``fixed`` or anything else (refused unless locked).
    ``limits`` ``(lo, hi)`` or None; ``velocity`` (rad/s) and ``effort`` (N m)
    or None; ``mimic`` the name of the joint it follows, or None.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    limits: tuple[float, float] | None = None
    velocity: float | None = None
    effort: float | None = None
    mimic: str | None = None


@dataclass(frozen=True, eq=False)
class Tree:
    """A description read into joints and link inertials (``{link: (mass, origin 4x4, inertia 3x3) or None}``)."""

    name: str
    joints: tuple
    inertials: dict
    source: str = "the description"
    links: tuple = field(default=())


@dataclass(frozen=True)
class LoadedChain:
    """A description's chain read as an arm: the model and the map between robot and model joint values.

    Attributes
    ----------
    arm : ArmModel
        The detected arm (with its ``convention``, ``lateral_offset``, ``base_transform``, ``model_error``).
    joint_names : tuple of str
        The robot's names of the 1 + n moving joints, in model order q1, q2, ...
    signs, offsets : tuple of float
        Model ``q_j = signs[j] * q_robot_j + offsets[j]`` (rad).
    locked : dict
        The locked joints and their values (robot units).
    body_links : tuple of tuple of str
        The links merged into body 0 .. n, then the links of the payload (the tip and below).
    held : tuple of str
        Moving joints of side branches, held at their zero for the inertia.
    """

    arm: ArmModel
    joint_names: tuple
    signs: tuple
    offsets: tuple
    locked: dict
    body_links: tuple = ()
    held: tuple = ()

    @property
    def convention(self) -> JointConvention:
        """The robot's joint convention (also when it is the model's own, where ``arm.convention`` is None)."""
        return JointConvention(self.joint_names, self.signs, self.offsets, tuple(self.locked.items()))

    def to_urdf_cfg(self, q: ArrayLike) -> dict[str, FloatArray]:
        """Robot joint values ``{name: (...) array}`` of model configurations ``q`` (..., 1 + n) (rad), locks included."""
        return self.convention.to_robot(q, locked=True)

    def from_urdf_cfg(self, cfg: Mapping[str, ArrayLike]) -> FloatArray:
        """Model configurations (..., 1 + n) of robot joint values ``{name: value}`` (rad)."""
        return self.convention.from_robot({k: v for k, v in cfg.items() if k in self.joint_names})


def rot(axis, angle):
    """Rotation matrix about a unit axis (Rodrigues); exactly the identity at angle 0."""
    if angle == 0.0:
        return np.eye(3)
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


def _rot_batch(axis, angle):
    """(..., 3, 3) rotations about one unit axis by angles (...)."""
    x, y, z = axis
    c, s = np.cos(angle), np.sin(angle)
    C = 1.0 - c
    R = np.empty(np.shape(angle) + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = c + x * x * C, x * y * C - z * s, x * z * C + y * s
    R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = y * x * C + z * s, c + y * y * C, y * z * C - x * s
    R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = z * x * C - y * s, z * y * C + x * s, c + z * z * C
    return R


def _angle(a, b):
    """The angle between the lines of unit vectors a and b (rad, in [0, pi/2])."""
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), abs(float(a @ b)))


def _vec(v):
    return "(" + ", ".join(f"{x:.6g}" for x in (np.asarray(v) + 0.0)) + ")"


def _unit(j):
    """The joint's unit axis; a moving joint's zero axis is refused (a fixed joint's axis is never used)."""
    ax = np.asarray(j.axis, dtype=float)
    n = float(np.linalg.norm(ax))
    if not n > 0 or not math.isfinite(n):
        raise StructureError(f"{j.name}: axis {_vec(ax)} has {'zero length' if n == 0 else 'no direction'}")
    return ax / n


def _motion(j, value):
    """The joint's own transform at ``value`` (after its origin): rotation or translation along its axis."""
    M = np.eye(4)
    if value == 0.0 or j.type not in ("revolute", "continuous", "prismatic"):
        return M
    ax = _unit(j)
    if j.type == "prismatic":
        M[:3, 3] = ax * value
    else:
        M[:3, :3] = rot(ax, value)
    return M


def _chain_joints(tree, base, tip):
    """The joints from ``base`` to ``tip`` (tip None: the only leaf below base; a branch is an error)."""
    links = set(tree.links) | {j.parent for j in tree.joints} | {j.child for j in tree.joints}
    children, by_child = {}, {}
    for j in tree.joints:
        children.setdefault(j.parent, []).append(j)
        by_child[j.child] = j
    if base is None:
        roots = sorted(lk for lk in links if lk not in by_child)
        if len(roots) != 1:
            raise StructureError(f"{tree.source} has {len(roots)} root links {roots}; pass base=")
        base = roots[0]
    if base not in links:
        raise StructureError(f"base link {base!r} is not in {tree.source} (links: {', '.join(sorted(links))})")
    if tip is None:
        link = base
        while children.get(link):
            kids = children[link]
            if len(kids) > 1:
                raise StructureError(f"link {link!r}: the tree branches here (joints "
                                     f"{', '.join(sorted(k.name for k in kids))}); pass tip= to choose the chain")
            link = kids[0].child
        tip = link
    if tip not in links:
        raise StructureError(f"tip link {tip!r} is not in {tree.source} (links: {', '.join(sorted(links))})")
    path, link = [], tip
    while link != base:
        j = by_child.get(link)
        if j is None:
            raise StructureError(f"tip link {tip!r} is not below base link {base!r}")
        path.append(j)
        link = j.parent
    return path[::-1], tip, base


def _check_locks(tree, joints, lock, tip):
    """``lock`` as ``{name: float}``, each named joint on the chain, finite and within its limits."""
    by_name = {j.name: j for j in tree.joints}
    on_chain = [j.name for j in joints if j.type != "fixed"]
    out = {}
    for nm, v in dict(lock or {}).items():
        if nm not in by_name:
            raise StructureError(f"lock: joint {nm!r} is not in {tree.source}; the chain's joints are "
                                 f"{', '.join(on_chain) or '(none)'}")
        j = by_name[nm]
        if nm not in {k.name for k in joints}:
            raise StructureError(f"lock: joint {nm!r} is not on the chain from the base to {tip!r} (the chain's "
                                 f"joints are {', '.join(on_chain)})")
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise StructureError(f"lock: joint {nm!r}: the value must be a number (rad, or m), got {v!r}")
        v = float(v)
        unit = "m" if j.type == "prismatic" else "rad"
        lim = f"limits [{j.limits[0]:.6g}, {j.limits[1]:.6g}] {unit}" if j.limits else "no limits"
        if not math.isfinite(v):
            raise StructureError(f"lock: joint {nm!r} = {v!r} is not finite ({lim})")
        if j.type in ("revolute", "prismatic") and j.limits is not None:
            lo, hi = j.limits
            if not lo - 1e-12 <= v <= hi + 1e-12:
                raise StructureError(f"lock: joint {nm!r} = {v:.6g} {unit} is outside its {lim}")
        if j.type not in ("revolute", "continuous", "prismatic", "fixed"):
            raise StructureError(f"{nm}: type {j.type} cannot be locked at one value")
        out[nm] = v
    return out


def _suggest(worst):
    """The ``tol=`` (a power of ten) that would accept misfits up to ``worst``, as text; '' when too large."""
    if not worst < SUGGEST_BELOW:
        return ""
    t = 10.0 ** math.ceil(math.log10(worst * (1 + 1e-12)))
    return (f"; the worst misfit of the chain is {worst:.3g}, which looks like rounding (CAD export): "
            f"tol={t:g} would load it and record the model's FK error (arm.model_error)")


def _base_frame(a1, o1):
    """(R, O, s1): the model base frame O's rotation (3, 3) and origin (3,) in the base link, the yaw sign."""
    s1 = -1.0 if a1[2] < 0 else 1.0
    zO = s1 * a1
    k = np.cross([0.0, 0.0, 1.0], zO)
    sn, cs = float(np.linalg.norm(k)), float(zO[2])
    R = np.eye(3) if sn == 0.0 else rot(k / sn, math.atan2(sn, cs))
    O = o1 - float(o1 @ zO) * zO
    return R, O, s1


def detect(tree, base=None, tip=None, lock=None, tol=None, name=None) -> LoadedChain:
    """Fit the chain of ``tree`` from ``base`` to ``tip`` as a yaw + planar-chain arm (module docstring).

    Parameters
    ----------
    tree : Tree
        The description (from :func:`redkin.models.urdf.read_tree` or :func:`redkin.models.mjcf.read_tree`).
    base, tip : str, optional
        Link names; default the root and the only leaf.
    lock : dict, optional
        ``{joint name: value}`` (rad, or m): joints held fixed; each must be on the
        chain, finite and within the joint's limits.
    tol : float, optional
        Accept the structure within ``tol`` (rad for axes, m for points) and
        record :func:`model_error`; default strict (1e-9, model_error 0).
    name : str, optional
        The arm's name; default the description's.

    Returns
    -------
    LoadedChain

    Raises
    ------
    StructureError
        (a ValueError) naming the joint and the test it failed.
    """
    if tol is not None:
        if isinstance(tol, bool) or not isinstance(tol, (int, float, np.floating)) or not 0 <= float(tol) < 1:
            raise ValueError(f"tol must be a number in [0, 1) (rad and m), got {tol!r}")
        tol = float(tol)
    atol, ptol = (AXIS_TOL, POINT_TOL) if tol is None else (max(tol, AXIS_TOL), max(tol, POINT_TOL))
    joints, tip, base = _chain_joints(tree, base, tip)
    lock = _check_locks(tree, joints, lock, tip)
    F, moving = [np.eye(4)], []
    for j in joints:
        F[-1] = F[-1] @ np.asarray(j.origin, dtype=float)
        if j.name in lock:
            F[-1] = F[-1] @ _motion(j, lock[j.name])
        elif j.type in MOVING:
            if j.mimic is not None:
                raise StructureError(f"{j.name}: it mimics {j.mimic} (a coupled joint), which the model cannot "
                                     f"follow: hold it with lock={{{j.name!r}: 0.0}}, or end the chain before it")
            moving.append((j, _unit(j)))
            F.append(np.eye(4))
        elif j.type != "fixed":
            raise StructureError(f"{j.name}: type {j.type}: only revolute and continuous joints can move: hold it "
                                 f"with lock={{{j.name!r}: 0.0}}, or end the chain before it")
    if len(moving) < 3:
        raise StructureError(f"the chain to {tip!r} has {len(moving)} moving joints; a yaw joint and at least "
                             f"two pitch joints are needed")
    if len(moving) - 1 > MAX_LINKS:
        raise StructureError(f"the chain has {len(moving) - 1} pitch joints; at most {MAX_LINKS}")
    W, frames = np.eye(4), []
    for k in range(len(moving)):
        W = W @ F[k]
        frames.append(W)
    tip_frame = frames[-1] @ F[len(moving)]
    axes = [Wk[:3, :3] @ ax for Wk, (_, ax) in zip(frames, moving)]
    # the model base frame O: z on the yaw axis; everything below in O
    R, O, s1 = _base_frame(axes[0], frames[0][:3, 3])
    if np.abs(R - np.eye(3)).max() <= SNAP and np.abs(O).max() <= SNAP:
        R, O = np.eye(3), np.zeros(3)                  # rounding of an exact file (rotations of pi/2): no transform
    Tb = np.eye(4)
    Tb[:3, :3], Tb[:3, 3] = R, O
    axes = [R.T @ a for a in axes]
    pts = [R.T @ (Wk[:3, 3] - O) for Wk in frames]
    tip_point = R.T @ (tip_frame[:3, 3] - O)
    z = np.array([0.0, 0.0, 1.0])
    names = [j.name for j, _ in moving]
    a2 = axes[1]
    checks = [(abs(math.pi / 2 - _angle(a2, z)), atol, f"{names[1]}: axis {_vec(axes[1])} (in the yaw joint's base "
               f"frame) is not perpendicular to the yaw axis of {names[0]}")]
    for nm, a in zip(names[2:], axes[2:]):
        checks.append((_angle(a, a2), atol, f"{nm}: axis {_vec(a)} is not parallel to the pitch axis {_vec(a2)} of "
                       f"{names[1]}"))
    hz = math.hypot(a2[0], a2[1])
    if hz == 0.0:
        raise StructureError(f"{names[1]}: axis {_vec(a2)} is along the yaw axis of {names[0]}: the first pitch "
                             f"axis must be perpendicular to it" + (f"; if {names[1]} is a roll, hold it with "
                                                                     f"lock={{{names[1]!r}: 0.0}}"))
    ah = np.array([a2[0], a2[1], 0.0]) / hz
    theta0 = math.atan2(ah[0], -ah[1])
    sp = 1.0
    if not -math.pi / 2 < theta0 <= math.pi / 2:
        sp, theta0 = -1.0, math.atan2(-ah[0], ah[1])
    u = np.array([math.cos(theta0), math.sin(theta0), 0.0])          # the m direction of the arm plane at zero
    pitch = sp * ah                                                  # the model's pitch axis: -y of the arm frame
    yarm = -pitch
    worst = max(c[0] for c in checks)
    for misfit, limit, msg in checks:
        if misfit > limit:
            extra = ""
            if "parallel" in msg and misfit > 1e-3:
                extra = f"; if it is a roll or an extra joint, hold it with lock={{{msg.split(':')[0]!r}: 0.0}}"
            unit = "m" if "misses" in msg else "rad"
            raise StructureError(f"{msg} (misfit {misfit:.3g} {unit}; at most {limit:g}{' with tol=' if tol else ''})"
                                 f"{extra}{_suggest(worst)}")
    signs = [s1] + [sp * (1.0 if a @ a2 > 0 else -1.0) for a in axes[1:]]
    base_height = float(pts[1] @ z)
    d = float(tip_point @ yarm)
    d = 0.0 if abs(d) <= SNAP else d                   # rounding of an exact file: the chain through the yaw axis
    ra = float(pts[1] @ u)                             # the shoulder's distance in front of the yaw axis
    ra = 0.0 if abs(ra) <= SNAP else ra
    links, psi = [], []
    for k in range(len(moving) - 1):
        v = R.T @ (frames[k + 1][:3, :3] @ F[k + 2][:3, 3])    # link k+1: from pitch joint k+1 to the next point
        dm, dh = float(v @ u), float(v @ z)
        L = math.hypot(dm, dh)
        if L <= ptol:
            nxt = names[k + 2] if k + 2 < len(moving) else tip
            raise StructureError(f"{names[k + 1]}: the link to {nxt} has in-plane length {L:.3g} m (at most "
                                 f"{ptol:g} m counts as zero): end the chain at a point beyond the last pitch "
                                 f"axis (tip=), or lock {names[k + 1]}")
        links.append(L)
        psi.append(math.atan2(dh, dm))
    offsets = [theta0] + [psi[0]] + [psi[k] - psi[k - 1] for k in range(1, len(psi))]
    lim, spd = [], []
    for (j, _), s, o in zip(moving, signs, offsets):
        if j.type == "continuous" or j.limits is None:
            lo, hi = -math.pi, math.pi
        else:
            a, b = s * float(j.limits[0]) + o, s * float(j.limits[1]) + o
            lo, hi = min(a, b), max(a, b)
        lim.append((lo, hi))
        spd.append(math.inf if j.velocity is None else float(j.velocity))
    efforts = [j.effort for j, _ in moving]
    torque_limits = tuple(efforts) if all(e is not None and math.isfinite(e) and e > 0 for e in efforts) else None
    zero = {j.name: s * (0.0 - o) for (j, _), s, o in zip(moving, signs, offsets)}
    Tinv = np.linalg.inv(Tb)
    inertia, body_links, held = _chain_inertia(tree, joints, zero, lock, tip, base_height, links, d, ra, Tinv)
    conv = JointConvention(tuple(names), tuple(signs), tuple(offsets), tuple(lock.items()))
    default = tuple(f"joint_{k + 1}" for k in range(len(names)))
    if conv.is_identity and conv.names == default:
        conv = None  # type: ignore[assignment]        # redkin's own file (to_urdf): the model's convention
    Tb_arm = None if np.array_equal(Tb, np.eye(4)) else Tb
    try:
        arm = ArmModel(base_height, tuple(links), lim, spd, name=name or tree.name or "robot", inertia=inertia,
                       torque_limits=torque_limits, lateral_offset=d, base_transform=Tb_arm,
                       convention=conv, radial_offset=ra)
    except ValueError as e:
        raise StructureError(f"{tree.source}: the detected arm is not valid: {e}") from None
    chain = LoadedChain(arm, tuple(names), tuple(signs), tuple(offsets), dict(lock), body_links, held)
    if tol is not None:
        import dataclasses
        err = model_error(tree, chain, joints)
        arm = dataclasses.replace(arm, model_error=err)
        chain = dataclasses.replace(chain, arm=arm)
    _warn_placeholders(tree, body_links)
    return chain


def _warn_placeholders(tree, body_links):
    """A PlaceholderInertiaWarning naming the moving links whose inertials look like placeholders."""
    bad = []
    for group in body_links:
        for lk in group:
            ine = tree.inertials.get(lk)
            if ine is not None and (ine[0] < PLACEHOLDER_MASS or not np.any(ine[2])):
                bad.append(f"{lk} ({ine[0]:.3g} kg)")
    if bad:
        warnings.warn(f"{tree.source}: the inertials of {', '.join(bad)} look like placeholders (below "
                      f"{PLACEHOLDER_MASS:g} kg, or a zero inertia tensor): torques and dynamics from them mean "
                      f"little; give the links their real <inertial> (mass, origin, inertia), or set them with "
                      f"arm.with_dynamics(inertia=redkin.models.Inertia(...))", PlaceholderInertiaWarning,
                      stacklevel=_caller_level())


def _caller_level():
    """The ``stacklevel`` of the first frame outside redkin (so a warning points at the user's call)."""
    import os
    import sys
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    f, level = sys._getframe(2), 2
    while f is not None and os.path.abspath(f.f_code.co_filename).startswith(pkg):
        f, level = f.f_back, level + 1
    return level


def description_positions(joints, chain, q):
    """End points (..., 3) in the base link frame of model configurations ``q`` (..., 1 + n), by the
    description's own chain product (its origins and axes, locks at their values, fixed joints as is)."""
    q = np.asarray(q, dtype=float)
    cfg = chain.convention.to_robot(q)
    shape = q.shape[:-1]
    R = np.broadcast_to(np.eye(3), shape + (3, 3)).copy()
    p = np.zeros(shape + (3,))
    for j in joints:
        T = np.asarray(j.origin, dtype=float)
        p = p + np.einsum("...ij,j->...i", R, T[:3, 3])
        R = R @ T[:3, :3]
        if j.name in chain.locked:
            M = _motion(j, chain.locked[j.name])
            p = p + np.einsum("...ij,j->...i", R, M[:3, 3])
            R = R @ M[:3, :3]
        elif j.name in cfg:
            R = R @ _rot_batch(_unit(j), cfg[j.name])
    return p


def model_positions(arm, q):
    """End points (..., 3) of the model with its offsets, in the base link frame: p = T @ Rz(q1) @ (a + m, d, l1 + n)."""
    q = np.asarray(q, dtype=float)
    phi = np.cumsum(q[..., 1:], axis=-1)
    L = np.asarray(arm.links)
    m = arm.radial_offset + (L * np.cos(phi)).sum(-1)
    n = (L * np.sin(phi)).sum(-1)
    c, s = np.cos(q[..., 0]), np.sin(q[..., 0])
    d = arm.lateral_offset
    p = np.stack([c * m - s * d, s * m + c * d, arm.base_height + n], axis=-1)
    if arm.base_transform is not None:
        T = arm.base_transform
        p = p @ T[:3, :3].T + T[:3, 3]
    return p


def model_error(tree, chain, joints=None, samples=2048, seed=0) -> float:
    """The worst end-point distance (m) between the description and the model over the joint limits.

    Measured: ``samples`` uniform configurations in the limits and the corners of the
    pitch joints' box (up to 2048), then a bounded pattern search (coordinate steps
    halved when no step gains, down to 1e-9 of each range) from the 8 worst, all
    starts evaluated together. The difference does not depend on q1 (the yaw axis
    is exact), which is held at 0.
    """
    if joints is None:
        joints = _chain_joints(tree, None, None)[0]
    arm = chain.arm
    lo, hi = arm.limits[1:, 0], arm.limits[1:, 1]
    rng = np.random.default_rng(seed)
    n = len(lo)
    X = rng.uniform(lo, hi, (samples, n))
    corners = np.array(np.meshgrid(*[(a, b) for a, b in zip(lo, hi)], indexing="ij")).reshape(n, -1).T
    X = np.concatenate([X, corners[:2048]])

    def err(x):
        q = np.concatenate([np.zeros(x.shape[:-1] + (1,)), x], axis=-1)
        return np.linalg.norm(description_positions(joints, chain, q) - model_positions(arm, q), axis=-1)

    e = err(X)
    top = np.argsort(e)[-8:]
    x, cur = X[top].copy(), e[top].copy()
    h = (hi - lo) / 8.0
    steps = np.concatenate([np.eye(n), -np.eye(n)])
    while np.any(h > 1e-9 * (hi - lo)):
        cand = np.clip(x[:, None, :] + steps[None] * h, lo, hi)          # (starts, 2n, n)
        ec = err(cand.reshape(-1, n)).reshape(len(x), 2 * n)
        k = ec.argmax(axis=1)
        gain = ec[np.arange(len(x)), k] > cur
        if gain.any():
            x[gain] = cand[gain, k[gain]]
            cur[gain] = ec[gain, k[gain]]
        else:
            h = h / 2.0
    return float(max(e.max(), cur.max()))


def _combine(parts):
    """One rigid body of ``(mass, com, inertia about com)`` parts (parallel-axis theorem); a single part as is."""
    if len(parts) == 1:
        return parts[0]
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m
    I = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        dv = ci - c
        I = I + Ii + mi * (float(dv @ dv) * np.eye(3) - np.outer(dv, dv))
    return m, c, I


def _chain_inertia(tree, joints, zero, lock, tip, base_height, links, d, a, Tinv):
    """The arm's :class:`Inertia` from the links' inertials, the body links, the held joints.

    Body frames at model q = 0, in O: body 0 at O; pitch body k at its joint's point of the chain
    plane (x, d, z), the first at (a, d, l1); the payload at the end point D.
    """
    children = {}
    for j in tree.joints:
        children.setdefault(j.parent, []).append(j)
    on_chain = {j.name for j in joints}
    n = len(links)
    origins = [np.zeros(3), np.array([a, d, base_height])]
    for L in links:
        origins.append(origins[-1] + [L, 0.0, 0.0])
    groups = [[] for _ in range(n + 2)]                 # bodies 0..n, then the payload
    names = [[] for _ in range(n + 2)]
    held = []

    def add(link_name, T, g):
        names[g].append(link_name)
        li = tree.inertials.get(link_name)
        if li is None:
            return
        m, Oi, I = li
        T = Tinv @ T
        A = T[:3, :3] @ Oi[:3, :3]
        c = T[:3, :3] @ Oi[:3, 3] + (T[:3, 3] - origins[g])
        groups[g].append((m, c, A @ I @ A.T))

    def branch(link_name, T, g):
        for j in children.get(link_name, []):
            if j.name in on_chain:
                continue
            if j.type != "fixed":
                held.append(j.name)
            Tc = T @ np.asarray(j.origin, dtype=float)
            add(j.child, Tc, g)
            branch(j.child, Tc, g)

    T, body = np.eye(4), -1
    for j in joints:
        v = lock[j.name] if j.name in lock else zero.get(j.name, 0.0)
        T = T @ np.asarray(j.origin, dtype=float) @ _motion(j, v)
        if j.name in zero:
            body += 1
        if body < 0:
            continue                                    # before the yaw joint: the fixed base
        g = n + 1 if j.child == tip else body
        add(j.child, T, g)
        branch(j.child, T, g)
    parts = [_combine(p) if p else None for p in groups]
    if parts[-1] is not None and parts[-1][0] < PLACEHOLDER_MASS and not np.any(parts[-1][2]):
        parts[-1] = None          # a tip frame's placeholder inertial (SO-101: 1e-9 kg, zero tensor): no payload
    payload = None if parts[-1] is None else LinkInertia(parts[-1][0], parts[-1][1],
                                                         0.5 * (parts[-1][2] + parts[-1][2].T))
    jn = [j.name for j in joints if j.name in zero]
    if all(p is None for p in parts[:-1]):
        inertia = None if payload is None else Inertia(estimate(base_height, links).bodies, payload)
    else:
        for k, p in enumerate(parts[:-1]):
            if p is None:
                raise StructureError(f"{jn[k]}: the body it moves (links {', '.join(names[k])}) has no mass, "
                                     f"while other bodies have: give one of its links an inertial, or none of "
                                     f"the chain's links (for redkin's estimate)")
        bodies = []
        for k, (m, c, I) in enumerate(parts[:-1]):
            try:
                bodies.append(LinkInertia(m, c, 0.5 * (I + I.T)))
            except ValueError as e:                     # not reachable from checked links; named all the same
                raise StructureError(f"{jn[k]}: the body it moves is not a rigid body: {e}") from None
        inertia = Inertia(tuple(bodies), payload)
    return inertia, tuple(tuple(x) for x in names), tuple(held)


def link_inertial(link_name, mass, origin, inertia):
    """``(mass, origin 4x4, inertia 3x3)`` of a link's inertial, None when it adds nothing; checked."""
    m = 0.0 if mass is None else float(mass)
    I = None if inertia is None else np.asarray(inertia, dtype=float)
    if not math.isfinite(m) or m < 0:
        raise StructureError(f"link {link_name!r}: <inertial> mass {m:g} kg is not a mass (must be finite, >= 0)")
    if m == 0.0:
        if I is not None and np.any(I != 0.0):
            raise StructureError(f"link {link_name!r}: <inertial> has mass 0 kg but a non-zero inertia")
        return None
    if I is None:
        raise StructureError(f"link {link_name!r}: <inertial> has a mass but no <inertia>")
    if np.any(I != 0.0):
        try:
            LinkInertia(m, (0.0, 0.0, 0.0), I)
        except ValueError as e:
            raise StructureError(f"link {link_name!r}: <inertial> is not a rigid body's: {e}") from None
    O = np.eye(4) if origin is None else np.asarray(origin, dtype=float)
    return m, O, I

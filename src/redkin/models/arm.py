"""The arm model: a base yaw joint and a planar chain of n >= 2 parallel pitch links (three for the paper's arm).

:class:`ArmModel` is a small immutable value holding the geometry (paper
Table 2), the joint position limits and the joint speed limits; two models
with the same numbers are equal. Every function of the layers above takes it
(or :class:`redkin.Arm`, the same value with methods) as its first argument
and reads only its public attributes.

Conventions (paper Figs. 2-3): the base frame O has z vertical; joint 1 (q1)
turns about z; the shoulder A sits at height ``base_height`` (l1); the pitch
joints q2, q3, q4 turn about parallel horizontal axes; in the arm plane the
end point D has coordinates (m, n) (eq. 13) with m along the direction q1 and
n up from A. ``eps = q2 + q3 + q4`` is the angle of the last link to the
horizontal (eq. 33).

With n links (eqs. 40-42) the joints are q1 .. q_{1+n}, the absolute angle of
planar link i is ``phi_i = q2 + ... + q_{i+1}`` (eq. 40) and ``eps = phi_n``.
n = 3 is the paper's arm; every field then has exactly its 3-link shape and value.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from .._numeric import as_float, as_real
from .._typing import ArrayLike, FloatArray
from . import dh
from .convention import JointConvention
from .inertia import Inertia, LinkInertia, default_torque_limits, estimate

__all__ = ["ArmModel", "require_three_links", "joint_origins"]

#: An ArmModel class (``redkin.Arm`` or ArmModel): what the readers that take ``cls=`` return.
ArmT = TypeVar("ArmT", bound="ArmModel")


#: The number of planar links an arm may have: 2 .. MAX_LINKS (the status bits of 1 + n joints fit in uint16).
MAX_LINKS = 11
#: Lengths (m) must lie within [MIN_LENGTH, MAX_LENGTH] (|base_height| at most MAX_LENGTH): products of up
#: to six lengths (manipulability, the null space) then stay well inside float64, so that no result of
#: finite input is NaN or infinite. Far beyond anything physical either way.
MIN_LENGTH, MAX_LENGTH = 1e-30, 1e30

#: Capsule radii (m) of the base column and the links l2, l3, l4 for obstacle checks (:mod:`redkin.obstacles`):
#: the column 0.045 m, the base cylinder of SCHUNK's LWA URDF (``schunk_description/urdf/lwa/lwa.urdf.xacro``,
#: ipa320/schunk_modular_robotics: ``<cylinder radius="0.045" .../>``); the links half the edge of the PowerCube
#: rotary modules that drive them, PR 110, PR 090, PR 070 (SCHUNK names the cube modules by their edge in mm):
#: 0.055, 0.045, 0.035 m. Half the edge is the radius inscribed in the cube; its corners reach edge / sqrt(2):
#: give ``link_radii`` (or a larger ``margin``) for a bound that encloses the corners.
POWERCUBE_LINK_RADII = (0.045, 0.055, 0.045, 0.035)


def _as_limits(limits, n=4):
    lim = np.array(as_real(limits, "limits"), dtype=float)          # a copy, whatever is given
    if lim.shape != (n, 2):
        raise ValueError(f"limits must be {n} (lo, hi) pairs, got shape {lim.shape}")
    if not np.all(np.isfinite(lim)) or np.any(lim[:, 0] > lim[:, 1]):
        raise ValueError(f"each joint limit must be finite with lo <= hi, got {lim.tolist()}")
    if np.any(lim[:, 1] - lim[:, 0] > 2 * math.tau):
        raise ValueError("a joint's limits may span at most 4*pi")
    return lim


def require_three_links(arm, what):
    """ValueError unless ``arm`` has the paper's three planar links (for the functions of eps alone)."""
    if len(arm.links) != 3:
        raise ValueError(f"{what} is for arms of 3 planar links (eps); this arm has {len(arm.links)}: use "
                         f"redkin.redundancy.redundant_set / kinematics.ik_all(phi=) (docs/nlink.md)")


def joint_origins(arm):
    """The origin of each joint's body in the previous body's frame at q = 0, ``[(x, y, z), ...]`` (m), 1 + n.

    Body 0 (the yaw joint) at O; the first pitch body at ``(a, d, l1)`` (``radial_offset``,
    ``lateral_offset``, ``base_height``); each later one at ``(l, 0, 0)`` along the link before
    it. The frames of the dynamics, the MJCF and ``to_urdf``.

    Examples
    --------
    >>> joint_origins(ArmModel(0.3, (0.3, 0.3, 0.2), lateral_offset=0.01))[:2]
    [(0.0, 0.0, 0.0), (0.0, 0.01, 0.3)]
    """
    return ([(0.0, 0.0, 0.0), (arm.radial_offset, arm.lateral_offset, arm.base_height)]
            + [(v, 0.0, 0.0) for v in arm.links[:-1]])


def _as_radii(radii, n=3):
    if radii is None:                       # the PowerCube's; links past the third take the last link's radius
        return POWERCUBE_LINK_RADII[:1 + n] + POWERCUBE_LINK_RADII[-1:] * max(0, n - 3)
    r = as_real(radii, "link_radii")
    if r.shape != (1 + n,) or not all(math.isfinite(v) and 0 <= v <= MAX_LENGTH for v in r.tolist()):
        raise ValueError(f"link_radii must be {1 + n} radii >= 0 (m): the column and the {n} links, got {radii!r}")
    return tuple(v + 0.0 for v in r.tolist())


def _as_transform(t):
    """None (the identity), or a read-only (4, 4) rigid transform: orthonormal rotation (within 1e-9), finite."""
    if t is None:
        return None
    T = np.array(as_real(t, "base_transform"), dtype=float) + 0.0
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"base_transform must be a finite (4, 4) homogeneous transform, got shape {T.shape}")
    R = T[:3, :3]
    if (np.abs(R @ R.T - np.eye(3)).max() > 1e-9 or abs(np.linalg.det(R) - 1.0) > 1e-9
            or np.any(T[3] != (0.0, 0.0, 0.0, 1.0)) or np.abs(T[:3, 3]).max() > MAX_LENGTH):
        raise ValueError("base_transform must be a rigid transform: a rotation (orthonormal, det +1, within 1e-9), "
                         "a translation (m) and a last row (0, 0, 0, 1)")
    if np.array_equal(T, np.eye(4)):
        return None
    T.setflags(write=False)
    return T


@dataclass(frozen=True, eq=False)
class ArmModel:
    """A yaw + n-parallel-link redundant arm (paper Fig. 2, eqs. 40-42; n = 3 for the paper): geometry and limits.

    Parameters
    ----------
    base_height : float
        l1, height of the shoulder axis above the base (m).
    links : (float, float, float) or any n in 2 .. MAX_LINKS lengths
        l2, l3, l4, lengths of the planar links (m), from the shoulder out.
    limits : (1 + n, 2) array_like, optional
        Joint position limits ``(lo, hi)`` (rad), inclusive. Default
        ``[-pi, pi]`` on every joint, i.e. no limit.
    speed_limits : (1 + n,) array_like, optional
        Joint speed limits (rad/s), used by the trajectory checks. Default inf.
    name : str
        A label for reports.
    inertia : Inertia, optional
        Inertial parameters of body 0 and the pitch links, and the payload
        (:class:`redkin.models.inertia.Inertia`). Default
        :func:`redkin.models.inertia.estimate` (PowerCube module masses on
        cylinders; docs/dynamics.md).
    torque_limits : (n + 1,) array_like, optional
        Joint torque limits (N m), > 0, symmetric (+-). Default
        :func:`redkin.models.inertia.default_torque_limits` (SCHUNK LWA efforts).
    link_radii : (1 + n,) floats, optional
        Capsule radii (m) of the base column O-A and the links A-B, B-C, C-D (...),
        each >= 0, for the obstacle checks; default :data:`POWERCUBE_LINK_RADII`.
    accel_limits : (1 + n,) array_like, optional
        Joint acceleration limits (rad/s^2), > 0, symmetric (+-), used by the
        trajectory checks and the retiming. Default inf (not limited).
    lateral_offset : float, optional
        d (m): the signed distance of the plane of the planar chain from the yaw
        axis, along the pitch axes (the arm frame's y axis at q1 = 0). Default 0
        (the paper's arm: the chain plane contains the yaw axis).
    base_transform : (4, 4) array_like, optional
        The pose of the model's base frame O (z on the yaw axis, origin at the
        floor below the shoulder) in the frame that targets and results are given
        in (a URDF's base link): ``p_link = T @ p_O``. A rigid transform. Default
        None: the identity, targets in O.
    model_error : float, optional
        m, >= 0: the worst end-point difference between the description the arm
        was read from and this model over the joint limits, measured by the
        loader when it accepted the structure within a tolerance
        (``from_urdf(..., tol=)``). Default 0 (exact).
    convention : JointConvention, optional
        The robot's joint names, signs, zeros and locked joints
        (:class:`redkin.models.convention.JointConvention`). Default None: the
        model's own (names q1 .., signs +1, zeros 0).
    radial_offset : float, optional
        a (m): the signed distance of the first pitch (shoulder) axis from the yaw
        axis along the arm direction (the arm frame's x axis at q1 = 0), so that a
        point (m, n) of the planar chain is ``Rz(q1) (a + m, d, l1 + n)``
        (SO-100 / SO-101: about 30.5 mm). Default 0 (the paper's arm).

    Attributes
    ----------
    packed : ndarray (1 + n + 2 (1 + n),), read-only; (12,) for n = 3
        ``(l1, l2, l3, l4, lo1, hi1, ..., lo4, hi4)``: the form the compiled kernels read;
        with a lateral offset d != 0 one more entry, d, at the end, and with a radial
        offset a != 0 two, (d, a) (the kernels read them where present; the base
        transform is applied before and after them).
    default_hints : (float, float)
        The free-joint hints of the IK when none is given: q1 on the base axis
        and q2 with the wrist at the shoulder, each 0 or the limit nearest to 0.

    Examples
    --------
    >>> m = ArmModel(base_height=0.30, links=(0.30, 0.30, 0.20))
    >>> m.reach, m == ArmModel(0.3, [0.3, 0.3, 0.2])
    (0.8, True)
    """

    # The fields as stored (__post_init__ checks and converts what __init__ is given: the signature below).
    base_height: float
    links: tuple[float, ...]
    limits: FloatArray = field(default=None)  # type: ignore[arg-type]  # None: the default, set in __post_init__
    speed_limits: FloatArray = field(default=None)  # type: ignore[arg-type]
    name: str = "arm"
    inertia: Inertia = field(default=None)  # type: ignore[assignment]
    torque_limits: FloatArray = field(default=None)  # type: ignore[arg-type]
    link_radii: tuple[float, ...] = field(default=None)  # type: ignore[arg-type]
    accel_limits: FloatArray = field(default=None)  # type: ignore[arg-type]
    lateral_offset: float = 0.0
    base_transform: FloatArray | None = field(default=None)
    model_error: float = 0.0
    convention: JointConvention | None = field(default=None)
    radial_offset: float = 0.0
    if TYPE_CHECKING:                   # what __init__ accepts (the dataclass's own __init__ at run time)
        packed: FloatArray = field(init=False)                    # set in __post_init__
        default_hints: tuple[float, float] = field(init=False)

        def __init__(self, base_height: float, links: ArrayLike, limits: ArrayLike | None = None,
                     speed_limits: ArrayLike | None = None, name: str = "arm", inertia: Inertia | None = None,
                     torque_limits: ArrayLike | None = None, link_radii: ArrayLike | None = None,
                     accel_limits: ArrayLike | None = None, lateral_offset: float = 0.0,
                     base_transform: ArrayLike | None = None, model_error: float = 0.0,
                     convention: JointConvention | None = None, radial_offset: float = 0.0) -> None: ...

    def __post_init__(self):
        lk = as_real(self.links, "links")                       # TypeError for complex, strings, bools
        if lk.ndim != 1 or not 2 <= lk.size <= MAX_LINKS or not all(math.isfinite(v) and v > 0 for v in lk.tolist()):
            raise ValueError(f"links must be 2 to {MAX_LINKS} positive lengths (m), got {self.links!r}")
        nj = 1 + lk.size
        links = tuple(lk.tolist())                              # plain floats: a copy of any array given
        if not all(MIN_LENGTH <= v <= MAX_LENGTH for v in links):
            raise ValueError(f"links must be within [{MIN_LENGTH:g}, {MAX_LENGTH:g}] m, got {self.links!r}")
        h = as_float(self.base_height, "base_height") + 0.0     # + 0.0: -0.0 becomes 0.0 (equal by value)
        if abs(h) > MAX_LENGTH:
            raise ValueError(f"|base_height| must be at most {MAX_LENGTH:g} m, got {self.base_height!r}")
        lim = _as_limits([(-math.pi, math.pi)] * nj if self.limits is None else self.limits, nj) + 0.0
        spd = np.full(nj, np.inf) if self.speed_limits is None else np.array(
            as_real(self.speed_limits, "speed_limits"), dtype=float)
        if spd.shape != (nj,) or np.any(~(spd > 0)):
            raise ValueError(f"speed_limits must be {nj} positive values (rad/s), got {self.speed_limits!r}")
        inertia = estimate(h, links) if self.inertia is None else self.inertia
        if not isinstance(inertia, Inertia):
            raise TypeError(f"inertia must be a redkin.models.inertia.Inertia, got {type(inertia).__name__}")
        if len(inertia.bodies) != nj:
            raise ValueError(f"inertia must have {nj} bodies (body 0 and {nj - 1} links), got {len(inertia.bodies)}")
        tl = np.array(default_torque_limits(nj - 1) if self.torque_limits is None
                      else as_real(self.torque_limits, "torque_limits"), dtype=float)
        if tl.shape != (nj,) or np.any(~(tl > 0)):
            raise ValueError(f"torque_limits must be {nj} positive values (N m), got {self.torque_limits!r}")
        tl = tl + 0.0
        tl.setflags(write=False)
        acc = np.full(nj, np.inf) if self.accel_limits is None else np.array(
            as_real(self.accel_limits, "accel_limits"), dtype=float) + 0.0
        if acc.shape != (nj,) or np.any(~(acc > 0)):
            raise ValueError(f"accel_limits must be {nj} positive values (rad/s^2), got {self.accel_limits!r}")
        acc.setflags(write=False)
        object.__setattr__(self, "accel_limits", acc)
        d = as_float(self.lateral_offset, "lateral_offset") + 0.0
        if abs(d) > MAX_LENGTH:
            raise ValueError(f"|lateral_offset| must be at most {MAX_LENGTH:g} m, got {self.lateral_offset!r}")
        object.__setattr__(self, "lateral_offset", d)
        a = as_float(self.radial_offset, "radial_offset") + 0.0
        if abs(a) > MAX_LENGTH:
            raise ValueError(f"|radial_offset| must be at most {MAX_LENGTH:g} m, got {self.radial_offset!r}")
        object.__setattr__(self, "radial_offset", a)
        object.__setattr__(self, "base_transform", _as_transform(self.base_transform))
        err = as_float(self.model_error, "model_error") + 0.0
        if not (math.isfinite(err) and err >= 0):
            raise ValueError(f"model_error must be a distance >= 0 (m), got {self.model_error!r}")
        object.__setattr__(self, "model_error", err)
        if self.convention is not None:
            if not isinstance(self.convention, JointConvention):
                raise TypeError(f"convention must be a redkin.models.convention.JointConvention, got "
                                f"{type(self.convention).__name__}")
            if len(self.convention.names) != nj:
                raise ValueError(f"convention must name {nj} joints, got {len(self.convention.names)}")
        object.__setattr__(self, "inertia", inertia)
        object.__setattr__(self, "torque_limits", tl)
        lim.setflags(write=False)
        spd.setflags(write=False)
        tail = [[d, a]] if a != 0.0 else [[d]] if d != 0.0 else []
        packed = np.concatenate([[h], links, lim.ravel()] + tail)
        packed.setflags(write=False)
        object.__setattr__(self, "links", links)
        object.__setattr__(self, "base_height", h)
        object.__setattr__(self, "limits", lim)
        object.__setattr__(self, "speed_limits", spd)
        object.__setattr__(self, "name", str(self.name))
        object.__setattr__(self, "link_radii", _as_radii(self.link_radii, nj - 1))
        object.__setattr__(self, "packed", packed)
        object.__setattr__(self, "default_hints", tuple(float(np.clip(0.0, *lim[j])) for j in (0, 1)))

    # -- value semantics ------------------------------------------------------------------------
    def _key(self):
        return (type(self), self.base_height, self.links, self.limits.tobytes(), self.speed_limits.tobytes(),
                self.name, self.inertia, self.torque_limits.tobytes(), self.link_radii, self.accel_limits.tobytes(), self.lateral_offset,
                None if self.base_transform is None else self.base_transform.tobytes(), self.model_error,
                self.convention, self.radial_offset)

    def __eq__(self, other):
        if not isinstance(other, ArmModel):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self):
        return hash(self._key())

    def __reduce__(self):
        return (type(self), (self.base_height, self.links, np.array(self.limits), np.array(self.speed_limits),
                             self.name, self.inertia, np.array(self.torque_limits), self.link_radii,
                             np.array(self.accel_limits), self.lateral_offset,
                             None if self.base_transform is None else np.array(self.base_transform),
                             self.model_error, self.convention, self.radial_offset))

    # -- geometry -----------------------------------------------------------------------------
    @property
    def has_offsets(self) -> bool:
        """True when the arm has a radial or lateral offset or a base transform (not the paper's ideal arm)."""
        return self.lateral_offset != 0.0 or self.radial_offset != 0.0 or self.base_transform is not None

    @property
    def n_links(self) -> int:
        """n, the number of planar links (3 for the paper's arm); the arm has 1 + n joints."""
        return len(self.links)

    @property
    def reach(self) -> float:
        """l2 + l3 + l4 (+ ...): the largest distance from the shoulder A to the end point D (m)."""
        return sum(self.links)

    def dh_table(self) -> list[tuple[float, float, float, int | None]]:
        """Table 1 rows ``(a_{i-1}, alpha_{i-1}, d_i, joint index or None)``, SI units.

        Examples
        --------
        >>> ArmModel(0.3, (0.3, 0.3, 0.2)).dh_table()[1]
        (0.0, 1.5707963267948966, 0.0, 1)
        """
        h = math.pi / 2
        n = len(self.links)
        return ([(0.0, 0.0, self.base_height, 0), (0.0, h, 0.0, 1)]
                + [(a, 0.0, 0.0, j + 2 if j + 2 <= n else None) for j, a in enumerate(self.links)])

    def chain(self) -> dh.Chain:
        """The :class:`redkin.models.dh.Chain` of :meth:`dh_table` (eqs. 6-10)."""
        return dh.Chain(tuple(dh.DHRow(a, al, d, j) for a, al, d, j in self.dh_table()))

    def with_limits(self: ArmT, limits: ArrayLike | None = None, speed_limits: ArrayLike | None = None,
                    name: str | None = None, accel_limits: ArrayLike | None = None) -> ArmT:
        """A copy (same class) with other position, speed and/or acceleration limits, named ``name`` (default: name + "*")."""
        changed = limits is not None or speed_limits is not None or accel_limits is not None
        return dataclasses.replace(self, limits=self.limits if limits is None else limits,  # type: ignore[arg-type]
                                   speed_limits=self.speed_limits if speed_limits is None else speed_limits,  # type: ignore[arg-type]
                                   accel_limits=self.accel_limits if accel_limits is None else accel_limits,  # type: ignore[arg-type]
                                   name=name if name is not None else self.name + ("*" if changed else ""))

    def with_dynamics(self: ArmT, inertia: Inertia | None = None, torque_limits: ArrayLike | None = None,
                      payload: float | LinkInertia | None = None, name: str | None = None) -> ArmT:
        """A copy (same class) with other inertial parameters, torque limits (N m) and/or payload mass (kg).

        ``payload``: a mass (kg; 0 removes it) held at the end point, or a
        :class:`redkin.models.inertia.LinkInertia`.

        Examples
        --------
        >>> from redkin.models import powercube
        >>> powercube().with_dynamics(payload=1.0).inertia.payload.mass
        1.0
        """
        from .inertia import LinkInertia
        inertia = self.inertia if inertia is None else inertia
        if payload is not None:
            inertia = Inertia(inertia.bodies, payload) if isinstance(payload, LinkInertia) else \
                inertia.with_payload(payload)
        changed = inertia != self.inertia or torque_limits is not None
        return dataclasses.replace(self, inertia=inertia,
                                   torque_limits=self.torque_limits if torque_limits is None else torque_limits,  # type: ignore[arg-type]
                                   name=name if name is not None else self.name + ("*" if changed else ""))

    def __repr__(self) -> str:
        lk = ", ".join(f"{v:g}" for v in self.links)
        lim = ", ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in self.limits)
        spd = ", ".join(f"{v:.4g}" for v in self.speed_limits)
        return (f"{type(self).__name__}({self.name!r}, l1={self.base_height:g} m, links=({lk}) m, "
                f"limits=[{lim}] rad, speed_limits=[{spd}] rad/s)")

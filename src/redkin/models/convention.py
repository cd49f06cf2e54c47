"""The robot's joint convention: its joint names, signs and zeros, and the joints it holds locked.

A loaded arm (:func:`redkin.from_urdf`, :func:`redkin.from_mjcf`) computes in the
model's convention (zero = every link horizontal, q1 about +z, the pitch axes
along -y of the arm frame); the robot's own driver expects its description's
joint values. :class:`JointConvention` is the map between the two, per joint j::

    q_model[j] = signs[j] * q_robot[j] + offsets[j]          (rad)

and the robot's locked joints held at their values. It is a small frozen value
(equal by value, hashable) stored on the arm (``ArmModel.convention``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .._numeric import as_real
from .._typing import ArrayLike, FloatArray

__all__ = ["JointConvention", "model_convention", "convention_of", "joint_names", "to_robot", "from_robot"]


@dataclass(frozen=True)
class JointConvention:
    """The robot's joint names, signs, zeros and locked joints.

    Parameters
    ----------
    names : tuple of str
        The robot's names of the 1 + n moving joints, in model order q1, q2, ...
    signs : tuple of float
        +1 or -1 per joint: the robot's positive direction in the model's.
    offsets : tuple of float
        Model angle (rad) at the robot's zero, per joint.
    locked : tuple of (str, float)
        Joints the model holds fixed, with their values (robot units: rad, or m
        for a prismatic joint).

    Examples
    --------
    >>> c = JointConvention(("waist", "shoulder", "elbow"), (1.0, -1.0, -1.0), (0.0, 1.5, -1.0))
    >>> {k: float(v) for k, v in c.to_robot([0.5, 1.0, 0.0]).items()}
    {'waist': 0.5, 'shoulder': 0.5, 'elbow': -1.0}
    >>> c.from_robot({"waist": 0.5, "shoulder": 0.5, "elbow": -1.0}).tolist()
    [0.5, 1.0, 0.0]
    """

    names: tuple
    signs: tuple
    offsets: tuple
    locked: tuple = ()

    def __post_init__(self):
        names = tuple(str(n) for n in self.names)
        signs = tuple(float(s) for s in self.signs)
        offsets = tuple(float(o) + 0.0 for o in self.offsets)
        locked = tuple((str(k), float(v) + 0.0) for k, v in (self.locked.items() if isinstance(self.locked, dict)
                                                              else self.locked))
        if not (len(names) == len(signs) == len(offsets)) or len(names) < 3:
            raise ValueError(f"a joint convention needs one name, sign and offset per joint (at least 3), got "
                             f"{len(names)} names, {len(signs)} signs, {len(offsets)} offsets")
        if any(s not in (1.0, -1.0) for s in signs) or not all(math.isfinite(o) for o in offsets):
            raise ValueError(f"signs must be +1 or -1 and offsets finite (rad), got {signs}, {offsets}")
        every = names + tuple(k for k, _ in locked)
        if len(set(every)) != len(every):
            raise ValueError(f"joint names must be distinct, got {every}")
        if not all(math.isfinite(v) for _, v in locked):
            raise ValueError(f"locked joint values must be finite, got {dict(locked)}")
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "signs", signs)
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "locked", locked)

    @property
    def is_identity(self) -> bool:
        """True for the model's own convention: signs +1, offsets 0, nothing locked."""
        return all(s == 1.0 for s in self.signs) and all(o == 0.0 for o in self.offsets) and not self.locked

    def to_robot(self, q: ArrayLike, locked: bool = False) -> dict:
        """The robot's joint values ``{name: (...) array}`` of model configurations ``q`` (..., 1 + n) (rad).

        ``locked=True`` adds the locked joints at their values (arrays of the batch shape).
        """
        q = np.asarray(as_real(q, "q"), dtype=float)
        if q.ndim == 0 or q.shape[-1] != len(self.names):
            raise ValueError(f"q must have {len(self.names)} joint values in its last axis, got shape {q.shape}")
        out = {nm: s * (q[..., j] - o) for j, (nm, s, o) in enumerate(zip(self.names, self.signs, self.offsets))}
        if locked:
            out.update({nm: np.full(q.shape[:-1], v) for nm, v in self.locked})
        return out

    def from_robot(self, cfg: dict[str, ArrayLike] | ArrayLike) -> np.ndarray:
        """Model configurations (..., 1 + n) (rad) of the robot's joint values.

        ``cfg`` is a dict ``{name: value or array}`` (every moving joint named;
        the locked joints may be given and must then equal their lock values),
        or an array (..., 1 + n) of the robot's values in model order.
        """
        if isinstance(cfg, dict):
            missing = [nm for nm in self.names if nm not in cfg]
            known = set(self.names) | {k for k, _ in self.locked}
            unknown = [k for k in cfg if k not in known]
            if missing or unknown:
                raise ValueError(f"robot joint values: {'missing ' + ', '.join(missing) if missing else ''}"
                                 f"{'; ' if missing and unknown else ''}"
                                 f"{'unknown ' + ', '.join(map(str, unknown)) if unknown else ''}; "
                                 f"the joints are {', '.join(self.names)}"
                                 + (f" (locked: {', '.join(k for k, _ in self.locked)})" if self.locked else ""))
            for nm, v in self.locked:
                if nm in cfg and not np.all(np.asarray(cfg[nm], dtype=float) == v):
                    raise ValueError(f"robot joint {nm} is locked at {v!r} in this arm, got {cfg[nm]!r}")
            vals = list(np.broadcast_arrays(*[np.asarray(as_real(cfg[nm], nm), dtype=float) for nm in self.names]))
        else:
            a = np.asarray(as_real(cfg, "cfg"), dtype=float)
            if a.ndim == 0 or a.shape[-1] != len(self.names):
                raise ValueError(f"robot joint values must have {len(self.names)} values in the last axis "
                                 f"({', '.join(self.names)}), got shape {a.shape}")
            vals = [a[..., j] for j in range(len(self.names))]
        return np.stack([s * v + o for v, s, o in zip(vals, self.signs, self.offsets)], axis=-1)

    def rates_to_robot(self, qd: ArrayLike) -> FloatArray:
        """Joint rates (or accelerations) (..., 1 + n) of the model in the robot's signs (no offsets)."""
        qd = np.asarray(qd, dtype=float)
        return qd * np.asarray(self.signs)


class HasConvention(Protocol):
    """What the functions below read of an arm (an :class:`redkin.models.ArmModel`)."""

    @property
    def links(self) -> tuple[float, ...]: ...

    @property
    def convention(self) -> JointConvention | None: ...


def model_convention(n_joints: int) -> JointConvention:
    """The model's own convention for 1 + n joints: names ``q1 .. q{1+n}``, signs +1, offsets 0.

    Examples
    --------
    >>> model_convention(4).names
    ('q1', 'q2', 'q3', 'q4')
    """
    return JointConvention(tuple(f"q{j + 1}" for j in range(n_joints)), (1.0,) * n_joints, (0.0,) * n_joints)


def convention_of(arm) -> JointConvention:
    """The arm's joint convention: the one it was loaded with, else the model's own (:func:`model_convention`)."""
    return model_convention(1 + len(arm.links)) if arm.convention is None else arm.convention


def joint_names(arm) -> tuple:
    """The robot's names of the arm's 1 + n moving joints, in model order (``q1 ..`` for an arm typed in).

    Examples
    --------
    >>> from redkin.models import urdf
    >>> joint_names(urdf.from_urdf(urdf.DATA / "powercube_4dof.urdf"))
    ('arm_1_joint', 'arm_2_joint', 'arm_3_joint', 'arm_4_joint')
    """
    return convention_of(arm).names


def to_robot(arm: HasConvention, q: ArrayLike, as_dict: bool = True,
             locked: bool = False) -> dict[str, FloatArray] | FloatArray:
    """The robot's joint values of model configurations (:meth:`JointConvention.to_robot`).

    Parameters
    ----------
    arm : ArmModel
    q : array_like, (..., 1 + n)
        Model joint angles (rad).
    as_dict : bool
        True (default): ``{joint name: (...) array}``; False: an array (..., 1 + n)
        in model order, in the robot's signs and zeros.
    locked : bool
        With ``as_dict``: add the locked joints at their values.

    Examples
    --------
    >>> from redkin.models import urdf
    >>> arm = urdf.from_urdf(urdf.DATA / "powercube_4dof.urdf")
    >>> round(float(to_robot(arm, [0.0, 1.5707963267948966, 0.0, 0.0])["arm_2_joint"]), 12) + 0.0   # URDF zero: up
    0.0
    """
    c = convention_of(arm)
    cfg = c.to_robot(q, locked=locked and as_dict)
    if as_dict:
        return cfg
    return np.stack([cfg[nm] for nm in c.names], axis=-1)


def from_robot(arm: HasConvention, cfg: dict[str, ArrayLike] | ArrayLike) -> np.ndarray:
    """Model configurations (..., 1 + n) (rad) of the robot's joint values (a dict by name, or an array).

    Parameters
    ----------
    arm : ArmModel
    cfg : dict or array_like (..., 1 + n)
        ``{joint name: value or array}`` (rad; every moving joint, locked ones optional and
        then equal to their lock), or the robot's values in model order.

    Examples
    --------
    >>> from redkin.models import urdf
    >>> arm = urdf.from_urdf(urdf.DATA / "powercube_4dof.urdf")
    >>> from_robot(arm, {"arm_1_joint": 0, "arm_2_joint": 0, "arm_3_joint": 0, "arm_4_joint": 0}).round(6).tolist()
    [0.0, 1.570796, 0.0, 0.0]
    """
    return convention_of(arm).from_robot(cfg)

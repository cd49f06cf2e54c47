"""Obstacle shapes: Sphere, Capsule, Box (optionally rotated) and Plane (a half-space); static or moving.

Every shape is an immutable value, equal by value (floats in tuples). A shape
may move: ``motion`` is a :class:`Linear` (constant velocity) or a
:class:`Waypoints` (piecewise-linear through given positions, held before the
first and after the last time). Motion is a translation of the whole shape;
:meth:`Shape.shift` gives it at times t (s), ``(..., 3)`` m. A Plane does not move.

Conventions: SI units (m, s); a Box's ``rotation`` is the 3x3 matrix whose
columns are the box's axes in the base frame (default identity); a Plane
``(normal, offset)`` is the solid half-space ``normal . x <= offset`` (the
floor: ``Plane((0, 0, 1), 0.0)``, everything below z = 0).

Examples
--------
>>> Sphere((0.25, 0.1, 0.55), 0.06) == Sphere(center=[0.25, 0.1, 0.55], radius=0.06)
True
>>> Sphere((0, 0, 0), 0.1, motion=Linear((0.1, 0, 0))).center_at(2.0).tolist()
[0.2, 0.0, 0.0]
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._numeric import as_real
from .._typing import ArrayLike, FloatArray
from .distance import point_segment, segment_box, segment_plane, segment_segment

__all__ = ["Shape", "Sphere", "Capsule", "Box", "Plane", "Linear", "Waypoints"]


def _vec(v, name, n=3):
    try:
        a = as_real(v, name)
    except TypeError as e:
        raise TypeError(str(e)) from None
    if a.shape != (n,):
        raise ValueError(f"{name} must be {n} numbers, got {v!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return tuple(float(x) + 0.0 for x in a.tolist())


def _radius(v, name="radius"):
    a = as_real(v, name)
    if a.shape != () or not math.isfinite(float(a)) or float(a) < 0:
        raise ValueError(f"{name} must be a finite length >= 0 (m), got {v!r}")
    return float(a) + 0.0


@dataclass(frozen=True)
class Linear:
    """Constant-velocity motion: the shape is translated by ``velocity * t`` (m/s, t in s).

    Examples
    --------
    >>> Linear((0.1, 0.0, 0.0)).offset([0.0, 1.0]).tolist()
    [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]]
    """

    velocity: tuple

    def __post_init__(self):
        object.__setattr__(self, "velocity", _vec(self.velocity, "velocity"))

    def offset(self, t: ArrayLike) -> FloatArray:
        """Translation (m) at times t (s), ``t.shape + (3,)``."""
        return np.asarray(t, dtype=float)[..., None] * np.array(self.velocity)

    @property
    def speed(self) -> float:
        """Largest speed (m/s)."""
        return float(np.linalg.norm(self.velocity))

    def to_dict(self) -> dict:
        return {"type": "linear", "velocity": list(self.velocity)}


@dataclass(frozen=True)
class Waypoints:
    """Piecewise-linear motion: the translation is ``offsets[k]`` at ``times[k]`` (s), linear between, held outside.

    ``offsets`` (K, 3) m are translations of the shape from where it is defined
    (a shape given with ``center=c`` is at ``c + offsets[k]`` at ``times[k]``).

    Examples
    --------
    >>> Waypoints((0.0, 1.0), ((0, 0, 0), (0, 0.2, 0))).offset([0.5, 3.0]).round(12).tolist()
    [[0.0, 0.1, 0.0], [0.0, 0.2, 0.0]]
    """

    times: tuple
    offsets: tuple

    def __post_init__(self):
        t = as_real(self.times, "times")
        if t.ndim != 1 or t.size < 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ValueError(f"times must be increasing finite times (s), got {self.times!r}")
        o = as_real(self.offsets, "offsets")
        if o.shape != (t.size, 3) or not np.all(np.isfinite(o)):
            raise ValueError(f"offsets must be {t.size} finite translations (x, y, z) (m), one per time")
        object.__setattr__(self, "times", tuple(float(v) for v in t.tolist()))
        object.__setattr__(self, "offsets", tuple(tuple(float(v) + 0.0 for v in r) for r in o.tolist()))

    def offset(self, t: ArrayLike) -> FloatArray:
        t = np.asarray(t, dtype=float)
        tk, ok = np.array(self.times), np.array(self.offsets)
        return np.stack([np.interp(t, tk, ok[:, j]) for j in range(3)], axis=-1)

    @property
    def speed(self) -> float:
        if len(self.times) < 2:
            return 0.0
        d = np.linalg.norm(np.diff(np.array(self.offsets), axis=0), axis=1)
        return float(np.max(d / np.diff(self.times)))

    def to_dict(self) -> dict:
        return {"type": "waypoints", "times": list(self.times), "offsets": [list(r) for r in self.offsets]}


def _motion(m, name="motion"):
    if m is None or isinstance(m, (Linear, Waypoints)):
        return m
    raise TypeError(f"motion must be None, Linear or Waypoints, got {m!r}")


def _half_extents(v, name="half_extents"):
    h = _vec(v, name)
    if min(h) < 0:
        raise ValueError(f"{name} must be >= 0 (m), got {v!r}")
    return h


def _rotation(v, name="rotation"):
    if v is None:
        R = np.eye(3)
    else:
        R = as_real(v, name)
        if R.shape != (3, 3) or not np.all(np.isfinite(R)):
            raise ValueError(f"{name} must be a finite 3x3 matrix, got {v!r}")
        if np.abs(R.T @ R - np.eye(3)).max() > 1e-9 or np.linalg.det(R) < 0:
            raise ValueError(f"{name} must be a proper rotation matrix (orthonormal columns, det +1)")
    return tuple(tuple(float(x) + 0.0 for x in r) for r in np.asarray(R).tolist())


def _moved(point, shift):
    """``point + shift`` (m) as floats, broadcast: where a point of a moving shape is."""
    return np.asarray(point, dtype=float) + np.asarray(shift, dtype=float)


class Shape:
    """Base of the obstacle shapes: a ``kind`` name and a translation ``shift(t)`` (m).

    A shape declares its field checks in one table, ``_CHECKS`` (field name: ``check(value, name)``
    returning the stored value), applied in order on construction.
    """

    kind: ClassVar[str] = ""
    _CHECKS: ClassVar[dict] = {}
    motion: Linear | Waypoints | None = None

    def __post_init__(self):
        for name, check in self._CHECKS.items():
            object.__setattr__(self, name, check(getattr(self, name), name))

    def shift(self, t: ArrayLike | None = None) -> FloatArray:
        """The translation (m) of the shape at times t (s): ``shape(t) + (3,)``; zeros if static or t is None."""
        if t is None or self.motion is None:
            return np.zeros(np.shape(t) + (3,)) if t is not None else np.zeros(3)
        return self.motion.offset(t)

    @property
    def moving(self) -> bool:
        return self.motion is not None

    @property
    def speed(self) -> float:
        """Largest translation speed (m/s), 0 if static."""
        return 0.0 if self.motion is None else self.motion.speed

    def _motion_dict(self):
        return {} if self.motion is None else {"motion": self.motion.to_dict()}

    #: False for a half-space (a Plane): it has no centre to hold and reaches every distance.
    bounded: ClassVar[bool] = True

    def anchor(self) -> FloatArray:
        """The shape's reference point (m, (3,)), without its motion (at time t: ``anchor() + shift(t)``):
        a sphere's or box's center, a capsule's midpoint, a plane's foot (the point of its boundary
        nearest the origin). The viewer puts an obstacle's gizmo there."""
        raise NotImplementedError(f"{type(self).__name__} has no anchor")

    def translated(self, d: ArrayLike) -> Shape:
        """The shape moved by ``d`` (m, (3,)): the same kind, size, rotation and motion, shifted (a new value).

        Examples
        --------
        >>> Sphere((0.3, 0.0, 0.5), 0.05).translated((0.0, 0.1, 0.0)).center
        (0.3, 0.1, 0.5)
        """
        raise NotImplementedError(f"{type(self).__name__} cannot be translated")

    def segment_distance(self, a: ArrayLike, b: ArrayLike, shift: ArrayLike = 0.0) -> FloatArray:
        """Signed distance (m) of segments a-b (``(..., 3)`` m) to the shape translated by ``shift`` (m, ``(..., 3)``;
        where a moving shape is: :meth:`shift`), ``(...)``; < 0 inside. A plane does not move (``shift`` unused).

        Examples
        --------
        >>> float(Sphere((0.5, 0.5, 0.0), 0.2).segment_distance([0, 0, 0], [1, 0, 0]))
        0.3
        """
        raise NotImplementedError(f"{type(self).__name__} has no distance")

    def packed(self) -> tuple[int, tuple]:
        """``(kind code, parameters)``: the shape as the compiled clearance kernel reads it
        (:mod:`redkin._backend.distance`: 0 sphere (center, radius), 1 capsule (p0, p1, radius), 2 box
        (center, half extents, rotation row-major), 3 plane (normal, offset)).

        Examples
        --------
        >>> Sphere((0, 0, 1), 0.1).packed()
        (0, (0.0, 0.0, 1.0, 0.1))
        """
        raise NotImplementedError(f"{type(self).__name__} has no kernel form")


class _Centred(Shape):
    """A shape placed by its ``center`` (Sphere, Box)."""

    center: tuple

    def center_at(self, t: ArrayLike | None = None) -> FloatArray:
        """Center (m) at times t (s), ``shape(t) + (3,)``."""
        return np.array(self.center) + self.shift(t)

    def anchor(self) -> FloatArray:
        return np.array(self.center, dtype=float)

    def translated(self, d: ArrayLike) -> Shape:
        return dataclasses.replace(self, center=tuple(self.anchor() + _vec(d, "d")))  # type: ignore[type-var]  # a dataclass


@dataclass(frozen=True)
class Sphere(_Centred):
    """A ball: ``center`` (3,) m, ``radius`` >= 0 m.

    Examples
    --------
    >>> Sphere((0, 0, 1), 0.1).to_dict()
    {'type': 'sphere', 'center': [0.0, 0.0, 1.0], 'radius': 0.1}
    """

    center: tuple
    radius: float
    motion: Linear | Waypoints | None = None
    kind: ClassVar[str] = "sphere"
    _CHECKS: ClassVar[dict] = {"center": _vec, "radius": _radius, "motion": _motion}

    def segment_distance(self, a: ArrayLike, b: ArrayLike, shift: ArrayLike = 0.0) -> FloatArray:
        return point_segment(_moved(self.center, shift), a, b) - self.radius

    def packed(self) -> tuple[int, tuple]:
        return 0, (*self.center, self.radius)

    def to_dict(self) -> dict:
        return {"type": self.kind, "center": list(self.center), "radius": self.radius, **self._motion_dict()}


@dataclass(frozen=True)
class Capsule(Shape):
    """All points within ``radius`` of the segment ``p0``-``p1`` (m): a pole, a person's forearm.

    Examples
    --------
    >>> Capsule((0.4, -0.2, 0.0), (0.4, -0.2, 0.5), 0.03).length
    0.5
    """

    p0: tuple
    p1: tuple
    radius: float
    motion: Linear | Waypoints | None = None
    kind: ClassVar[str] = "capsule"
    _CHECKS: ClassVar[dict] = {"p0": _vec, "p1": _vec, "radius": _radius, "motion": _motion}

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.subtract(self.p1, self.p0)))

    def ends_at(self, t: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
        """``(p0, p1)`` (m) at times t (s), each ``shape(t) + (3,)``."""
        o = self.shift(t)
        return np.array(self.p0) + o, np.array(self.p1) + o

    def anchor(self) -> FloatArray:
        """The midpoint of p0-p1 (m, (3,)).

        Examples
        --------
        >>> Capsule((0, 0, 0), (0, 0, 0.5), 0.03).anchor().tolist()
        [0.0, 0.0, 0.25]
        """
        return 0.5 * (np.array(self.p0) + np.array(self.p1))

    def translated(self, d: ArrayLike) -> Capsule:
        v = np.array(_vec(d, "d"))
        return dataclasses.replace(self, p0=tuple(np.array(self.p0) + v), p1=tuple(np.array(self.p1) + v))

    def segment_distance(self, a: ArrayLike, b: ArrayLike, shift: ArrayLike = 0.0) -> FloatArray:
        return segment_segment(a, b, _moved(self.p0, shift), _moved(self.p1, shift)) - self.radius

    def packed(self) -> tuple[int, tuple]:
        return 1, (*self.p0, *self.p1, self.radius)

    def to_dict(self) -> dict:
        return {"type": self.kind, "p0": list(self.p0), "p1": list(self.p1), "radius": self.radius,
                **self._motion_dict()}


@dataclass(frozen=True)
class Box(_Centred):
    """A box: ``center`` (3,) m, ``half_extents`` (3,) m (each >= 0) along its axes, ``rotation`` (3, 3).

    ``rotation``'s columns are the box's axes in the base frame (a proper
    rotation: orthonormal to 1e-9 with determinant +1); default the identity.

    Examples
    --------
    >>> Box((0.0, 0.5, 0.2), (0.1, 0.1, 0.2)).rotation[0]
    (1.0, 0.0, 0.0)
    """

    center: tuple
    half_extents: tuple
    rotation: tuple = None  # type: ignore[assignment]  # None: the identity, set in __post_init__
    motion: Linear | Waypoints | None = None
    kind: ClassVar[str] = "box"
    _CHECKS: ClassVar[dict] = {"center": _vec, "half_extents": _half_extents, "rotation": _rotation,
                               "motion": _motion}

    def segment_distance(self, a: ArrayLike, b: ArrayLike, shift: ArrayLike = 0.0) -> FloatArray:
        return segment_box(a, b, _moved(self.center, shift), self.half_extents, self.rotation)

    def packed(self) -> tuple[int, tuple]:
        return 2, (*self.center, *self.half_extents, *np.ravel(self.rotation))

    def to_dict(self) -> dict:
        d = {"type": self.kind, "center": list(self.center), "half_extents": list(self.half_extents)}
        if not np.array_equal(np.array(self.rotation), np.eye(3)):
            d["rotation"] = [list(r) for r in self.rotation]
        return {**d, **self._motion_dict()}


@dataclass(frozen=True)
class Plane(Shape):
    """The solid half-space ``normal . x <= offset`` (normal normalised; offset in m): a floor, a wall, a table top.

    Examples
    --------
    >>> Plane((0, 0, 2), 0.5)
    Plane(normal=(0.0, 0.0, 1.0), offset=0.25)
    """

    normal: tuple
    offset: float = 0.0
    kind: ClassVar[str] = "plane"
    bounded: ClassVar[bool] = False

    def __post_init__(self):
        n = np.array(_vec(self.normal, "normal"))
        scale = float(np.abs(n).max())                 # scaled before squaring: (1e200, 0, 0) and (1e-200, 0, 0) work
        if not scale > 0:
            raise ValueError(f"normal must be a nonzero vector, got {self.normal!r}")
        a = as_real(self.offset, "offset")
        if a.shape != () or not math.isfinite(float(a)):
            raise ValueError(f"offset must be a finite distance (m), got {self.offset!r}")
        u = n / scale
        norm = float(np.linalg.norm(u))
        if abs(scale * norm - 1.0) <= 1e-15:                  # already a unit normal (written by to_dict): kept, so
            u, norm, scale = n, 1.0, 1.0                      # that a scene file reads back equal
        offset = float(a) / scale / norm
        if not math.isfinite(offset):
            raise ValueError(f"offset / |normal| must be a finite distance (m), got {self.offset!r} / {scale:g}")
        object.__setattr__(self, "normal", tuple(float(v) + 0.0 for v in (u / norm).tolist()))
        object.__setattr__(self, "offset", offset + 0.0)

    def to_dict(self) -> dict:
        return {"type": self.kind, "normal": list(self.normal), "offset": self.offset}

    def anchor(self) -> FloatArray:
        """The foot of the plane, ``offset * normal`` (m, (3,)): its boundary's point nearest the origin.

        Examples
        --------
        >>> Plane((0, 0, 1), 0.2).anchor().tolist()
        [0.0, 0.0, 0.2]
        """
        return np.array(self.normal) * self.offset

    def segment_distance(self, a: ArrayLike, b: ArrayLike, shift: ArrayLike = 0.0) -> FloatArray:
        return segment_plane(a, b, self.normal, self.offset)

    def packed(self) -> tuple[int, tuple]:
        return 3, (*self.normal, self.offset)

    def translated(self, d: ArrayLike) -> Plane:
        """The plane moved by ``d`` (m): along its normal only (its offset grows by ``normal . d``).

        Examples
        --------
        >>> round(Plane((0, 0, 1), 0.1).translated((5.0, 5.0, 0.2)).offset, 12)
        0.3
        """
        return dataclasses.replace(self, offset=self.offset + float(np.dot(self.normal, _vec(d, "d"))))

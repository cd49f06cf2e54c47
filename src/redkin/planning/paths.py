"""Cartesian end-point paths p(t) for trajectory tracking (paper §4, eqs. 43-44).

A :class:`Path` is a callable ``t -> (..., 3)`` (metres, seconds) with a time
span ``[start, start + duration]``. Build one from the paper's two paths
(:func:`eq43`, :func:`eq44`, converted from the paper's centimetres to metres),
a :func:`line`, a :func:`circle`, :func:`waypoints`, any callable
(:func:`from_callable`) or a CSV file with columns ``t,x,y,z``
(:func:`from_csv`). :func:`line` and :func:`waypoints` take a time scaling,
``profile="trapezoid"`` or ``"quintic"`` with ``max_speed`` (m/s) and
``max_accel`` (m/s^2): the move starts and ends at rest (Robotics Toolbox's
``ctraj`` with ``trapezoidal`` / ``quintic``).

The built-in paths are small frozen values, not closures: a Path (and a
:class:`Trajectory` holding one) can be pickled, compares by value, and is
written by :meth:`Trajectory.to_json`. A path of a user's callable compares by
the identity of the callable.

Examples
--------
>>> from redkin import paths
>>> p = paths.eq43()
>>> p
Path('eq43', start=0 s, duration=3 s)
>>> p(0.0).round(12)
array([0. , 0.1, 0.3])
>>> p.times(1.0)
array([0., 1., 2., 3.])
"""
from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass
import os
from typing import IO, Callable

import numpy as np

from .._numeric import as_float as _as_float
from .._numeric import positive as _positive
from .._typing import ArrayLike, FloatArray
from . import serial
from .scaling import profile_name, scaling

__all__ = ["Path", "PathFn", "eq43", "eq44", "line", "circle", "waypoints", "from_callable", "from_csv", "sampled", "as_path", "path_time"]

#: The most samples :meth:`Path.times` makes (a guard against a dt that would exhaust memory).
MAX_SAMPLES = 10_000_000


@dataclass(frozen=True, eq=False)
class Path:
    """A Cartesian path of the end point D: ``p = path(t)``.

    Attributes
    ----------
    fn : callable
        ``fn(t)`` with ``t`` an ndarray (s) of any shape returns ``t.shape + (3,)``
        positions (m) in the base frame.
    duration : float
        Length of the time span (s), > 0.
    start : float
        First time (s), default 0.
    name : str
        A label for reports and figures.
    """

    fn: Callable
    duration: float
    start: float = 0.0
    name: str = "path"

    def __post_init__(self):
        d, s = float(self.duration), float(self.start)
        if not (math.isfinite(d) and d > 0):
            raise ValueError(f"duration must be a positive number of seconds, got {self.duration!r}")
        if not math.isfinite(s):
            raise ValueError(f"start must be finite, got {self.start!r}")
        object.__setattr__(self, "duration", d)
        object.__setattr__(self, "start", s)

    @property
    def end(self) -> float:
        """Last time of the span (s)."""
        return self.start + self.duration

    def __call__(self, t: ArrayLike) -> FloatArray:
        """Positions (m), ``t.shape + (3,)``, at times ``t`` (s)."""
        t = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t)):
            raise ValueError("t contains NaN or infinity")
        p = np.asarray(self.fn(t), dtype=float)
        if p.shape != t.shape + (3,) and p.shape[-1:] == (3,):
            try:  # a path constant in some coordinates may return a broadcastable shape
                p = np.broadcast_to(p, t.shape + (3,))
            except ValueError:
                pass
        if p.shape != t.shape + (3,):
            raise ValueError(f"path {self.name!r} returned shape {p.shape} for t of shape {t.shape}; "
                             f"expected {t.shape + (3,)}")
        return p

    def times(self, dt: float) -> np.ndarray:
        """Sample times ``start, start + dt, ..., end`` inclusive (s).

        If ``duration`` is not a whole number of steps the last step is shorter
        (the end time is always the last sample).

        Examples
        --------
        >>> eq44().times(0.5)
        array([0. , 0.5, 1. , 1.5, 2. , 2.5, 3. ])
        """
        dt = _positive(dt, "dt")
        steps = self.duration / dt + 1e-9                 # may be inf for a subnormal dt: compare as a float
        if steps >= MAX_SAMPLES:
            raise ValueError(f"dt = {dt:g} s gives {steps + 1:,.0f} samples over {self.duration:g} s; "
                             f"at most {MAX_SAMPLES:,} (choose a larger dt)")
        n = math.floor(steps)
        t = self.start + dt * np.arange(n + 1)
        if self.end - t[-1] > 1e-9 * max(1.0, dt):
            t = np.append(t, self.end)
        t[-1] = self.end
        return t

    def speed(self, t: ArrayLike, h: float = 1e-6) -> np.ndarray:
        """|dp/dt| (m/s) at times ``t``, by a central difference of step ``h`` (s)."""
        t = np.asarray(t, dtype=float)
        h = _positive(h, "h")
        a = np.clip(t - h, self.start, self.end)
        b = np.clip(t + h, self.start, self.end)
        return np.linalg.norm(self(b) - self(a), axis=-1) / (b - a)

    def __repr__(self) -> str:
        return f"Path({self.name!r}, start={self.start:g} s, duration={self.duration:g} s)"

    def __eq__(self, other):
        if not isinstance(other, Path):
            return NotImplemented
        return (self.name == other.name and self.duration == other.duration and self.start == other.start
                and (self.fn is other.fn or (isinstance(self.fn, PathFn) and self.fn == other.fn)))

    def __hash__(self):
        return hash((self.name, self.duration, self.start))


def _same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


class PathFn:
    """Base of the built-in path functions: frozen dataclasses compared field by field (arrays by value).

    A subclass registered with :func:`redkin.planning.serial.register` is also written by
    :meth:`redkin.planning.Trajectory.to_json` (by its fields) and can be pickled. Its fields
    declared ``np.ndarray`` are stored as read-only float copies, its ``tuple`` fields as tuples.
    """

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if f.type in ("np.ndarray", "tuple"):
                v = getattr(self, f.name)
                object.__setattr__(self, f.name, _frozen(v) if f.type == "np.ndarray" else tuple(v))

    def __eq__(self, other):
        if type(other) is not type(self):
            return NotImplemented
        return all(_same(getattr(self, f.name), getattr(other, f.name)) for f in dataclasses.fields(self))

    def __hash__(self):
        return hash(type(self).__name__)


def _frozen(a):
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


@serial.register
@dataclass(frozen=True, eq=False)
class Ellipse43(PathFn):
    """eq. (43) in metres, period ``period`` (s)."""

    period: float = 3.0

    def __call__(self, t):
        w = 2 * math.pi / self.period
        s, c = np.sin(w * t), np.cos(w * t)
        return np.stack([0.10 * s, 0.05 * s + 0.10, 0.40 - 0.10 * c], axis=-1)


@serial.register
@dataclass(frozen=True, eq=False)
class Spiral44(PathFn):
    """eq. (44) in metres, period ``period`` (s)."""

    period: float = 3.0

    def __call__(self, t):
        w = 2 * math.pi / self.period
        s = np.sin(w * t)
        return np.stack([0.10 * s, 0.05 * s + 0.10, 0.30 - 0.20 * t], axis=-1)


@serial.register
@dataclass(frozen=True, eq=False)
class Segment(PathFn):
    """``a + (b - a) s(t)`` (m): at constant speed over ``duration`` (``scaling`` None) or with a time scaling."""

    a: np.ndarray
    b: np.ndarray
    duration: float
    scaling: object = None

    def __call__(self, t):
        s = t / self.duration if self.scaling is None else self.scaling(t)
        return self.a + (self.b - self.a) * np.asarray(s)[..., None]


@serial.register
@dataclass(frozen=True, eq=False)
class Circle(PathFn):
    """``c + r (cos(phase + w t) u + sin(phase + w t) v)`` (m)."""

    center: np.ndarray
    radius: float
    u: np.ndarray
    v: np.ndarray
    rate: float
    phase: float = 0.0

    def __call__(self, t):
        a = self.phase + self.rate * t
        return self.center + self.radius * (np.cos(a)[..., None] * self.u + np.sin(a)[..., None] * self.v)


@serial.register
@dataclass(frozen=True, eq=False)
class Polyline(PathFn):
    """Linear interpolation of ``points`` (N, 3) (m) at ``times`` (N,) (s); held at the ends."""

    times: np.ndarray
    points: np.ndarray

    def __call__(self, t):
        return np.stack([np.interp(t, self.times, self.points[:, k]) for k in range(3)], axis=-1)


@serial.register
@dataclass(frozen=True, eq=False)
class Spline(PathFn):
    """C2 cubic spline through ``points`` at ``times`` with zero end velocities (scipy ``CubicSpline``, clamped)."""

    times: np.ndarray
    points: np.ndarray

    def __post_init__(self):
        from scipy.interpolate import CubicSpline
        super().__post_init__()
        object.__setattr__(self, "_spline", CubicSpline(self.times, self.points, axis=0, bc_type="clamped"))

    def __call__(self, t):
        return self._spline(np.clip(t, self.times[0], self.times[-1]))


@serial.register
@dataclass(frozen=True, eq=False)
class RestToRest(PathFn):
    """Through ``points`` (N, 3) (m), stopping at each: segment k runs from ``times[k]`` with ``scalings[k]``."""

    times: np.ndarray
    points: np.ndarray
    scalings: tuple

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        T, P = self.times, self.points
        k = np.clip(np.searchsorted(T, t, side="right") - 1, 0, len(self.scalings) - 1)
        s = np.empty(t.shape)
        for j, sc in enumerate(self.scalings):
            sel = k == j
            if np.any(sel):
                s[sel] = sc(t[sel] - T[j])
        return P[k] + (P[k + 1] - P[k]) * s[..., None]


def _point(v, name):
    v = np.asarray(v, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be a finite 3-vector (m), got {v.tolist() if v.ndim else v!r}")
    return v


def eq43(period: float = 3.0, duration: float = 3.0) -> Path:
    """The paper's first path, eq. (43), in metres.

    ``x = 0.10 sin(2 pi t / 3)``, ``y = 0.05 sin(2 pi t / 3) + 0.10``,
    ``z = 0.40 - 0.10 cos(2 pi t / 3)`` for 0 <= t <= 3 s: a closed ellipse.

    Examples
    --------
    >>> eq43()(0.75).round(6)
    array([0.1 , 0.15, 0.4 ])
    """
    return Path(Ellipse43(_positive(period, "period")), duration, 0.0, "eq43")


def eq44(period: float = 3.0, duration: float = 3.0) -> Path:
    """The paper's second path, eq. (44), in metres.

    ``x = 0.10 sin(2 pi t / 3)``, ``y = 0.05 sin(2 pi t / 3) + 0.10``,
    ``z = 0.30 - 0.20 t`` for 0 <= t <= 3 s: a descending spiral arc.

    Examples
    --------
    >>> eq44()(3.0).round(6) + 0.0
    array([ 0. ,  0.1, -0.3])
    """
    return Path(Spiral44(_positive(period, "period")), duration, 0.0, "eq44")


def line(p0: ArrayLike, p1: ArrayLike, duration: float | None = None, name: str = "line", *, profile: str = "constant",
         max_speed: float | None = None,
         max_accel: float | None = None) -> Path:
    """Straight line from ``p0`` to ``p1`` (m).

    Parameters
    ----------
    p0, p1 : array_like, (3,)
        Start and end (m).
    duration : float, optional
        s. With ``profile="constant"`` it is required unless ``max_speed`` is
        given (then ``|p1 - p0| / max_speed``).
    name : str
    profile : {"constant", "trapezoid", "quintic"}
        ``"constant"``: constant speed (the velocity jumps from and to 0 at the
        ends). ``"trapezoid"`` / ``"quintic"``: from rest to rest with that time
        scaling (:func:`redkin.planning.scaling.scaling`): the fastest move within
        ``max_speed`` / ``max_accel`` if ``duration`` is None, else the given
        duration checked against them.
    max_speed, max_accel : float, optional
        Bounds on the end point's speed (m/s) and acceleration (m/s^2).

    Examples
    --------
    >>> line([0.4, 0, 0.3], [0.4, 0.2, 0.3], 2.0)(1.0)
    array([0.4, 0.1, 0.3])
    >>> p = line([0.4, 0, 0.3], [0.4, 0.2, 0.3], profile="trapezoid", max_speed=0.1, max_accel=0.2)
    >>> p.duration, p(0.0).tolist(), p(1.25).round(12).tolist()
    (2.5, [0.4, 0.0, 0.3], [0.4, 0.1, 0.3])
    """
    a, b = _point(p0, "p0"), _point(p1, "p1")
    L = float(np.linalg.norm(b - a))
    if profile == "constant":
        if max_accel is not None:
            raise ValueError("profile='constant' has no acceleration bound (the speed jumps at the ends); "
                             "use profile='trapezoid' or 'quintic'")
        if duration is None:
            if max_speed is None:
                raise ValueError("give duration (s), or max_speed (m/s)")
            duration = L / _positive(max_speed, "max_speed")
        d = _positive(duration, "duration")
        if max_speed is not None and L / d > _positive(max_speed, "max_speed") * (1 + 1e-12):
            raise ValueError(f"duration {d:g} s is too short for {L:g} m at max_speed {max_speed:g} m/s")
        return Path(Segment(a, b, d), d, 0.0, name)
    sc = scaling(profile_name(profile), duration, max_speed, max_accel, L)
    return Path(Segment(a, b, sc.duration, sc), sc.duration, 0.0, name)


def circle(center: ArrayLike, radius: float, duration: float, normal: ArrayLike = (0.0, 0.0, 1.0), turns: float = 1.0,
           phase: float = 0.0, name: str = "circle") -> Path:
    """Circle of ``radius`` (m) about ``center`` in the plane normal to ``normal``.

    Runs ``turns`` times round at constant speed over ``duration`` (s), starting
    at angle ``phase`` (rad) from the in-plane axis ``u`` (the projection of x,
    or of y if the normal is along x); right-handed about ``normal``.

    Examples
    --------
    >>> circle([0.4, 0, 0.3], 0.1, 4.0)(1.0).round(12) + 0.0
    array([0.4, 0.1, 0.3])
    """
    c = _point(center, "center")
    r = _positive(radius, "radius")
    d = _positive(duration, "duration")
    n = _point(normal, "normal")
    if np.linalg.norm(n) == 0:
        raise ValueError("normal must be a non-zero vector")
    n = n / np.linalg.norm(n)
    ref = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    u = ref - n * (ref @ n)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    w = 2 * math.pi * _as_float(turns, "turns") / d
    return Path(Circle(c, r, u, v, w, _as_float(phase, "phase")), d, 0.0, name)


def waypoints(points: ArrayLike, times: ArrayLike | None = None, duration: float | None = None, smooth: bool = False,
              name: str = "waypoints", *,
              profile: str | None = None, max_speed: float | None = None, max_accel: float | None = None) -> Path:
    """Path through ``points`` (N, 3) (m), N >= 2.

    Parameters
    ----------
    points : array_like, (N, 3)
        m.
    times : array_like, (N,), optional
        s, strictly increasing: when each point is reached.
    duration : float, optional
        s; without ``times``: the points are spaced evenly over it (or, with a
        ``profile`` and bounds, each segment's fastest move stretched to fill it).
    smooth : bool
        Without a profile: ``False`` interpolates linearly (the velocity jumps at
        the points); ``True`` uses a C2 cubic spline with zero end velocities
        (scipy ``CubicSpline``, ``bc_type="clamped"``).
    name : str
    profile : {"trapezoid", "quintic"}, optional
        Stop at every point: each segment is a straight move from rest to rest
        with this time scaling (:func:`redkin.planning.scaling.scaling`), as
        fast as ``max_speed`` / ``max_accel`` allow unless ``times`` or
        ``duration`` say otherwise (then checked against the bounds).
    max_speed, max_accel : float, optional
        m/s, m/s^2; bounds of each segment's speed and acceleration (with ``profile``).

    Examples
    --------
    >>> p = waypoints([[0.4, 0, 0.3], [0.4, 0.2, 0.3], [0.3, 0.2, 0.3]], duration=2.0)
    >>> p(1.5).round(12)
    array([0.35, 0.2 , 0.3 ])
    >>> q = waypoints([[0.4, 0, 0.3], [0.4, 0.2, 0.3], [0.3, 0.2, 0.3]], profile="quintic", max_speed=0.1)
    >>> round(q.duration, 6), q(3.75).round(12).tolist()
    (5.625, [0.4, 0.2, 0.3])
    """
    P = np.array(points, dtype=float)               # a copy: the frozen Path must not follow the caller's array
    if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] < 2:
        raise ValueError(f"points must have shape (N, 3) with N >= 2, got {P.shape}")
    if not np.all(np.isfinite(P)):
        raise ValueError("points contains NaN or infinity")
    T = None
    if times is not None:
        T = np.array(times, dtype=float)
        if T.shape != (P.shape[0],) or not np.all(np.isfinite(T)):
            raise ValueError(f"times must be {P.shape[0]} finite values, got shape {T.shape}")
        bad = np.flatnonzero(np.diff(T) <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise ValueError(f"times must be strictly increasing: times[{i}] = {T[i]!r} <= times[{i - 1}] = {T[i - 1]!r}")
    if profile is not None:
        if smooth:
            raise ValueError("smooth=True is a spline through the points; a profile stops at every point: give one")
        prof = profile_name(profile)
        L = np.linalg.norm(np.diff(P, axis=0), axis=1)
        if T is not None:
            scs = [scaling(prof, float(d), max_speed, max_accel, float(l)) for d, l in zip(np.diff(T), L)]
        else:
            if max_speed is None and max_accel is None:
                if duration is None:
                    raise ValueError("give times, duration, or max_speed / max_accel")
                d = _positive(duration, "duration")
                scs = [scaling(prof, d * float(l) / float(L.sum()) if L.sum() > 0 else d / L.size, None, None, float(l))
                       for l in L]
            else:
                if np.any(L == 0):
                    i = int(np.flatnonzero(L == 0)[0])
                    raise ValueError(f"points {i} and {i + 1} are equal: give times to hold there")
                fast = [scaling(prof, None, max_speed, max_accel, float(l)).duration for l in L]
                k = 1.0 if duration is None else _positive(duration, "duration") / sum(fast)
                if k < 1 - 1e-12:
                    raise ValueError(f"duration {duration:g} s is too short for these bounds: "
                                     f"at least {sum(fast):.6g} s")
                scs = [scaling(prof, f * k, max_speed, max_accel, float(l)) for f, l in zip(fast, L)]
            T = np.concatenate([[0.0], np.cumsum([sc.duration for sc in scs])])
        return Path(RestToRest(T, P, tuple(scs)), float(T[-1] - T[0]), float(T[0]), name)
    if max_speed is not None or max_accel is not None:
        raise ValueError("max_speed / max_accel go with a profile ('trapezoid' or 'quintic')")
    if T is None:
        if duration is None:
            raise ValueError("give times or duration")
        T = np.linspace(0.0, _positive(duration, "duration"), P.shape[0])
    P.flags.writeable = False                       # copies (np.array above): the caller's arrays stay theirs
    T.flags.writeable = False
    t0, t1 = float(T[0]), float(T[-1])
    fn = Spline(T, P) if smooth else Polyline(T, P)
    return Path(fn, t1 - t0, t0, name)


def sampled(t: ArrayLike, points: ArrayLike, name: str = "sampled") -> Path:
    """The path through sampled points ``points`` (N, 3) (m) at ``t`` (N,) (s), linear between them.

    What :meth:`redkin.planning.Trajectory.from_csv` gives a trajectory read
    back without its path. Rows with NaN are skipped (N >= 2 finite rows, or one:
    a path that stays there for ``max(t[-1] - t[0], 1e-9)`` s).

    Examples
    --------
    >>> sampled([0.0, 1.0], [[0.4, 0, 0.3], [0.4, 0.2, 0.3]])(0.5).round(12).tolist()
    [0.4, 0.1, 0.3]
    """
    t = np.array(t, dtype=float)
    P = np.array(points, dtype=float).reshape(-1, 3)
    if t.shape != (P.shape[0],):
        raise ValueError(f"t {t.shape} and points {P.shape} differ in length")
    keep = np.all(np.isfinite(P), axis=1) & np.isfinite(t)
    t, P = t[keep], P[keep]
    if t.size == 0:
        raise ValueError("no finite point to make a path of")
    if t.size == 1:
        t, P = np.array([t[0], t[0] + 1e-9]), np.repeat(P, 2, axis=0)
    return Path(Polyline(t, P), float(t[-1] - t[0]), float(t[0]), name)


def path_time(path: Path, t: FloatArray) -> FloatArray:
    """``tau(t) = integral of |p'| / max |p'| dt`` (s), strictly increasing: the time a rate bound sees when
    the redundant angles keep to the path's pace (``track(..., rest=True)``).

    Examples
    --------
    >>> tau = path_time(eq43(), np.linspace(0.0, 3.0, 7)); bool(np.all(np.diff(tau) > 0)), float(tau[0])
    (True, 0.0)
    """
    speed = path.speed(t)
    peak = float(speed.max()) if speed.size else 0.0
    if not peak > 0:
        return t
    r = speed / peak
    tau = t[0] + np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(t))])
    return np.maximum.accumulate(tau + 1e-12 * (t - t[0]))        # strictly increasing


def as_path(path: Path | Callable[[FloatArray], ArrayLike], duration: float | None = None) -> Path:
    """``path`` as a :class:`Path`: a Path as it is, a callable ``t -> (..., 3)`` (m) with ``duration`` (s) wrapped.

    Examples
    --------
    >>> as_path(eq43()) == eq43(), as_path(lambda t: np.zeros(np.shape(t) + (3,)) + 0.5, 2.0).duration
    (True, 2.0)
    """
    if isinstance(path, Path):
        return path
    if not callable(path):
        raise ValueError(f"path must be a redkin.paths.Path or a callable t -> (..., 3), got {path!r}")
    if duration is None:
        raise ValueError("path is a plain callable: give duration (s)")
    return from_callable(path, duration)


def from_callable(fn: Callable[[FloatArray], ArrayLike], duration: float, start: float = 0.0,
                  name: str | None = None) -> Path:
    """Wrap a callable ``t -> (..., 3)`` (m) defined on ``[start, start + duration]`` (s).

    The callable is called once at ``start`` to check its output shape.

    Examples
    --------
    >>> p = from_callable(lambda t: np.stack([0.4 + 0 * t, 0.1 * t, 0.3 + 0 * t], -1), 1.0)
    >>> p(np.array([0.0, 1.0]))[:, 1]
    array([0. , 0.1])
    """
    if not callable(fn):
        raise ValueError(f"fn must be callable, got {fn!r}")
    p = Path(fn, duration, start, name or getattr(fn, "__name__", "path"))
    probe = p(np.array([p.start, p.end]))
    if not np.all(np.isfinite(probe)):
        raise ValueError(f"path {p.name!r} returned NaN or infinity")
    return p


def from_csv(file: str | os.PathLike | IO[str], smooth: bool = False, name: str | None = None,
             scale: float = 1.0) -> Path:
    """Read a path from a CSV file with a header naming columns ``t,x,y,z`` (s, m).

    ``scale`` multiplies x, y, z (e.g. 0.01 for a file in cm).

    Other columns are ignored; blank lines and lines starting with ``#`` are
    skipped. Times must be strictly increasing; every value must be a finite
    number. Errors name the file line (1-based, header = its own line).
    Interpolation as in :func:`waypoints`. The file must be UTF-8 text; a
    byte-order mark (as spreadsheets write it) is dropped; other encodings and
    malformed CSV (e.g. an unbalanced quote) raise ValueError naming the line.

    Examples
    --------
    >>> import io
    >>> p = from_csv(io.StringIO("t,x,y,z\\n0,0.4,0,0.3\\n1,0.4,0.1,0.3\\n"))
    >>> p(0.5)
    array([0.4 , 0.05, 0.3 ])
    """
    label = name or (str(file) if not hasattr(file, "read") else "csv")
    scale = _as_float(scale, "scale")
    if hasattr(file, "read"):
        text = file.read()
        if isinstance(text, bytes):
            text = _decode(text, label)
    else:
        with open(file, "rb") as fh:
            text = _decode(fh.read(), label)
    text = text.removeprefix("\ufeff")                   # a byte-order mark, as spreadsheets write it
    lines = [(ln, r) for ln, r in _csv_rows(text, label)
             if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not lines:
        raise ValueError(f"{label}: empty file; expected a header t,x,y,z")
    hline, header = lines[0]
    cols = [c.strip().lower() for c in header]
    missing = [c for c in "txyz" if c not in cols]
    if missing:
        raise ValueError(f"{label} line {hline}: header must name columns t,x,y,z; missing {','.join(missing)} "
                         f"(got {_short(','.join(header))})")
    idx = [cols.index(c) for c in "txyz"]
    data: list = []
    for ln, r in lines[1:]:
        vals = []
        for c, k in zip("txyz", idx):
            if k >= len(r):
                raise ValueError(f"{label} line {ln}: missing column {c}")
            try:
                v = float(r[k])
            except ValueError:
                hint = " (a quoted field runs over several lines: an unbalanced quote?)" if "\n" in r[k] else ""
                raise ValueError(f"{label} line {ln}: column {c} is not a number: {_short(r[k])}{hint}") from None
            if not math.isfinite(v):
                raise ValueError(f"{label} line {ln}: column {c} is {r[k].strip()} (NaN or infinity)")
            vals.append(v)
        if data and vals[0] <= data[-1][1][0]:
            raise ValueError(f"{label} line {ln}: time t={vals[0]!r} is not greater than the previous "
                             f"t={data[-1][1][0]!r} (line {data[-1][0]}); times must be strictly increasing")
        data.append((ln, vals))
    if len(data) < 2:
        raise ValueError(f"{label}: need at least two data lines, got {len(data)}")
    A = np.array([v for _, v in data])
    return waypoints(A[:, 1:] * scale, times=A[:, 0], smooth=smooth, name=name or _stem(label))


def _decode(data: bytes, label: str) -> str:
    """UTF-8 text (a byte-order mark is dropped); other encodings are refused with the line they fail at."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ValueError(f"{label}: UTF-16 text; save the file as UTF-8 (\"CSV UTF-8\" in a spreadsheet)")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise ValueError(f"{label} line {line}: not a UTF-8 text file ({e.reason} at byte {e.start}); "
                         f"save it as UTF-8") from None


def _csv_rows(text: str, label: str):
    """(first physical line, row) of each CSV row; a malformed row raises ValueError naming its line."""
    import io
    reader = csv.reader(io.StringIO(text, newline=""))
    out, prev = [], 0
    try:
        for row in reader:
            out.append((prev + 1, row))
            prev = reader.line_num
    except csv.Error as e:
        if "field limit" in str(e):
            msg = (f"a field is longer than {csv.field_size_limit():,} characters: "
                   f"an unbalanced quote (\") that opens a field never closed?")
        else:
            msg = f"not a valid CSV line ({e})"
        raise ValueError(f"{label} line {prev + 1}: {msg}") from None
    return out


def _short(text: str, n: int = 40) -> str:
    """``repr`` of text, cut to about ``n`` characters (error messages stay one short line)."""
    r = repr(text)
    return r if len(r) <= n else r[: n - 5] + "...'"


def _stem(label: str) -> str:
    import os
    return os.path.splitext(os.path.basename(label))[0] or "csv"

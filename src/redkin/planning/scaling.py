"""Time scalings: how a move from rest to rest runs through its path, ``s(t)`` from 0 to 1 (Robotics Toolbox's
``trapezoidal`` and ``quintic``).

A scaling is a small frozen value with ``s = scaling(t)``, ``scaling.velocity(t)``,
``scaling.acceleration(t)`` (1/s, 1/s^2) on ``[0, duration]`` (clipped outside),
``s(0) = 0``, ``s(duration) = 1`` and zero velocity at both ends:

* :class:`Trapezoid` — constant acceleration for ``blend`` seconds, constant
  speed, constant deceleration (a triangle when ``blend = duration / 2``);
  the acceleration jumps at the blend points.
* :class:`Quintic` — ``s = 10 tau^3 - 15 tau^4 + 6 tau^5``, ``tau = t / duration``:
  zero velocity and acceleration at both ends; peak speed ``15 / (8 T)``, peak
  acceleration ``10 / (sqrt(3) T^2)``.

:func:`scaling` builds one for a distance ``L`` (m or rad) from a duration
and/or bounds on speed and acceleration (units per s, per s^2): the fastest move
within the bounds, or the given duration checked against them.

Examples
--------
>>> sc = scaling("trapezoid", max_speed=0.5, max_accel=1.0, distance=1.0)
>>> sc, float(sc(sc.duration))
(Trapezoid(duration=2.5, blend=0.5), 1.0)
>>> scaling("quintic", duration=2.0).peak_speed
0.9375
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._typing import ArrayLike, FloatArray
from . import serial

__all__ = ["Trapezoid", "Quintic", "scaling", "PROFILES"]

#: The profile names :func:`scaling` takes ("trapezoidal" is taken for "trapezoid").
PROFILES = ("trapezoid", "quintic")
_SQRT3 = math.sqrt(3.0)


def _clip(self, t) -> FloatArray:
    return np.clip(np.asarray(t, dtype=float), 0.0, self.duration)


@serial.register
@dataclass(frozen=True)
class Trapezoid:
    """Trapezoidal velocity profile from rest to rest over ``duration`` (s), accelerating for ``blend`` (s).

    Cruise speed ``v = 1 / (duration - blend)``, acceleration ``v / blend``
    (per unit distance). ``0 < blend <= duration / 2``.

    Examples
    --------
    >>> tr = Trapezoid(3.0, 1.0)
    >>> tr(np.array([0.0, 1.0, 1.5, 3.0])).tolist(), tr.peak_speed, tr.peak_accel
    ([0.0, 0.25, 0.5, 1.0], 0.5, 0.5)
    """

    duration: float
    blend: float

    def __post_init__(self):
        T, tb = float(self.duration), float(self.blend)
        if not (math.isfinite(T) and T > 0 and 0 < tb <= T / 2 * (1 + 1e-12)):
            raise ValueError(f"a trapezoid needs duration > 0 and 0 < blend <= duration / 2 (s), got {T!r}, {tb!r}")
        object.__setattr__(self, "duration", T)
        object.__setattr__(self, "blend", min(tb, T / 2))

    @property
    def peak_speed(self) -> float:
        """The cruise speed (1/s)."""
        return 1.0 / (self.duration - self.blend)

    @property
    def peak_accel(self) -> float:
        """|acceleration| in the blends (1/s^2)."""
        return self.peak_speed / self.blend

    def __call__(self, t: ArrayLike) -> FloatArray:
        t = _clip(self, t)
        T, tb, v, a = self.duration, self.blend, self.peak_speed, self.peak_accel
        return np.where(t < tb, 0.5 * a * t * t,
                        np.where(t <= T - tb, 0.5 * a * tb * tb + v * (t - tb), 1.0 - 0.5 * a * (T - t) ** 2))

    def velocity(self, t: ArrayLike) -> FloatArray:
        """ds/dt (1/s)."""
        t = _clip(self, t)
        T, tb, v, a = self.duration, self.blend, self.peak_speed, self.peak_accel
        return np.where(t < tb, a * t, np.where(t <= T - tb, v, a * (T - t)))

    def acceleration(self, t: ArrayLike) -> FloatArray:
        """d^2 s/dt^2 (1/s^2): +a, 0, -a (piecewise constant)."""
        t = _clip(self, t)
        T, tb, a = self.duration, self.blend, self.peak_accel
        return np.where(t < tb, a, np.where(t <= T - tb, 0.0, -a))


@serial.register
@dataclass(frozen=True)
class Quintic:
    """Quintic polynomial from rest to rest over ``duration`` (s): zero velocity and acceleration at both ends.

    Examples
    --------
    >>> q = Quintic(2.0)
    >>> q(np.array([0.0, 1.0, 2.0])).tolist(), float(q.velocity(0.0)), abs(float(q.acceleration(2.0)))
    ([0.0, 0.5, 1.0], 0.0, 0.0)
    """

    duration: float

    def __post_init__(self):
        T = float(self.duration)
        if not (math.isfinite(T) and T > 0):
            raise ValueError(f"a quintic needs duration > 0 (s), got {self.duration!r}")
        object.__setattr__(self, "duration", T)

    @property
    def peak_speed(self) -> float:
        """15 / (8 T) (1/s), at the middle."""
        return 15.0 / (8.0 * self.duration)

    @property
    def peak_accel(self) -> float:
        """10 / (sqrt(3) T^2) (1/s^2), at tau = 1/2 -+ sqrt(3)/6."""
        return 10.0 / (_SQRT3 * self.duration ** 2)

    def __call__(self, t: ArrayLike) -> FloatArray:
        x = _clip(self, t) / self.duration
        return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))

    def velocity(self, t: ArrayLike) -> FloatArray:
        x = _clip(self, t) / self.duration
        return 30.0 * x * x * (1.0 - x) ** 2 / self.duration

    def acceleration(self, t: ArrayLike) -> FloatArray:
        x = _clip(self, t) / self.duration
        return 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / self.duration ** 2


def _bound(v, name):
    if v is None:
        return math.inf
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number > 0, got {v!r}") from None
    if not f > 0:                                     # NaN fails too
        raise ValueError(f"{name} must be > 0, got {v!r}")
    return f


def profile_name(profile) -> str:
    """The canonical profile name; ValueError for an unknown one."""
    p = {"trapezoidal": "trapezoid"}.get(profile, profile)
    if p not in PROFILES:
        raise ValueError(f"profile must be one of {', '.join(map(repr, PROFILES))}, got {profile!r}")
    return p


def scaling(profile: str, duration: float | None = None, max_speed: float | None = None, max_accel: float | None = None,
            distance: float = 1.0) -> Trapezoid | Quintic:
    """A rest-to-rest time scaling for a move of length ``distance`` within speed and acceleration bounds.

    Parameters
    ----------
    profile : {"trapezoid", "quintic"}
    duration : float, optional
        s. If None, the fastest move within the bounds (which must then be given:
        ``max_speed`` and/or ``max_accel`` for a quintic; ``max_accel`` for a
        trapezoid, or ``max_speed`` alone for Robotics Toolbox's default shape,
        cruise at 1.5 x the mean speed). If given, it is checked against the
        bounds; a trapezoid then takes the blend nearest to ``duration / 3`` (the
        Toolbox's default) that keeps them.
    max_speed, max_accel : float, optional
        Bounds on |speed| (units/s) and |acceleration| (units/s^2) along the move.
    distance : float
        The length of the move (m or rad), >= 0.

    Returns
    -------
    Trapezoid or Quintic
        Normalised: ``s`` runs from 0 to 1; the move is ``distance * s(t)``.

    Raises
    ------
    ValueError
        A duration too short for the bounds (the message gives the shortest
        one), or neither a duration nor the bounds needed.

    Examples
    --------
    >>> scaling("quintic", max_speed=1.0, max_accel=2.0, distance=1.0).duration
    1.875
    >>> scaling("trapezoid", duration=1.0, max_speed=0.5, distance=1.0)
    Traceback (most recent call last):
    ...
    ValueError: duration 1 s is too short for a trapezoid move of 1 within max_speed 0.5, max_accel inf: at least 2 s
    """
    profile = profile_name(profile)
    L = float(distance)
    if not (math.isfinite(L) and L >= 0):
        raise ValueError(f"distance must be finite and >= 0, got {distance!r}")
    vmax, amax = _bound(max_speed, "max_speed"), _bound(max_accel, "max_accel")
    if duration is not None:
        T = float(duration)
        if not (math.isfinite(T) and T > 0):
            raise ValueError(f"duration must be > 0 (s), got {duration!r}")
    else:
        T = None
    if L == 0.0:
        if T is None:
            raise ValueError("the move has zero length: give its duration (s)")
        return Trapezoid(T, T / 3) if profile == "trapezoid" else Quintic(T)
    vn, an = vmax / L, amax / L                      # bounds on ds/dt, d^2s/dt^2
    if profile == "quintic":
        tmin = max(15.0 / (8.0 * vn), math.sqrt(10.0 / (_SQRT3 * an)))
        if T is None:
            if not math.isfinite(tmin) or tmin == 0.0:
                raise ValueError("a quintic move needs its duration or max_speed / max_accel")
            return Quintic(tmin)
        if T < tmin * (1 - 1e-12):
            raise ValueError(_too_short(T, profile, L, vmax, amax, tmin))
        return Quintic(T)
    # trapezoid
    if T is None:
        if math.isinf(an):
            if math.isinf(vn):
                raise ValueError("a trapezoid move needs its duration or max_accel (and max_speed)")
            T = 1.5 / vn                                # the Toolbox's shape: cruise at 1.5 x the mean speed
            return Trapezoid(T, T / 3)
        if math.sqrt(an) <= vn:                         # a triangle reaches at most sqrt(an)
            T = 2.0 / math.sqrt(an)
            return Trapezoid(T, T / 2)
        return Trapezoid(1.0 / vn + vn / an, vn / an)
    # given T: blend tb in [tb1, min(T/2, T - 1/vn)] nearest T/3, where (T - tb) tb >= 1/an
    disc = T * T - 4.0 / an
    upper = min(T / 2, T - 1.0 / vn)
    if disc < -1e-12 * T * T or upper <= 0:
        raise ValueError(_too_short(T, profile, L, vmax, amax, _trapezoid_tmin(vn, an)))
    tb1 = 0.5 * (T - math.sqrt(max(disc, 0.0)))
    if tb1 > upper * (1 + 1e-12):
        raise ValueError(_too_short(T, profile, L, vmax, amax, _trapezoid_tmin(vn, an)))
    tb = min(max(T / 3, tb1), upper)
    return Trapezoid(T, max(tb, 1e-300))


def _trapezoid_tmin(vn, an):
    if math.isinf(an):
        return 1.0 / vn
    if math.sqrt(an) <= vn:
        return 2.0 / math.sqrt(an)
    return 1.0 / vn + vn / an


def _too_short(T, profile, L, vmax, amax, tmin):
    return (f"duration {T:g} s is too short for a {profile} move of {L:g} within max_speed {vmax:g}, "
            f"max_accel {amax:g}: at least {tmin:.6g} s")

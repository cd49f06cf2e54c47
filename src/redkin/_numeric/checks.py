"""Input checks shared by the public functions: one copy each, errors that name the argument."""
from __future__ import annotations

import math

import numpy as np

__all__ = ["as_float", "as_points", "as_joints", "positive"]


def as_float(v, name):
    """One finite float from ``v``; ValueError naming ``name`` otherwise.

    >>> as_float(0.5, "dt")
    0.5
    """
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {v!r}") from None
    if not math.isfinite(f):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return f


def positive(v, name):
    """One finite float > 0 from ``v``; ValueError naming ``name`` otherwise.

    >>> positive(2, "duration")
    2.0
    """
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {v!r}") from None
    if not (math.isfinite(f) and f > 0):
        raise ValueError(f"{name} must be > 0, got {v!r}")
    return f


def as_points(p, name="p"):
    """A float array of shape (..., 3), all finite (m).

    >>> as_points([0.4, 0.0, 0.3]).shape
    (3,)
    """
    p = np.asarray(p, dtype=float)
    if p.ndim == 0 or p.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} contains NaN or infinity")
    return p


def as_joints(q, n=4, name="q"):
    """A float array of shape (..., n), all finite (rad).

    >>> as_joints([0, 0, 0, 0]).shape
    (4,)
    """
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (n,):
        raise ValueError(f"{name} must have shape (..., {n}), got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError(f"{name} contains NaN or infinity")
    return q

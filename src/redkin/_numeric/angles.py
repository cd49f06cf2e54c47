"""Angles: the full turn, wrapping to (-pi, pi], signed differences.

>>> float(wrap(-np.pi)), round(float(angdiff(3.0, -3.0)), 12)
(3.141592653589793, -0.28318530718)
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["TAU", "TAU_LO", "wrap", "angdiff"]

#: A full turn, 2 pi (rad), as the nearest float.
TAU = 2.0 * math.pi
#: 2 pi - float(2 pi): the low part of 2 pi, so that k 2 pi is subtracted almost exactly.
TAU_LO = 2.4492935982947064e-16


def wrap(a):
    """Angles wrapped to (-pi, pi] (rad), elementwise, any shape.

    Parameters
    ----------
    a : array_like of float
        Angles (rad).

    Returns
    -------
    ndarray of float, same shape; ``wrap(-pi) == pi``.

    >>> float(wrap(-np.pi)), round(float(wrap(3 * np.pi / 2)), 12)
    (3.141592653589793, -1.570796326795)
    """
    a = np.asarray(a, dtype=float)
    k = np.ceil((a - np.pi) * (0.5 / np.pi))
    w = (a - k * TAU) - k * TAU_LO
    return np.minimum(np.where(w <= -np.pi, w + TAU, w), np.pi)


def angdiff(a, b):
    """Signed difference ``a - b`` wrapped to (-pi, pi] (rad).

    >>> round(float(angdiff(0.1, -0.1)), 12)
    0.2
    """
    return wrap(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))

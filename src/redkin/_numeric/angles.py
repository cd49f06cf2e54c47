"""Angles: the full turn, wrapping to (-pi, pi] exactly for any finite input, signed differences.

Examples
--------
>>> float(wrap(-np.pi)), round(float(angdiff(3.0, -3.0)), 12)
(3.141592653589793, -0.28318530718)

How :func:`wrap` stays exact
----------------------------
The reduction ``a - k 2 pi`` must use 2 pi to far more bits than a float has:
``a`` itself is exact, but ``k`` may be as large as 2^1022 / (2 pi), and the
result may be as small as ~2^-61 (how close a double can come to a multiple of
2 pi). Two paths:

* Fast, vectorised, for ``|a| <= WRAP_FAST_BOUND`` (2^20): Cody-Waite with 2 pi
  in three parts ``C1 + C2 + C3``; ``C1`` and ``C2`` have 35 significant bits, so
  ``k C1`` and ``k C2`` are exact for ``|k| < 2^18``; ``a - k C1`` is exact
  (Sterbenz), the rounding of ``- k C2`` is recovered by TwoSum, and ``C3``
  (53 bits) leaves 2 pi represented to ~2^-120. Error: at most half an ulp of
  the result plus 2^-100 (absolute). Elements whose result is below 2^-40 (a
  value within 2^-40 of a nonzero multiple of 2 pi), where that absolute term
  could exceed an ulp, take the exact path.
* Exact, per element, for the rare rest (huge ``|a|``, near-multiples of 2 pi):
  Payne-Hanek style in Python integers. ``a = num / 2^j`` exactly
  (``float.as_integer_ratio``); ``T = floor(2 pi 2^1280)`` is computed once, at
  import, by Machin's formula ``pi = 16 atan(1/5) - 4 atan(1/239)`` in
  fixed-point integers; ``k`` and the residue ``a 2^1280 - k T`` are integers;
  one correctly rounded division gives the float. The error before that final
  rounding is below ``|k| 2^-1280 <= 2^-258`` rad, far below half an ulp of the
  smallest possible result, so the result is correctly rounded.

The result is in (-pi, pi] as floats go: a result ``-float(pi)`` (which is
-pi + 1.2e-16) is written ``float(pi)``, the same point of the circle to within
one ulp (4.4e-16 rad): next to +-pi the error is at most one ulp, elsewhere half.
"""
from __future__ import annotations

import math

import numpy as np

from .._typing import ArrayLike, FloatArray
from .checks import as_real

__all__ = ["TAU", "TAU_LO", "WRAP_FAST_BOUND", "wrap", "wrap_float", "angdiff", "TAU_PARTS"]

#: A full turn, 2 pi (rad), as the nearest float.
TAU = 2.0 * math.pi
#: 2 pi - float(2 pi): the low part of 2 pi (rad).
TAU_LO = 2.4492935982947064e-16

#: Bits of 2 pi after the binary point kept for the exact reduction.
_BITS = 1280


def _two_pi_fixed(bits):
    """floor(2 pi 2^bits) (an int), by Machin's formula in fixed point with 32 guard bits."""
    g = bits + 32
    one = 1 << g

    def atan_inv(n):            # atan(1/n) 2^g, by its Taylor series; each term truncated (error < 1 each)
        total = term = one // n
        n2, k, sign = n * n, 3, -1
        while term:
            term //= n2
            total += sign * (term // k)
            k += 2
            sign = -sign
        return total

    return (2 * (16 * atan_inv(5) - 4 * atan_inv(239))) >> 32   # < 1000 truncations: error << 2^32


#: floor(2 pi 2^_BITS): 2 pi to 1280 bits (pi = _T_FIXED / 2^1281).
_T_FIXED = _two_pi_fixed(_BITS)
_HALF_T = _T_FIXED // 2


def _parts():
    """2 pi as C1 + C2 + C3 (C1, C2: 35 significant bits each; C3 the nearest double to the rest)."""
    c1 = _T_FIXED >> (_BITS - 32)                    # 2 pi in [4, 8): 35 bits end at 2^-32
    r = _T_FIXED - (c1 << (_BITS - 32))
    c2 = r >> (_BITS - 67)                           # the next 35 bits, ending at 2^-67
    r -= c2 << (_BITS - 67)
    return c1 / 2.0 ** 32, c2 / 2.0 ** 67, r / 2 ** _BITS


#: 2 pi = C1 + C2 + C3 + O(2^-120); k C1 and k C2 are exact for |k| < 2^18.
TAU_PARTS = _parts()
_C1, _C2, _C3 = TAU_PARTS
#: |a| up to this (rad) takes the vectorised path of :func:`wrap` (|k| < 2^18).
WRAP_FAST_BOUND = 2.0 ** 20
_TINY = 2.0 ** -40
_PI = math.pi
_INV_TAU = 1.0 / TAU


def wrap_float(a: float) -> float:
    """One finite float wrapped exactly (correctly rounded) into (-pi, pi]; NaN for inf or NaN.

    The exact path of :func:`wrap` (Python integers; a few microseconds).

    Examples
    --------
    >>> wrap_float(1e20)
    -0.7013521577153454
    """
    if not math.isfinite(a):
        return math.nan
    num, den = a.as_integer_ratio()                  # den = 2^j, j <= 1074 < _BITS
    A = (num << _BITS) // den                        # a 2^_BITS, exactly
    k = -((_HALF_T - A) // _T_FIXED)                 # ceil((A - T/2) / T): residue in (-T/2, T/2]
    w = (A - k * _T_FIXED) / (1 << _BITS)            # one correctly rounded division
    return _PI if w <= -_PI else w


def wrap(a: ArrayLike) -> FloatArray:
    """Angles wrapped to (-pi, pi] (rad), elementwise, any shape, exact for every finite input.

    Parameters
    ----------
    a : array_like of real numbers
        Angles (rad). Complex, string and bool values raise TypeError.

    Returns
    -------
    ndarray of float, same shape (a float64 scalar for a scalar): the exact
    ``a - 2 pi k`` rounded to within half an ulp (one ulp next to +-pi; see the module docstring);
    ``wrap(-pi) == pi``; NaN where ``a`` is NaN or infinite.

    Examples
    --------
    >>> float(wrap(-np.pi)), round(float(wrap(3 * np.pi / 2)), 12)
    (3.141592653589793, -1.570796326795)
    >>> float(wrap(1e20)), float(wrap(2.0 ** 1000))
    (-0.7013521577153454, -0.15988199027632277)
    """
    a = as_real(a, "angle")
    big = ~(np.abs(a) <= WRAP_FAST_BOUND)            # also NaN and inf
    has_big = bool(big.any())
    x = np.where(big, 0.0, a) if has_big else a
    k = np.rint(x * _INV_TAU)
    t1 = x - k * _C1                                 # exact
    p2 = k * _C2                                     # exact
    t2 = t1 - p2
    bb = t2 - t1
    err = (t1 - (t2 - bb)) - (p2 + bb)               # TwoSum: t1 - p2 == t2 + err exactly
    w = t2 + (err - k * _C3)
    out = (w > _PI) | (w <= -_PI)                     # k one off (a near an odd multiple of pi)
    if out.any():
        k = np.where(w > _PI, k + 1.0, np.where(w <= -_PI, k - 1.0, k))
        t1 = x - k * _C1
        p2 = k * _C2
        t2 = t1 - p2
        bb = t2 - t1
        err = (t1 - (t2 - bb)) - (p2 + bb)
        w = t2 + (err - k * _C3)
        w = np.where(w <= -_PI, w + TAU, w)          # -float(pi) is written pi
    slow = big | ((np.abs(w) < _TINY) & (k != 0.0))
    if slow.any():
        w = np.array(w, dtype=float)
        idx = np.flatnonzero(slow)
        flat = a.reshape(-1)
        w.reshape(-1)[idx] = [wrap_float(float(flat[i])) for i in idx]
    return np.minimum(w, _PI) if w.ndim else np.float64(min(float(w), _PI))


def angdiff(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Signed difference ``a - b`` wrapped to (-pi, pi] (rad); the difference is rounded before wrapping.

    Examples
    --------
    >>> round(float(angdiff(0.1, -0.1)), 12)
    0.2
    """
    return wrap(as_real(a, "a") - as_real(b, "b"))

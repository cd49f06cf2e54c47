"""Input checks shared by the public functions: one copy each, errors that name the argument.

What counts as a number (every layer reads its inputs through these):

* real numbers: Python ``int`` and ``float``, NumPy integer and floating
  scalars and arrays, and objects ``float()`` converts (``Decimal``,
  ``Fraction``); they become float64.
* refused with :class:`InputTypeError` (a ``TypeError``): complex values (even
  with a zero imaginary part: a complex number is not silently made real),
  strings and bytes (``"1"`` is text, not a number), ``bool`` (a flag or a mask
  passed where a length or an angle belongs), ``None`` and other objects.
  :class:`InputTypeError` is also a ``ValueError``, so callers that catch
  ``ValueError`` for bad input (the CLI) catch it too.
* refused with ``ValueError``: NaN and infinity, integers too large for
  float64, and wrong shapes.

The inputs are never modified; a float64 ndarray is passed on as it is (no copy).
"""
from __future__ import annotations

import math
from numbers import Number

import numpy as np

__all__ = ["InputTypeError", "as_real", "as_float", "as_points", "as_joints", "positive"]


class InputTypeError(TypeError, ValueError):
    """An input of the wrong type (complex, string, bool, None, ...): a TypeError, and a ValueError too."""


_KIND = {"c": "complex", "b": "bool", "U": "a string", "S": "bytes", "M": "a datetime", "m": "a timedelta",
         "V": "a structured value", "O": "an object"}


def _type_error(name, what):
    return InputTypeError(f"{name} must be real numbers, got {what}")


def _from_objects(a, name):
    """Object arrays (Decimal, Fraction, mixed lists): element by element, same refusals."""
    for v in a.reshape(-1):
        if isinstance(v, (str, bytes, bool, np.bool_, complex, np.complexfloating)) or not isinstance(v, Number):
            raise _type_error(name, f"{type(v).__name__} {v!r}")
    try:
        return a.astype(float)
    except OverflowError:
        raise ValueError(f"{name} has a value too large for float64") from None
    except (TypeError, ValueError):
        raise _type_error(name, "values that are not real numbers") from None


def as_real(v, name):
    """``v`` as a float64 ndarray (the input itself when it already is one); InputTypeError otherwise.

    Finiteness is not checked here.

    >>> as_real([1, 2.5], "x").tolist()
    [1.0, 2.5]
    >>> as_real(1j, "x")
    Traceback (most recent call last):
    ...
    redkin._numeric.checks.InputTypeError: x must be real numbers, got complex
    """
    if type(v) is np.ndarray and v.dtype == np.float64:
        return v
    if isinstance(v, (str, bytes)):
        raise _type_error(name, f"a string {v!r}")
    try:
        a = np.asarray(v)
    except OverflowError:
        raise ValueError(f"{name} has a value too large for float64") from None
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name} is not an array of numbers ({e})") from None
    kind = a.dtype.kind
    if kind == "f":
        return a.astype(np.float64, copy=False)
    if kind in "iu":
        return a.astype(np.float64)
    if kind == "O":
        return _from_objects(a, name)
    raise _type_error(name, _KIND.get(kind, str(a.dtype)))


def as_float(v, name):
    """One finite float from ``v``; InputTypeError (wrong type) or ValueError (not finite) naming ``name``.

    >>> as_float(0.5, "dt")
    0.5
    """
    if type(v) is float:
        f = v
    else:
        if isinstance(v, (str, bytes, bool, np.bool_, complex, np.complexfloating)):
            raise InputTypeError(f"{name} must be a real number, got {type(v).__name__} {v!r}")
        try:
            f = float(v)
        except OverflowError:
            raise ValueError(f"{name} is too large for float64, got {v!r}") from None
        except (TypeError, ValueError):
            raise InputTypeError(f"{name} must be a number, got {v!r}") from None
    if not math.isfinite(f):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return f


def positive(v, name):
    """One finite float > 0 from ``v``; errors as :func:`as_float`, ValueError naming ``name`` if not > 0.

    >>> positive(2, "duration")
    2.0
    """
    try:
        f = as_float(v, name)
    except InputTypeError:
        raise
    except ValueError:
        raise ValueError(f"{name} must be > 0 and finite, got {v!r}") from None
    if not f > 0:
        raise ValueError(f"{name} must be > 0, got {v!r}")
    return f


def as_points(p, name="p"):
    """A float array of shape (..., 3), all finite (m).

    >>> as_points([0.4, 0.0, 0.3]).shape
    (3,)
    """
    p = as_real(p, name)
    if p.ndim == 0 or p.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3), got {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError(f"{name} contains NaN or infinity")
    return p


def as_joints(q, n=4, name="q"):
    """A float array of shape (..., n), all finite (rad).

    >>> as_joints([0, 0, 0, 0]).shape
    (4,)
    """
    q = as_real(q, name)
    if q.shape[-1:] != (n,):
        raise ValueError(f"{name} must have shape (..., {n}), got {q.shape}")
    if not np.isfinite(q).all():
        raise ValueError(f"{name} contains NaN or infinity")
    return q

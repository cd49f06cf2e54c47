"""Input checks shared by the public functions: one copy each, errors that name the argument.

The vocabulary: :func:`as_float` (``unit=``, ``lo=``, ``hi=``, ``gt=``), :func:`positive`,
:func:`as_int`, :func:`as_seed`, :func:`optional` (None passes), :func:`check_fields` (a frozen
dataclass's field checks, from one table); arrays: :func:`as_real`, :func:`as_points`, :func:`as_joints`.
A module needing another check adds it here, not a private copy.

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

from .._typing import ArrayLike, FloatArray

__all__ = ["InputTypeError", "as_real", "as_float", "as_int", "as_seed", "optional", "check_fields", "as_points",
           "as_joints", "positive"]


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


def as_real(v: ArrayLike, name: str) -> FloatArray:
    """``v`` as a float64 ndarray (the input itself when it already is one); InputTypeError otherwise.

    Finiteness is not checked here.

    Examples
    --------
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


def _unit(unit):
    return f" ({unit})" if unit else ""


def _bounds_text(lo, hi, gt):
    low = f"> {gt:g}" if gt is not None else (f">= {lo:g}" if lo is not None else None)
    if hi is None:
        return low
    if gt is None and lo is not None:
        return f"in [{lo:g}, {hi:g}]"
    return f"{low} and <= {hi:g}" if low else f"<= {hi:g}"


def as_float(v, name, unit=None, *, lo=None, hi=None, gt=None, finite=True):
    """One finite float from ``v``, within the bounds given; errors naming ``name`` and its ``unit``.

    ``lo`` and ``hi`` are inclusive bounds, ``gt`` an exclusive lower bound (``gt=0``: > 0);
    ``finite=False`` lets +-infinity through (a rate bound where inf means "no bound"). Raises :class:`InputTypeError` for a wrong type (a string, bool, complex, None, a
    sequence) and ``ValueError`` for NaN, infinity or a value out of bounds.

    Examples
    --------
    >>> as_float(0.5, "dt")
    0.5
    >>> as_float(-1, "margin", "m", lo=0)
    Traceback (most recent call last):
    ...
    ValueError: margin must be >= 0 (m), got -1
    >>> as_float("1", "eps_rate", "rad/s")
    Traceback (most recent call last):
    ...
    redkin._numeric.checks.InputTypeError: eps_rate must be a number (rad/s), got str '1'
    """
    if type(v) is float:
        f = v
    else:
        if isinstance(v, (str, bytes, bool, np.bool_, complex, np.complexfloating)) or v is None:
            raise InputTypeError(f"{name} must be a number{_unit(unit)}, got {type(v).__name__} {v!r}")
        try:
            f = float(v)
        except OverflowError:
            raise ValueError(f"{name} is too large for float64{_unit(unit)}, got {v!r}") from None
        except (TypeError, ValueError):
            raise InputTypeError(f"{name} must be a number{_unit(unit)}, got {v!r}") from None
    if not math.isfinite(f) and (finite or f != f):
        raise ValueError(f"{name} must be {'finite' if finite else 'a number, not NaN'}{_unit(unit)}, got {v!r}")
    if ((lo is not None and not f >= lo) or (gt is not None and not f > gt) or (hi is not None and not f <= hi)):
        raise ValueError(f"{name} must be {_bounds_text(lo, hi, gt)}{_unit(unit)}, got {v!r}")
    return f


def positive(v, name, unit=None, *, finite=True):
    """One float > 0 from ``v``: :func:`as_float` with ``gt=0`` (``finite=False`` also takes inf).

    Examples
    --------
    >>> positive(2, "duration")
    2.0
    """
    return as_float(v, name, unit, gt=0.0, finite=finite)


def as_int(v, name, *, lo=None, hi=None):
    """One Python int from ``v`` (an ``int`` or a NumPy integer), within the inclusive bounds given.

    A bool, a float (even 3.0: a count is not a measurement), a string or None raises
    :class:`InputTypeError`; a value out of bounds ``ValueError``, each naming ``name``.

    Examples
    --------
    >>> as_int(3, "n", lo=1)
    3
    >>> as_int(True, "n")
    Traceback (most recent call last):
    ...
    redkin._numeric.checks.InputTypeError: n must be an integer, got bool True
    """
    if type(v) is not int:
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            raise InputTypeError(f"{name} must be an integer, got {type(v).__name__} {v!r}")
        v = int(v)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        text = f"in [{lo}, {hi}]" if lo is not None and hi is not None else (f">= {lo}" if lo is not None
                                                                             else f"<= {hi}")
        raise ValueError(f"{name} must be an integer {text}, got {v!r}")
    return v


def as_seed(v, name="seed"):
    """A random seed: None (fresh entropy) or an integer >= 0; errors as :func:`as_int`.

    Examples
    --------
    >>> as_seed(None), as_seed(7)
    (None, 7)
    """
    if v is None:
        return None
    try:
        return as_int(v, name, lo=0)
    except InputTypeError:
        raise InputTypeError(f"{name} must be None or an integer >= 0, got {type(v).__name__} {v!r}") from None


def optional(check, **options):
    """The check ``check(v, name, **options)`` that lets None through (a field that may be unset).

    Examples
    --------
    >>> start = optional(as_float, unit="rad")
    >>> start(None, "start"), start(1, "start")
    (None, 1.0)
    """
    def check_or_none(v, name):
        return None if v is None else check(v, name, **options)
    return check_or_none


def check_fields(obj, table):
    """Check and convert the fields of a frozen dataclass ``obj`` in place, from one table.

    ``table`` maps a field name to ``check(value, name) -> value`` (one of this module's
    checks, with its options bound by :func:`functools.partial` or :func:`optional`). The
    table is the one place a class declares what its fields accept::

        _FIELDS = {"eps_rate": partial(positive, unit="rad/s"), "seed": as_seed}

        def __post_init__(self):
            check_fields(self, self._FIELDS)
    """
    for name, check in table.items():
        object.__setattr__(obj, name, check(getattr(obj, name), name))


def as_points(p: ArrayLike, name: str = "p") -> FloatArray:
    """A float array of shape (..., 3), all finite (m).

    Examples
    --------
    >>> as_points([0.4, 0.0, 0.3]).shape
    (3,)
    """
    p = as_real(p, name)
    if p.ndim == 0 or p.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3), got {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError(f"{name} contains NaN or infinity")
    return p


def as_joints(q: ArrayLike, n: int = 4, name: str = "q") -> FloatArray:
    """A float array of shape (..., n), all finite (rad).

    Examples
    --------
    >>> as_joints([0, 0, 0, 0]).shape
    (4,)
    """
    q = as_real(q, name)
    if q.shape[-1:] != (n,):
        raise ValueError(f"{name} must have shape (..., {n}), got {q.shape}")
    if not np.isfinite(q).all():
        raise ValueError(f"{name} contains NaN or infinity")
    return q

"""The clearance margin (m): its default and its check, shared by the policies, ``track`` and the CLI."""
from __future__ import annotations

from .._numeric import as_float

__all__ = ["DEFAULT_MARGIN", "check_margin"]

#: Default clearance margin (m): 2 cm.
DEFAULT_MARGIN = 0.02


def check_margin(v: float) -> float:
    """``margin`` as a float (m), >= 0; InputTypeError / ValueError naming it (:func:`redkin._numeric.as_float`).

    Examples
    --------
    >>> check_margin(0.03)
    0.03
    """
    return as_float(v, "margin", "m", lo=0.0)

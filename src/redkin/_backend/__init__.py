"""The compiled kernels and their NumPy twins, behind ONE switch.

Numba compiles the kernels when it is installed (the ``fast`` extra) and the
environment variable ``REDKIN_NO_NUMBA`` is not set; otherwise every caller
uses the pure NumPy twin of each kernel. :data:`NUMBA` is the module (or None)
and every kernel module reads it, so the choice is made here once. The tests check that both backends give the same answers.
"""
from __future__ import annotations

import os
from typing import Any

__all__ = ["NUMBA", "COMPILED"]

NUMBA: Any = None                  # the numba module, or None without it
if not os.environ.get("REDKIN_NO_NUMBA"):
    try:
        import numba as NUMBA
    except ImportError:  # pragma: no cover - exercised where numba is absent
        NUMBA = None

#: True when the kernels are compiled (Numba present and not switched off).
COMPILED = NUMBA is not None


"""Type aliases of the public signatures (arrays in, arrays out).

``ArrayLike`` is what a function accepts where it takes numbers (a float, a nested list, an array);
``FloatArray``/``BoolArray``/``IntArray`` are the arrays it returns. A result of shape ``()`` (one
configuration of a reduction such as the manipulability) is NumPy's scalar (``np.float64``), which has the
array's attributes (``shape``, ``ndim``, ``tolist``, indexing with ``()``) and is annotated as the array.
"""
from __future__ import annotations

from typing import Any, Callable, Protocol, Union

import numpy as np
import numpy.typing as npt

__all__ = ["ArrayLike", "FloatArray", "BoolArray", "IntArray", "Branch", "JointKey", "RunningViewer"]

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]
#: A branch: its index 0-3 in ``BRANCHES`` or ``(base, elbow)``, each +1 or -1.
Branch = Union[int, np.integer, tuple[int, int]]
#: A score of configurations, ``key(q) -> (...)`` for q (..., 1 + n) rad; larger is better.
JointKey = Callable[[FloatArray], ArrayLike]


class RunningViewer(Protocol):
    """What ``Arm.show`` and ``Trajectory.show`` return: a running :class:`redkin.viz.viewer.Viewer`.

    A protocol here, not the class: the viewer is a layer above the arm and the trajectory (and an
    optional extra, viser), loaded when ``show`` is called, so those modules cannot import it.
    """

    url: str

    @property
    def state(self) -> Any: ...

    def play(self) -> None: ...

    def pause(self) -> None: ...

    def show_sample(self, i: int) -> None: ...

    def wait(self) -> None: ...

    def stop(self) -> None: ...

"""Candidate assemblies of a design study: a grid of arm geometries with one set of joint limits.

A candidate is an :class:`redkin.models.ArmModel` of any number n >= 2 of pitch links
(a yaw base and n pitch modules, 1 + n joints; eqs. 40-42); a study reads only its public
attributes through the kinematics and :mod:`redkin.redundancy`. One grid may mix link
counts (``links=[(0.3, 0.3, 0.2), (0.3, 0.25, 0.15, 0.1)]``).

Limit presets are extended to 1 + n joints by joint kind (:func:`preset_limits`): ``"lwa"``
puts SCHUNK's LWA base limit (+-3.1415 rad) on q1 and the LWA pitch limit (+-1.97 rad) on
every pitch joint q2 .. q_{1+n}; ``"paper"`` is [-pi, pi] on every joint. For n = 3 both are
exactly :data:`redkin.models.PRESET_LIMITS`.
"""
from __future__ import annotations

import itertools
import math
from typing import Iterable, Sequence

import numpy as np

from .._typing import ArrayLike

from ..models import PRESET_LIMITS, ArmModel
from ..models.presets import LWA_PITCH_LIMIT, LWA_ROLL_LIMIT, LWA_SPEED_LIMIT

__all__ = ["grid", "candidate_name", "arm_spec", "preset_limits", "check_count", "MAX_CANDIDATES"]

#: The most candidates of a grid (each is an arm model and, in a study, a store file): 10^4.
MAX_CANDIDATES = 10_000


def preset_limits(name: str, n: int = 3) -> tuple:
    """The limits (rad) of preset ``name`` for an arm of ``n`` pitch links, ``1 + n`` (lo, hi) pairs.

    ``"lwa"``: +-3.1415 on the base joint, +-1.97 on every pitch joint (the LWA URDF's
    values, :data:`redkin.models.presets.LWA_PITCH_LIMIT`); ``"paper"``: +-pi on every joint.

    Examples
    --------
    >>> preset_limits("lwa", 3) == PRESET_LIMITS["lwa"], preset_limits("lwa", 4)[4]
    (True, (-1.97, 1.97))
    """
    if name not in PRESET_LIMITS:
        raise ValueError(f"limits must be one of {', '.join(map(repr, PRESET_LIMITS))} or (1 + n, 2) values, "
                         f"got {name!r}")
    if name == "lwa":
        return ((-LWA_ROLL_LIMIT, LWA_ROLL_LIMIT),) + ((-LWA_PITCH_LIMIT, LWA_PITCH_LIMIT),) * n
    return ((-math.pi, math.pi),) * (1 + n)


def candidate_name(base_height: float, links: Sequence[float]) -> str:
    """A short label: ``l1=0.30 l=(0.30, 0.20, 0.20)`` (m).

    Examples
    --------
    >>> candidate_name(0.3, (0.3, 0.2, 0.2))
    'l1=0.3 l=(0.3, 0.2, 0.2)'
    """
    return f"l1={base_height:g} l=({', '.join(f'{v:g}' for v in links)})"


def _lengths(v, name):
    try:
        out = [float(x) for x in v]
    except TypeError:
        raise TypeError(f"{name} must be a list of lengths (m), got {type(v).__name__}") from None
    return out


def grid(base_height: ArrayLike, links: Iterable[Sequence[float]], limits: str | ArrayLike = "lwa",
         speed_limits: ArrayLike | None = None, arm_cls: type[ArmModel] = ArmModel) -> tuple:
    """Every combination of a base height and a set of link lengths, with the same limits.

    Parameters
    ----------
    base_height : sequence of float
        Values of l1 (m).
    links : sequence of (l2, ..., l_{n+1})
        Link lengths (m), n >= 2 each; entries may have different n (3-link and 4-link
        candidates in one study).
    limits : str or (1 + n, 2) array_like
        A preset name (``"lwa"``: SCHUNK's LWA, default; ``"paper"``), extended to each
        candidate's 1 + n joints by :func:`preset_limits`, or the limits (rad) themselves
        (then every entry of ``links`` must have the same n).
    speed_limits : (1 + n,) array_like, optional
        Joint speed limits (rad/s); default the PowerCube preset's 2 rad/s on every joint.
    arm_cls : type
        The arm class built (:class:`ArmModel`).

    Returns
    -------
    tuple of ArmModel, l1 slowest, in the order given; each named by :func:`candidate_name`.

    Examples
    --------
    >>> arms = grid(base_height=[0.3], links=[(0.3, 0.3, 0.2), (0.3, 0.25, 0.15, 0.1)])
    >>> [a.name for a in arms], arms[0].limits[1].tolist(), arms[1].limits.shape
    (['l1=0.3 l=(0.3, 0.3, 0.2)', 'l1=0.3 l=(0.3, 0.25, 0.15, 0.1)'], [-1.97, 1.97], (5, 2))
    """
    heights = _lengths(np.atleast_1d(base_height), "base_height")
    if isinstance(links, (str, bytes)):
        raise TypeError("links must be a list of link-length tuples (m)")
    if hasattr(links, "__len__"):
        check_count(len(heights), len(links))  # type: ignore[arg-type]  # it has a length
    links = list(itertools.islice(iter(links), MAX_CANDIDATES + 1))   # bounded, whatever the iterable
    check_count(len(heights), len(links))
    sets = []
    for k, lk in enumerate(links):
        t = _lengths(lk, f"links[{k}]")
        if len(t) < 2:
            raise ValueError(f"links[{k}] has {len(t)} lengths; a candidate needs n >= 2 pitch links (m)")
        sets.append(tuple(t))
    if not heights or not sets:
        raise ValueError("grid needs at least one base_height and one set of link lengths")
    counts = sorted({len(t) for t in sets})
    if isinstance(limits, str):
        lims = {n: preset_limits(limits, n) for n in counts}
    else:
        arr = np.asarray(limits, dtype=float)
        if len(counts) > 1 or arr.shape != (1 + counts[0], 2):
            raise ValueError(f"limits given as values must be (1 + n, 2) for every candidate, got shape {arr.shape} "
                             f"for candidates of {', '.join(map(str, counts))} links; use a preset name "
                             f"('lwa', 'paper') for mixed link counts")
        lims = {counts[0]: limits}  # type: ignore[dict-item]  # values, checked above
    if speed_limits is not None:
        spd_arr = np.asarray(speed_limits, dtype=float)
        if len(counts) > 1 or spd_arr.shape != (1 + counts[0],):
            raise ValueError(f"speed_limits must be (1 + n,) for every candidate, got shape {spd_arr.shape} for "
                             f"candidates of {', '.join(map(str, counts))} links")
    out = []
    for h, t in itertools.product(heights, sets):
        if not (math.isfinite(h) and all(math.isfinite(v) and v > 0 for v in t)):
            raise ValueError(f"candidate l1={h}, links={t}: lengths must be finite and links positive (m)")
        spd = [LWA_SPEED_LIMIT] * (1 + len(t)) if speed_limits is None else speed_limits
        out.append(arm_cls(h, t, lims[len(t)], spd, name=candidate_name(h, t)))
    return tuple(out)


def check_count(*sizes) -> int:
    """The number of candidates of a grid with these list sizes; ValueError over :data:`MAX_CANDIDATES`.

    Examples
    --------
    >>> check_count(2, 3, 4)
    24
    """
    n = math.prod(int(v) for v in sizes)
    if n > MAX_CANDIDATES:
        raise ValueError(f"the grid has {' x '.join(str(int(v)) for v in sizes)} = {n:,} candidates, more than "
                         f"{MAX_CANDIDATES:,}: give fewer values")
    return n


def arm_spec(arm: ArmModel) -> dict:
    """What identifies a candidate for the study's numbers (JSON-ready): geometry and position limits.

    The name and the speed limits do not change the statistics and are left out.
    """
    return {"dof": 1 + len(arm.links), "base_height": float(arm.base_height),
            "links": [float(v) for v in arm.links], "limits": np.asarray(arm.limits, dtype=float).tolist()}

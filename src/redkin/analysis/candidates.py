"""Candidate assemblies of a design study: a grid of arm geometries with one set of joint limits.

A candidate is an :class:`redkin.models.ArmModel`; a study reads only its public attributes
through :func:`redkin.redundancy.redundancy_map` and the kinematics, so any arm model those
accept is a candidate. Today that is the yaw + three-pitch-link arm (4 DOF); arms with more
pitch modules (n > 3 links) plug in here once the N-link model lands (``arm_cls``).
"""
from __future__ import annotations

import itertools
import math

import numpy as np

from ..models import PRESET_LIMITS, ArmModel
from ..models.presets import LWA_SPEED_LIMIT

__all__ = ["grid", "candidate_name", "arm_spec"]


def candidate_name(base_height, links) -> str:
    """A short label: ``l1=0.30 l=(0.30, 0.20, 0.20)`` (m).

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


def grid(base_height, links, limits="lwa", speed_limits=None, arm_cls=ArmModel) -> tuple:
    """Every combination of a base height and a link triple, with the same limits.

    Parameters
    ----------
    base_height : sequence of float
        Values of l1 (m).
    links : sequence of (l2, l3, l4)
        Link-length triples (m).
    limits : str or (4, 2) array_like
        A preset name of :data:`redkin.models.PRESET_LIMITS` (``"lwa"``: SCHUNK's LWA, default;
        ``"paper"``) or the limits (rad) themselves.
    speed_limits : (4,) array_like, optional
        Joint speed limits (rad/s); default the PowerCube preset's 2 rad/s.
    arm_cls : type
        The arm class built (:class:`ArmModel`).

    Returns
    -------
    tuple of ArmModel, l1 slowest, in the order given; each named by :func:`candidate_name`.

    >>> arms = grid(base_height=[0.3], links=[(0.3, 0.3, 0.2), (0.3, 0.4, 0.2)])
    >>> [a.name for a in arms], arms[0].limits[1].tolist()
    (['l1=0.3 l=(0.3, 0.3, 0.2)', 'l1=0.3 l=(0.3, 0.4, 0.2)'], [-1.97, 1.97])
    """
    heights = _lengths(np.atleast_1d(base_height), "base_height")
    if isinstance(limits, str):
        if limits not in PRESET_LIMITS:
            raise ValueError(f"limits must be one of {', '.join(map(repr, PRESET_LIMITS))} or (4, 2) values, "
                             f"got {limits!r}")
        limits = PRESET_LIMITS[limits]
    triples = []
    for k, lk in enumerate(links):
        t = _lengths(lk, f"links[{k}]")
        if len(t) != 3:
            raise ValueError(f"links[{k}] has {len(t)} lengths; this arm model has 3 pitch links (l2, l3, l4): "
                             f"candidates with n != 3 links need the N-link arm model, not yet in redkin")
        triples.append(tuple(t))
    if not heights or not triples:
        raise ValueError("grid needs at least one base_height and one link triple")
    spd = [LWA_SPEED_LIMIT] * 4 if speed_limits is None else speed_limits
    out = []
    for h, t in itertools.product(heights, triples):
        if not (math.isfinite(h) and all(math.isfinite(v) and v > 0 for v in t)):
            raise ValueError(f"candidate l1={h}, links={t}: lengths must be finite and links positive (m)")
        out.append(arm_cls(h, t, limits, spd, name=candidate_name(h, t)))
    return tuple(out)


def arm_spec(arm) -> dict:
    """What identifies a candidate for the study's numbers (JSON-ready): geometry and position limits.

    The name and the speed limits do not change the statistics and are left out.
    """
    return {"dof": 1 + len(arm.links), "base_height": float(arm.base_height),
            "links": [float(v) for v in arm.links], "limits": np.asarray(arm.limits, dtype=float).tolist()}

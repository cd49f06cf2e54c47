"""Torque limits: where a joint torque trajectory leaves ``|tau| <= arm.torque_limits`` (the bound of eq. 47)."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._typing import ArrayLike
from ..models.arm import ArmModel

__all__ = ["TorqueCheck", "torque_check"]


class TorqueCheck(NamedTuple):
    """What :func:`torque_check` finds.

    Attributes
    ----------
    peak : ndarray, (n + 1,)
        Largest |tau| per joint (N m), NaN where no sample is finite.
    ratio : ndarray, (...)
        max_j |tau_j| / limit_j per sample (1 = on a limit); NaN where tau is NaN.
    violated : ndarray of bool, (..., n + 1)
        |tau_j| above limit_j.
    ok : bool
        No finite sample exceeds a limit.
    """

    peak: np.ndarray
    ratio: np.ndarray
    violated: np.ndarray
    ok: bool


def torque_check(arm: ArmModel, tau: ArrayLike, scale: float = 1.0) -> TorqueCheck:
    """Compare torques ``tau`` (..., n + 1) (N m, NaN = no sample) with ``scale * arm.torque_limits``.

    Examples
    --------
    >>> from redkin import powercube
    >>> c = torque_check(powercube(), [[0.0, 400.0, 0.0, 0.0], [0.0, 1.0, 2.0, 3.0]])
    >>> c.ok, c.violated[:, 1].tolist(), c.peak.tolist()
    (False, [True, False], [0.0, 400.0, 2.0, 3.0])
    """
    tau = np.asarray(tau, dtype=float)
    lim = np.asarray(arm.torque_limits, dtype=float) * float(scale)
    if tau.shape[-1:] != lim.shape:
        raise ValueError(f"tau must have shape (..., {lim.size}), got {tau.shape}")
    a = np.abs(tau)
    flat = a.reshape(-1, lim.size)
    fin = np.isfinite(flat)
    peak = np.where(fin.any(axis=0), np.max(np.where(fin, flat, -np.inf), axis=0, initial=-np.inf), np.nan)
    with np.errstate(invalid="ignore"):
        violated = np.nan_to_num(a, nan=0.0) > lim
        r = a / lim
    ratio = np.where(np.isnan(r).any(axis=-1), np.nan, np.max(np.nan_to_num(r, nan=0.0), axis=-1)) if r.size else \
        np.zeros(r.shape[:-1])
    return TorqueCheck(peak, ratio, violated, bool(not violated.any()))

"""The :class:`Trajectory` value: what :func:`redkin.planning.track` returns (paper §4).

A Trajectory holds the sampled joint trajectory of one IK branch: joint
angles, eps, finite-difference velocities and accelerations, validity with
reasons, the policy that chose eps and its parameters. It is immutable (its
arrays are read-only copies) and compares by value: arrays element by element
with NaN equal to NaN, the arm and the policy by value, the path by identity.
:meth:`Trajectory.report` and :meth:`Trajectory.summary` derive from it
(:mod:`redkin.planning.summary`).
"""
from __future__ import annotations

import contextlib
import copy
import csv
import functools
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .._io import atomic_file
from ..kinematics import forward, inverse
from . import summary as _summary
from .objectives import margins, min_margin
from .paths import Path
from .policies import DEFAULT_EPS_RATE, Policy
from .summary import SINGULAR_BOUND

__all__ = ["Trajectory", "SINGULAR_BOUND"]

_ARRAYS = ("t", "p", "q", "eps", "qd", "qdd", "ok", "status", "manipulability")


def _frozen(a):
    a = np.array(a, copy=True)
    a.flags.writeable = False
    return a


def _same(a, b):
    return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A joint trajectory tracking a Cartesian path on one IK branch (immutable, equal by value).

    Attributes (N samples)
    ----------------------
    t : (N,) s
        Sample times ``start, start + dt, ..., end``.
    p : (N, 3) m
        Path targets at ``t``.
    q : (N, 4) rad
        Joint angles, NaN where invalid; unwrapped along each valid run on
        joints without limits (so they may leave (-pi, pi]).
    eps : (N,) rad
        The redundant angle q2 + q3 + q4, continuous (unwrapped); NaN where invalid.
    qd, qdd : (N, 4) rad/s, rad/s^2
        ``np.gradient(q, t)`` and ``np.gradient(qd, t)`` on each valid run
        (central differences, one-sided at the ends); NaN where invalid.
    ok : (N,) bool
        Valid samples: eps is in the branch's feasible set and the IK succeeded.
    status : (N,) uint8
        :class:`redkin.inverse.Status` bits of the IK at the sample's eps (at an
        invalid sample: at the last valid eps before it, else the next valid one,
        else 0 rad; a :class:`~redkin.planning.policies.Constant` at its eps) —
        which joint or the reach failed.
    manipulability : (N,) m^3
        Eq. (45) at q; NaN where invalid.
    jumps : tuple of int
        Samples ``i`` (policies with a rate bound) where the step from ``i - 1``
        moved eps by more than ``eps_rate * dt`` plus one grid step, to stay
        feasible: eps was pinned to a boundary of the feasible set that moves
        faster (e.g. two joints at their limits at once), or the interval holding
        it vanished (the DP then takes the smallest step that reaches a feasible
        eps). q may move fast there; the continuity check lists these steps
        instead of testing them. Empty on the paper's paths with the preset and
        +-2.2 rad limits.
    arm : ArmModel
    path : Path
    policy : Policy
        The policy object that chose eps (``policy.name`` is what reports print).
    branch : (base, elbow)
    dt : float
        s.
    params : mapping
        What the report lists: ``eps_rate`` (rad/s, the rate bound of the
        continuity check: the policy's, else 1), ``grid_step`` (rad), ``smooth``
        (s), and what the policy reported (a Constant's ``eps``, ``drawn``, ``seed``).
    """

    t: np.ndarray
    p: np.ndarray
    q: np.ndarray
    eps: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    ok: np.ndarray
    status: np.ndarray
    manipulability: np.ndarray
    jumps: tuple
    arm: object
    path: Path
    policy: Policy
    branch: tuple
    dt: float
    params: Mapping = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.policy, Policy):
            raise TypeError(f"policy must be a redkin.planning.policies.Policy, got {self.policy!r}")
        for name in _ARRAYS:
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "jumps", tuple(int(i) for i in self.jumps))
        object.__setattr__(self, "branch", tuple(int(b) for b in self.branch))
        object.__setattr__(self, "dt", float(self.dt))
        object.__setattr__(self, "params", MappingProxyType(dict(self.params)))

    # -- value semantics ----------------------------------------------------------------------
    def __eq__(self, other):
        if not isinstance(other, Trajectory):
            return NotImplemented
        return (self.path is other.path and self.arm == other.arm and self.policy == other.policy
                and self.branch == other.branch and self.dt == other.dt and self.jumps == other.jumps
                and dict(self.params) == dict(other.params)
                and all(_same(getattr(self, k), getattr(other, k)) for k in _ARRAYS))

    def __hash__(self):
        return hash((id(self.path), self.arm, self.policy, self.branch, self.dt, self.t.size))

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self

    def __reduce__(self):
        values = [getattr(self, f.name) for f in fields(self)]
        return type(self), tuple(values[:-1]) + (dict(self.params),)

    # -- derived quantities -------------------------------------------------------------------
    @property
    def margin(self) -> np.ndarray:
        """Smallest normalised joint-limit margin over the limited joints, (N,); NaN if none/invalid."""
        return min_margin(margins(self.arm, self.q))

    def reasons(self) -> np.ndarray:
        """Text of every sample's status, (N,) of str."""
        return np.array([inverse.describe(s) for s in self.status], dtype=object)

    def step_bound(self, eps_rate=None) -> np.ndarray:
        """Continuity bound on max_j |dq_j| per step, (N-1,) rad; NaN where a sample is invalid.

        ``2 * max(||Ja^-1(q_i)||, ||Ja^-1(q_i+1)||) * sqrt(|dp|^2 + (eps_rate dt)^2)``
        with ``Ja = [J; 0 1 1 1]`` the Jacobian of (p, eps) (eq. 17 with eq. 33),
        ``dp`` the path step (its speed times dt) and ``eps_rate`` the allowed
        |d eps/dt| (default: the policy's rate bound, else 1 rad/s): the
        first-order step of q, doubled for the second-order terms. It depends
        on dt, the path's speed and the rate bound only, not on the eps chosen,
        so an eps that jumps (a random draw per sample) exceeds it. Infinite at
        a singularity of Ja (where eps is not a coordinate of the self-motion).
        """
        w = self.policy.eps_rate if eps_rate is None else eps_rate
        w = DEFAULT_EPS_RATE if w is None or not np.isfinite(w) else float(w)
        ok = self.ok[:-1] & self.ok[1:]
        q = np.where(self.ok[:, None], self.q, 0.0)
        Ja = np.concatenate([forward.jacobian(self.arm, q), np.broadcast_to([0.0, 1, 1, 1], (q.shape[0], 1, 4))], axis=1)
        s = np.linalg.svd(Ja, compute_uv=False)[:, -1]
        with np.errstate(divide="ignore"):
            inv = np.where(s > 0, 1.0 / s, np.inf)
        dx = np.concatenate([np.diff(self.p, axis=0), w * np.diff(self.t)[:, None]], axis=1)
        b = 2 * np.maximum(inv[:-1], inv[1:]) * np.linalg.norm(dx, axis=1)
        return np.where(ok, b, np.nan)

    # -- report -------------------------------------------------------------------------------
    def report(self) -> dict:
        """Validity, limits and smoothness, JSON-ready; see :func:`redkin.planning.summary.report`.

        Computed once per trajectory (it takes an SVD per sample); each call returns a fresh copy.
        """
        return copy.deepcopy(self._report)

    @functools.cached_property
    def _report(self) -> dict:
        return _summary.report(self)

    def summary(self) -> str:
        """The report as a text table; see :func:`redkin.planning.summary.summary`."""
        return _summary.summary(self, self._report)

    __str__ = summary

    def __repr__(self) -> str:
        return (f"Trajectory({self.path.name!r}, policy={self.policy.name!r}, branch={self.branch}, "
                f"samples={self.t.size}, dt={self.dt:g} s, valid={int(self.ok.sum())}/{self.ok.size})")

    def to_csv(self, file, velocities: bool = True) -> None:
        """Write ``t,q1..q4,eps[,qd1..qd4],ok`` (s, rad, rad/s) — what a controller reads.

        Invalid samples have ``ok = 0`` and ``nan`` angles. A file name is written under a
        temporary name and renamed when complete (:func:`redkin._io.atomic_file`): a failed
        or interrupted write never leaves a truncated file that a controller could run.
        """
        cols = [self.t[:, None], self.q, self.eps[:, None]] + ([self.qd] if velocities else [])
        A = np.concatenate(cols, axis=1)
        head = ["t", "q1", "q2", "q3", "q4", "eps"] + (["qd1", "qd2", "qd3", "qd4"] if velocities else []) + ["ok"]
        with (contextlib.nullcontext(file) if hasattr(file, "write") else atomic_file(file, "w", newline="")) as fh:
            w = csv.writer(fh)
            w.writerow(head)
            for row, k in zip(A, self.ok):
                w.writerow([repr(float(v)) if np.isfinite(v) else "nan" for v in row] + [int(k)])

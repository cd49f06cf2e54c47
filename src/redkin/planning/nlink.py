"""Tracking a Cartesian path with an n-link arm (n != 3): the n - 2 link angles phi chosen continuously.

For n = 3, :func:`redkin.planning.track` chooses eps on the exact feasible
intervals (the DP of :mod:`redkin.planning.dp`). For n >= 4 the feasible set of
every sample is (n-2)-dimensional, and :func:`track_n` solves the same policies
by a rate-limited local search, which keeps phi continuous by construction:

* first sample: the best feasible point of a grid of ``grid`` points per
  parameter on the (n-2)-torus (or ``start``'s own phi, or ``phi`` for "constant");
* every next sample: starting from the previous phi, ``rounds`` rounds of a
  pattern search over the ``3^(n-2)`` stencil ``phi + h {-1, 0, 1}^(n-2)``, with
  h shrinking by 3 each round from ``phi_rate * dt / 2``; the best feasible
  stencil point by the policy's objective is taken. Each coordinate moves at most
  ``phi_rate * dt`` per sample, so |dphi/dt| <= phi_rate (rad/s);
* where no stencil point is feasible the sample is invalid (status of the IK at
  the previous phi) and the search restarts from the grid at the next sample.

Policies: ``"manipulability"`` (eq. 45), ``"limits"`` (the smallest distance of a
joint to its limits, rad), ``"constant"`` (``phi`` held). The search is local
and greedy: it follows a ridge of the objective, not the global optimum of the
whole path (the DP of n = 3 does that for one parameter).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..kinematics import forward, nlink
from ..kinematics.inverse import branch_index, parse_branch, DEFAULT_BRANCH

__all__ = ["NLinkTrajectory", "track_n", "NLINK_POLICIES"]

NLINK_POLICIES = ("manipulability", "limits", "constant")


@dataclass(frozen=True, eq=False)
class NLinkTrajectory:
    """A joint trajectory of an n-link arm (N samples): ``t`` (N,) s, ``p`` (N, 3) m, ``q`` (N, 1 + n) rad,
    ``phi`` (N, n - 2) rad (continuous, unwrapped), ``ok`` (N,), ``status`` (N,) uint16, ``objective`` (N,),
    ``branch``, ``policy`` (name), ``dt`` s, ``phi_rate`` rad/s."""

    t: np.ndarray
    p: np.ndarray
    q: np.ndarray
    phi: np.ndarray
    ok: np.ndarray
    status: np.ndarray
    objective: np.ndarray
    branch: tuple
    policy: str
    dt: float
    phi_rate: float

    def max_phi_rate(self) -> float:
        """The largest |dphi/dt| between consecutive valid samples (rad/s)."""
        both = self.ok[1:] & self.ok[:-1]
        if not both.any():
            return 0.0
        return float(np.abs(np.diff(self.phi, axis=0)[both]).max() / self.dt)


def _objective(arm, name, q, ok):
    if name == "manipulability":
        v = forward.manipulability(arm, np.where(ok[..., None], q, 0.0))
    elif name == "limits":
        lo, hi = arm.limits[:, 0], arm.limits[:, 1]
        v = np.minimum(q - lo, hi - q).min(axis=-1)
    else:
        v = np.zeros(ok.shape)
    return np.where(ok, v, -np.inf)


def track_n(arm, path, dt=0.01, policy="manipulability", branch=None, *, duration=None, phi=None, start=None,
            phi_rate=1.0, grid=None, rounds=3):
    """Track ``path`` with an n-link arm; see the module docstring for how phi is chosen.

    Parameters
    ----------
    arm : ArmModel, n >= 4 links (n = 2 has no redundancy and is solved directly).
    path : Path or callable ``t -> (..., 3)`` (m), with ``duration`` (s) for a callable.
    dt : float
        Sample step (s).
    policy : {"manipulability", "limits", "constant"}
    branch : (base, elbow) or index, default (+1, +1).
    phi : (n - 2,) rad, for "constant" (and the start of the others, if given).
    start : (1 + n,) rad, optional: where the arm is; its link angles start the search.
    phi_rate : float
        rad/s: the largest speed of each link angle.
    grid : int
        Grid points per parameter of the first sample's search (default: about 4096 in all).

    Returns
    -------
    NLinkTrajectory

    >>> from redkin.models import ArmModel
    >>> from redkin.planning import paths
    >>> arm = ArmModel(0.3, (0.3, 0.3, 0.2, 0.15))
    >>> tr = track_n(arm, paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 1.0), dt=0.05)
    >>> bool(tr.ok.all()), tr.max_phi_rate() <= 1.0
    (True, True)
    """
    n = len(arm.links)
    if policy not in NLINK_POLICIES:
        raise ValueError(f"policy for an arm of {n} links must be one of {', '.join(NLINK_POLICIES)}, got {policy!r}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    if not (math.isfinite(phi_rate) and phi_rate > 0):
        raise ValueError(f"phi_rate must be positive (rad/s), got {phi_rate!r}")
    b = branch_index(DEFAULT_BRANCH if branch is None else branch)
    t0 = float(getattr(path, "start", 0.0))
    T = float(getattr(path, "duration", duration if duration is not None else float("nan")))
    if not math.isfinite(T):
        raise ValueError("duration (s) is needed for a plain callable path")
    t = t0 + dt * np.arange(int(math.floor(T / dt + 1e-9)) + 1)
    P = np.asarray(path(t), dtype=float).reshape(len(t), 3)
    d = n - 2
    if phi is not None:
        phi = np.asarray(phi, dtype=float).reshape(d)
    elif start is not None:
        phi = np.cumsum(np.asarray(start, dtype=float)[1:])[2:]
    elif policy == "constant":
        raise ValueError(f"policy 'constant' needs phi= ({d},) rad")
    G = grid or max(4, int(round(4096 ** (1 / d))))
    axis = -math.pi + 2 * math.pi * np.arange(G) / G
    full = np.stack(np.meshgrid(*([axis] * d), indexing="ij"), axis=-1).reshape(-1, d)
    stencil = np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=d)))
    N = len(t)
    Q = np.full((N, 1 + n), np.nan)
    PHI = np.full((N, d), np.nan)
    OK = np.zeros(N, bool)
    ST = np.zeros(N, np.uint16)
    OBJ = np.full(N, np.nan)
    cur = None if policy != "constant" else phi
    for i in range(N):
        if policy == "constant":
            cand = phi[None]
        elif cur is None:
            cand = full if phi is None or i > 0 else phi[None]
        else:
            cand = None
        if cand is not None:
            sol = nlink.ik_all_n(arm, P[i], cand, branch=b)
            v = _objective(arm, policy, sol.q, sol.ok)
            k = int(np.argmax(v))
            best = cand[k] if np.isfinite(v[k]) else None
            if best is not None and policy != "constant" and cur is None and cand is full:
                cur = best                                          # refine the grid point below
            elif best is not None:
                cur = best
        if cur is not None and policy != "constant":
            h = phi_rate * dt / 2
            base = PHI[i - 1] if i > 0 and OK[i - 1] else cur
            x = base
            for _ in range(rounds):
                cand = x + h * stencil
                cand = cand[np.all(np.abs(cand - base) <= phi_rate * dt + 1e-15, axis=-1)]
                sol = nlink.ik_all_n(arm, P[i], cand, branch=b)
                v = _objective(arm, policy, sol.q, sol.ok)
                k = int(np.argmax(v))
                if not np.isfinite(v[k]):
                    break
                x = cand[k]
                h /= 3
            cur = x
        sol = nlink.ik_all_n(arm, P[i], cur if cur is not None else np.zeros(d), branch=b)
        ST[i] = sol.status
        if bool(sol.ok):
            OK[i], Q[i], PHI[i] = True, sol.q, cur
            OBJ[i] = float(_objective(arm, policy, sol.q, sol.ok))
        elif policy != "constant":
            cur = None                                              # restart from the grid at the next sample
    return NLinkTrajectory(t, P, Q, PHI, OK, ST, OBJ, parse_branch(b), policy, float(dt), float(phi_rate))

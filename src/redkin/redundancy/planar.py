"""Redundant sets of n-link arms (eqs. 40-42): the feasible link angles phi = (phi_3, ..., phi_n) of one target.

* n = 3: :func:`redkin.redundancy.redundant_range`, the exact eps intervals.
* n = 4: :class:`RedundantRegion`, the 2-D feasible region of (phi_3, phi_4),
  exact along phi_3: for every slice phi_4 = const, the peeled target
  ``p'(phi_4)`` (the last link taken off, eq. 41) is a 3-link problem whose
  feasible phi_3 set changes only at closed-form candidate ends: the reach
  sinusoid, q2 / q3 / q4 at a limit (:func:`redkin.redundancy.ranges.candidate_ends`
  of the 3-link sub-arm, as in §3), and q5 = phi_4 - phi_3 at a limit; every
  arc between consecutive candidates is tested at its midpoint with the n-link
  IK. So a slice is exact (ends to rounding); the boundary curves of the region
  are the slice ends traced over phi_4, sampled at :attr:`RedundantRegion.phi4`
  (any other phi_4 is computed exactly on demand by :meth:`RedundantRegion.slice`).
  The area is the periodic rectangle rule over the slices, with its error
  estimated by comparing with every second slice (:meth:`RedundantRegion.area_error`).
* n >= 5: :class:`SampledSet`, a regular grid of ``resolution`` points per
  parameter (step 2 pi / resolution), each tested with the n-link IK.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._numeric import as_points, merge_arcs
from .._typing import ArrayLike, Branch
from ..kinematics import inverse, nlink
from ..kinematics.inverse import LIMIT_TOL
from ..models.arm import ArmModel
from .ranges import RedundantRange, candidate_ends, redundant_range

__all__ = ["RedundantRegion", "SampledSet", "redundant_set", "region_slices", "sampled_set", "nlink_redundancy_map"]

PI = math.pi
TAU = 2 * math.pi


def _sub_arm(arm):
    """The 3-link sub-arm of links 1..3 and joints q1..q4 (the first three links of an n-link arm)."""
    return ArmModel(arm.base_height, arm.links[:3], arm.limits[:4], name=arm.name + "[:3]")


def region_slices(arm: ArmModel, p: ArrayLike, phi4: ArrayLike, q1_hint: float | None = None) -> list:
    """The exact feasible phi_3 sets of a 4-link arm at each phi_4, per branch.

    Parameters
    ----------
    arm : ArmModel (4 links)
    p : array_like, (3,)
        Target (m).
    phi4 : array_like, (K,)
        Slice angles (rad).

    Returns
    -------
    list of K lists of 4 lists of (lo, hi)
        Per slice, per branch (:data:`redkin.kinematics.BRANCHES`), the closed
        intervals of phi_3 (rad), in the convention of :class:`redkin.RedundantRange`.
    """
    if len(arm.links) != 4:
        raise ValueError(f"region_slices needs an arm of 4 links, got {len(arm.links)}")
    p = as_points(p)
    phi4 = np.atleast_1d(np.asarray(phi4, dtype=float))
    K = phi4.size
    l5 = arm.links[3]
    z = p[2]
    if not arm.has_offsets:
        r = math.hypot(p[0], p[1])
        mb: tuple[float, ...] = (r, -r)
    else:                    # m = base sqrt(r^2 - d^2) - a of the target in O, per base (NaN inside |d|)
        pO = inverse.to_base(arm, p)
        mb, z = tuple(float(inverse.planar_target(arm, pO, b)[0]) for b in (1, -1)), float(pO[2])
    sub = _sub_arm(arm)
    lo5, hi5 = arm.limits[4] + np.array([-LIMIT_TOL, LIMIT_TOL])
    out = [[None] * 4 for _ in range(K)]
    for ib, b in enumerate((1.0, -1.0)):
        m = mb[ib] - l5 * np.cos(phi4)
        nz = (z - arm.base_height) - l5 * np.sin(phi4)
        P3 = np.stack([np.abs(m), np.zeros(K), nz + arm.base_height], axis=-1)
        c = candidate_ends(sub, np.ascontiguousarray(P3), False).reshape(K, -1)     # both signs of m': a superset
        extra = np.stack([phi4 - lo5, phi4 - hi5, phi4 - PI], axis=-1)             # q5 at a limit, q5 wraps
        c = np.concatenate([c, np.mod(extra + PI, TAU) - PI], axis=-1)
        c = np.sort(np.where(np.isfinite(c), c, np.inf), axis=-1)                 # NaN (none) last as inf
        cnt = np.isfinite(c).sum(axis=-1)
        C = c.shape[1]
        nxt = np.concatenate([c[:, 1:], np.full((K, 1), np.inf)], axis=-1)
        idx = np.arange(C)
        first = c[:, :1]
        hi = np.where(idx[None] < cnt[:, None] - 1, nxt, first + TAU)              # arc k: [c_k, c_{k+1}]
        lo = np.where(cnt[:, None] > 0, c, -PI)
        hi = np.where(cnt[:, None] > 0, hi, PI)
        valid_arc = (idx[None] < np.maximum(cnt, 1)[:, None])
        mid = 0.5 * (lo + hi)
        mid = np.where(valid_arc, mid, 0.0)
        phi = np.stack([mid, np.broadcast_to(phi4[:, None], mid.shape)], axis=-1)
        sol = nlink.ik_all_n(arm, p, phi, q1_hint)
        ok = sol.ok[..., 2 * ib: 2 * ib + 2]                                      # (K, C, 2) the elbows of base b
        for k in range(K):
            nk = max(int(cnt[k]), 1)
            lk, hk = lo[k, :nk].tolist(), hi[k, :nk].tolist()
            for e in range(2):
                fl = ok[k, :nk, e].tolist()
                if cnt[k] == 0:
                    lk, hk = [-PI], [PI]
                out[k][2 * ib + e] = merge_arcs(lk, hk, fl)
    return out


@dataclass(frozen=True, eq=False)
class RedundantRegion:
    """The feasible (phi_3, phi_4) region of a 4-link arm at one target, per branch (see the module docstring).

    Attributes
    ----------
    arm : ArmModel
    p : ndarray (3,)
        Target (m).
    phi4 : ndarray (K,)
        The slice angles (rad), ``-pi + 2 pi k / K``.
    slices : tuple
        ``slices[k][branch]``: the exact phi_3 intervals (rad) at ``phi4[k]``.
    q1_hint : float or None
    """

    arm: ArmModel
    p: np.ndarray
    phi4: np.ndarray
    slices: tuple
    q1_hint: float | None = None

    branches = inverse.BRANCHES

    def slice(self, phi4: float, branch: Branch) -> list:
        """The exact phi_3 intervals (rad) at any ``phi4`` (rad) for one branch (computed now)."""
        return region_slices(self.arm, self.p, [float(phi4)], self.q1_hint)[0][inverse.branch_index(branch)]

    def measures(self, branch: Branch) -> np.ndarray:
        """The length (rad) of every stored slice of one branch, (K,)."""
        k = inverse.branch_index(branch)
        return np.array([sum(hi - lo for lo, hi in s[k]) for s in self.slices])

    def area(self, branch: Branch) -> float:
        """The region's area (rad^2): the periodic rectangle rule over the K slices."""
        return float(self.measures(branch).sum() * TAU / len(self.slices))

    def area_error(self, branch: Branch) -> float:
        """An error estimate of :meth:`area` (rad^2): its difference to the rule on every second slice."""
        m = self.measures(branch)
        return float(abs(m.sum() * TAU / m.size - m[::2].sum() * TAU / m[::2].size))

    def boundary(self, branch: Branch) -> np.ndarray:
        """The slice ends as points (phi_3, phi_4) (rad), (M, 2), phi_3 wrapped to [-pi, pi): the boundary curves."""
        k = inverse.branch_index(branch)
        pts = [(e, f) for f, s in zip(self.phi4.tolist(), self.slices) for iv in s[k] if iv[1] - iv[0] < TAU
               for e in iv]
        a = np.array(pts, dtype=float).reshape(-1, 2)
        a[:, 0] = np.mod(a[:, 0] + PI, TAU) - PI
        return a

    def contains(self, phi3: ArrayLike, phi4: ArrayLike) -> np.ndarray:
        """Whether each (phi3, phi4) (rad) lies in the region, (..., 4), from the exact slice at each phi4."""
        phi3, phi4 = np.broadcast_arrays(np.asarray(phi3, float), np.asarray(phi4, float))
        u, inv = np.unique(phi4.ravel(), return_inverse=True)
        sl = region_slices(self.arm, self.p, u, self.q1_hint)
        out = np.zeros((phi3.size, 4), dtype=bool)
        e = phi3.ravel()
        order = np.argsort(inv, kind="stable")
        groups = np.split(order, np.cumsum(np.bincount(inv, minlength=len(sl)))[:-1])
        for s, sel in zip(sl, groups):
            for j in range(4):
                for lo, hi in s[j]:
                    out[sel, j] |= lo + np.mod(e[sel] - lo, TAU) <= hi
        return out.reshape(phi3.shape + (4,))

    @property
    def empty(self) -> bool:
        return not any(any(s) for s in self.slices)

    def __repr__(self):
        a = ", ".join(f"{self.area(b):.4f}" for b in range(4))
        return (f"RedundantRegion(p=[{', '.join(f'{v:.6g}' for v in self.p)}] m, {len(self.slices)} slices, "
                f"area per branch [{a}] rad^2)")


@dataclass(frozen=True, eq=False)
class SampledSet:
    """The feasible phi of an n-link arm at one target, sampled on a regular grid (n >= 4).

    ``mask[i_3, ..., i_n, branch]`` is the IK validity at ``phi_k = axis[i_k]``,
    ``axis = -pi + 2 pi i / resolution``; the resolution (step) is ``2 pi / resolution`` rad.
    """

    p: np.ndarray
    axis: np.ndarray
    mask: np.ndarray

    @property
    def resolution(self) -> float:
        """The grid step (rad)."""
        return TAU / self.axis.size

    def fraction(self) -> np.ndarray:
        """The feasible fraction of the (n-2)-torus per branch, (4,)."""
        return self.mask.reshape(-1, 4).mean(axis=0)

    def volume(self) -> np.ndarray:
        """The feasible volume (rad^(n-2)) per branch, (4,): fraction times (2 pi)^(n-2)."""
        return self.fraction() * TAU ** (self.mask.ndim - 1)

    def __repr__(self):
        return (f"SampledSet(p=[{', '.join(f'{v:.6g}' for v in self.p)}] m, {self.mask.ndim - 1} parameters, "
                f"step {math.degrees(self.resolution):.3g} deg, fraction per branch {np.round(self.fraction(), 4)})")


def sampled_set(arm: ArmModel, p: ArrayLike, resolution: int | None = None, q1_hint: float | None = None) -> SampledSet:
    """:class:`SampledSet` of an n-link arm: ``resolution`` points per parameter (default: about 2^20 in all)."""
    n = len(arm.links)
    if n < 3:
        raise ValueError("an arm of 2 links has no redundant parameter")
    R = resolution or max(8, int(round(2 ** (20 / (n - 2)))))
    if R > 4096 or R ** (n - 2) > 2 ** 24:
        raise ValueError(f"resolution {R} per parameter gives {R ** (n - 2)} samples; at most 2^24")
    axis = -PI + TAU * np.arange(R) / R
    grids = np.meshgrid(*([axis] * (n - 2)), indexing="ij")
    phi = np.stack(grids, axis=-1)
    sol = nlink.ik_all_n(arm, as_points(p), phi, q1_hint)
    return SampledSet(np.array(as_points(p), float), axis, sol.ok)


def redundant_set(arm: ArmModel, p: ArrayLike, q1_hint: float | None = None, slices: int = 720,
                  resolution: int | None = None) -> RedundantRange | RedundantRegion | SampledSet:
    """The feasible redundant parameters of one target (m): exact for n = 3 and n = 4, sampled for n >= 5.

    Returns a :class:`redkin.RedundantRange` (n = 3, eps = phi_3), a
    :class:`RedundantRegion` with ``slices`` exact phi_3-slices (n = 4), or a
    :class:`SampledSet` with ``resolution`` samples per parameter (n >= 5).

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> reg = redundant_set(ArmModel(0.3, (0.3, 0.3, 0.2, 0.15)), [0.5, 0.0, 0.4], slices=72)
    >>> round(reg.area((+1, -1)), 2), reg.area_error((+1, -1)) < 0.05      # rad^2, of (2 pi)^2 = 39.48
    (24.75, True)
    """
    n = len(arm.links)
    if n == 3:
        return redundant_range(arm, p, q1_hint)
    if n == 4:
        phi4 = -PI + TAU * np.arange(slices) / slices
        P = np.array(as_points(p), float)
        P.setflags(write=False)
        sl = region_slices(arm, P, phi4, q1_hint)
        phi4.setflags(write=False)
        return RedundantRegion(arm, P, phi4, tuple(tuple(tuple(b) for b in s) for s in sl),
                               None if q1_hint is None else float(q1_hint))
    if n >= 5:
        return sampled_set(arm, p, resolution, q1_hint)
    raise ValueError("an arm of 2 links has no redundant parameter: use ik_all")


def nlink_redundancy_map(arm: ArmModel, points: ArrayLike, resolution: int = 12,
                         q1_hint: ArrayLike | None = None) -> np.ndarray:
    """The sampled feasible fraction of the phi-torus of each target, per branch, ``points.shape[:-1] + (4,)``.

    ``resolution`` samples per parameter (a regular grid, step 2 pi / resolution).
    For n = 3 this samples the eps circle (the exact map is
    :func:`redkin.redundancy.redundancy_map`).

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> nlink_redundancy_map(ArmModel(0.3, (0.3, 0.3, 0.2, 0.15)), [0.5, 0.0, 0.4], resolution=8).round(3).tolist()
    [0.625, 0.625, 0.625, 0.625]
    """
    n = len(arm.links)
    if n < 3:
        raise ValueError("an arm of 2 links has no redundant parameter")
    P = as_points(points)
    axis = -PI + TAU * np.arange(resolution) / resolution
    phi = np.stack(np.meshgrid(*([axis] * (n - 2)), indexing="ij"), axis=-1).reshape(-1, n - 2)
    flat = P.reshape(-1, 3)
    out = np.empty((flat.shape[0], 4))
    step = max(1, 2 ** 20 // phi.shape[0])
    for s in range(0, flat.shape[0], step):
        blk = flat[s:s + step]
        sol = nlink.ik_all_n(arm, blk[:, None, :], phi[None], q1_hint)
        out[s:s + step] = sol.ok.mean(axis=-2)
    return out.reshape(P.shape[:-1] + (4,))

"""Per-candidate statistics of a design study, reduced chunk by chunk with an exact merge.

For one candidate arm and a chunk of targets, :func:`chunk_statistics` evaluates

* the feasible-eps measure of every target, ``mu(p)``: the largest over the four IK
  branches of :func:`redkin.redundancy.redundancy_map` (rad, in [0, 2 pi]): the eps
  freedom the arm keeps at p in its best posture family, within its joint limits;
* the best sampled manipulability ``w(p)``: the largest Yoshikawa manipulability
  (eq. 45, m^3) over ``eps_samples`` equally spaced eps in [-pi, pi) and the four
  branches where the IK is valid (``kinematics.ik_all``); a lower bound of the best
  manipulability over the feasible set, exact as the samples grow,

and keeps only a few numbers (:class:`ChunkStats`): counts, the exact sum of ``mu`` over
the reachable targets, and minima. Merging two chunks' statistics is exact and associative
(integer counts, minima, and an exact binary sum, :class:`ExactSum`), so the statistics of
a region do not depend on how it is chunked or in which order the chunks finish: a
distributed run equals the one-shot computation bit for bit.

:func:`finish` turns the merged statistics into a table row:

=====================  =====================================================================
``targets``            number of targets
``reachable``          share of targets with ``mu > 0`` (some branch and eps reach it)
``mean_measure``       mean of ``mu`` over the reachable targets (rad), the exact sum / count
``min_measure``        least ``mu`` over the reachable targets (rad)
``min_manipulability`` least ``w`` over the targets where some sampled eps is valid (m^3):
                       the worst case when eps is chosen well
``dead_share``         share of dead spots: targets with ``mu < dead_below`` (unreachable
                       ones included): no useful eps freedom
``dead_volume``        dead spots x the region's cell volume (m^3); NaN for point regions
=====================  =====================================================================

Values that do not exist (no reachable target) are NaN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..kinematics import forward, inverse
from ..redundancy import redundancy_map

__all__ = ["ExactSum", "ChunkStats", "chunk_statistics", "finish", "target_measures", "target_manipulability",
           "COLUMNS", "DEAD_BELOW", "EPS_SAMPLES", "MAX_CHUNK"]

#: Default dead-spot threshold (rad): a target with less eps freedom than 10 deg is a dead spot.
DEAD_BELOW = math.radians(10.0)
#: Default number of eps samples of the manipulability.
EPS_SAMPLES = 16
#: Largest chunk (targets) :func:`chunk_statistics` takes: keeps the exact sum's partial sums in float64 exact.
MAX_CHUNK = 1 << 24
_BLOCK = 1 << 17         # (target, eps) pairs per IK call of target_manipulability: about 34 MB of q

#: The statistics columns of :func:`finish`, with units.
COLUMNS = {"targets": "", "reachable": "share", "mean_measure": "rad", "min_measure": "rad",
           "min_manipulability": "m^3", "dead_share": "share", "dead_volume": "m^3"}


@dataclass(frozen=True)
class ExactSum:
    """The exact sum of float64 values, ``mantissa * 2**exponent`` (Python integers: no rounding).

    Adding two is exact, so any grouping of a set of values gives the same sum.

    >>> a = ExactSum.of(np.array([0.1, 0.2])); b = ExactSum.of(np.array([0.3]))
    >>> float(a + b) == float(ExactSum.of(np.array([0.1, 0.2, 0.3]))) == float(Fraction(0.1) + Fraction(0.2)
    ...                                                                     + Fraction(0.3))
    True
    """

    mantissa: int = 0
    exponent: int = 0

    @staticmethod
    def of(values) -> "ExactSum":
        """The exact sum of a float64 array (finite, at most :data:`MAX_CHUNK` values)."""
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.size > MAX_CHUNK:
            raise ValueError(f"ExactSum.of takes at most {MAX_CHUNK} values at once, got {v.size}")
        if v.size == 0:
            return ExactSum()
        m, e = np.frexp(v)                               # v = m 2^e, 0.5 <= |m| < 1 (m = 0 for 0)
        M = (m * 9007199254740992.0).astype(np.int64)    # m 2^53: an exact integer, |M| < 2^53
        E = e.astype(np.int64) - 53
        hi, lo = M >> 26, M & ((1 << 26) - 1)            # M = hi 2^26 + lo, |hi| < 2^27, 0 <= lo < 2^26
        keys, inv = np.unique(E, return_inverse=True)
        sh = np.bincount(inv.reshape(-1), weights=hi, minlength=keys.size)   # integer partial sums < 2^51:
        sl = np.bincount(inv.reshape(-1), weights=lo, minlength=keys.size)   # exact in float64
        base = int(keys[0])
        total = 0
        for k, a, b in zip(keys.tolist(), sh.tolist(), sl.tolist()):
            total += ((int(a) << 26) + int(b)) << (k - base)
        return ExactSum(total, base).normal()

    def normal(self) -> "ExactSum":
        """The same value with the mantissa odd (or 0): one representation per value."""
        if self.mantissa == 0:
            return ExactSum()
        tz = (self.mantissa & -self.mantissa).bit_length() - 1
        return ExactSum(self.mantissa >> tz, self.exponent + tz)

    def __add__(self, other):
        if not isinstance(other, ExactSum):
            return NotImplemented
        if self.mantissa == 0:
            return other
        if other.mantissa == 0:
            return self
        e = min(self.exponent, other.exponent)
        return ExactSum((self.mantissa << (self.exponent - e)) + (other.mantissa << (other.exponent - e)),
                        e).normal()

    def fraction(self) -> Fraction:
        return Fraction(self.mantissa) * Fraction(2) ** self.exponent

    def __float__(self):
        return float(self.fraction())                     # correctly rounded


@dataclass(frozen=True)
class ChunkStats:
    """The mergeable statistics of a set of targets for one candidate (see the module docstring).

    ``a + b`` merges two disjoint sets exactly; ``ChunkStats()`` is the empty set.
    """

    targets: int = 0
    reachable: int = 0
    dead: int = 0
    measure_sum: ExactSum = ExactSum()
    measure_min: float = math.inf
    sampled: int = 0
    manipulability_min: float = math.inf

    def __add__(self, other):
        if not isinstance(other, ChunkStats):
            return NotImplemented
        return ChunkStats(self.targets + other.targets, self.reachable + other.reachable, self.dead + other.dead,
                          self.measure_sum + other.measure_sum, min(self.measure_min, other.measure_min),
                          self.sampled + other.sampled, min(self.manipulability_min, other.manipulability_min))


def target_measures(arm, points) -> np.ndarray:
    """``mu(p)``: the largest feasible-eps measure over the four branches (rad), (N,).

    >>> from redkin import powercube
    >>> target_measures(powercube("lwa"), [[0.45, 0, 0.35], [0, 0, 2.0]]).round(4).tolist()
    [1.2573, 0.0]
    """
    return redundancy_map(arm, points).max(axis=-1)


def target_manipulability(arm, points, eps_samples=EPS_SAMPLES) -> np.ndarray:
    """``w(p)``: the best manipulability (m^3) over ``eps_samples`` eps and the branches; -inf if none valid, (N,).

    >>> from redkin import powercube
    >>> w = target_manipulability(powercube("lwa"), [[0.45, 0, 0.35], [0, 0, 2.0]], 8)
    >>> bool(w[0] > 0), float(w[1])
    (True, -inf)
    """
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    eps = np.linspace(-math.pi, math.pi, int(eps_samples), endpoint=False)
    out = np.empty(P.shape[0])
    step = max(1, _BLOCK // int(eps_samples))                      # bounded memory whatever the chunk
    for s in range(0, P.shape[0], step):
        sol = inverse.ik_all(arm, P[s:s + step, None, :], eps)    # q (n, K, 4 branches, 4), ok (n, K, 4)
        W = np.full(sol.ok.shape, -np.inf)
        W[sol.ok] = forward.manipulability(arm, sol.q[sol.ok])    # only the valid configurations
        out[s:s + step] = W.reshape(W.shape[0], -1).max(axis=1)
    return out


def chunk_statistics(arm, points, dead_below=DEAD_BELOW, eps_samples=EPS_SAMPLES) -> ChunkStats:
    """The :class:`ChunkStats` of ``points`` (N, 3) (m) for the arm ``arm``.

    Parameters
    ----------
    arm : ArmModel
    points : array_like, (N, 3)
        Targets (m), N <= :data:`MAX_CHUNK`.
    dead_below : float
        Dead-spot threshold on ``mu`` (rad).
    eps_samples : int
        eps samples of the manipulability.

    >>> from redkin import powercube
    >>> s = chunk_statistics(powercube("lwa"), [[0.45, 0, 0.35], [0, 0, 2.0]])
    >>> s.targets, s.reachable, s.dead, round(float(s.measure_sum), 4)
    (2, 1, 1, 1.2573)
    """
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    if P.shape[0] > MAX_CHUNK:
        raise ValueError(f"a chunk holds at most {MAX_CHUNK} targets, got {P.shape[0]}")
    mu = target_measures(arm, P)
    reach = mu > 0
    w = target_manipulability(arm, P, eps_samples)
    good = w > -np.inf
    return ChunkStats(int(P.shape[0]), int(reach.sum()), int((mu < dead_below).sum()), ExactSum.of(mu[reach]),
                      float(mu[reach].min()) if reach.any() else math.inf, int(good.sum()),
                      float(w[good].min()) if good.any() else math.inf)


def finish(stats: ChunkStats, cell_volume=None) -> dict:
    """The table row of merged statistics (keys :data:`COLUMNS`); ``cell_volume`` (m^3) or None.

    >>> finish(ChunkStats(4, 2, 3, ExactSum.of(np.array([1.0, 2.0])), 1.0, 2, 0.01), 1e-3)["mean_measure"]
    1.5
    """
    n, r = stats.targets, stats.reachable
    nan = math.nan
    return {"targets": n,
            "reachable": r / n if n else nan,
            "mean_measure": float(stats.measure_sum.fraction() / r) if r else nan,
            "min_measure": stats.measure_min if r else nan,
            "min_manipulability": stats.manipulability_min if stats.sampled else nan,
            "dead_share": stats.dead / n if n else nan,
            "dead_volume": stats.dead * cell_volume if cell_volume is not None else nan}

"""Per-candidate statistics of a design study, reduced chunk by chunk with an exact merge.

For one candidate arm of n pitch links and a chunk of targets, :func:`chunk_statistics` evaluates

* the redundancy measure of every target, ``mu(p)``: the measure of the feasible set of the
  n - 2 redundant angles in the target's best IK branch, within the joint limits, in
  rad^(n-2) (of the torus' (2 pi)^(n-2)):

  - n = 3: the exact feasible-eps length, the largest over the four branches of
    :func:`redkin.redundancy.redundancy_map` (rad, in [0, 2 pi]);
  - n != 3: sampled. The (n-2)-torus of the link angles phi = (phi_3, ..., phi_n)
    (:func:`redkin.kinematics.ik_all` with ``phi``) is sampled at a fixed set of
    ``N = phi_samples^(n-2)`` points (:data:`PHI_SAMPLES`: 24 for n = 4, N = 576, a
    15 deg spacing; 12 for n = 5, N = 1728; 8 for n >= 6): the R_(n-2) Kronecker sequence
    ``phi = -pi + 2 pi frac(0.5 + t alpha)``, t = 0..N-1 (:func:`phi_points`), which fills
    the torus as evenly as a product grid but has no lattice direction (a product grid
    aliases the diagonal limits of q5 = phi_4 - phi_3 ...: its error does not shrink
    steadily with the spacing; docs/study.md). Every point is tested with the compiled
    n-link IK kernel; ``mu`` is the largest count of valid points over the branches times
    ``(2 pi)^(n-2) / N``. For n = 2 (no redundant angle) ``mu`` is 1 where the target is
    reachable (a point's measure);

* the share ``mu / (2 pi)^(n-2)`` in [0, 1]: the same freedom normalised, the only one
  comparable across link counts (rad and rad^2 are not);
* the best sampled manipulability ``w(p)``: the largest Yoshikawa manipulability
  (eq. 45, m^3) over sampled redundant angles and the four branches where the IK is valid:
  for n = 3 ``eps_samples`` equally spaced eps in [-pi, pi) (``kinematics.ik_all``); for
  n != 3 the same phi samples as the measure (one IK call for both); a lower bound of the best
  manipulability over the feasible set, exact as the samples grow,

and keeps only a few numbers (:class:`ChunkStats`): counts, the exact sum of ``mu`` over
the reachable targets, and minima. Merging two chunks' statistics is exact and associative
(integer counts, minima, and an exact binary sum, :class:`ExactSum`), so the statistics of
a region do not depend on how it is chunked or in which order the chunks finish: a
distributed run equals the one-shot computation bit for bit.

One algorithm serves every n (:class:`Sampling`, made from the arm: the sample set of its n - 2
redundant angles, and whether its measure is exact): one IK call at the samples gives the counts
and ``w``; only the paper's arm takes ``mu`` from its exact eps sets instead of the counts.

:func:`finish` turns the merged statistics into a table row:

=====================  =====================================================================
``targets``            number of targets
``reachable``          share of targets with ``mu > 0`` (some branch and angles reach it)
``mean_measure``       mean of ``mu`` over the reachable targets (rad^(n-2)), the exact sum / count
``min_measure``        least ``mu`` over the reachable targets (rad^(n-2))
``mean_share``         ``mean_measure / (2 pi)^(n-2)`` (share of the torus): compare across n
``min_share``          ``min_measure / (2 pi)^(n-2)`` (share)
``min_manipulability`` least ``w`` over the targets where some sampled angle is valid (m^3):
                       the worst case when the redundant angles are chosen well
``dead_share``         share of dead spots: targets with a share below ``dead_below / (2 pi)``
                       (for n = 3: ``mu < dead_below``, unreachable ones included): no useful
                       redundant freedom
``dead_volume``        dead spots x the region's cell volume (m^3); NaN for point regions
=====================  =====================================================================

Values that do not exist (no reachable target) are NaN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .._typing import ArrayLike, FloatArray
from ..kinematics import forward, inverse
from ..models.arm import ArmModel
from ..redundancy import redundancy_map

__all__ = ["ExactSum", "ChunkStats", "Sampling", "chunk_statistics", "finish", "target_measures", "target_manipulability",
           "sampled_measures", "phi_samples_for", "phi_points", "kronecker_alpha", "COLUMNS", "DEAD_BELOW", "EPS_SAMPLES", "PHI_SAMPLES",
           "MAX_CHUNK"]

TAU = 2 * math.pi

#: Default dead-spot threshold (rad): a target with less eps freedom than 10 deg is a dead spot.
DEAD_BELOW = math.radians(10.0)
#: Default number of eps samples of the manipulability.
EPS_SAMPLES = 16
#: Default samples per redundant angle of the phi grid for n != 3 links, by n (n >= 6: 8; n = 2: one point).
PHI_SAMPLES = {2: 1, 4: 24, 5: 12}
#: Largest chunk (targets) :func:`chunk_statistics` takes: keeps the exact sum's partial sums in float64 exact.
MAX_CHUNK = 1 << 24
_BLOCK = 1 << 17         # (target, eps) pairs per IK call of target_manipulability: about 34 MB of q

#: The statistics columns of :func:`finish`, with units.
#: The measure columns are in rad^(n-2) (rad for the paper's n = 3; :meth:`StudyResult.units` says which).
COLUMNS = {"targets": "", "reachable": "share", "mean_measure": "rad", "min_measure": "rad",
           "mean_share": "share", "min_share": "share",
           "min_manipulability": "m^3", "dead_share": "share", "dead_volume": "m^3"}


def phi_samples_for(n: int, phi_samples: int | None = None) -> int:
    """Samples per redundant angle of an arm of ``n`` links (``phi_samples`` or :data:`PHI_SAMPLES`); 0 for n = 3.

    Examples
    --------
    >>> phi_samples_for(4), phi_samples_for(5), phi_samples_for(7), phi_samples_for(4, 10), phi_samples_for(3)
    (24, 12, 8, 10, 0)
    """
    if n == 3:
        return 0
    if n == 2:
        return 1
    return int(phi_samples) if phi_samples is not None else PHI_SAMPLES.get(n, 8)


@dataclass(frozen=True)
class ExactSum:
    """The exact sum of float64 values, ``mantissa * 2**exponent`` (Python integers: no rounding).

    Adding two is exact, so any grouping of a set of values gives the same sum.

    Examples
    --------
    >>> a = ExactSum.of(np.array([0.1, 0.2])); b = ExactSum.of(np.array([0.3]))
    >>> float(a + b) == float(ExactSum.of(np.array([0.1, 0.2, 0.3]))) == float(Fraction(0.1) + Fraction(0.2)
    ...                                                                     + Fraction(0.3))
    True
    """

    mantissa: int = 0
    exponent: int = 0

    @staticmethod
    def of(values: FloatArray) -> "ExactSum":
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


def kronecker_alpha(d) -> np.ndarray:
    """The steps of the R_d Kronecker sequence on the d-torus (Roberts 2018), ``1 / g^k``, k = 1..d, (d,).

    ``g`` is the real root > 1 of ``g^(d+1) = g + 1`` (the golden ratio for d = 1): the
    sequence ``frac(0.5 + t alpha)`` fills the torus evenly with no lattice direction, so a
    boundary along a diagonal (a limit on q_{k+1} = phi_k - phi_{k-1}) is not aliased.

    Examples
    --------
    >>> kronecker_alpha(1).round(6).tolist()
    [0.618034]
    """
    g = 2.0
    for _ in range(64):
        g = (1.0 + g) ** (1.0 / (d + 1))
    return np.array([g ** -(k + 1) for k in range(d)])


def phi_points(n, R) -> np.ndarray:
    """The fixed sample set of the redundant angles of an n-link arm: ``R^(n-2)`` points (rad), (R^(n-2), n - 2).

    Point t is ``phi = -pi + 2 pi frac(0.5 + t alpha)`` with :func:`kronecker_alpha` (n - 2).

    Examples
    --------
    >>> phi_points(4, 2).round(3).tolist()
    [[0.0, 0.0], [-1.54, -2.703], [-3.08, 0.878], [1.663, -1.825]]
    """
    d = n - 2
    if d <= 0:
        return np.zeros((1, 0))
    t = np.arange(R ** d, dtype=float)[:, None]
    return -math.pi + TAU * np.mod(0.5 + t * kronecker_alpha(d), 1.0)


@dataclass(frozen=True, eq=False)
class Sampling:
    """How the statistics see the redundant angles of one arm: the only place they depend on n.

    One algorithm serves every n: one IK call of the arm at the fixed samples ``phi`` of its
    n - 2 redundant angles gives, per target, the valid-sample count of the best branch and the
    best manipulability ``w``; the measure ``mu`` is that count times ``cell``, or, where the
    redundancy layer has the exact feasible set (``exact``: the paper's d = 1, eps intervals of
    :func:`redkin.redundancy.redundancy_map`), that exact measure.

    Attributes
    ----------
    d : int
        n - 2, the number of redundant angles.
    phi : ndarray, (K, d), read-only
        rad; the samples: ``eps_samples`` equally spaced eps in [-pi, pi) for d = 1,
        the :func:`phi_points` of :func:`phi_samples_for` per angle otherwise (one point for d = 0).
    cell : float
        rad^d, the measure one sample stands for (1 for d = 0: a point's measure).
    exact : bool
        ``mu`` is the exact measure rather than ``count * cell``.

    Examples
    --------
    >>> from redkin import powercube
    >>> s = Sampling.of(powercube("lwa"), eps_samples=8)
    >>> s.d, s.phi.shape, s.exact, s == Sampling.of(powercube(), eps_samples=8)
    (1, (8, 1), True, True)
    """

    d: int
    phi: np.ndarray
    cell: float
    exact: bool

    def __eq__(self, other):
        if not isinstance(other, Sampling):
            return NotImplemented
        return (self.d, self.cell, self.exact) == (other.d, other.cell, other.exact) and \
            np.array_equal(self.phi, other.phi)

    def __hash__(self):
        return hash((self.d, self.phi.shape, self.cell, self.exact))

    @staticmethod
    def of(arm, eps_samples=EPS_SAMPLES, phi_samples=None) -> "Sampling":
        """The sampling of ``arm`` (``eps_samples`` for d = 1, ``phi_samples`` per angle otherwise)."""
        n = arm.n_links
        if n == 3:                                        # the exact eps intervals: a kernel, not a second pipeline
            K = int(eps_samples)
            if K < 1:
                raise ValueError(f"eps_samples must be >= 1, got {eps_samples!r}")
            phi, cell, exact = np.linspace(-math.pi, math.pi, K, endpoint=False)[:, None], TAU / K, True
        else:
            R = phi_samples_for(n, phi_samples)
            if R < 1:
                raise ValueError(f"phi_samples must be >= 1, got {phi_samples!r}")
            phi, cell, exact = phi_points(n, R), _cell(n, R), False
        phi.setflags(write=False)
        return Sampling(n - 2, phi, cell, exact)

    def scan(self, arm, points, manipulability=True):
        """``(count, w)``, each (N,): the valid samples of the best branch and the best manipulability (m^3).

        ``w`` is -inf where no sample is valid (None if ``manipulability`` is False).
        """
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        count = np.empty(P.shape[0], dtype=np.int64)
        w = np.empty(P.shape[0]) if manipulability else None
        step = max(1, _BLOCK // self.phi.shape[0])                  # bounded memory whatever the chunk
        for s in range(0, P.shape[0], step):
            sol = inverse.ik_all(arm, P[s:s + step, None, :], phi=self.phi[None])   # q (m, K, 4, 1 + n), ok (m, K, 4)
            count[s:s + step] = sol.ok.sum(axis=1).max(axis=-1)
            if manipulability:
                W = np.full(sol.ok.shape, -np.inf)
                W[sol.ok] = forward.manipulability(arm, sol.q[sol.ok])    # only the valid configurations
                w[s:s + step] = W.reshape(W.shape[0], -1).max(axis=1)
        return count, w

    def measure(self, arm, points, count) -> np.ndarray:
        """``mu`` (N,) rad^d of ``points`` (N, 3) m with their ``count`` (:meth:`scan`)."""
        return redundancy_map(arm, points).max(axis=-1) if self.exact else count * self.cell

    def dead(self, mu, count, dead_below) -> np.ndarray:
        """(N,) bool: the dead spots, a share ``mu / (2 pi)^d`` below ``dead_below / (2 pi)`` (``dead_below`` rad).

        Tested in the measure's own terms: the exact eps length against ``dead_below`` (d = 1), the
        sampled share ``count / K`` against ``dead_below / (2 pi)`` (10 deg is 1/36 of a turn: a
        sample count can sit on the threshold exactly, so the form of the test is kept).
        """
        return mu < dead_below if self.exact else count / self.phi.shape[0] < dead_below / TAU


def sampled_measures(arm, points, phi_samples=None, manipulability=True):
    """n != 3 links: the valid-point count ``c`` of the best branch on the phi samples and ``w`` (m^3), each (N,).

    The sample set has ``R^(n-2)`` points, ``R = phi_samples_for(n, phi_samples)``
    (:func:`phi_points`; module docstring); ``mu = c (2 pi / R)^(n-2)``, share ``c / R^(n-2)``.
    ``w`` is -inf where no sample is valid (None if ``manipulability`` is False).
    (:meth:`Sampling.scan` of the arm's sampling; for n = 3 the measure is exact: :func:`target_measures`.)

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> from redkin.analysis.candidates import preset_limits
    >>> arm = ArmModel(0.3, (0.3, 0.25, 0.15, 0.1), preset_limits("lwa", 4))
    >>> c, w = sampled_measures(arm, [[0.45, 0, 0.35], [0, 0, 2.0]], 8)
    >>> c.tolist(), bool(w[0] > 0), float(w[1])
    ([10, 0], True, -inf)
    """
    sampling = Sampling.of(arm, phi_samples=phi_samples)
    if sampling.exact:
        raise ValueError("sampled_measures is for n != 3 links; n = 3 has the exact measure (target_measures)")
    return sampling.scan(arm, points, manipulability)


def _cell(n, R):
    return (TAU / R) ** (n - 2) if n > 2 else 1.0


def target_measures(arm, points, phi_samples=None) -> np.ndarray:
    """``mu(p)``: the redundancy measure of each target (rad^(n-2)), (N,) (module docstring).

    n = 3: the largest exact feasible-eps measure over the four branches (rad);
    n != 3: sampled on the phi grid of ``phi_samples`` per angle (:class:`Sampling`).

    Examples
    --------
    >>> from redkin import powercube
    >>> target_measures(powercube("lwa"), [[0.45, 0, 0.35], [0, 0, 2.0]]).round(4).tolist()
    [1.2573, 0.0]
    """
    sampling = Sampling.of(arm, phi_samples=phi_samples)
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    count = None if sampling.exact else sampling.scan(arm, P, manipulability=False)[0]
    return sampling.measure(arm, P, count)


def target_manipulability(arm, points, eps_samples=EPS_SAMPLES, phi_samples=None) -> np.ndarray:
    """``w(p)``: the best manipulability (m^3) over sampled redundant angles and the branches; -inf if none valid.

    n = 3: ``eps_samples`` eps; n != 3: the phi grid of ``phi_samples`` per angle (:class:`Sampling`). Shape (N,).

    Examples
    --------
    >>> from redkin import powercube
    >>> w = target_manipulability(powercube("lwa"), [[0.45, 0, 0.35], [0, 0, 2.0]], 8)
    >>> bool(w[0] > 0), float(w[1])
    (True, -inf)
    """
    return Sampling.of(arm, eps_samples, phi_samples).scan(arm, points)[1]


def chunk_statistics(arm: ArmModel, points: ArrayLike, dead_below: float = DEAD_BELOW, eps_samples: int = EPS_SAMPLES,
                     phi_samples: int | None = None) -> ChunkStats:
    """The :class:`ChunkStats` of ``points`` (N, 3) (m) for the arm ``arm``.

    Parameters
    ----------
    arm : ArmModel
        Any number n >= 2 of links.
    points : array_like, (N, 3)
        Targets (m), N <= :data:`MAX_CHUNK`.
    dead_below : float
        Dead-spot threshold (rad): a target whose share is below ``dead_below / (2 pi)`` is dead
        (for n = 3: ``mu < dead_below``).
    eps_samples : int
        eps samples of the manipulability (n = 3).
    phi_samples : int, optional
        Samples per redundant angle for n != 3 (default :data:`PHI_SAMPLES`).

    Examples
    --------
    >>> from redkin import powercube
    >>> s = chunk_statistics(powercube("lwa"), [[0.45, 0, 0.35], [0, 0, 2.0]])
    >>> s.targets, s.reachable, s.dead, round(float(s.measure_sum), 4)
    (2, 1, 1, 1.2573)
    """
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    if P.shape[0] > MAX_CHUNK:
        raise ValueError(f"a chunk holds at most {MAX_CHUNK} targets, got {P.shape[0]}")
    sampling = Sampling.of(arm, eps_samples, phi_samples)
    count, w = sampling.scan(arm, P)
    mu = sampling.measure(arm, P, count)
    dead = sampling.dead(mu, count, dead_below)
    reach = mu > 0
    good = w > -np.inf
    return ChunkStats(int(P.shape[0]), int(reach.sum()), int(dead.sum()), ExactSum.of(mu[reach]),
                      float(mu[reach].min()) if reach.any() else math.inf, int(good.sum()),
                      float(w[good].min()) if good.any() else math.inf)


def finish(stats: ChunkStats, cell_volume: float | None = None, dims: int = 1) -> dict:
    """The table row of merged statistics (keys :data:`COLUMNS`); ``cell_volume`` (m^3) or None.

    ``dims`` is the number n - 2 of redundant angles: the shares are the measures over (2 pi)^dims.

    Examples
    --------
    >>> finish(ChunkStats(4, 2, 3, ExactSum.of(np.array([1.0, 2.0])), 1.0, 2, 0.01), 1e-3)["mean_measure"]
    1.5
    """
    n, r = stats.targets, stats.reachable
    nan = math.nan
    full = TAU ** dims
    mean = float(stats.measure_sum.fraction() / r) if r else nan
    least = stats.measure_min if r else nan
    return {"targets": n,
            "reachable": r / n if n else nan,
            "mean_measure": mean,
            "min_measure": least,
            "mean_share": mean / full,
            "min_share": least / full,
            "min_manipulability": stats.manipulability_min if stats.sampled else nan,
            "dead_share": stats.dead / n if n else nan,
            "dead_volume": stats.dead * cell_volume if cell_volume is not None else nan}

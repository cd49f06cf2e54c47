"""The feasible eps set of one IK branch along sampled end points, and the eps grid on it (paper §3-4).

Every policy chooses eps inside the exact feasible set of its branch at each
sample, computed by :func:`redkin.redundancy.redundant_ranges`. Here that set is
held as padded arrays (:class:`FeasibleSets`) so that the policies, the
per-sample optimum and the dynamic programme work on all samples at once:

* :func:`feasible_sets` — the intervals of every sample, ``(N, I, 2)`` rad,
  optionally cut to an ``eps_range``; :func:`feasible_sets_all` for the four
  branches at once; :func:`intersect_sets` per sample; :func:`combine` every
  constraint of a track call at once, with the samples each one emptied
  (:func:`rate_reachable` the eps-rate bound's);
* :func:`eps_grid`, :func:`on_grid` — a circular eps grid projected onto them,
  with an objective evaluated at every cell by one batched IK per block;
* :func:`evaluate` — an objective at given (point, eps) pairs;
* :func:`window`, :func:`edge_distance` — where a value sits in its interval;
* :func:`draw` — a uniform random eps per sample.

Intervals follow :mod:`redkin._numeric.intervals`: closed ``(lo, hi)`` with
``lo`` in (-pi, pi], ``hi <= lo + 2 pi``; values are projected onto them
shrunk by :data:`redkin._numeric.intervals.EDGE`.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable, NamedTuple, Protocol, Sequence

import numpy as np

from .. import redundancy
from .._numeric import TAU, project, wrap
from .._numeric.intervals import EDGE, arc, contains, intersect, union
from .._typing import ArrayLike, BoolArray, Branch, FloatArray
from ..kinematics import inverse

if TYPE_CHECKING:
    from ..models.arm import ArmModel

__all__ = ["FeasibleSets", "FeasibleSet", "feasible_sets", "feasible_sets_all", "pack", "intersect_sets", "eps_grid", "evaluate",
           "on_grid", "window", "edge_distance", "draw", "CHUNK", "combine", "rate_reachable", "range_cut", "CUT_ORDER",
           "HARD_CUTS"]

#: The kinds of constraint :func:`combine` cuts in, in this order (a sample's set emptied by a cut is blamed on
#: the first kind that emptied it, the earlier ones met): reach and joint limits (``limits``), ``eps_range``, the
#: arm itself and the floor (``self_collision``), the scene by ``margin`` (``obstacles``), eq. (47)'s torque
#: bound (``torque``), the coupled policies' ``limit_margin`` and the eps-rate bound (``eps_rate``).
CUT_ORDER = ("limits", "eps_range", "self_collision", "obstacles", "torque", "limit_margin", "eps_rate")
#: The kinds :func:`combine` never gives up (a sample they empty has no eps: it is invalid); the others are kept
#: where they would empty a sample's set, and that sample is listed (the trajectory's flags then show the break).
HARD_CUTS = ("eps_range",)

#: Default eps grid step (rad) of the bracketing in :func:`redkin.planning.best_eps`, the DP and the grids: 0.5 deg.
DEFAULT_GRID_STEP = math.radians(0.5)

#: Targets per block of :func:`on_grid` (bounds memory on long paths).
CHUNK = 512


class FeasibleSets(NamedTuple):
    """The feasible eps set of one branch at N samples.

    Attributes
    ----------
    intervals : ndarray, (N, I, 2)
        rad; the ``(lo, hi)`` intervals of each sample, NaN-padded to the
        largest count I (I >= 1).
    counts : ndarray of int, (N,)
        How many intervals each sample has (0: no feasible eps).
    """

    intervals: np.ndarray
    counts: np.ndarray

    @property
    def d(self) -> int:
        """Redundant parameters per sample (the protocol the policies consume, :class:`FeasibleSet`): eps alone."""
        return 1

    def nearest(self, eps: ArrayLike) -> np.ndarray:
        """The feasible eps nearest to ``eps`` (N,) (rad) at each sample, in eps's unwrapping; NaN where empty.

        The intervals are shrunk by ``EDGE`` first, so the value is safely inside.
        ``eps`` may also be phi (N, 1) (the shape every n shares); the result has its shape.

        Examples
        --------
        >>> fs = FeasibleSets(np.array([[[0.0, 1.0]], [[np.nan, np.nan]]]), np.array([1, 0]))
        >>> fs.nearest([2.0, 0.0]).round(6).tolist()
        [1.0, nan]
        """
        a = np.asarray(eps, dtype=float)
        column = a.ndim == 2
        e = np.broadcast_to(a[:, 0] if column else a, self.counts.shape)
        out = project(e[:, None], self.intervals)[0][:, 0]
        return out[:, None] if column else out

    def contains(self, eps: ArrayLike) -> np.ndarray:
        """Whether ``eps`` (N,) or (N, 1) (rad, any turn) is in each sample's closed set, (N,) bool.

        Examples
        --------
        >>> fs = FeasibleSets(np.array([[[0.0, 1.0]], [[np.nan, np.nan]]]), np.array([1, 0]))
        >>> fs.contains([0.5 + 2 * np.pi, 0.0]).tolist()
        [True, False]
        """
        a = np.asarray(eps, dtype=float)
        e = np.broadcast_to(a[:, 0] if a.ndim == 2 else a, self.counts.shape)
        return contains(e, self.intervals) & np.isfinite(e)

    def grid(self, i: int, step: float | None = None) -> np.ndarray:
        """The points (K, 1) (rad) of the eps grid (:func:`eps_grid`, default 0.5 deg) in sample ``i``'s set."""
        g = eps_grid(DEFAULT_GRID_STEP if step is None else step)
        return g[contains(g, np.broadcast_to(self.intervals[i], (g.size,) + self.intervals.shape[1:]))][:, None]

    def nonempty(self) -> np.ndarray:
        """(N,) bool: whether each sample has some feasible eps (an interval, a single point included)."""
        return self.counts > 0

    def row(self, i: int) -> list:
        """The intervals ``[(lo, hi), ...]`` (rad) of sample ``i``."""
        return [tuple(v) for v in self.intervals[i, :self.counts[i]].tolist()]

    def measure(self) -> np.ndarray:
        """Total length (rad) of each sample's set, (N,)."""
        return np.nansum(self.intervals[..., 1] - self.intervals[..., 0], axis=1)


class FeasibleSet(Protocol):
    """What every policy may ask of the feasible set of the redundant parameters phi (N, d) along a path.

    d = n - 2: :class:`FeasibleSets` (n = 3, d = 1: phi is eps, exact intervals) and
    :class:`redkin.planning.search.PhiSets` (n >= 4: the IK of the branch at phi, by points)
    implement it, so that a user's policy runs for every n.
    """

    d: int

    def contains(self, phi: FloatArray) -> np.ndarray:
        """(N,) bool: whether phi (N, d) (rad) is feasible at each sample."""

    def nearest(self, phi: FloatArray) -> np.ndarray:
        """(N, d) rad: the feasible phi nearest to phi (N, d) at each sample (NaN where the set is empty)."""

    def measure(self) -> np.ndarray:
        """(N,): the size of each sample's set (rad^d)."""

    def nonempty(self) -> np.ndarray:
        """(N,) bool: whether each sample has some feasible phi."""

    def grid(self, i: int) -> np.ndarray:
        """(K, d) rad: the feasible points of a grid of the d-torus at sample ``i``."""


def pack(ivs: Sequence[Sequence[tuple[float, float]]]) -> FeasibleSets:
    """FeasibleSets from a list (one entry per sample) of interval lists.

    Examples
    --------
    >>> pack([[(0.0, 1.0)], []]).counts.tolist()
    [1, 0]
    """
    n = np.array([len(iv) for iv in ivs], dtype=int)
    out = np.full((len(ivs), max(1, n.max(initial=0)), 2), np.nan)
    for i, v in enumerate(ivs):
        if v:
            out[i, :len(v)] = v
    return FeasibleSets(out, n)


def intersect_sets(a: FeasibleSets, b: FeasibleSets, fallback: bool = False) -> FeasibleSets:
    """The intersection of two FeasibleSets sample by sample (:func:`redkin._numeric.intervals.intersect`).

    ``fallback=True``: where the intersection is empty, ``a``'s set (``b`` is a
    preference, e.g. a margin off the limits, given up where it cannot be met).

    Examples
    --------
    >>> a = pack([[(0.0, 1.0)], [(0.0, 1.0)]])
    >>> intersect_sets(a, pack([[(0.5, 2.0)], [(2.0, 3.0)]]), fallback=True).intervals.tolist()
    [[[0.5, 1.0]], [[0.0, 1.0]]]
    """
    out = []
    for i in range(a.counts.size):
        x = intersect(a.row(i), b.row(i))
        out.append(x if x or not fallback else a.row(i))
    return pack(out)


def range_cut(feasible: FeasibleSets, eps_range: tuple[float, float] | None) -> FeasibleSets:
    """``feasible`` cut to ``eps_range`` (lo, hi) rad (mod 2 pi); itself when ``eps_range`` is None.

    Examples
    --------
    >>> range_cut(pack([[(0.0, 1.0)], [(2.0, 3.0)]]), (0.5, 2.5)).intervals.tolist()
    [[[0.5, 1.0]], [[2.0, 2.5]]]
    """
    if eps_range is None:
        return feasible
    cut = arc(*eps_range)
    return pack([intersect(feasible.row(i), cut) for i in range(feasible.counts.size)])


def rate_reachable(feasible: FeasibleSets, t: FloatArray, rate: float | None) -> np.ndarray:
    """The samples (N,) bool whose set no eps of the previous sample's reachable set reaches within ``rate``.

    Forward reachability: ``R_0 = S_0``, ``R_i = S_i`` intersected with ``R_{i-1}``
    widened by ``rate * (t_i - t_{i-1})`` on both sides; where that is empty (a
    sample with a non-empty set, after one with a non-empty ``R``) the eps-rate
    bound cannot be met there by any eps path, and ``R_i = S_i`` (the search starts
    again). ``t`` (N,) s (the policy's time), ``rate`` rad/s (None or inf: no bound).

    Examples
    --------
    >>> fs = pack([[(0.0, 0.1)], [(0.15, 0.3)], [(1.0, 1.2)]])
    >>> rate_reachable(fs, np.array([0.0, 0.1, 0.2]), 1.0).tolist()   # 0.1 -> 0.15 ok, 0.3 -> 1.0 not
    [False, False, True]
    """
    N = feasible.counts.size
    out = np.zeros(N, dtype=bool)
    if rate is None or not math.isfinite(rate):
        return out
    reach: list = []
    for i in range(N):
        rows = feasible.row(i)
        if i and reach and rows:
            r = rate * float(t[i] - t[i - 1])
            wide = union([arc(lo - r, hi + r) for lo, hi in reach])
            x = intersect(rows, wide)
            out[i] = not x
            reach = x if x else rows
        else:
            reach = rows
    return out


def combine(base: FeasibleSets, cuts: Sequence[tuple[str, FeasibleSets | None]], t: FloatArray | None = None,
            rate: float | None = None) -> tuple:
    """Every constraint intersected per sample, and the samples each kind emptied: ``(sets, emptied)``.

    Parameters
    ----------
    base : FeasibleSets
        The branch's exact sets within the joint limits (reach included).
    cuts : sequence of (kind, FeasibleSets or None)
        The further constraints as sets, in :data:`CUT_ORDER` (None: not asked for).
    t, rate : ndarray (N,) s and float rad/s, optional
        The eps-rate bound, checked last (:func:`rate_reachable`).

    Returns
    -------
    sets : FeasibleSets
        The intersection. Where a cut of :data:`HARD_CUTS` empties a sample's set,
        it stays empty (no eps: the sample is invalid). Where another cut would empty it,
        the set before that cut is kept (so that the policy still chooses a continuous eps there),
        and the sample is listed under that kind: the trajectory's flags then show the
        constraint it breaks there; nothing is given up without being listed.
    emptied : dict
        kind -> (N,) bool: the samples that kind emptied (``limits``: no eps reaches
        the point within the joint limits).

    Examples
    --------
    >>> base = pack([[(0.0, 1.0)], [(0.0, 1.0)], []])
    >>> sets, emptied = combine(base, [("eps_range", pack([[(0.5, 2.0)], [(2.0, 3.0)], []])), ("torque", None)])
    >>> sets.counts.tolist(), {k: v.tolist() for k, v in emptied.items()}
    ([1, 0, 0], {'limits': [False, False, True], 'eps_range': [False, True, False]})
    >>> sets, emptied = combine(base, [("self_collision", pack([[(0.5, 2.0)], [(2.0, 3.0)], []]))])
    >>> sets.intervals.tolist()[:2], emptied["self_collision"].tolist()      # kept, and listed
    ([[[0.5, 1.0]], [[0.0, 1.0]]], [False, True, False])
    """
    emptied = {"limits": base.counts == 0}
    sets = base
    for kind, cut in cuts:
        if cut is None:
            continue
        x = intersect_sets(sets, cut)
        emptied[kind] = (x.counts == 0) & (sets.counts > 0)
        sets = x if kind in HARD_CUTS else intersect_sets(sets, cut, fallback=True)
    if rate is not None and t is not None:
        emptied["eps_rate"] = rate_reachable(sets, t, rate)
    return sets, emptied


def feasible_sets_all(arm: ArmModel, points: ArrayLike, eps_range: tuple[float, float] | None = None) -> tuple:
    """:func:`feasible_sets` of the four branches at once (one :func:`redundant_ranges` call), in ``BRANCHES`` order.

    Examples
    --------
    >>> from redkin import powercube
    >>> [fs.counts.tolist() for fs in feasible_sets_all(powercube("lwa"), [[0.1, 0.15, 0.4]])]
    [[1], [1], [1], [0]]
    """
    return tuple(_sets(arm, points, range(4), eps_range))


def _sets(arm, points, branches, eps_range):
    """FeasibleSets of the branch indices ``branches``, from one :func:`redundant_ranges` call."""
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    cut = None if eps_range is None else arc(*eps_range)
    rrs = redundancy.redundant_ranges(arm, P)
    return [pack([list(rr.sets[k]) if cut is None else intersect(rr.sets[k], cut) for rr in rrs]) for k in branches]


def feasible_sets(arm: ArmModel, points: ArrayLike, branch: Branch = inverse.DEFAULT_BRANCH,
                  eps_range: tuple[float, float] | None = None) -> FeasibleSets:
    """Feasible eps intervals of ``branch`` at every point.

    Parameters
    ----------
    arm : ArmModel
    points : array_like, (N, 3)
        End points (m).
    branch : (base, elbow) or int
    eps_range : (lo, hi), optional
        rad; only eps in this range (mod 2 pi) count as feasible, e.g.
        ``(-0.35, 0.35)``: the tool within 20 deg of horizontal.

    Returns
    -------
    FeasibleSets
        ``intervals`` (N, I, 2) rad (NaN-padded) and ``counts`` (N,).

    Examples
    --------
    >>> from redkin import powercube
    >>> fs = feasible_sets(powercube("lwa"), [[0.1, 0.15, 0.4]])
    >>> fs.counts.tolist(), fs.intervals.round(3).tolist()
    ([1], [[[2.418, 3.049]]])
    >>> feasible_sets(powercube("lwa"), [[0.1, 0.15, 0.4]], eps_range=(2.5, 4.0)).intervals.round(3).tolist()
    [[[2.5, 3.049]]]
    """
    return _sets(arm, points, [inverse.branch_index(branch)], eps_range)[0]


def eps_grid(step: float) -> np.ndarray:
    """The circular eps grid ``-pi, -pi + step, ..., pi - step`` (rad), (G,); ``step`` must divide 2 pi.

    Examples
    --------
    >>> eps_grid(math.pi / 4).round(3).tolist()
    [-3.142, -2.356, -1.571, -0.785, 0.0, 0.785, 1.571, 2.356]
    """
    step = float(step)
    n = int(round(TAU / step)) if math.isfinite(step) and step > 0 else 0
    if n < 8 or abs(n * step - TAU) > 1e-9 * TAU:
        raise ValueError(f"grid_step must divide 2*pi into at least 8 cells, got {step!r}")
    return -math.pi + step * np.arange(n)


def evaluate(arm: ArmModel, P: FloatArray, E: FloatArray, branch: tuple[int, int],
             objective: Callable[[ArmModel, FloatArray], ArrayLike],
             ) -> tuple[FloatArray, FloatArray, BoolArray]:
    """An objective at the targets P (N, 3) (m) and eps E (N, G) (rad; NaN = skip).

    Returns ``f`` (N, G) (-inf where the IK fails or E is NaN), ``q`` (N, G, 4)
    rad (the IK's, NaN where it fails) and ``ok`` (N, G).

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.planning.objectives import Manipulability
    >>> f, q, ok = evaluate(powercube(), np.array([[0.1, 0.15, 0.4]]), np.array([[2.349, np.nan]]), (1, 1),
    ...                     Manipulability())
    >>> f.round(5).tolist(), ok.tolist()
    ([[0.01706, -inf]], [[True, False]])
    """
    base, elbow = branch
    ok_e = np.isfinite(E)
    sol = inverse.ik(arm, P[:, None, :], np.where(ok_e, E, 0.0), base=base, elbow=elbow)
    ok = sol.ok & ok_e
    q = np.where(ok[..., None], sol.q, 0.0)
    f = np.where(ok, objective(arm, q), -np.inf)
    return f, sol.q, ok


def on_grid(arm: ArmModel, P: FloatArray, intervals: FloatArray, g: FloatArray, step: float,
            branch: tuple[int, int], objective: Callable[[ArmModel, FloatArray], ArrayLike],
            extra: tuple = ()) -> tuple:
    """The eps grid ``g`` (G,) projected onto each target's feasible set, and the objective there.

    Parameters
    ----------
    arm : ArmModel
    P : ndarray, (N, 3)
        Targets (m).
    intervals : ndarray, (N, I, 2)
        Their feasible intervals (rad), as :attr:`FeasibleSets.intervals`.
    g : ndarray, (G,)
        The grid (rad), from :func:`eps_grid`; ``step`` its spacing.
    branch : (base, elbow)
    objective : callable ``(arm, q) -> (...)``
        Larger is better (see :mod:`redkin.planning.objectives`).
    extra : sequence of callables ``(arm, q) -> (...)``
        Further objectives evaluated at the same configurations.

    Returns
    -------
    E : ndarray, (N, G)
        rad; each cell projected onto the set, NaN where it is more than half a
        step away.
    f : ndarray, (N, G)
        The objective, -inf where invalid.
    mask : ndarray of bool, (N, G)
        Valid cells.
    values : list of ndarray, (N, G)
        The ``extra`` objectives (at q = 0 where invalid: mask them).

    Notes
    -----
    Evaluated in blocks of :data:`CHUNK` targets: one batched IK and one batched
    objective call per block.
    """
    N, G = P.shape[0], g.size
    E = np.empty((N, G))
    f = np.empty((N, G))
    mask = np.empty((N, G), dtype=bool)
    values = [np.empty((N, G)) for _ in extra]
    for s in range(0, N, CHUNK):
        sl = slice(s, min(N, s + CHUNK))
        e, dist = project(np.broadcast_to(g, (sl.stop - sl.start, G)), intervals[sl])
        e = np.where(dist <= step / 2 + 1e-12, e, np.nan)
        fb, q, ok = evaluate(arm, P[sl], e, branch, objective)
        E[sl], f[sl], mask[sl] = e, fb, ok
        if extra:
            q = np.where(ok[..., None], q, 0.0)
            for v, obj in zip(values, extra):
                v[sl] = obj(arm, q)
    return E, f, mask, values


def window(e: FloatArray, half: FloatArray | float, intervals: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``[e - half, e + half]`` intersected with the (shrunk) interval holding e, in e's unwrapping.

    ``e`` (N,) rad, ``intervals`` (N, I, 2); returns ``(a, b)``, each (N,), with ``a <= e <= b``.

    Examples
    --------
    >>> a, b = window(np.array([0.95]), 0.2, np.array([[[0.0, 1.0]]]))
    >>> round(float(a[0]), 6), round(float(b[0]), 6)
    (0.75, 1.0)
    """
    lo, hi = intervals[:, :, 0], intervals[:, :, 1]
    u = lo + np.mod(e[:, None] - lo, TAU)
    hold = (u <= hi) | (hi - lo >= TAU - 4 * EDGE)
    lo_u = e[:, None] - (u - lo) + EDGE
    hi_u = e[:, None] + (hi - u) - EDGE
    full = hi - lo >= TAU - 4 * EDGE
    lo_u = np.where(full, -np.inf, lo_u)
    hi_u = np.where(full, np.inf, hi_u)
    lo_e = np.max(np.where(hold, lo_u, -np.inf), axis=1)
    hi_e = np.min(np.where(hold, hi_u, np.inf), axis=1)
    a = np.maximum(e - half, np.where(np.isfinite(lo_e), lo_e, e - half))
    b = np.minimum(e + half, np.where(np.isfinite(hi_e), hi_e, e + half))
    return np.minimum(a, e), np.maximum(b, e)


def edge_distance(e: FloatArray, intervals: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Distance (rad) from each e (N,) to the nearest end of the interval holding it, and its direction.

    Returns ``(distance, side)``, each (N,): ``inf`` on a full circle or where no
    interval holds e; ``side`` is +1 if that end is above e, -1 if below.

    Examples
    --------
    >>> d, side = edge_distance(np.array([0.9]), np.array([[[0.0, 1.0]]]))
    >>> round(float(d[0]), 6), float(side[0])
    (0.1, 1.0)
    """
    lo, hi = intervals[:, :, 0], intervals[:, :, 1]
    u = lo + np.mod(e[:, None] - lo, TAU)
    full = hi - lo >= TAU - 4 * EDGE
    up = np.abs(hi - u) <= u - lo
    d = np.where(full, np.inf, np.where(up, np.abs(hi - u), u - lo))
    d = np.where(np.isnan(lo) | ~((u <= hi) | full), np.inf, d)
    k = np.argmin(d, axis=1)
    rows = np.arange(e.size)
    return d[rows, k], np.where(up[rows, k], 1.0, -1.0)


def draw(feasible: FeasibleSets, rng: np.random.Generator) -> np.ndarray:
    """One uniform draw (rad) from the feasible set at each sample, (N,); NaN where it is empty.

    ``rng`` is a :class:`numpy.random.Generator`; one ``rng.random(N)`` call.

    Examples
    --------
    >>> fs = FeasibleSets(np.array([[[0.0, 1.0]], [[np.nan, np.nan]]]), np.array([1, 0]))
    >>> e = draw(fs, np.random.default_rng(0))
    >>> bool(0.0 <= e[0] <= 1.0), bool(np.isnan(e[1]))
    (True, True)
    """
    IV, n = feasible
    w = np.nan_to_num(IV[..., 1] - IV[..., 0])
    c = np.cumsum(w, axis=1)
    u = rng.random(IV.shape[0]) * c[:, -1]
    k = np.minimum(np.sum(c < u[:, None], axis=1), IV.shape[1] - 1)
    rows = np.arange(IV.shape[0])
    e = IV[rows, k, 1] - (c[rows, k] - u)
    return np.where(n > 0, wrap(e), np.nan)

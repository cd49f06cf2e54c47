"""The redundant parameters phi of an arm of n >= 4 links, chosen by sampling and a rate-limited local search.

For n = 3 the policies choose eps on the exact feasible intervals (the DP of
:mod:`redkin.planning.dp`). For n >= 4 the feasible set of one sample is a
region of the d-torus of ``phi = (phi_3, ..., phi_n)`` (d = n - 2,
:mod:`redkin.kinematics.nlink`), held by :class:`PhiSets` (the protocol
:class:`redkin.planning.feasible.FeasibleSet`), and the policies call the
searches here when ``problem.d >= 2``:

Feasible means: the IK of the branch succeeds at phi (reach and every joint
limit) and phi is inside ``phi_range`` (each coordinate, mod 2 pi; ``eps_range``
restricts phi_n, the tool's angle, as for n = 3).

How each policy is solved (``s_i = phi_rate * dt``, or the path-paced step with ``rest``):

* :func:`maximize` (``"manipulability"``, ``"limits"``,
  :class:`~redkin.planning.policies.Maximize`): maximise the objective (eq. 45; the
  smallest normalised margin of q2..q_{1+n}; ``f``) greedily along the path. First
  sample (and the first after an invalid one): the best feasible point of a grid
  of ``grid`` points per coordinate, refined by a pattern search without rate bound
  (steps from half the grid spacing down to 1e-7 rad). Every next sample: from the
  previous phi, ``rounds`` rounds of a pattern search over the ``3^d`` stencil
  ``phi + h {-1, 0, 1}^d`` (h from ``s_i / 2``, / 3 per round), only points
  with every coordinate within ``s_i`` of the previous phi; the best feasible one
  is taken. Local: it follows a ridge of the objective, not the global optimum of
  the whole path (the DP of n = 3 does that for one parameter; a DP over a
  d-dimensional grid is not done). Where no stencil point is feasible (the
  feasible region's edge moved past phi), the best feasible point of a grid of
  11^d (5^d for d >= 3) points of the box ``|dphi_k| <= s_i``; where
  none is, the sample is invalid and the search restarts from the grid.
* :func:`mid_range` (``"mid-range"``): coordinate-wise middle. At every sample and for each
  coordinate k in turn, the feasible run of the line through phi along phi_k
  (sampled every ``grid_step`` = 0.5 deg) that holds phi_k; phi_k moves towards
  its middle by at most ``s_i`` (kept where the line is feasible all round, as n =
  3 keeps eps on a full circle). First sample: ``phi=`` / ``start``'s phi, else the
  feasible grid point farthest from the infeasible ones, then 10 unbounded sweeps.
* :func:`constant` (``"constant"``): ``phi=`` held (else ``start``'s phi, else one uniform draw
  from the feasible grid points of the first reachable sample, ``seed``);
  samples where it is infeasible are invalid.
* :func:`random_per_sample` (``"random-per-sample"``): a uniform draw per sample among up to 256 random
  points of the range box (then the feasible grid points): the strawman, not continuous.

Continuity: every search but :func:`random_per_sample` moves each coordinate of
phi by at most ``s_i`` between consecutive valid samples, so ``|dphi_k/dt| <=
phi_rate`` (rad/s) on every valid run, by construction; the search restarts
only after an invalid sample.

Self-collision (``PhiSets(..., self_collision=floor)``) and eq. (47)'s torque bound
(:meth:`PhiSets.with_torque`) are cuts that are given up, never a reason for an invalid
sample: where one is in force but no phi meeting every cut lies within ``s_i`` of the
previous one (next to an :meth:`PhiSets.unavoidable` sample, where the search came from a
colliding phi; where the torque-feasible region moves faster than the rate bound),
:func:`maximize` and :func:`mid_range` take the point of that box nearest the fully
feasible set among those that meet the other cuts (:func:`_reach`; self-collision is given
up first, then the torque bound, then both), :func:`constant` keeps its phi; the sample is
valid only if it meets reach, the joint limits and the ranges, its flags show the violation
(``ok_self_collision`` / ``ok_torque``, from the trajectory's own clearances and torques), and
``params["emptied"]["self_collision"]`` (with the unavoidable samples) or
``params["emptied"]["torque"]`` lists it (as :func:`redkin.planning.feasible.combine` lists
a cut it gave up for n = 3).

The options of these searches (:data:`SEARCH_OPTIONS`: ``phi``, ``phi_rate``, ``phi_range``,
``grid``, ``rounds``) are read by :func:`search_options`, which ``track`` calls for d >= 2.
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import numbers
from typing import TYPE_CHECKING, Any, Callable, Protocol, Sequence

import numpy as np

from .._numeric import TAU, wrap
from ..kinematics import inverse, nlink
from ..obstacles.selfcollision import SelfFree
from .objectives import DEFAULT_GRID_STEP, FULL_TURN
from .._typing import ArrayLike, BoolArray, FloatArray

if TYPE_CHECKING:
    from ..models.arm import ArmModel

__all__ = ["SearchProblem", "PhiSets", "in_ranges", "SearchOptions", "search_options", "SEARCH_OPTIONS", "PHI_GRID_MAX", "constant",
           "random_per_sample", "mid_range", "maximize", "work"]

#: The options of the phi searches beyond ``track``'s own.
SEARCH_OPTIONS = ("phi", "phi_rate", "phi_range", "grid", "rounds")
#: The largest first-sample grid (points in all) the searches build.
PHI_GRID_MAX = 200_000
#: Random points per sample of :func:`random_per_sample`.
RANDOM_POINTS = 256


@dataclasses.dataclass(frozen=True)
class SearchOptions:
    """The checked options of the phi searches (d >= 2).

    Attributes
    ----------
    phi : (d,) rad or None
        Held by ``"constant"``, the first sample's of the others.
    rate : float or None
        ``phi_rate`` (rad/s), the bound on every |dphi_k/dt|; None: the policy's ``eps_rate``, else 1.
    ranges : list of (lo, hi) or None, one per coordinate
        rad; ``phi_range`` with ``eps_range`` on phi_n.
    grid : int
        Points per coordinate of the first sample's grid (default about 4096 in all).
    rounds : int
        Pattern-search rounds per sample (default 3).
    """

    phi: tuple | None
    rate: float | None
    ranges: tuple
    grid: int
    rounds: int


def _as_ranges(phi_range, eps_range, d):
    """(d,) of (lo, hi) rad arcs or None per coordinate."""
    out = [None] * d
    if phi_range is not None:
        r = np.asarray(phi_range, dtype=float)
        if r.shape == (2,):
            r = np.broadcast_to(r, (d, 2))
        if r.shape != (d, 2) or not np.isfinite(r).all() or np.any(r[:, 1] < r[:, 0]):
            raise ValueError(f"phi_range must be (lo, hi) or ({d}, 2) rows of (lo, hi) rad with lo <= hi, "
                             f"got {phi_range!r}")
        out = [None if hi - lo >= FULL_TURN else (float(lo), float(hi)) for lo, hi in r]
    if eps_range is not None:
        try:
            lo, hi = (float(v) for v in eps_range)
        except (TypeError, ValueError):
            raise ValueError(f"eps_range must be (lo, hi) rad, got {eps_range!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError(f"eps_range must be (lo, hi) rad with lo <= hi, got {eps_range!r}")
        if out[-1] is not None:
            raise ValueError("give the tool angle's range once: eps_range or the last row of phi_range")
        out[-1] = None if hi - lo >= FULL_TURN else (lo, hi)
    return tuple(out)


#: Options of the n = 3 policies that have no meaning for n != 3, and what to give instead.
REFUSED_OPTIONS = {"eps": "give phi= (n - 2 link angles, rad) for an arm of n >= 4 links",
                   "eps_rate": "the rate bound of the n - 2 link angles is phi_rate= (rad/s)",
                   "grid_step": "the DP eps grid is for n = 3; for n >= 4 the first sample's grid is grid= points per "
                                "angle",
                   "smooth": "the DP smoothing is for n = 3 (the local search of n >= 4 is continuous by construction)",
                   "prefer": "a preferred eps is for n = 3; restrict the angles with phi_range= / eps_range=",
                   "limit_margin": "the limit margin of the DP is for n = 3; use policy 'limits' or phi_range="}


def search_options(options: dict, n: int, eps_range: tuple[float, float] | None = None) -> tuple:
    """``(SearchOptions, seed)`` from ``track``'s options for an arm of n != 3 links (ValueError naming a bad one).

    ``options`` (a dict) holds :data:`SEARCH_OPTIONS` and ``seed`` (of ``"constant"`` /
    ``"random-per-sample"``); an n = 3 option is refused with what to give instead.
    """
    d = n - 2
    for k in options:
        if k in REFUSED_OPTIONS:
            raise ValueError(f"option {k!r} does not apply to an arm of {n} links: {REFUSED_OPTIONS[k]}")
    bad = sorted(set(options) - set(SEARCH_OPTIONS) - {"seed"})
    if bad:
        raise ValueError(f"track for an arm of {n} links takes the options {', '.join(SEARCH_OPTIONS + ('seed',))}; "
                         f"got {', '.join(bad)}")
    own = {k: v for k, v in options.items() if k in SEARCH_OPTIONS}
    grid = own.get("grid")
    G = max(4, int(round(4096 ** (1 / d)))) if d and grid is None else (grid or 1)
    if isinstance(G, bool) or not isinstance(G, numbers.Integral) or G < 2 and d:
        raise ValueError(f"grid must be an integer >= 2 (points per link angle), got {grid!r}")
    if d and G ** d > PHI_GRID_MAX:  # type: ignore[operator]  # numbers.Integral
        raise ValueError(f"grid={G} gives {G ** d} points for {d} angles; at most {PHI_GRID_MAX}: lower grid")
    rounds = own.get("rounds", 3)
    if isinstance(rounds, bool) or not isinstance(rounds, numbers.Integral) or rounds < 1:
        raise ValueError(f"rounds must be an integer >= 1, got {rounds!r}")
    rate = own.get("phi_rate")
    if rate is not None and (isinstance(rate, bool) or not isinstance(rate, numbers.Real)
                             or not (math.isfinite(rate) and rate > 0)):  # type: ignore[operator]  # numbers.Real
        raise ValueError(f"phi_rate must be a positive finite number (rad/s), got {rate!r}")
    phi = own.get("phi")
    if phi is not None:
        a = np.asarray(phi, dtype=float)
        if a.shape != (d,) or not np.isfinite(a).all():
            raise ValueError(f"phi must be {d} finite link angles (rad) for an arm of {n} links, got {phi!r}")
        phi = tuple(float(v) for v in a)
    ranges = _as_ranges(own.get("phi_range"), eps_range, d) if d else ()
    return (SearchOptions(phi, None if rate is None else float(rate), ranges, int(G) if d else 0, int(rounds)),
            options.get("seed"))


def work(samples: int, d: int, grid: int, rounds: int, kind: str) -> int:
    """Batched IK calls of a search over ``samples`` samples (the budget's count for d >= 2).

    The searches make a few IK calls per sample, each over a small batch, so the call
    count (about 0.2-1 ms each with the batch, measured on n = 4) is what their time follows:
    ``"maximize"`` ``rounds + 2`` per sample (the pattern search's rounds, the point itself,
    the fallback box), ``"mid-range"`` ``2 d`` (a line and a move per coordinate),
    ``"constant"`` 1, ``"random"`` 2; plus the first sample's grid (``grid^d`` points in
    batches of 4096).
    """
    per = {"maximize": rounds + 2, "mid-range": 2 * d, "constant": 1, "random": 2}[kind]
    return int(samples) * per + -(-grid ** d // 4096)


def in_ranges(phi: FloatArray, ranges: Sequence[tuple[float, float] | None]) -> BoolArray:
    """(...) bool: phi (..., d) rad within ``ranges`` (one ``(lo, hi)`` arc or None per coordinate, mod 2 pi).

    Examples
    --------
    >>> in_ranges(np.array([[0.5, 3.0], [0.5 + 2 * np.pi, 1.0]]), [(0.0, 1.0), None]).tolist()
    [True, True]
    """
    ok = np.ones(phi.shape[:-1], bool)
    for k, r in enumerate(ranges):
        if r is not None:
            ok &= np.mod(phi[..., k] - r[0], TAU) <= (r[1] - r[0]) + 1e-12
    return ok


class PhiSets:
    """The feasible phi (d = n - 2 >= 2) of one branch at N samples, by points: the IK of the branch at phi.

    Implements :class:`redkin.planning.feasible.FeasibleSet` (``contains``, ``nearest``,
    ``measure``, ``nonempty``, ``grid``) on a grid of ``G`` points per coordinate (per range where a
    coordinate is restricted), and ``at(i, cand)`` for the searches.

    ``self_collision`` (a :class:`redkin.obstacles.Plane` floor, or ``False``): feasible is also
    self-collision-free (:mod:`redkin.obstacles.selfcollision`, that floor) at every sample whose grid
    has a self-collision-free point; at the others (:meth:`unavoidable`) the plain set is kept.
    """

    def __init__(self, arm: ArmModel, points: FloatArray, branch: tuple[int, int],
                 ranges: Sequence[tuple[float, float] | None], G: int,
                 self_collision: object = False, torque: tuple | None = None):
        self.self_collision = self_collision
        self._unavoidable: dict = {}                    # sample -> no grid point is self-collision free
        self.arm, self.points, self.branch = arm, np.asarray(points, dtype=float), inverse.parse_branch(branch)
        #: None, or eq. (47)'s bound ``(around, dt, scale, exempt)``: the end points (3, N, 3) m at t - dt, t,
        #: t + dt, and phi is feasible only where its held-phi torque is within ``scale * arm.torque_limits``,
        #: except at the samples ``exempt`` (N,) bool (None: none), where no grid point meets it
        self.torque = torque
        self.ranges, self.G = tuple(ranges), int(G)
        self.d = len(self.ranges)
        self._b = inverse.branch_index(self.branch)
        G = self.G
        self.axes = [(-math.pi + TAU * np.arange(G) / G) if r is None else r[0] + (r[1] - r[0]) * (np.arange(G) + 0.5) / G
                     for r in self.ranges]
        self.full = np.stack(np.meshgrid(*self.axes, indexing="ij"), axis=-1).reshape(-1, self.d) if self.d \
            else np.zeros((1, 0))                       # n = 2: the one (empty) point
        self.spacing = np.array([a[1] - a[0] if a.size > 1 else 1.0 for a in self.axes])
        self._cache: dict = {}                          # sample -> the grid's feasible mask (the cut's, if any)
        self._plain_grid: dict = {}                     # sample -> the grid's mask without the self-collision cut
        self._grid_q: tuple = (None, None)              # (sample, the IK of its whole grid): the last one computed
        self._point: tuple = (None, None)               # ((sample, cut, one candidate), at()'s answer): the last
        self._free = None if self_collision is False else SelfFree(arm, self_collision)  # type: ignore[arg-type]

    def __len__(self):
        return self.points.shape[0]

    def with_torque(self, path: Callable[[FloatArray], FloatArray], t: FloatArray, dt: float,
                    scale: float = 1.0) -> PhiSets:
        """These sets with eq. (47)'s torque bound cut in (:func:`redkin.planning.torque.torque_ok`, phi held over
        ``dt`` s along ``path`` at the sample times ``t``), at ``scale`` times the arm's torque limits."""
        around = np.stack([np.asarray(path(t + k * dt), dtype=float) for k in (-1, 0, 1)])
        return PhiSets(self.arm, self.points, self.branch, self.ranges, self.G, self.self_collision,
                       (around, float(dt), float(scale), None))

    def exempt(self, where: BoolArray) -> PhiSets:
        """These sets with the torque bound given up at the samples ``where`` (N,) bool (kept, and reported)."""
        assert self.torque is not None, "exempt() is for torque-cut sets (with_torque)"
        around, dt, scale, _ = self.torque
        out = PhiSets(self.arm, self.points, self.branch, self.ranges, self.G, self.self_collision,
                      (around, dt, scale, np.asarray(where)))
        for mine, theirs in ((self._cache, out._cache), (self._plain_grid, out._plain_grid),
                             (self._unavoidable, out._unavoidable)):
            theirs.update({i: v for i, v in mine.items() if not where[i]})
        return out

    def with_self_collision(self, floor: object) -> PhiSets:
        """These sets (no self-collision cut yet) cut by self-collision with ``floor`` (a Plane), their grid's
        masks reused (``branch="auto"`` chose on them): only the IK of each grid's feasible points is added."""
        assert self.self_collision is False and self.torque is None, "with_self_collision() is for the plain sets"
        out = PhiSets(self.arm, self.points, self.branch, self.ranges, self.G, floor)
        out._plain_grid = dict(self._cache)
        return out

    def _torque(self, i, phi):
        if self.torque is None:
            return True
        from .torque import torque_ok
        around, dt, scale, exempt = self.torque
        if exempt is not None and i is not None and exempt[i]:
            return True
        ok = torque_ok(self.arm, tuple(a if i is None else a[i] for a in around), phi, dt, self.branch, scale)
        return ok if exempt is None or i is not None else ok | exempt

    def _plain(self, i: int | np.integer, cand: FloatArray, torque: bool = True) -> tuple[BoolArray, FloatArray]:
        sol = nlink.ik_all_n(self.arm, self.points[i], cand, branch=self._b)
        return sol.ok & in_ranges(cand, self.ranges) & (self._torque(i, cand) if torque else True), sol.q

    def _self_free(self, ok, q):
        """ok (K,) and the configurations q (K, 1 + n) free of self-collision (:class:`SelfFree`: the exact test,
        the clearances computed only where a Lipschitz bound from a known configuration does not decide)."""
        return self._free(q, ok)

    def unavoidable(self, i: int | np.integer) -> bool:
        """With ``self_collision``: every feasible grid point of sample ``i`` self-collides (or none is feasible)."""
        if self.self_collision is False:
            return True
        if i not in self._unavoidable:
            self._witness()
        return self._unavoidable[i]

    def _witness(self, tries: int = 3):
        """:meth:`unavoidable` at every sample: avoidable where a free grid point is feasible, tried first at
        every undecided sample at once (one batched IK per point) with up to ``tries`` free points of the last
        whole grid computed (:meth:`_deepest` first, then spread over its free points); the first sample none of
        them frees gets its whole grid (:meth:`_grid_ok`, exact), and so on. With the torque cut (its grids are
        built at every sample anyway, :func:`redkin.planning.track._phi_torque`): every sample's whole grid."""
        pending = np.array([i for i in range(len(self)) if i not in self._unavoidable], dtype=int)
        while pending.size:
            j, pending = pending[0], pending[1:]
            ok = self._grid_ok(j)
            if self.torque is not None or self._unavoidable[j] or not pending.size:
                continue
            free = np.flatnonzero(ok)
            spread = free[np.linspace(0, free.size - 1, min(free.size, tries - 1)).round().astype(int)]
            for w in np.concatenate([[self._deepest(ok, wrap=False)], spread]):
                cand = np.broadcast_to(self.full[w], (pending.size, self.d))
                sol = nlink.ik_all_n(self.arm, self.points[pending], cand, branch=self._b)
                hit = self._self_free(sol.ok & in_ranges(cand, self.ranges), sol.q)
                self._unavoidable.update({int(i): False for i in pending[hit]})
                pending = pending[~hit]
                if not pending.size:
                    break

    def _deepest(self, ok, wrap=True):
        """The index of the point of the grid mask ``ok`` (a True in it) farthest from its False ones (Euclidean,
        in grid cells, the unrestricted coordinates wrapped round; ``wrap=False``: not, the cheaper)."""
        from scipy import ndimage
        G, d = self.G, self.d
        reps = tuple(3 if r is None and wrap else 1 for r in self.ranges)
        dist = ndimage.distance_transform_edt(np.tile(ok.reshape((G,) * d), reps))
        sl = tuple(slice(G, 2 * G) if r is None and wrap else slice(0, G) for r in self.ranges)
        return int(np.argmax(dist[sl].reshape(-1)))

    def soft(self, i: int | np.integer) -> bool:
        """Whether the self-collision cut is in force at sample ``i`` (asked for, and not :meth:`unavoidable`)."""
        return self.self_collision is not False and not self.unavoidable(i)

    def in_force(self, i: int | np.integer) -> tuple[str, ...]:
        """The cuts in force at sample ``i``, in the order the searches give them up (:func:`_reach`):
        ``"self_collision"`` (:meth:`soft`), ``"torque"`` (:meth:`with_torque`, not :meth:`exempt` there)."""
        out: tuple[str, ...] = ("self_collision",) if self.soft(i) else ()
        if self.torque is not None and (self.torque[3] is None or not self.torque[3][i]):
            out += ("torque",)
        return out

    def at(self, i: int | np.integer, cand: FloatArray, cut: bool = True,
           torque: bool = True) -> tuple[BoolArray, FloatArray]:
        """(ok (K,), q (K, 1 + n)): feasibility and the IK at sample ``i`` of candidates ``cand`` (K, d) rad.

        ``cut=False``: without the self-collision cut; ``torque=False``: without the torque cut (reach, limits and
        ranges are always met)."""
        if cand is self.full and self._grid_q[0] == i and (torque or self.torque is None):   # the whole grid again
            return (self._grid_ok(i) if cut else self._plain_grid[i]), self._grid_q[1]      # (the first sample's)
        key = (int(i), bool(cut), bool(torque), cand.tobytes()) if cand.shape[0] == 1 else None
        if key is not None and key == self._point[0]:   # one point again (the searches re-check where they are)
            return self._point[1]
        ok, q = self._plain(i, cand, torque)
        if cut and self.soft(i):
            ok = self._self_free(ok, q)
        if key is not None:
            self._point = (key, (ok, q))
        return ok, q

    def _grid_ok(self, i):
        """The grid's feasible mask at sample ``i``, from one IK of the grid (of its plain points, if their mask
        is known): the self-collision-free points where there are some (else, unavoidable, the plain ones)."""
        if i not in self._cache:
            plain = self._plain_grid.get(i)
            if plain is None:
                plain, q = self._plain(i, self.full)
                self._grid_q = (i, q)
            elif self.self_collision is not False and plain.any():
                q = np.zeros((plain.size, 1 + len(self.arm.links)))
                q[plain] = nlink.ik_all_n(self.arm, self.points[i], self.full[plain], branch=self._b).q
            cut = plain
            if self.self_collision is not False:
                free = self._self_free(plain, q) if plain.any() else plain
                self._unavoidable[i] = not free.any()
                cut = plain if self._unavoidable[i] else free
            self._plain_grid[i], self._cache[i] = plain, cut
        return self._cache[i]

    def grid(self, i: int | np.integer) -> np.ndarray:
        """The feasible points (K, d) rad of the grid at sample ``i``."""
        return self.full[self._grid_ok(i)]

    def contains(self, phi: FloatArray) -> np.ndarray:
        """(N,) bool: phi (N, d) rad feasible at each sample (one batched IK)."""
        phi = np.asarray(phi, dtype=float)
        ok = np.all(np.isfinite(phi), axis=-1)
        sol = nlink.ik_all_n(self.arm, self.points, np.nan_to_num(phi), branch=self._b)
        ok = ok & sol.ok & in_ranges(phi, self.ranges) & self._torque(None, np.nan_to_num(phi))
        if self.self_collision is not False:
            cut = np.array([not self.unavoidable(i) for i in range(len(self))], dtype=bool)
            ok = np.where(cut, self._self_free(ok, sol.q), ok)
        return ok

    def nearest_at(self, i: int | np.integer, target: FloatArray) -> FloatArray | None:
        """The feasible grid point of sample ``i`` nearest ``target`` (d,) (largest wrapped coordinate distance), or None."""
        ok = self._grid_ok(i)
        if not ok.any():
            return None
        dist = np.abs(wrap(self.full[ok] - target)).max(axis=-1)
        return self.full[ok][int(np.argmin(dist))]

    def nearest(self, phi: FloatArray) -> np.ndarray:
        """(N, d) rad: phi where feasible, else the nearest feasible grid point; NaN where none."""
        phi = np.asarray(phi, dtype=float)
        out = np.where(self.contains(phi)[:, None], phi, np.nan)
        for i in np.flatnonzero(~np.all(np.isfinite(out), axis=1)):
            x = self.nearest_at(i, np.nan_to_num(phi[i]))
            if x is not None:
                out[i] = x
        return out

    def measure(self) -> np.ndarray:
        """(N,) rad^d: the feasible fraction of each sample's grid times the grid's volume."""
        box = float(np.prod([TAU if r is None else r[1] - r[0] for r in self.ranges]))
        return np.array([self._grid_ok(i).mean() * box for i in range(len(self))])

    def nonempty(self) -> np.ndarray:
        """(N,) bool: whether each sample has a feasible grid point."""
        return np.array([bool(self._grid_ok(i).any()) for i in range(len(self))], dtype=bool)


class SearchProblem(Protocol):
    """What the searches read of a :class:`redkin.planning.policies.Problem` (the policies pass theirs).

    A protocol, not the class itself: policies imports this module, so naming the class here would be an
    import cycle (tests/test_cycles.py counts ``TYPE_CHECKING`` imports too). ``feasible`` is the
    :class:`PhiSets` of the branch (d >= 2; the Problem holds it as a
    :class:`redkin.planning.feasible.FeasibleSet`, hence ``Any`` here).
    """

    @property
    def arm(self) -> ArmModel: ...

    @property
    def t(self) -> np.ndarray: ...

    @property
    def feasible(self) -> Any: ...

    @property
    def d(self) -> int: ...

    @property
    def phi0(self) -> np.ndarray | None: ...

    @property
    def rate(self) -> float | None: ...

    @property
    def rounds(self) -> int: ...


def _steps(problem):
    return problem.rate * np.diff(problem.t)        # the bound on each |dphi_k| from sample i - 1 to i


def _box(d):
    """The offsets (K, d) of the dense grid of the box ``|dphi_k| <= 1`` (11^d points, 5^d for d >= 3), 0 included."""
    return np.array(list(itertools.product(np.linspace(-1.0, 1.0, 11 if d <= 2 else 5), repeat=d)))


def _reach(fs, i, prev, s):
    """Where a cut moved past ``prev`` (d,): phi at sample ``i`` within ``s`` (rad) of it, and the cuts given up
    there (a tuple of kinds, :meth:`PhiSets.in_force`); ``(None, ())`` where no cut is in force or no point is
    feasible.

    On the box ``|phi_k - prev_k| <= s`` (:func:`_box`): its point meeting every cut nearest ``prev``;
    where it has none, the cuts in force are given up at ``i`` (as :func:`redkin.planning.feasible.combine`
    gives up a cut that would empty a sample's set, n = 3), one at a time in the order of
    :meth:`PhiSets.in_force`, then all: the box's point meeting the others (and reach, the limits and the
    ranges) that is nearest (largest wrapped coordinate distance) the nearest fully feasible grid point, so
    that phi keeps its rate bound and heads for the feasible set.
    """
    kinds = fs.in_force(i)
    if not kinds:
        return None, ()
    cand = prev + s * _box(prev.size)
    ok = fs.at(i, cand)[0]
    if ok.any():
        return cand[ok][int(np.argmin(np.abs(cand[ok] - prev).max(axis=-1)))], ()
    target = fs.nearest_at(i, prev)
    if target is None:
        return None, ()
    for gone in [(k,) for k in kinds] + ([kinds] if len(kinds) > 1 else []):
        ok = fs.at(i, cand, cut="self_collision" not in gone, torque="torque" not in gone)[0]
        if ok.any():
            return cand[ok][int(np.argmin(np.abs(wrap(cand[ok] - target)).max(axis=-1)))], gone
    return None, ()


def _emptied(fs, N, given_up):
    """``{"emptied": {kind: samples}}``: where the phi sets' cuts were given up (the self-collision cut at the
    :meth:`PhiSets.unavoidable` samples; either at the samples ``given_up``, ``[(i, kinds), ...]`` of
    :func:`_reach` and :func:`constant`), for ``traj.info.emptied``; {} where none was."""
    gone = {k: {i for i, kinds in given_up if k in kinds} for k in ("self_collision", "torque")}
    if getattr(fs, "self_collision", False) is not False:
        gone["self_collision"] |= {i for i in range(N) if fs.unavoidable(i)}
    out = {k: sorted(v) for k, v in gone.items() if v}
    return {"emptied": out} if out else {}


def constant(problem: SearchProblem, seed: int | None = None) -> tuple[FloatArray, dict]:
    """phi held (``problem.phi0``, else one draw from the first reachable sample's grid); (PHI (N, d), params)."""
    fs, N, d = problem.feasible, problem.t.size, problem.d
    PHI = np.full((N, d), np.nan)
    params: dict = {}
    phi0 = problem.phi0
    if phi0 is None:
        for i in range(N):
            pts = fs.grid(i)
            if pts.shape[0]:
                rng = np.random.default_rng(seed)
                phi0 = pts[int(rng.integers(pts.shape[0]))]
                params.update(drawn=True, seed=seed)
                break
        else:
            phi0 = np.zeros(d)
    phi0 = wrap(np.asarray(phi0, dtype=float))
    params["phi"] = [float(v) for v in phi0]
    given_up = []
    for i in range(N):                                   # held: a cut it does not meet is given up there
        if fs.at(i, phi0[None], cut=False, torque=False)[0][0]:
            PHI[i] = phi0
            gone = tuple(k for k in fs.in_force(i)
                         if not fs.at(i, phi0[None], cut=k == "self_collision", torque=k == "torque")[0][0])
            given_up += [(i, gone)] if gone else []
    params.update(_emptied(fs, N, given_up))
    return PHI, params


def random_per_sample(problem: SearchProblem, seed: int | None = None) -> tuple[FloatArray, dict]:
    """A uniform draw per sample among random points of the range box, then the grid; (PHI, params)."""
    fs, N, d = problem.feasible, problem.t.size, problem.d
    PHI = np.full((N, d), np.nan)
    rng = np.random.default_rng(seed)
    lo = np.array([-math.pi if r is None else r[0] for r in fs.ranges])
    span = np.array([TAU if r is None else r[1] - r[0] for r in fs.ranges])
    for i in range(N):
        cand = lo + span * rng.random((RANDOM_POINTS, d))
        ok, _ = fs.at(i, cand)
        if not ok.any():
            cand = fs.full
            ok, _ = fs.at(i, cand)
        if ok.any():
            PHI[i] = cand[ok][int(rng.integers(ok.sum()))]
    return PHI, {"seed": seed}


def mid_range(problem: SearchProblem) -> tuple[FloatArray, dict]:
    """The coordinate-wise middle of the feasible line runs, followed within the rate bound; (PHI, params)."""
    fs, N, d = problem.feasible, problem.t.size, problem.d
    steps = _steps(problem)
    PHI = np.full((N, d), np.nan)
    line_u = -math.pi + DEFAULT_GRID_STEP * np.arange(int(round(TAU / DEFAULT_GRID_STEP)))

    def feasible(i, cand):
        return fs.at(i, cand)[0]

    def centre(i, x, box):
        for k in range(d):
            cand = np.repeat(x[None], line_u.size, axis=0)
            cand[:, k] = x[k] + line_u
            ok = feasible(i, cand)
            z = int(np.argmin(np.abs(line_u)))      # u = 0: x itself
            if not ok[z] or ok.all():
                continue
            j0 = z
            while ok[(j0 - 1) % ok.size] and j0 - z > -ok.size:
                j0 -= 1
            j1 = z
            while ok[(j1 + 1) % ok.size] and j1 - z < ok.size:
                j1 += 1
            mid = 0.5 * (line_u[z] + (j0 - z) * DEFAULT_GRID_STEP + line_u[z] + (j1 - z) * DEFAULT_GRID_STEP)
            move = mid if box is None else min(max(mid, -box), box)
            y = x.copy()
            y[k] += move
            if feasible(i, y[None])[0]:
                x = y
        return x

    phi0 = problem.phi0
    cur = None
    given_up = []
    for i in range(N):
        if cur is None or i == 0:
            if i == 0 and phi0 is not None:
                cur = phi0 if feasible(0, phi0[None])[0] else fs.nearest_at(0, phi0)
            else:
                ok = fs._grid_ok(i)
                if ok.any():
                    cur = fs.full[fs._deepest(ok)]
                    for _ in range(10):
                        cur = centre(i, cur, None)
                else:
                    cur = None
        else:
            s = steps[i - 1]
            if not feasible(i, cur[None])[0]:               # the self-collision cut moved past phi?
                nxt, gave = _reach(fs, i, cur, s)
                if nxt is not None:                          # the free point within reach (no centring: one step
                    PHI[i] = cur = nxt                       # of s), else the cut given up here
                    given_up += [(i, gave)] if gave else []
                    continue
            if feasible(i, cur[None])[0]:
                cur = centre(i, cur, s)
            else:
                cur = None                                   # infeasible at the held phi: restart next
        if cur is not None and feasible(i, cur[None])[0]:
            PHI[i] = cur
        else:
            cur = None
    return PHI, {"search": "coordinate-wise middle of the feasible line runs, 0.5 deg sampling",
                 **_emptied(fs, N, given_up)}


def maximize(problem: SearchProblem, objective: Callable[[ArmModel, FloatArray], ArrayLike]
             ) -> tuple[FloatArray, dict]:
    """Maximise ``objective(arm, q)`` greedily along the path by the rate-limited pattern search; (PHI, params)."""
    fs, N, d, arm = problem.feasible, problem.t.size, problem.d, problem.arm
    rounds = problem.rounds
    steps = _steps(problem)
    PHI = np.full((N, d), np.nan)
    stencil = np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=d)))
    box_grid = _box(d)
    given_up = []

    def value(i, cand):
        ok, q = fs.at(i, cand)
        v = np.asarray(objective(arm, np.where(ok[:, None], q, 0.0)), dtype=float) if ok.any() else np.zeros(ok.shape)
        return np.where(ok, v, -np.inf)

    def pattern(i, x, h, box=None, tol=0.0):
        """Pattern search from x (feasible or not) with initial steps h (d,); within box of x0 if given."""
        x0 = x
        best = value(i, x[None])[0]
        while np.max(h) > tol:
            cand = x + h * stencil
            if box is not None:
                cand = cand[np.all(np.abs(cand - x0) <= box + 1e-15, axis=-1)]
            v = value(i, cand)
            k = int(np.argmax(v))
            if np.isfinite(v[k]) and v[k] >= best:
                x, best = cand[k], v[k]
            elif not np.isfinite(best):
                return None
            h = h / 3
            if box is not None and tol == 0.0 and h[0] < box / 3 ** rounds:
                break
        return x if np.isfinite(best) else None

    phi0 = problem.phi0
    cur = None
    for i in range(N):
        if cur is None:
            if i == 0 and phi0 is not None:                 # start there (or at the nearest feasible phi)
                cur = phi0 if fs.at(0, phi0[None])[0][0] else fs.nearest_at(0, phi0)
            else:
                v = value(i, fs.full)
                k = int(np.argmax(v))
                cur = pattern(i, fs.full[k], fs.spacing / 2, tol=1e-7) if np.isfinite(v[k]) else None
        else:
            s = steps[i - 1]
            prev, cur = cur, pattern(i, cur, np.full(d, s / 2), box=s)
            if cur is None and s > 0:                     # the stencil missed: a dense grid of the box
                cand = prev + s * box_grid
                v = value(i, cand)
                k = int(np.argmax(v))
                cur = cand[k] if np.isfinite(v[k]) else None
                if cur is None:                           # none self-collision-free within reach: given up here
                    cur, gave = _reach(fs, i, prev, s)
                    given_up += [(i, gave)] if gave else []
        if cur is not None:
            PHI[i] = cur
    return PHI, {"search": f"grid {fs.G}^{d} + pattern search at the first sample, then {rounds} rounds of the "
                           f"3^{d} stencil within phi_rate * dt per sample", **_emptied(fs, N, given_up)}

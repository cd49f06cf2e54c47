"""How :func:`redkin.planning.track` chooses eps along a path: policies as objects (paper §4, eqs. 45-47).

A :class:`Policy` is a frozen dataclass that holds its parameters and knows
itself: :meth:`Policy.choose` takes the :class:`Problem` ``track`` built (the
sampled path, the feasible set of the redundant parameters phi (N, d) of the
branch at every sample, d = n - 2, the rate bound) and returns phi inside it
(for n = 3, d = 1: eps); :meth:`Policy.bind` takes what the track call adds
(obstacles, margin), :meth:`Policy.work` tells the budget how much work it
will do, :meth:`Policy.rate` the rate bound it runs with, :meth:`Policy.refuse`
why it cannot run (None: it can). :data:`redkin.planning.registry.POLICIES`
maps the registered names to the classes; :func:`redkin.planning.registry.policy_from`
builds one from a name and options (what ``track(..., policy="limits", eps_rate=0.5)`` does).
For d >= 2 the policies call the searches of :mod:`redkin.planning.search`.

* ``"constant"``, :class:`Constant` — a given ``eps``, or one uniform draw
  (``seed``) at the first reachable sample: the paper's "eps is randomly obtained".
* ``"mid-range"``, :class:`MidRange` — the middle of the feasible interval
  holding eps, followed at no more than ``eps_rate``.
* ``"manipulability"``, :class:`Manipulability` — maximise the sum of eq. (45)
  over the feasible eps (the joint limits of eq. 47) with ``|d eps/dt| <= eps_rate``.
* ``"limits"``, :class:`LimitMargin` — maximise the smallest joint-limit
  margin, then the margin off the branch's singular ends plus 0.1 x the
  manipulability; same rate bound.
* ``"random-per-sample"``, :class:`RandomPerSample` — a fresh draw at every
  sample: the strawman of errata E12.

The two optimising policies are :class:`CoupledPolicy` subclasses: the grid DP of
:mod:`redkin.planning.dp` on an objective of :mod:`redkin.planning.objectives`.
:class:`Maximize` is the same DP on any objective, a user's function
``f(arm, q) -> (...)`` included (``track(..., policy=f)`` builds it).

Constraints (issue 9): ``track(..., eps_range=(lo, hi))`` cuts every sample's
feasible set before any policy chooses; ``prefer=(eps0, weight)`` adds
``-weight * angdiff(eps, eps0)^2`` to the (normalised) objective of the coupled
policies and pulls :class:`MidRange`'s target towards eps0; the coupled
policies keep ``limit_margin`` (default 1 deg) off every joint limit where the
set allows it.

Examples
--------
>>> LimitMargin(eps_rate=0.5)
LimitMargin(eps_rate=0.5, grid_step=0.008726646259971648, smooth=0.2, prefer=None, limit_margin=0.017453292519943295)
"""
from __future__ import annotations

import abc
import dataclasses
import math
from dataclasses import dataclass
from functools import partial
from types import MappingProxyType
from typing import ClassVar, Mapping, NamedTuple, cast

import numpy as np

from .._numeric import TAU, as_float, as_seed, optional, positive, project, runs, wrap
from .._numeric.intervals import EDGE, contains
from .._typing import FloatArray
from ..models.arm import ArmModel
from . import budget, dp, objectives, search, serial
from .feasible import FeasibleSet, FeasibleSets, draw, eps_grid, feasible_sets, intersect_sets
from .objectives import DEFAULT_GRID_STEP, FULL_TURN

__all__ = ["Policy", "Problem", "Context", "Choice", "Constant", "MidRange", "CoupledPolicy", "Manipulability",
           "LimitMargin", "Maximize", "RandomPerSample", "DEFAULT_EPS_RATE", "DEFAULT_GRID_STEP", "DEFAULT_SMOOTH",
           "DEFAULT_LIMIT_MARGIN"]

#: Default bound on |d eps / dt| (rad/s) of the rate-bounded policies.
DEFAULT_EPS_RATE = 1.0
#: Default margin (rad) the coupled policies keep off every joint limit where the feasible set allows it: 1 deg.
#: Without it the manipulability optimum rides ON a limit (q3 4e-11 rad off it on eq. 43 with the LWA limits),
#: where any following error of the controller leaves the limits.
DEFAULT_LIMIT_MARGIN = math.radians(1.0)
DEFAULT_SMOOTH = dp.DEFAULT_SMOOTH
#: Weight of the normalised manipulability in the second pass of "limits".
LIMITS_TIE_WEIGHT = 0.1


@dataclass(frozen=True, eq=False)
class Problem:
    """What :meth:`Policy.choose` chooses from: built by :func:`redkin.planning.track` for every n.

    Attributes
    ----------
    arm : ArmModel
    t : ndarray, (N,)
        s; the policy's time: the sample times, or with ``rest`` the path-paced
        time ``tau`` (the rate bound holds in it).
    points : ndarray, (N, 3)
        The path's targets (m) at the samples (also :attr:`P`).
    feasible : FeasibleSet
        The branch's feasible set of phi (N, d) at every sample, every constraint
        of the call cut in: :class:`redkin.planning.feasible.FeasibleSets` (the exact
        eps intervals, d = 1) or :class:`redkin.planning.search.PhiSets` (d >= 2).
    branch : (base, elbow)
    rate : float or None
        rad/s; the bound on every |dphi_k/dt| the policy runs with (None: none).
    times : ndarray, (N,)
        s; the real sample times (where moving obstacles are).
    phi0 : ndarray, (d,) or None
        rad; where phi starts (``phi=`` or ``start``'s phi), d >= 2 only.
    rounds : int
        Pattern-search rounds per sample of :func:`redkin.planning.search.maximize`.
    self_collision : bool
        Whether the track was asked to avoid self-collision (its ``self_collision=``):
        the feasible sets are then already cut to the self-collision-free eps where
        some exist; a policy that measures clearance counts the arm itself too.
    emptied : mapping or None
        None: ``feasible`` holds the call's constraints but not the policy's own
        (:meth:`Policy.cuts`; the policy cuts them in itself). A mapping (what
        :func:`redkin.planning.track` passes, d = 1): ``feasible`` is already every
        constraint combined (:func:`redkin.planning.feasible.combine`, the policy's
        cuts included) and this maps each kind to the samples (N,) bool it emptied.
    """

    arm: ArmModel
    t: np.ndarray
    points: np.ndarray
    feasible: FeasibleSet
    branch: tuple
    rate: float | None
    times: np.ndarray
    phi0: np.ndarray | None = None
    rounds: int = 3
    self_collision: bool = False
    emptied: Mapping | None = None

    @property
    def P(self) -> np.ndarray:
        """The targets (N, 3) m (= :attr:`points`)."""
        return self.points

    @property
    def d(self) -> int:
        """The number of redundant parameters per sample, n - 2 (1 for the paper's arm: eps)."""
        return self.feasible.d

    @property
    def eps_sets(self) -> FeasibleSets:
        """``feasible`` as what it is for d = 1: the exact eps intervals (:class:`FeasibleSets`)."""
        if self.d != 1:
            raise ValueError(f"eps_sets: a problem of {self.d} redundant parameters has no eps intervals")
        return cast(FeasibleSets, self.feasible)


@dataclass(frozen=True)
class Context:
    """What a track call adds to a policy (:meth:`Policy.bind`): ``obstacles`` (Scene or None), ``margin`` (m or None)."""

    obstacles: object = None
    margin: float | None = None


class Choice(NamedTuple):
    """What :meth:`Policy.choose` returns.

    Attributes
    ----------
    phi : ndarray, (N, d) or (N,) for d = 1
        rad, inside each sample's feasible set; NaN where the policy has no
        feasible phi (the sample is invalid). For the paper's arm (d = 1) eps,
        (N,) or (N, 1).
    jumps : tuple of int
        Samples where the policy itself moved eps faster than its rate bound
        (a widened DP window); :func:`track` adds every step that outran it.
    params : mapping
        JSON-ready values the report lists beside the policy's parameters
        (e.g. the eps a :class:`Constant` drew).
    hold : ndarray, (N,) or None
        rad; the eps at which the IK status of a sample without eps is reported;
        None: the last valid eps before it, else the next one, else 0.
    q : ndarray, (N, 4) or None
        rad; the policy's own configurations, used instead of the IK at eps (a
        resolved-rate baseline that integrates q and drifts off the path); None: the IK.
    """

    phi: np.ndarray
    jumps: tuple = ()
    params: Mapping = MappingProxyType({})
    hold: np.ndarray | None = None
    q: np.ndarray | None = None

    @property
    def eps(self) -> np.ndarray:
        """The last parameter (the tool's angle phi_n, eps for n = 3), (N,) rad."""
        a = np.asarray(self.phi, dtype=float)
        return a if a.ndim == 1 else a[:, -1]


class Policy(abc.ABC):
    """How the redundant parameters phi are chosen along a sampled path; frozen dataclasses holding their parameters.

    A subclass sets :attr:`name` and implements :meth:`choose`. Rate-bounded
    policies have a field ``eps_rate`` (rad/s): :func:`track` then lists the
    steps that outran it in :attr:`Trajectory.jumps`. The other methods have
    defaults that fit a policy without obstacles or a DP. See docs/trajectory.md,
    "Adding a policy".

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> from redkin.planning.feasible import feasible_sets
    >>> arm, t = powercube(), np.linspace(0.0, 3.0, 4)
    >>> P = paths.eq43()(t)
    >>> problem = Problem(arm, t, P, feasible_sets(arm, P), (1, 1), None, t)
    >>> Constant(eps=-0.5).choose(problem).eps.tolist()
    [-0.5, -0.5, -0.5, -0.5]
    """

    #: The registered name (:data:`redkin.planning.POLICIES`); also what reports print.
    name: ClassVar[str] = ""
    #: Bound on |d eps/dt| (rad/s), or None: no bound (overridden by an ``eps_rate`` field).
    eps_rate: float | None = None

    @abc.abstractmethod
    def choose(self, problem: Problem) -> Choice:
        """phi along the path, inside ``problem.feasible`` (see :class:`Problem`); returns a :class:`Choice`."""

    def bind(self, context: Context) -> "Policy":
        """The policy with what the track call adds (obstacles, margin); default: itself (it uses neither)."""
        return self

    def scene(self, context: Context) -> tuple:
        """``(scene, margin)`` the trajectory is measured against: the call's (this policy avoids nothing)."""
        return context.obstacles, context.margin

    def refuse(self, d: int, torque_limits: bool = False) -> str | None:
        """Why this policy cannot choose d redundant parameters (with eq. 47's torque cut), or None: it can."""
        return None

    def cuts(self, problem: Problem) -> dict:
        """The policy's own constraints as sets (d = 1): kind -> FeasibleSets (:data:`~redkin.planning.feasible.CUT_ORDER`),
        which :func:`redkin.planning.track` intersects with the call's; default none."""
        return {}

    def follows_sets(self) -> bool:
        """Whether the eps it returns lies in ``problem.feasible`` (the torque pass may smooth it there); default True."""
        return True

    def pins_start(self) -> bool:
        """Whether ``track(..., start=q)`` may fix the first sample's eps to the one nearest ``q``'s (d = 1)."""
        return True

    def rate(self, t: FloatArray) -> float | None:
        """The rate bound (rad/s) it runs with at sample times ``t`` (default its ``eps_rate``)."""
        return self.eps_rate

    def with_rate(self, rate: float | None) -> "Policy":
        """This policy with its ``eps_rate`` field set to ``rate`` (itself if it has no such field)."""
        return dataclasses.replace(self, eps_rate=rate) if "eps_rate" in self.options() else self  # type: ignore[type-var]

    def work(self, size: "budget.Size") -> dict:
        """The work of choosing phi at ``size.samples`` samples (:func:`redkin.planning.budget.work`): bytes, DP moves."""
        return budget.work(size)

    @classmethod
    def options(cls) -> tuple:
        """The parameter names the policy takes (its dataclass fields)."""
        return tuple(f.name for f in dataclasses.fields(cls)) if dataclasses.is_dataclass(cls) else ()

    def __str__(self):
        return self.name


# ---------------------------------------------------------------------------------------------
# parameter checks
# ---------------------------------------------------------------------------------------------
# the vocabulary of redkin._numeric.checks: InputTypeError for a wrong type, ValueError naming the unit
_number = as_float
_finite_or_none = optional(as_float, unit="rad")
_rate = partial(positive, name="eps_rate", unit="rad/s", finite=False)      # inf: no bound
_seed = as_seed


def _prefer(v):
    if v is None:
        return None
    try:
        e0, w = v
    except (TypeError, ValueError):
        raise ValueError(f"prefer must be (eps0, weight): a preferred eps (rad) and a weight >= 0, got {v!r}") from None
    e0 = _number(e0, "prefer's eps0", "rad")
    w = _number(w, "prefer's weight", "per rad^2")
    if not (math.isfinite(e0) and math.isfinite(w) and w >= 0):
        raise ValueError(f"prefer must be (eps0, weight) with eps0 finite and weight >= 0, got {v!r}")
    return (e0, w)


def _set(obj, **values):
    for k, v in values.items():
        object.__setattr__(obj, k, v)


# ---------------------------------------------------------------------------------------------
# the policies
# ---------------------------------------------------------------------------------------------
@serial.register
@dataclass(frozen=True)
class Constant(Policy):
    """eps fixed along the path; samples where it leaves the feasible set are invalid.

    Parameters
    ----------
    eps : float, optional
        rad. If None, one uniform draw from the feasible set at the first
        reachable sample (the paper's "eps is randomly obtained"), seeded by ``seed``.
    seed : int, optional
        Seed of that draw (unused when ``eps`` is given).

    Notes
    -----
    The trajectory's ``params["eps"]`` is the value held, wrapped to (-pi, pi].

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> powercube().track(paths.eq43(), 0.1, Constant(eps=-0.5)).info.values["eps"]
    -0.5
    """

    eps: float | None = None
    seed: int | None = None
    name: ClassVar[str] = "constant"

    def __post_init__(self):
        _set(self, eps=_finite_or_none(self.eps, "eps"), seed=_seed(self.seed))

    def refuse(self, d: int, torque_limits: bool = False) -> str | None:
        if d >= 2 and self.eps is not None:
            return "give phi= (n - 2 link angles, rad) for an arm of n >= 4 links"
        return None

    def pins_start(self) -> bool:
        return self.eps is None                          # its own eps: start gives only the branch

    def work(self, size: budget.Size) -> dict:
        return budget.work(size, "constant")

    def choose(self, problem: Problem) -> Choice:
        if problem.d >= 2:
            PHI, params = search.constant(problem, self.seed)
            return Choice(PHI, params=params)
        t, (IV, n) = problem.t, problem.eps_sets
        params = {}
        eps = self.eps
        if eps is None:
            first = np.flatnonzero(n > 0)[:1]
            rng = np.random.default_rng(self.seed)
            eps = float(draw(FeasibleSets(IV[first], n[first]), rng)[0]) if first.size else 0.0
            params.update(drawn=True, seed=self.seed)
        eps = float(wrap(eps))                           # the value the trajectory holds, in (-pi, pi]
        params["eps"] = eps
        E = np.full(t.size, eps)
        E = np.where(contains(E, IV), E, np.nan)         # outside the closed feasible set: invalid
        return Choice(E, params=params, hold=np.full(t.size, eps))


@serial.register
@dataclass(frozen=True)
class RandomPerSample(Policy):
    """A fresh uniform draw from the feasible set at every sample: the strawman (docs/errata.md, E12).

    Parameters
    ----------
    seed : int, optional
        Seed of the draws.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> tr = powercube().track(paths.eq43(), 0.01, RandomPerSample(seed=0))
    >>> bool(tr.valid.all()), tr.report()["continuity"]["ok"]
    (True, False)
    """

    seed: int | None = None
    name: ClassVar[str] = "random-per-sample"

    def __post_init__(self):
        _set(self, seed=_seed(self.seed))

    def work(self, size: budget.Size) -> dict:
        return budget.work(size, "random")

    def choose(self, problem: Problem) -> Choice:
        if problem.d >= 2:
            PHI, params = search.random_per_sample(problem, self.seed)
            return Choice(PHI, params=params)
        return Choice(draw(problem.eps_sets, np.random.default_rng(self.seed)), params={"seed": self.seed})


@serial.register
@dataclass(frozen=True)
class MidRange(Policy):
    """The middle of the feasible interval holding eps (the most room to the limits that bound it).

    eps follows that middle at no more than ``eps_rate``; on a full-circle set
    (nothing bounds eps) it is kept.

    Parameters
    ----------
    start : float, optional
        rad; where eps starts at the first sample of each run of reachable
        samples: the interval holding it (else the nearest one) is the one
        followed (default: the widest interval).
    eps_rate : float
        Bound on |d eps/dt| (rad/s), > 0.
    prefer : (eps0, weight), optional
        A preferred eps (rad) and its weight >= 0: the target in the interval is
        ``(middle + weight * eps0) / (1 + weight)`` (the minimiser of
        ``(eps - middle)^2 + weight (eps - eps0)^2``, eps0 taken in the turn nearest
        the middle), clipped to the interval; on a full circle eps moves that
        fraction of the way to eps0.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> powercube().track(paths.eq43(), 0.5, MidRange(start=0.3), self_collision=False).eps.tolist()   # full circle
    [0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3]
    """

    start: float | None = None
    eps_rate: float = DEFAULT_EPS_RATE
    prefer: tuple | None = None
    name: ClassVar[str] = "mid-range"

    def __post_init__(self):
        _set(self, start=_finite_or_none(self.start, "start"), eps_rate=_rate(self.eps_rate),
             prefer=_prefer(self.prefer))

    def refuse(self, d: int, torque_limits: bool = False) -> str | None:
        if d >= 2 and (self.start is not None or self.prefer is not None):
            return ("MidRange(start=, prefer=) hold an eps (n = 3); for n >= 4 give phi= / start= (a "
                    "configuration) and phi_range=")
        return None

    def work(self, size: budget.Size) -> dict:
        return budget.work(size, "mid-range")

    def choose(self, problem: Problem) -> Choice:
        if problem.d >= 2:
            PHI, params = search.mid_range(problem)
            return Choice(PHI, params=params)
        return Choice(_follow_middle(problem.t, problem.feasible, self.start, self.eps_rate, self.prefer))


def _follow_middle(t, feasible, eps0, eps_rate, prefer=None):
    """Follow the middle of the interval holding eps at <= eps_rate rad/s."""
    IV, n_iv = feasible
    eps = np.full(t.size, np.nan)
    for a, b in runs(n_iv > 0):
        ivs = [IV[i, :n_iv[i]].tolist() for i in range(a, b)]
        if eps0 is None:
            lo, hi = max(ivs[0], key=lambda v: v[1] - v[0])
            e = 0.5 * (lo + hi)
        else:
            e = float(project(np.array([[eps0]]), IV[a:a + 1])[0][0, 0])
        for i in range(a, b):
            best = None
            for lo, hi in ivs[i - a]:
                full = hi - lo >= TAU - 4 * EDGE
                u = lo + (e - lo) % TAU                       # e moved into [lo, lo + 2 pi)
                lo_u, hi_u = e - (u - lo), e - (u - lo) + (hi - lo)
                if full:
                    d, target, lim = 0.0, e, None
                elif u <= hi:
                    d, target, lim = 0.0, 0.5 * (lo_u + hi_u), (lo_u, hi_u)
                else:
                    up = lo_u + TAU - e                       # distance to the next interval start
                    down = e - hi_u
                    if down <= up:
                        d, target, lim = down, 0.5 * (lo_u + hi_u), (lo_u, hi_u)
                    else:
                        d, target, lim = up, 0.5 * (lo_u + hi_u) + TAU, (lo_u + TAU, hi_u + TAU)
                if best is None or d < best[0]:
                    best = (d, target, lim)
            _, target, lim = best
            if prefer is not None:
                p0, wp = prefer
                if lim is None:
                    target = e + wp / (1 + wp) * float(wrap(p0 - e))
                else:
                    target = (target + wp * (target + float(wrap(p0 - target)))) / (1 + wp)
            if i > a:
                step = eps_rate * (t[i] - t[i - 1])
                target = min(max(target, e - step), e + step)
            if lim is not None:
                lo_l, hi_l = lim
                if hi_l - lo_l > 4 * EDGE:
                    lo_l, hi_l = lo_l + EDGE, hi_l - EDGE
                target = min(max(target, lo_l), hi_l)
            e = target
            eps[i] = e
    return eps


@dataclass(frozen=True)
class CoupledPolicy(Policy):
    """Maximise an objective along the path with ``|d eps/dt| <= eps_rate``: the grid DP of :mod:`redkin.planning.dp`.

    Subclasses set :attr:`objective` and may override :meth:`then` (a second
    pass among the paths that reach the best smallest objective).

    Parameters
    ----------
    eps_rate : float
        Bound on |d eps/dt| (rad/s), > 0; ``inf``: no coupling, the per-sample
        optimum (:func:`redkin.planning.objectives.best_eps`).
    grid_step : float
        eps grid of the DP (rad), must divide 2 pi into at least 8 cells.
    smooth : float
        Total width (s) of the eps smoothing filter, >= 0 (0: none).
    prefer : (eps0, weight), optional
        A preferred eps (rad) and its weight >= 0 per rad^2: the DP maximises
        ``objective / max(objective) - weight * angdiff(eps, eps0)^2`` (weight 1: one
        radian off eps0 costs as much as the objective's whole best value), e.g.
        ``prefer=(0.0, 0.5)`` to keep the tool near horizontal.
    limit_margin : float
        rad, >= 0 (default :data:`DEFAULT_LIMIT_MARGIN`, 1 deg): eps is chosen
        where every limited joint is at least this far inside its limits (the
        exact feasible set of the arm with its limits narrowed), except at
        samples where no such eps exists (there, the whole feasible set). 0:
        ride on the limits when the objective asks for it.
    """

    eps_rate: float = DEFAULT_EPS_RATE
    grid_step: float = DEFAULT_GRID_STEP
    smooth: float = DEFAULT_SMOOTH
    prefer: tuple | None = None
    limit_margin: float = DEFAULT_LIMIT_MARGIN
    #: What is maximised (set by the subclass).
    objective: ClassVar[objectives.Objective] = None  # type: ignore[assignment]  # set by subclasses (__post_init__)

    def __post_init__(self):
        if self.objective is None:
            raise TypeError(f"{type(self).__name__} is a base class: subclass it and set objective")
        smooth = _number(self.smooth, "smooth", "s")
        if not (math.isfinite(smooth) and smooth >= 0):
            raise ValueError(f"smooth must be >= 0 (s), got {self.smooth!r}")
        step = _number(self.grid_step, "grid_step", "rad")
        eps_grid(step)                                   # ValueError unless it divides 2 pi
        margin = _number(self.limit_margin, "limit_margin", "rad")
        if not (math.isfinite(margin) and margin >= 0):
            raise ValueError(f"limit_margin must be >= 0 (rad), got {self.limit_margin!r}")
        _set(self, eps_rate=_rate(self.eps_rate), grid_step=step, smooth=smooth, prefer=_prefer(self.prefer),
             limit_margin=margin)

    #: Passes of the DP over the knots (reachability + sum; "limits" adds its second pass).
    passes: ClassVar[int] = 2

    def then(self, branch: tuple[int, int]) -> tuple | None:
        """Second-pass objectives ``((weight, Objective), ...)``, or None for a plain sum."""
        return None

    def refuse(self, d: int, torque_limits: bool = False) -> str | None:
        if d >= 2:
            why = {"grid_step": "the DP eps grid is for n = 3; for n >= 4 the first sample's grid is grid= points "
                                "per angle",
                   "smooth": "the DP smoothing is for n = 3 (the local search of n >= 4 is continuous by construction)",
                   "prefer": "a preferred eps is for n = 3; restrict the angles with phi_range= / eps_range=",
                   "limit_margin": "the limit margin of the DP is for n = 3; use policy 'limits' or phi_range="}
            for f, v in (("grid_step", DEFAULT_GRID_STEP), ("smooth", DEFAULT_SMOOTH), ("prefer", None),
                         ("limit_margin", DEFAULT_LIMIT_MARGIN)):
                if getattr(self, f) != v:
                    return f"option {f!r} does not apply to an arm of {d + 2} links: {why[f]}"
        return None

    def rate(self, t: FloatArray) -> float | None:
        return budget.dp_eps_rate(self.eps_rate, t, self.grid_step)

    def work(self, size: budget.Size) -> dict:
        if size.d >= 2:
            return budget.work(size, "maximize")
        return budget.dp_work(size, self.eps_rate, self.grid_step, self.passes)

    def margin_sets(self, arm: ArmModel, P: FloatArray, branch: tuple[int, int]) -> FeasibleSets | None:
        """The exact eps sets where every limited joint is ``limit_margin`` inside its limits (None: no margin)."""
        lim = np.array(arm.limits, dtype=float)
        span = lim[:, 1] - lim[:, 0]
        m = self.limit_margin
        limited = span < FULL_TURN
        if m <= 0 or not limited.any():
            return None
        mid = 0.5 * (lim[:, 0] + lim[:, 1])
        narrow = np.where(limited[:, None], np.stack([np.minimum(lim[:, 0] + m, mid), np.maximum(lim[:, 1] - m, mid)],
                                                     axis=1), lim)
        return feasible_sets(arm.with_limits(narrow), P, branch)

    def inside_margin(self, arm: ArmModel, P: FloatArray, feasible: FeasibleSets, branch: tuple[int, int]
                      ) -> FeasibleSets:
        """``feasible`` cut to where every limited joint is ``limit_margin`` inside its limits (kept where empty)."""
        inner = self.margin_sets(arm, P, branch)
        return feasible if inner is None else intersect_sets(feasible, inner, fallback=True)

    def cuts(self, problem: Problem) -> dict:
        if problem.d != 1:
            return {}
        inner = self.margin_sets(problem.arm, problem.points, problem.branch)
        return {} if inner is None else {"limit_margin": inner}

    def choose(self, problem: Problem) -> Choice:
        if problem.d >= 2:
            PHI, params = search.maximize(problem, self.objective)
            return Choice(PHI, params=params)
        arm, t, P, branch = problem.arm, problem.t, problem.points, problem.branch
        feasible = problem.eps_sets if problem.emptied is not None else \
            self.inside_margin(arm, P, problem.eps_sets, branch)
        eps, jumps = dp.coupled(arm, t, P, feasible, branch, self.objective, self.eps_rate, self.grid_step,
                                self.smooth, then=self.then(branch), prefer=self.prefer)
        return Choice(eps, tuple(jumps))


@serial.register
@dataclass(frozen=True)
class Manipulability(CoupledPolicy):
    """Maximise the sum over the samples of Yoshikawa's manipulability, eq. (45), over the feasible eps.

    The feasible set holds the joint limits of eq. (47); its torque bound comes with
    ``track(..., torque_limits=True)`` (:mod:`redkin.planning.torque`, errata E20).
    Parameters as :class:`CoupledPolicy`.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> tr = powercube().track(paths.eq43(), 0.1, Manipulability())      # and off its own body (the default)
    >>> round(float(tr.manipulability.mean()), 5), tr.report()["eps"]["max_rate"] <= 1.0
    (0.01012, True)
    """

    name: ClassVar[str] = "manipulability"
    objective: ClassVar[objectives.Objective] = objectives.Manipulability()


@serial.register
@dataclass(frozen=True)
class LimitMargin(CoupledPolicy):
    """Maximise the smallest normalised joint-limit margin along the path (:class:`objectives.LimitMargin`).

    Among the eps paths that reach it, maximise the sum of the margin with q3
    also kept off the branch's singular ends q3 = 0 and |q3| = pi, plus
    :data:`LIMITS_TIE_WEIGHT` x the normalised manipulability. Parameters as
    :class:`CoupledPolicy`.

    Examples
    --------
    >>> import math
    >>> from redkin import powercube, paths
    >>> arm = powercube().with_limits([(-math.pi, math.pi)] + [(-2.2, 2.2)] * 3)
    >>> margin = [arm.track(paths.eq43(), 0.1, p, self_collision=False).report()["margin_min"]
    ...           for p in (LimitMargin(), MidRange())]
    >>> [round(m, 4) for m in margin]
    [0.0152, 0.0145]
    """

    name: ClassVar[str] = "limits"
    objective: ClassVar[objectives.Objective] = objectives.LimitMargin()
    passes: ClassVar[int] = 3

    def then(self, branch: tuple[int, int]) -> tuple | None:
        return ((1.0, objectives.LimitMargin(elbow=branch[1])), (LIMITS_TIE_WEIGHT, objectives.Manipulability()))


@serial.register
@dataclass(frozen=True)
class Maximize(CoupledPolicy):
    """Maximise the sum of any objective along the path: the DP of :class:`CoupledPolicy` on ``objective``.

    ``objective`` is an :class:`redkin.planning.objectives.Objective`, a name of
    :data:`redkin.planning.objectives.OBJECTIVES`, or a function
    ``f(arm, q) -> (...)`` (larger is better; vectorised: ``q`` is (..., 4), index
    joints as ``q[..., j]``). ``track(arm, path, dt, f)`` builds this policy from
    a function. Its name in reports is ``"maximize <objective name>"``. Not in
    :data:`POLICIES` (the CLI cannot pass a function). Other parameters as
    :class:`CoupledPolicy`.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> arm = powercube()
    >>> tr = arm.track(paths.eq43(), 0.1, lambda arm, q: -q[..., 3] ** 2)   # keep q4 small (and the arm off itself)
    >>> rms = lambda x: float(np.sqrt(np.mean(x ** 2)))
    >>> tr.policy.name, round(rms(tr.q[:, 3]), 3), round(rms(arm.track(paths.eq43(), 0.1).q[:, 3]), 3)
    ('maximize <lambda>', 1.648, 1.749)
    """

    objective: object = None  # type: ignore[misc,assignment]  # Maximize: the objective is a field

    def __post_init__(self):
        if self.objective is None:
            raise TypeError("Maximize needs objective=: an Objective, its name, or a function f(arm, q) -> (...)")
        obj = objectives.objective_from(self.objective)
        _set(self, objective=obj, name=f"maximize {obj.name}")
        super().__post_init__()

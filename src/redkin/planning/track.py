"""Trajectory tracking with chosen, continuous redundant parameters, for every n (paper §4, eqs. 43-47).

One pipeline: :func:`track` samples a :class:`redkin.planning.Path` at ``t = start,
start + dt, ..., end``, resolves the start, the branch and ``rest``, asks the
policy for its work and refuses too much (:mod:`redkin.planning.budget`), builds
the :class:`~redkin.planning.policies.Problem` (the feasible set of the redundant
parameters phi (N, d), d = n - 2, every constraint of the call cut in, the rate
bound), lets the policy choose phi inside it (:meth:`Policy.choose`) and builds the
one :class:`redkin.planning.Trajectory` (:func:`redkin.planning.assemble.assemble`).

Only the feasible set depends on n: the exact eps intervals of the paper's arm
(d = 1, :func:`redkin.planning.feasible.feasible_sets`, where the policies run
the DP of :mod:`redkin.planning.dp`), or the IK of the branch at phi for n >= 4
(:class:`redkin.planning.search.PhiSets`, where they run the searches of
:mod:`redkin.planning.search`).

``eps_range=(lo, hi)`` cuts every sample's feasible set before the policy
chooses ("tool within 20 deg of horizontal"); ``start=q_now`` starts where the
arm is: its branch, and the feasible eps nearest its eps at the first sample;
``branch="auto"`` takes the branch with the most feasible samples.
"""
from __future__ import annotations

import dataclasses
import inspect
import math
from typing import Any, Callable, Mapping

import numpy as np

from .._numeric import as_joints, positive, runs, wrap
from .._typing import ArrayLike, Branch, FloatArray
from ..kinematics import forward, inverse, nlink
from ..obstacles import FLOOR, Scene, as_scene
from ..obstacles.freeset import free_sets
from ..models.arm import ArmModel
from ..obstacles.margin import DEFAULT_MARGIN, check_margin
from . import budget, search, torque
from .assemble import assemble
from .dp import box3
from .feasible import CUT_ORDER, FeasibleSets, combine, feasible_sets_all, intersect_sets, pack, range_cut
from .objectives import DEFAULT_GRID_STEP, Objective
from .paths import Path, as_path, path_time
from .policies import DEFAULT_EPS_RATE, DEFAULT_SMOOTH, Choice, Context, Policy, Problem
from .registry import policy_from
from .trajectory import TrackInfo, Trajectory

__all__ = ["track", "TORQUE_SCALES", "self_free"]

#: Fractions of the torque limits the eps cut of ``track(..., torque_limits=True)`` tries, in order.
TORQUE_SCALES = (1.0, 0.9, 0.8, 0.7, 0.6)
#: Width (s) of the box filter (three passes) that smooths the torque-bounded eps path.
TORQUE_SMOOTH = 0.1


def _pick_branch(sets):
    """The index of the branch with the most feasible samples (ties: the larger total measure, then BRANCHES order).

    ``sets``: the four branches' feasible sets (any :class:`redkin.planning.feasible.FeasibleSet`, every n).
    """
    scores = [(int(np.count_nonzero(fs.nonempty())), float(fs.measure().sum())) for fs in sets]
    return max(range(4), key=lambda k: (scores[k][0], scores[k][1], -k)), scores


def self_free(arm, P, feasible, branch, scene=None):
    """``feasible`` cut to the eps where the arm does not hit itself or the floor, kept whole where none exists.

    ``P`` (N, 3) m, ``feasible`` the branch's FeasibleSets, ``scene`` None or a
    Scene (only its ``floor`` is used: the obstacles are the clearance policy's
    business). Returns ``(sets, none)``: the cut FeasibleSets and the mask (N,) of
    the samples where every feasible eps self-collides (there the plain set).
    The cut is exact (:func:`redkin.obstacles.freeset.free_sets` with no obstacles).

    Examples
    --------
    >>> import numpy as np
    >>> from redkin import powercube, paths
    >>> from redkin.planning.feasible import feasible_sets
    >>> arm, P = powercube(), paths.eq43()(np.linspace(0, 3, 7))
    >>> cut, none = self_free(arm, P, feasible_sets(arm, P, (1, 1)), (1, 1))
    >>> bool((cut.measure() <= feasible_sets(arm, P, (1, 1)).measure() + 1e-12).all()), int(none.sum())   # the ends
    (True, 2)
    """
    cut = _self_cut(arm, P, branch, scene)
    none = (intersect_sets(feasible, cut).counts == 0) & (feasible.counts > 0)
    return intersect_sets(feasible, cut, fallback=True), none


def _self_cut(arm, P, branch, scene=None):
    """The exact eps sets (FeasibleSets) of ``branch`` where the arm misses itself and the floor (of ``scene``)."""
    floor_scene = Scene([], FLOOR if scene is None else scene.floor)
    k = inverse.branch_index(branch)
    free, _ = free_sets(arm, P, floor_scene, 0.0, branches=[k])
    return pack([list(f[k]) for f in free])


def _at_rest(path, t):
    speed = path.speed(t[[0, -1]])
    peak = float(path.speed(t).max())
    return bool(peak > 0 and speed[0] <= 1e-4 * peak and speed[1] <= 1e-4 * peak)


def _takes_problem(policy):
    """ValueError unless ``policy.choose`` takes the one Problem (a policy written for the former 5-argument form)."""
    try:
        params = list(inspect.signature(policy.choose).parameters.values())
    except (TypeError, ValueError):
        return policy
    needed = [p for p in params if p.default is p.empty and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    if len(needed) > 1:
        raise ValueError(f"{type(policy).__name__}.choose takes one argument, the Problem (problem.arm, .t, .points, "
                         f".feasible, .branch, .d): def choose(self, problem); see docs/trajectory.md, 'Adding a policy'")
    return policy


def _policy(policy, options, n, eps_range) -> tuple[Policy, Any]:
    """The policy object and, for d != 1, the checked search options (one place for both)."""
    if n == 3:
        return _takes_problem(policy_from(policy, **options)), None
    opts, seed = search.search_options(options, n, eps_range)
    if isinstance(policy, str) and policy in ("constant", "random-per-sample"):     # a name's own seed
        policy = policy_from(policy, seed=seed)
    elif seed is not None:
        raise ValueError("seed= goes with policy 'constant' or 'random-per-sample'")
    else:
        policy = policy_from(policy)
    return _takes_problem(policy), opts


def track(arm: ArmModel, path: Path | Callable[[FloatArray], ArrayLike], dt: float = 0.01,
          policy: Policy | str | Objective | Callable[..., ArrayLike] = "manipulability",
          branch: Branch | str | None = None, *, duration: float | None = None,
          eps_range: tuple[float, float] | None = None, start: ArrayLike | None = None,
          rest: str | bool = "auto", progress: Callable[[str], object] | None = None,
          torque_limits: bool = False, obstacles: Scene | None = None, margin: float | None = None,
          retime: bool | Mapping = False,
          self_collision: bool = True, **options: Any) -> Trajectory:
    """Track a Cartesian path with chosen, continuous redundant parameters on one IK branch (paper §4, eqs. 43-47).

    For the paper's arm (n = 3 links) the parameter is eps; for an arm of n links
    the policies choose the n - 2 link angles phi with ``|dphi/dt| <= phi_rate``
    (:mod:`redkin.planning.search`; options ``phi``, ``phi_rate``, ``phi_range``,
    ``grid``, ``rounds``, ``seed``; ``eps_range`` restricts the tool's angle phi_n).
    The result is a Trajectory with q (N, 1 + n) and ``phi`` (N, n - 2).

    Parameters
    ----------
    arm : ArmModel
    path : Path or callable
        A :class:`redkin.paths.Path`, or a callable ``t -> (..., 3)`` (m) with ``duration``.
    dt : float
        Sample step (s), > 0; samples ``t = start, start + dt, ..., end`` inclusive.
    policy : Policy, str, Objective or callable
        How eps is chosen: a :class:`redkin.planning.policies.Policy` object, or
        a name of :data:`redkin.planning.POLICIES` with its ``options``
        (built by :func:`redkin.planning.policy_from`), or what to
        maximise: a function ``f(arm, q) -> (...)`` (larger is better) or an
        Objective (:class:`redkin.planning.policies.Maximize`).
    branch : (base, elbow), int, "auto" or None
        The IK branch, never switched. None (default): the branch of ``start``
        if given, else :data:`redkin.kinematics.DEFAULT_BRANCH`. ``"auto"``: the
        branch with the most feasible samples (then the larger total measure of the feasible
        set, rad^(n-2); for n >= 4 on the search grid of ``grid`` points per angle);
        ``traj.info.branch_choice`` reports the counts.
    duration : float, optional
        Duration (s) when ``path`` is a plain callable.
    eps_range : (lo, hi), optional
        rad; only eps in this range (mod 2 pi) are feasible, for every policy:
        e.g. ``(-0.35, 0.35)`` keeps the tool within 20 deg of horizontal.
        Samples with no eps left are invalid.
    start : array_like, (1 + n,), optional
        rad; where the arm is now (a number with ``policy="mid-range"`` is that
        policy's own ``start``, as before). The branch (unless given) is the one of
        ``start`` (:func:`redkin.kinematics.nlink.branch_of_n`) and the first sample's
        eps is the feasible eps nearest ``start``'s eps (q2 + q3 + q4; for n >= 4 the
        search starts at ``start``'s phi), so that the trajectory starts where the arm
        is if the path starts at its end point (a ``Constant`` with its own ``eps``
        keeps it: ``start`` then gives only the branch); unlimited joints are
        unwrapped to start next to ``start``. ``traj.info.start`` holds that eps
        (phi) and the distance (m) from ``arm.position(start)`` to the path's first point.
    rest : "auto", bool
        True: eps keeps to the path's pace: the policy's rate bound is scaled by
        the end point's speed over its peak speed (the policy sees the time
        ``tau = integral |p'| / max |p'| dt``), so eps, and with it every joint,
        is at rest wherever the end point is (a rest-to-rest ``profile=`` path
        starts and ends with q̇ = 0). ``"auto"`` (default): True if the path
        starts and ends at rest (its speed there below 1e-4 of its peak);
        ``traj.info.rest`` is then True. False: the rate bound in seconds.
    progress : callable, optional
        ``progress(text)`` is called as each stage starts (feasible sets, eps, IK, derivatives).
    torque_limits : bool
        True: eq. (47) in full: eps is chosen only where the joint torques
        (inverse dynamics, :mod:`redkin.dynamics`) stay within ``arm.torque_limits``
        (:func:`redkin.planning.torque.torque_cut`, intersected with every other
        constraint; for n >= 4 the phi search's sets, :meth:`PhiSets.with_torque`;
        the cut is tightened to 90%, 80%, 70% of the limits while the trajectory still
        exceeds them), for every policy (``"repulsive"``, which integrates q: checked
        and flagged). ``traj.info.torque`` says the scale used, how many
        samples still exceed a limit and where no eps met the bound.
    obstacles : Scene, optional
        The obstacles (:class:`redkin.obstacles.Scene`, a shape, a list of
        shapes or a scene file): ``"clearance"`` and ``"repulsive"`` avoid them
        (:mod:`redkin.planning.avoidance`); with any policy the trajectory's
        ``clearance`` (m) is measured against them, moving ones at each sample's time.
    margin : float, optional
        m; the clearance floor of ``"clearance"`` (default 0.02), and the
        line the report draws.
    self_collision : bool
        True (default): for n = 3 every policy that chooses eps chooses
        it where the arm does not hit its own column, its non-adjacent links or
        the floor (:mod:`redkin.obstacles.selfcollision`; the floor of
        ``obstacles``, else z = 0), at every sample where such an eps exists:
        the Problem's feasible sets are cut (:func:`self_free`;
        ``traj.info.self_collision["unavoidable"]`` lists the others), and the
        trajectory's flags check it. A Constant with its own ``eps`` keeps it
        (and is flagged where it collides). For n >= 4 links the phi sets of the search are cut
        likewise (:class:`redkin.planning.search.PhiSets`, at the samples whose phi grid has a
        self-collision-free point; ``unavoidable`` lists the others), and the flags check it.
    retime : bool or mapping
        True: the tracked trajectory is retimed along its joint path, the fastest within
        the arm's speed, acceleration and torque limits from rest to rest
        (:meth:`Trajectory.retime`, TOPP-RA); a mapping: its options (``speed``, ``accel``,
        ``torque``, ``jerk``, ``dt``). ``params["retime"]`` has the new and the original duration.
    **options
        The named policy's parameters, e.g. ``eps=`` (rad) and ``seed=`` of
        ``"constant"``, ``eps_rate=`` (rad/s; ``inf`` = the per-sample optimum),
        ``grid_step=`` (rad), ``smooth=`` (s), ``prefer=(eps0, weight)`` and
        ``limit_margin=`` (rad) of the coupled policies; for n >= 4 the search's
        (:data:`redkin.planning.search.SEARCH_OPTIONS`). A rate bound that lets eps
        move half a turn or more per sample step is taken as ``inf``
        (:func:`redkin.planning.budget.dp_eps_rate`).

    Notes
    -----
    The work is estimated before it starts and refused past the bounds of
    :mod:`redkin.planning.budget` (memory, DP size, search size, at least 3 samples):
    ValueError saying what to change.

    Every constraint of the call is intersected per sample in the set the policy
    chooses in (:func:`redkin.planning.feasible.combine`, d = 1): joint limits,
    ``eps_range``, self-collision, the obstacles by ``margin`` (``"clearance"``),
    the torque cut, ``limit_margin``, and the eps-rate bound. Where one empties a
    sample's set, ``traj.info.emptied`` lists the sample under that kind; ``eps_range``
    leaves it invalid, any other is given up there only (the trajectory's flags show it).

    Returns
    -------
    Trajectory
        t (N,) s, q (N, 1 + n) rad, eps (N,) rad, phi (N, n - 2) rad, qd, qdd,
        validity and the IK status per sample.

    Raises
    ------
    ValueError
        A bad dt, branch, path, policy name or option (the message names it); a
        policy that cannot run on this arm (:meth:`Policy.refuse` says why).
    TypeError
        ``policy`` is neither a Policy nor a str; an option of the wrong type.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> tr = track(powercube(), paths.eq43(), dt=0.05, policy="constant", eps=-0.5)
    >>> tr
    Trajectory('eq43', policy='constant', branch=(+1, +1), samples=61, dt=0.05 s, valid=61/61, ok=0/61)
    >>> bool(abs(tr.eps - -0.5).max() < 1e-12)
    True
    >>> tr = track(powercube("lwa"), paths.eq43(), 0.05, branch="auto")
    >>> tr.branch, tr.info.branch_choice["feasible_samples"]
    ((1, 1), [41, 18, 41, 6])
    >>> tr = track(powercube(), paths.eq43(), 0.05, eps_range=(-0.35, 0.35))   # tool within 20 deg of horizontal
    >>> bool(tr.valid.all()), bool(abs(tr.eps).max() <= 0.35)
    (True, True)
    >>> from redkin.models import ArmModel
    >>> arm = ArmModel(0.3, (0.3, 0.3, 0.2, 0.15))                            # n = 4: phi = (phi3, phi4)
    >>> tr = track(arm, paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 1.0), dt=0.05)
    >>> tr.q.shape, tr.phi.shape, bool(tr.valid.all()), tr.report()["phi"]["max_rate"] <= 1.0
    ((21, 5), (21, 2), True, True)
    """
    if retime is not False and retime is not None:   # track, then retime along the chosen joint path
        opts = {} if retime is True else dict(retime)
        return track(arm, path, dt, policy, branch, duration=duration, eps_range=eps_range, start=start, rest=rest,
                     progress=progress, torque_limits=torque_limits, obstacles=obstacles, margin=margin,
                     self_collision=self_collision, **options).retime(**opts)
    n = len(arm.links)
    d = n - 2
    options = dict(options)
    if start is not None and np.ndim(start) == 0:
        if policy != "mid-range" or d != 1:
            raise ValueError(f"start must be where the arm is, a configuration ({1 + n},) (rad), got {start!r}")
        options["start"], start = start, None           # mid-range's own start value (rad), as before
    policy, opts = _policy("manipulability" if policy is None else policy, options, n, eps_range)
    dt = positive(dt, "dt")
    if opts is not None:                                # the search's rate bound: phi_rate, else the policy's
        rate = opts.rate if opts.rate is not None else policy.eps_rate if policy.eps_rate is not None \
            else DEFAULT_EPS_RATE
        if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
            raise ValueError(f"phi_rate must be a positive finite number (rad/s), got {rate!r}")
        policy = policy.with_rate(float(rate))
        rate = float(rate)
    reason = policy.refuse(d, bool(torque_limits))
    if reason:
        raise ValueError(reason)
    if d != 1 and obstacles is not None:
        raise ValueError(f"obstacles= is for the paper's arm (n = 3: the collision-free eps sets and the link "
                         f"capsules); the clearance of an arm of {n} links is not computed")
    context = Context(None if obstacles is None else as_scene(obstacles),
                      None if margin is None else check_margin(margin))
    policy = policy.bind(context)
    scene, margin = policy.scene(context)
    auto = isinstance(branch, str)
    if auto and branch != "auto":
        raise ValueError(f"branch must be (base, elbow), an index 0-3, 'auto' or None; got {branch!r}")
    if start is not None:
        start = as_joints(start, n=1 + n, name="start")
        if start.shape != (1 + n,):
            raise ValueError(f"start must be one configuration ({1 + n},) (rad), got shape {start.shape}")
    path = as_path(path, duration)
    step = progress if progress is not None else (lambda text: None)
    t = path.times(dt)
    size = budget.Size(t) if opts is None else budget.Size(t, d, opts.grid, opts.rounds, 4 if auto else 0)
    budget.check(path, t, dt, policy, size, scene, bool(self_collision))   # refuses too little / too much work first
    if opts is None:                                    # the DP's rate bound (half a turn per step: unbounded)
        bound = policy.rate(t)
        run_policy = policy.with_rate(bound) if bound != policy.eps_rate else policy
    else:
        bound, run_policy = rate, policy
    unbounded = bound is not None and math.isinf(bound) and policy.eps_rate is not None \
        and math.isfinite(policy.eps_rate)
    P = np.asarray(path(t), dtype=float)
    if not np.all(np.isfinite(P)):
        i = int(np.flatnonzero(~np.all(np.isfinite(P), axis=1))[0])
        raise ValueError(f"path {path.name!r} is NaN or infinite at t = {t[i]!r} s")
    if rest == "auto":
        rest = _at_rest(path, t)
    elif not isinstance(rest, (bool, np.bool_)):
        raise ValueError(f"rest must be 'auto', True or False, got {rest!r}")
    tau = path_time(path, t) if rest else t
    extra: dict[str, Any] = {}
    phi0 = None
    sets: tuple
    feasible: Any
    self_cut = (FLOOR if scene is None else scene.floor) if self_collision and d >= 2 and policy.pins_start() else False
    if d == 1:
        step("feasible eps sets")
        whole = feasible_sets_all(arm, P)                # reach and joint limits; then eps_range
        sets = tuple(range_cut(w, eps_range) for w in whole)
    elif auto:
        step("feasible phi sets")
        sets = tuple(search.PhiSets(arm, P, b, opts.ranges, opts.grid) for b in inverse.BRANCHES)  # reach only
    if auto:
        k, scores = _pick_branch(sets)
        branch = inverse.BRANCHES[k]
        extra["branch_choice"] = {"mode": "auto", "feasible_samples": [c for c, _ in scores],
                                  "measure": [m for _, m in scores]}
    if not auto:
        if branch is None:
            branch = nlink.branch_of_n(arm, start) if start is not None else inverse.DEFAULT_BRANCH
        branch = inverse.parse_branch(branch)  # type: ignore[arg-type]  # not "auto" here
    if d == 1:
        feasible = plain = sets[inverse.branch_index(branch)]  # type: ignore[arg-type]  # parsed above
        cuts = {"eps_range": plain if eps_range is not None else None}
        if self_collision:
            step("self-collision-free eps sets")
            own = _self_cut(arm, P, branch, scene)
            none = (intersect_sets(plain, own).counts == 0) & (plain.counts > 0)
            extra["self_collision"] = {"unavoidable": [int(i) for i in np.flatnonzero(none)]}
            if policy.pins_start():                     # a Constant's own eps is kept; the flags say where it hits
                cuts["self_collision"] = own
        cuts.update(run_policy.cuts(Problem(arm, tau, P, plain, branch, bound, t, None, 3,  # type: ignore[arg-type]
                                            bool(self_collision))))
    else:
        if not d:
            feasible = None
        elif auto:                                      # the reach sets the branch was chosen on, cut once
            feasible = sets[inverse.branch_index(branch)]  # type: ignore[arg-type]  # parsed above
            if self_cut is not False:
                feasible = feasible.with_self_collision(self_cut)
        else:
            feasible = search.PhiSets(arm, P, branch, opts.ranges, opts.grid, self_cut)  # type: ignore[arg-type]
        if self_collision:                              # the phi sets are cut where the grid has a free point
            extra["self_collision"] = {"unavoidable": [i for i in range(t.size)
                                                       if feasible.unavoidable(i)]  # type: ignore[union-attr]
                                       if d else None}                                # (None only when d = 0)
        phi0 = np.asarray(opts.phi, dtype=float) if opts.phi is not None else \
            np.cumsum(start[1:])[2:] if start is not None else None
    if start is not None:
        info: dict[str, object] = {"q": [float(v) for v in start], "branch": list(nlink.branch_of_n(arm, start)),
                "offset": float(np.linalg.norm(forward.position(arm, start) - P[0]))}
        if d == 1:
            e_now = float(wrap(start[1:].sum()))
            if feasible.counts[0] > 0 and policy.pins_start():
                e0 = float(plain.nearest(np.full(t.size, e_now))[0])    # where the arm is, even if it self-collides
                info["eps"] = e0
            else:
                info["eps"] = None
            extra["start"] = info
        else:
            start_info = info
    if d == 1:
        if rest:
            extra["rest"] = True
        if scene is not None:
            extra["obstacles"] = scene.to_dict()          # JSON-ready; Trajectory.clearance reads it back
            extra["margin"] = float(DEFAULT_MARGIN if margin is None else margin)
        base: dict[str, object] = {"eps_rate": float(DEFAULT_EPS_RATE if bound is None else bound),
                "grid_step": float(getattr(policy, "grid_step", DEFAULT_GRID_STEP)),
                "smooth": float(getattr(policy, "smooth", DEFAULT_SMOOTH))}
    else:
        base = {"eps_rate": bound, "phi_rate": bound, "grid": opts.grid, "rest": bool(rest)}
    tolerance = float(getattr(policy, "grid_step", DEFAULT_GRID_STEP))
    e0 = extra.get("start", {}).get("eps")

    def constrained(torque_set=None):
        """(d = 1) every constraint combined, eq. (47)'s ``torque_set`` too, the start pinned: (sets, emptied)."""
        fs, emptied = combine(whole[inverse.branch_index(branch)],
                              [(kind, torque_set if kind == "torque" else cuts.get(kind)) for kind in CUT_ORDER],
                              tau, bound)
        if e0 is not None:                              # the first sample: exactly where the arm is
            IV, c = fs.intervals.copy(), fs.counts.copy()
            IV[0] = np.nan
            IV[0, 0] = (e0, e0)
            c[0] = 1
            fs = FeasibleSets(IV, c)
        return fs, emptied

    def build(feasible, emptied=None, given=None):
        """Choose phi on ``feasible`` (or take ``given``) and assemble the trajectory; ``emptied`` by kind."""
        step(f"{'eps' if d == 1 else 'phi'} ({policy.name})")
        if given is None:
            problem = Problem(arm, tau, P, feasible, branch, bound, t, phi0, opts.rounds if opts else 3,
                              bool(self_collision) and d == 1, emptied if d == 1 else None)
            choice = run_policy.choose(problem) if d else Choice(np.zeros((t.size, 0)))
        else:
            choice = given
        params = {**base, **choice.params, **extra}
        gone = {} if emptied is None else {k: [int(i) for i in np.flatnonzero(v)] for k, v in emptied.items() if v.any()}
        if gone:                                           # d >= 2: the search's own too (both lists)
            own = params.get("emptied", {})
            params["emptied"] = {**own, **{k: sorted(set(own.get(k, ())) | set(v)) for k, v in gone.items()}}
        if unbounded:
            params["eps_rate"] = float(policy.eps_rate)
            params["eps_rate_unbounded"] = True            # the bound allows half a turn per step: no coupling
        tr = assemble(arm, path, t, P, choice, branch, policy, dt, start=start, rate=run_policy.eps_rate,
                      tolerance=tolerance, ranges=opts.ranges if opts else (), params=params, progress=step)
        if start is not None and d != 1 and tr.valid[0]:
            params["start"] = dict(start_info, phi=[float(v) for v in tr.phi[0]])
            tr = dataclasses.replace(tr, info=TrackInfo.from_dict(params))
        return tr

    if d == 1:
        if not torque_limits:
            return build(*constrained())
        room = constrained()[0]
        cut_at = lambda scale: constrained(torque.torque_cut(arm, path, t, dt, branch, scale))
        return _torque_bounded(arm, t, dt, cut_at, room if policy.follows_sets() else None, build)
    if not torque_limits or feasible is None:
        return build(feasible)
    cut_at = lambda scale: _phi_torque(feasible, feasible.with_torque(path, t, dt, scale))
    return _torque_bounded(arm, t, dt, cut_at, None, build)


def _phi_torque(plain, cut):
    """(d >= 2) the torque-cut PhiSets and the samples it emptied (a feasible grid point, none within the bound:
    there the bound is given up, as for d = 1, and the sample listed)."""
    none = np.array([plain.grid(i).shape[0] > 0 and cut.grid(i).shape[0] == 0 for i in range(len(plain))])
    return cut.exempt(none), {"torque": none}


def _torque_bounded(arm, t, dt, cut_at, room, build):
    """Eq. (47)'s torque bound: choose in the sets ``cut_at(scale)`` (every constraint, and the phi whose torque,
    phi held, is within ``scale`` x the limits), tighten the scale while the built trajectory (where phi moves
    too) still exceeds them. ``room`` (d = 1, a policy whose eps lies in its sets): the sets without the torque
    cut, inside which the eps path is smoothed; None: no smoothing."""
    from .. import dynamics
    tries = []
    best = None
    width = max(3, int(round(TORQUE_SMOOTH / dt)))
    for scale in TORQUE_SCALES:
        cut, emptied = cut_at(scale)
        tr = build(cut, emptied)
        none = emptied["torque"]
        if room is not None:
            # the eps path rides on the cut's moving boundary, with kinks (large q̈): smooth it over
            # TORQUE_SMOOTH s inside every other constraint (the cut's margin leaves it room)
            e = np.array(tr.eps)
            for a, b in runs(tr.valid):
                e[a:b] = box3(e[a:b], width)
            e = np.where(tr.valid, room.nearest(e), np.nan)
            tr = build(cut, emptied, Choice(e, tr.jumps, {k: v for k, v in tr.params.items()
                                                          if k not in ("eps_rate", "grid_step", "smooth")}))
        chk = dynamics.torque_check(arm, tr.tau)
        bad = int(np.count_nonzero(chk.violated.any(axis=1)))
        tries.append({"scale": scale, "violations": bad, "no_eps": int(none.sum())})
        if best is None or bad < best[1]:
            best = (tr, bad, none, scale)
        if bad == 0:
            break
    tr, bad, none, scale = best
    info = {"scale": scale, "violating_samples": bad, "ok": bad == 0, "tries": tries,
            "no_eps_spans": [[float(t[i]), float(t[j - 1])] for i, j in runs(none)]}
    return dataclasses.replace(tr, info=dataclasses.replace(tr.info, torque=info))

"""The explorer's sliders: per redundant parameter, its feasible track, its first value and its best value.

An arm of n planar links has d = n - 2 redundant parameters, the absolute link
angles ``phi = (phi_3, ..., phi_n)`` (rad, :func:`redkin.kinematics.ik`; for
n = 3 ``phi = (eps,)``, the paper's eps). The viewer shows one slider per
parameter. What a slider's track is and how the "best" buttons search depends
on one property of the arm, its number of redundant parameters d, read in one
place (:func:`space`):

* d = 1 (:data:`EXACT`): the track is the exact feasible eps set of the branch
  (:func:`redkin.redundancy.redundant_range`), with a scene also the exact
  collision-free set (:func:`redkin.obstacles.freeset.free_range`); the best eps
  is :func:`redkin.best_eps` (golden section on the intervals); the first eps is
  the middle of the longest (collision-free) interval.
* d != 1 (:data:`SAMPLED`): the track of phi_k is the set of phi_k on a grid of
  :data:`TRACK_STEP` (0.5 deg) over [-180, 180) where the IK of the branch is
  valid with the other phi held at their values; a run of valid samples is the
  interval from its first to its last sample (rad). The best phi: a grid of
  :func:`best_grid_step` (10 deg for n <= 5, coarser above so that the grid has
  <= :data:`GRID_POINTS` points), then Nelder-Mead (SciPy) from the best grid
  point inside the feasible set. The first phi is the best manipulability. No
  scenes: :func:`redkin.obstacles.clearance` takes the four bodies of n = 3.

No viser here (tests/viz/test_tracks.py, tests/viz/test_explorer.py).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._numeric import TAU
from ..kinematics import forward, inverse
from ..obstacles import clearances
from ..obstacles.freeset import free_range
from ..planning import optimum
from ..planning.objectives import margins
from ..redundancy import redundant_range

__all__ = ["EXACT", "SAMPLED", "space", "scene_error", "feasible_intervals", "free_intervals", "phi_tracks",
           "run_intervals", "best_grid_step", "objective_values", "track_segments", "TRACK_STEP", "GRID_POINTS"]

#: Resolution of the sampled tracks (rad): 0.5 deg.
TRACK_STEP = math.radians(0.5)
#: The most grid points the "best phi" search evaluates before refining.
GRID_POINTS = 50_000


def _ik(arm, p, phi, branch):
    """The IK of one branch at the redundant parameters ``phi`` (..., d) (rad): :func:`redkin.kinematics.ik`."""
    base, elbow = branch
    return inverse.ik(arm, p, base=base, elbow=elbow, phi=phi)


def feasible_intervals(arm, p, branch) -> tuple:
    """The exact feasible eps intervals (rad) of one branch at ``p`` (n = 3): :func:`redkin.redundancy.redundant_range`.

    Examples
    --------
    >>> from redkin import powercube
    >>> [tuple(round(v, 4) for v in ab) for ab in feasible_intervals(powercube("lwa"), (0.45, 0, 0.35), (1, -1))]
    [(-1.8766, -0.6193)]
    """
    return tuple(redundant_range(arm, p).intervals(branch))


def free_intervals(arm, p, branch, scene, margin=0.0, t=0.0) -> tuple:
    """The collision-free eps intervals (rad) of one branch at ``p``: feasible and clearance >= ``margin`` (m).

    :func:`redkin.obstacles.freeset.free_range` with the obstacles at time ``t`` (s).

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.obstacles import Scene, Sphere
    >>> iv = free_intervals(powercube("lwa"), (0.45, 0, 0.35), (1, -1), Scene([Sphere((0.3, 0, 0.62), 0.06)]))
    >>> [tuple(round(v, 4) for v in ab) for ab in iv]
    [(-0.8662, -0.6193)]
    """
    return tuple(tuple(float(v) for v in ab) for ab in free_range(arm, p, scene, margin, t=t).intervals(branch))


def run_intervals(grid, ok) -> tuple:
    """Runs of True in ``ok`` over the sorted ``grid`` (rad) as (first, last) sample pairs.

    Examples
    --------
    >>> run_intervals(np.arange(6.0), np.array([0, 1, 1, 0, 1, 1], bool))
    ((1.0, 2.0), (4.0, 5.0))
    """
    ok = np.asarray(ok, dtype=bool)
    d = np.diff(np.concatenate([[0], ok.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return tuple((float(grid[a]), float(grid[b])) for a, b in zip(starts, ends))


def phi_tracks(arm, p, phi, branch) -> tuple:
    """Per slider k, the sampled feasible phi_k (rad intervals) with the other phi held at ``phi``.

    Sampled on a :data:`TRACK_STEP` grid over [-pi, pi); a track is () where no sample is valid.

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> arm = ArmModel(0.30, (0.30, 0.30, 0.20, 0.15))
    >>> [[tuple(round(math.degrees(v), 1) for v in ab) for ab in t] for t in phi_tracks(arm, (0.5, 0, 0.4), (0, 0), (1, -1))]
    [[(-180.0, 179.5)], [(-180.0, 179.5)]]
    """
    g = -math.pi + TRACK_STEP * np.arange(int(round(TAU / TRACK_STEP)))
    out = []
    for k in range(len(phi)):
        PHI = np.tile(np.asarray(phi, dtype=float), (g.size, 1))
        PHI[:, k] = g
        out.append(run_intervals(g, _ik(arm, np.broadcast_to(np.asarray(p, float), (g.size, 3)), PHI, branch).ok))
    return tuple(out)


def track_segments(intervals) -> tuple:
    """The intervals on the slider's track [-pi, pi]: an interval that passes pi is split in two (rad).

    Examples
    --------
    >>> [tuple(round(v, 3) for v in s) for s in track_segments([(3.0, 3.5), (-1.0, 0.5)])]
    [(-3.142, -2.783), (-1.0, 0.5), (3.0, 3.142)]
    """
    out = []
    for lo, hi in intervals:
        lo, hi = float(lo), float(hi)
        if hi - lo >= TAU - 1e-15:
            return ((-math.pi, math.pi),)
        if hi <= math.pi:
            out.append((lo, hi))
        else:
            out.append((lo, math.pi))
            out.append((-math.pi, hi - TAU))
    return tuple(sorted(out))


def objective_values(arm, q, objective) -> np.ndarray:
    """The objective at joints ``q`` (..., 1 + n): "manipulability" (m^3) or "limits" (rad, smallest margin).

    "limits": the smallest distance of a limited joint to its nearest limit (rad),
    +inf where no joint is limited.

    Examples
    --------
    >>> from redkin import powercube
    >>> round(float(objective_values(powercube("lwa"), [0.0, 0.5, -1.0, 0.2], "limits")), 4)
    0.97
    """
    q = np.asarray(q, dtype=float)
    if objective == "manipulability":
        return np.asarray(forward.manipulability(arm, q), dtype=float)
    if objective == "limits":
        m = margins(arm, q) * (arm.limits[:, 1] - arm.limits[:, 0])
        with np.errstate(all="ignore"):
            return np.where(np.isnan(m).all(axis=-1), np.inf, np.nanmin(np.where(np.isnan(m), np.inf, m), axis=-1))
    raise ValueError(f"objective must be 'manipulability' or 'limits', got {objective!r}")


def best_grid_step(n) -> float:
    """The grid step (rad) of the "best phi" search for n links: 10 deg, coarser when (360/step)^(n-2) > 50 000.

    Examples
    --------
    >>> [round(math.degrees(best_grid_step(n)), 2) for n in (4, 5, 6, 8)]
    [10.0, 10.0, 30.0, 60.0]
    """
    m = n - 2
    per = 36
    while per ** m > GRID_POINTS:
        per -= 1
    while 360 % per and per > 1:                # a step that divides the turn
        per -= 1
    return math.radians(360.0 / per)


def _value(arm, p, phi, branch, objective):
    phi = np.asarray(phi, dtype=float)
    sol = _ik(arm, np.broadcast_to(np.asarray(p, float), phi.shape[:-1] + (3,)), phi, branch)
    ok = np.asarray(sol.ok) & np.isfinite(sol.q).all(axis=-1)
    v = objective_values(arm, np.where(ok[..., None], sol.q, 0.0), objective)
    return np.where(ok, v, -np.inf)


def _longest(intervals):
    lo, hi = max(intervals, key=lambda ab: ab[1] - ab[0])
    return (0.5 * (lo + hi),)


@dataclasses.dataclass(frozen=True)
class _Exact:
    """d = 1: exact eps intervals, scenes, golden-section best (see the module docstring)."""

    scenes = True
    note = ""
    #: How the panel lists the tracks: a heading line (none here) and one row per slider.
    heading = ""
    row = "feasible {name} on this branch: {intervals}"

    def names(self, arm) -> tuple:
        return ("ε",)

    def tracks(self, arm, p, phi, branch) -> tuple:
        return (feasible_intervals(arm, p, branch),)

    def free_tracks(self, arm, p, branch, scene, margin, t) -> tuple:
        return (free_intervals(arm, p, branch, scene, margin, t),)

    def start(self, arm, p, branch, scene, margin):
        """The middle of the longest collision-free (with a scene) or feasible interval of ``branch``; None if none."""
        if scene is not None and len(scene):
            iv = free_range(arm, p, scene, margin).intervals(branch)
        else:
            iv = redundant_range(arm, p).intervals(branch)
        return _longest(iv) if iv else None

    def best(self, arm, p, phi, branch, objective, scene=None, margin=0.0, t=0.0):
        k = inverse.branch_index(branch)
        if objective == "clearance":
            if scene is None or not len(scene):
                raise ValueError("objective 'clearance' needs a scene with obstacles")
            objective = lambda arm_, q: clearances(arm_, q, scene, t=t).min(axis=(-2, -1))  # noqa: E731
            ranges = [None]
        elif scene is None:
            ranges = [None]
        else:
            ranges = [None if b - a >= TAU - 1e-12 else (a, b)
                      for a, b in free_intervals(arm, p, branch, scene, margin, t)]
        best = None
        for rng_ in ranges:
            r = optimum.best_eps(arm, p, objective, branch=branch, eps_range=rng_)
            if math.isfinite(r.value[k]) and (best is None or r.value[k] > best[1]):
                best = (float(r.eps[k]), float(r.value[k]))
        return None if best is None else (best[0],)


@dataclasses.dataclass(frozen=True)
class _Sampled:
    """d != 1: sampled tracks, grid + Nelder-Mead best, no scenes (see the module docstring)."""

    scenes = False
    note = f" (the others held; sampled every {math.degrees(TRACK_STEP):g}°)"
    heading = f"feasible, the others held ({math.degrees(TRACK_STEP):g}° samples):"
    row = "{name}: {intervals}"

    def names(self, arm) -> tuple:
        return tuple(f"φ{k}" for k in range(3, arm.n_links + 1))

    def tracks(self, arm, p, phi, branch) -> tuple:
        return phi_tracks(arm, p, phi, branch)

    def free_tracks(self, arm, p, branch, scene, margin, t) -> tuple:
        raise scene_error(arm)

    def start(self, arm, p, branch, scene, margin):
        """The best manipulability of ``branch`` from phi = 0; None where no grid point is valid."""
        return self.best(arm, p, (0.0,) * (arm.n_links - 2), branch, "manipulability")

    def best(self, arm, p, phi, branch, objective, scene=None, margin=0.0, t=0.0):
        """Grid of :func:`best_grid_step`, then Nelder-Mead from the best grid point (kept where valid and not
        worse); None if no grid point is valid. d = 0: ``phi`` if valid. "limits" on an arm with no limited
        joint: ``phi`` if valid (every valid phi is as good)."""
        if objective == "clearance" or scene is not None:
            raise scene_error(arm)
        m = arm.n_links - 2
        now = np.asarray(phi, dtype=float)
        if m == 0:
            return tuple(phi) if bool(_ik(arm, p, now, branch).ok) else None
        h = best_grid_step(arm.n_links)
        g = -math.pi + h * np.arange(int(round(TAU / h)))
        PHI = np.stack(np.meshgrid(*([g] * m), indexing="ij"), axis=-1).reshape(-1, m)
        PHI = np.concatenate([PHI, now[None]])                    # the current phi competes too
        v = _value(arm, p, PHI, branch, objective)
        if not (v > -np.inf).any():
            return None
        if v[-1] == np.inf:                          # no joint limited ("limits"): the current phi is as good as any
            return tuple(phi)
        k = int(np.argmax(v))
        x0, best = PHI[k], float(v[k])
        if best < np.inf:
            from scipy.optimize import minimize

            def f(x):
                val = float(_value(arm, p, x, branch, objective))
                return -val if math.isfinite(val) else 1e6

            res = minimize(f, x0, method="Nelder-Mead",
                           options={"xatol": 1e-7, "fatol": 1e-12, "maxiter": 400 * m, "initial_simplex":
                                    x0 + np.vstack([np.zeros(m), 0.5 * h * np.eye(m)])})
            if res.fun < 1e6 and -res.fun >= best:
                x0 = res.x
        return tuple(float(x) for x in x0)


#: The sliders of an arm with one redundant parameter (n = 3 links: eps).
EXACT = _Exact()
#: The sliders of an arm with d != 1 redundant parameters (n = 2 and n >= 4 links).
SAMPLED = _Sampled()


def space(arm):
    """The sliders' logic of ``arm``: :data:`EXACT` for one redundant parameter (n = 3 links), else :data:`SAMPLED`.

    The one place the explorer and the viewer tell the arms apart (by their number
    of redundant parameters, ``arm.n_links - 2``).

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.models import ArmModel
    >>> space(powercube()) is EXACT, space(ArmModel(0.3, (0.3, 0.3, 0.2, 0.1))) is SAMPLED
    (True, True)
    """
    return EXACT if arm.n_links - 2 == 1 else SAMPLED


def scene_error(arm) -> ValueError:
    """The error (returned, for ``raise``) a scene gets on an arm whose sliders take none (:data:`SAMPLED`)."""
    n = arm.n_links
    return ValueError(f"scene: obstacles need an arm of 3 planar links (redkin.obstacles.clearance takes 4 joints); "
                      f"this arm has {n}")

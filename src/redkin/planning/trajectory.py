"""The :class:`Trajectory` value type: what :func:`redkin.planning.track` returns (paper §4).

:func:`track` samples a :class:`redkin.paths.Path` at ``t = start, start + dt, ..., end``,
chooses eps(t) inside the feasible set of one IK branch (computed by
:func:`redkin.redundancy.redundant_ranges`), solves the closed-form IK
(:func:`redkin.inverse.ik`) on that branch only and returns a
:class:`Trajectory`: joint angles, eps, finite-difference velocities and
accelerations, validity with reasons, and a report of limits and smoothness.

The eps policies (``policy=``) and how the coupled ones link the samples are
described in :mod:`redkin.policies`.

Joint angles are unwrapped along the trajectory on joints whose limits span a
full turn (the default [-pi, pi] means "no limit"), so no joint jumps by 2 pi;
joints with narrower limits keep the value inside them.
"""
from __future__ import annotations

import contextlib
import copy
import csv
import functools
from dataclasses import dataclass, field

import numpy as np

from .._io import atomic_file
from .._numeric import merge_runs as _merge
from .._numeric import runs as _runs
from ..kinematics import forward, inverse
from .paths import Path
from .policies import DEFAULT_EPS_RATE, margins, min_margin

#: A step bound (rad) above this means the step is next to a singularity: reported, not tested.
SINGULAR_BOUND = 0.5

__all__ = ["Trajectory", "SINGULAR_BOUND"]


# ---------------------------------------------------------------------------------------------
# the value type
# ---------------------------------------------------------------------------------------------
def _span_reason(status):
    """Why a run of samples is invalid: each failing condition with how many samples it holds at."""
    n = status.size
    parts = []
    for bit in inverse.Status:
        if bit & inverse.INVALID and bit.bit_count() == 1:
            c = int(np.count_nonzero(status & int(bit)))
            if c:
                parts.append((c, inverse.describe(bit)))
    if not parts:
        return "no feasible eps on this branch"
    parts.sort(key=lambda v: -v[0])
    return "; ".join(text if c == n else f"{text} ({c} of {n} samples)" for c, text in parts)


def _fd(q, t, ok):
    """np.gradient of q (N, ...) w.r.t. t on each run of valid samples; NaN elsewhere."""
    out = np.full(q.shape, np.nan)
    for a, b in _runs(ok):
        if b - a >= 2:
            out[a:b] = np.gradient(q[a:b], t[a:b], axis=0)
        else:
            out[a:b] = 0.0
    return out


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A joint trajectory tracking a Cartesian path on one IK branch.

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
        else 0 rad) — which joint or the reach failed.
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
    arm, path, policy, branch, dt, params
        What was tracked and how.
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
    policy: str
    branch: tuple
    dt: float
    params: dict = field(default_factory=dict)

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
        |d eps/dt| (default: the trajectory's ``eps_rate`` parameter): the
        first-order step of q, doubled for the second-order terms. It depends
        on dt, the path's speed and the rate bound only, not on the eps chosen,
        so an eps that jumps (a random draw per sample) exceeds it. Infinite at
        a singularity of Ja (where eps is not a coordinate of the self-motion).
        """
        w = float(self.params.get("eps_rate", DEFAULT_EPS_RATE) if eps_rate is None else eps_rate)
        if not np.isfinite(w):
            w = DEFAULT_EPS_RATE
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
        """Validity, limits and smoothness, JSON-ready (SI units: s, rad, rad/s, rad/s^2, m^3).

        Computed once per trajectory (it takes an SVD per sample); each call returns a fresh copy.

        Keys: ``path, policy, branch, dt, samples, valid_fraction``,
        ``invalid_spans`` (list of ``{t_start, t_end, samples, reason}``),
        ``jumps`` (``{t, max_step, d_eps}``), per joint ``max_step`` (largest |dq|
        between consecutive valid samples), ``peak_speed``, ``peak_accel``,
        ``speed_limit``, ``min_margin`` (None on unlimited joints);
        ``speed_exceeded`` (``{joint, t_start, t_end, peak}``), ``min_margin``
        overall as ``margin_min``, ``manipulability`` (mean, min, max),
        ``eps`` (min, max, max_rate) and ``continuity`` (max |dq| / step bound over
        the tested steps; steps whose bound exceeds :data:`SINGULAR_BOUND` are next
        to a singularity and only counted, with their largest |dq|).
        """
        return copy.deepcopy(self._report)

    @functools.cached_property
    def _report(self) -> dict:
        t, ok = self.t, self.ok
        pair = ok[:-1] & ok[1:]
        dq = np.abs(np.diff(self.q, axis=0))[pair]
        nanmax = lambda a, axis=0: np.where(np.all(np.isnan(a), axis=axis), np.nan,  # noqa: E731
                                            np.nanmax(np.where(np.isnan(a), -np.inf, a), axis=axis)) if a.size else np.full(a.shape[1:], np.nan)
        max_step = nanmax(dq) if dq.size else np.full(4, np.nan)
        speed = np.abs(self.qd)
        peak_speed = nanmax(speed)
        peak_accel = nanmax(np.abs(self.qdd))
        mg = margins(self.arm, self.q)
        min_margin = [None if np.all(np.isnan(mg[:, j])) else float(np.nanmin(mg[:, j])) for j in range(4)]
        spans = []
        for a, b in _runs(~ok):
            spans.append({"t_start": float(t[a]), "t_end": float(t[b - 1]), "samples": int(b - a),
                          "reason": _span_reason(self.status[a:b])})
        exceeded = []
        for j in range(4):
            lim = float(self.arm.speed_limits[j])
            for a, b in _merge(_runs(np.nan_to_num(speed[:, j]) > lim), gap=max(2, round(0.05 / self.dt))):
                exceeded.append({"joint": f"q{j + 1}", "t_start": float(t[a]), "t_end": float(t[b - 1]),
                                 "peak": float(np.max(speed[a:b, j])), "limit": lim})
        bound = self.step_bound()
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.max(np.abs(np.diff(self.q, axis=0)), axis=1) / bound
        checked = pair.copy()
        checked[[i - 1 for i in self.jumps]] = False      # listed separately, under "jumps"
        # next to a singularity of (J; eps) the first-order bound exceeds any useful size: such steps
        # are not tested against it but counted, with their largest |dq|, as near-singular
        singular = checked & ~(np.nan_to_num(bound, nan=np.inf) <= SINGULAR_BOUND)
        steps = np.max(np.abs(np.diff(self.q, axis=0)), axis=1)
        ratio = ratio[checked & ~singular & np.isfinite(ratio)]
        M = self.manipulability[ok]
        e = self.eps[ok]
        erate = np.abs(np.diff(self.eps) / np.diff(t))[pair]
        f = lambda v: None if v is None or not np.isfinite(v) else float(v)  # noqa: E731
        marg = self.margin[ok]
        return {
            "path": self.path.name, "policy": self.policy, "branch": list(self.branch), "dt": self.dt,
            "samples": int(t.size), "duration": float(t[-1] - t[0]), "valid_fraction": float(ok.mean()),
            "invalid_spans": spans,
            "jumps": [{"t": float(t[i]), "max_step": f(np.max(np.abs(self.q[i] - self.q[i - 1]))),
                       "d_eps": f(self.eps[i] - self.eps[i - 1])} for i in self.jumps],
            "max_step": [f(v) for v in max_step], "peak_speed": [f(v) for v in peak_speed],
            "peak_accel": [f(v) for v in peak_accel], "speed_limit": [f(v) for v in self.arm.speed_limits],
            "speed_exceeded": exceeded, "min_margin": min_margin,
            "margin_min": f(np.nanmin(marg)) if marg.size and not np.all(np.isnan(marg)) else None,
            "manipulability": {"mean": f(M.mean()) if M.size else None, "min": f(M.min()) if M.size else None,
                               "max": f(M.max()) if M.size else None},
            "eps": {"min": f(e.min()) if e.size else None, "max": f(e.max()) if e.size else None,
                    "max_rate": f(erate.max()) if erate.size else None},
            "continuity": {"max_ratio": f(ratio.max()) if ratio.size else None,
                           "ok": bool(ratio.size == 0 or ratio.max() <= 1.0),
                           "near_singular_steps": int(singular.sum()),
                           "near_singular_max_step": f(steps[singular].max()) if singular.any() else None},
            "params": {k: (f(v) if isinstance(v, float) else v) for k, v in self.params.items()},
        }

    def summary(self) -> str:
        """The report as a text table."""
        r = self.report()
        g = lambda v, fmt="{:.4g}": "-" if v is None else fmt.format(v)  # noqa: E731
        lines = [f"{self.path.name}: policy {self.policy}, branch ({self.branch[0]:+d}, {self.branch[1]:+d}), "
                 f"dt {self.dt:g} s, {r['samples']} samples, valid {100 * r['valid_fraction']:.1f}%",
                 f"manipulability mean {g(r['manipulability']['mean'])} m^3 (min {g(r['manipulability']['min'])}), "
                 f"eps in [{g(r['eps']['min'])}, {g(r['eps']['max'])}] rad, max |deps/dt| {g(r['eps']['max_rate'])} rad/s, "
                 f"min joint-limit margin {g(r['margin_min'])}",
                 "joint  max|dq| rad  peak|qd| rad/s  limit rad/s  peak|qdd| rad/s^2  min margin",
                 "-----  -----------  --------------  -----------  -----------------  ----------"]
        for j in range(4):
            lines.append(f"q{j + 1:<4d}  {g(r['max_step'][j]):>11}  {g(r['peak_speed'][j]):>14}  "
                         f"{g(r['speed_limit'][j]):>11}  {g(r['peak_accel'][j]):>17}  {g(r['min_margin'][j], '{:.3f}'):>10}")
        c = r["continuity"]
        lines.append(f"continuity: max |dq| / step bound = {g(c['max_ratio'], '{:.3f}')} "
                     f"({'ok' if c['ok'] else 'EXCEEDED'})")
        if c["near_singular_steps"]:
            lines.append(f"  not tested: {c['near_singular_steps']} steps next to a singularity (step bound > "
                         f"{SINGULAR_BOUND:g} rad), largest |dq| there {g(c['near_singular_max_step'])} rad")
        for s in r["invalid_spans"]:
            lines.append(f"invalid {s['t_start']:.3f}-{s['t_end']:.3f} s ({s['samples']} samples): {s['reason']}")
        for s in r["speed_exceeded"][:8]:
            lines.append(f"speed limit exceeded: {s['joint']} {s['t_start']:.3f}-{s['t_end']:.3f} s, "
                         f"peak {s['peak']:.3f} > {s['limit']:g} rad/s")
        if len(r["speed_exceeded"]) > 8:
            lines.append(f"... and {len(r['speed_exceeded']) - 8} more speed-limit spans (see report()['speed_exceeded'])")
        for s in r["jumps"]:
            lines.append(f"eps outran its rate bound to stay feasible at t = {s['t']:.3f} s: "
                         f"d eps {g(s['d_eps'])} rad, max |dq| {g(s['max_step'])} rad")
        return "\n".join(lines)

    __str__ = summary

    def __repr__(self) -> str:
        return (f"Trajectory({self.path.name!r}, policy={self.policy!r}, branch={self.branch}, "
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

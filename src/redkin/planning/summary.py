"""What :meth:`Trajectory.report` and :meth:`Trajectory.summary` show: computed from a Trajectory.

:func:`report` is the JSON-ready dict of validity, limits and smoothness;
:func:`summary` the same as a text table. Both only read the trajectory.
"""
from __future__ import annotations

import math

import numpy as np

from .. import redundancy
from .._numeric import merge_runs, runs
from ..kinematics import inverse
from .objectives import margins

__all__ = ["report", "summary", "span_reason", "SINGULAR_BOUND"]

#: A step bound (rad) above this means the step is next to a singularity: reported, not tested.
SINGULAR_BOUND = 0.5


def span_reason(status):
    """Why a run of samples is invalid: each failing condition with how many samples it holds at.

    ``status`` (n,) uint8 :class:`redkin.inverse.Status` bits; returns one line of text.

    Examples
    --------
    >>> span_reason(np.array([int(inverse.Status.Q3_LIMIT)] * 2, dtype=np.uint8))
    'q3 outside its limits'
    """
    n = status.size
    status = np.asarray(status, dtype=np.uint32)      # the bits of joints 5.. (n-link arms) exceed uint8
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


def _nanmax(a):
    if not a.size:
        return np.full(a.shape[1:], np.nan)
    return np.where(np.all(np.isnan(a), axis=0), np.nan, np.nanmax(np.where(np.isnan(a), -np.inf, a), axis=0))


def _f(v):
    return None if v is None or not np.isfinite(v) else float(v)


def report(tr) -> dict:
    """Validity, limits and smoothness of a trajectory, JSON-ready (SI: s, rad, rad/s, rad/s^2, m^3).

    Keys: ``path, policy`` (its name), ``branch, dt, samples, duration, valid_fraction``,
    ``invalid_spans`` (list of ``{t_start, t_end, samples, reason}``),
    ``jumps`` (``{t, max_step, d_eps}``), per joint ``max_step`` (largest |dq|
    between consecutive valid samples), ``peak_speed``, ``peak_accel``,
    ``speed_limit``, ``accel_limit`` (None where unlimited), ``min_margin`` (None on unlimited joints);
    ``speed_exceeded`` and ``accel_exceeded`` (``{joint, t_start, t_end, peak, limit}``: |qd|, |qdd| over the
    arm's ``speed_limits``, ``accel_limits``), the smallest
    margin overall as ``margin_min``, ``manipulability`` (mean, min, max),
    ``eps`` (min, max, max_rate), ``continuity`` (max |dq| / step bound over
    the tested steps; steps whose bound exceeds :data:`SINGULAR_BOUND` are next
    to a singularity and only counted, with their largest |dq|) and ``params``.
    """
    t, ok = tr.t, tr.valid
    nj = tr.q.shape[-1]
    pair = ok[:-1] & ok[1:]
    dq = np.abs(np.diff(tr.q, axis=0))[pair]
    max_step = _nanmax(dq) if dq.size else np.full(nj, np.nan)
    speed = np.abs(tr.qd)
    peak_speed = _nanmax(speed)
    peak_accel = _nanmax(np.abs(tr.qdd))
    mg = margins(tr.arm, tr.q)
    min_margin = [None if np.all(np.isnan(mg[:, j])) else float(np.nanmin(mg[:, j])) for j in range(nj)]
    spans = [{"t_start": float(t[a]), "t_end": float(t[b - 1]), "samples": int(b - a),
              "reason": span_reason(tr.status[a:b])} for a, b in runs(~ok)]
    exceeded = _exceeded(tr, speed, tr.arm.speed_limits)
    accel_exceeded = _exceeded(tr, np.abs(tr.qdd), tr.arm.accel_limits)
    bound = tr.step_bound()
    steps = np.max(np.abs(np.diff(tr.q, axis=0)), axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = steps / bound
    checked = pair.copy()
    checked[[i - 1 for i in tr.jumps]] = False      # listed separately, under "jumps"
    # next to a singularity of (J; eps) the first-order bound exceeds any useful size: such steps
    # are not tested against it but counted, with their largest |dq|, as near-singular
    singular = checked & ~(np.nan_to_num(bound, nan=np.inf) <= SINGULAR_BOUND)
    ratio = ratio[checked & ~singular & np.isfinite(ratio)]
    M = tr.manipulability[ok]
    e = tr.eps[ok]
    erate = np.abs(np.diff(tr.eps) / np.diff(t))[pair]
    marg = tr.margin[ok]
    out = {
        "path": tr.path.name, "policy": tr.policy.name, "branch": list(tr.branch), "dt": tr.dt,
        "samples": int(t.size), "duration": float(t[-1] - t[0]), "valid_fraction": float(ok.mean()),
        "invalid_spans": spans,
        "jumps": [{"t": float(t[i]), "max_step": _f(np.max(np.abs(tr.q[i] - tr.q[i - 1]))),
                   "d_eps": _f(tr.eps[i] - tr.eps[i - 1])} for i in tr.jumps],
        "max_step": [_f(v) for v in max_step], "peak_speed": [_f(v) for v in peak_speed],
        "peak_accel": [_f(v) for v in peak_accel], "speed_limit": [_f(v) for v in tr.arm.speed_limits],
        "speed_exceeded": exceeded, "accel_limit": [_f(v) for v in tr.arm.accel_limits],
        "accel_exceeded": accel_exceeded, "min_margin": min_margin,
        "margin_min": _f(np.nanmin(marg)) if marg.size and not np.all(np.isnan(marg)) else None,
        "manipulability": {"mean": _f(M.mean()) if M.size else None, "min": _f(M.min()) if M.size else None,
                           "max": _f(M.max()) if M.size else None},
        "eps": {"min": _f(e.min()) if e.size else None, "max": _f(e.max()) if e.size else None,
                "max_rate": _f(erate.max()) if erate.size else None},
        "continuity": {"max_ratio": _f(ratio.max()) if ratio.size else None,
                       "tested": int(ratio.size),
                       "ok": None if ratio.size == 0 else bool(ratio.max() <= 1.0),
                       "near_singular_steps": int(singular.sum()),
                       "near_singular_max_step": _f(steps[singular].max()) if singular.any() else None},
        "torque": _torque(tr),
        "params": {k: (_f(v) if isinstance(v, float) else v) for k, v in tr.params.items()},
    }
    if nj > 4:                                        # n links: the n - 2 link angles (eps is the last)
        ph = tr.phi[ok]
        prate = np.abs(np.diff(tr.phi, axis=0) / np.diff(t)[:, None])[pair]
        out["phi"] = {"min": [_f(v) for v in ph.min(axis=0)] if ph.size else None,
                      "max": [_f(v) for v in ph.max(axis=0)] if ph.size else None,
                      "max_rate": _f(prate.max()) if prate.size else None}
    return out


def _exceeded(tr, value, limits):
    """Spans ``{joint, t_start, t_end, peak, limit}`` where |value| (N, nj) exceeds a joint's limit (50 ms merged)."""
    out = []
    for j in range(value.shape[1]):
        lim = float(limits[j])
        for a, b in merge_runs(runs(np.nan_to_num(value[:, j]) > lim), gap=max(2, round(0.05 / tr.dt))):
            out.append({"joint": f"q{j + 1}", "t_start": float(tr.t[a]), "t_end": float(tr.t[b - 1]),
                        "peak": float(np.max(value[a:b, j])), "limit": lim})
    return out


def _torque(tr) -> dict:
    """Peak |tau| per joint (N m), the limits, and the spans where a joint exceeds its limit (eq. 47's bound)."""
    from ..dynamics import torque_check
    tau = tr.tau
    chk = torque_check(tr.arm, tau)
    spans = []
    for j in range(tau.shape[1]):
        for a, b in runs(chk.violated[:, j]):
            spans.append({"joint": f"q{j + 1}", "t_start": float(tr.t[a]), "t_end": float(tr.t[b - 1]),
                          "peak": float(np.nanmax(np.abs(tau[a:b, j]))), "limit": float(tr.arm.torque_limits[j])})
    return {"peak": [_f(v) for v in chk.peak], "limit": [_f(v) for v in tr.arm.torque_limits],
            "ok": chk.ok, "violating_samples": int(np.count_nonzero(chk.violated.any(axis=1))), "exceeded": spans}


def continuity_verdict(tr, rep=None) -> str:
    """The verdict of the continuity check: ``ok``, ``EXCEEDED``, or why no step was tested.

    A path that no configuration of any branch reaches, even without joint limits, is
    "path entirely out of reach". A path with no valid sample on this branch says why
    (the IK status). So does a path where no step could be tested: each step is next to
    a singularity, or no two valid samples are consecutive. A ratio of |dq| to the step
    bound above 1 is ``EXCEEDED``.
    """
    r = report(tr) if rep is None else rep
    c = r["continuity"]
    if not tr.valid.any() and tr.q.shape[-1] != 4:
        return "not tested: no valid sample (" + "; ".join(s["reason"] for s in r["invalid_spans"]) + ")"
    if not tr.valid.any():
        free = tr.arm.with_limits([(-math.pi, math.pi)] * 4)
        if not np.any(redundancy.redundancy_map(free, tr.p) > 0):
            return "not tested: path entirely out of reach"
        return "not tested: no valid sample (" + "; ".join(s["reason"] for s in r["invalid_spans"]) + ")"
    if c["ok"] is None:
        if c["near_singular_steps"]:
            return f"not tested: every valid step is near a singularity (step bound > {SINGULAR_BOUND:g} rad)"
        return "not tested: no two consecutive valid samples"
    return "ok" if c["ok"] else "EXCEEDED"


def summary(tr, rep=None) -> str:
    """The report of a trajectory as a text table (``rep``: its :func:`report`, if already computed)."""
    r = report(tr) if rep is None else rep
    g = lambda v, fmt="{:.4g}": "-" if v is None else fmt.format(v)  # noqa: E731
    lines = [f"{tr.path.name}: policy {tr.policy.name}, branch ({tr.branch[0]:+d}, {tr.branch[1]:+d}), "
             f"dt {tr.dt:g} s, {r['samples']} samples, valid {100 * r['valid_fraction']:.1f}%",
             f"manipulability mean {g(r['manipulability']['mean'])} m^3 (min {g(r['manipulability']['min'])}), "
             f"eps in [{g(r['eps']['min'])}, {g(r['eps']['max'])}] rad, max |deps/dt| {g(r['eps']['max_rate'])} rad/s, "
             f"min joint-limit margin {g(r['margin_min'])}",
             "joint  max|dq| rad  peak|qd| rad/s  limit rad/s  peak|qdd| rad/s^2  limit rad/s^2  min margin",
             "-----  -----------  --------------  -----------  -----------------  -------------  ----------"]
    if "phi" in r:
        lines.insert(2, f"phi_3..phi_{tr.q.shape[-1] - 1} max |dphi/dt| {g(r['phi']['max_rate'])} rad/s")
    for j in range(tr.q.shape[-1]):
        lines.append(f"q{j + 1:<4d}  {g(r['max_step'][j]):>11}  {g(r['peak_speed'][j]):>14}  "
                     f"{g(r['speed_limit'][j]):>11}  {g(r['peak_accel'][j]):>17}  {g(r['accel_limit'][j]):>13}  "
                     f"{g(r['min_margin'][j], '{:.3f}'):>10}")
    c = r["continuity"]
    lines.append(f"continuity: max |dq| / step bound = {g(c['max_ratio'], '{:.3f}')} ({continuity_verdict(tr, r)})")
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
    for s in r["accel_exceeded"][:8]:
        lines.append(f"acceleration limit exceeded: {s['joint']} {s['t_start']:.3f}-{s['t_end']:.3f} s, "
                     f"peak {s['peak']:.3f} > {s['limit']:g} rad/s^2")
    if len(r["accel_exceeded"]) > 8:
        lines.append(f"... and {len(r['accel_exceeded']) - 8} more acceleration-limit spans "
                     f"(see report()['accel_exceeded'])")
    for s in r["jumps"]:
        lines.append(f"eps outran its rate bound to stay feasible at t = {s['t']:.3f} s: "
                     f"d eps {g(s['d_eps'])} rad, max |dq| {g(s['max_step'])} rad")
    tq = r["torque"]
    lines.append("peak |tau| [N m]: " + ", ".join(f"q{j + 1} {g(v, '{:.3g}')}/{g(l, '{:.4g}')}"
                                                  for j, (v, l) in enumerate(zip(tq["peak"], tq["limit"])))
                 + (" (within the torque limits)" if tq["ok"] else f" ({tq['violating_samples']} samples exceed)"))
    for s in tq["exceeded"][:8]:
        lines.append(f"torque limit exceeded: {s['joint']} {s['t_start']:.3f}-{s['t_end']:.3f} s, "
                     f"peak {s['peak']:.4g} N m > {s['limit']:.4g} N m")
    return "\n".join(lines)

"""Report section "Kinematic model" (paper §2): the D-H table, FK/IK round trips, the Jacobian check, the arm in 3-D."""
from __future__ import annotations

import math
import time

import numpy as np

from ..kinematics import forward, inverse
from ..models import PRESET_LIMITS
from ..viz.arm import arm_figure_3d
from .html import figure_html, html_table

__all__ = ["kinematics_section", "roundtrip_stats", "jacobian_check"]

_WARM = 10_000   # a batch large enough to start the parallel kernel, before anything is timed


def roundtrip_stats(arm, n=100_000, seed=0):
    """FK -> IK round trip over ``n`` random configurations inside ``arm``'s limits.

    For each q: ``p = position(q)``, ``eps = q2 + q3 + q4``, ``sols = ik_all(p, eps)``.
    Returns a dict: ``recovered`` (fraction of q found, up to 2 pi, in a valid
    branch), ``valid_per_target`` (mean number of valid branches), ``pos_max``
    and ``pos_median`` (|position(sol) - p| over all valid branches, m),
    ``eps_max`` (|eps(sol) - eps| mod 2 pi, rad), ``seconds`` (the IK call).
    """
    rng = np.random.default_rng(seed)
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    q = rng.uniform(lo, hi, (n, 4))
    p = forward.position(arm, q)
    eps = q[:, 1:].sum(axis=1)
    inverse.ik_all(arm, p[:10], eps[:10])              # warm up both kernels (serial, parallel)
    inverse.ik_all(arm, p[:_WARM], eps[:_WARM])
    t0 = time.perf_counter()
    sols = inverse.ik_all(arm, p, eps)
    seconds = time.perf_counter() - t0
    qs = np.where(sols.ok[..., None], sols.q, 0.0)
    err = np.linalg.norm(forward.position(arm, qs) - p[:, None, :], axis=-1)[sols.ok]
    d_eps = np.abs(inverse.wrap(qs[..., 1:].sum(-1) - eps[:, None]))[sols.ok]
    same = np.all(np.abs(inverse.wrap(sols.q - q[:, None, :])) < 1e-9, axis=-1) & sols.ok
    return dict(n=n, recovered=float(same.any(axis=1).mean()), valid_per_target=float(sols.ok.sum(1).mean()),
                pos_max=float(err.max()), pos_median=float(np.median(err)), eps_max=float(d_eps.max()),
                seconds=seconds)


def jacobian_check(arm, n=1000, seed=1):
    """Max |J - central finite differences| of the analytic Jacobian over n random q."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-math.pi, math.pi, (n, 4))
    h = 1e-6
    fd = np.stack([(forward.position(arm, q + h * e) - forward.position(arm, q - h * e)) / (2 * h)
                   for e in np.eye(4)], axis=-1)
    return float(np.abs(forward.jacobian(arm, q) - fd).max())


def kinematics_section(arm, out, progress):
    """D-H table (Table 1), FK/IK round-trip accuracy over 100 000 configurations, the arm in 3-D."""
    progress("kinematics: D-H table")
    dh_rows = [(i + 1, f"{a:g}", f"{math.degrees(al):g}", f"{d:g}", "fixed (0)" if j is None else f"q{j + 1}")
               for i, (a, al, d, j) in enumerate(arm.dh_table())]
    parts = [html_table(["i", "a_{i-1} (m)", "alpha_{i-1} (deg)", "d_i (m)", "joint"], dh_rows,
                        "Modified D-H parameters (paper Table 1); FK by eq. (11) equals the product of eqs. (6)-(10)")]
    rows = []
    lwa = arm.with_limits(PRESET_LIMITS["lwa"], name="lwa limits")
    for label, a in (("preset limits", arm), ("LWA limits (±1.97 rad pitch)", lwa)):
        progress(f"kinematics: round trip, {label}")
        s = roundtrip_stats(a)
        rows.append([label, f"{s['n']:,}", f"{100 * s['recovered']:.3f} %", f"{s['valid_per_target']:.3f}",
                     f"{s['pos_max']:.2e}", f"{s['pos_median']:.2e}", f"{s['eps_max']:.2e}",
                     f"{4 * s['n'] / s['seconds'] / 1e6:.1f}"])
    parts.append(html_table(
        ["q sampled within", "configurations", "q recovered", "valid branches / target", "max |p err| (m)",
         "median |p err| (m)", "max |eps err| (rad)", "IK rate (M solutions/s)"], rows,
        "FK -> IK round trip: p = position(q), eps = q2+q3+q4, ik_all(p, eps); errors over every valid branch"))
    progress("kinematics: Jacobian check")
    parts.append(f"<p>Analytic Jacobian vs central finite differences (h = 1e-6) over 1000 random q: "
                 f"max |difference| = {jacobian_check(arm):.2e}. The paper's eq. (16) is wrong "
                 f"(docs/errata.md).</p>")
    progress("kinematics: 3-D picture")
    q = np.array([0.6, 0.9, -1.2, -0.4])
    parts.append(figure_html(arm_figure_3d(arm, q), out, "arm_3d.png",
                             "The arm at q = (34.4, 51.6, -68.8, -22.9) deg; O base, A shoulder, B elbow, "
                             "C wrist, D end point (paper Fig. 3); dotted: reach circle at shoulder height"))
    return "Kinematic model (paper §2)", "\n".join(parts)

"""Report section "Kinematic model" (paper §2): the D-H table, FK/IK round trips, the Jacobian check, the arm in 3-D."""
from __future__ import annotations

import math

import numpy as np

from ..models import LWA_PITCH_LIMIT, PRESET_LIMITS
from ..viz.arm import arm_figure_3d
from .checks import jacobian_check, roundtrip_stats
from .html import figure_html, html_table

__all__ = ["kinematics_section", "ARM_Q"]

#: The configuration drawn in 3-D (rad).
ARM_Q = (0.6, 0.9, -1.2, -0.4)


def kinematics_section(arm, out, progress, n=100_000, n_jacobian=1000):
    """D-H table (Table 1), FK/IK round trips over ``n`` configurations, the Jacobian check, the arm in 3-D.

    Signature of a :mod:`redkin.report.build` section: ``(arm, out, progress) -> (title, html)``.
    """
    progress("kinematics: D-H table")
    dh_rows = [(i + 1, f"{a:g}", f"{math.degrees(al):g}", f"{d:g}", "fixed (0)" if j is None else f"q{j + 1}")
               for i, (a, al, d, j) in enumerate(arm.dh_table())]
    parts = [html_table(["i", "a_{i-1} (m)", "alpha_{i-1} (deg)", "d_i (m)", "joint"], dh_rows,
                        "Modified D-H parameters (paper Table 1); FK by eq. (11) equals the product of eqs. (6)-(10)")]
    rows = []
    lwa = arm.with_limits(PRESET_LIMITS["lwa"], name="lwa limits")
    for label, a in (("preset limits", arm), (f"LWA limits (±{LWA_PITCH_LIMIT:g} rad pitch)", lwa)):
        progress(f"kinematics: round trip, {label}")
        s = roundtrip_stats(a, n=n)
        rows.append([label, f"{s['n']:,}", f"{100 * s['recovered']:.3f}", f"{s['valid_per_target']:.3f}",
                     f"{s['pos_max']:.2e}", f"{s['pos_median']:.2e}", f"{s['eps_max']:.2e}",
                     f"{4 * s['n'] / s['seconds'] / 1e6:.1f}"])
    parts.append(html_table(
        ["q sampled within", "configurations", "q recovered (%)", "valid branches per target", "max |p err| (m)",
         "median |p err| (m)", "max |ε err| (rad)", "IK rate (M solutions/s)"], rows,
        "FK -> IK round trip: p = position(q), ε = q2+q3+q4, ik_all(p, ε); errors over every valid branch"))
    progress("kinematics: Jacobian check")
    parts.append(f"<p>Analytic Jacobian vs central finite differences (h = 1e-6 rad) over {n_jacobian:,} random q: "
                 f"max |difference| = {jacobian_check(arm, n=n_jacobian):.2e} m/rad. The paper's eq. (16) is wrong "
                 f"(docs/errata.md).</p>")
    progress("kinematics: 3-D picture")
    q = np.array(ARM_Q)
    parts.append(figure_html(arm_figure_3d(arm, q), out, "arm_3d.png",
                             "The arm at q = (" + ", ".join(f"{v:.1f}" for v in np.degrees(q)) + ") deg: "
                             "O base, A shoulder, B elbow, C wrist, D end point (paper Fig. 3); dotted: "
                             "reach circle at shoulder height"))
    return "Kinematic model (paper §2)", "\n".join(parts)

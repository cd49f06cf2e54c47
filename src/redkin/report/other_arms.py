"""Report section "Other arms": n-link chains (eqs. 40-42) from URDF: a 5-link chain's redundancy map, and the
2-D feasible set of a 4-link arm at one target with a few configurations drawn.

By default the chains are redkin's shipped URDFs (``models/data/powercube_5link.urdf``, and the same file
with its last joint locked at 0 for the 4-link arm); ``redkin report --urdf FILE --lock NAME=VALUE``
passes the user's arm instead (``other=``).
"""
from __future__ import annotations

import html
import math

import numpy as np

from ..models import urdf
from ..redundancy import redundant_set
from ..viz.nlink import nlink_map_figure, region_figure
from .html import figure_html, html_table

__all__ = ["other_arms_section", "REGION_TARGET"]

#: The target (m) of the 2-D feasible-set figure.
REGION_TARGET = (0.45, 0.0, 0.45)


def _arm_rows(arm, how):
    lim = "; ".join(f"[{math.degrees(a):.0f}, {math.degrees(b):.0f}]" for a, b in arm.limits)
    T = arm.base_transform
    offs = f"a = {1e3 * arm.radial_offset:.4g} mm, d = {1e3 * arm.lateral_offset:.4g} mm; " + (
        "no base transform" if T is None else
        f"base at ({', '.join(f'{1e3 * v:.4g}' for v in T[:3, 3])}) mm, tilt "
        f"{math.degrees(math.acos(max(-1.0, min(1.0, float(T[2, 2]))))):.3g} deg")
    if arm.model_error:
        offs += f"; model error {arm.model_error:.2g} m"
    return [html.escape(arm.name), html.escape(how), arm.n_links, f"{arm.base_height:g}",
            ", ".join(f"{v:g}" for v in arm.links), offs, lim]


def other_arms_section(arm, out, progress, other=None, how=None, map_n=40, resolution=10, slices=360):
    """Chains other than the report's arm: ``other`` (an n-link arm; default the shipped 5-link URDF).

    Signature of a :mod:`redkin.report.build` section: ``(arm, out, progress) -> (title, html)``; ``arm``
    (the report's own) is not used here.
    """
    progress("other arms: loading")
    five = urdf.from_urdf(urdf.DATA / "powercube_5link.urdf") if other is None else other
    how = how or ("models/data/powercube_5link.urdf" if other is None else "the user's URDF")
    four = other if other is not None and other.n_links == 4 else None
    if four is None and other is None:
        four = urdf.from_urdf(urdf.DATA / "powercube_5link.urdf", lock={"arm_6_joint": 0.0},
                              name="powercube_5link, arm_6_joint locked")
    rows = [_arm_rows(five, how)]
    if four is not None and four is not five:
        rows.append(_arm_rows(four, "the same file, arm_6_joint locked at 0"))
    parts = [f"<p>An arm of n planar links has n − 2 redundant parameters; redkin takes them as the absolute "
             f"angles φ3 … φn of links 3 … n (for n = 3, φ3 = ε). IK peels those links off the end point and "
             f"solves the first two by the cosine law (eqs. 40–42, docs/nlink.md). Arms read from URDF "
             f"(structure detected, limits from the file):</p>",
             html_table(["arm", "from", "n links", "l1 (m)", "links (m)", "offsets (radial a, lateral d, base)",
                         "limits (deg, model zero)"], rows)]
    progress("other arms: redundancy map")
    if five.n_links >= 3:
        parts.append(figure_html(nlink_map_figure(five, n=map_n, resolution=resolution), out, "nlink_map.png",
                                 f"Redundancy map of {html.escape(five.name)}: the share of the "
                                 f"{five.n_links - 2}-D φ space that is feasible, "
                                 + ("exact (the ε sets)" if five.n_links == 3 else
                                    f"sampled every {360 / resolution:g}° per parameter")
                                 + ", over the chain plane at q1 = 0"))
    if four is not None:
        progress("other arms: 2-D feasible set")
        p = np.array(REGION_TARGET)
        reg = redundant_set(four, p, slices=slices)
        area = [reg.area(b) for b in range(4)]
        b = int(np.argmax(area))
        parts.append(figure_html(region_figure(four, reg, reg.branches[b]), out, "nlink_region.png",
                                 f"The feasible (φ3, φ4) of {html.escape(four.name)} at p = "
                                 f"({', '.join(f'{100 * v:g}' for v in p)}) cm on branch {reg.branches[b]}: each "
                                 f"φ4-slice exact (candidate ends in closed form), {slices} slices; black: the slice "
                                 f"ends (boundary)"))
        parts.append(html_table(["branch (base, elbow)", "area (rad²)", "error estimate (rad²)", "share of the torus (%)"],
                                [[f"({br[0]:+d}, {br[1]:+d})", f"{reg.area(k):.4f}", f"{reg.area_error(k):.1e}",
                                  f"{100 * reg.area(k) / (4 * math.pi ** 2):.2f}"]
                                 for k, br in enumerate(reg.branches)],
                                "Area of the feasible (φ3, φ4) set per branch (rectangle rule over the exact slices; "
                                "error: against every second slice)"))
    return "Other arms (n links, from URDF)", "\n".join(parts)

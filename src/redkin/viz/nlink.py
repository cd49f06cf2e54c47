"""Figures of n-link arms (eqs. 40-42): the redundancy map of any chain, and the 2-D feasible set of a 4-link arm.

Conventions as :mod:`redkin.viz.redundancy`: the arm plane at q1 = 0 is the x-z
plane (x < 0: base -1), lengths in cm, angles in degrees. The link angles
``phi_k`` are absolute (to the horizontal).
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from .. import redundancy
from ..kinematics import forward, nlink
from ..kinematics.inverse import branch_index
from .canvas import figure
from .redundancy import XLABEL, ZLABEL, branch_text

__all__ = ["nlink_map_figure", "region_figure", "region_configs"]

_CM = 100.0
_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def nlink_map_figure(arm, n=50, resolution=10) -> Figure:
    """Redundancy map of an n-link arm: the feasible fraction (%) of the phi-torus over the arm plane.

    ``n x n`` targets over the chain plane at q1 = 0: ``(x, d, z)`` in the base frame O
    (``d`` the lateral offset; with a base transform the targets are taken to the link
    frame the IK reads), x the distance from the yaw axis along the arm (the shoulder at
    x = a, the radial offset); ``resolution`` samples per redundant parameter
    (:func:`redkin.redundancy.nlink_redundancy_map`); for n = 3 the exact map
    (:func:`redkin.redundancy.redundancy_map`). One panel per elbow; base +1 where
    x >= 0, base -1 where x < 0.
    """
    a = arm.radial_offset
    R = arm.reach * 1.02
    x = np.linspace(min(-R, a - R), max(R, a + R), n)
    z = np.linspace(arm.base_height - R, arm.base_height + R, n)
    X, Z = np.meshgrid(x, z)
    P = forward.to_link(arm, np.stack([X, np.full_like(X, arm.lateral_offset), Z], axis=-1))
    exact = arm.n_links == 3
    f = redundancy.redundancy_map(arm, P) / (2 * math.pi) if exact else \
        redundancy.nlink_redundancy_map(arm, P, resolution)
    front = (X >= 0)[..., None]
    f = 100 * np.where(front, f[..., 0:2], f[..., 2:4])
    fig = figure((12, 5.2))
    ext = [_CM * x[0], _CM * x[-1], _CM * z[0], _CM * z[-1]]
    vmax = max(float(f.max()), 1e-9)
    for k, (ax, e) in enumerate(zip(fig.subplots(1, 2), (+1, -1))):
        im = ax.imshow(f[..., k], origin="lower", extent=ext, cmap="magma", vmin=0, vmax=vmax,
                       interpolation="nearest")
        t = np.linspace(0, 2 * math.pi, 200)
        ax.plot(_CM * (a + arm.reach * np.cos(t)), _CM * (arm.base_height + arm.reach * np.sin(t)), "c--", lw=0.9)
        ax.plot([0, 0, _CM * a], [0, _CM * arm.base_height, _CM * arm.base_height], "-", color="0.7", lw=2)
        ax.set_aspect("equal")
        ax.set_xlabel(XLABEL if not arm.has_offsets else "x (cm): along the arm from the yaw axis, chain plane at q1 = 0")
        ax.set_ylabel(ZLABEL)
        ax.set_title(f"elbow {e:+d}: branch {branch_text((1, e))} for x ≥ 0, {branch_text((-1, e))} for x < 0",
                     fontsize=9)
        fig.colorbar(im, ax=ax, shrink=0.8, label=f"feasible share of the φ space (%), {arm.n_links - 2}-D")
    links = ", ".join(f"{_CM * v:.4g}" for v in arm.links)
    how = "exact ε sets" if exact else f"φ sampled every {360 / resolution:g}° ({resolution}^{arm.n_links - 2} per target)"
    offs = ""
    if arm.radial_offset or arm.lateral_offset:
        offs = f", shoulder at a = {_CM * a:.4g} cm, chain plane at d = {_CM * arm.lateral_offset:.4g} cm"
    fig.suptitle(f"Redundancy map, {arm.name}: {arm.n_links} links ({links}) cm{offs}, {n}x{n} targets, {how}; "
                 f"cyan: reach, grey: yaw axis and shoulder", fontsize=9)
    fig.tight_layout()
    return fig


def _grid(arm, p, branch, num):
    axis = -math.pi + 2 * math.pi * (np.arange(num) + 0.5) / num
    F3, F4 = np.meshgrid(axis, axis)                 # rows phi4, columns phi3
    sol = nlink.ik_all_n(arm, p, np.stack([F3, F4], axis=-1), branch=branch_index(branch))
    w = forward.manipulability(arm, np.where(sol.ok[..., None], sol.q, 0.0))
    return axis, np.where(sol.ok, w, np.nan), sol


def region_configs(arm, region, branch, k=4, num=180):
    """``k`` configurations of the region to draw: the best manipulability, then spread farthest apart.

    Returns (phi (k, 2) rad, q (k, 1 + n) rad).
    """
    axis, w, sol = _grid(arm, region.p, branch, num)
    ok = np.isfinite(w)
    if not ok.any():
        return np.zeros((0, 2)), np.zeros((0, 1 + arm.n_links))
    F3, F4 = np.meshgrid(axis, axis)
    cand = np.stack([F3[ok], F4[ok]], axis=-1)
    qs = sol.q[ok]
    pick = [int(np.argmax(w[ok]))]
    while len(pick) < min(k, len(cand)):
        d = np.min([np.abs(np.angle(np.exp(1j * (cand - cand[j])))).sum(-1) for j in pick], axis=0)
        pick.append(int(np.argmax(d)))
    return cand[pick], qs[pick]


def region_figure(arm, region, branch=(1, 1), num=240, configs=4) -> Figure:
    """The feasible (phi_3, phi_4) set of a 4-link arm at one target, coloured by manipulability, with configurations.

    Left: the region on a ``num x num`` grid (the colour is eq. (45)'s
    manipulability, m^3; white: infeasible), black dots the exact slice ends of
    ``region`` (its boundary curves), numbered markers the ``configs`` drawn on
    the right, in the arm plane (q1 = 0 view of the chain, cm).
    """
    k = branch_index(branch)
    axis, w, _ = _grid(arm, region.p, branch, num)
    fig = figure((12.5, 5.4))
    ax, ax2 = fig.subplots(1, 2, gridspec_kw=dict(width_ratios=[1.15, 1]))
    d = np.degrees
    im = ax.imshow(w, origin="lower", extent=[-180, 180, -180, 180], cmap="viridis", interpolation="nearest")
    bd = region.boundary(k)
    if len(bd):
        ax.plot(d(bd[:, 0]), d(bd[:, 1]), "k.", ms=1.2)
    fig.colorbar(im, ax=ax, shrink=0.85, label="manipulability (m³), eq. (45)")
    phi, q = region_configs(arm, region, branch, configs)
    for i, (f, qq) in enumerate(zip(phi, q)):
        c = _COLORS[i % len(_COLORS)]
        ax.plot(*d(f), "o", ms=9, mfc=c, mec="w")
        ax.annotate(str(i + 1), d(f), color="w", ha="center", va="center", fontsize=7, weight="bold")
        pts = forward.joint_positions(arm, qq)
        m = pts[:, 0] * math.cos(qq[0]) + pts[:, 1] * math.sin(qq[0])       # eq. (13)'s m: < 0 for base -1
        ax2.plot(_CM * m, _CM * pts[:, 2], "-o", color=c, ms=3, lw=1.6,
                 label=f"{i + 1}: φ3 = {d(f[0]):.0f}°, φ4 = {d(f[1]):.0f}°")
    ax.set_xlabel("φ3, absolute angle of link 3 (deg)")
    ax.set_ylabel("φ4, absolute angle of link 4 (deg)")
    ax.set_xticks(range(-180, 181, 60))
    ax.set_yticks(range(-180, 181, 60))
    ax.set_title(f"feasible (φ3, φ4), branch {branch_text(region.branches[k])}: area {region.area(k):.3f} rad² "
                 f"(± {region.area_error(k):.1e}), {len(region.slices)} exact slices", fontsize=9)
    r = math.hypot(region.p[0], region.p[1])
    base = region.branches[k][0]
    ax2.plot(_CM * base * r, _CM * region.p[2], "k*", ms=12, label="target")
    ax2.plot([0, 0], [0, _CM * arm.base_height], "-", color="0.6", lw=3)
    ax2.set_aspect("equal")
    ax2.set_xlabel("m (cm), eq. (13): along the target's direction (< 0: base -1 reaching back)")
    ax2.set_ylabel(ZLABEL)
    ax2.legend(fontsize=7, loc="best")
    ax2.grid(alpha=0.3)
    ax2.set_title("the numbered configurations in the arm plane", fontsize=9)
    pt = ", ".join(f"{_CM * v:.1f}" for v in region.p)
    fig.suptitle(f"{arm.name}: the 2-D redundant set at p = ({pt}) cm", fontsize=10)
    fig.tight_layout()
    return fig

"""Figures of obstacle avoidance in the redundant space: the arm among the obstacles, clearance(t), the eps-t map.

Like every redkin figure: lengths in cm, angles in degrees, time in s, stated on the axes.

* :func:`plot_avoidance_3d` — one 3-D panel per trajectory: the obstacles, the
  path and the arm at a few instants (links drawn as thick lines; a link
  closer than the margin to an obstacle in red).
* :func:`plot_clearance` — clearance(t) (cm) of each trajectory, the margin and zero lines.
* :func:`plot_eps_map` — the eps-t map: time on x, eps on y, shaded where the
  branch is infeasible (grey), feasible but colliding (red, clearance < margin)
  and collision-free (white), from the exact sets of every sample; each
  trajectory's eps(t) drawn on it.
* :func:`plot_free_range` — one target's collision-free eps set against its plain feasible set, per branch.

Examples
--------
>>> from redkin import powercube, paths, Scene, Sphere
>>> arm = powercube()
>>> tr = arm.track(paths.eq43(), 0.1, "constant", eps=0.5, obstacles=Scene([Sphere((0, 0.3, 0.2), 0.06)]))
>>> len(plot_clearance([tr]).axes)
1
"""
from __future__ import annotations

import functools
import math

import numpy as np
from matplotlib.patches import Patch

from ..kinematics import BRANCHES, forward
from ..obstacles import Box, Capsule, Plane, Scene, Sphere
from ..obstacles.freeset import free_ranges
from ..redundancy import redundant_ranges
from .canvas import figure
from .redundancy import branch_text

__all__ = ["plot_avoidance_3d", "plot_clearance", "plot_eps_map", "plot_free_range", "POLICY_COLORS"]

_CM = 100.0
#: Colour of each policy's curves.
POLICY_COLORS = {"constant": "tab:gray", "repulsive": "tab:orange", "clearance": "tab:green",
                 "manipulability": "tab:blue", "limits": "tab:purple", "mid-range": "tab:brown"}


def _color(tr, k):
    return POLICY_COLORS.get(tr.policy.name, f"C{k}")


def _label(tr):
    name = tr.policy.name
    if name == "constant":
        return f"constant ε = {math.degrees(tr.info.values.get('eps', 0.0)):.0f}°"
    return name


_KW = dict(color="tab:red", alpha=0.35, linewidth=0, shade=True)


@functools.singledispatch
def _draw_shape(shape, ax, t, box):
    """One obstacle on a 3-D Axes (cm), where it is at time t (s); planes clipped to ``box`` (x0, x1, y0, y1).
    One function per shape type."""
    raise TypeError(f"cannot draw {shape!r}")


@_draw_shape.register
def _(shape: Sphere, ax, t, box):
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
    c, r = _CM * shape.center_at(t), _CM * shape.radius
    ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v), **_KW)


@_draw_shape.register
def _(shape: Capsule, ax, t, box):
    a, b = (_CM * x for x in shape.ends_at(t))
    ax.plot(*np.stack([a, b]).T, color="tab:red", lw=max(2.0, 2 * _CM * shape.radius), alpha=0.5,
            solid_capstyle="round")


@_draw_shape.register
def _(shape: Box, ax, t, box):
    c, h, R = _CM * shape.center_at(t), _CM * np.array(shape.half_extents), np.array(shape.rotation)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    P = c + corners @ R.T
    for i in range(8):
        for j in range(i + 1, 8):
            if np.sum(np.abs(np.array([(i >> 2) & 1, (i >> 1) & 1, i & 1]) -
                             np.array([(j >> 2) & 1, (j >> 1) & 1, j & 1]))) == 1:
                ax.plot(*P[[i, j]].T, color="tab:red", lw=1.5, alpha=0.8)


@_draw_shape.register
def _(shape: Plane, ax, t, box):
    n, d = np.array(shape.normal), _CM * shape.offset
    x0, x1, y0, y1 = box
    if abs(n[2]) > 1e-6:
        X, Y = np.meshgrid([x0, x1], [y0, y1])
        ax.plot_surface(X, Y, (d - n[0] * X - n[1] * Y) / n[2], color="tab:red", alpha=0.12, linewidth=0)


def plot_avoidance_3d(trajectories, instants=5, t_obstacles=None):
    """The arm at ``instants`` samples among the trajectory's obstacles, one 3-D panel per trajectory (cm).

    The obstacles are those of each trajectory's ``info.obstacles``, drawn
    where they are at ``t_obstacles`` (s; default the middle of the path). A
    link closer than the margin to an obstacle at an instant is drawn red.
    """
    trs = list(trajectories)
    fig = figure((5.0 * len(trs), 5.2), layout="constrained")
    for k, tr in enumerate(trs):
        ax = fig.add_subplot(1, len(trs), k + 1, projection="3d")
        ax.computed_zorder = False
        scene = Scene.from_dict(tr.info.obstacles) if tr.info.obstacles else Scene([])
        margin = float(tr.info.margin or 0.0)
        tt = 0.5 * (tr.t[0] + tr.t[-1]) if t_obstacles is None else t_obstacles
        idx = np.flatnonzero(tr.valid)
        idx = idx[np.linspace(0, idx.size - 1, min(instants, idx.size)).round().astype(int)] if idx.size else idx
        pts = _CM * forward.joint_positions(tr.arm, np.nan_to_num(tr.q))
        allp = np.concatenate([pts[idx].reshape(-1, 3), _CM * tr.p, [[0, 0, 0]]])
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        c, r = (lo + hi) / 2, max((hi - lo).max() / 2, 10.0) * 1.1
        box = (c[0] - r, c[0] + r, c[1] - r, c[1] + r)
        for shape in scene:
            _draw_shape(shape, ax, tt, box)
        ax.plot([0, 0], [0, 0], [0, _CM * tr.arm.base_height], color="0.35", lw=7, solid_capstyle="butt")
        from ..obstacles import clearances
        for j, i in enumerate(idx):
            s = j / max(len(idx) - 1, 1)
            col = tuple(np.array([0.62, 0.70, 0.85]) * (1 - s) + np.array([0.05, 0.15, 0.45]) * s)
            cl = clearances(tr.arm, tr.q[i], scene, tr.t[i]).min(axis=-1) if len(scene) else np.full(4, np.inf)
            for L in range(1, 4):
                ax.plot(*pts[i, L:L + 2].T, color="tab:red" if cl[L] < margin else col, lw=3.5, alpha=0.9,
                        solid_capstyle="round")
        ax.plot(*(_CM * tr.p).T, color="k", lw=1.2)
        ax.set_xlim(c[0] - r, c[0] + r)
        ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_zlim(max(c[2] - r, -5.0), max(c[2] - r, -5.0) + 2 * r)
        ax.set_box_aspect((1, 1, 1), zoom=0.9)
        ax.set_xlabel("x (cm)")
        ax.set_ylabel("y (cm)")
        ax.set_zlabel("z (cm)")
        ax.view_init(elev=18, azim=-58)
        cmin = np.nanmin(tr.clearance) if np.isfinite(tr.clearance).any() else math.nan
        ax.set_title(f"{_label(tr)}\nsmallest clearance {_CM * cmin:.1f} cm", fontsize=10)
    fig.suptitle("Arm at instants (light → dark with time) among the obstacles (red); "
                 "a link within the margin drawn red", fontsize=10)
    return fig


def plot_clearance(trajectories, margin=None):
    """clearance(t) (cm) of each trajectory on one plot, with the margin and the zero (contact) lines."""
    trs = list(trajectories)
    fig = figure((8.0, 3.8), layout="constrained")
    ax = fig.add_subplot()
    for k, tr in enumerate(trs):
        ax.plot(tr.t, _CM * tr.clearance, color=_color(tr, k), lw=1.8, label=_label(tr))
    if margin is None and trs:
        margin = trs[0].info.margin
    if margin is not None:
        ax.axhline(_CM * margin, color="tab:red", ls="--", lw=1, label=f"margin {_CM * margin:.0f} cm")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("smallest link-obstacle clearance (cm)")
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    return fig


def eps_map(arm, points, scene, margin, times, branch, n_eps=361):
    """The classes of the eps-t map, ``(n_eps, N)``: 0 infeasible, 1 feasible but colliding, 2 collision-free.

    From the exact sets (:func:`redkin.redundancy.redundant_ranges`,
    :func:`redkin.obstacles.freeset.free_ranges`) on the eps grid
    ``linspace(-pi, pi, n_eps)``; returns ``(grid, classes)``.
    """
    k = BRANCHES.index(tuple(branch))
    e = np.linspace(-math.pi, math.pi, n_eps)
    plain = redundant_ranges(arm, points)
    free = free_ranges(arm, points, scene, margin, times, branches=[k])
    out = np.zeros((n_eps, len(plain)), dtype=int)
    for i, (p, f) in enumerate(zip(plain, free)):
        out[:, i] = p.contains(e)[:, k].astype(int) + f.contains(e)[:, k].astype(int)
    return e, out


def plot_eps_map(arm, trajectories, scene, margin, n_eps=361):
    """The eps-t map (degrees, s) of the first trajectory's path and branch, each trajectory's eps(t) on it."""
    from matplotlib.colors import ListedColormap
    trs = list(trajectories)
    tr0 = trs[0]
    e, cls = eps_map(arm, tr0.p, scene, margin, tr0.t, tr0.branch, n_eps)
    fig = figure((8.6, 4.6), layout="constrained")
    ax = fig.add_subplot()
    cmap = ListedColormap(["0.55", "#f4a6a6", "white"])
    dt = tr0.t[1] - tr0.t[0] if tr0.t.size > 1 else 1.0
    ax.imshow(cls, origin="lower", aspect="auto", cmap=cmap, vmin=0, vmax=2, interpolation="nearest",
              extent=(tr0.t[0] - dt / 2, tr0.t[-1] + dt / 2, -180.0, 180.0))
    for k, tr in enumerate(trs):
        d = np.degrees((tr.eps + math.pi) % (2 * math.pi) - math.pi)
        d = np.where(np.abs(np.diff(d, prepend=d[0])) > 180, np.nan, d)       # break the line at the +-180 wrap
        ax.plot(tr.t, d, color=_color(tr, k), lw=2, label=_label(tr))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("ε (°)")
    ax.set_ylim(-180, 180)
    ax.set_yticks(range(-180, 181, 60))
    handles = [Patch(color="0.55", label="infeasible (reach, limits)"),
               Patch(color="#f4a6a6", label=f"feasible, a link within {_CM * margin:.0f} cm of an obstacle"),
               Patch(facecolor="white", edgecolor="0.5", label="collision-free")]
    ax.legend(handles=handles + ax.get_lines(), fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"{tr0.path.name}, branch {branch_text(tr0.branch)}: the redundant space along the path", fontsize=10)
    return fig


def plot_free_range(plain, free, margin=None):
    """One target's plain feasible eps set (grey) and collision-free set (green) per branch, degrees."""
    fig = figure((7.5, 3.0), layout="constrained")
    ax = fig.add_subplot()
    for k, br in enumerate(BRANCHES):
        for rr, color, h in ((plain, "0.7", 0.6), (free, "tab:green", 0.35)):
            for lo, hi in rr.intervals(k):
                for s in (0.0, -360.0):
                    a, b = math.degrees(lo) + s, math.degrees(hi) + s
                    if b > -180 and a < 180:
                        ax.barh(k, min(b, 180) - max(a, -180), left=max(a, -180), height=h, color=color)
    ax.set_yticks(range(4), [branch_text(b) for b in BRANCHES])
    ax.set_xlim(-180, 180)
    ax.set_xticks(range(-180, 181, 45))
    ax.set_xlabel("ε (°)")
    ax.set_ylabel("branch (base, elbow)")
    m = "" if margin is None else f", margin {_CM * margin:g} cm"
    ax.legend(handles=[Patch(color="0.7", label="feasible (§3)"), Patch(color="tab:green", label="collision-free" + m)],
              fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    p = ", ".join(f"{_CM * v:.1f}" for v in plain.p)
    ax.set_title(f"p = ({p}) cm", fontsize=10)
    return fig

"""Figures of tracked trajectories: paper Figs. 7-10, a policy comparison and an animation.

All functions take :class:`redkin.planning.Trajectory` objects and return a
Matplotlib ``Figure`` (no pyplot state; Agg canvas), or write a file. Like every
redkin figure they draw in the paper's units: lengths in cm, angles in degrees,
time in s, and say so on their axes.

* :func:`plot_path_3d` — Figs. 7 / 9: the end path in 3-D over the arm drawn at a few
  instants (fading from light to dark with time, each labelled with its t), the base
  plane z = 0 and the column O-A.
* :func:`plot_joints` — Figs. 8 / 10: q1..q4 and ε against t, invalid spans shaded.
* :func:`plot_comparison` — ε(t), manipulability(t) (eq. 45) and the joint-limit margin per policy.
* :func:`animate` — the arm moving along the path, GIF (Pillow) or MP4 (ffmpeg).

Examples
--------
>>> from redkin import powercube, paths
>>> tr = powercube().track(paths.eq43(), dt=0.1, policy="constant", eps=-0.5)
>>> fig = plot_joints(tr)
>>> len(fig.axes)
1
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from .._io import atomic_file
from .._numeric import runs as _runs
from ..kinematics import forward
from .canvas import figure
from .redundancy import branch_text

__all__ = ["plot_path_3d", "plot_joints", "plot_comparison", "animate", "instants_of", "DEFAULT_INSTANTS"]

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
_CM = 100.0
#: Arm instants drawn by :func:`plot_path_3d` by default.
DEFAULT_INSTANTS = 6
#: Axis labels of the 3-D figures (base frame, cm).
XYZ_LABELS = ("x (cm)", "y (cm)", "z (cm)")
# drawing order of the 3-D scene (computed_zorder is off): the path over the time labels over the arms
_Z_PLANE, _Z_COLUMN, _Z_ARM, _Z_TEXT, _Z_PATH = 1, 2, 3, 9, 10


def _figure(size):
    return figure(size, layout="constrained")



def _title(tr):
    return f"{tr.path.name}: policy {tr.policy.name}, branch {branch_text(tr.branch)}"


def _shade_invalid(ax, tr):
    for a, b in _runs(~tr.valid):
        t0 = tr.t[max(a - 1, 0)]
        t1 = tr.t[min(b, tr.t.size - 1)]
        ax.axvspan(t0, t1, color="0.85", zorder=0, lw=0)


def _equal_3d(ax, pts):
    lo, hi = np.nanmin(pts, axis=0), np.nanmax(pts, axis=0)
    c, r = (lo + hi) / 2, max(np.nanmax(hi - lo) / 2, 1e-3)
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1), zoom=0.92)
    return c, r


def _scene(ax, tr):
    """The 3-D axes of a trajectory in cm: equal scales over the path and the arm's valid postures,
    the base plane z = 0 (grey, translucent), the column O-A, labels. Returns the joint points (N, 5, 3) cm."""
    ax.computed_zorder = False
    P = np.full((tr.t.size, 5, 3), np.nan)
    if tr.valid.any():
        P[tr.valid] = _CM * forward.joint_positions(tr.arm, tr.q[tr.valid])
    l1 = _CM * tr.arm.base_height
    pts = np.concatenate([_CM * tr.p, P.reshape(-1, 3), [[0.0, 0.0, 0.0], [0.0, 0.0, l1]]])
    c, r = _equal_3d(ax, pts)
    x0, x1, y0, y1 = c[0] - r, c[0] + r, c[1] - r, c[1] + r
    plane = Poly3DCollection([[(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)]],
                             facecolor="0.75", edgecolor="0.6", alpha=0.35, zorder=_Z_PLANE)
    plane.set_gid("base plane")
    ax.add_collection3d(plane)
    t = np.linspace(0, 2 * np.pi, 60)
    ax.plot(4 * np.cos(t), 4 * np.sin(t), np.zeros_like(t), color="0.35", lw=1.5, zorder=_Z_COLUMN, gid="foot")
    ax.plot([0, 0], [0, 0], [0, l1], color="0.35", lw=7, solid_capstyle="butt", zorder=_Z_COLUMN, gid="column")
    ax.set_xlabel(XYZ_LABELS[0])
    ax.set_ylabel(XYZ_LABELS[1])
    ax.set_zlabel(XYZ_LABELS[2])
    ax.view_init(elev=22, azim=-62)
    return P


def instants_of(tr, n=DEFAULT_INSTANTS):
    """Indices of ``n`` valid samples spread evenly over the valid ones (fewer if fewer are valid), ascending.

    On a closed path (the end point returns to the start) the end is left out,
    as it would draw the first posture again: on a path valid throughout, the
    instants are ``start + k T / n``, k = 0 .. n-1; otherwise they include the
    first and the last valid sample.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"instants must be a positive integer, got {n!r}")
    idx = np.flatnonzero(tr.valid)
    if idx.size == 0:
        return idx
    if np.linalg.norm(tr.p[0] - tr.p[-1]) < 1e-9 and tr.valid[0] and tr.valid[-1]:
        pick = idx[(np.arange(n) * (idx.size - 1)) // n]
    else:
        pick = idx[np.linspace(0, idx.size - 1, n).round().astype(int)]
    return np.unique(pick)


def _fade(k, n):
    """Colour and alpha of the k-th of n instants: light grey-blue early, dark blue late."""
    s = 1.0 if n == 1 else k / (n - 1)
    c = np.array([0.62, 0.70, 0.85]) * (1 - s) + np.array([0.05, 0.15, 0.45]) * s
    return tuple(c), 0.45 + 0.55 * s


def plot_path_3d(tr, instants: int = DEFAULT_INSTANTS, fig=None):
    """Figs. 7 / 9: the target path, the reached part and the arm at ``instants`` valid times (cm).

    The arm (links A-B-C-D, from the top of the column) is drawn at the
    samples :func:`instants_of` picks, fading from light (early) to dark
    (late), each labelled ``t = … s`` at its wrist C. The path is drawn over
    the arms; the base plane z = 0 and the column O-A (length l1) are drawn
    for reference. Returns the Figure.
    """
    fig = fig or _figure((7.6, 6.8))
    ax = fig.add_subplot(projection="3d")
    P = _scene(ax, tr)
    p = _CM * tr.p
    idx = instants_of(tr, instants)
    for k, i in enumerate(idx):
        col, alpha = _fade(k, idx.size)
        a = P[i, 1:]
        ax.plot(a[:, 0], a[:, 1], a[:, 2], "-o", color=col, alpha=alpha, lw=2.6, ms=3.5, zorder=_Z_ARM + k / 100,
                gid="arm")
        ax.text(*P[i, 3], f" t = {tr.t[i]:.2f} s", color=_fade(idx.size - 1, idx.size)[0], fontsize=8,
                zorder=_Z_TEXT, gid="time", bbox=dict(boxstyle="round,pad=0.15", fc="w", ec=col, lw=0.8, alpha=0.8))
    ax.plot(p[:, 0], p[:, 1], p[:, 2], color="0.25", lw=1.2, ls="--", label="path p(t)", zorder=_Z_PATH,
            gid="path")
    reached = np.where(tr.valid[:, None], p, np.nan)
    ax.plot(reached[:, 0], reached[:, 1], reached[:, 2], color="tab:red", lw=2.4, label="tracked", zorder=_Z_PATH,
            gid="tracked")
    if idx.size:
        ax.plot(p[idx, 0], p[idx, 1], p[idx, 2], "o", color="tab:red", ms=5, mec="k", mew=0.6, zorder=_Z_PATH,
                gid="instants")
    handles = ax.get_legend_handles_labels()[0] + [
        Line2D([], [], color=_fade(0, 2)[0], lw=2.6, marker="o", ms=3.5, label="arm at an early instant"),
        Line2D([], [], color=_fade(1, 2)[0], lw=2.6, marker="o", ms=3.5, label="arm at a late instant (t at C)"),
        Line2D([], [], color="0.35", lw=5, label=f"column O-A ({_CM * tr.arm.base_height:g} cm)"),
        Patch(facecolor="0.75", edgecolor="0.6", alpha=0.35, label="base plane z = 0")]
    ax.set_title(_title(tr), fontsize=9)
    fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=8, frameon=False)
    return fig


def plot_joints(tr, deg: bool = True, fig=None):
    """Figs. 8 / 10: q1..q4 (and eps, dashed) against t; invalid spans shaded grey; the legend beside the axes."""
    fig = fig or _figure((8.0, 4.0))
    ax = fig.add_subplot()
    k = 180 / math.pi if deg else 1.0
    for j in range(4):
        ax.plot(tr.t, k * tr.q[:, j], color=_COLORS[j], label=f"q{j + 1}")
    ax.plot(tr.t, k * tr.eps, color="k", ls="--", lw=1, label="ε")
    _shade_invalid(ax, tr)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint angle (deg)" if deg else "joint angle (rad)")
    ax.set_title(_title(tr), fontsize=9)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    ax.grid(alpha=0.3)
    return fig


def _label(tr, deg):
    if tr.policy.name != "constant":
        return tr.policy.name
    e = tr.info.values.get("eps", float("nan"))
    return f"constant ε = {math.degrees(e):.1f}°" if deg else f"constant ε = {e:.3g} rad"


def plot_comparison(trajs, deg: bool = True, fig=None):
    """Policies side by side: eps(t), manipulability(t) (eq. 45, m^3) and min joint-limit margin(t) (% of range).

    One line per trajectory in each panel, the legend beside the top panel.
    """
    fig = fig or _figure((8.6, 7.0))
    axes = fig.subplots(3, 1, sharex=True)
    k = 180 / math.pi if deg else 1.0
    for c, tr in enumerate(trajs):
        col = _COLORS[c % len(_COLORS)]
        lab = _label(tr, deg)
        axes[0].plot(tr.t, k * tr.eps, color=col, label=lab)
        axes[1].plot(tr.t, tr.manipulability, color=col, label=lab)
        axes[2].plot(tr.t, 100 * tr.margin, color=col, label=lab)
    axes[0].set_ylabel("ε (deg)" if deg else "ε (rad)")
    axes[1].set_ylabel("manipulability (m³)")
    axes[2].set_ylabel("min joint-limit margin\n(% of the joint's range)")
    axes[2].set_xlabel("t (s)")
    if trajs:
        axes[0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    for ax in axes:
        ax.grid(alpha=0.3)
    if trajs:
        axes[0].set_title(f"{trajs[0].path.name}, branch {branch_text(trajs[0].branch)}, {trajs[0].arm.name}",
                          fontsize=9)
    return fig


def animate(tr, file, frames: int = 40, fps: int = 12, dpi: int = 100):
    """Write an animation of the arm along the path: ``.gif`` (PillowWriter) or ``.mp4`` (ffmpeg).

    ``frames`` samples evenly spaced in time; invalid samples show the path only.
    The figure is 8.4 x 6.3 in, so at the default ``dpi`` the frames are 840 x 630
    pixels; lengths in cm, each frame titled with its time. Returns the file name.
    Written under a temporary name with the same suffix and renamed
    (:func:`redkin._io.atomic_file`): a failed or interrupted run leaves no partial file.
    """
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    fig = figure((8.4, 6.3))
    ax = fig.add_axes((-0.04, 0.0, 1.08, 0.97), projection="3d")
    P = _scene(ax, tr)
    p = _CM * tr.p
    ax.plot(p[:, 0], p[:, 1], p[:, 2], color="0.25", lw=1.2, ls="--", zorder=_Z_PATH)
    (arm_line,) = ax.plot([], [], [], "-o", color=(0.05, 0.15, 0.45), lw=3, ms=4, zorder=_Z_ARM)
    (trace,) = ax.plot([], [], [], color="tab:red", lw=2.4, zorder=_Z_PATH)
    (tip,) = ax.plot([], [], [], "o", color="tab:red", mec="k", ms=6, zorder=_Z_PATH)
    title = fig.suptitle("", fontsize=11)
    idx = np.linspace(0, tr.t.size - 1, max(2, frames)).round().astype(int)

    def update(i):
        if tr.valid[i]:
            arm_line.set_data_3d(P[i, 1:, 0], P[i, 1:, 1], P[i, 1:, 2])
            tip.set_data_3d(p[i:i + 1, 0], p[i:i + 1, 1], p[i:i + 1, 2])
        else:
            arm_line.set_data_3d([], [], [])
            tip.set_data_3d([], [], [])
        done = np.where(tr.valid[: i + 1, None], p[: i + 1], np.nan)
        trace.set_data_3d(done[:, 0], done[:, 1], done[:, 2])
        title.set_text(f"{_title(tr)}\nt = {tr.t[i]:.2f} s, " + (f"ε = {math.degrees(tr.eps[i]):.0f}°" if tr.valid[i]
                                                              else "no valid configuration"))
        return arm_line, trace, tip, title

    anim = FuncAnimation(fig, update, frames=idx, blit=False)
    file = str(file)
    writer = FFMpegWriter(fps=fps) if file.lower().endswith(".mp4") else PillowWriter(fps=fps)
    with atomic_file(file, "wb") as fh:                   # the writer writes the temporary file by its name
        anim.save(fh.name, writer=writer, dpi=dpi)
    return file

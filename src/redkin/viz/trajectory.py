"""Figures of tracked trajectories: paper Figs. 7-10, a policy comparison and an animation.

All functions take :class:`redkin.trajectory.Trajectory` objects and return a
Matplotlib ``Figure`` (no pyplot state; Agg canvas), or write a file.

* :func:`plot_path_3d` — Figs. 7 / 9: the end path in 3-D with the arm drawn at a few instants.
* :func:`plot_joints` — Figs. 8 / 10: q1..q4 against t, invalid spans shaded.
* :func:`plot_comparison` — eps(t), manipulability(t) (eq. 45) and the joint-limit margin per policy.
* :func:`animate` — the arm moving along the path, GIF (Pillow) or MP4 (ffmpeg).

>>> from redkin import powercube, paths
>>> tr = powercube().track(paths.eq43(), dt=0.1, policy="constant", eps=-0.5)
>>> fig = plot_joints(tr)
>>> len(fig.axes)
1
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .._io import atomic_file
from .._numeric import runs as _runs
from ..kinematics import forward

__all__ = ["plot_path_3d", "plot_joints", "plot_comparison", "animate"]

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def _figure(size):
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _title(tr):
    b = tr.branch
    return f"{tr.path.name}: policy {tr.policy}, branch ({b[0]:+d}, {b[1]:+d})"


def _shade_invalid(ax, tr):
    for a, b in _runs(~tr.ok):
        t0 = tr.t[max(a - 1, 0)]
        t1 = tr.t[min(b, tr.t.size - 1)]
        ax.axvspan(t0, t1, color="0.85", zorder=0, lw=0)


def _draw_arm(ax, tr, i, color="k", alpha=1.0, lw=2.0):
    pts = forward.joint_positions(tr.arm, tr.q[i])
    return ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-o", color=color, alpha=alpha, lw=lw, ms=3)[0]


def _equal_3d(ax, pts):
    lo, hi = np.nanmin(pts, axis=0), np.nanmax(pts, axis=0)
    c, r = (lo + hi) / 2, max(np.nanmax(hi - lo) / 2, 1e-3)
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)


def plot_path_3d(tr, instants: int = 5, fig=None):
    """Figs. 7 / 9: the target path (m), the reached points and the arm at ``instants`` valid times.

    Returns the Figure.
    """
    fig = fig or _figure((6.0, 5.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(tr.p[:, 0], tr.p[:, 1], tr.p[:, 2], color="0.6", lw=1, ls="--", label="path p(t)")
    reached = np.where(tr.ok[:, None], tr.p, np.nan)
    ax.plot(reached[:, 0], reached[:, 1], reached[:, 2], color="tab:red", lw=2, label="tracked")
    idx = np.flatnonzero(tr.ok)
    pts = [tr.p, np.zeros((1, 3))]
    if idx.size:
        pick = idx[np.linspace(0, idx.size - 1, max(1, instants)).round().astype(int)]
        for k, i in enumerate(np.unique(pick)):
            _draw_arm(ax, tr, i, color="k", alpha=0.3 + 0.7 * (k + 1) / len(pick))
            pts.append(forward.joint_positions(tr.arm, tr.q[i]))
    _equal_3d(ax, np.concatenate(pts))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(_title(tr), fontsize=9)
    ax.legend(loc="upper left", fontsize=8)
    return fig


def plot_joints(tr, deg: bool = True, fig=None):
    """Figs. 8 / 10: q1..q4 (and eps, dashed) against t; invalid spans shaded grey."""
    fig = fig or _figure((7.0, 4.0))
    ax = fig.add_subplot()
    k = 180 / math.pi if deg else 1.0
    for j in range(4):
        ax.plot(tr.t, k * tr.q[:, j], color=_COLORS[j], label=f"q{j + 1}")
    ax.plot(tr.t, k * tr.eps, color="k", ls="--", lw=1, label="ε")
    _shade_invalid(ax, tr)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint angle (deg)" if deg else "joint angle (rad)")
    ax.set_title(_title(tr), fontsize=9)
    ax.legend(fontsize=8, ncol=5, loc="best")
    ax.grid(alpha=0.3)
    return fig


def plot_comparison(trajs, deg: bool = True, fig=None):
    """Policies side by side: eps(t), manipulability(t) (eq. 45, m^3) and min joint-limit margin(t)."""
    fig = fig or _figure((7.5, 7.0))
    axes = fig.subplots(3, 1, sharex=True)
    k = 180 / math.pi if deg else 1.0
    for c, tr in enumerate(trajs):
        col = _COLORS[c % len(_COLORS)]
        e = tr.params.get("eps", float("nan"))
        lab = tr.policy if tr.policy != "constant" else (f"constant ε = {math.degrees(e):.1f}°" if deg
                                                         else f"constant ε = {e:.3g} rad")
        axes[0].plot(tr.t, k * tr.eps, color=col, label=lab)
        axes[1].plot(tr.t, tr.manipulability, color=col, label=lab)
        axes[2].plot(tr.t, tr.margin, color=col, label=lab)
    axes[0].set_ylabel("ε (deg)" if deg else "ε (rad)")
    axes[1].set_ylabel("manipulability (m³)")
    axes[2].set_ylabel("min limit margin")
    axes[2].set_xlabel("t (s)")
    axes[0].legend(fontsize=7, ncol=2)
    for ax in axes:
        ax.grid(alpha=0.3)
    if trajs:
        b = trajs[0].branch
        axes[0].set_title(f"{trajs[0].path.name}, branch ({b[0]:+d}, {b[1]:+d}), {trajs[0].arm.name}", fontsize=9)
    return fig


def animate(tr, file, frames: int = 60, fps: int = 15, dpi: int = 80):
    """Write an animation of the arm along the path: ``.gif`` (PillowWriter) or ``.mp4`` (ffmpeg).

    ``frames`` samples evenly spaced in time; invalid samples show the path only.
    Returns the file name. Written under a temporary name with the same suffix and renamed
    (:func:`redkin._io.atomic_file`): a failed or interrupted run leaves no partial file.
    """
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    fig = _figure((5.0, 4.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(tr.p[:, 0], tr.p[:, 1], tr.p[:, 2], color="0.6", lw=1, ls="--")
    reach = tr.arm.reach + abs(tr.arm.base_height)
    pts = [tr.p, np.zeros((1, 3))]
    if tr.ok.any():
        pts.append(forward.joint_positions(tr.arm, tr.q[tr.ok]).reshape(-1, 3))
    _equal_3d(ax, np.concatenate(pts) if reach > 0 else tr.p)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    (arm_line,) = ax.plot([], [], [], "-o", color="k", lw=2, ms=3)
    (trace,) = ax.plot([], [], [], color="tab:red", lw=2)
    title = ax.set_title("", fontsize=9)
    idx = np.linspace(0, tr.t.size - 1, max(2, frames)).round().astype(int)

    def update(i):
        if tr.ok[i]:
            P = forward.joint_positions(tr.arm, tr.q[i])
            arm_line.set_data_3d(P[:, 0], P[:, 1], P[:, 2])
        else:
            arm_line.set_data_3d([], [], [])
        done = np.where(tr.ok[: i + 1, None], tr.p[: i + 1], np.nan)
        trace.set_data_3d(done[:, 0], done[:, 1], done[:, 2])
        title.set_text(f"{_title(tr)}\nt = {tr.t[i]:.2f} s" + ("" if tr.ok[i] else " (no valid configuration)"))
        return arm_line, trace, title

    anim = FuncAnimation(fig, update, frames=idx, blit=False)
    file = str(file)
    writer = FFMpegWriter(fps=fps) if file.lower().endswith(".mp4") else PillowWriter(fps=fps)
    with atomic_file(file, "wb") as fh:                   # the writer writes the temporary file by its name
        anim.save(fh.name, writer=writer, dpi=dpi)
    return file

"""Figures of the dynamics and the simulation: torques with their limits, tracking errors, animation frames."""
from __future__ import annotations

import numpy as np

from .canvas import figure

__all__ = ["plot_torques", "plot_tracking", "write_gif", "plot_arm_frames"]

_COLORS = ("C0", "C1", "C2", "C3", "C4", "C5")


def plot_torques(trajectories, labels, title=""):
    """tau(t) (N m) of each joint for one or more trajectories, the limits dashed where within 3x the peak;
    a last panel: |tau_j| / limit_j (%) of every joint, 100 % = on a limit."""
    n = trajectories[0].tau.shape[1]
    fig = figure((9, 2.0 * (n + 1)))
    axes = fig.subplots(n + 1, 1, sharex=True)
    ax = axes[-1]
    for k, (tr, lab) in enumerate(zip(trajectories, labels)):
        use = 100 * np.abs(tr.tau) / np.asarray(tr.arm.torque_limits, dtype=float)
        for j in range(n):
            ax.plot(tr.t, use[:, j], color=_COLORS[k], lw=1.0, ls=("-", "--", ":", "-.", "-", "--")[j],
                    label=f"q{j + 1}" if k == 0 else None)
    ax.axhline(100, color="k", lw=1.0)
    ax.set_ylabel("|τ| / limit (%)")
    ax.set_ylim(0, max(105, float(np.nanmax([100 * np.nanmax(np.abs(tr.tau) / tr.arm.torque_limits)
                                               for tr in trajectories])) * 1.1))
    ax.legend(loc="upper left", fontsize=7, ncol=n)
    ax.grid(alpha=0.3)
    for j, ax in enumerate(axes[:-1]):
        for k, (tr, lab) in enumerate(zip(trajectories, labels)):
            ax.plot(tr.t, tr.tau[:, j], color=_COLORS[k], lw=1.3, label=lab)
            lim = float(tr.arm.torque_limits[j])
            if np.isfinite(lim) and lim <= 3 * np.nanmax(np.abs(tr.tau[:, j])):
                ax.axhline(lim, color=_COLORS[k], ls="--", lw=0.8)
                ax.axhline(-lim, color=_COLORS[k], ls="--", lw=0.8)
        ax.set_ylabel(f"τ{j + 1} (N·m)")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(title + "  (dashed: torque limits where within 3x the peak; last panel: all limits)")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    return fig


def plot_tracking(results, labels, title=""):
    """End-point error (mm, log scale) and the largest joint error (mrad) over time of several simulations."""
    fig = figure((9, 5))
    a1, a2 = fig.subplots(2, 1, sharex=True)
    for k, (r, lab) in enumerate(zip(results, labels)):
        a1.semilogy(r.t, np.maximum(r.error * 1e3, 1e-6), color=_COLORS[k % 6], lw=1.2, label=lab)
        a2.semilogy(r.t, np.maximum(np.abs(r.joint_error).max(axis=1) * 1e3, 1e-6), color=_COLORS[k % 6], lw=1.2)
    a1.axhline(1.0, color="k", ls=":", lw=0.8)
    a1.set_ylabel("end-point error (mm)")
    a2.set_ylabel("max joint error (mrad)")
    a2.set_xlabel("t (s)")
    a1.legend(fontsize=8, ncol=2)
    a1.set_title(title)
    for a in (a1, a2):
        a.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig


def plot_arm_frames(result, frames=30):
    """Matplotlib drawings of the simulated arm (side view, arm plane) when MuJoCo cannot render: RGB frames."""
    from ..kinematics import joint_positions
    out = []
    for i in np.linspace(0, result.t.size - 1, frames).round().astype(int):
        fig = figure((3.2, 2.4), dpi=100)
        ax = fig.add_subplot(111, projection="3d")
        P = joint_positions(result.arm, result.q[i])
        ax.plot(P[:, 0], P[:, 1], P[:, 2], "o-", color="C1", lw=3)
        ax.plot(*result.p_ref[:i + 1].T, color="C0", lw=0.8)
        ax.set_xlim(-0.6, 0.6), ax.set_ylim(-0.6, 0.6), ax.set_zlim(0, 1.0)
        ax.set_title(f"t = {result.t[i]:.2f} s", fontsize=8)
        fig.canvas.draw()
        out.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    return out


def write_gif(frames, path, fps=10):
    """Write RGB frames as a looping GIF (atomically); returns the path."""
    from PIL import Image

    from .._io import atomic_file
    imgs = [Image.fromarray(f) for f in frames]
    with atomic_file(path, "wb") as fh:
        imgs[0].save(fh, format="GIF", save_all=True, append_images=imgs[1:], duration=int(1000 / fps), loop=0)
    return path

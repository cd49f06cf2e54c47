"""Frames of a simulated run from MuJoCo's offscreen renderer (headless: ``MUJOCO_GL=egl`` or ``osmesa``).

:func:`render_frames` returns RGB frames, or None when no OpenGL backend
starts (the caller then falls back to Matplotlib drawings and says so).
"""
from __future__ import annotations

import numpy as np

from .mjcf import to_mjcf

__all__ = ["render_frames"]


def render_frames(result, frames=20, width=288, height=216):
    """``frames`` RGB images (height, width, 3) uint8 of ``result`` (a SimResult), evenly in time; None without GL."""
    try:
        import mujoco
        m = mujoco.MjModel.from_xml_string(to_mjcf(result.arm))
        d = mujoco.MjData(m)
        r = mujoco.Renderer(m, height, width)
    except Exception:                                  # no OpenGL context (no EGL / OSMesa): fall back
        return None
    cam = mujoco.MjvCamera()
    cam.lookat[:] = [0.3, 0.0, 0.45]
    cam.distance, cam.azimuth, cam.elevation = 2.0, 135.0, -20.0
    out = []
    try:
        for i in np.linspace(0, result.t.size - 1, frames).round().astype(int):
            d.qpos[:] = result.q[i]
            mujoco.mj_forward(m, d)
            r.update_scene(d, camera=cam)
            out.append(r.render().copy())
    finally:
        r.close()
    return out

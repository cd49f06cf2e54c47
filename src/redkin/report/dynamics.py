"""Report section: dynamics, torque limits (eq. 47) and PD / computed-torque tracking in MuJoCo.

:func:`dynamics_section`: tau(t) of eqs. (43) and (44) for the manipulability
policy with the torque limits; the torque-bounded eps choice on an arm whose
q2 limit is scaled below that trajectory's peak; the end-point error of PD, PD
with gravity compensation and computed torque on both paths, with and without
a 1 kg payload the controller does not know; the controller x path table; an
animation of the simulated arm (MuJoCo's renderer, else Matplotlib drawings).
"""
from __future__ import annotations

import time

import numpy as np

from ..planning import paths as P
from .. import planning as T
from ..sim import simulate
from ..sim.render import render_frames
from ..viz import dynamics as VD
from .html import figure_html, html_table, image_html

__all__ = ["dynamics_section", "CONTROLLER_ROWS", "TABLE_HEADER"]

#: (label, controller, options) of the simulations in the table.
CONTROLLER_ROWS: tuple[tuple[str, str, dict], ...] = (("PD", "pd", {}), ("PD + gravity", "pd", {"gravity_comp": True}),
                   ("computed torque", "computed-torque", {}))
#: Sample step (s) of the torque-bounded example (coarser than the figures' 0.01 s: it tracks up to ten times).
BOUNDED_DT = 0.02
TABLE_HEADER = ["path", "controller", "payload (kg)", "max error (mm)", "RMS error (mm)", "max error after 0.1 s (mm)",
                "peak |τ| q1..q4 (N·m)", "saturated (s)", "energy (J)"]


def _g(v, f="{:.3g}"):
    return f.format(v)


def dynamics_section(arm, out, progress=lambda text: None, duration=None, frames=20):
    """(title, html) of the dynamics and simulation section; figures written into ``out``.

    ``duration`` (s): of the simulations (default the paths' 3 s); ``frames`` of the animation.
    """
    t0 = time.perf_counter()
    parts = []
    progress("dynamics: trajectories")
    trs = {name: T.track(arm, getattr(P, name)(), 0.01, "manipulability") for name in ("eq43", "eq44")}
    lim = arm.torque_limits
    parts.append("<p>Inverse dynamics (recursive Newton–Euler, <code>redkin.dynamics</code>) of the manipulability "
                 "trajectories at dt = 10 ms. Inertial parameters: the PowerCube module masses of SCHUNK's LWA "
                 "URDF on solid cylinders (estimates, docs/dynamics.md); torque limits "
                 + ", ".join(f"q{j + 1} {v:g}" for j, v in enumerate(lim)) + " N·m (the LWA URDF's efforts). "
                 "Gravity 9.81 m/s² along −z; no payload.</p>")
    for name, tr in trs.items():
        r = tr.report()["torque"]
        parts.append(figure_html(VD.plot_torques([tr], ["manipulability"], f"τ(t), {name}"), out,
                                 f"dynamics_tau_{name}.png",
                                 f"τ(t) of {name}, manipulability policy: peak |τ| "
                                 + ", ".join(f"{v:.3g}" for v in r["peak"]) + " N·m; "
                                 + ("within the limits" if r["ok"] else f"{r['violating_samples']} samples exceed")))
    # the torque bound of eq. (47): limits scaled down until eq. 44 exceeds them
    progress("dynamics: torque-bounded eps")
    tr44 = trs["eq44"]
    peak = np.nanmax(np.abs(tr44.tau), axis=0)
    scaled = np.array(lim, dtype=float)
    scaled[1] = 0.85 * peak[1]
    weak = arm.with_dynamics(torque_limits=scaled, name=arm.name + " (q2 limit 0.85 x peak)")
    plain = T.track(weak, P.eq44(), BOUNDED_DT, "manipulability")
    bounded = T.track(weak, P.eq44(), BOUNDED_DT, "manipulability", torque_limits=True)
    info = bounded.info.torque
    rp, rb = plain.report()["torque"], bounded.report()["torque"]
    parts.append(figure_html(VD.plot_torques([plain, bounded], ["manipulability", "manipulability, τ-bounded ε"],
                                             "eq44 with the q2 limit at 85% of its peak"), out,
                             "dynamics_tau_bounded.png",
                             f"eq. (47) in full (dt = {BOUNDED_DT:g} s): q2's limit set to {scaled[1]:.3g} N·m "
                             "(85% of the unbounded peak at dt = 0.01 s). "
                             f"Unbounded ε: {rp['violating_samples']} samples exceed; ε chosen within the τ bounds "
                             f"(cut at {info['scale']:g} x the limits, smoothed): "
                             + ("every sample within the limits" if info["ok"] else
                                f"{info['violating_samples']} samples still exceed") + "."))
    e_diff = float(np.nanmax(np.abs(bounded.eps - plain.eps)))
    parts.append(f"<p>The τ-bounded ε differs from the unbounded one by up to {np.degrees(e_diff):.1f}° and keeps "
                 f"q2's peak at {rb['peak'][1]:.3g} N·m (unbounded {rp['peak'][1]:.3g} N·m); mean manipulability "
                 f"{np.nanmean(bounded.manipulability):.4g} m³ against {np.nanmean(plain.manipulability):.4g} m³. "
                 "With the preset's limits neither path comes near them (peaks above), so the bound does not change "
                 "ε there.</p>")
    # simulations
    progress("dynamics: simulations")
    rows, res = [], {}
    for name, tr in trs.items():
        for payload in (0.0, 1.0):
            for label, ctrl, opts in CONTROLLER_ROWS:
                r = simulate(tr, ctrl, payload=payload, duration=duration, **opts)
                res[(name, label, payload)] = r
                rep = r.report()
                rows.append([name, label, f"{payload:g}", _g(rep["error_max"] * 1e3), _g(rep["error_rms"] * 1e3),
                             _g(rep["error_max_after_settle"] * 1e3),
                             ", ".join(f"{v:.3g}" for v in rep["peak_torque"]),
                             _g(sum(rep["saturated_time"]), "{:.3f}"), _g(rep["energy"])])
    for name in trs:
        sel = [(k, v) for k, v in res.items() if k[0] == name]
        parts.append(figure_html(VD.plot_tracking([v for _, v in sel],
                                                  [f"{k[1]}, payload {k[2]:g} kg" for k, _ in sel],
                                                  f"tracking {name} in MuJoCo (1 kHz, kp = 400, kd = 40)"), out,
                                 f"dynamics_tracking_{name}.png",
                                 f"End-point and joint error of {name}: the payload is unknown to the controllers."))
    ct = res[("eq43", "computed torque", 0.0)].report()
    pd = res[("eq43", "PD", 0.0)].report()
    parts.append(f"<p>Computed torque tracks eq. (43) to {ct['error_max_after_settle'] * 1e3:.3g} mm after 0.1 s; "
                 f"PD with the same gains (400 N·m/rad, 40 N·m·s/rad) to {pd['error_max_after_settle'] * 1e3:.3g} mm "
                 f"({pd['error_max_after_settle'] / ct['error_max_after_settle']:.0f}x worse). The unknown 1 kg payload "
                 "costs computed torque more than PD + gravity: its error loop is M(q)·kp stiff, softer than PD's "
                 "kp at the wrist.</p>")
    parts.append(html_table(TABLE_HEADER, rows, caption="Controller × path (MuJoCo, dt = 1 ms, controller at 1 kHz, "
                                                        "no noise or delay; errors of the end point, energy = ∫|τ·q̇| dt)"))
    progress("dynamics: animation")
    r = res[("eq43", "computed torque", 0.0)]
    n_frames = frames
    frames = render_frames(r, frames=n_frames)
    how = "MuJoCo's offscreen renderer"
    if frames is None:
        frames = VD.plot_arm_frames(r, frames=n_frames)
        how = "Matplotlib drawings (no OpenGL backend started for MuJoCo's renderer)"
    VD.write_gif(frames, out / "dynamics_sim_eq43.gif")
    parts.append(image_html("dynamics_sim_eq43.gif", f"eq43 under computed torque in MuJoCo, drawn by {how}."))
    parts.append(f"<p>Section built in {time.perf_counter() - t0:.1f} s.</p>")
    return "Dynamics, torque limits (eq. 47) and control in MuJoCo", "\n".join(parts)

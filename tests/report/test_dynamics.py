"""Report section "Dynamics ... in MuJoCo": torque figures, the torque-bounded eps, tracking, the table, the GIF."""
from __future__ import annotations

import redkin
from redkin.report import build_report
from redkin.report.dynamics import TABLE_HEADER, dynamics_section
from report.page import parse_page


def test_dynamics_section(tmp_path):
    path = build_report(redkin.powercube(), tmp_path, quiet=True,
                        sections=[lambda arm, out, progress: dynamics_section(arm, out, progress, duration=1.0,
                                                                              frames=3)])
    page = parse_page(path.read_text(encoding="utf-8"))
    caps = dict(page.images)
    for name in ("dynamics_tau_eq43.png", "dynamics_tau_eq44.png", "dynamics_tau_bounded.png",
                 "dynamics_tracking_eq43.png", "dynamics_tracking_eq44.png", "dynamics_sim_eq43.gif"):
        assert name in caps and (tmp_path / name).stat().st_size > 0
    assert "every sample within the limits" in caps["dynamics_tau_bounded.png"]
    t = page.table("Controller × path")
    assert t.header == TABLE_HEADER and len(t.rows) == 12
    after = dict(((p, c, w), float(v)) for p, c, w, v in zip(t.column("path"), t.column("controller"),
                                                              t.column("payload (kg)"),
                                                              t.column("max error after 0.1 s (mm)")))
    for p in ("eq43", "eq44"):
        assert after[(p, "computed torque", "0")] <= 1.0 < after[(p, "PD", "0")]

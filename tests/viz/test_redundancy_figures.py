"""Figures of the redundant space (redkin.viz.redundancy) and the report section that shows them."""
import numpy as np
from matplotlib.figure import Figure

import redkin
from redkin.report.redundancy import redundancy_section
from redkin.viz import redundancy as PR
from redkin.viz.redundancy import D1

TAU = 2 * np.pi


def test_figures_and_report_section(tmp_path):
    lwa = redkin.powercube("lwa")
    for fig in (PR.fig5(lwa), PR.fig11(lwa), PR.fig12(lwa), PR.fig13(redkin.powercube()),
                PR.redundancy_heatmap(lwa, n=40), PR.range_plot(lwa, D1), PR.fig5(lwa, (2.0, 0.0, 0.0))):
        assert isinstance(fig, Figure)
    m, z, mu = PR.heatmap_grid(lwa, n=30)
    assert mu.shape == (30, 30, 2) and np.all((mu >= 0) & (mu <= TAU))
    rows = dict(PR.joint_table(lwa, D1, PR.EPS1, (+1, +1)))
    assert rows["outside feasible set"] != "none" and rows["q2 range"].startswith("—")
    steps = []
    title, body = redundancy_section(lwa, tmp_path, steps.append)
    assert "Fig. 11" in body and "Exactness" in body and steps
    for name in ("redundancy_fig5.png", "redundancy_fig11.png", "redundancy_fig12.png", "redundancy_fig13.png",
                 "redundancy_map_0.png", "redundancy_map_1.png"):
        assert (tmp_path / name).stat().st_size > 10_000

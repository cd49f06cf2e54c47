"""Figures of a design study (issue 15): what is drawn, in the stated units."""
import math

import numpy as np
import pytest

from redkin.analysis import StudyResult
from redkin.viz.study import plot_link_map, plot_pareto


def result():
    rows = []
    for l3 in (0.2, 0.3):
        for l4 in (0.1, 0.2):
            rows.append(dict(name=f"{l3}/{l4}", base_height=0.3, l2=0.3, l3=l3, l4=l4, targets=4,
                             reachable=0.5 + l3, mean_measure=2.0 - l3 - 3 * l4, min_measure=0.1,
                             min_manipulability=0.01, dead_share=0.1, dead_volume=1e-6))
    return StudyResult(rows)


def test_pareto_figure_draws_the_front_in_percent_and_degrees():
    res = result()
    fig = plot_pareto(res, highlight="0.3/0.2")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "reachable targets (%)" and ax.get_ylabel() == "mean feasible ε measure (deg)"
    front = res.pareto()
    line = ax.lines[0]
    np.testing.assert_allclose(sorted(line.get_xdata()), sorted(100 * r["reachable"] for r in front))
    np.testing.assert_allclose(sorted(line.get_ydata()), sorted(math.degrees(r["mean_measure"]) for r in front))
    assert {t.get_text() for t in ax.texts} == {r["name"] for r in front}
    with pytest.raises(ValueError):
        plot_pareto(res, ("reachable",))


def test_link_map_puts_each_candidate_in_its_cell():
    fig = plot_link_map(result(), "l3", "l4", ("mean_measure",))
    ax = fig.axes[0]
    assert ax.get_xlabel() == "l3 (cm)" and [t.get_text() for t in ax.get_xticklabels()] == ["20", "30"]
    img = ax.images[0].get_array()
    assert img[0, 1] == pytest.approx(math.degrees(2.0 - 0.3 - 0.3))     # l4 = 0.1 row, l3 = 0.3 column


def test_mixed_link_counts_plot_shares_and_one_n_other_than_3_plots_deg_powers():
    rows = [dict(name=f"n{n}", n_links=n, base_height=0.3, l2=0.3, l3=0.3, l4=0.2, l5=0.1 if n == 4 else math.nan,
                 targets=4, reachable=r, mean_measure=m, min_measure=0.1, mean_share=m / (2 * math.pi) ** (n - 2),
                 min_share=0.01, min_manipulability=0.01, dead_share=0.1, dead_volume=1e-6)
            for n, r, m in ((3, 0.9, 1.5), (4, 0.95, 8.0))]
    ax = plot_pareto(StudyResult(rows)).axes[0]
    assert ax.get_ylabel() == "mean feasible share of the redundant-angle torus (%)"
    np.testing.assert_allclose(sorted(ax.lines[0].get_ydata()), sorted(100 * r["mean_share"] for r in rows))
    ax = plot_pareto(StudyResult(rows[1:])).axes[0]
    assert ax.get_ylabel() == "mean feasible φ measure (deg^2)"
    assert ax.collections[0].get_offsets().shape[0] + len(ax.lines[0].get_xdata()) == 1
    np.testing.assert_allclose(ax.lines[0].get_ydata(), [8.0 * (180 / math.pi) ** 2])

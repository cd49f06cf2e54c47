"""redkin.viz.trajectory: Figs. 7-10, the policy comparison and the animation show the tracked trajectory."""
import math

import numpy as np
import pytest
from matplotlib.patches import Rectangle
from PIL import Image

import redkin
from redkin import paths
from redkin.viz import trajectory as PT


@pytest.fixture(scope="module")
def trs():
    """eq43 on the preset (all valid) and on the LWA limits (gaps), dt = 0.05 s."""
    return (redkin.powercube().track(paths.eq43(), dt=0.05, policy="manipulability"),
            redkin.powercube("lwa").track(paths.eq43(), dt=0.05, policy="manipulability"))


def test_plot_joints_draws_q_and_eps_in_degrees(trs):
    tr = trs[0]
    (ax,) = PT.plot_joints(tr).axes
    assert len(ax.lines) == 5
    for j in range(4):
        np.testing.assert_allclose(ax.lines[j].get_ydata(), np.degrees(tr.q[:, j]))
        np.testing.assert_array_equal(ax.lines[j].get_xdata(), tr.t)
    np.testing.assert_allclose(ax.lines[4].get_ydata(), np.degrees(tr.eps))
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["q1", "q2", "q3", "q4", "ε"]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("t (s)", "joint angle (deg)")
    assert "branch (+1, +1)" in ax.get_title() and "manipulability" in ax.get_title()
    (rad,) = PT.plot_joints(tr, deg=False).axes
    np.testing.assert_allclose(rad.lines[1].get_ydata(), tr.q[:, 1])
    assert rad.get_ylabel() == "joint angle (rad)"


def test_plot_joints_shades_every_invalid_span(trs):
    ok_tr, gap_tr = trs
    assert not PT.plot_joints(ok_tr).axes[0].patches
    ax = PT.plot_joints(gap_tr).axes[0]
    spans = [(r.get_x(), r.get_x() + r.get_width()) for r in ax.patches if isinstance(r, Rectangle)]
    bad = ~gap_tr.ok
    n_gaps = int(bad[0]) + int(np.count_nonzero(bad[1:] & ~bad[:-1]))
    assert n_gaps >= 2 and len(spans) == n_gaps == len(ax.patches)
    for t in gap_tr.t[bad]:                               # every invalid sample lies under a grey span
        assert any(a <= t <= b for a, b in spans)
    for t in gap_tr.t[1:-1][gap_tr.ok[:-2] & gap_tr.ok[1:-1] & gap_tr.ok[2:]]:   # valid inside a run: not
        assert not any(a < t < b for a, b in spans)
    assert np.all(np.isnan(ax.lines[0].get_ydata()[bad]))


def test_plot_path_3d_draws_the_path_tracked_part_and_arms(trs):
    tr = trs[1]
    (ax,) = PT.plot_path_3d(tr, instants=4).axes
    path, tracked, *arms = ax.lines
    np.testing.assert_allclose(np.stack(path.get_data_3d(), -1), tr.p)
    reached = np.stack(tracked.get_data_3d(), -1)
    np.testing.assert_allclose(reached[tr.ok], tr.p[tr.ok])
    assert np.all(np.isnan(reached[~tr.ok]))
    assert len(arms) == 4
    for ln in arms:                                       # each arm drawn ends on the path at a valid sample
        end = np.array([c[-1] for c in ln.get_data_3d()])
        assert np.min(np.linalg.norm(tr.p[tr.ok] - end, axis=1)) < 1e-9
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (m)", "y (m)", "z (m)")


def test_plot_comparison_one_line_per_policy_per_panel(trs):
    a = redkin.powercube()
    ts = [trs[0], a.track(paths.eq43(), dt=0.05, policy="constant", eps=math.radians(-30))]
    fig = PT.plot_comparison(ts)
    axes = fig.axes
    assert len(axes) == 3 and all(len(ax.lines) == 2 for ax in axes)
    np.testing.assert_allclose(axes[0].lines[1].get_ydata(), np.degrees(ts[1].eps))
    np.testing.assert_allclose(axes[1].lines[0].get_ydata(), ts[0].manipulability)
    np.testing.assert_allclose(axes[2].lines[0].get_ydata(), ts[0].margin, equal_nan=True)
    assert axes[0].get_ylabel() == "ε (deg)" and axes[1].get_ylabel() == "manipulability (m³)"
    assert "(fraction of range)" in axes[2].get_ylabel() and axes[2].get_xlabel() == "t (s)"
    assert [t.get_text() for t in axes[0].get_legend().get_texts()] == ["manipulability", "constant ε = -30.0°"]


def test_animate_writes_one_gif_frame_per_frame(tmp_path, trs):
    f = PT.animate(trs[1], tmp_path / "a.gif", frames=4, dpi=40)
    assert f == str(tmp_path / "a.gif")
    with Image.open(f) as im:
        assert im.format == "GIF" and im.n_frames == 4

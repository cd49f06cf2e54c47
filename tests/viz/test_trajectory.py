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
    bad = ~gap_tr.valid
    n_gaps = int(bad[0]) + int(np.count_nonzero(bad[1:] & ~bad[:-1]))
    assert n_gaps >= 2 and len(spans) == n_gaps == len(ax.patches)
    for t in gap_tr.t[bad]:                               # every invalid sample lies under a grey span
        assert any(a <= t <= b for a, b in spans)
    for t in gap_tr.t[1:-1][gap_tr.valid[:-2] & gap_tr.valid[1:-1] & gap_tr.valid[2:]]:   # valid inside a run: not
        assert not any(a < t < b for a, b in spans)
    assert np.all(np.isnan(ax.lines[0].get_ydata()[bad]))


def by_gid(ax, gid):
    return [a for a in [*ax.lines, *ax.texts, *ax.collections] if a.get_gid() == gid]


def test_plot_path_3d_draws_the_path_tracked_part_and_arms_in_cm(trs):
    tr = trs[1]
    (ax,) = PT.plot_path_3d(tr, instants=4).axes
    (path,), (tracked,) = by_gid(ax, "path"), by_gid(ax, "tracked")
    np.testing.assert_allclose(np.stack(path.get_data_3d(), -1), 100 * tr.p)
    reached = np.stack(tracked.get_data_3d(), -1)
    np.testing.assert_allclose(reached[tr.valid], 100 * tr.p[tr.valid])
    assert np.all(np.isnan(reached[~tr.valid]))
    arms = by_gid(ax, "arm")
    assert len(arms) == 4
    for ln in arms:                                       # each arm: A, B, C, D, ending on the path at a valid sample
        pts = np.stack(ln.get_data_3d(), -1)
        np.testing.assert_allclose(pts[0], [0, 0, 100 * tr.arm.base_height], atol=1e-9)
        assert np.min(np.linalg.norm(100 * tr.p[tr.valid] - pts[-1], axis=1)) < 1e-7
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (cm)", "y (cm)", "z (cm)")


@pytest.mark.parametrize("n", [5, 6, 8])
def test_fig7_draws_n_fading_arms_with_n_time_labels(trs, n):
    tr = trs[0]
    (ax,) = PT.plot_path_3d(tr, instants=n).axes
    arms, labels = by_gid(ax, "arm"), by_gid(ax, "time")
    idx = PT.instants_of(tr, n)
    assert len(arms) == len(labels) == len(idx) == n
    assert [t.get_text().strip() for t in labels] == [f"t = {v:.2f} s" for v in tr.t[idx]]
    alphas = [ln.get_alpha() for ln in arms]
    assert alphas == sorted(alphas) and alphas[0] < alphas[-1] == 1.0          # fading: later is darker
    for ln, lab, i in zip(arms, labels, idx):                                   # a label at its arm's wrist C
        C = np.stack(ln.get_data_3d(), -1)[2]
        np.testing.assert_allclose(lab.get_position_3d(), C, atol=1e-9)


def test_fig7_draws_the_column_and_the_base_plane_under_the_path(trs):
    tr = trs[0]
    (ax,) = PT.plot_path_3d(tr).axes
    (col,) = by_gid(ax, "column")
    np.testing.assert_allclose(np.stack(col.get_data_3d(), -1), [[0, 0, 0], [0, 0, 100 * tr.arm.base_height]])
    (plane,) = by_gid(ax, "base plane")
    assert not ax.computed_zorder                         # drawn in zorder: plane < column < arms < path
    arms = by_gid(ax, "arm")
    path = by_gid(ax, "path") + by_gid(ax, "tracked")
    assert plane.get_zorder() < col.get_zorder() < min(a.get_zorder() for a in arms)
    assert max(a.get_zorder() for a in arms + by_gid(ax, "time")) < min(p.get_zorder() for p in path)
    legend = [t.get_text() for t in ax.figure.legends[0].get_texts()]
    assert "base plane z = 0" in legend and any(t.startswith("column O-A") for t in legend)


def test_instants_spread_over_the_valid_samples(trs):
    ok_tr, gap_tr = trs
    idx = PT.instants_of(ok_tr, 6)                        # eq. (43) is closed: 0, T/6, ..., 5T/6, not T again
    np.testing.assert_allclose(ok_tr.t[idx], [0, 0.5, 1.0, 1.5, 2.0, 2.5])
    g = PT.instants_of(gap_tr, 5)
    assert gap_tr.valid[g].all() and len(g) == 5
    assert g[0] == np.flatnonzero(gap_tr.valid)[0] and g[-1] == np.flatnonzero(gap_tr.valid)[-1]
    assert 5 <= PT.DEFAULT_INSTANTS <= 8
    with pytest.raises(ValueError):
        PT.instants_of(ok_tr, 0)


def test_plot_joints_legend_is_beside_the_curves(trs):
    fig = PT.plot_joints(trs[0])
    fig.canvas.draw()
    (ax,) = fig.axes
    box = ax.get_legend().get_window_extent()
    assert box.x0 >= ax.get_window_extent().x1                # outside the axes: it covers no curve


def test_plot_comparison_one_line_per_policy_per_panel(trs):
    a = redkin.powercube()
    ts = [trs[0], a.track(paths.eq43(), dt=0.05, policy="constant", eps=math.radians(-30))]
    fig = PT.plot_comparison(ts)
    axes = fig.axes
    assert len(axes) == 3 and all(len(ax.lines) == 2 for ax in axes)
    np.testing.assert_allclose(axes[0].lines[1].get_ydata(), np.degrees(ts[1].eps))
    np.testing.assert_allclose(axes[1].lines[0].get_ydata(), ts[0].manipulability)
    np.testing.assert_allclose(axes[2].lines[0].get_ydata(), 100 * ts[0].margin, equal_nan=True)
    assert axes[0].get_ylabel() == "ε (deg)" and axes[1].get_ylabel() == "manipulability (m³)"
    assert "(% of the joint's range)" in axes[2].get_ylabel() and axes[2].get_xlabel() == "t (s)"
    assert [t.get_text() for t in axes[0].get_legend().get_texts()] == ["manipulability", "constant ε = -30.0°"]
    fig.canvas.draw()
    assert axes[0].get_legend().get_window_extent().x0 >= axes[0].get_window_extent().x1


def test_every_trajectory_figure_states_cm_deg_and_s(trs):
    tr = trs[0]
    (ax3,) = PT.plot_path_3d(tr).axes
    assert all("(cm)" in v for v in (ax3.get_xlabel(), ax3.get_ylabel(), ax3.get_zlabel()))
    (axj,) = PT.plot_joints(tr).axes
    assert "(deg)" in axj.get_ylabel() and "(s)" in axj.get_xlabel()
    axc = PT.plot_comparison([tr]).axes
    assert "(deg)" in axc[0].get_ylabel() and "(s)" in axc[2].get_xlabel()
    for ax in (ax3, axj, axc[0]):
        assert "branch (+1, +1)" in ax.get_title()


def test_animate_writes_one_gif_frame_per_frame(tmp_path, trs):
    f = PT.animate(trs[1], tmp_path / "a.gif", frames=4, dpi=40)
    assert f == str(tmp_path / "a.gif")
    with Image.open(f) as im:
        assert im.format == "GIF" and im.n_frames == 4


def test_animation_is_at_least_800_px_wide_in_cm(tmp_path, trs, monkeypatch):
    seen = {}
    new = PT.figure

    def spy(*a, **kw):
        seen["fig"] = new(*a, **kw)
        return seen["fig"]
    monkeypatch.setattr(PT, "figure", spy)
    f = PT.animate(trs[0], tmp_path / "a.gif", frames=2)
    with Image.open(f) as im:
        assert im.size[0] >= 800 and im.n_frames == 2
    (ax,) = seen["fig"].axes
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (cm)", "y (cm)", "z (cm)")
    title = seen["fig"].get_suptitle()
    assert "ε = " in title and "t = 3.00 s" in title and "branch (+1, +1)" in title

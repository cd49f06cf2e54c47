"""redkin.viz.redundancy: Figs. 5, 11-13, the redundancy map and the range plot show what the analysis computes."""
import math
import re

import numpy as np
import pytest

import redkin
from redkin.kinematics import DEFAULT_BRANCH, branch_index
from redkin.redundancy import joint_ranges, redundancy_map, redundant_range
from redkin.viz import redundancy as R

CM = 100.0


def configs(ax, arm):
    """The drawn configurations: lines of 4 points A, B, C, D (cm) starting at the shoulder, (k, 4, 2)."""
    A = (0.0, CM * arm.base_height)
    out = [np.stack(ln.get_data(), -1) for ln in ax.lines if len(ln.get_xdata()) == 4]
    out = [p for p in out if np.allclose(p[0], A)]
    return np.array(out).reshape(-1, 4, 2)


def link_eps(pts):
    """eps of drawn configurations: the direction of the last link C -> D (rad)."""
    d = pts[:, 3] - pts[:, 2]
    return np.arctan2(d[:, 1], d[:, 0])


def inside(eps, intervals, tol=1e-6):
    e = np.asarray(eps)[:, None]
    lo = np.array([a for a, _ in intervals])[None]
    hi = np.array([b for _, b in intervals])[None]
    k = np.mod(e - lo + tol, 2 * np.pi) <= (hi - lo) + 2 * tol
    return k.any(axis=1)


def check_links(arm, pts):
    l2, l3, l4 = (CM * v for v in arm.links)
    np.testing.assert_allclose(np.linalg.norm(np.diff(pts, axis=1), axis=-1), np.broadcast_to([l2, l3, l4],
                               pts.shape[:1] + (3,)), atol=1e-9)


# -- Fig. 5 ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("limits", ["paper", "lwa"])
def test_fig5_configurations_end_at_d_inside_the_feasible_set(limits):
    arm = redkin.powercube(limits)
    ax = R.fig5(arm, R.D1, branch=R.PAPER_BRANCH, num=7).axes[0]
    pts = configs(ax, arm)
    assert len(pts) == 7
    np.testing.assert_allclose(pts[:, 3], np.broadcast_to(CM * np.array([R.D1[0], R.D1[2]]), (7, 2)), atol=1e-9)
    check_links(arm, pts)
    iv = redundant_range(arm, R.D1).intervals(R.PAPER_BRANCH)
    assert inside(link_eps(pts), iv).all()
    v1, v2 = pts[:, 1] - pts[:, 0], pts[:, 2] - pts[:, 1]                 # elbow -1: q3 <= 0 (turns clockwise)
    assert np.all(v1[:, 0] * v2[:, 1] - v1[:, 1] * v2[:, 0] <= 1e-9)
    lo, hi = iv[0]
    ends = np.mod(np.array([lo, hi]) + np.pi, 2 * np.pi) - np.pi
    np.testing.assert_allclose(sorted(link_eps(pts)[[0, -1]]), sorted(ends), atol=1e-7)   # spread to both ends


def test_fig5_spreads_configurations_over_every_interval():
    """A target (behind the base) whose branch (-1, +1) has two feasible intervals: both get configurations."""
    arm, p, br = redkin.powercube("lwa"), (-0.40, 0.0, 0.62), (-1, +1)
    iv = redundant_range(arm, p).intervals(br)
    assert len(iv) == 2
    pts = configs(R.fig5(arm, p, branch=br, num=8).axes[0], arm)
    np.testing.assert_allclose(pts[:, 3], np.broadcast_to(CM * np.array([p[0], p[2]]), pts[:, 3].shape), atol=1e-9)
    eps = link_eps(pts)
    for a, b in iv:
        assert inside(eps, [(a, b)]).sum() >= 2
    assert len(pts) == 8


def test_fig5_labels_title_and_default_branch(lwa):
    ax = R.fig5(lwa).axes[0]
    assert ax.get_xlabel() == R.XLABEL and ax.get_ylabel() == R.ZLABEL
    assert "(cm)" in ax.get_xlabel() and "(cm)" in ax.get_ylabel()
    title = ax.get_title()
    assert f"branch {R.branch_text(DEFAULT_BRANCH)}" in title and "D = (45, 35) cm" in title
    assert R.intervals_text(redundant_range(lwa, R.D1).intervals(DEFAULT_BRANCH)) in title
    assert {t.get_text() for t in ax.texts} >= {"A", "D", "B1", "B2", "C1", "C2"}
    assert len(ax.get_legend().get_texts()) == 8


def test_fig5_of_an_unreachable_target_draws_no_configuration(arm):
    ax = R.fig5(arm, (2.0, 0.0, 0.0)).axes[0]
    assert len(configs(ax, arm)) == 0 and "feasible ε: none" in ax.get_title()


@pytest.mark.parametrize("kw", [dict(num=0), dict(num=2.5), dict(p=(0.4, 0.3)), dict(p=(np.nan, 0, 0.3)),
                                dict(branch=(1, 0))])
def test_fig5_bad_input_is_a_value_error(arm, kw):
    with pytest.raises(ValueError):
        R.fig5(arm, **kw)


# -- Figs. 11-13 -------------------------------------------------------------------------------------
def test_family_panels_draw_the_joint_ranges_of_the_table(arm):
    fig = R.fig11(arm, branch=R.PAPER_BRANCH)
    panels = [ax for ax in fig.axes if ax.get_xlabel() == R.XLABEL]
    assert len(panels) == 2
    j = branch_index(R.PAPER_BRANCH)
    for ax, p in zip(panels, (R.D1, R.D2)):
        pts = configs(ax, arm)
        assert len(pts) == 16
        np.testing.assert_allclose(pts[:, 3], np.broadcast_to(CM * np.array([p[0], p[2]]), (16, 2)), atol=1e-9)
        check_links(arm, pts)
        eps = link_eps(pts)
        assert np.all((eps >= R.EPS1[0] - 1e-9) & (eps <= R.EPS1[1] + 1e-9))
        np.testing.assert_allclose([eps.min(), eps.max()], R.EPS1, atol=1e-7)
        # joint angles of the drawn links stay inside the exact ranges, and reach them at the range ends
        jr = joint_ranges(arm, p, R.EPS1)
        q2 = np.arctan2(*(pts[:, 1] - pts[:, 0])[:, ::-1].T)
        assert np.all((q2 >= jr.lo[j, 1] - 1e-9) & (q2 <= jr.hi[j, 1] + 1e-9))
        assert f"D = ({CM * p[0]:.0f}, {CM * p[2]:.0f}) cm" in ax.get_title()
    assert panels[0].get_xlim() == panels[1].get_xlim() and panels[0].get_ylim() == panels[1].get_ylim()
    assert f"branch (base, elbow) = {R.branch_text(R.PAPER_BRANCH)}" in fig.texts[0].get_text()
    colorbars = [ax for ax in fig.axes if "ε" in ax.get_ylabel() and "(deg)" in ax.get_ylabel()]
    assert len(colorbars) == 2
    np.testing.assert_allclose(colorbars[0].get_ylim(), np.degrees(R.EPS1))
    assert not [t for ax in fig.axes for t in ax.tables]                 # no embedded table: the report has it


def test_family_panels_share_one_eps_colour_scale(arm):
    """Fig. 12: eps1 = [-75, -45] and eps2 = [-75, -60] on one scale, so a colour is one eps in both panels."""
    fig = R.fig12(arm, branch=R.PAPER_BRANCH)
    colorbars = [ax for ax in fig.axes if "ε" in ax.get_ylabel() and "(deg)" in ax.get_ylabel()]
    assert len(colorbars) == 2
    for cb in colorbars:
        np.testing.assert_allclose(cb.get_ylim(), np.degrees([R.EPS1[0], R.EPS1[1]]))
    panels = [ax for ax in fig.axes if ax.get_xlabel() == R.XLABEL]
    colour = {}
    for ax in panels:                                                     # same eps -> same colour in both panels
        for pts, ln in zip(configs(ax, arm), [ln for ln in ax.lines if len(ln.get_xdata()) == 4]):
            colour.setdefault(round(math.degrees(link_eps(pts[None])[0]), 6), []).append(ln.get_color())
    shared = [c for c in colour.values() if len(c) == 2]
    assert shared and all(np.allclose(a, b) for a, b in shared)


def test_family_tables_are_the_joint_table(arm):
    fig = R.fig12(arm, branch=R.PAPER_BRANCH, table=True)
    tables = [t for ax in fig.axes for t in ax.tables]
    assert len(tables) == 2
    for t, eps_range in zip(tables, (R.EPS1, R.EPS2)):
        cells = t.get_celld()
        shown = [(cells[r, 0].get_text().get_text(), cells[r, 1].get_text().get_text()) for r in range(6)]
        assert shown == R.joint_table(arm, R.D1, eps_range, R.PAPER_BRANCH)


@pytest.mark.parametrize("p, eps_range", [(R.D1, R.EPS1), (R.D2, R.EPS2)])
def test_joint_table_numbers_are_joint_ranges(arm, p, eps_range):
    rows = dict(R.joint_table(arm, p, eps_range, R.PAPER_BRANCH))
    jr = joint_ranges(arm, p, eps_range)
    j = branch_index(R.PAPER_BRANCH)
    for k in (1, 2, 3):
        lo, hi, span = (float(v) for v in re.findall(r"-?\d+\.\d+", rows[f"q{k + 1} range"]))
        assert (lo, hi) == pytest.approx(np.degrees([jr.lo[j, k], jr.hi[j, k]]), abs=0.005)
        assert span == pytest.approx(hi - lo, abs=0.011)
    assert rows["feasible ε of D"] == R.intervals_text(redundant_range(arm, p).intervals(j))
    assert rows["outside feasible set"] == "none"


def test_joint_table_where_the_range_is_infeasible(lwa):
    rows = dict(R.joint_table(lwa, R.D1, R.EPS1, (+1, +1)))
    assert rows["outside feasible set"] == "[-75.0°, -45.0°]" and rows["q2 range"] == "—"


def test_family_panel_without_feasible_eps_says_so(lwa):
    fig = R.fig11(lwa, branch=(+1, +1))
    panels = [ax for ax in fig.axes if ax.get_xlabel() == R.XLABEL]
    for ax in panels:
        assert len(configs(ax, lwa)) == 0
        assert [t.get_text() for t in ax.texts] == ["no feasible ε in this range"]


def test_family_figure_bad_input(arm):
    with pytest.raises(ValueError):
        R.family_figure(arm, [])
    with pytest.raises(ValueError):
        R.family_figure(arm, [(R.D1, (0.5, 0.0))])                        # lo > hi
    with pytest.raises(ValueError):
        R.family_figure(arm, [(R.D1, R.EPS1)], num=0)


def test_fig13_is_d2_with_both_ranges(arm):
    fig = R.fig13(arm)
    titles = [ax.get_title() for ax in fig.axes if ax.get_xlabel() == R.XLABEL]
    assert titles == ["D = (50, 50) cm, ε in [-75°, -45°]", "D = (50, 50) cm, ε in [-75°, -60°]"]


# -- the redundancy map ------------------------------------------------------------------------------
def test_heatmap_shows_redundancy_map_of_the_branch_keeping_q1_zero(lwa):
    n = 21
    fig = R.redundancy_heatmap(lwa, n=n)
    panels = [ax for ax in fig.axes if ax.images]
    assert len(panels) == 2
    x, z, _ = R.heatmap_grid(lwa, n)
    rng = np.random.default_rng(5)
    for k, ax in enumerate(panels):
        img = np.asarray(ax.images[0].get_array())
        assert img.shape == (n, n)
        np.testing.assert_allclose(ax.images[0].get_extent(), CM * np.array([x[0], x[-1], z[0], z[-1]]))
        for i, c in rng.integers(0, n, (12, 2)):
            mu = redundancy_map(lwa, [x[c], 0.0, z[i]])
            want = mu[k] if x[c] >= 0 else mu[2 + k]                      # base +1 in front, -1 behind
            assert img[i, c] == pytest.approx(math.degrees(want), abs=1e-9)
        assert ax.get_xlabel() == R.XLABEL and ax.get_ylabel() == R.ZLABEL
        e = +1 if k == 0 else -1
        assert f"elbow {e:+d}" in ax.get_title()
        assert f"{R.branch_text((1, e))} for x ≥ 0, {R.branch_text((-1, e))} for x < 0" in ax.get_title()
    assert any("(deg)" in ax.get_ylabel() for ax in fig.axes if not ax.images)        # the colour bars
    assert img.max() > 0


@pytest.mark.parametrize("limits", ["lwa", "paper"])
def test_heatmap_colour_scale_is_the_datas_range(limits):
    """Both panels share one colour scale, from the map's least to its largest measure (LWA: well under 360°)."""
    arm = redkin.powercube(limits)
    grid = R.heatmap_grid(arm, 31)
    fig = R.redundancy_heatmap(arm, grid=grid)
    deg = np.degrees(grid[2])
    for ax in (ax for ax in fig.axes if ax.images):
        assert ax.images[0].get_clim() == pytest.approx((deg.min(), deg.max()))
    if limits == "lwa":
        assert deg.max() < 200
    bars = [ax for ax in fig.axes if not ax.images]
    assert len(bars) == 2 and all(b.get_ylim() == pytest.approx((deg.min(), deg.max())) for b in bars)


def test_heatmap_of_an_empty_map_still_has_a_scale(lwa):
    x, z, mu = R.heatmap_grid(lwa, 5)
    fig = R.redundancy_heatmap(lwa, grid=(x, z, np.zeros_like(mu)))
    assert fig.axes[0].images[0].get_clim() == (0.0, 1.0)


def test_heatmap_grid_covers_the_reach_and_reuses(lwa):
    x, z, mu = R.heatmap_grid(lwa, 9)
    assert x[0] < -lwa.reach and x[-1] > lwa.reach and z[0] < lwa.base_height - lwa.reach
    assert mu.shape == (9, 9, 2) and np.all((mu >= 0) & (mu <= 2 * np.pi))
    fig = R.redundancy_heatmap(lwa, grid=(x, z, mu))
    np.testing.assert_array_equal(fig.axes[0].images[0].get_array(), np.degrees(mu[..., 0]))


@pytest.mark.parametrize("n", [1, 0, 2.5, True])
def test_heatmap_bad_n(lwa, n):
    with pytest.raises(ValueError):
        R.heatmap_grid(lwa, n)


# -- the range plot ----------------------------------------------------------------------------------
@pytest.mark.parametrize("p", [R.D1, (0.0, 0.0, 0.5), (-0.4, 0.0, 0.62)])
def test_range_plot_bars_are_the_feasible_sets(lwa, p):
    ax = R.range_plot(lwa, p).axes[0]
    rr = redundant_range(lwa, p)
    for j in range(4):
        bars = [ln.get_xdata() for ln in ax.lines if np.all(ln.get_ydata() == j)]
        drawn = sum(b - a for a, b in bars)
        assert drawn == pytest.approx(math.degrees(rr.measure()[j]), abs=1e-9)
        assert all(-180 <= a <= b <= 180 for a, b in bars)
    assert ax.get_xlabel() == "ε = q2 + q3 + q4 (deg)"
    ticks = [t.get_text() for t in ax.get_yticklabels()]
    assert [t.split(":")[0] for t in ticks] == ["(+1, +1)", "(+1, -1)", "(-1, +1)", "(-1, -1)"]
    assert ax.get_ylabel().startswith("branch (base, elbow)")
    assert ticks[0].endswith(f"{math.degrees(rr.measure()[0]):.1f}°")


def test_range_plot_input_not_modified(lwa):
    p = np.array(R.D1)
    R.range_plot(lwa, p)
    np.testing.assert_array_equal(p, R.D1)


# -- text helpers ------------------------------------------------------------------------------------
def test_intervals_text():
    assert R.intervals_text([]) == "none"
    assert R.intervals_text([redkin.redundancy.FULL_CIRCLE]) == "all (full circle)"
    iv = [(math.radians(-75), math.radians(-45)), (math.radians(170), math.radians(200))]
    assert R.intervals_text(iv) == "[-75.0°, -45.0°], [170.0°, 200.0°]"
    assert R.intervals_text(iv, sign="") == "[-75.0, -45.0], [170.0, 200.0]"


def test_branch_text():
    assert R.branch_text((1, -1)) == "(+1, -1)" and R.branch_text(R.PAPER_BRANCH) == "(+1, -1)"
    with pytest.raises(ValueError):
        R.branch_text((2, 1))


def test_family_panel_draws_only_the_feasible_part_of_the_range(lwa):
    eps_range = (math.radians(-120), math.radians(-60))                   # feasible at D1 from -107.5° only
    fig = R.family_figure(lwa, [(R.D1, eps_range)], R.PAPER_BRANCH, num=10)
    (piece,) = joint_ranges(lwa, R.D1, eps_range).pieces[branch_index(R.PAPER_BRANCH)]
    pts = configs(fig.axes[0], lwa)
    assert len(pts) == 10
    np.testing.assert_allclose([link_eps(pts).min(), link_eps(pts).max()], piece, atol=1e-7)
    rows = dict(R.joint_table(lwa, R.D1, eps_range, R.PAPER_BRANCH))
    assert rows["outside feasible set"] == R.intervals_text([(eps_range[0], piece[0])])

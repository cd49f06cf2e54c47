"""Regions and candidates of a design study (issue 15)."""
import math

import numpy as np
import pytest

import redkin
from redkin.analysis import Box, Points, grid, path_points
from redkin.models import PRESET_LIMITS


def test_box_targets_are_the_cell_centres_in_c_order():
    b = Box((0.0, -0.2, 0.1), (0.3, 0.2, 0.35))
    res = 0.1
    assert b.shape(res) == (3, 4, 3)                       # 0.25 / 0.1 -> 3 cells of 0.0833
    xs = (np.arange(3) + 0.5) * 0.1
    ys = -0.2 + (np.arange(4) + 0.5) * 0.1
    zs = 0.1 + (np.arange(3) + 0.5) * (0.25 / 3)
    ref = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), -1).reshape(-1, 3)
    got = b.targets(res, 0, b.count(res))
    np.testing.assert_allclose(got, ref, atol=1e-15)
    assert b.count(res) * b.cell_volume(res) == pytest.approx(0.3 * 0.4 * 0.25)
    parts = np.concatenate([b.targets(res, a, min(a + 5, 36)) for a in range(0, 36, 5)])
    assert np.array_equal(parts, got)                      # chunks are slices of the same targets, bit for bit
    assert b.part(3, 9) == (b, 3, 9)


def test_exact_multiple_of_the_resolution_and_flat_boxes():
    assert Box((0, 0, 0), (0.4, 0.4, 0.4)).shape(0.1) == (4, 4, 4)
    flat = Box((0, 0, 0.3), (0.4, 0.4, 0.3))
    assert flat.shape(0.1) == (4, 4, 1) and flat.cell_volume(0.1) == 0.0


@pytest.mark.parametrize("kw, match", [(dict(lo=(0, 0, 1), hi=(1, 1, 0)), "lo <= hi"),
                                       (dict(lo=(0, 0), hi=(1, 1, 1)), "three"),
                                       (dict(lo=(0, 0, math.nan), hi=(1, 1, 1)), "finite")])
def test_bad_boxes(kw, match):
    with pytest.raises(ValueError, match=match):
        Box(**kw)


@pytest.mark.parametrize("res", [None, 0.0, -1.0, math.inf, [0.1, 0.2]])
def test_bad_resolution(res):
    with pytest.raises(ValueError, match="resolution"):
        Box((0, 0, 0), (1, 1, 1)).count(res)


def test_points_and_paths():
    src = np.array([[0.4, 0, 0.3], [0.5, 0, 0.3], [0.6, 0.1, 0.2]])
    pts = Points(src)
    src[0, 0] = 9.0                                        # the region keeps its own copy
    assert pts.points[0, 0] == 0.4 and pts.count() == 3
    sub, a, b = pts.part(1, 3)
    assert (a, b) == (0, 2) and np.array_equal(sub.targets(None, a, b), pts.points[1:])
    assert pts.spec()["sha256"] != Points(src).spec()["sha256"]
    path = redkin.paths.eq43()
    pp = path_points(path, 0.5)
    np.testing.assert_array_equal(pp.points, path(np.arange(0, 3.01, 0.5)))
    with pytest.raises(ValueError, match="at least one"):
        Points(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="NaN or infinity"):
        Points([[0, 0, math.inf]])


def test_grid_is_every_combination_with_the_named_limits():
    arms = grid([0.3, 0.4], [(0.3, 0.3, 0.2), (0.3, 0.2, 0.1)], limits="lwa")
    assert [(a.base_height, a.links) for a in arms] == [(0.3, (0.3, 0.3, 0.2)), (0.3, (0.3, 0.2, 0.1)),
                                                        (0.4, (0.3, 0.3, 0.2)), (0.4, (0.3, 0.2, 0.1))]
    assert all(np.array_equal(a.limits, PRESET_LIMITS["lwa"]) for a in arms)
    pc = redkin.powercube("lwa")                           # the paper's arm is the first candidate
    assert (arms[0].base_height, arms[0].links) == (pc.base_height, pc.links)
    assert np.array_equal(arms[0].speed_limits, pc.speed_limits)
    assert len({a.name for a in arms}) == 4
    paper = grid(0.3, [(0.3, 0.3, 0.2)], limits="paper")[0]
    assert np.array_equal(paper.limits, PRESET_LIMITS["paper"])


def test_grid_takes_any_link_count_with_the_presets_extended_by_joint_kind():
    arms = grid([0.3], [(0.3, 0.3, 0.2), (0.3, 0.25, 0.15, 0.1), (0.3, 0.2, 0.1, 0.1, 0.1), (0.4, 0.4)])
    assert [len(a.links) for a in arms] == [3, 4, 5, 2]
    for a in arms:                                  # LWA: the base limit on q1, the pitch limit on every pitch joint
        assert a.limits.shape == (1 + len(a.links), 2) and a.speed_limits.shape == (1 + len(a.links),)
        assert a.limits[0].tolist() == [-3.1415, 3.1415] and (a.limits[1:] == [-1.97, 1.97]).all()
    assert np.array_equal(arms[0].limits, PRESET_LIMITS["lwa"])
    assert (grid(0.3, [(0.3, 0.3, 0.2, 0.1)], limits="paper")[0].limits == [-np.pi, np.pi]).all()
    with pytest.raises(ValueError, match="mixed link counts"):
        grid([0.3], [(0.3, 0.3, 0.2), (0.3, 0.3, 0.2, 0.1)], limits=PRESET_LIMITS["lwa"])
    with pytest.raises(ValueError, match="speed_limits"):
        grid([0.3], [(0.3, 0.3, 0.2, 0.1)], speed_limits=[2.0] * 4)
    with pytest.raises(ValueError, match="n >= 2"):
        grid([0.3], [(0.3,)])


def test_grid_refuses_bad_limits_and_lengths():
    with pytest.raises(ValueError, match="limits"):
        grid([0.3], [(0.3, 0.3, 0.2)], limits="ur5")
    with pytest.raises(ValueError, match="positive"):
        grid([0.3], [(0.3, -0.3, 0.2)])
    with pytest.raises(ValueError, match="at least one"):
        grid([0.3], [])


def test_workspace_cells_are_the_targets_the_arm_reaches_by_dense_sampling():
    """Workspace(arm, r): a cell is kept iff its centre has a valid IK on some branch and eps; checked by
    sampling eps every 0.5 deg with ik_all (independent of the exact sets the cells come from)."""
    from redkin.analysis import Workspace
    from redkin.redundancy import redundant_range
    arm = redkin.powercube("lwa")
    ws = Workspace(arm, 0.08, floor=0.0)
    box = ws.box
    assert box.lo == (-0.8, -0.8, 0.0) and box.hi == (0.8, 0.8, 1.1)
    every = box.targets(0.08, 0, box.count(0.08))
    kept = np.zeros(len(every), bool)
    kept[ws.cells.index] = True
    eps = np.radians(np.arange(-180, 180, 0.5))
    rng = np.random.default_rng(1)
    for i in rng.choice(len(every), 400, replace=False):
        p = every[i]
        sols = arm.ik_all(np.broadcast_to(p, (eps.size, 3)), eps)
        found = bool(sols.ok.any())
        measure = max(redundant_range(arm, p).measure())
        if kept[i]:
            assert found or measure < np.radians(1.0), (p, measure)        # a sliver narrower than the step
        else:
            assert not found, p
    assert ws.count() == kept.sum() and 0 < ws.count() < len(every)
    assert ws.cell_volume() == pytest.approx(box.cell_volume(0.08))
    parts = [ws.part(a, min(a + 97, ws.count())) for a in range(0, ws.count(), 97)]
    got = np.concatenate([part.targets(None, s, e) for part, s, e in parts])
    assert np.array_equal(got, every[kept])                                  # parts ship index slices only
    assert all(isinstance(part, redkin.analysis.Cells) for part, _, _ in parts)
    with pytest.raises(ValueError, match="resolution 0.08 m, not 0.1 m"):
        ws.count(0.1)


def test_an_arm_reaches_all_of_its_own_workspace_and_a_shorter_one_less():
    from redkin.analysis import DesignStudy, Workspace
    arm = redkin.powercube("lwa")
    ws = Workspace(arm, 0.1)
    rows = {r["name"]: r for r in DesignStudy(ws, grid([0.3], [(0.3, 0.3, 0.2), (0.25, 0.2, 0.15)], limits="lwa"))
            .run(client="process").table()}
    same, short = (rows[n] for n in sorted(rows, key=lambda n: -rows[n]["reachable"]))
    assert same["reachable"] == 1.0 and short["reachable"] < 1.0
    assert ws.spec()["count"] == ws.count() and ws == Workspace(arm, 0.1) and ws != Workspace(arm, 0.1, floor=0.0)
    with pytest.raises(TypeError, match="needs an arm"):
        Workspace("lwa", 0.1)
    with pytest.raises(ValueError, match="floor"):
        Workspace(arm, 0.1, floor=5.0)


def test_workspace_of_a_urdf_arm_with_locked_joints():
    from redkin.analysis import Workspace
    from redkin.models import urdf
    lwa = redkin.from_urdf(urdf.DATA / "lwa_like_7dof.urdf", lock={"arm_3_joint": 0.0, "arm_5_joint": 0.0,
                                                                    "arm_7_joint": 0.0})
    a = Workspace(lwa, 0.1)
    b = Workspace(redkin.Arm(lwa.base_height, lwa.links, lwa.limits), 0.1)     # the same numbers, typed in
    assert lwa.links == (0.3, 0.3, 0.2) and a.count() > 0
    assert np.array_equal(a.cells.index, b.cells.index)                       # geometry and limits decide, only
    narrow = Workspace(redkin.Arm(lwa.base_height, lwa.links, np.array(lwa.limits) * 0.5), 0.1)
    assert narrow.count() < a.count()

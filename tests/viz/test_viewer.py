"""The viser app (redkin.viz.viewer) in-process, without a browser: what it sends follows the state, the target
stays put, playback advances and pauses, a busy port is refused, and arm.show / traj.show open it."""
import errno
import json
import math
import socket
import time

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.viz import explorer as X
from redkin.viz.viewer import Viewer, check_port

pytest.importorskip("viser")


def wait_until(cond, bound=60.0):
    """Poll ``cond()`` until it holds; ``bound`` (s) only ends a hung wait, it is no claim on speed (a loaded
    2-core machine may starve the playback thread for seconds)."""
    end = time.monotonic() + bound
    while not cond():
        assert time.monotonic() < end, "the condition never held"
        time.sleep(0.02)


def page_state(v):
    """The state JSON the page shows (the content of its <pre id="redkin-state">)."""
    import html
    s = v._json.content
    return json.loads(html.unescape(s[s.index(">") + 1:s.rindex("<")]))


@pytest.fixture(scope="module")
def viewer():
    v = Viewer(redkin.powercube("lwa"), port=0)
    yield v
    v.stop()


def test_eps_moves_the_links_not_the_end_point(viewer):
    p = np.array(viewer.state.p)
    before = [h.position.copy() for h in viewer._links]
    for eps in (-0.8, -1.6):
        viewer.set_eps(eps)
        assert viewer.pose.ok and viewer.state.eps == eps
        assert np.abs(viewer._tool.position - p).max() < 1e-6          # float32 on the wire
        assert abs(viewer._phis[0].value - math.degrees(eps)) < 1e-3
        d = page_state(viewer)
        assert d["eps"] == eps and np.abs(np.array(d["end"]) - p).max() < 1e-12
    assert any(np.abs(h.position - b).max() > 0.01 for h, b in zip(viewer._links, before))


def test_invalid_eps_draws_the_forbidden_pose_in_red(viewer):
    viewer.set_target((0.45, 0.0, 0.35))
    viewer.set_branch((1, -1))
    viewer.set_eps(1.0)                                                  # outside [-107.5, -35.5] deg: q4 > 1.97
    pose = viewer.pose
    assert not pose.ok and pose.reason == "q4 outside its limits"
    assert np.allclose(viewer._links[2].position, pose.points_free[3], atol=1e-6)   # link 4 starts at C
    assert tuple(viewer._links[0].color) == (225, 50, 50)
    assert "invalid" in viewer._status.content and page_state(viewer)["ok"] is False
    assert "#e03131" in viewer._bars.content                             # q4's bar is red


def test_out_of_reach_keeps_the_last_valid_pose(viewer):
    viewer.set_target((0.45, 0.0, 0.35))
    viewer.set_eps(-1.2)
    shown = viewer._links[0].position.copy()
    viewer.set_target((1.5, 0.0, 0.3))
    assert not viewer.pose.ok and "out of reach" in viewer.pose.reason
    assert np.array_equal(viewer._links[0].position, shown)


def test_target_branch_and_best(viewer):
    viewer.set_target((0.5, 0.5, 0.5))
    assert viewer.state.p == (0.5, 0.5, 0.5) and tuple(viewer._target.position) == pytest.approx((0.5, 0.5, 0.5))
    viewer.set_branch((1, 1))
    assert viewer._branch.value == "base +1, elbow +1"
    assert viewer.best("manipulability") and viewer.pose.ok
    r = redkin.best_eps(viewer.arm, (0.5, 0.5, 0.5), "manipulability", branch=(1, 1))
    assert viewer.state.eps == pytest.approx(float(r.eps[0]), abs=1e-12)
    viewer.set_target((2.0, 0.0, 0.3))                                    # out of reach: no best eps
    assert not viewer.best("limits")


def test_playback_advances_and_pauses():
    arm = redkin.powercube()
    tr = arm.track(paths.eq43(), 0.05, "manipulability")
    with Viewer(arm, traj=tr, port=0) as v:
        assert v.state.sample == 0
        v.play()
        wait_until(lambda: (v.state.sample or 0) > 0)             # the player has advanced, however slowly
        v.pause()
        i = v.state.sample
        assert i is not None and i > 0 and v._play_btn.label == "play"
        time.sleep(0.2)
        assert v.state.sample == i
        assert np.array_equal(v.pose.q, tr.q[i]) and v._t.value == pytest.approx(tr.t[i])
        v.show_sample(tr.t.size - 1)
        assert page_state(v)["sample"] == tr.t.size - 1
        v.set_eps(-0.3)                                                   # leaves playback
        assert v.state.sample is None


def test_busy_port_is_refused():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(OSError, match="in use") as e:
            Viewer(redkin.powercube(), port=port)
        assert e.value.errno == errno.EADDRINUSE
    with pytest.raises(ValueError, match="port"):
        check_port("127.0.0.1", 70000)
    with pytest.raises(TypeError, match="port"):
        check_port("127.0.0.1", "8080")


def test_bad_q_leaves_no_server():
    import threading
    before = threading.active_count()
    with pytest.raises(ValueError):
        Viewer(redkin.powercube(), q=[0.0, np.nan, 0.0, 0.0], port=0)
    wait_until(lambda: threading.active_count() <= before + 1)


def test_show_from_python(capsys):
    arm = redkin.powercube("lwa")
    q = [0.3, 1.2, -1.5, -0.5]
    v = arm.show(q, port=0)
    try:
        assert capsys.readouterr().out.startswith("redkin view: http://127.0.0.1:")
        assert v.state.branch == redkin.redundancy.branch_of(arm, q)
        assert np.allclose(v.pose.q, q, atol=1e-9)
    finally:
        v.stop()
    tr = arm.track(paths.eq43(), 0.1, "constant", eps=-0.5)
    v = tr.show(port=0)
    try:
        assert v.traj is tr and v.state == X.sample_state(tr, 0)
    finally:
        v.stop()


def test_importing_redkin_does_not_import_viser():
    import subprocess
    import sys
    code = "import sys, redkin; redkin.powercube().ik_all([0.4, 0, 0.3], 0.0); print('viser' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


# -- with a scene ----------------------------------------------------------------------------------------------
BALL = redkin.Sphere((0.3, 0.0, 0.62), 0.06)      # hits link B-C at D1 on (1, -1) for eps below about -50 deg


def test_scene_drawn_dragged_and_clearance_reported():
    slide = redkin.Sphere((0.7, 0.3, 0.3), 0.04, motion=redkin.obstacles.Linear((0, -0.05, 0)))
    scene = redkin.Scene([BALL, redkin.Box((0.0, 0.45, 0.15), (0.08, 0.08, 0.15)), slide,
                          redkin.Plane((0, 0, 1), 0.0)])
    with Viewer(redkin.powercube("lwa"), port=0, scene=scene, margin=0.01) as v:
        assert set(v._best) == {"manipulability", "limits", "clearance"} and v._time is not None
        v.set_eps(-1.2)
        s = page_state(v)
        assert s["ok"] and s["clearance"] < 0 and "collision" in v._numbers.content
        assert v._links[1].color == (225, 50, 50) and v._links[0].color != (225, 50, 50)   # B-C red, A-B not
        assert "collision-free" in v._tracks[0].content
        v.move_obstacle(0, (0, 0.4, 0))                           # what the gizmo does: a new Scene, re-applied
        assert v.scene[0].center == (0.3, 0.4, 0.62) and v.scene[1] == scene[1]
        assert page_state(v)["clearance"] > 0 and v._links[1].color != (225, 50, 50)
        with pytest.raises(ValueError, match="moves with time"):
            v.move_obstacle(2, (0, 0, 0.1))
        v.set_time(2.0)                                           # the moving ball at t = 2 s
        assert np.allclose(v._obstacle_nodes[2].position, (0.7, 0.2, 0.3)) and page_state(v)["t"] == 2.0
        v.move_obstacle(0, (0, -0.4, 0))
        assert v.best("clearance")
        assert v.pose.clearance >= 0.01 and v.state.eps == pytest.approx(-0.6193, abs=1e-3)   # the ball's side end
        assert v.best("manipulability") and v.pose.clearance >= 0.01 - 1e-9


def test_viewer_refuses_scenes_on_other_arms_and_trajectories_of_another_arm():
    arm = redkin.ArmModel(0.3, (0.3, 0.25, 0.2, 0.15))
    with pytest.raises(ValueError, match="scene: obstacles need an arm of 3 planar links"):
        Viewer(arm, port=0, scene=redkin.Scene([BALL]))
    with pytest.raises(ValueError, match="traj: a trajectory of 4 joints; this arm has 5"):
        Viewer(arm, port=0, traj=redkin.powercube().track(paths.eq43(), 0.1))


def test_playback_of_a_four_link_arm():
    """One state type plays back every n: each sample shows its own q (not re-solved), its target and its phi;
    the end point is the arm's FK of the sample's q (forward kinematics written here)."""
    links = (0.3, 0.25, 0.2, 0.15)
    arm = redkin.Arm(0.3, links)
    tr = arm.track(paths.eq43(), 0.1, "mid-range")
    assert tr.valid.all()                      # every sample reached (ok: also within every limit)

    def end(q):
        a = np.cumsum(q[1:])
        r, z = np.dot(links, np.cos(a)), 0.3 + np.dot(links, np.sin(a))
        return np.array([r * math.cos(q[0]), r * math.sin(q[0]), z])
    with tr.show(port=0) as v:
        assert len(v._phis) == 2 and v.state.sample == 0
        for i in (0, 7, tr.t.size - 1):
            v.show_sample(i)
            s = page_state(v)
            assert s["sample"] == i and np.array_equal(v.pose.q, tr.q[i]) and s["phi"] == pytest.approx(
                [math.remainder(f, 2 * math.pi) for f in tr.phi[i]], abs=1e-12)
            assert np.abs(end(s["q"]) - tr.p[i]).max() < 1e-9
            assert v._t.value == pytest.approx(tr.t[i])


@pytest.mark.parametrize("links", [(0.3, 0.25), (0.3, 0.25, 0.2, 0.15), (0.3, 0.25, 0.2, 0.15, 0.1)])
def test_viewer_n_links(links):
    """n - 2 phi sliders; a phi move keeps the end point (forward kinematics written here), best phi buttons."""
    import math
    arm = redkin.Arm(0.3, links)
    n = len(links)
    with arm.show(port=0) as v:
        assert len(v._phis) == n - 2 and len(v._links) == n and len(v._tracks) == n - 2
        assert set(v._best) == (set() if n == 2 else {"manipulability", "limits"})
        s0 = page_state(v)
        assert s0["ok"] and s0["n_links"] == n and len(s0["q"]) == n + 1 and len(s0["tracks"]) == n - 2

        def end(q):
            a = np.cumsum(q[1:])
            r, z = np.dot(links, np.cos(a)), 0.3 + np.dot(links, np.sin(a))
            return np.array([r * math.cos(q[0]), r * math.sin(q[0]), z])
        assert np.abs(end(s0["q"]) - s0["p"]).max() < 1e-9
        if n == 2:
            with pytest.raises(ValueError, match="set_phi"):
                v.set_eps(0.1)
            return
        (lo, hi), *_ = s0["tracks"][0]
        phi = list(v.state.phi)
        phi[0] = lo + 0.3 * (hi - lo)
        v.set_phi(phi)
        s = page_state(v)
        assert s["ok"] and np.abs(np.array(s["q"]) - s0["q"]).max() > 1e-3
        assert np.abs(end(s["q"]) - s0["p"]).max() < 1e-9
        assert v._phis[0].value == pytest.approx(math.degrees(phi[0]), abs=1e-3)
        assert v.best("manipulability") and v.pose.manipulability >= page_state(v)["manipulability"] - 1e-15
        assert v.best("limits") and np.abs(end(page_state(v)["q"]) - s0["p"]).max() < 1e-9
        with pytest.raises(ValueError, match="set_eps"):
            v.set_eps(0.1)


def test_traj_tracked_among_obstacles_shows_them_at_its_times():
    tr = redkin.powercube().track(paths.eq43(), 0.1, "clearance", obstacles=redkin.Scene([BALL]), margin=0.02)
    with tr.show(port=0) as v:
        assert v.scene == redkin.Scene([BALL]) and v.margin == 0.02
        v.show_sample(7)
        s = page_state(v)
        assert s["t"] == pytest.approx(float(tr.t[7])) and s["clearance"] == pytest.approx(float(tr.clearance[7]),
                                                                                            abs=1e-12)


def test_obstacle_gizmo_drag_moves_the_obstacle():
    """A drag as viser delivers it (the handle's position set by the client, then its update callbacks)."""
    import types
    with Viewer(redkin.powercube("lwa"), port=0, scene=redkin.Scene([BALL])) as v:
        v.set_eps(-1.2)
        assert v.pose.clearance < 0
        node = v._obstacle_nodes[0]
        node.position = np.array([0.3, 0.4, 0.62])
        for cb in node._impl_aux.update_cb:
            cb(types.SimpleNamespace(client=object(), client_id=0, target=node, phase="update"))
        assert v.scene[0].center == pytest.approx((0.3, 0.4, 0.62)) and v.pose.clearance > 0
        assert v.state.eps == -1.2                                 # the state is re-applied, not changed

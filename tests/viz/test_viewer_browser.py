"""End to end: ``redkin view`` in a real headless Chromium (Debian's package, driven by Playwright's Python API).

Starts ``python -m redkin view --limits lwa`` on a free port, loads the page with every
non-local request blocked (the viewer must work offline), checks that the server's state
arrives (the page is connected), clicks the eps slider's track twice with the mouse and
checks that the joint values the server reports change while the end point, computed
here from them by an independent forward kinematics, stays within 1e-9 m of the target;
then the "best ε for manipulability" button, a new target typed into its field, and a screenshot that
is not blank. With ``--scene`` (a ball above the arm): the first eps is collision-free, a click on the
track moves it into the ball, the server reports clearance < 0, the page says "collision" and the
link is drawn red.
Skipped (with the reason) where no Chromium or no Playwright is installed; .ci/run installs
Chromium with apt.
"""
import io
import math
import signal

import numpy as np
import pytest

from viz import browser as B

pytestmark = [
    pytest.mark.skipif(B.chromium_path() is None,
                       reason="no Chromium at /usr/bin/chromium (apt-get install chromium; .ci/run does)"),
    pytest.mark.xdist_group("browser"),     # under `pytest -n 2 --dist loadgroup`: one worker runs every browser
]
playwright = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed (the test extra)")

L1, L2, L3, L4 = 0.30, 0.30, 0.30, 0.20          # the paper's PowerCube (Table 2), m


def end_point(q):
    """D of the paper's arm from q (rad), written out here: the yaw q1 turns the planar chain q2, q3, q4."""
    q1, q2, q3, q4 = q
    r = L2 * math.cos(q2) + L3 * math.cos(q2 + q3) + L4 * math.cos(q2 + q3 + q4)
    z = L1 + L2 * math.sin(q2) + L3 * math.sin(q2 + q3) + L4 * math.sin(q2 + q3 + q4)
    return np.array([r * math.cos(q1), r * math.sin(q1), z])


def wrapped(a):
    return math.remainder(a, 2 * math.pi)


def test_eps_slider_moves_the_joints_not_the_end_point(tmp_path):
    # a small window: the 3-D view renders in software WebGL here (no GPU), and its cost grows with the pixels
    with B.viewer_process("--limits", "lwa") as (url, proc), B.browser_page(960, 640) as (page, external):
        page.goto(url)
        s0 = B.read_state(page)                                    # arrived over the websocket: connected
        assert s0["ok"] and s0["branch"] == [1, -1]
        p = np.array(s0["p"])
        assert np.abs(end_point(s0["q"]) - p).max() < 1e-9
        seen = [s0]
        for deg in (-60.0, -100.0):                               # both inside the feasible [-107.5, -35.5] deg
            s = B.click_and_wait(page, lambda: B.drag_eps(page, (deg + 180.0) / 360.0), seen[-1])
            assert s["ok"], s["reason"]
            assert abs(math.degrees(s["eps"]) - deg) < 5.0       # where the mouse clicked (~3 deg a pixel)
            assert abs(wrapped(sum(s["q"][1:]) - s["eps"])) < 1e-12
            assert np.abs(np.array(s["q"]) - np.array(seen[-1]["q"])).max() > 0.05   # the joints moved
            assert np.abs(end_point(s["q"]) - p).max() < 1e-9   # the end point did not
            assert s["p"] == s0["p"]
            thumb = float(B.eps_thumb(page).get_attribute("aria-valuenow"))
            assert abs(thumb - math.degrees(s["eps"])) < 0.06
            seen.append(s)
        s = B.click_and_wait(page, page.get_by_role("button", name="best ε for manipulability").click, seen[-1])
        from redkin import best_eps, powercube
        best = best_eps(powercube("lwa"), p, "manipulability", branch=(1, -1))
        assert abs(s["eps"] - float(best.eps[1])) < 1e-12
        assert np.abs(end_point(s["q"]) - p).max() < 1e-9
        B.type_target_x(page, 0.5)                                # a new target: the IK runs on the edit
        before = s
        s = B.wait_state_change(page, before)
        while s["p"][0] != 0.5:
            s = B.wait_state_change(page, s)
        assert s["p"] == [0.5, 0.0, 0.35] and len(s["intervals"]) == 2    # the set split in two there
        assert s["ok"] and s["eps"] == before["eps"]                       # the same eps is feasible there
        assert np.abs(end_point(s["q"]) - np.array(s["p"])).max() < 1e-9
        B.wait_rendered(page)
        shot = tmp_path / "viewer.png"
        page.screenshot(path=str(shot))
        assert external == []                                      # nothing asked of the network
    assert proc.returncode in (0, 130)
    from PIL import Image
    img = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    assert img.shape[:2] == (640, 960)
    assert img.std() > 20                                          # not one flat colour
    assert len(np.unique(img.reshape(-1, 3)[::7], axis=0)) > 200
    scene = img[:, :600]                                           # the 3-D view, left of the panel
    blue = (scene[..., 2] > scene[..., 0] + 60) & (scene[..., 2] > 120)
    assert blue.sum() > 1000                                       # the links are drawn


def test_scene_clearance_and_collision_shown(tmp_path):
    """With --scene (a ball the arm must avoid): start collision-free, slide eps into the ball, see it collide."""
    f = tmp_path / "scene.json"
    f.write_text('{"obstacles": [{"type": "sphere", "center": [0.3, 0.0, 0.62], "radius": 0.06}]}')
    with B.viewer_process("--limits", "lwa", "--scene", str(f)) as (url, proc), B.browser_page(960, 640) as (page, ext):
        page.goto(url)
        s0 = B.read_state(page)
        assert s0["ok"] and s0["clearance"] > 0                  # the first eps is in the collision-free set
        (lo, hi), = s0["free_intervals"]
        assert lo <= s0["eps"] <= hi and len(s0["intervals"]) == 1 and s0["intervals"][0][0] < lo - 0.5
        s = B.click_and_wait(page, lambda: B.drag_eps(page, (-90.0 + 180.0) / 360.0), s0)   # feasible, but B-C
        #                                                                  passes through the ball
        assert s["ok"] and not lo <= s["eps"] <= hi
        assert s["clearance"] < 0                                  # the server reports the collision
        assert np.abs(end_point(s["q"]) - np.array(s0["p"])).max() < 1e-9
        page.locator("p", has_text="clearance:").locator("strong", has_text="collision").first.wait_for(timeout=5000)
        B.wait_rendered(page)
        shot = tmp_path / "scene.png"
        page.screenshot(path=str(shot))
        assert ext == []
    from PIL import Image
    img = np.asarray(Image.open(shot).convert("RGB"), dtype=float)[:, :600]
    red = (img[..., 0] > 170) & (img[..., 1] < 90) & (img[..., 2] < 90)
    assert red.sum() > 300                                         # the colliding link is drawn red


FIVE = (0.30, 0.25, 0.20, 0.15, 0.10)             # powercube_5link.urdf's links (m); its column is 0.30 m


def end_point_n(q, links=FIVE, l1=0.30):
    """D of a yaw + planar-chain arm from q (rad), written out here."""
    a = np.cumsum(q[1:])
    r, z = float(np.dot(links, np.cos(a))), l1 + float(np.dot(links, np.sin(a)))
    return np.array([r * math.cos(q[0]), r * math.sin(q[0]), z])


def test_phi_slider_on_the_5link_urdf(tmp_path):
    """``--urdf powercube_5link.urdf``: three phi sliders; clicking inside phi4's feasible track moves the joints,
    not the end point."""
    from redkin.models.urdf import DATA
    with B.viewer_process("--urdf", str(DATA / "powercube_5link.urdf")) as (url, proc), \
            B.browser_page(960, 640) as (page, external):
        page.goto(url)
        s0 = B.read_state(page)
        assert s0["ok"] and s0["n_links"] == 5 and len(s0["q"]) == 6 and len(s0["tracks"]) == 3
        p = np.array(s0["p"])
        assert np.abs(end_point_n(s0["q"]) - p).max() < 1e-9
        (lo, hi), *_ = sorted(s0["tracks"][1], key=lambda ab: ab[0] - ab[1])   # phi4's longest run
        target = lo + 0.25 * (hi - lo) if abs(lo + 0.25 * (hi - lo) - s0["phi"][1]) > 0.1 else lo + 0.75 * (hi - lo)
        s = B.click_and_wait(page, lambda: B.drag_slider(page, "φ4 (deg)", (math.degrees(target) + 180.0) / 360.0),
                             s0)
        assert s["ok"], s["reason"]
        assert abs(s["phi"][1] - target) < math.radians(5.0)                   # where the mouse clicked
        assert s["phi"][0] == s0["phi"][0] and s["phi"][2] == s0["phi"][2]    # the others held
        assert np.abs(np.array(s["q"]) - np.array(s0["q"])).max() > 0.05       # the joints moved
        assert np.abs(end_point_n(s["q"]) - p).max() < 1e-9                    # the end point did not
        assert s["p"] == s0["p"]
        assert external == []
    assert proc.returncode in (0, 130)


def test_an_arm_with_offsets_keeps_its_end_point(tmp_path):
    """Issue 20: ``view --urdf`` of an arm whose chain plane is 2.3 cm beside the yaw axis (lateral_offset.urdf):
    the page's configuration reaches its target through the loaded arm's own FK, before and after a best-eps
    jump, and the links are drawn."""
    import redkin
    f = B.ROOT / "tests/models/data/conventions/lateral_offset.urdf"
    arm = redkin.from_urdf(f)
    assert arm.lateral_offset != 0.0
    with B.viewer_process("--urdf", str(f)) as (url, proc), B.browser_page(960, 640) as (page, external):
        page.goto(url)
        s0 = B.read_state(page)
        assert s0["ok"], s0["reason"]
        assert np.abs(arm.position(np.array(s0["q"])) - np.array(s0["p"])).max() < 1e-9
        s = B.click_and_wait(page, page.get_by_role("button", name="best ε for manipulability").click, s0)
        assert s["ok"] and s["p"] == s0["p"]
        assert np.abs(arm.position(np.array(s["q"])) - np.array(s["p"])).max() < 1e-9
        B.wait_rendered(page)
        page.screenshot(path=str(tmp_path / "offset.png"))
        assert external == []
    from PIL import Image
    img = np.asarray(Image.open(tmp_path / "offset.png").convert("RGB"), dtype=float)
    scene = img[:, :600]
    assert ((scene[..., 2] > scene[..., 0] + 60) & (scene[..., 2] > 120)).sum() > 1000      # the links are drawn


def test_cli_plays_a_four_link_trajectory(tmp_path):
    """``view --urdf powercube_5link.urdf --lock arm_6_joint=0 --traj q.csv`` (an arm of 4 planar links, eq44 tracked
    and written as track --out writes it): the page starts at sample 0; "play" advances it through the file's
    samples (each the file's q, whose end point, by an FK written here, is the file's path point); "pause" stops."""
    import redkin
    from redkin import paths
    from redkin.models.urdf import DATA
    arm = redkin.from_urdf(DATA / "powercube_5link.urdf", lock={"arm_6_joint": 0.0})
    tr = arm.track(paths.eq44(), 0.05)
    assert tr.valid.all() and arm.n_links == 4
    tr.to_csv(tmp_path / "q.csv")
    links = (0.30, 0.25, 0.20, 0.25)                                # l5 + l6 with joint 6 locked straight
    with B.viewer_process("--urdf", str(DATA / "powercube_5link.urdf"), "--lock", "arm_6_joint=0",
                          "--traj", str(tmp_path / "q.csv")) as (url, proc), \
            B.browser_page(960, 640) as (page, external):
        page.goto(url)
        s0 = B.read_state(page)
        assert s0["n_links"] == 4 and s0["sample"] == 0 and len(s0["phi"]) == 2
        play = page.get_by_role("button", name="play")
        seen = [B.click_and_wait(page, play.click, s0)]
        for _ in range(2):
            seen.append(B.wait_state_change(page, seen[-1]))
        for s in seen:
            i = s["sample"]
            assert i is not None and s["t"] == pytest.approx(float(tr.t[i]))
            assert np.abs(np.array(s["q"]) - tr.q[i]).max() < 1e-12
            assert np.abs(end_point_n(s["q"], links) - tr.p[i]).max() < 1e-9
        assert len({s["sample"] for s in seen}) >= 2                  # it moves through the samples
        page.get_by_role("button", name="pause").click()
        page.wait_for_timeout(1500)                                   # the last play frame may still arrive
        held = B.read_state(page)
        page.wait_for_timeout(1500)
        assert B.read_state(page)["sample"] == held["sample"]        # paused
        assert external == []
    assert proc.returncode in (0, 130)

"""``redkin view``: bad input exits 2 with one line (a busy port, an unreadable or malformed --traj CSV, --scene, --urdf)."""
import socket

import pytest

from redkin.cli import run


def call(capsys, *args):
    rc = run(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


def one_error_line(rc, err, *words):
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("redkin: error: "), err
    for w in words:
        assert w in lines[0]


def test_busy_port(capsys):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        rc, out, err = call(capsys, "view", "--port", str(port))
    one_error_line(rc, err, f"port {port}", "in use")
    assert out == ""


@pytest.mark.parametrize("content,words", [
    (None, ["no file"]),
    ("t [s],q1 [rad]\n0,0\n", ["no column 'q2'"]),
    ("t,q1,q2,q3,q4\n0,0,0,0,x\n", ["not a number"]),
    ("", ["empty file"]),
    (b"\xff\xfe\x00\x81binary", ["not a text CSV"]),
])
def test_bad_traj(capsys, tmp_path, content, words):
    f = tmp_path / "q.csv"
    if isinstance(content, bytes):
        f.write_bytes(content)
    elif content is not None:
        f.write_text(content)
    rc, out, err = call(capsys, "view", "--traj", str(f), "--port", "1")
    one_error_line(rc, err, *words)


def test_folder_and_port_range(capsys, tmp_path):
    rc, _, err = call(capsys, "view", "--traj", str(tmp_path))
    one_error_line(rc, err, "is a folder")
    for bad in ("0", "70000", "http"):
        rc, _, err = call(capsys, "view", "--port", bad)
        one_error_line(rc, err, "--port")


def test_help_lists_the_options(capsys):
    rc, out, _ = call(capsys, "view", "--help")
    assert rc == 0
    for opt in ("--limits", "--traj", "--port", "--host", "--scene", "--margin", "--urdf", "--base", "--tip", "--lock"):
        assert opt in out


def test_traj_reads_what_track_writes(tmp_path):
    """``--traj out/q.csv`` (``redkin track --out``) comes back as the trajectory written; eq43 is tracked."""
    import numpy as np
    import redkin
    from redkin import paths
    from redkin.cli.view import load_trajectory
    arm = redkin.powercube()
    tr = arm.track(paths.eq43(), 0.05)
    tr.to_csv(tmp_path / "q.csv")
    back = load_trajectory(arm, str(tmp_path / "q.csv"))
    assert np.array_equal(back.q, tr.q) and back.branch == tr.branch
    eq43 = load_trajectory(arm, "eq43")
    assert eq43.valid.all() and eq43.policy.name == "manipulability"


@pytest.mark.parametrize("content,words", [
    (None, ["--scene", "cannot read the scene file"]),
    ("{not json", ["--scene", "not JSON"]),
    ('{"obstacles": [{"type": "sphere", "center": [0, 0, 1], "radius": -0.1}]}', ["obstacles[0].radius"]),
    ('{"obstacles": [{"type": "cone", "center": [0, 0, 1]}]}', ["obstacles[0].type", "cone"]),
    ('{"obstacles": [{"type": "sphere", "center": [0, NaN, 1], "radius": 0.1}]}', ["obstacles[0].center", "finite"]),
    ('{"obstacles": [{"type": "box", "center": [0, 0, 1]}]}', ["obstacles[0].half_extents is missing"]),
    (b"\xff\xfe\x00\x81binary", ["UTF-16", "not UTF-8"]),
    (b"\x81binary", ["not UTF-8"]),
])
def test_bad_scene(capsys, tmp_path, content, words):
    f = tmp_path / "scene.json"
    if isinstance(content, bytes):
        f.write_bytes(content)
    elif content is not None:
        f.write_text(content)
    rc, out, err = call(capsys, "view", "--scene", str(f), "--port", "1")
    one_error_line(rc, err, *words)
    assert out == ""
    rc, _, err = call(capsys, "view", "--scene", str(tmp_path))
    one_error_line(rc, err, "is a folder")


def test_bad_margin(capsys, tmp_path):
    f = tmp_path / "scene.json"
    f.write_text('{"obstacles": []}')
    for args, words in [(["--margin", "0.1"], ["--margin needs --scene"]),
                        (["--scene", str(f), "--margin", "-1"], ["--margin must be >= 0"]),
                        (["--scene", str(f), "--margin", "x"], ["--margin"])]:
        rc, _, err = call(capsys, "view", *args, "--port", "1")
        one_error_line(rc, err, *words)


def test_bad_urdf(capsys, tmp_path):
    from redkin.models.urdf import DATA
    bad = tmp_path / "bad.urdf"
    bad.write_text("not xml at all")
    four = str(DATA / "powercube_4dof.urdf")
    scene = tmp_path / "scene.json"
    scene.write_text('{"obstacles": []}')
    cases = [(["--urdf", str(tmp_path / "none.urdf")], ["no URDF file"]),
             (["--urdf", str(tmp_path)], ["no URDF file"]),
             (["--urdf", str(bad)], ["--urdf"]),
             (["--urdf", str(DATA / "powercube_5link.urdf"), "--scene", str(scene)], ["--scene", "3 planar links",
                                                                                       "has 5"]),
             (["--urdf", four, "--tip", "nowhere"], ["tip link 'nowhere'"]),
             (["--urdf", four, "--lock", "x"], ["--lock must be NAME=VALUE"]),
             (["--urdf", four, "--limits", "lwa"], ["--limits is for the PowerCube"]),
             (["--lock", "joint_2=0"], ["need --urdf"])]
    for args, words in cases:
        rc, out, err = call(capsys, "view", *args, "--port", "1")
        one_error_line(rc, err, *words)
        assert out == ""


def test_urdf_and_scene_load(tmp_path):
    """A 3-link URDF is the PowerCube's geometry; a scene file comes back as the Scene written."""
    import redkin
    from redkin.cli.view import load_arm, load_scene
    from redkin.models.urdf import DATA
    arm = load_arm(None, str(DATA / "powercube_4dof.urdf"), None, None, ())
    assert arm.links == (0.3, 0.3, 0.2) and arm.base_height == 0.3
    scene = redkin.Scene([redkin.Sphere((0.3, 0, 0.62), 0.06), redkin.Plane((0, 0, 1), 0.0)])
    scene.to_json(tmp_path / "s.json")
    assert load_scene(str(tmp_path / "s.json")) == scene


def test_five_link_urdf_starts(capsys, monkeypatch):
    """``redkin view --urdf powercube_5link.urdf`` serves the 5-link arm (in-process; wait() returns at once)."""
    import numpy as np
    from redkin.models.urdf import DATA
    from redkin.viz import viewer
    seen = {}
    monkeypatch.setattr(viewer.Viewer, "wait", lambda self: seen.update(v=self, pose=self.pose))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    rc, out, err = call(capsys, "view", "--urdf", str(DATA / "powercube_5link.urdf"), "--port", str(port))
    assert rc == 0, err
    assert out.strip().splitlines() == [f"{DATA / 'powercube_5link.urdf'}: powercube_5link, 5 planar links (0.3, 0.25, "
                                        f"0.2, 0.15, 0.1 m), l1 = 0.3 m; lateral offset d = 0 m; no base transform; "
                                        f"model error 0 m (exact)", f"redkin view: http://127.0.0.1:{port} (Ctrl-C stops)"]
    v, pose = seen["v"], seen["pose"]
    assert v.arm.n_links == 5 and len(v._phis) == 3 and len(v._links) == 5 and len(v._joints) == 5
    assert pose.ok and np.linalg.norm(pose.points[-1] - np.array(pose.state.p)) < 1e-9


@pytest.mark.parametrize("value, words", [("nan", ["sample 10 (t = 0.1 s): q2 is nan"]),
                                          ("inf", ["sample 10 (t = 0.1 s): q2 is inf"])])
def test_traj_with_a_non_finite_joint_value_is_refused(capsys, tmp_path, value, words):
    """Audit V1: ``view --traj`` refuses what ``play`` refuses (a NaN joint value with ok = 1), before serving."""
    import redkin
    tr = redkin.powercube("lwa").joint_move([0, 0, 0, 0], [0.3, -0.2, 0.4, 0.1], 0.5, dt=0.01)
    f = tmp_path / "q_nan.csv"
    tr.to_csv(f)
    lines = f.read_text().splitlines()
    head = lines[0].split(",")
    row = lines[11].split(",")
    row[[k for k, h in enumerate(head) if h.startswith("q2")][0]] = value
    lines[11] = ",".join(row)
    f.write_text("\n".join(lines) + "\n")
    rc, out, err = call(capsys, "view", "--traj", str(f), "--port", "1")
    one_error_line(rc, err, "--traj", *words)
    assert out == ""


def four_link_traj(tmp_path):
    """The 5-link URDF with its last joint locked (a 4-link arm), eq44 tracked, written as q.csv (track --out)."""
    import redkin
    from redkin import paths
    from redkin.models.urdf import DATA
    arm = redkin.from_urdf(DATA / "powercube_5link.urdf", lock={"arm_6_joint": 0.0})
    tr = arm.track(paths.eq44(), 0.05)
    assert tr.valid.all()
    tr.to_csv(tmp_path / "q.csv")
    return ["--urdf", str(DATA / "powercube_5link.urdf"), "--lock", "arm_6_joint=0"], tr


def test_traj_of_a_four_link_arm_plays(capsys, monkeypatch, tmp_path):
    """``view --urdf ... --traj q.csv`` on an arm of 4 planar links: served, at the file's first sample, and its
    samples reach the path (the loaded arm's FK)."""
    import numpy as np
    from redkin.viz import viewer
    args, tr = four_link_traj(tmp_path)
    seen = {}

    def wait(v):                                      # while it serves (wait() returns at once here)
        seen.update(v=v, first=v.pose.state.sample, ends=[])
        for i in (0, 17, tr.t.size - 1):
            v.show_sample(i)
            seen["ends"].append(v.pose.points[-1].copy())
    monkeypatch.setattr(viewer.Viewer, "wait", wait)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    rc, out, err = call(capsys, "view", *args, "--traj", str(tmp_path / "q.csv"), "--port", str(port))
    assert rc == 0, err
    v = seen["v"]
    assert v.arm.n_links == 4 and v.traj.q.shape == tr.q.shape and np.abs(v.traj.q - tr.q).max() < 1e-12
    assert seen["first"] == 0 and len(v._phis) == 2
    assert np.abs(np.array(seen["ends"]) - tr.p[[0, 17, tr.t.size - 1]]).max() < 1e-9


def test_traj_that_does_not_fit_the_arm_is_refused(capsys, tmp_path):
    """A trajectory of another arm (fewer or more joints) or with a NaN joint value: exit 2, one line."""
    import redkin
    from redkin import paths
    args, tr = four_link_traj(tmp_path)
    three = tmp_path / "q3.csv"
    redkin.powercube().track(paths.eq43(), 0.05).to_csv(three)
    nan = tmp_path / "q_nan.csv"
    lines = (tmp_path / "q.csv").read_text().splitlines()
    row = lines[5].split(",")
    row[3] = "nan"                                                   # q3 of sample 4
    nan.write_text("\n".join(lines[:5] + [",".join(row)] + lines[6:]) + "\n")
    for a, f, words in [(args, three, ["q3: the header has no column 'q5'"]),
                        ([], tmp_path / "q.csv", ["--traj", "5 joints", "this arm has 4"]),
                        (args, nan, ["--traj", "sample 4", "q3 is nan"])]:
        rc, out, err = call(capsys, "view", *a, "--traj", str(f), "--port", "1")
        one_error_line(rc, err, *words)
        assert out == ""

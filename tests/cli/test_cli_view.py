"""``redkin view``: bad input exits 2 with one line (a busy port, an unreadable or malformed --traj CSV)."""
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
    for opt in ("--limits", "--traj", "--port", "--host"):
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
    assert eq43.ok.all() and eq43.policy.name == "manipulability"

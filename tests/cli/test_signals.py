"""Real subprocesses (``python -m redkin``): exit statuses, one-line errors and Ctrl-C (issue 8).

Ctrl-C is SIGINT sent to a running ``redkin report --out`` / a long ``redkin track --out``
once its staging folder exists (the run is under way): exit 130, exactly the line
``redkin: interrupted``, the previous complete results untouched, no staging folder
left. No timing is tested: the waits only have generous timeouts.
"""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import redkin
from redkin._io import MANIFEST, OutputDir

SRC = str(Path(redkin.__file__).resolve().parents[1])
ENV = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
ENV.pop("REDKIN_DEBUG", None)

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def _default_sigint():                                     # a parent started with & may ignore SIGINT: undo that
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def redkin_cmd(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "redkin", *args], capture_output=True, text=True, env=ENV,
                          cwd=cwd, timeout=120)


@pytest.mark.parametrize("args", [
    ["fk", "1e308", "1e308", "1e308", "1e308", "--json"],
    ["track", "eq43", "--seed", "-1"],
    ["track", "eq43", "--dt", "5e-324"],
    ["track", "eq43", "--out", ""],
    ["track", "missing.csv"],
    ["report", "--out", "/proc/redkin-x"],
])
def test_bad_input_in_a_real_process(tmp_path, args):
    r = redkin_cmd(*args, cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == "", r.stderr
    assert len(r.stderr.splitlines()) == 1 and r.stderr.startswith("redkin: error: ") and "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_long_field_csv_in_a_real_process(tmp_path):
    f = tmp_path / "big.csv"
    f.write_text('t,x,y,z\n0,0.4,0,"0.3\n' + "1,0.4,0.1,0.3\n" * 12_000)
    r = redkin_cmd("track", str(f))
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1 and "big.csv line 2" in r.stderr


def _interrupt(args, out, cwd):
    """Start ``redkin args``, wait for its staging folder, send SIGINT; returns the CompletedProcess-like tuple."""
    p = subprocess.Popen([sys.executable, "-m", "redkin", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=ENV, cwd=cwd, preexec_fn=_default_sigint)
    try:
        deadline = time.monotonic() + 60
        while not list(out.parent.glob(f".{out.name}.staging-*")) and p.poll() is None:
            assert time.monotonic() < deadline, "the run never started"
            time.sleep(0.02)
        time.sleep(0.3)
        p.send_signal(signal.SIGINT)
        stdout, stderr = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    return p.returncode, stdout, stderr


def _previous(out):
    with OutputDir(out, "redkin earlier run", "0") as d:
        (d / "report.html").write_text("<p>the previous report</p>")
        (d / "q.csv").write_text("t,q1\n0,0\n")
    return {p.name: p.read_bytes() for p in out.iterdir()}


@pytest.mark.parametrize("args", [["report"], ["track", "eq43", "--dt", "2e-5", "--policy", "constant", "--eps", "-0.5", "--no-self-collision"]],
                         ids=["report", "track"])
def test_ctrl_c_exits_130_and_keeps_the_previous_results(tmp_path, args):
    out = tmp_path / "out"
    before = _previous(out)
    code, stdout, stderr = _interrupt([*args, "--out", str(out)], out, tmp_path)
    assert code == 130, (code, stderr)
    assert stderr == "redkin: interrupted\n" and stdout == ""
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]           # no staging folder, no .previous
    assert (out / MANIFEST).is_file()


def test_ctrl_c_on_a_local_cluster_study_prints_one_line(tmp_path):
    """Audit S2: Ctrl-C in a terminal (SIGINT to the whole process group, workers included) during a study on the
    default LocalCluster: exit 130, stderr exactly ``redkin: interrupted`` (no Dask log lines, no worker
    tracebacks), the finished candidates kept, no process of the group left."""
    l3 = ", ".join(f"{0.2 + k * 0.001:.3f}" for k in range(200))
    (tmp_path / "s.toml").write_text(f"resolution = 0.02\n[region]\nlo = [0.2, -0.3, 0.1]\nhi = [0.6, 0.3, 0.6]\n"
                                     f"[candidates]\nl2 = [0.3]\nl3 = [{l3}]\nl4 = [0.2]\n")
    p = subprocess.Popen([sys.executable, "-m", "redkin", "study", "s.toml", "--workers", "1", "--out", "R"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV, cwd=tmp_path,
                         preexec_fn=_default_sigint, start_new_session=True)
    store = tmp_path / "R" / "store"

    def stored():                                           # whole rows (not an atomic write's hidden temp file)
        return [f for f in store.glob("*.json") if not f.name.startswith(".")] if store.is_dir() else []
    try:
        deadline = time.monotonic() + 120
        while not stored() and p.poll() is None:
            assert time.monotonic() < deadline, "the study never stored a candidate"
            time.sleep(0.05)
        os.killpg(p.pid, signal.SIGINT)                    # as a terminal's Ctrl-C: to every process of the group
        stdout, stderr = p.communicate(timeout=90)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
    assert p.returncode == 130, (p.returncode, stderr)
    assert stderr == "redkin: interrupted\n", stderr
    assert stored()                                         # what finished is kept (the resume is exact)
    deadline = time.monotonic() + 30
    while True:                                             # the workers are gone with their parent
        try:
            os.killpg(p.pid, 0)
        except ProcessLookupError:
            break
        assert time.monotonic() < deadline, "a process of the study's group is still running"
        time.sleep(0.1)

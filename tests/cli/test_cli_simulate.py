"""CLI ``redkin simulate`` (issue 11)."""
import json

from redkin.cli import run


def cli(capsys, *args):
    code = run(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_json_and_files(capsys, tmp_path):
    out_dir = tmp_path / "sim"
    code, out, err = cli(capsys, "simulate", "eq43", "--controller", "computed-torque", "--duration", "0.5",
                         "--frames", "2", "--out", str(out_dir), "--json")
    assert code == 0, err
    rep = json.loads(out)
    assert rep["controller"] == "computed-torque" and rep["error_max_after_settle"] < 1e-3
    for name in ("sim.csv", "arm.xml", "tau.png", "tracking.png", "sim.gif", "manifest.json"):
        assert (out_dir / name).stat().st_size > 0
    assert (out_dir / "sim.csv").read_text().splitlines()[0].startswith("t [s],q1 [rad]")
    assert "<mujoco" in (out_dir / "arm.xml").read_text()


def test_simulate_text(capsys):
    code, out, _ = cli(capsys, "simulate", "eq44", "--controller", "pd", "--gravity-comp", "--duration", "0.3")
    assert code == 0 and out.startswith("eq44, pd: end-point error max")


def test_simulate_bad_input_exits_2_with_one_line(capsys, tmp_path):
    for args in (["--kp", "-1"], ["--dt", "0.01"], ["--payload", "x"], ["--controller", "lqr"]):
        code, out, err = cli(capsys, "simulate", "eq43", "--duration", "0.1", *args)
        assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, (args, err)
    code, _, err = cli(capsys, "simulate", "eq45")
    assert code == 2

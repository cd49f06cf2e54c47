"""Report section "Kinematic model": the D-H table, the round-trip table, the Jacobian line, the 3-D arm."""
import math

import numpy as np

import redkin
from redkin.report.kinematics import ARM_Q


def test_dh_table_is_the_arms(small_report):
    _, page = small_report
    t = page.table("Modified D-H parameters")
    assert t.header == ["i", "a_{i-1} (m)", "alpha_{i-1} (deg)", "d_i (m)", "joint"]
    rows = redkin.powercube().dh_table()
    assert len(t.rows) == len(rows)
    for r, (a, al, d, j) in zip(t.rows, rows):
        assert float(r[1]) == a and float(r[2]) == math.degrees(al) and float(r[3]) == d
        assert r[4] == ("fixed (0)" if j is None else f"q{j + 1}")


def test_round_trip_table_states_units_and_recovers_everything(small_report):
    _, page = small_report
    t = page.table("FK -> IK round trip")
    assert t.header == ["q sampled within", "configurations", "q recovered (%)", "valid branches per target",
                        "max |p err| (m)", "median |p err| (m)", "max |ε err| (rad)", "IK rate (M solutions/s)"]
    assert t.column("q sampled within") == ["preset limits", "LWA limits (±1.97 rad pitch)"]
    assert t.column("q recovered (%)") == ["100.000", "100.000"]
    assert all(float(v) < 1e-12 for v in t.column("max |p err| (m)") + t.column("max |ε err| (rad)"))
    assert float(t.column("valid branches per target")[1]) < float(t.column("valid branches per target")[0])


def test_jacobian_line_and_3d_figure(small_report):
    out, page = small_report
    assert "Analytic Jacobian vs central finite differences" in page.text and "m/rad" in page.text
    (cap,) = [c for src, c in page.images if src == "arm_3d.png"]
    deg = ", ".join(f"{v:.1f}" for v in np.degrees(ARM_Q))
    assert f"q = ({deg}) deg" in cap and "D end point" in cap

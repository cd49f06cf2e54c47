"""Report section "Trajectory tracking": Figs. 7-10, the policy tables, the LWA spans, the animation."""
import math

import pytest

import redkin
from redkin import paths
from redkin.report.trajectory import COMPARISON_HEADER, comparison_rows, variants


def test_figures_7_to_10_and_the_rest_are_on_the_page(small_report):
    out, page = small_report
    caps = dict(page.images)
    for name, f3, fj in (("eq43", 7, 8), ("eq44", 9, 10)):
        assert caps[f"traj_{name}_3d.png"].startswith(f"Fig. {f3}: end path of eq. ({name[2:]})")
        assert caps[f"traj_{name}_joints.png"].startswith(f"Fig. {fj}: q1..q4 and ε against t")
        assert "a line stops where its policy has no feasible ε" in caps[f"traj_{name}_policies.png"]
    assert "branch (+1, +1)" in caps["traj_eq43_lwa_joints.png"]
    assert "3 frames" in caps["traj_eq43.gif"]
    assert "samples t = 0, 0.05, …, 3 s" in page.text and "dt = 1 ms (3001 samples)" in page.text


def test_comparison_tables_state_units_and_list_every_policy(small_report):
    _, page = small_report
    tables = [t for t in page.tables if "smoothness and limits per policy" in t.caption]
    assert len(tables) == 4                                                 # 2 paths x (preset, tight)
    for t in tables:
        assert t.header == COMPARISON_HEADER and "dt = 0.05 s" in t.caption
        policies = t.column("policy")
        for p in ("mid-range", "manipulability", "limits", "random-per-sample"):
            assert p in policies
        assert policies[0].startswith("constant ε = ") and policies[0].endswith("(random draw)")
        assert all(0 <= float(v) <= 100 for v in t.column("valid (%)"))
        rate = [float(v) for v in t.column("max |ε̇| (rad/s)")]
        assert rate[policies.index("random-per-sample")] > 10 * max(rate[policies.index("manipulability")], 1)
    assert "min margin (fraction of range)" in COMPARISON_HEADER and "valid (%)" in COMPARISON_HEADER


def test_comparison_rows_are_the_trajectory_reports():
    arm = redkin.powercube()
    tr = arm.track(paths.eq44(), dt=0.1, policy="constant", eps=math.radians(20))
    (row,) = comparison_rows([tr], ["given"])
    r = tr.report()
    cells = dict(zip(COMPARISON_HEADER, row))
    assert cells["policy"] == "constant ε = 20.0° (given)"
    assert float(cells["valid (%)"]) == pytest.approx(100 * r["valid_fraction"], abs=0.05)
    assert float(cells["mean M (m³)"]) == pytest.approx(r["manipulability"]["mean"], rel=1e-3)
    assert [float(v) for v in cells["peak |q̇| q1..q4 (rad/s)"].split(",")] == pytest.approx(r["peak_speed"], rel=1e-2)
    assert cells["over speed limit"] == (", ".join(sorted({s["joint"] for s in r["speed_exceeded"]})) or "none")


def test_lwa_spans_table_names_the_failing_joint(small_report):
    _, page = small_report
    t = page.table("both paths leave the feasible set on every branch")
    assert t.header == ["path", "branch", "valid (%)", "invalid t (s)", "samples", "why (IK status at the last ε)"]
    assert {r[1] for r in t.rows} == {"(+1, +1)", "(+1, -1)", "(-1, +1)", "(-1, -1)"}
    assert all("outside its limits" in r[5] or "out of reach" in r[5] for r in t.rows)
    lwa = variants(redkin.powercube())[2]
    tr = lwa.track(paths.eq43(), dt=0.05, policy="manipulability")
    first = t.rows[0]
    assert first[:2] == ["eq43", "(+1, +1)"] and float(first[2]) == pytest.approx(100 * tr.ok.mean(), abs=0.05)


def test_variants_use_the_lwa_preset():
    base, tight, lwa = variants(redkin.powercube())
    assert (lwa.limits == redkin.powercube("lwa").limits).all()
    assert tight.limits[1:, 1].tolist() == [2.2, 2.2, 2.2]

"""Report section "Trajectory tracking": Figs. 7-10, the policy tables, the LWA spans, the animation."""
import math

import numpy as np
import pytest

import redkin
from redkin.planning.summary import continuity_verdict
from redkin import paths
from redkin.report.html import column_name
from redkin.report.trajectory import (COMPARISON_GROUPS, COMPARISON_HEADER, INSTANTS, comparison_rows,
                                      tool_text, variants)
from redkin.viz.trajectory import instants_of
from report.page import floats

#: The comparison table's columns as the page shows them (the per-joint ones under their group).
COLUMNS = [column_name(g, h) for g, h in zip(COMPARISON_GROUPS, COMPARISON_HEADER)]


def test_figures_7_to_10_and_the_rest_are_on_the_page(small_report):
    out, page = small_report
    caps = dict(page.images)
    for name, f3, fj in (("eq43", 7, 8), ("eq44", 9, 10)):
        assert caps[f"traj_{name}_3d.png"].startswith(f"Fig. {f3}: end path of eq. ({name[2:]})")
        assert caps[f"traj_{name}_joints.png"].startswith(f"Fig. {fj}: q1..q4 and ε against t")
        cap = caps[f"traj_{name}_policies.png"]                            # the caption says what the lines do
        t = page.table(f"Eq. ({name[2:]}), powercube-paper q2-q4 ±2.2 rad, branch")
        gaps = [p for p, v in zip(t.column("policy"), t.column("valid (%)"))
                if p != "random-per-sample" and float(v) < 100]
        if gaps:
            assert "a line stops where its policy has no feasible ε (" + ", ".join(gaps) + ")" in cap
        else:
            assert cap.endswith("every policy stays feasible over the whole path")
    assert "branch (+1, +1)" in caps["traj_eq43_lwa_joints.png"]
    assert "3 frames" in caps["traj_eq43.gif"] and "lengths in m" not in page.text
    assert "samples t = 0, 0.05, …, 3 s" in page.text and "dt = 1 ms (3001 samples)" in page.text


def test_comparison_tables_state_units_and_list_every_policy(small_report):
    _, page = small_report
    tables = [t for t in page.tables if "smoothness and limits per policy" in t.caption]
    assert len(tables) == 4                                                 # 2 paths x (preset, tight)
    for t in tables:
        assert t.header == COLUMNS and "dt = 0.05 s" in t.caption
        policies = t.column("policy")
        for p in ("mid-range", "manipulability", "limits", "random-per-sample"):
            assert p in policies
        assert policies[0].startswith("constant ε = ") and policies[0].endswith("(random draw)")
        assert all(0 <= float(v) <= 100 for v in t.column("valid (%)"))
        rate = [float(v) for v in t.column("max |ε̇| (rad/s)")]
        assert rate[policies.index("random-per-sample")] > 10 * max(rate[policies.index("manipulability")], 1)
        assert all(c in ("ok", "EXCEEDED") or c.startswith("not tested: ") for c in t.column("continuity"))
    units = [h for h in COLUMNS if h not in ("policy", "continuity", "over speed limit", "near-singular steps",
                                             "max |Δq| / step bound")]
    assert all(h.count("(") for h in units)                                 # every quantity with its unit
    assert "min margin (% of range)" in COLUMNS and "valid (%)" in COLUMNS


def test_comparison_tables_have_one_value_per_cell_and_a_column_per_joint(small_report):
    _, page = small_report
    t = next(t for t in page.tables if "smoothness and limits per policy" in t.caption)
    for what in ("peak |q̇| (rad/s)", "peak |q̈| (rad/s²)"):
        cols = [h for h in t.header if h.startswith(what + ": ")]
        assert cols == [f"{what}: q{j}" for j in (1, 2, 3, 4)]
    for h in t.header:
        if h in ("policy", "continuity", "over speed limit"):
            continue
        for cell in t.column(h):
            assert cell == "—" or len(floats(cell)) == 1, (h, cell)


def test_comparison_rows_are_the_trajectory_reports():
    arm = redkin.powercube()
    tr = arm.track(paths.eq44(), dt=0.1, policy="constant", eps=math.radians(20))
    (row,) = comparison_rows([tr], ["given"])
    r = tr.report()
    cells = dict(zip(COLUMNS, row))
    assert cells["policy"] == "constant ε = 20.0° (given)"
    assert float(cells["valid (%)"]) == pytest.approx(100 * r["valid_fraction"], abs=0.05)
    assert float(cells["mean M (m³)"]) == pytest.approx(r["manipulability"]["mean"], rel=1e-3)
    for j in range(4):
        assert float(cells[f"peak |q̇| (rad/s): q{j + 1}"]) == pytest.approx(r["peak_speed"][j], rel=1e-2)
        assert float(cells[f"peak |q̈| (rad/s²): q{j + 1}"]) == pytest.approx(r["peak_accel"][j], rel=1e-2)
    assert cells["over speed limit"] == (", ".join(sorted({s["joint"] for s in r["speed_exceeded"]})) or "none")
    assert r["continuity"]["max_ratio"] is None and cells["max |Δq| / step bound"] == "—"   # dt 0.1 s: too coarse
    assert cells["continuity"] == "not tested: every valid step is near a singularity (step bound > 0.5 rad)"
    fine = arm.track(paths.eq44(), dt=0.02, policy="manipulability")
    cells = dict(zip(COLUMNS, comparison_rows([fine])[0]))
    assert float(cells["max |Δq| / step bound"]) == pytest.approx(fine.report()["continuity"]["max_ratio"], rel=1e-2)
    assert cells["continuity"] == "ok"
    lwa = variants(arm)[1]
    t2 = lwa.track(paths.eq43(), dt=0.1, policy="limits")
    margin = dict(zip(COLUMNS, comparison_rows([t2])[0]))["min margin (% of range)"]
    assert float(margin) == pytest.approx(100 * t2.report()["margin_min"], abs=0.05)


def test_a_path_out_of_reach_is_reported_so_not_as_continuity_ok():
    arm = redkin.powercube()
    far = paths.line((1.5, 0.0, 0.3), (1.5, 0.2, 0.3), 1.0)                 # 1.5 m: beyond l2 + l3 + l4 everywhere
    tr = arm.track(far, dt=0.1, policy="manipulability")
    assert not tr.valid.any()
    assert continuity_verdict(tr) == "not tested: path entirely out of reach"
    cells = dict(zip(COLUMNS, comparison_rows([tr])[0]))
    assert cells["continuity"] == "not tested: path entirely out of reach" and cells["valid (%)"] == "0.0"
    assert cells["max |Δq| / step bound"] == "—" and cells["mean M (m³)"] == "—"
    # reachable without limits, but no valid sample with these: says why instead
    lwa = redkin.powercube("lwa")
    near_d1 = paths.line((0.45, 0.0, 0.35), (0.45, 0.02, 0.35), 1.0)
    tr2 = lwa.track(near_d1, dt=0.25, policy="constant", eps=math.radians(-60), branch=(1, 1))   # outside the set
    assert not tr2.valid.any() and continuity_verdict(tr2) == "not tested: no valid sample (q4 outside its limits)"
    half = paths.line((0.5, 0.0, 0.3), (1.5, 0.0, 0.3), 1.0)               # leaves the reach after a third
    tr3 = arm.track(half, dt=0.02, policy="manipulability")
    assert 0 < tr3.valid.mean() < 0.5 and continuity_verdict(tr3) == "ok"


def test_fig7_and_fig9_captions_name_the_instants_and_where_the_tool_points(small_report):
    _, page = small_report
    caps = dict(page.images)
    arm = redkin.powercube()
    for name, path in (("eq43", paths.eq43()), ("eq44", paths.eq44())):
        tr = arm.track(path, dt=0.05, policy="manipulability")
        idx = instants_of(tr, INSTANTS)
        cap = caps[f"traj_{name}_3d.png"]
        assert f"the arm at {len(idx)} instants, t = " + ", ".join(f"{v:.2f}" for v in tr.t[idx]) + " s" in cap
        assert "base plane z = 0 and the column O-A" in cap
        assert "Why: the manipulability policy maximises eq. (45)" in cap and "holding the tool level" in cap
    # off its own body (self-collision, errata E44) the tool no longer swings up and back over the column: it points
    # back towards it, near ε = ±180° (level or slightly down)
    assert "the tool points level or down over the whole path" in caps["traj_eq43_3d.png"]
    assert "the tool points up (ε > 0°) for t in [0.00, " in caps["traj_eq44_3d.png"]
    assert "below the base plane" in caps["traj_eq44_3d.png"] and "below the base plane" not in caps["traj_eq43_3d.png"]


def test_tool_text_follows_eps():
    arm = redkin.powercube()
    level = arm.track(paths.eq44(), dt=0.1, policy="constant", eps=0.0)
    assert "the tool points level or down over the whole path" in tool_text(level)
    tr = arm.track(paths.eq43(), dt=0.1, policy="manipulability")
    e = np.degrees(tr.eps)
    assert f"between {e.min():.0f}° and {e.max():.0f}°" in tool_text(tr)
    assert tool_text(tr, level).count("mean M") == 1


def test_lwa_spans_table_names_the_failing_joint(small_report):
    _, page = small_report
    t = page.table("both paths leave the feasible set on every branch")
    assert t.header == ["path", "branch", "valid (%)", "invalid from t (s)", "invalid to t (s)", "samples",
                        "why (IK status at the last ε)"]
    assert {r[1] for r in t.rows} == {"(+1, +1)", "(+1, -1)", "(-1, +1)", "(-1, -1)"}
    assert all("outside its limits" in r[6] or "out of reach" in r[6] for r in t.rows)
    assert all(float(r[3]) <= float(r[4]) for r in t.rows)
    lwa = variants(redkin.powercube())[2]
    tr = lwa.track(paths.eq43(), dt=0.05, policy="manipulability")
    first = t.rows[0]
    assert first[:2] == ["eq43", "(+1, +1)"] and float(first[2]) == pytest.approx(100 * tr.valid.mean(), abs=0.05)


def test_variants_use_the_lwa_preset():
    base, tight, lwa = variants(redkin.powercube())
    assert (lwa.limits == redkin.powercube("lwa").limits).all()
    assert tight.limits[1:, 1].tolist() == [2.2, 2.2, 2.2]

"""Report section "Redundant space": its tables carry the exact numbers, their units and the branch they show."""
import math

import numpy as np
import pytest

import redkin
from redkin.redundancy import joint_ranges, redundant_range
from redkin.report.html import column_name
from redkin.report.redundancy import RANGE_GROUPS, RANGE_HEADER, redundancy_section
from redkin.viz.redundancy import D1, D2, EPS1, EPS2, PAPER_BRANCH, branch_text
from report.page import floats, parse_page

DRAWN = branch_text(PAPER_BRANCH)


def test_feasible_set_table_is_redundant_range(small_report):
    _, page = small_report
    t = page.table("exact feasible ε set per branch")
    assert t.header == ["point (cm)", "branch (base, elbow)", "feasible ε, exact (deg)", "measure (deg)"]
    arm = redkin.powercube()
    rows = iter(t.rows)
    for name, p in (("D1", D1), ("D2", D2)):
        rr = redundant_range(arm, p)
        for j, br in enumerate(rr.branches):
            point, branch, sets, measure = next(rows)
            assert point.startswith(name) and branch == branch_text(br)
            np.testing.assert_allclose(floats(sets), np.degrees(np.ravel(rr.intervals(j))), atol=0.05)
            assert float(measure) == pytest.approx(math.degrees(rr.measure()[j]), abs=0.005)


def test_exactness_table_agrees_with_sampling(small_report):
    _, page = small_report
    t = page.table("Exactness")
    assert t.header[2] == "redundant_range time, mean of 2 (µs)"
    assert t.header[4] == "max |measure(samples) − measure(exact)| (deg)"
    assert t.column("limits") == ["preset (powercube-paper)"] * 2 + ["LWA limits (±1.97 rad pitch)"] * 2
    for cell in t.column("samples where contains ≠ ik_all.ok (of 14,400)"):    # 3600 samples x 4 branches
        assert int(cell) <= 8                                              # only next to an interval end
    assert all(float(v) <= 0.2 for v in t.column(t.header[4]))              # one sample step is 0.1°


@pytest.mark.parametrize("fig, cases", [("Fig. 11", [(D1, EPS1), (D2, EPS1)]), ("Fig. 12", [(D1, EPS1), (D1, EPS2)]),
                                        ("Fig. 13", [(D2, EPS1), (D2, EPS2)])])
def test_joint_range_tables_are_joint_ranges(small_report, fig, cases):
    _, page = small_report
    t = page.table(f"{fig}: exact joint ranges")
    assert t.header == [column_name(g, h) for g, h in zip(RANGE_GROUPS, RANGE_HEADER)]
    assert f"the figure draws {DRAWN}" in t.caption
    assert all("(deg)" in h or "(cm)" in h for h in t.header if h != "branch")
    arm = redkin.powercube()
    rows = iter(t.rows)
    for p, eps_range in cases:
        jr = joint_ranges(arm, p, eps_range)
        for k in (0, 1):                                                    # (+1, +1), (+1, -1)
            r = dict(zip(t.header, next(rows)))
            assert r["D (cm)"] == f"({100 * p[0]:.0f}, {100 * p[2]:.0f})" and r["branch"] == branch_text(jr.branches[k])
            assert floats(r["ε range (deg)"]) == pytest.approx(np.degrees(eps_range))
            for q in (1, 2, 3):                                             # one number per cell, a column per joint
                cells = [r[f"q{q + 1} range (deg): {w}"] for w in ("min", "max", "span")]
                assert all(len(floats(c)) == 1 for c in cells)
                lo, hi, span = (float(c) for c in cells)
                assert (lo, hi) == pytest.approx(np.degrees([jr.lo[k, q], jr.hi[k, q]]), abs=0.005)
                assert span == pytest.approx(math.degrees(jr.hi[k, q] - jr.lo[k, q]), abs=0.005)
    with pytest.raises(StopIteration):
        next(rows)


def test_every_figure_says_which_branch_it_draws(small_report):
    _, page = small_report
    caps = {src: cap for src, cap in page.images if src.startswith("redundancy_")}
    assert sorted(caps) == ["redundancy_fig11.png", "redundancy_fig12.png", "redundancy_fig13.png",
                            "redundancy_fig5.png", "redundancy_map_0.png", "redundancy_map_1.png"]
    for src in ("redundancy_fig5.png", "redundancy_fig11.png", "redundancy_fig12.png", "redundancy_fig13.png"):
        assert f"branch {DRAWN}" in caps[src], src
    for src in ("redundancy_map_0.png", "redundancy_map_1.png"):
        assert "base +1 for x ≥ 0" in caps[src] and "one panel per elbow" in caps[src]
        assert "colour scale from the map's least to its largest measure" in caps[src]
    for src in ("redundancy_fig11.png", "redundancy_fig12.png", "redundancy_fig13.png"):
        assert "colour bar" in caps[src] and "under each panel" not in caps[src]       # no table is drawn
    assert f"draw branch {DRAWN}" in page.text and f"The paper's claim in numbers (branch {DRAWN})" in page.text


def test_lwa_table_for_an_arm_without_limits(small_report):
    _, page = small_report
    t = page.table("The same ranges with the LWA limits")
    keep = [(g, h) for g, h in zip(RANGE_GROUPS, RANGE_HEADER) if h != "span"]
    assert t.header == ["D (cm)", "feasible ε, exact (deg)"] + [column_name(g, h) for g, h in keep[1:]]
    lwa = redkin.powercube("lwa")
    first = dict(zip(t.header, t.rows[0]))                                  # D1, eps1, (+1, +1): infeasible
    np.testing.assert_allclose(floats(first["feasible ε, exact (deg)"]),
                               np.degrees(redundant_range(lwa, D1).intervals(0)[0]), atol=0.05)
    assert floats(first["ε range outside the feasible set (deg)"]) == pytest.approx([-75.0, -45.0])
    assert first["q2 range (deg): min"] == "—" and "(—: no feasible ε)" in t.caption
    second = dict(zip(t.header, t.rows[1]))
    jr = joint_ranges(lwa, D1, EPS1)
    assert [float(second["q2 range (deg): min"]), float(second["q2 range (deg): max"])] == \
        pytest.approx(np.degrees([jr.lo[1, 1], jr.hi[1, 1]]), abs=0.005)


def test_claim_paragraph_has_the_spans_of_the_tables(small_report):
    _, page = small_report
    arm = redkin.powercube()
    j = 1                                                                   # branch_index(PAPER_BRANCH)
    spans = [np.degrees(jr.hi[j, 1:] - jr.lo[j, 1:]) for jr in
             (joint_ranges(arm, D1, EPS1), joint_ranges(arm, D2, EPS1), joint_ranges(arm, D1, EPS2))]
    for s in spans:
        assert ", ".join(f"{v:.1f}°" for v in s) in page.text


def test_an_arm_with_limits_is_compared_with_no_limits(tmp_path):
    """For the LWA preset the other arm is the one without limits, and there is no LWA-only table."""
    steps = []
    title, body = redundancy_section(redkin.powercube("lwa"), tmp_path, steps.append, samples=360, repeats=1,
                                     map_n=12)
    page = parse_page(body)
    assert title == "Redundant space (paper §3, Figs. 5, 11-13)"
    assert page.table("Exactness").column("limits") == ["preset (powercube-lwa)"] * 2 + ["no limits"] * 2
    assert not [t for t in page.tables if "The same ranges with the LWA limits" in t.caption]
    caps = dict(page.images)
    assert caps["redundancy_map_0.png"].startswith("Redundancy map, preset limits")
    assert caps["redundancy_map_1.png"].startswith("Redundancy map, no limits")
    assert "12x12 = 144 targets" in caps["redundancy_map_0.png"]
    assert steps[0] == "redundancy: feasible sets of D1, D2" and any("Fig. 13" in s for s in steps)
    t = page.table("Fig. 11: exact joint ranges")
    assert t.rows[0][3] == "[-75.0, -45.0]" and t.rows[0][4] == "—"                      # D1, (+1, +1)

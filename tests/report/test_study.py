"""Report section "Design study" (issue 15): the table is the API's study, the figures are on the page."""
import functools
import math

import redkin
from redkin.analysis import DesignStudy, grid
from redkin.report import build_report
from redkin.report.study import REGION, STUDY_HEADER, study_section
from report.page import parse_page

OFFSETS = (-0.1, 0.0, 0.1)


def test_study_section_matches_the_api(tmp_path):
    arm = redkin.powercube()
    sec = functools.partial(study_section, resolution=0.1, offsets=OFFSETS)
    page = parse_page(build_report(arm, tmp_path, sections=[sec], quiet=True).read_text(encoding="utf-8"))
    caps = dict(page.images)
    assert "Pareto set" in caps["study_pareto.png"] and "l3 and l4" in caps["study_map.png"]
    assert (tmp_path / "study_pareto.png").stat().st_size > 10000
    t = page.table("The 9 candidates, by mean ε measure")
    assert t.header == STUDY_HEADER
    links = [(0.3, 0.3 + a, 0.2 + b) for a in OFFSETS for b in OFFSETS]
    ref = DesignStudy(REGION, grid([0.3], links, limits="lwa"), 0.1).run(client="process")
    by = {(round(100 * r["l3"]), round(100 * r["l4"])): r for r in ref.table()}
    assert len(t.rows) == 9
    means = []
    for row in t.rows:
        r = by[(int(row[0]), int(row[1]))]
        assert float(row[2]) == round(100 * r["reachable"], 1)
        assert float(row[3]) == round(math.degrees(r["mean_measure"]), 1)
        means.append(float(row[3]))
    assert means == sorted(means, reverse=True)
    front = {r["name"] for r in ref.pareto()}
    marked = {(int(r[0]), int(r[1])) for r in t.rows if r[8].startswith("Pareto")}
    assert marked == {(round(100 * by[k]["l3"]), round(100 * by[k]["l4"])) for k in by if by[k]["name"] in front}
    assert [r[8] for r in t.rows if (r[0], r[1]) == ("30", "20")][0].endswith("report arm")

"""redkin.report.build: the page of sections; every figure it writes is linked and every link is a file."""
import functools

import pytest

import redkin
from redkin.report import SECTIONS, build_report
from redkin.report.build import UNITS
from redkin.report.html import figure_html
from redkin.report.kinematics import kinematics_section
from redkin.report.other_arms import other_arms_section
from redkin.report.redundancy import redundancy_section
from redkin.report.trajectory import trajectory_section
from redkin.report.dynamics import dynamics_section
from redkin.report.study import study_section
from redkin.viz.canvas import figure
from report.page import parse_page


def fake(title, body="<p>body</p>", image=None):
    def section(arm, out, progress):
        progress(f"{title}: step")
        extra = ""
        if image:
            fig = figure((1, 1))
            extra = figure_html(fig, out, image, f"{title} figure")
        return title, body + extra
    return section


def test_sections_in_page_order():
    from redkin.report.obstacles import obstacles_section
    assert SECTIONS == [kinematics_section, redundancy_section, trajectory_section, obstacles_section,
                        dynamics_section, other_arms_section, study_section]


def test_page_has_one_linked_section_per_entry(tmp_path):
    secs = [fake("First"), fake("Second <& more>", "<p>two</p>")]
    path = build_report(redkin.powercube(), tmp_path, sections=secs, quiet=True)
    assert path == tmp_path / "report.html"
    text = path.read_text(encoding="utf-8")
    page = parse_page(text)
    assert page.links == ["#s1", "#s2"] and {"s1", "s2"} <= set(page.ids)
    assert [h for h in page.headings if h[0] == "h2"] == [("h2", "First"), ("h2", "Second <& more>")]
    assert "Second &lt;&amp; more&gt;" in text                     # titles are text, escaped
    assert "<p>two</p>" in text                                    # bodies are HTML, kept
    assert repr(redkin.powercube()) in page.text and "redkin analysis report" in page.text


def test_progress_goes_through_the_bar_and_out_is_created(tmp_path, capsys):
    out = tmp_path / "new" / "dir"
    build_report(redkin.powercube(), out, sections=[fake("A"), fake("B")])
    err = capsys.readouterr().err
    assert "report" in err and "B: step" in err and "2/2" in err
    assert (out / "report.html").exists()
    build_report(redkin.powercube(), out, sections=[fake("A")], quiet=True)
    assert capsys.readouterr().err == ""


def test_each_section_gets_the_arm_and_the_folder(tmp_path):
    seen = []

    def section(arm, out, progress):
        seen.append((arm, out))
        return "S", ""
    lwa = redkin.powercube("lwa")
    build_report(lwa, tmp_path, sections=[section], quiet=True)
    assert seen == [(lwa, tmp_path)]


def test_a_failing_section_writes_no_page(tmp_path):
    def broken(arm, out, progress):
        raise ValueError("section failed")
    with pytest.raises(ValueError, match="section failed"):
        build_report(redkin.powercube(), tmp_path, sections=[fake("A"), broken], quiet=True)
    assert not (tmp_path / "report.html").exists()


def test_the_report_links_every_figure_it_writes_and_every_link_is_a_file(small_report):
    out, page = small_report
    linked = [src for src, _ in page.images]
    assert len(linked) == len(set(linked))
    written = sorted(p.name for p in out.iterdir() if p.suffix in (".png", ".gif", ".svg"))
    assert sorted(linked) == written
    for src, caption in page.images:
        assert (out / src).stat().st_size > 1000 and caption, src
    assert len(written) == 15
    assert [h for h in page.headings if h[0] == "h2"] == [
        ("h2", "Kinematic model (paper §2)"), ("h2", "Redundant space (paper §3, Figs. 5, 11-13)"),
        ("h2", "Trajectory tracking with a chosen ε (paper §4, eqs. 43-47, Figs. 7-10)")]


def test_sections_take_their_sizes_as_keywords(tmp_path):
    """The report's defaults are the full sizes; a partial with small ones is still a section."""
    s = functools.partial(kinematics_section, n=500, n_jacobian=10)
    page = parse_page(build_report(redkin.powercube(), tmp_path, sections=[s], quiet=True).read_text("utf-8"))
    assert page.table("round trip").column("configurations") == ["500", "500"]
    assert "over 10 random q" in page.text


def test_the_unit_convention_is_stated_once_in_the_intro(small_report):
    _, page = small_report
    assert page.text.count(UNITS) == 1 and page.text.index(UNITS) < page.text.index("Kinematic model")
    assert "lengths in cm and angles in degrees" in UNITS and "trajectory figures" in UNITS
    for stale in ("lengths in m", "horizontal m", "(fraction of range)"):
        assert stale not in page.text
    headers = [h for t in page.tables for h in t.header]
    quantities = [h for h in headers if h.startswith(("min ", "mean ", "max ", "peak ")) and "step bound" not in h]
    assert quantities and all("(" in h for h in quantities), quantities                 # units in headers

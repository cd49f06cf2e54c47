"""redkin.report.html: tables and figures of the page (escaped), and the import rules of viz and report."""
import ast
from pathlib import Path

import pytest

from redkin import report, viz
from redkin.report.html import NOWRAP, column_name, figure_html, html_table, image_html
from redkin.viz.canvas import figure
from report.page import parse_page

SRC = Path(report.__file__).parent.parent


def test_html_table_escapes_header_cells_and_caption():
    out = html_table(["a <b>", "c & d"], [["<script>", '"q"'], [1, 2.5]], caption="x < y & z")
    assert "<script>" not in out and "<b>" not in out
    assert "&lt;script&gt;" in out and "&quot;q&quot;" in out
    assert "<caption>x &lt; y &amp; z</caption>" in out and ">c &amp; d</th>" in out
    page = parse_page(out)
    (t,) = page.tables
    assert t.caption == "x < y & z"
    assert t.header == ["a <b>", "c & d"] and t.rows == [["<script>", '"q"'], ["1", "2.5"]]


def test_short_cells_do_not_wrap_long_ones_may():
    short, long = "(+1, -1)", "q2 outside its limits (111 of 113 samples)"
    assert len(short) <= NOWRAP < len(long)
    out = html_table(["branch", "why"], [[short, long]])
    assert f'<td style="white-space:nowrap;text-align:left">{short}</td>' in out
    assert f'<td style="text-align:left">{long}</td>' in out


def test_numbers_are_right_aligned_text_left_aligned():
    out = html_table(["policy", "valid (%)", "M (m³)"], [["constant ε = 20.0° (given)", "100.0", "—"],
                                                        ["mid-range", "5.6", "1.2e-03"]])
    assert '<td style="white-space:nowrap">100.0</td>' in out and '<td style="white-space:nowrap">—</td>' in out
    assert '<td style="white-space:nowrap;text-align:left">mid-range</td>' in out      # a text column: left
    assert '<th style="text-align:left">policy</th>' in out and "<th>valid (%)</th>" in out


def test_grouped_header_one_column_per_joint():
    groups = [None, "peak |q̇| (rad/s)", "peak |q̇| (rad/s)", None]
    out = html_table(["policy", "q1", "q2", "continuity"], [["a", "1", "2", "ok"]], groups=groups)
    assert '<th colspan="2" style="text-align:left">peak |q̇| (rad/s)</th>' in out and 'rowspan="2"' in out
    (t,) = parse_page(out).tables
    assert t.header == ["policy", column_name("peak |q̇| (rad/s)", "q1"), "peak |q̇| (rad/s): q2", "continuity"]
    assert t.rows == [["a", "1", "2", "ok"]]
    with pytest.raises(ValueError, match="groups has 1 entries"):
        html_table(["a", "b"], [], groups=[None])


def test_wide_tables_use_a_smaller_font():
    assert html_table(list("abcdefghijklm"), []).startswith('<table style="font-size:0.8em">')
    assert html_table(["a"], []).startswith("<table>")


def test_html_table_needs_one_cell_per_column():
    with pytest.raises(ValueError, match="row 1 has 1 cells"):
        html_table(["a", "b"], [[1, 2], [3]])
    assert parse_page(html_table(["a"], [])).tables[0].rows == []


def test_figure_html_writes_the_file_it_links(tmp_path):
    fig = figure((2, 2))
    fig.subplots().plot([0, 1], [1, 0])
    out = figure_html(fig, tmp_path, "f.png", "a < b")
    page = parse_page(out)
    assert page.images == [("f.png", "a < b")]
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
    assert 'alt="a &lt; b"' in out


@pytest.mark.parametrize("name", ["", "../f.png", "sub/f.png"])
def test_figure_html_name_is_a_plain_file_name(tmp_path, name):
    with pytest.raises(ValueError):
        figure_html(figure((1, 1)), tmp_path, name)


def test_image_html_without_caption():
    assert image_html("a b.gif") == '<figure><img src="a b.gif" alt="a b.gif"></figure>'


def _private_imports(path):
    """Names starting with '_' that ``path`` takes from another module (``from m import _x``, ``m._x``)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    modules = set()
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            for a in node.names:
                if a.name.startswith("_") and a.name != "__future__" and node.module != "__future__":
                    bad.append(f"from {'.' * node.level}{node.module or ''} import {a.name}")
                modules.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            modules.update((a.asname or a.name).split(".")[0] for a in node.names)
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")
                and isinstance(node.value, ast.Name) and node.value.id in modules):
            bad.append(f"{node.value.id}.{node.attr}")
    return bad


@pytest.mark.parametrize("path", sorted([*Path(viz.__file__).parent.glob("*.py"),
                                         *Path(report.__file__).parent.glob("*.py")]),
                         ids=lambda p: f"{p.parent.name}/{p.name}")
def test_no_private_names_of_other_modules(path):
    assert _private_imports(path) == []


def test_the_private_name_check_can_fail(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("from ..viz.redundancy import _plane\nfrom ..kinematics import forward\nforward._x(1)\n")
    assert _private_imports(f) == ["from ..viz.redundancy import _plane", "forward._x"]


def test_only_report_writes_html():
    """No module outside redkin/report builds an HTML page or table (the CLI prints text and JSON)."""
    for path in SRC.rglob("*.py"):
        if path.parent.name == "report":
            continue
        text = path.read_text(encoding="utf-8")
        assert "<table" not in text and "<html" not in text and "<figure" not in text, path

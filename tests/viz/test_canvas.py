"""redkin.viz.canvas, and the rules of the viz layer: Agg canvas, no pyplot, no global Matplotlib state, no HTML."""
import ast
import subprocess
import sys
from pathlib import Path

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from PIL import Image

from redkin import viz
from redkin.viz import canvas

VIZ = Path(viz.__file__).parent


def test_figure_is_on_its_own_agg_canvas():
    fig = canvas.figure((4, 3), layout="constrained")
    assert isinstance(fig.canvas, FigureCanvasAgg)
    assert tuple(fig.get_size_inches()) == (4, 3)
    assert canvas.figure((4, 3)) is not fig


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".svg", b"<?xml"), (".pdf", b"%PDF")])
def test_save_figure_writes_the_format_of_the_suffix(tmp_path, suffix, magic):
    fig = canvas.figure((2, 2))
    fig.subplots().plot([0, 1], [0, 1])
    path = tmp_path / f"f{suffix}"
    assert canvas.save_figure(fig, path) == path
    assert path.read_bytes()[:len(magic)] == magic


def test_save_figure_dpi_sets_the_pixel_size(tmp_path):
    fig = canvas.figure((2, 1))
    fig.subplots().plot([0, 1], [0, 1])
    canvas.save_figure(fig, tmp_path / "a.png", dpi=50)
    canvas.save_figure(fig, tmp_path / "b.png", dpi=100)
    wa, ha = Image.open(tmp_path / "a.png").size
    wb, hb = Image.open(tmp_path / "b.png").size
    assert wb == pytest.approx(2 * wa, abs=3) and hb == pytest.approx(2 * ha, abs=3)


def test_importing_and_drawing_leaves_matplotlib_state_alone():
    """No pyplot, no backend switch, no rcParams change, by importing viz/report and drawing every kind of figure."""
    code = """
import sys, matplotlib
state = lambda: dict(dict.items(matplotlib.rcParams))     # raw values: reading 'backend' would resolve it
before = state()
import redkin
from redkin.viz import arm, redundancy, trajectory
import redkin.report
a = redkin.powercube("lwa")
arm.arm_figure_3d(a, [0, 0.5, -0.5, 0]); redundancy.fig5(a); redundancy.range_plot(a, redundancy.D1)
trajectory.plot_joints(a.track(redkin.paths.eq43(), dt=0.5, policy="mid-range"))
after = state()
print("matplotlib.pyplot" in sys.modules, before == after)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.split() == ["False", "True"]


@pytest.mark.parametrize("module", sorted(p.name for p in VIZ.glob("*.py")))
def test_viz_source_has_no_pyplot_use_or_html(module):
    tree = ast.parse((VIZ / module).read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            names = [node.module or ""] + [f"{node.module}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            names = []
        assert not any(n.split(".")[0] in ("html", "jinja2") or "pyplot" in n for n in names), (module, names)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            assert node.func.attr != "use", f"{module}: matplotlib.use() changes global state"
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            assert "<table" not in node.value and "<img" not in node.value and "<p>" not in node.value, module

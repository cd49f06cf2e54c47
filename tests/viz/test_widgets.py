"""The panel's SVG widgets (redkin.viz.widgets): well-formed, and drawing what the numbers say."""
import math
import xml.etree.ElementTree as ET

import numpy as np

import redkin
from redkin.viz import explorer as X
from redkin.viz import widgets as W

NS = "{http://www.w3.org/2000/svg}"


def parse(svg):
    root = ET.fromstring(svg)
    assert root.tag == NS + "svg"
    return root


def test_eps_track_draws_the_segments_where_they_are():
    segs = ((-math.pi, -2.5), (-1.0, 0.5), (3.0, math.pi))
    root = parse(W.eps_track_svg([W.TrackLayer(segs)], eps=0.25))
    vb = [float(v) for v in root.get("viewBox").split()]
    rects = root.findall(NS + "rect")
    assert rects[0].get("fill") == W.BLOCKED and float(rects[0].get("width")) == vb[2]
    green = [r for r in rects if r.get("fill") == W.FEASIBLE]
    assert len(green) == 3
    for r, (a, b) in zip(green, segs):
        x0 = (a + math.pi) / (2 * math.pi) * vb[2]
        assert abs(float(r.get("x")) - x0) < 0.01
        assert abs(float(r.get("width")) - max((b - a) / (2 * math.pi) * vb[2], 0.6)) < 0.01
    (line,) = root.findall(NS + "line")
    assert abs(float(line.get("x1")) - (0.25 + math.pi) / (2 * math.pi) * vb[2]) < 0.01


def test_eps_track_layers_stack_and_escape_labels():
    root = parse(W.eps_track_svg([W.TrackLayer([(0, 1)]), W.TrackLayer([(0, 0.5)], "#1971c2", "a<b")], None))
    assert len(root.findall(NS + "rect")) == 4 and not root.findall(NS + "line")
    assert "a<b" in ET.tostring(root, encoding="unicode").replace("&lt;", "<")


def test_joint_bars_red_only_where_out_of_limits():
    arm = redkin.powercube("lwa")
    bars = X.joint_bars(arm, [0.0, 0.5, -2.5, 1.0])
    root = parse(W.joint_bars_svg(bars))
    markers = root.findall(NS + "line")
    assert [m.get("stroke") for m in markers] == [W.FEASIBLE, W.FEASIBLE, W.BLOCKED, W.FEASIBLE]
    texts = [t.text for t in root.findall(NS + "text")]
    assert f"{math.degrees(1.0):.1f}°" in texts and "q3" in texts
    nan = parse(W.joint_bars_svg(X.joint_bars(arm, [math.nan] * 4)))
    assert not nan.findall(NS + "line") and "—" in [t.text for t in nan.findall(NS + "text")]


def test_series_keeps_gaps():
    t = np.linspace(0, 1, 11)
    y = np.linspace(-1, 1, 11)
    y[5] = np.nan
    root = parse(W.series_svg(t, y, t_now=0.5))
    assert len(root.findall(NS + "polyline")) == 2 and len(root.findall(NS + "line")) == 1


def test_state_html_round_trips_json():
    import html
    import json
    text = json.dumps({"reason": "q3 <outside> & more"})
    s = W.state_html(text)
    inner = s[s.index(">") + 1:s.rindex("<")]
    assert json.loads(html.unescape(inner)) == {"reason": "q3 <outside> & more"}

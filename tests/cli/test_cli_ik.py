"""CLI ik/fk/range text (issue 9): numbers at sensible precision, and an invalid branch shows its raw angles and
how far each failing joint is out of its limits (JSON: full precision, the same keys for every branch)."""
import json
import math

import numpy as np
import pytest

import redkin
from redkin.cli import run


def cli(capsys, *args):
    code = run(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_invalid_branch_shows_raw_q_and_the_excess_over_each_limit(capsys):
    code, out, _ = cli(capsys, "ik", "45", "0", "35", "--eps", "-60", "--deg", "--unit", "cm", "--limits", "lwa")
    assert code == 0 and "q = -" not in out
    line = [ln for ln in out.splitlines() if "(+1, +1)" in ln][0]
    # independently: the planar IK of eqs. (27)-(34) by the law of cosines, elbow +1, then q4 = eps - q2 - q3
    l2 = l3 = 0.3
    l4, eps = 0.2, math.radians(-60)
    x, y = 0.45 - l4 * math.cos(eps), 0.05 - l4 * math.sin(eps)
    q3 = math.acos((x * x + y * y - l2 * l2 - l3 * l3) / (2 * l2 * l3))
    q2 = math.atan2(y, x) - math.atan2(l3 * math.sin(q3), l2 + l3 * math.cos(q3))
    q4 = eps - q2 - q3
    excess = math.degrees(-1.97 - q4)
    assert f"q = [0, {math.degrees(q2):.6g}, {math.degrees(q3):.6g}, {math.degrees(q4):.6g}] deg" in line
    assert f"q4 = {math.degrees(q4):.6g} is {excess:.4g} deg below its limit {math.degrees(-1.97):.6g}" in line


def test_invalid_branch_json_has_full_precision_and_stable_keys(capsys):
    _, out, _ = cli(capsys, "ik", "0.45", "0", "0.35", "--eps", "-1.0", "--limits", "lwa", "--json")
    obj = json.loads(out)
    keys = {"base", "elbow", "ok", "status", "reason", "q", "raw_q", "out_of_limits", "reach_excess"}
    assert all(set(b) == keys for b in obj["branches"])
    b = obj["branches"][0]
    assert b["q"] is None and set(b["out_of_limits"]) == {"q4"}
    q4 = b["raw_q"][3]
    assert b["out_of_limits"]["q4"] == pytest.approx(-1.97 - q4, abs=1e-15) and repr(q4) != f"{q4:.6g}"
    back = obj["branches"][2]                                      # base -1: q1 = pi, outside +-3.1415
    assert b["reach_excess"] is None and back["out_of_limits"]["q1"] == pytest.approx(math.pi - 3.1415, abs=1e-12)
    good = obj["branches"][1]
    assert good["raw_q"] is None and good["out_of_limits"] == {} and good["ok"]


def test_out_of_reach_says_by_how_much(capsys):
    _, out, _ = cli(capsys, "ik", "0.9", "0", "0.35", "--eps", "-1")
    S = math.hypot(0.9 - 0.2 * math.cos(-1), 0.05 - 0.2 * math.sin(-1))
    assert out.count("out of reach") == 4 and f"by {S - 0.6:.4g} m" in out
    _, out, _ = cli(capsys, "ik", "0.9", "0", "0.35", "--eps", "-1", "--json")
    assert json.loads(out)["branches"][0]["reach_excess"] == pytest.approx(S - 0.6, abs=1e-15)


def test_numbers_are_printed_at_sensible_precision(capsys):
    # 30 deg through radians and back is 29.999999999999996 in JSON, 30 in the text
    _, out, _ = cli(capsys, "fk", "0", "30", "-60", "10", "--deg", "--json")
    assert json.loads(out)["q"][1] == math.degrees(math.radians(30))
    q = np.radians([0.0, 30.0, -60.0, 10.0])
    p = redkin.powercube().position(q)
    _, out, _ = cli(capsys, "ik", *[repr(float(v)) for v in p], "--eps", "-20", "--deg")
    assert "q = [0, 30, -60, 10] deg" in out and "29.99" not in out and "e-1" not in out
    _, out, _ = cli(capsys, "range", "45", "0", "35", "--unit", "cm", "--deg", "--limits", "lwa")
    assert "[48.1631, 120.202]" in out and "measure 72.0387 deg" in out

"""``redkin range X Y Z``: the exact feasible eps set from the command line (issue 3)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image

import redkin
from redkin.cli import run
from redkin.redundancy import redundant_range


def call(capsys, *args):
    rc = run(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


def test_text_output(capsys):
    rc, out, err = call(capsys, "range", "0.45", "0", "0.35")
    assert rc == 0 and not err
    assert "(+1, -1):" in out and "measure" in out
    rr = redundant_range(redkin.powercube(), [0.45, 0, 0.35])
    lo, hi = rr.intervals((1, -1))[0]
    assert f"{lo:.6g}" in out and f"{hi:.6g}" in out


def test_json_si_and_stable_keys(capsys):
    rc, out, _ = call(capsys, "range", "0.45", "0", "0.35", "--limits", "lwa", "--json")
    assert rc == 0
    obj = json.loads(out)
    assert list(obj) == ["target", "arm", "branches", "empty", "units"]
    assert obj["units"] == {"length": "m", "angle": "rad"}
    rr = redundant_range(redkin.powercube("lwa"), [0.45, 0, 0.35])
    for k, br in enumerate(obj["branches"]):
        assert list(br) == ["base", "elbow", "intervals", "measure", "full"]
        assert (br["base"], br["elbow"]) == rr.branches[k]
        np.testing.assert_allclose(np.reshape(br["intervals"], (-1, 2)), np.reshape(rr.intervals(k), (-1, 2)))
        assert br["measure"] == pytest.approx(rr.measure()[k])


def test_units_cm_deg(capsys):
    rc, out, _ = call(capsys, "range", "45", "0", "35", "--unit", "cm", "--deg", "--json")
    obj = json.loads(out)
    assert rc == 0 and obj["units"] == {"length": "cm", "angle": "deg"}
    assert obj["target"] == [45.0, 0.0, 35.0]
    rr = redundant_range(redkin.powercube(), [0.45, 0, 0.35])
    assert obj["branches"][0]["measure"] == pytest.approx(math.degrees(rr.measure()[0]))
    assert obj["branches"][0]["intervals"][0][0] == pytest.approx(math.degrees(rr.intervals(0)[0][0]))


def test_unreachable_is_empty_not_error(capsys):
    rc, out, _ = call(capsys, "range", "2", "0", "0", "--json")
    obj = json.loads(out)
    assert rc == 0 and obj["empty"] and all(b["intervals"] == [] and b["measure"] == 0 for b in obj["branches"])
    rc, out, _ = call(capsys, "range", "2", "0", "0")
    assert rc == 0 and "none" in out


def test_full_circle_and_base_axis(capsys):
    rc, out, _ = call(capsys, "range", "0", "0", "0.5", "--json")
    obj = json.loads(out)
    assert all(b["full"] and b["intervals"] == [[math.pi, 3 * math.pi]] for b in obj["branches"])
    rc, out, _ = call(capsys, "range", "0", "0", "0.5", "--limits", "lwa", "--q1", "-45", "--deg")
    assert rc == 0 and "base axis" in out and "full circle" not in out


def test_negative_numbers_and_plot(capsys, tmp_path):
    f = tmp_path / "r.png"
    rc, out, _ = call(capsys, "range", "-0.3", "0.2", "0.1", "--plot", str(f))
    assert rc == 0 and str(f) in out
    with Image.open(f) as im:
        assert im.format == "PNG" and im.size[0] > 500


def test_plot_follows_units_and_limits(capsys, tmp_path):
    """--unit cm --limits lwa: the plot is of the LWA arm at the same point (its bars are checked in tests/viz)."""
    f = tmp_path / "r.svg"
    rc, out, _ = call(capsys, "range", "45", "0", "35", "--unit", "cm", "--limits", "lwa", "--plot", str(f), "--json")
    assert rc == 0 and json.loads(out)["plot"] == str(f)
    svg = f.read_text(encoding="utf-8")
    assert "powercube-lwa" in svg and "(45.0, 0.0, 35.0) cm" in svg


@pytest.mark.parametrize("args", [["range", "1", "x", "3"], ["range", "1", "2"], ["range", "1", "2", "nan"],
                                  ["range", "0.4", "0", "0.3", "--unit", "km"]])
def test_bad_input_exits_2(capsys, args):
    rc, out, err = call(capsys, *args)
    assert rc == 2 and err.startswith("redkin: error:") and len(err.strip().splitlines()) == 1

"""Fuzzing the newer surfaces (issue 21): scene JSON, study TOML, ``simulate`` options, ``view --traj`` CSVs.

As :mod:`test_fuzz` does for the older commands (the same checks, :mod:`cli_contract`): inputs drawn from a grammar of each surface with
hostile values (NaN / inf / 1e308 / 5e-324, integers of 400 digits, strings and lists where a number
or a name belongs, deep nesting, unknown keys, byte-order marks, UTF-16 and Latin-1 files, truncated
text) must

* exit with status 0 or 2 (never a traceback, never status 1 = internal error),
* print exactly one line ``redkin: error: ...`` on stderr and nothing on stdout when it exits 2, and
  nothing at all on the C-level stderr (MuJoCo's warnings),
* create nothing when it fails,
* and, when accepted: a scene reads back equal from its own JSON, a simulation is finite, a
  trajectory given to the viewer has only finite samples.

The runs go through :func:`redkin.cli.run` in this process. They stay cheap: ``simulate`` runs
0.1 s of simulated time unless the drawn ``--duration`` says otherwise; ``study`` runs with
``--workers 0 --max-core-hours 1e-6`` (a few ms of estimated work at most, anything larger is
refused up front); the viewer is replaced by a recorder (no server starts); scene files are
checked through the API, a few through ``range``. ``--hypothesis-show-statistics`` shows how
many examples pass and how many are refused.
"""
from __future__ import annotations

import json
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from cli_contract import run_checked

def fuzz(examples):
    """A small example budget per surface (the whole suite stays within minutes); no deadline."""
    return settings(max_examples=examples, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


# -- values ------------------------------------------------------------------------------------------------------

HOSTILE = st.one_of(st.sampled_from([float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 5e-324, -0.0, 0,
                                     10 ** 400, -(10 ** 30), True, None, "", "0.1", "sphere", [], {}, [[[[[1]]]]]]),
                    st.floats(), st.integers(-10 ** 6, 10 ** 6), st.text(max_size=3))
GOODNUM = st.sampled_from([0.0, 0.05, 0.1, 0.3, -0.2, 1, 2, 0.5])


def _vec(n=3):
    return weighted(st.lists(GOODNUM, min_size=n, max_size=n),
                    st.one_of(st.lists(st.one_of(GOODNUM, HOSTILE), min_size=n - 1, max_size=n + 1), HOSTILE), 6)


def weighted(common, rare, one_in=4):
    """``rare`` one time in ``one_in``, else ``common`` (hypothesis' one_of draws its branches evenly)."""
    return st.integers(0, one_in - 1).flatmap(lambda k: rare if k == 0 else common)


def _maybe(v):
    return weighted(v, HOSTILE, 8)


def pick(good, bad):
    """One of ``good`` three times in four, else one of ``bad``."""
    return weighted(st.sampled_from(good), st.sampled_from(bad))


FIELDS = {"sphere": {"center": _vec(), "radius": GOODNUM},
          "capsule": {"p0": _vec(), "p1": _vec(), "radius": GOODNUM},
          "box": {"center": _vec(), "half_extents": _vec(), "rotation": st.sampled_from(
              [[[1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], [[1, 0], [0, 1]],
               [[2, 0, 0], [0, 1, 0], [0, 0, 1]]])},
          "plane": {"normal": st.one_of(_vec(), st.just([1e200, 0, 0]), st.just([1e-300, 0, 0])),
                    "offset": st.one_of(GOODNUM, st.just(-1e200), st.just(1e300))}}
MOTION = st.one_of(st.fixed_dictionaries({"type": st.just("linear"), "velocity": _vec()}),
                   st.fixed_dictionaries({"type": st.just("waypoints"), "times": st.lists(_maybe(GOODNUM), max_size=3),
                                          "offsets": st.lists(_vec(), max_size=3)}),
                   st.fixed_dictionaries({"type": HOSTILE}),
                   st.fixed_dictionaries({"type": st.just("linear"), "velocity": _vec(), "extra": GOODNUM}))


@st.composite
def obstacle(draw):
    kind = draw(weighted(st.sampled_from(sorted(FIELDS)), st.sampled_from(["cone", [1], {"a": 1}, None, 3]), 8))
    fields = FIELDS.get(kind, FIELDS["sphere"]) if isinstance(kind, str) else FIELDS["sphere"]
    d = {"type": kind}
    for name, values in fields.items():
        if draw(st.integers(0, 19)):                                 # sometimes missing
            d[name] = draw(_maybe(values))
    if kind != "plane" and draw(st.integers(0, 3)) == 0:
        d["motion"] = draw(MOTION)
    if draw(st.integers(0, 19)) == 0:
        d[draw(st.sampled_from(["colour", "margin", "Type"]))] = 1
    return d


DOC = weighted(st.fixed_dictionaries({"obstacles": st.lists(obstacle(), max_size=3)}),
               st.one_of(st.lists(obstacle(), max_size=2), HOSTILE,
                         st.fixed_dictionaries({"obstacles": st.lists(obstacle(), max_size=1), "margin": GOODNUM})), 6)


@st.composite
def scene_bytes(draw):
    """A scene file's bytes: JSON of a drawn document, sometimes with a BOM, another encoding, cut or nested deep."""
    text = json.dumps(draw(DOC))
    how = draw(weighted(st.just("utf-8"), st.sampled_from(["bom", "bom", "utf-16", "latin-1", "cut", "deep", "junk"]), 3))
    if how == "bom":
        return b"\xef\xbb\xbf" + text.encode()
    if how == "utf-16":
        return text.encode("utf-16")
    if how == "latin-1":
        return (text + " é").encode("latin-1")
    if how == "cut":
        return text.encode()[:draw(st.integers(0, max(0, len(text) - 1)))]
    if how == "deep":
        k = draw(st.sampled_from([10, 1000, 100_000]))
        return ("[" * k + "]" * k).encode()
    if how == "junk":
        return draw(st.binary(max_size=20))
    return text.encode()


# -- scene JSON ----------------------------------------------------------------------------------------------------

@fuzz(150)
@given(data=scene_bytes(), name=st.sampled_from(["s.json", "[x].json", "{y}.json", "é.json"]))
def test_scene_json_fuzz(data, name):
    """``Scene.from_json``: a Scene that reads back equal from its own JSON, or one ValueError line naming the file."""
    from redkin import Scene
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / name
        f.write_bytes(data)
        try:
            s = Scene.from_json(f)
            event("read")
        except ValueError as e:
            msg = str(e)
            assert str(f) in msg and "\n" not in msg and len(msg) < 400 + len(str(f)), msg
            return
        assert Scene.from_json(text=s.to_json()) == s
        assert s.work() >= 0 and len(s) <= 3


@fuzz(25)
@given(data=scene_bytes(), json_out=st.booleans())
def test_range_obstacles_fuzz(data, json_out):
    """``redkin range --obstacles F``: the exit contract on the same files."""
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "s.json").write_bytes(data)
        run_checked(["range", "0.45", "0", "0.35", "--obstacles", "s.json"] + (["--json"] if json_out else []), d)


# -- study TOML ----------------------------------------------------------------------------------------------------

TV = pick(["0.1", "0.2", "0.25"], ["1e-300", "0", "-1", "inf", "nan", '"x"', "true", "[0.1]", "1e308", "0.0004",
                                  "99999999999999999999"])
LO = pick(["[0.2, -0.3, 0.1]", "[0.3, -0.1, 0.2]"], ["[-1e308, -1e308, -1e308]", "[0, 0]", '"x"', "[nan, 0, 0]",
                                                    "[0.6, 0.3, 0.6]"])
HI = pick(["[0.6, 0.3, 0.6]", "[0.5, 0.1, 0.4]"], ["[1e308, 1e308, 1e308]", "[0.6, 0.3, 0.1]", "[0, 0, 0, 0]", "[inf, 0, 0]"])
LENGTHS = pick(["[0.3]", "[0.2, 0.3]", "0.3"], ["[]", '["a"]', "[-0.1]", "[0]", "[inf]", "[1e308]", "[[0.3]]", "true"])
REGIONS = [lambda lo, hi: f"lo = {lo}\nhi = {hi}\n"] * 12 + [lambda lo, hi: f"lo = {lo}\n",
           lambda lo, hi: f"points = [{lo}, {hi}]\n", lambda lo, hi: 'workspace = "lwa"\n',
           lambda lo, hi: 'workspace = "nofile.urdf"\n', lambda lo, hi: 'path = "eq43"\ndt = 0.5\n',
           lambda lo, hi: 'csv = "nofile.csv"\n', lambda lo, hi: f"lo = {lo}\nhi = {hi}\nfloor = 0.0\n",
           lambda lo, hi: f"lo = {lo}\nhi = {hi}\nbogus = 1\n"]


@st.composite
def study_toml(draw):
    parts = []
    if draw(st.integers(0, 19)):
        parts.append(f"resolution = {draw(TV)}")
    for key, values in (("chunk_size", pick(["100", "7"], ["0", "-1", "1e9", "99999999999999999999", '"x"'])),
                        ("dead_below", pick(["0.1"], ["-1", "nan", "1e308"])),
                        ("eps_samples", pick(["4"], ["0", "1e9", "5000"])), ("phi_samples", pick(["4"], ["0", "200"])),
                        ("margin", st.just("0.1"))):
        if draw(st.integers(0, 9 if key != "margin" else 39)) == 0:
            parts.append(f"{key} = {draw(values)}")
    if draw(st.integers(0, 19)):
        parts.append("[region]\n" + draw(st.sampled_from(REGIONS))(draw(LO), draw(HI)))
    if draw(st.integers(0, 19)):
        c = "[candidates]\n"
        if draw(st.integers(0, 3)):
            for k in ("l2", "l3", "l4") + (("l5",) if draw(st.integers(0, 4)) == 0 else ()):
                if draw(st.integers(0, 19)):
                    c += f"{k} = {draw(LENGTHS)}\n"
        else:
            c += "links = " + draw(st.sampled_from(["[[0.3, 0.3, 0.2]]", "[[0.3, 0.25, 0.15, 0.1]]", "[]", "[[0.3]]",
                                                    '[["a", 1, 2]]', "[[0.3, 0.3, 0.2], [0.3, 0.2]]"])) + "\n"
        for k, values in (("base_height", LENGTHS), ("limits", pick(['"lwa"', '"paper"'], ['"bogus"', "[[1, -1]]", "3"]))):
            if draw(st.integers(0, 2)) == 0:
                c += f"{k} = {draw(values)}\n"
        parts.append(c)
    text = "\n".join(parts)
    if draw(st.integers(0, 29)) == 0:
        text = text[:draw(st.integers(0, len(text)))] + draw(st.sampled_from(["[", "= =", '"', "\x00"]))
    return text


@fuzz(40)
@given(text=study_toml(), out=weighted(st.just("R"), st.sampled_from(["", ".", "afile", "foreign", "R/sub"]), 5),
       scheduler=weighted(st.none(), st.sampled_from(["garbage://", "tcp://", "inproc://x", "tcp://[::1"]), 8))
def test_study_toml_fuzz(text, out, scheduler):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "s.toml").write_text(text)
        (d / "afile").write_text("not a folder")
        (d / "foreign").mkdir()
        (d / "foreign" / "thesis.tex").write_text("precious")
        args = ["study", "s.toml", "--out", out, "--max-core-hours", "1e-6", "--json"]
        args += ["--workers", "0"] if scheduler is None else ["--scheduler", scheduler]
        run_checked(args, d)                                   # on success: no staging or temporary file left


# -- simulate options ----------------------------------------------------------------------------------------------

GAINS = pick(["400", "40", "0", "1e3", "100"], ["1e12", "1e308", "-1", "nan", "inf", "", "x", "1e-300"])
SIM = {"--controller": pick(["pd", "computed-torque"], ["lqr"]), "--kp": GAINS, "--kd": GAINS,
       "--rate": pick(["1000", "500", "100"], ["10", "1e6", "0", "-1", "nan", "inf", "1e-300", "x"]),
       "--dt": pick(["0.001", "0.002"], ["0.01", "0.1", "0", "-1", "nan", "inf", "1e-300", "1e308", "", "x"]),
       "--payload": pick(["0", "1", "0.5"], ["1e6", "1e308", "-1", "nan", "x"]),
       "--duration": pick(["0.05", "0.2"], ["1e-300", "1e308", "1e5", "0", "-1", "nan", "x"]),
       "--frames": pick(["1", "20"], ["0", "100000", "-1", "x"])}


@st.composite
def simulate_args(draw):
    args = ["simulate", draw(pick(["eq43", "eq44"], ["eq45", ""]))]
    for opt, values in SIM.items():
        if draw(st.integers(0, 2)) == 0:
            args += [opt, draw(values)]
    if "--duration" not in args:
        args += ["--duration", "0.1"]                            # short runs (the full 3 s: test_cli_simulate)
    args += draw(st.sampled_from([[], ["--json"], ["--json"], ["--gravity-comp"], ["--torque-limits"], ["--bogus"]]))
    return args


@fuzz(20)
@given(args=simulate_args())
def test_simulate_options_fuzz(capfd, args):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        code, out, err, c_err = run_checked(args, d, capfd=capfd)
        assert c_err == "", (args, c_err)
        if code == 0 and "--json" in args and "--help" not in args:
            rep = json.loads(out)
            assert all(v is not None for v in rep["peak_torque"]) and rep["error_max"] is not None, (args, rep)


# -- view --traj CSV -----------------------------------------------------------------------------------------------

CELL = ["0", "0.1", "-0.2", "0.3", "1", "nan", "NaN", "inf", "-inf", "1e308", "5e-324", "", "x", "1_0", "١", " 0.1"]


@st.composite
def traj_csv(draw):
    cols = draw(st.sampled_from([["t", "q1", "q2", "q3", "q4"], ["t [s]", "q1 [rad]", "q2 [rad]", "q3 [rad]", "q4 [rad]"],
                                 ["t", "q1", "q2", "q3", "q4", "ok"], ["t", "q1", "q2", "q3"], ["t [ms]", "q1", "q2", "q3",
                                                                                                "q4"],
                                 ["t", "q1 [deg]", "q2 [deg]", "q3 [deg]", "q4 [deg]"], ["x", "y"]]))
    n = draw(st.integers(0, 6))
    rows = []
    for i in range(n):
        row = [f"{i * 0.1:g}"] + [draw(st.sampled_from(["0", "0.1", "0.2", "-0.1"])) for _ in cols[1:]]
        if draw(st.integers(0, 3)) == 0:
            row[draw(st.integers(0, len(row) - 1))] = draw(st.sampled_from(CELL))
        if draw(st.integers(0, 9)) == 0:
            row = row[:-1] if draw(st.booleans()) else row + ["0"]
        rows.append(",".join(row))
    text = "\n".join([",".join(cols)] + rows) + "\n"
    how = draw(weighted(st.just("utf-8"), st.sampled_from(["bom", "utf-16", "crlf", "empty"]), 3))
    if how == "bom":
        return b"\xef\xbb\xbf" + text.encode()
    if how == "utf-16":
        return text.encode("utf-16")
    if how == "crlf":
        return text.replace("\n", "\r\n").encode()
    return b"" if how == "empty" else text.encode()


@pytest.fixture(scope="module")
def recorder():
    """The viewer replaced by a recorder: ``view`` runs to the point of serving, and the trajectory is kept."""
    import redkin.viz.viewer as V
    seen = []

    class Recorder:
        url = "http://127.0.0.1:0"

        def __init__(self, arm, traj=None, **kw):
            seen.append(traj)

        def wait(self):
            pass

        def stop(self):
            pass

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(V, "Viewer", Recorder)
        yield seen


@fuzz(60)
@given(data=traj_csv(), limits=st.sampled_from([[], ["--limits", "lwa"]]))
def test_view_traj_csv_fuzz(recorder, data, limits):
    import numpy as np
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "q.csv").write_bytes(data)
        recorder.clear()
        code, out, err, _ = run_checked(["view", "--traj", "q.csv", "--port", "1", *limits], d)
        if code == 0:
            (tr,) = recorder
            assert np.isfinite(tr.q).all() and np.isfinite(tr.t).all(), (data, tr.q)

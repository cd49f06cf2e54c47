"""Fuzzing the CLI in process (issue 8): random command lines with hostile values.

Every command line drawn from a grammar of the commands and options, with hostile
values ('', 'nan', 'inf', '1e308', '-0', huge and negative integers, unicode, missing
arguments, unknown options, files that do not exist / are folders / are binary / have
byte-order marks / are UTF-16 / hold an unbalanced quote, output folders that are
'', '.', a file, a foreign folder, a read-only place) must

* exit with status 0 or 2 (never a traceback, never status 1 = internal error),
* print exactly one line ``redkin: error: ...`` on stderr and nothing on stdout when it
  exits 2,
* print JSON without NaN or infinity when asked for JSON,
* create nothing (no file, no folder, no staging folder) when it fails, and leave
  no temporary or staging file behind when it succeeds.

The runs go through :func:`redkin.cli.run` (the console entry point) inside click's
``CliRunner.isolation``. The figures of ``track --out`` and the report's sections are
replaced by tiny ones so that the budget stays at a few seconds; the output-folder
machinery (staging, manifest, swap, atomic files) is the real one.
"""
from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from redkin._io import OutputDir
from cli_contract import run_checked

NUMBERS = ["0", "0.3", "-0.2", "1", "-1", "-0", "0.45", "45", "2.5", "", " ", "nan", "-nan", "NaN", "inf", "-inf",
           "Infinity", "1e308", "-1e308", "1e-320", "5e-324", "1e16", "1e20", "9" * 40, "0x10", "1_0", "1e", "--",
           "-", "é", "١٢", "∞", "1,5", "0.3.1"]
INTS = ["0", "1", "7", "-1", "-99999999999999999999", "99999999999999999999999999", str(2 ** 63), "1.5", "", "x"]
DTS = ["0.05", "0.1", "0.25", "0.5", "1", "1.5", "2", "5", "0", "-1", "-0", "nan", "inf", "1e308", "5e-324", "1e-9",
       "", "x"]
RATES = ["1", "0.5", "inf", "Inf", "100", "1e4", "1e300", "1e-300", "0", "-1", "nan", "", "x"]
BRANCHES = ["+1,+1", "-1,+1", "1,-1", "-1,-1", "1,0", "", "a,b", "1", "1,1,1", " +1 , -1 "]
PATHS = ["eq43", "eq44", "good.csv", "bom.csv", "binary.csv", "utf16.csv", "latin1.csv", "quote.csv", "long.csv",
         "empty.csv", "missing.csv", "folder", "afile", "", "ü.csv"]
OUTS = ["new", "new/deeper", "", ".", "..", "afile", "afile/sub", "folder", "foreign", "prev", "/proc/redkin-fuzz"]
PLOTS = ["x.png", "x.svg", "x.pdf", "", "x.txt", "folder", "afile", "nodir/x.png", "folder/x.png", "/proc/x.png"]
JUNK = ["--bogus", "-x", "--json=1", "extra", "--", "-h"]


def _files(d: Path):
    """The input files and folders every example starts from."""
    (d / "good.csv").write_text("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0.1,0.3\n")
    (d / "bom.csv").write_bytes(b"\xef\xbb\xbft,x,y,z\r\n0,0.4,0,0.3\r\n1,0.4,0.1,0.3\r\n")
    (d / "binary.csv").write_bytes(bytes(range(256)) * 4)
    (d / "utf16.csv").write_text("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0.1,0.3\n", encoding="utf-16")
    (d / "latin1.csv").write_bytes("t,x,y,z\n0,0.4,0,0.3\n1,0.4,0.1,0.3 # é\n".encode("latin-1"))
    (d / "quote.csv").write_text('t,x,y,z\n0,0.4,0,"0.3\n1,0.4,0.1,0.3\n')
    (d / "long.csv").write_text('t,x,y,z\n0,0.4,0,"0.3\n' + "1,0.4,0.1,0.3\n" * 12_000)
    (d / "empty.csv").write_text("")
    (d / "afile").write_text("not a folder")
    (d / "folder").mkdir()
    (d / "foreign").mkdir()
    (d / "foreign" / "thesis.tex").write_text("precious")
    with OutputDir(d / "prev", "redkin earlier", "0") as s:
        (s / "q.csv").write_text("t\n0\n")


def _opt(name, values):
    return st.one_of(st.just([]), st.sampled_from(values).map(lambda v: [name, v]))


_common = st.tuples(_opt("--unit", ["m", "cm", "mm", "km", ""]), st.sampled_from([[], ["--deg"]]),
                    _opt("--limits", ["paper", "lwa", "bogus"]), st.sampled_from([[], ["--json"]])
                    ).map(lambda t: sum(t, []))
GOOD = ["0", "0.3", "-0.2", "0.45", "-0", "1", "30", "0.1"]
_num = st.one_of(st.sampled_from(GOOD), st.sampled_from(GOOD), st.sampled_from(NUMBERS), st.text(max_size=4))


def _nums(n):
    """n numbers, sometimes one too few or too many."""
    return st.one_of(st.lists(_num, min_size=n, max_size=n), st.lists(_num, min_size=n, max_size=n),
                     st.lists(_num, min_size=n - 1, max_size=n + 1))


def _cmd(name, *parts):
    return st.tuples(*parts).map(lambda t: [name] + sum((p if isinstance(p, list) else [p] for p in t), []))


fk = _cmd("fk", _nums(4), _common)
ik = _cmd("ik", _nums(3), st.one_of(st.just([]), _num.map(lambda v: ["--eps", v]), _num.map(lambda v: ["--eps", v])),
          _opt("--q1", NUMBERS), _common)
range_ = _cmd("range", _nums(3), _opt("--q1", NUMBERS), _opt("--plot", PLOTS), _common)
track = _cmd("track", st.sampled_from(PATHS), _opt("--policy", ["constant", "mid-range", "manipulability", "limits",
                                                                 "random-per-sample", "bogus", ""]),
             _opt("--branch", BRANCHES), _opt("--dt", DTS), _opt("--eps", NUMBERS), _opt("--seed", INTS),
             _opt("--eps-rate", RATES), _opt("--out", OUTS), _common)
report = _cmd("report", _opt("--out", OUTS), _opt("--limits", ["paper", "lwa", "bogus"]),
              st.sampled_from([[], ["--quiet"]]))
argv = st.tuples(st.one_of(fk, ik, range_, track, report, st.sampled_from([["nosuch"], [], ["--version"]])),
                 st.lists(st.sampled_from(JUNK), max_size=1)).map(lambda t: t[0] + t[1])


@pytest.fixture(scope="module")
def tiny_figures():
    """Tiny figures for ``track --out`` and a one-figure report: the output machinery stays real."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    import redkin.report.build as build
    import redkin.viz.trajectory as vt
    from redkin.report.html import figure_html

    def tiny(*args, **kwargs):
        fig = Figure(figsize=(0.5, 0.5))
        FigureCanvasAgg(fig)
        return fig

    def section(arm, out, progress):
        progress("tiny")
        return "tiny", figure_html(tiny(), out, "tiny.png")

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(vt, "plot_path_3d", tiny)
        mp.setattr(vt, "plot_joints", tiny)
        mp.setattr(build, "SECTIONS", [section])
        yield


def _run(args, d, root):
    """:func:`cli_contract.run_checked`, exit 3 allowed (a written track with a violation); no track animations."""
    if args[:1] == ["track"] and "--out" in args:
        args = args + ["--no-animation"]
    return run_checked(args, d, root, codes=(0, 2, 3))


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])  # examples: the profile (100; "thorough": 1000)
@given(args=argv)
def test_cli_fuzz(tiny_figures, args):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp) / "w"
        d.mkdir()
        _files(d)
        _run(args, d, Path(tmp))


@pytest.mark.parametrize("args", [
    ["fk", "1e308", "1e308", "1e308", "1e308", "--json"],
    ["track", "eq43", "--eps-rate", "1e300", "--json"],
    ["track", "eq43", "--eps-rate", "1e-300", "--policy", "limits", "--json"],
    ["track", "bom.csv", "--dt", "0.5", "--json"],
    ["track", "long.csv"],
    ["track", "eq43", "--seed", "-1"],
    ["track", "eq43", "--out", "afile"],
    ["track", "eq43", "--out", ""],
    ["report", "--out", "afile"],
    ["report", "--out", "/proc/redkin-fuzz"],
    ["range", "0.4", "0", "0.3", "--plot", "nodir/x.png"],
    ["track", "eq43", "--dt", "5e-324"],
    ["track", "eq43", "--dt", "5"],
])
def test_fuzz_seeds(tiny_figures, tmp_path, args):
    """The defects issue 8 found, replayed through the same checks (status, one line, nothing created)."""
    d = tmp_path / "w"
    d.mkdir()
    _files(d)
    _run(args, d, tmp_path)

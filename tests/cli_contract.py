"""The CLI's exit contract, checked the same way by every fuzz test (tests/cli/test_fuzz*.py).

:func:`run_checked` runs one command line through :func:`redkin.cli.run` in a folder and checks
what every run must do: exit 0, 2 (or 3 where the caller allows it: a written ``track`` with a
violation flagged); never a traceback nor a Python warning; on 2 exactly one line
``redkin: error: ...`` on stderr, nothing on stdout and no file changed; on 3 one
``redkin: track: ...`` summary line; on 0 only ``redkin: warning: ...`` lines, no staging or
temporary file left, and JSON output (``--json``) without NaN or infinity.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import currently_in_test_context, event

from redkin.cli import run


def tree(d: Path) -> dict:
    """Every path below ``d`` with its size (-1 for a folder)."""
    return {str(p.relative_to(d)): (p.stat().st_size if p.is_file() else -1) for p in d.rglob("*")}


def run_in(args, d):
    """``(status, stdout, stderr)`` of ``redkin args`` run in the folder ``d``."""
    cwd = os.getcwd()
    os.chdir(d)
    try:
        with CliRunner().isolation() as (out, err, _):
            code = run(args)
        return code, out.getvalue().decode(), err.getvalue().decode()
    finally:
        os.chdir(cwd)


def check(args, code, out, err, before, after, c_err="", codes=(0, 2)):
    """The exit contract of one run (module docstring); ``before``/``after`` the :func:`tree` of the folder."""
    text = out + err
    if currently_in_test_context():
        event(f"exit {code}")                                      # --hypothesis-show-statistics: how many pass
    assert code in codes, (args, code, text)
    assert "Traceback" not in text and "Warning:" not in text and "WARNING" not in c_err, (args, text, c_err)
    if code == 2:
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("redkin: error: "), (args, err)
        assert out == "", (args, out)
        assert before == after, (args, "a failed run changed the files")
    elif code == 3:                                                # one summary line on stderr (redkin track)
        assert len(err.splitlines()) == 1 and err.startswith("redkin: track: "), (args, err)
    else:
        assert all(line.startswith("redkin: warning: ") for line in err.splitlines()), (args, err)
        left = [p for p in after if ".staging-" in p or ".tmp-" in p or p.endswith(".previous")]
        assert not left, (args, left)
        if "--json" in args and "--help" not in args and "-h" not in args and out.strip():
            json.loads(out, parse_constant=lambda c: pytest.fail(f"{args}: JSON holds {c}"))


def run_checked(args, d, root=None, codes=(0, 2), capfd=None):
    """Run ``args`` in ``d`` and :func:`check` it; ``root`` (default ``d``) is the folder whose files must stay
    unchanged on a failure; with pytest's ``capfd`` the C-level stderr must hold no warning.
    Returns ``(status, stdout, stderr, c_stderr)``."""
    root = d if root is None else root
    before = tree(root)
    if capfd is not None:
        capfd.readouterr()
    code, out, err = run_in(args, d)
    c_err = capfd.readouterr()[1] if capfd is not None else ""     # MuJoCo prints its warnings there
    check(args, code, out, err, before, tree(root), c_err, codes)
    return code, out, err, c_err

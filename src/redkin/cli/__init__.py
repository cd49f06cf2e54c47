"""The ``redkin`` command line (also ``python -m redkin``).

Conventions shared by every command:

* ``--unit cm|mm|m`` sets the length unit of inputs *and* outputs (default m);
  ``--deg`` makes angles degrees in and out (default rad).
* ``--limits paper|lwa`` picks the PowerCube preset (see :func:`redkin.powercube`).
* ``--json`` prints one JSON object with stable keys; its ``units`` key says
  which units the numbers are in.
* Bad input exits with status 2 and one line on stderr, ``redkin: error: ...``.
* ``--out DIR`` folders are written whole or not at all (:class:`redkin._io.OutputDir`:
  built in a hidden staging folder, a ``manifest.json`` with the files, their SHA-256, the
  command line and the version, then swapped in); single files (``--plot``) are written
  under a temporary name and renamed. A failed or interrupted run leaves the previous
  results as they were and creates nothing.
* Ctrl-C stops cleanly: exit status 130 and one line ``redkin: interrupted``.
* JSON output never holds NaN or infinity (``null`` where a value does not exist).

Exit status: 0 success, 2 bad input (anything the command line, an input file, the
output folder or the size of the work is to blame for: ValueError, OSError, MemoryError,
click's usage errors), 130 interrupted, 1 an internal error: any other exception is a bug
in redkin, reported as one line ``redkin: internal error: ...``; set ``REDKIN_DEBUG=1`` to
get its traceback. Numerical RuntimeWarnings are not printed (results are checked
instead: a non-finite result is an error); other warnings print as one line each,
``redkin: warning: ...``, after a successful run.

Each command is a module of this package that registers itself on ``main``
(``cli/<command>.py``); this module imports them and runs the group.

Numbers may be negative (``redkin fk 0 -1.2 0.5 0``).
"""
from __future__ import annotations

import os
import sys
import warnings

import click
import numpy as np

from . import cache, kinematics, play, report, simulate, study, track, view  # noqa: F401  (each registers its commands on main)
from .common import Interrupted, checkpoint, interrupts, main

__all__ = ["main", "run", "entry"]


def _one_line(msg) -> str:
    """``msg`` as one printable line: line breaks escaped, unencodable characters backslash-escaped."""
    msg = str(msg)
    for ch in ("\r\n", "\n", "\r", "\v", "\f", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"):
        msg = msg.replace(ch, repr(ch)[1:-1])
    return msg.encode("utf-8", "backslashreplace").decode("utf-8")


def _error(msg):
    click.echo(f"redkin: error: {_one_line(msg)}", err=True)
    return 2


def run(argv=None):
    """Run the CLI; returns the exit status (see the module docstring).

    Bad input exits 2 with one line ``redkin: error: ...`` on stderr; Ctrl-C exits 130
    with ``redkin: interrupted``; any other exception is a bug: one line
    ``redkin: internal error: ...`` and status 1 (``REDKIN_DEBUG=1``: the traceback).
    """
    args = sys.argv[1:] if argv is None else list(argv)
    with warnings.catch_warnings(record=True) as caught, np.errstate(all="ignore"), interrupts():
        warnings.simplefilter("always")
        warnings.simplefilter("ignore", RuntimeWarning)          # numerical noise: results are checked instead
        try:
            rv = main.main(args=args, prog_name="redkin", standalone_mode=False, obj={"argv": args})
            checkpoint()
        except click.exceptions.Exit as e:
            return e.exit_code
        except (Interrupted, KeyboardInterrupt):
            click.echo("redkin: interrupted", err=True)
            return 130
        except click.Abort as e:
            if isinstance(e.__context__, KeyboardInterrupt):
                click.echo("redkin: interrupted", err=True)
                return 130
            click.echo("redkin: aborted", err=True)
            return 1
        except click.ClickException as e:
            return _error(e.format_message())
        except ValueError as e:
            return _error(e)
        except OSError as e:
            where = f": {e.filename}" if e.filename else ""
            return _error(f"{e.strerror or e}{where}")
        except MemoryError:
            return _error("out of memory: choose a larger --dt or a shorter path")
        except Exception as e:                                   # a bug: visible, distinct status, one line
            if os.environ.get("REDKIN_DEBUG"):
                raise
            click.echo(f"redkin: internal error: {type(e).__name__}: {_one_line(e)} (a bug in redkin; "
                       f"REDKIN_DEBUG=1 shows the traceback)", err=True)
            return 1
    seen = set()
    for w in caught:
        text = _one_line(w.message)
        if issubclass(w.category, UserWarning) and text not in seen:
            seen.add(text)
            click.echo(f"redkin: warning: {text}", err=True)
    return rv if isinstance(rv, int) else 0


def entry():
    """Console-script entry point."""
    code = run()
    if code == 130:
        # A KeyboardInterrupt that once left an exec() of a string (some libraries run code that way)
        # makes CPython kill itself with SIGINT at exit even though it was handled; exit 130 as stated.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    sys.exit(code)

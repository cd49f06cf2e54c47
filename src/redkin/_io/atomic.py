"""Outputs that are never half-written: atomic files and whole-run output folders.

* :func:`atomic_file` writes a file under a temporary name in the same folder and
  renames it into place after it is flushed to disk. Readers see the old file or the
  new one, never a truncated file. If the writer fails, the temporary file is removed
  and the old file is left as it was.
* :class:`OutputDir` builds a run's files in a staging folder beside the target
  folder. It writes a manifest (``manifest.json``: files, sizes, SHA-256, command,
  redkin version, time), then swaps the staging folder into place. A run's files
  appear together or not at all, and a folder never mixes two runs. An interrupted
  or failed run (Ctrl-C included) deletes its staging folder and leaves the previous
  results intact. The swap is two renames: ``out`` to ``out.previous``, then staging to
  ``out``. If the process dies between the two, :meth:`OutputDir.__enter__` of the
  next run puts ``out.previous`` back first.

A folder that exists, is not empty and has no redkin manifest is refused. redkin
never moves or overwrites files it did not write.
"""
from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import shutil
import time
from pathlib import Path

__all__ = ["atomic_file", "write_text", "OutputDir", "MANIFEST"]

#: The name of the manifest file of an output folder.
MANIFEST = "manifest.json"


@contextlib.contextmanager
def atomic_file(path, mode="w", **open_kwargs):
    """Open ``path`` for writing under a temporary name; rename it into place when the block succeeds.

    Parameters
    ----------
    path : str or os.PathLike
        The final file name. Its folder must exist.
    mode : str
        ``"w"`` (text, pass ``encoding``/``newline`` in ``open_kwargs``) or ``"wb"``.

    Yields
    ------
    file object
        Write to it. On success it is flushed, fsync'ed and renamed to ``path``.
        On any exception (KeyboardInterrupt included) the temporary file is removed and
        ``path`` is untouched.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_file(d / "a.txt") as fh:
    ...     _ = fh.write("hello")
    >>> (d / "a.txt").read_text(), sorted(p.name for p in d.iterdir())
    ('hello', ['a.txt'])
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    path = Path(path)
    if str(path) in ("", "."):
        raise ValueError("the output file name is empty")
    if path.is_dir():
        raise ValueError(f"{path} is a folder, not a file name")
    # the temporary name keeps the suffix, so that writers that pick the format by the file name
    # (Matplotlib, Pillow, ffmpeg) can be given ``fh.name``
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    if mode == "w":
        open_kwargs.setdefault("encoding", "utf-8")
    try:
        fh = open(tmp, mode, **open_kwargs)
    except OSError as e:                                  # name the file the caller asked for
        raise type(e)(e.errno, e.strerror, str(path)) from None
    try:
        yield fh
        fh.flush()
        os.fsync(fh.fileno())
        fh.close()
        os.replace(tmp, path)
    except BaseException:
        fh.close()
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def write_text(file, text, newline=None):
    """Write ``text`` to ``file``: an open text file (written as is) or a path (atomically, :func:`atomic_file`).

    Examples
    --------
    >>> import io
    >>> f = io.StringIO(); write_text(f, "a,b"); f.getvalue()
    'a,b'
    """
    if hasattr(file, "write"):
        file.write(text)
        return
    with atomic_file(file, "w", newline=newline) as fh:
        fh.write(text)


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


class OutputDir:
    """A whole-run output folder: build in a staging folder, then swap it in with a manifest.

    Parameters
    ----------
    out : str or os.PathLike
        The folder the run's files end up in. It must be new, empty, or a previous
        redkin output folder (one with a ``manifest.json``). Its parent folders are
        created if missing, and removed again (if still empty) when the run fails.
        A folder that is not writable, or a path through a file, is refused
        (``PermissionError`` / ``ValueError``) before anything is written.
    command : str
        The command that made the run, recorded in the manifest.
    version : str
        The redkin version, recorded in the manifest.

    Notes
    -----
    Use it as a context manager. ``with OutputDir(out, cmd, ver) as d:`` yields the
    staging folder (a :class:`pathlib.Path`). Write every file of the run into it. When the
    block ends normally the manifest is written and the folder is swapped in as ``out``.
    ``final(name)`` gives the path a file will have after the swap.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> with OutputDir(root / "run", "redkin demo", "0.0") as d:
    ...     _ = (d / "x.txt").write_text("1")
    >>> sorted(p.name for p in (root / "run").iterdir())
    ['manifest.json', 'x.txt']
    """

    def __init__(self, out, command: str, version: str):
        if out is None or str(out).strip() == "":
            raise ValueError("the output folder name is empty")
        self.out = Path(out).resolve()
        cwd = Path.cwd().resolve()
        if self.out == cwd or self.out in cwd.parents:
            raise ValueError(f"the output folder {out!r} is the current folder or holds it; give a new folder name")
        self.command = command
        self.version = version
        self.stage: Path | None = None
        #: More entries for the manifest (JSON-ready), e.g. a trajectory's constraint check.
        self.record: dict[str, object] = {}
        self._previous = self.out.with_name(self.out.name + ".previous")

    def final(self, name) -> Path:
        """The path that file ``name`` of the run will have after the swap."""
        return self.out / name

    def _check(self):
        if self._previous.exists() and not self.out.exists():
            os.replace(self._previous, self.out)          # a swap interrupted between its two renames
        for up in self.out.parents:                       # the nearest folder that exists must be a writable folder
            if up.exists():
                if not up.is_dir():
                    raise ValueError(f"{up} is a file, not a folder; give another output folder than {self.out}")
                if not os.access(up, os.W_OK | os.X_OK):
                    raise PermissionError(errno.EACCES, "the folder is not writable", str(up))
                break
        if self.out.exists():
            if not self.out.is_dir():
                raise ValueError(f"{self.out} exists and is a file; give a folder name")
            if not os.access(self.out, os.W_OK | os.X_OK):
                raise PermissionError(errno.EACCES, "the output folder is not writable", str(self.out))
            entries = list(self.out.iterdir())
            if entries and not (self.out / MANIFEST).is_file():
                raise ValueError(f"{self.out} is a non-empty folder that redkin did not write (no {MANIFEST}); "
                                 f"choose a new or empty folder")

    def _clean_stale(self, parent):
        """Remove staging folders of this output left by processes that no longer run (killed hard)."""
        for p in parent.glob(f".{self.out.name}.staging-*"):
            try:
                pid = int(p.name.rsplit("-", 1)[1])
                if pid == os.getpid():
                    continue
                os.kill(pid, 0)
            except ProcessLookupError:
                shutil.rmtree(p, ignore_errors=True)
            except (ValueError, OSError):
                continue

    def __enter__(self) -> Path:
        self._check()
        parent = self.out.parent
        self._made = [p for p in [parent, *parent.parents] if not p.exists()][::-1]   # created here, outermost first
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self._clean_stale(parent)
            self.stage = parent / f".{self.out.name}.staging-{os.getpid()}"
            if self.stage.exists():
                shutil.rmtree(self.stage)
            self.stage.mkdir()
        except OSError as e:                              # name the folder the caller asked for
            self._remove_made()
            raise type(e)(e.errno, e.strerror, str(self.out)) from None
        except BaseException:
            self._remove_made()
            raise
        return self.stage

    def _remove_made(self):
        """Remove the parent folders this run created, if they are still empty (a failed run leaves nothing)."""
        for p in reversed(getattr(self, "_made", [])):
            with contextlib.suppress(OSError):
                p.rmdir()

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            shutil.rmtree(self.stage, ignore_errors=True)
            self._remove_made()
            return False
        try:
            files = sorted(p for p in self.stage.rglob("*") if p.is_file())
            manifest = {
                "command": self.command, "version": self.version,
                "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                "files": [{"name": str(p.relative_to(self.stage)), "bytes": p.stat().st_size, "sha256": _sha256(p)}
                          for p in files],
                **self.record,
            }
            with atomic_file(self.stage / MANIFEST) as fh:
                json.dump(manifest, fh, indent=1)
            if self.out.exists():
                if self._previous.exists():
                    shutil.rmtree(self._previous)
                os.replace(self.out, self._previous)
                os.replace(self.stage, self.out)
                shutil.rmtree(self._previous, ignore_errors=True)
            else:
                os.replace(self.stage, self.out)
        except BaseException:
            if self._previous.exists() and not self.out.exists():
                os.replace(self._previous, self.out)      # interrupted between the two renames: put it back
            shutil.rmtree(self.stage, ignore_errors=True)
            self._remove_made()
            raise
        return False

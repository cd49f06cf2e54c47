"""The resumable store of a design study: one small JSON file per finished candidate.

Each candidate's row is written, atomically (:func:`redkin._io.atomic_file`), the moment
its last chunk is merged, under a key that hashes everything its numbers depend on (the
region, the resolution, the statistics' parameters and version, the arm's geometry and
limits; not the chunk size, which the exact merge makes irrelevant). A rerun of the same
study reads the finished rows back and computes only the rest; a changed study computes
afresh. A file is never half-written, so an interrupted run leaves only whole rows.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from typing import Mapping, Sequence
from pathlib import Path

from .._io import atomic_file

__all__ = ["ResultStore", "study_key", "STATS_VERSION"]

#: Version of the statistics' definitions; part of every key, bumped when a definition changes.
STATS_VERSION = 2
#: The largest store file read (bytes); a row is about 1 kB.
MAX_ROW_BYTES = 1 << 20


def _real(v):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:                             # an integer beyond the float range
        return False


def _ready(obj):
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_ready(v) for v in obj]
    return obj


def study_key(spec: dict) -> str:
    """A short SHA-256 of the canonical JSON of ``spec`` (floats by repr: exact).

    Examples
    --------
    >>> study_key({"a": 0.1}) == study_key({"a": 0.1}), study_key({"a": 0.1}) == study_key({"a": 0.2})
    (True, False)
    """
    text = json.dumps(_ready(spec), sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


class ResultStore:
    """A folder of finished candidates' rows, ``<folder>/<key>.json``; created when first written.

    Examples
    --------
    >>> import tempfile
    >>> s = ResultStore(tempfile.mkdtemp())
    >>> s.put("k1", {"name": "a", "reachable": 0.5, "min_measure": float("nan")})
    >>> s.get("k1")["reachable"], s.get("k1")["min_measure"], s.get("nope")
    (0.5, nan, None)
    """

    def __init__(self, folder: str | os.PathLike):
        self.folder = Path(folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise ValueError(f"the study store {self.folder} is a file, not a folder")

    def _path(self, key):
        return self.folder / f"{key}.json"

    def get(self, key: str, numbers: Sequence[str] = (), texts: Sequence[str] = ()) -> dict | None:
        """The stored row of ``key`` (NaN where it was null), or None if not finished.

        A row that is not whole is taken as not finished (None: computed again and rewritten):
        a file that is unreadable, over :data:`MAX_ROW_BYTES`, not JSON, for another key, or whose row
        lacks one of the columns ``numbers`` (each a real number or null) or ``texts`` (each a string).
        """
        p = self._path(key)
        if not p.is_file():
            return None
        try:
            with open(p, "rb") as fh:
                data = fh.read(MAX_ROW_BYTES + 1)
            if len(data) > MAX_ROW_BYTES:
                return None
            rec = json.loads(data.decode("utf-8"))
        except (OSError, ValueError, RecursionError):
            return None                                   # unreadable: computed again and rewritten
        if not isinstance(rec, dict) or rec.get("key") != key or not isinstance(rec.get("row"), dict):
            return None
        row = rec["row"]
        if not all(k in row and (row[k] is None or _real(row[k])) for k in numbers) or \
                not all(isinstance(row.get(k), str) for k in texts):
            return None
        return {k: (math.nan if v is None else v) for k, v in row.items()}

    def put(self, key: str, row: Mapping) -> None:
        """Write ``row`` (a flat dict) as the finished result of ``key``, atomically."""
        self.folder.mkdir(parents=True, exist_ok=True)
        with atomic_file(self._path(key)) as fh:
            json.dump({"key": key, "row": _ready(row)}, fh, indent=1, allow_nan=False)

    def keys(self) -> list:
        """The keys of the finished candidates."""
        return sorted(p.stem for p in self.folder.glob("*.json")) if self.folder.is_dir() else []

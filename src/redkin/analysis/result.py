"""The result of a design study: one row per candidate, a sortable table, CSV/Parquet, the Pareto set."""
from __future__ import annotations

import csv
import math

from .._io import atomic_file
from .statistics import COLUMNS

__all__ = ["StudyResult", "SENSE"]

#: Whether more is better (+1) or less (-1) for each statistic (the Pareto set's sense).
SENSE = {"reachable": +1, "mean_measure": +1, "min_measure": +1, "min_manipulability": +1,
         "dead_share": -1, "dead_volume": -1}


def _same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


class StudyResult:
    """Rows of a finished study, in the order of the candidates.

    Each row holds ``name``, ``base_height`` and the links ``l2``, ``l3``, ... (m), then the
    statistics of :data:`redkin.analysis.statistics.COLUMNS`.
    """

    def __init__(self, rows, header=None):
        self._rows = tuple(dict(r) for r in rows)
        self.header = tuple(header) if header is not None else (tuple(self._rows[0]) if self._rows else ())

    def __len__(self):
        return len(self._rows)

    def __eq__(self, other):
        """Equal rows (NaN equal to NaN): the same numbers bit for bit."""
        if not isinstance(other, StudyResult):
            return NotImplemented
        return len(self) == len(other) and all(
            r.keys() == s.keys() and all(_same(r[k], s[k]) for k in r) for r, s in zip(self._rows, other._rows))

    __hash__ = None

    def units(self) -> dict:
        """The unit of each column ("" for counts and names)."""
        out = {k: ("m" if k == "base_height" or (k[:1] == "l" and k[1:].isdigit()) else "") for k in self.header}
        out.update({k: v for k, v in COLUMNS.items() if k in out})
        return out

    def table(self, sort=None, descending=True) -> list:
        """The rows as a list of dicts (copies); ``sort`` a column to sort by (NaN last)."""
        rows = [dict(r) for r in self._rows]
        if sort is None:
            return rows
        if sort not in self.header:
            raise ValueError(f"sort must be one of {', '.join(self.header)}, got {sort!r}")

        def missing(r):
            return isinstance(r[sort], float) and math.isnan(r[sort])
        good = sorted((r for r in rows if not missing(r)), key=lambda r: r[sort], reverse=descending)
        return good + [r for r in rows if missing(r)]

    def column(self, name) -> list:
        if name not in self.header:
            raise ValueError(f"no column {name!r}; columns: {', '.join(self.header)}")
        return [r[name] for r in self._rows]

    def _labels(self):
        u = self.units()
        return [f"{k} ({u[k]})" if u.get(k) else k for k in self.header]

    def to_csv(self, path, sort=None):
        """Write the table as CSV (header with units; floats in full precision), atomically; returns ``path``."""
        with atomic_file(path, newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self._labels())
            for r in self.table(sort):
                w.writerow([repr(v) if isinstance(v, float) else v for v in (r[k] for k in self.header)])
        return path

    def to_parquet(self, path):
        """Write the table as Parquet (needs pyarrow), atomically; returns ``path``."""
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise ImportError("to_parquet needs pyarrow (pip install pyarrow); to_csv needs nothing extra") from None
        cols = {lab: [r[k] for r in self._rows] for lab, k in zip(self._labels(), self.header)}
        with atomic_file(path, "wb") as fh:
            pq.write_table(pa.table(cols), fh)
        return path

    def pareto(self, objectives=("reachable", "mean_measure")) -> list:
        """The rows no other row beats on every objective (each in its :data:`SENSE`), best first.

        A row is dominated if another is at least as good on every objective and better on
        one. Rows with a NaN objective are left out.
        """
        obj = tuple(objectives)
        bad = [o for o in obj if o not in SENSE]
        if not obj or bad:
            raise ValueError(f"objectives must be among {', '.join(SENSE)}, got {list(objectives)!r}")
        pts = [(r, tuple(SENSE[o] * r[o] for o in obj)) for r in self._rows
               if not any(math.isnan(r[o]) for o in obj)]
        front = [r for r, v in pts
                 if not any(all(a >= b for a, b in zip(u, v)) and u != v for _, u in pts)]
        return sorted((dict(r) for r in front), key=lambda r: tuple(-SENSE[o] * r[o] for o in obj))

    def __repr__(self):
        return f"StudyResult({len(self)} candidates, columns {', '.join(self.header)})"

"""The result of a design study: one row per candidate, a sortable table, CSV/Parquet, the Pareto set."""
from __future__ import annotations

import csv
import math
import os
from typing import Iterable, Mapping, Sequence

from .._io import atomic_file
from .statistics import COLUMNS

__all__ = ["StudyResult", "SENSE"]

#: Whether more is better (+1) or less (-1) for each statistic (the Pareto set's sense).
SENSE = {"reachable": +1, "mean_measure": +1, "min_measure": +1, "mean_share": +1, "min_share": +1,
         "min_manipulability": +1, "dead_share": -1, "dead_volume": -1}
#: The columns in rad^(n-2): not comparable between candidates of different link counts n.
MEASURES = ("mean_measure", "min_measure")


def _same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


class StudyResult:
    """Rows of a finished study, in the order of the candidates.

    Each row holds ``name``, ``n_links`` (n), ``base_height`` and the links ``l2``, ``l3``, ...
    (m; NaN beyond a candidate's own n), then the statistics of
    :data:`redkin.analysis.statistics.COLUMNS`.

    The measure columns are in rad^(n-2): comparable only between candidates of the same n.
    A study of one link count ranks by ``mean_measure``; a study mixing link counts ranks by
    the normalised ``mean_share`` (:attr:`rank_column`, :attr:`default_objectives`), and
    sorting or a Pareto set on a measure column is refused there.
    """

    def __init__(self, rows: Iterable[Mapping], header: Mapping | None = None):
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

    __hash__ = None  # type: ignore[assignment]

    @property
    def link_counts(self) -> tuple:
        """The link counts n of the candidates, sorted (3 for rows without ``n_links``)."""
        return tuple(sorted({int(r.get("n_links", 3)) for r in self._rows}))

    @property
    def mixed(self) -> bool:
        """True if the candidates have different link counts (measures in different units)."""
        return len(self.link_counts) > 1

    def measure_unit(self) -> str:
        """The unit of the measure columns: ``"rad"`` (n = 3), ``"rad^2"`` (n = 4) ..., ``"rad^(n-2)"`` if mixed."""
        if self.mixed:
            return "rad^(n-2)"
        k = self.link_counts[0] - 2 if self._rows else 1
        return "rad" if k == 1 else ("1" if k == 0 else f"rad^{k}")

    @property
    def rank_column(self) -> str:
        """The column this result ranks by: ``mean_measure`` for one link count, ``mean_share`` if mixed."""
        return "mean_share" if self.mixed else "mean_measure"

    @property
    def default_objectives(self) -> tuple:
        """The Pareto objectives of :meth:`pareto` by default: ``("reachable", rank_column)``."""
        return ("reachable", self.rank_column)

    def _comparable(self, cols, what):
        bad = [c for c in cols if c in MEASURES]
        if bad and self.mixed:
            raise ValueError(f"{what} {', '.join(bad)} is in rad^(n-2) and the candidates have "
                             f"{', '.join(map(str, self.link_counts))} links: not comparable; use "
                             f"{', '.join(c.replace('measure', 'share') for c in bad)} (the normalised share)")

    def units(self) -> dict:
        """The unit of each column ("" for counts and names)."""
        out = {k: ("m" if k == "base_height" or (k[:1] == "l" and k[1:].isdigit()) else "") for k in self.header}
        out.update({k: v for k, v in COLUMNS.items() if k in out})
        out.update({k: self.measure_unit() for k in MEASURES if k in out})
        return out

    def table(self, sort: str | None = None, descending: bool = True) -> list:
        """The rows as a list of dicts (copies); ``sort`` a column to sort by (NaN last), ``"rank"`` :attr:`rank_column`.

        Sorting a study of mixed link counts by a measure column (rad^(n-2)) is refused.
        """
        rows = [dict(r) for r in self._rows]
        if sort is None:
            return rows
        if sort == "rank":
            sort = self.rank_column
        if sort not in self.header:
            raise ValueError(f"sort must be one of {', '.join(self.header)}, got {sort!r}")
        self._comparable([sort], "sort column")

        def missing(r):
            return isinstance(r[sort], float) and math.isnan(r[sort])
        good = sorted((r for r in rows if not missing(r)), key=lambda r: r[sort], reverse=descending)
        return good + [r for r in rows if missing(r)]

    def column(self, name: str) -> list:
        if name not in self.header:
            raise ValueError(f"no column {name!r}; columns: {', '.join(self.header)}")
        return [r.get(name, math.nan) for r in self._rows]

    def _labels(self):
        u = self.units()
        return [f"{k} ({u[k]})" if u.get(k) else k for k in self.header]

    def to_csv(self, path: str | os.PathLike, sort: str | None = None) -> str | os.PathLike:
        """Write the table as CSV (header with units; floats in full precision), atomically; returns ``path``."""
        with atomic_file(path, newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self._labels())
            for r in self.table(sort):
                w.writerow([repr(v) if isinstance(v, float) else v for v in (r.get(k, math.nan) for k in self.header)])
        return path

    def to_parquet(self, path: str | os.PathLike) -> str | os.PathLike:
        """Write the table as Parquet (needs pyarrow), atomically; returns ``path``."""
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise ImportError("to_parquet needs pyarrow (pip install pyarrow); to_csv needs nothing extra") from None
        cols = {lab: [r.get(k, math.nan) for r in self._rows] for lab, k in zip(self._labels(), self.header)}
        with atomic_file(path, "wb") as fh:
            pq.write_table(pa.table(cols), fh)
        return path

    def pareto(self, objectives: Sequence[str] | None = None) -> list:
        """The rows no other row beats on every objective (each in its :data:`SENSE`), best first.

        ``objectives`` default :attr:`default_objectives`: ``("reachable", "mean_measure")``
        for one link count, ``("reachable", "mean_share")`` for mixed link counts (a measure
        objective is refused there). A row is dominated if another is at least as good on
        every objective and better on one. Rows with a NaN objective are left out.
        """
        obj = self.default_objectives if objectives is None else tuple(objectives)
        bad = [o for o in obj if o not in SENSE]
        if not obj or bad:
            raise ValueError(f"objectives must be among {', '.join(SENSE)}, got {list(obj)!r}")
        self._comparable(obj, "objective")
        pts = [(r, tuple(SENSE[o] * r[o] for o in obj)) for r in self._rows
               if not any(math.isnan(r[o]) for o in obj)]
        front = [r for r, v in pts
                 if not any(all(a >= b for a, b in zip(u, v)) and u != v for _, u in pts)]
        return sorted((dict(r) for r in front), key=lambda r: tuple(-SENSE[o] * r[o] for o in obj))

    def __repr__(self):
        return f"StudyResult({len(self)} candidates, columns {', '.join(self.header)})"

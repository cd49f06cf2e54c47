"""Task regions of a design study: a box of targets, a cloud of points, the points of a path, an arm's workspace.

A region turns into targets (end points, m) without ever holding them all: a study
asks it for the number of targets at a resolution and for the targets of a flat index
range ``[start, stop)``, so that a chunk of a 10^9-target box is built where it is
evaluated (on a Dask worker) from a few numbers. The interface, which any region can
implement (:class:`Box`, :class:`Points`, :class:`Workspace` do):

* ``count(resolution) -> int``: the number of targets;
* ``targets(resolution, start, stop) -> ndarray (stop - start, 3)``: those targets, in
  a fixed order, the same bits on every machine;
* ``cell_volume(resolution) -> float or None``: the volume (m^3) each target stands
  for, None where targets are not cells of a volume (points, a path);
* ``part(start, stop) -> (region, start, stop)``: what a task needs to build those
  targets (a box ships itself; a point cloud ships only its slice);
* ``spec() -> dict``: a JSON-ready description that identifies the targets (it keys the
  resumable store).
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._numeric import as_points, as_real
from ..models.arm import ArmModel
from .candidates import arm_spec

if TYPE_CHECKING:
    from ..planning import Path

__all__ = ["Box", "Points", "Workspace", "Cells", "path_points", "check_region", "MAX_TARGETS", "MAX_WORKSPACE_CELLS"]

#: The most targets of a region: 2^53, where the flat target index and its float arithmetic stay exact.
MAX_TARGETS = 1 << 53
#: The most cells of the box a :class:`Workspace` scans (once, in this process, about 4 us a cell): 2^25, some
#: two minutes of one core.
MAX_WORKSPACE_CELLS = 1 << 25


def _vec3(v, name):
    a = np.array(as_real(v, name), dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must be three coordinates (m), got shape {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return a


def _resolution(resolution):
    if resolution is None:
        raise ValueError("resolution (m) is required for a Box region")
    r = as_real(resolution, "resolution")
    if r.ndim or not (math.isfinite(float(r)) and float(r) > 0):
        raise ValueError(f"resolution must be one positive length (m), got {resolution!r}")
    return float(r)


@dataclass(frozen=True, eq=False)
class Box:
    """An axis-aligned box of targets (m), base frame, cut into cells of side at most ``resolution``.

    Along each axis the box ``[lo, hi]`` is cut into ``n = max(1, ceil((hi - lo) / resolution))``
    equal cells; the targets are the cell centres, ``lo + (k + 1/2) (hi - lo) / n``, in C
    order (x slowest). Each target stands for its cell: ``cell_volume`` times the number of
    targets is the box's volume.

    Examples
    --------
    >>> b = Box(lo=(0, 0, 0), hi=(0.2, 0.1, 0.1))
    >>> b.shape(0.05), b.count(0.05), round(b.cell_volume(0.05), 9)
    ((4, 2, 2), 16, 0.000125)
    >>> b.targets(0.05, 0, 2).round(12).tolist()
    [[0.025, 0.025, 0.025], [0.025, 0.025, 0.075]]
    """

    lo: tuple
    hi: tuple

    def __post_init__(self):
        lo, hi = _vec3(self.lo, "lo"), _vec3(self.hi, "hi")
        if np.any(lo > hi):
            raise ValueError(f"Box needs lo <= hi on every axis, got lo={lo.tolist()}, hi={hi.tolist()}")
        with np.errstate(over="ignore"):
            if not np.isfinite(hi - lo).all():
                raise ValueError(f"Box sides hi - lo must be finite lengths (m), got lo={lo.tolist()}, hi={hi.tolist()}")
        object.__setattr__(self, "lo", tuple(lo.tolist()))
        object.__setattr__(self, "hi", tuple(hi.tolist()))

    def __eq__(self, other):
        return isinstance(other, Box) and (self.lo, self.hi) == (other.lo, other.hi)

    def __hash__(self):
        return hash((Box, self.lo, self.hi))

    def shape(self, resolution: float) -> tuple:
        """Cells per axis ``(nx, ny, nz)`` at ``resolution`` (m)."""
        r = _resolution(resolution)
        cuts = [(h - l) / r for l, h in zip(self.lo, self.hi)]
        if not all(c < MAX_TARGETS for c in cuts) or math.prod(max(1.0, c) for c in cuts) >= MAX_TARGETS:
            raise ValueError(f"resolution {r:g} m cuts the box into about {math.prod(max(1.0, c) for c in cuts):.3g} "
                             f"targets, more than 2^53: choose a coarser resolution")
        return tuple(max(1, math.ceil(c - 1e-9)) for c in cuts)

    def count(self, resolution: float) -> int:
        """The number of targets at ``resolution`` (m)."""
        return math.prod(self.shape(resolution))

    def cell_volume(self, resolution: float) -> float:
        """The volume (m^3) of one cell (0 for a flat box)."""
        return math.prod((h - l) / n for l, h, n in zip(self.lo, self.hi, self.shape(resolution)))

    def targets(self, resolution: float, start: int, stop: int) -> np.ndarray:
        """Targets ``start`` to ``stop - 1`` in C order, (stop - start, 3) (m)."""
        nx, ny, nz = self.shape(resolution)
        idx = np.arange(start, stop, dtype=np.int64)
        ijk = np.stack([idx // (ny * nz), (idx // nz) % ny, idx % nz], axis=-1)
        lo, hi = np.array(self.lo), np.array(self.hi)
        return lo + (ijk + 0.5) * ((hi - lo) / np.array([nx, ny, nz]))

    def part(self, start: int, stop: int) -> tuple[Box, int, int]:
        """A box builds any chunk from its corners: it ships itself."""
        return self, start, stop

    def spec(self) -> dict:
        return {"type": "box", "lo": list(self.lo), "hi": list(self.hi)}


@dataclass(frozen=True, eq=False)
class Points:
    """A cloud of targets (m), (N, 3): the resolution does not apply, each point is one target.

    Examples
    --------
    >>> pts = Points([[0.4, 0, 0.3], [0.5, 0, 0.3]])
    >>> pts.count(None), pts.cell_volume(None) is None
    (2, True)
    """

    points: np.ndarray
    name: str = "points"

    def __post_init__(self):
        p = np.array(as_points(self.points, "points"), dtype=float).reshape(-1, 3)
        if not np.isfinite(p).all():
            raise ValueError("points must be finite")
        if p.shape[0] == 0:
            raise ValueError("points must hold at least one target")
        p.setflags(write=False)
        object.__setattr__(self, "points", p)
        object.__setattr__(self, "name", str(self.name))

    def __eq__(self, other):
        return isinstance(other, Points) and np.array_equal(self.points, other.points)

    def __hash__(self):
        return hash((Points, self.points.tobytes()))

    def count(self, resolution: float | None = None) -> int:
        return int(self.points.shape[0])

    def cell_volume(self, resolution: float | None = None) -> float | None:
        return None

    def targets(self, resolution: float | None, start: int, stop: int) -> np.ndarray:
        return np.array(self.points[start:stop])

    def part(self, start: int, stop: int) -> tuple[Points, int, int]:
        """Only the slice travels to the worker."""
        return Points(self.points[start:stop], self.name), 0, stop - start

    def spec(self) -> dict:
        return {"type": "points", "name": self.name, "count": self.count(),
                "sha256": hashlib.sha256(np.ascontiguousarray(self.points).tobytes()).hexdigest()}


@dataclass(frozen=True, eq=False)
class Cells:
    """Some cells of a box at one resolution: the targets are the centres of the cells ``index`` (C order).

    What a :class:`Workspace` ships to a worker: the box, the resolution and its slice of the
    index (int64), no points.

    Examples
    --------
    >>> c = Cells(Box((0, 0, 0), (0.2, 0.1, 0.1)), 0.05, [0, 3])
    >>> c.count(0.05), c.targets(0.05, 0, 2).round(12).tolist()
    (2, [[0.025, 0.025, 0.025], [0.025, 0.075, 0.075]])
    """

    box: Box
    resolution: float
    index: np.ndarray

    def __post_init__(self):
        idx = np.array(self.index, dtype=np.int64).reshape(-1)
        if idx.size and (idx.min() < 0 or idx.max() >= self.box.count(self.resolution)):
            raise ValueError("Cells index outside the box")
        idx.setflags(write=False)
        object.__setattr__(self, "index", idx)
        object.__setattr__(self, "resolution", _resolution(self.resolution))

    def _check(self, resolution):
        if resolution is not None and _resolution(resolution) != self.resolution:
            raise ValueError(f"these cells were cut at resolution {self.resolution} m, not {resolution} m")

    def count(self, resolution: float | None = None) -> int:
        self._check(resolution)
        return int(self.index.size)

    def cell_volume(self, resolution: float | None = None) -> float:
        self._check(resolution)
        return self.box.cell_volume(self.resolution)

    def targets(self, resolution: float | None, start: int, stop: int) -> np.ndarray:
        self._check(resolution)
        nx, ny, nz = self.box.shape(self.resolution)
        idx = self.index[start:stop]
        ijk = np.stack([idx // (ny * nz), (idx // nz) % ny, idx % nz], axis=-1)
        lo, hi = np.array(self.box.lo), np.array(self.box.hi)
        return lo + (ijk + 0.5) * ((hi - lo) / np.array([nx, ny, nz]))

    def part(self, start: int, stop: int) -> tuple[Cells, int, int]:
        """Only the index slice travels to the worker."""
        return Cells(self.box, self.resolution, self.index[start:stop]), 0, stop - start

    def spec(self) -> dict:
        return {"type": "cells", "box": self.box.spec(), "resolution": self.resolution, "count": self.count(),
                "sha256": hashlib.sha256(self.index.tobytes()).hexdigest()}


class Workspace:
    """The workspace of an arm as a task region: the cells its end point reaches with some freedom left.

    The cells (side ``resolution``, m) of the box around the reach sphere (centre the
    shoulder A, radius l2 + ... + ln; cut below at ``floor`` m when given) whose centre has
    a positive redundancy measure (:func:`redkin.analysis.statistics.target_measures`: the
    exact feasible-eps measure for three links, sampled on the phi grid for n links) within
    the arm's joint limits. A study over ``Workspace(arm, r)`` asks how well each candidate
    serves the targets this arm (a URDF's: :func:`redkin.from_urdf`) can reach. The cells are
    found once, here (one vectorised pass over the box, in chunks); a task receives only its
    slice of the cell index (:class:`Cells`). The study's ``resolution`` is the workspace's.

    Examples
    --------
    >>> import redkin
    >>> ws = Workspace(redkin.powercube("lwa"), 0.1, floor=0.0)
    >>> 0 < ws.count() < ws.box.count(0.1)
    True
    >>> c = ws.targets(None, 0, ws.count())
    >>> bool((np.linalg.norm(c - [0, 0, 0.3], axis=1) <= 0.8 + 0.0866).all() and (c[:, 2] >= 0).all())
    True
    """

    def __init__(self, arm: ArmModel, resolution: float, floor: float | None = None, name: str | None = None):
        from ..models import ArmModel
        from .statistics import target_measures
        if not isinstance(arm, ArmModel):
            raise TypeError(f"Workspace needs an arm (redkin.ArmModel / Arm), got {type(arm).__name__}")
        r = _resolution(resolution)
        R, h = float(sum(arm.links)), float(arm.base_height)
        lo = [-R, -R, h - R]
        if floor is not None:
            f = float(floor)
            if not math.isfinite(f) or f >= h + R:
                raise ValueError(f"floor must be a finite height (m) below the top of the reach, got {floor!r}")
            lo[2] = max(lo[2], f)
        box = Box(lo, [R, R, h + R])  # type: ignore[arg-type]  # lists: tuples in __post_init__
        total, keep = box.count(r), []
        if total > MAX_WORKSPACE_CELLS:
            raise ValueError(f"a workspace at resolution {r:g} m scans {total:,} cells of its box, more than "
                             f"{MAX_WORKSPACE_CELLS:,} (about 4 us each): choose a coarser resolution")
        for a in range(0, total, 1 << 18):
            b = min(total, a + (1 << 18))
            keep.append(a + np.flatnonzero(target_measures(arm, box.targets(r, a, b)) > 0))
        self.arm, self.resolution, self.floor, self.name, self.box = arm, r, floor, str(name or arm.name), box
        self.cells = Cells(box, r, np.concatenate(keep))

    def __eq__(self, other):
        return isinstance(other, Workspace) and (self.arm, self.resolution, self.floor) == \
            (other.arm, other.resolution, other.floor)

    def __hash__(self):
        return hash((Workspace, self.arm, self.resolution, self.floor))

    def __repr__(self):
        return f"Workspace({self.name!r}, {self.count()} cells of {self.resolution} m)"

    def count(self, resolution: float | None = None) -> int:
        return self.cells.count(resolution)

    def cell_volume(self, resolution: float | None = None) -> float:
        return self.cells.cell_volume(resolution)

    def targets(self, resolution: float | None, start: int, stop: int) -> np.ndarray:
        return self.cells.targets(resolution, start, stop)

    def part(self, start: int, stop: int) -> tuple[Cells, int, int]:
        """A task gets its slice of the cell index."""
        return self.cells.part(start, stop)

    def spec(self) -> dict:
        return {"type": "workspace", "name": self.name, "arm": arm_spec(self.arm), "resolution": self.resolution,
                "floor": self.floor, "count": self.count()}


def path_points(path: Path, dt: float) -> Points:
    """The targets of a :class:`redkin.planning.paths.Path` sampled every ``dt`` seconds.

    Examples
    --------
    >>> from redkin import paths
    >>> path_points(paths.eq43(), 1.0).count()
    4
    """
    return Points(path(path.times(dt)), name=getattr(path, "name", "path"))


def check_region(region: Box | Points | Cells | Workspace) -> Box | Points | Cells | Workspace:
    """``region`` if it has the region interface (module docstring), else TypeError naming what is missing."""
    need = ("count", "targets", "cell_volume", "part", "spec")
    missing = [m for m in need if not callable(getattr(region, m, None))]
    if missing:
        raise TypeError(f"region must be a Box, Points or have {', '.join(need)}; "
                        f"{type(region).__name__} lacks {', '.join(missing)}")
    return region

"""Cyclic interval sets of an angle, and runs of a boolean mask.

Convention (the one of :mod:`redkin.redundancy`): an interval is a closed
``(lo, hi)`` (rad) with ``lo`` in (-pi, pi] and ``lo <= hi <= lo + 2 pi``; an
interval through pi is ONE interval with ``hi > pi``; the full circle is
:data:`FULL_CIRCLE`. A set is a sorted tuple of disjoint intervals.
"""
from __future__ import annotations

import math

import numpy as np

from .angles import TAU

__all__ = ["FULL_CIRCLE", "EDGE", "merge_arcs", "clip_range", "project", "contains", "runs", "merge_runs", "arc",
           "intersect", "union"]

PI = math.pi
#: The full circle as one interval (starts at -pi, written pi).
FULL_CIRCLE = (PI, 3.0 * PI)
#: Intervals are shrunk by this much (rad) before a value is projected onto them, so that the
#: value is safely inside the tolerances of the IK that decided the interval.
EDGE = 1e-9


def merge_arcs(lo, hi, flags):
    """Merge the flagged arcs of one circle into the interval convention.

    Parameters
    ----------
    lo, hi : list of float
        Consecutive arcs round the circle (rad), ``hi[k] == lo[k + 1]``, the last
        one ending at ``lo[0] + 2 pi``.
    flags : list of bool
        Which arcs belong to the set.

    Returns
    -------
    list of (lo, hi), sorted, in the convention above.

    Examples
    --------
    >>> merge_arcs([-3.0, 0.0, 1.0], [0.0, 1.0, 3.2831853071795862], [True, False, True])
    [(1.0, 6.283185307179586)]
    """
    if True not in flags:
        return []
    if False not in flags:
        return [FULL_CIRCLE]
    n = len(flags)
    i0 = flags.index(False)
    # the arcs from the first excluded one on, round the circle (the last n - n0 one turn on); a sentinel
    # True, then False, ends the searches. The turn of each end is kept apart from its value, so that
    # no rounding of a + 2 pi moves an end
    n0 = n - i0
    F = flags[i0:] + flags[:i0] + [True, False]
    res = []
    s = F.index(True)
    while s < n:
        e = min(F.index(False, s), n) - 1            # the run s..e of flagged arcs
        a, ka = (lo[i0 + s], 0) if s < n0 else (lo[s - n0], 1)
        b, kb = (hi[i0 + e], 0) if e < n0 else (hi[e - n0], 1)
        turns = math.floor((a + PI) / TAU) if not -PI < a <= PI else 0    # lo into (-pi, pi]
        w = a - turns * TAU
        if w <= -PI:
            w, turns = w + TAU, turns - 1
        res.append((w, b + (kb - ka - turns) * TAU))
        s = F.index(True, e + 1)
    res.sort()
    return res


def clip_range(intervals, e0, e1):
    """Parts of the cyclic ``intervals`` inside the plain range [e0, e1], in its coordinates, sorted, merged.

    Examples
    --------
    >>> clip_range([(3.0, 3.5)], -3.2, 0.0)
    [(-3.2, -2.7831853071795862)]
    """
    out = []
    for lo, hi in intervals:
        k0 = math.floor((e0 - hi) / TAU)
        k1 = math.ceil((e1 - lo) / TAU)
        for k in range(k0, k1 + 1):
            a, b = max(e0, lo + k * TAU), min(e1, hi + k * TAU)
            if a <= b:
                out.append((a, b))
    out.sort()
    merged = []
    for a, b in out:
        if merged and a <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], b))
        else:
            merged.append((a, b))
    return merged


def project(e, IV):
    """Nearest value to ``e`` (N, G) in the cyclic intervals IV (N, I, 2) (NaN-padded), as ``e + offset``.

    The intervals are first shrunk by :data:`EDGE` (a very narrow one becomes its
    midpoint). Returns ``(value, distance)``, each (N, G); the value keeps ``e``'s
    unwrapping; distance is ``inf`` (value NaN) where a row has no interval.

    Examples
    --------
    >>> v, d = project(np.array([[0.0, 2.0]]), np.array([[[0.5, 1.0]]]))
    >>> v.round(6).tolist(), d.round(6).tolist()
    ([[0.5, 1.0]], [[0.5, 1.0]])
    """
    lo, hi = IV[:, None, :, 0], IV[:, None, :, 1]
    width = hi - lo
    shrink = np.where(width > 4 * EDGE, EDGE, 0.5 * width)
    full = width >= TAU - 4 * EDGE
    lo, hi = lo + shrink, hi - shrink
    x = e[..., None]
    u = lo + np.mod(x - lo, TAU)                      # x shifted into [lo, lo + 2 pi)
    inside = (u <= hi) | full
    d_hi = u - hi                                     # move down onto hi
    d_lo = lo + TAU - u                               # move up onto lo
    off = np.where(inside, 0.0, np.where(d_hi <= d_lo, -d_hi, d_lo))
    dist = np.where(np.isnan(lo), np.inf, np.abs(off))
    k = np.argmin(dist, axis=-1)
    off = np.take_along_axis(off, k[..., None], -1)[..., 0]
    dist = np.take_along_axis(dist, k[..., None], -1)[..., 0]
    return np.where(np.isfinite(dist), e + off, np.nan), dist


def contains(e, IV):
    """Whether each ``e`` (N,) lies in the closed cyclic intervals of its row of IV (N, I, 2) (NaN-padded).

    The same test as :meth:`redkin.redundancy.RedundantRange.contains`: no shrinking,
    so a zero-width interval ``[c, c]`` holds ``c`` (:func:`project` moves values
    :data:`EDGE` inside an interval, and onto the midpoint of a very narrow one).

    Examples
    --------
    >>> contains(np.array([0.5, 2.0, 0.2]), np.array([[[0.5, 1.0]], [[0.5, 1.0]], [[0.2, 0.2]]])).tolist()
    [True, False, True]
    """
    lo, hi = IV[..., 0], IV[..., 1]
    x = np.asarray(e, dtype=float)[:, None]
    with np.errstate(invalid="ignore"):
        inside = (lo + np.mod(x - lo, TAU) <= hi) | (hi - lo >= TAU)
    return np.any(inside & ~np.isnan(lo), axis=-1)


def runs(mask):
    """(start, stop) of the runs of True in a 1-D bool array.

    Examples
    --------
    >>> runs([True, True, False, True])
    [(0, 2), (3, 4)]
    """
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    d = np.flatnonzero(np.diff(m.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(d[::2], d[1::2])]


def merge_runs(spans, gap):
    """Merge (start, stop) runs separated by at most ``gap`` samples.

    Examples
    --------
    >>> merge_runs([(0, 2), (3, 4), (9, 10)], gap=1)
    [(0, 4), (9, 10)]
    """
    out = []
    for a, b in spans:
        if out and a - out[-1][1] <= gap:
            out[-1] = (out[-1][0], b)
        else:
            out.append((a, b))
    return out


def _start(a):
    """``a`` moved by whole turns into (-pi, pi] (the interval convention's ``lo``); exact when already there."""
    if -PI < a <= PI:
        return a
    w = PI - (PI - a) % TAU
    return w + TAU if w <= -PI else w


def arc(lo, hi, name="eps_range"):
    """A plain range ``[lo, hi]`` (rad) as a cyclic set in the convention above: one interval or the full circle.

    ``lo <= hi`` finite; a range of 2 pi or more is the full circle. ValueError
    naming ``name`` otherwise.

    Examples
    --------
    >>> arc(-0.5, 0.5), arc(3.0, 3.5), arc(0.0, 7.0) == [FULL_CIRCLE]
    ([(-0.5, 0.5)], [(3.0, 3.5)], True)
    """
    try:
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (lo, hi) in rad, got {(lo, hi)!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise ValueError(f"{name} must be finite (lo, hi) with lo <= hi (rad), got {(lo, hi)!r}")
    if hi - lo >= TAU:
        return [FULL_CIRCLE]
    w = _start(lo)
    return [(w, hi + (w - lo))]


def intersect(a, b):
    """The intersection of two cyclic interval sets (the convention above), sorted.

    Examples
    --------
    >>> intersect([(-1.0, 1.0), (2.0, 3.5)], [(0.5, 3.0)])
    [(0.5, 1.0), (2.0, 3.0)]
    >>> intersect([(3.0, 3.5)], [FULL_CIRCLE]), intersect([FULL_CIRCLE], [(0.0, 1.0)]), intersect([(0.0, 1.0)], [])
    ([(3.0, 3.5)], [(0.0, 1.0)], [])
    """
    a, b = [tuple(v) for v in a], [tuple(v) for v in b]
    if not a or not b:
        return []
    if any(hi - lo >= TAU for lo, hi in b):
        return list(a)
    if any(hi - lo >= TAU for lo, hi in a):
        return list(b)
    out = []
    for lo, hi in b:
        for x, y in clip_range(a, lo, hi):
            w = _start(x)
            out.append((w, y + (w - x)))
    out.sort()
    return out


def union(sets, tol=0.0):
    """The union of cyclic interval sets (the convention above), sorted, touching intervals merged.

    ``sets``: an iterable of interval lists; intervals with a gap of at most ``tol`` (rad) merge.

    Examples
    --------
    >>> union([[(2.0, 3.5)], [(-3.0, -2.0)]])           # (2, 3.5) reaches -2.78 past pi
    [(2.0, 4.283185307179586)]
    >>> union([[(0.0, 1.0)], [(1.0, 2.0), (2.5, 3.0)]]), union([[(0.0, 4.0)], [(3.0, 7.0)]]) == [FULL_CIRCLE]
    ([(0.0, 2.0), (2.5, 3.0)], True)
    """
    ivs = sorted((float(lo), float(hi)) for s in sets for lo, hi in s)
    if not ivs:
        return []
    if any(hi - lo >= TAU for lo, hi in ivs):
        return [FULL_CIRCLE]
    merged = []                                       # on the line, from the smallest lo in (-pi, pi]
    for lo, hi in ivs:
        if merged and lo <= merged[-1][1] + tol:
            merged[-1] = (merged[-1][0], max(merged[-1][1], hi))
        else:
            merged.append((lo, hi))
    # the last one may reach past the first ones (+ 2 pi) round the circle: merge them into it
    while len(merged) > 1 and merged[-1][1] + tol >= merged[0][0] + TAU:
        lo, hi = merged.pop(0)
        merged[-1] = (merged[-1][0], max(merged[-1][1], hi + TAU))
    if merged[-1][1] - merged[-1][0] >= TAU - tol:
        return [FULL_CIRCLE]
    out = []
    for lo, hi in merged:
        w = _start(lo)
        out.append((w, hi + (w - lo)))
    out.sort()
    return out

"""Closed-form distances between segments and the obstacle shapes, vectorised; signed distances of capsules.

All functions broadcast over leading dimensions: points are ``(..., 3)`` (m),
results ``(...)`` (m). The segment distances are exact closed forms (no
iteration):

* :func:`point_segment` — point to segment (the sphere);
* :func:`segment_segment` — segment to segment (the capsule): the stationary
  point of the two-parameter quadratic if it lies inside, and the four
  end-point-to-segment distances (the minimum of a convex quadratic on the unit
  square is inside or on an edge), so that near-parallel segments lose no accuracy;
* :func:`segment_plane` — signed, to the half-space ``n . x <= offset``;
* :func:`segment_box` — signed: the minimum over the segment of the box's
  signed distance function. Outside, the squared distance is a convex
  piecewise quadratic in the segment parameter with breakpoints where a
  coordinate crosses a face plane (at most 6): each piece's minimum is in
  closed form. Inside, the signed distance ``max_i(|x_i| - h_i)`` is the upper
  envelope of 6 lines: its minimum is at an end or where two lines cross.

:func:`capsule_distance` is the signed distance of a capsule (segment plus
radius) to a shape (< 0: they overlap). For a sphere, a capsule and a plane the
negative values are the exact penetration depth; for a box it is the deepest
point of the segment inside the box minus the radius (not the translational
penetration depth of a collision library: the sign and the zero crossing are the same).

Examples
--------
>>> import numpy as np
>>> float(segment_segment([0, 0, 0], [1, 0, 0], [0.5, 1, -1], [0.5, 1, 1]))
1.0
>>> float(segment_box([-1, 0, 2], [1, 0, 2], [0, 0, 0], [0.5, 0.5, 0.5]))
1.5
"""
from __future__ import annotations

import numpy as np


__all__ = ["point_segment", "segment_segment", "segment_plane", "segment_box", "capsule_distance"]


def _dot(u, v):
    return np.einsum("...i,...i->...", u, v)


def _clip01(x):
    return np.clip(x, 0.0, 1.0)


def point_segment(p, a, b):
    """Distance (m) from points p to segments a-b, ``(...)``.

    Examples
    --------
    >>> float(point_segment([0, 1, 0], [-1, 0, 0], [1, 0, 0]))
    1.0
    """
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))
    d = b - a
    dd = _dot(d, d)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(dd > 0, _clip01(_dot(p - a, d) / np.where(dd > 0, dd, 1.0)), 0.0)
    return np.linalg.norm(p - (a + s[..., None] * d), axis=-1)


def segment_segment(a0, a1, b0, b1):
    """Distance (m) between segments a0-a1 and b0-b1, ``(...)``.

    Examples
    --------
    >>> float(segment_segment([0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 0]))   # parallel, offset
    1.4142135623730951
    """
    a0, a1, b0, b1 = (np.asarray(v, dtype=float) for v in (a0, a1, b0, b1))
    u, v, w = a1 - a0, b1 - b0, a0 - b0
    a, b, c = _dot(u, u), _dot(u, v), _dot(v, v)
    d, e = _dot(u, w), _dot(v, w)
    den = a * c - b * b
    with np.errstate(invalid="ignore", divide="ignore"):
        good = den > 1e-14 * np.maximum(a * c, 1e-300)
        s = _clip01(np.where(good, (b * e - c * d) / np.where(good, den, 1.0), 0.0))
        t = _clip01(np.where(c > 0, (b * s + e) / np.where(c > 0, c, 1.0), 0.0))
    inner = np.linalg.norm(a0 + s[..., None] * u - b0 - t[..., None] * v, axis=-1)
    return np.minimum(np.minimum(inner, np.minimum(point_segment(a0, b0, b1), point_segment(a1, b0, b1))),
                      np.minimum(point_segment(b0, a0, a1), point_segment(b1, a0, a1)))


def segment_plane(a, b, normal, offset):
    """Signed distance (m) of segments a-b to the half-space ``normal . x <= offset`` (unit normal), ``(...)``.

    Examples
    --------
    >>> float(segment_plane([0, 0, 0.5], [0, 0, 0.2], [0, 0, 1], 0.0))
    0.2
    """
    n = np.asarray(normal, dtype=float)
    return np.minimum(_dot(np.asarray(a, dtype=float), n), _dot(np.asarray(b, dtype=float), n)) - offset


def segment_box(a, b, center, half_extents, rotation=None):
    """Signed distance (m) of segments a-b to boxes (``rotation``'s columns: the box axes), ``(...)``.

    > 0: the Euclidean distance; <= 0: minus the depth of the segment's deepest
    point (``min_t max_i(|x_i(t)| - h_i)``).

    Examples
    --------
    >>> float(segment_box([0, 0, 0], [0, 0, 1], [0, 0, 0], [0.5, 0.5, 0.5]))
    -0.5
    """
    a, b, c, h = (np.asarray(v, dtype=float) for v in (a, b, center, half_extents))
    if rotation is not None:
        R = np.asarray(rotation, dtype=float)
        a = np.einsum("...i,...ij->...j", a - c, R)
        b = np.einsum("...i,...ij->...j", b - c, R)
    else:
        a, b = a - c, b - c
    d = b - a
    a, d, h = np.broadcast_arrays(a, d, h)
    # outside: breakpoints where a coordinate crosses +-h_i, then each piece's quadratic minimum
    with np.errstate(invalid="ignore", divide="ignore"):
        tb = np.concatenate([(h - a) / d, (-h - a) / d], axis=-1)              # (..., 6)
    tb = np.where(np.isfinite(tb), _clip01(tb), 0.0)
    knots = np.sort(np.concatenate([np.zeros(a.shape[:-1] + (1,)), tb, np.ones(a.shape[:-1] + (1,))], axis=-1))
    lo, hi = knots[..., :-1], knots[..., 1:]                                   # (..., 7) pieces
    mid = 0.5 * (lo + hi)
    xm = a[..., None, :] + mid[..., None] * d[..., None, :]                   # (..., 7, 3)
    sg = np.where(xm > h[..., None, :], 1.0, np.where(xm < -h[..., None, :], -1.0, 0.0))
    dd = sg * d[..., None, :]
    k0 = sg * a[..., None, :] - np.abs(sg) * h[..., None, :]
    A = np.sum(dd * dd, axis=-1)
    B = np.sum(k0 * dd, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ts = np.where(A > 0, -B / np.where(A > 0, A, 1.0), mid)
    ts = np.clip(ts, lo, hi)
    cand = np.concatenate([ts, knots], axis=-1)                                # (..., 15)
    x = a[..., None, :] + cand[..., None] * d[..., None, :]
    g = np.sum(np.maximum(np.abs(x) - h[..., None, :], 0.0) ** 2, axis=-1)
    out = np.asarray(np.sqrt(np.min(g, axis=-1)))
    hit = out <= 0
    if np.any(hit):
        # inside: min over t of the upper envelope of the 6 lines +-x_i(t) - h_i
        ah, dh, hh = a[hit], d[hit], h[hit]
        sl = np.concatenate([dh, -dh], axis=-1)                                # slopes (M, 6)
        ic = np.concatenate([ah - hh, -ah - hh], axis=-1)                      # intercepts (M, 6)
        i, j = np.triu_indices(6, 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            tc = (ic[:, j] - ic[:, i]) / (sl[:, i] - sl[:, j])
        tc = np.where(np.isfinite(tc), _clip01(tc), 0.0)
        tc = np.concatenate([tc, np.zeros((tc.shape[0], 1)), np.ones((tc.shape[0], 1))], axis=-1)
        xi = ah[:, None, :] + tc[..., None] * dh[:, None, :]
        env = np.max(np.abs(xi) - hh[:, None, :], axis=-1)
        out = np.array(out)
        out[hit] = np.minimum(np.min(env, axis=-1), 0.0)
    return out[()] if out.ndim == 0 else out


def capsule_distance(a, b, radius, shape, t=None):
    """Signed distance (m) of capsules (segments a-b, ``(..., 3)``, and ``radius``) to one shape at times t.

    Parameters
    ----------
    a, b : array_like, (..., 3)
        The capsules' segment ends (m).
    radius : float or array_like, (...)
        Their radii (m).
    shape : Sphere, Capsule, Box or Plane
    t : array_like, optional
        s; broadcast against ``a[..., 0]``: where a moving shape is.

    Returns
    -------
    ndarray, (...)
        m; < 0 where they overlap.

    Examples
    --------
    >>> from redkin.obstacles import Sphere
    >>> round(float(capsule_distance([0, 0, 0], [1, 0, 0], 0.1, Sphere((0.5, 0.5, 0), 0.2))), 12)
    0.2
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    r = np.asarray(radius, dtype=float)
    if not callable(getattr(shape, "segment_distance", None)):
        raise TypeError(f"shape must be a Sphere, Capsule, Box or Plane, got {shape!r}")
    tt = None if t is None else np.asarray(t, dtype=float)[..., None]        # broadcast over the xyz axis
    shift = shape.shift(None if tt is None else tt[..., 0]) if shape.moving and tt is not None else np.zeros(3)
    return shape.segment_distance(a, b, shift) - r

"""Self-collision: the arm's link capsules against its own column and links, and against the floor.

The arm is 1 + n capsules (:mod:`.clearance`): the column O-A (which is also
the base: see below; with a radial or lateral offset it is the vertical O-C and
the offset C-A, :mod:`.capsules`, each checked where the column is) and the n links A-B, B-C, C-D, ... (n = 3 for the paper's arm), with the radii
``arm.link_radii`` (m). The self-collision check tests, for every n by the same rule
(:func:`self_pairs`; n = 3 is the compiled kernel's fused case, not a second pipeline),

* every pair of capsules that does **not share a joint**: for n = 3
  (:data:`SELF_PAIRS`) the column against B-C (l3) and C-D (l4), and A-B (l2)
  against C-D (l4); for n links every (a, b) with b >= a + 2. Pairs that share a joint (O-A/A-B at the shoulder A,
  A-B/B-C at B, B-C/C-D at C, ...) always touch at that joint: their capsules
  overlap by construction, and how far one may fold onto the other is the
  joint limit's business (the module housings are not modelled);
* every link but the column against the **floor** half-space (default z <= 0,
  ``Scene(floor=...)`` sets another plane or ``None`` none). The column stands
  on the floor.

**The base** is the column capsule itself: the base module stack of SCHUNK's
LWA is a cylinder of radius 0.045 m (``link_radii[0]``) from O up to the
shoulder A; the capsule's lower cap lies below the floor, where no link can be
without hitting the floor first. No separate base plate is modelled: at floor
level it is covered by the floor check (docs/obstacles.md, "Self-collision").

All distances are signed (m, < 0 = overlap): segment distance minus the two radii,
or the segment's lowest point above the plane minus the radius. The compiled
kernel (:func:`redkin._backend.distance.self_clearances_q`) computes them from q;
the NumPy formulas of :mod:`.distance` are its twin.

Examples
--------
>>> from redkin import powercube
>>> arm = powercube()
>>> float(self_clearance(arm, [0.0, 0.0, 0.0, 0.0])) > 0          # stretched out horizontally
True
>>> float(self_clearance(arm, [0.0, 0.0, -3.0916, 1.5208])) < 0   # folded down along the column
True
"""
from __future__ import annotations

import numpy as np

from .._backend import nlink_distance as _nlink
from .._backend.distance import COMPILED_DISTANCE, FLOOR_LINKS, SELF_PAIRS, floor_links, self_pairs
from .._backend.distance import self_clearances_q as _kernel_q
from .._numeric import as_joints
from .._typing import ArrayLike, FloatArray
from ..models.arm import ArmModel
from ..kinematics import forward
from .capsules import capsule_segments, has_column_offset, segment_points, segment_radii
from .distance import segment_plane, segment_segment
from .scene import FLOOR, Scene
from .shapes import Plane

__all__ = ["self_clearances", "self_clearance", "SELF_NAMES", "SELF_PAIRS", "FLOOR_LINKS", "floor_of",
           "q_self_clearances", "packed_q_self_clearances", "numpy_self_clearances", "pack_floor",
           "chain_points", "self_names", "self_pairs", "floor_links", "self_rates", "SelfFree", "DECIDE", "nlink_pack"]

_POINTS = "OABCDEFGHIJKLMNPQRSTUVWXYZ"


def _capsule(k):
    """The name of capsule k: 0 the column O-A, k >= 1 link k + 1 between chain points k and k + 1."""
    a, b = (_POINTS[k], _POINTS[k + 1]) if k + 1 < len(_POINTS) else (f"P{k}", f"P{k + 1}")
    return f"column {a}-{b}" if k == 0 else f"link {a}-{b} (l{k + 1})"


def self_names(n):
    """The names of the entries of :func:`self_clearances` for n links: the capsule pairs, then each link / floor.

    Examples
    --------
    >>> self_names(4)[2], self_names(4)[-1]
    ('link D-E (l5) / column O-A', 'link D-E (l5) / floor')
    """
    return tuple(f"{_capsule(b)} / {_capsule(a)}" for a, b in self_pairs(n)) + tuple(
        f"{_capsule(k)} / floor" for k in floor_links(n))


#: :func:`self_names` of the paper's arm (n = 3), in order: the capsule pairs, then each link / floor.
SELF_NAMES = self_names(3)


def floor_of(scene) -> Plane | None:
    """The floor of the self-collision check: ``scene.floor``, or :data:`FLOOR` (z <= 0) without a scene."""
    return FLOOR if scene is None else scene.floor


def pack_floor(floor) -> np.ndarray:
    """The floor as the kernel's (4,) array (unit normal, offset); zeros for no floor."""
    return np.zeros(4) if floor is None else np.array([*floor.normal, floor.offset])


def chain_points(arm, q):
    """The chain points O, A, B, C, D, ... (..., n + 2, 3) (m) of q: the one place the NumPy side takes them from."""
    return forward.joint_positions(arm, q)


def numpy_self_clearances(arm, pts, floor=FLOOR):
    """The NumPy twin of the compiled kernel: :func:`self_clearances` from chain points ``pts`` (..., n + 2, 3)."""
    n = pts.shape[-2] - 2
    S, r = segment_points(arm, pts), segment_radii(arm)
    pairs, links = self_pairs(n), floor_links(n)
    out = np.empty(pts.shape[:-2] + (len(pairs) + len(links),))
    for c, (a, b) in enumerate(pairs):
        for i, (s, u) in enumerate(_segment_pairs(arm, a, b)):
            v = segment_segment(S[..., s, :], S[..., s + 1, :], S[..., u, :], S[..., u + 1, :]) - r[s] - r[u]
            out[..., c] = v if i == 0 else np.minimum(out[..., c], v)
    for c, k in enumerate(links):
        j, s = len(pairs) + c, capsule_segments(arm, k)[0]
        out[..., j] = np.inf if floor is None else \
            segment_plane(S[..., s, :], S[..., s + 1, :], floor.normal, floor.offset) - r[s]
    return out


def _segment_pairs(arm, a, b):
    """The segment pairs of the capsule pair (a, b): one, or two for the column of an arm with an offset."""
    return [(s, u) for s in capsule_segments(arm, a) for u in capsule_segments(arm, b)]


def nlink_pack(arm, floor, rates=None, keep=0):
    """The n-link kernel's packed ``(par, pairs)`` (:func:`redkin._backend.nlink_distance.pack`) of ``arm`` and
    ``floor`` (packed, :func:`pack_floor`, in the link frame; moved to the base frame O, the kernel's:
    ``base_transform`` maps O to the link frame); ``rates`` and ``keep`` as there. The segments and their pairs
    come from :mod:`.capsules`."""
    n = len(arm.links)
    pairs = [(c, s, u) for c, (a, b) in enumerate(self_pairs(n)) for s, u in _segment_pairs(arm, a, b)]
    pairs += [(len(self_pairs(n)) + c, capsule_segments(arm, k)[0], -1) for c, k in enumerate(floor_links(n))]
    geom = [arm.base_height, arm.radial_offset, arm.lateral_offset, *arm.links]
    T = arm.base_transform
    if T is not None:                                   # n . (R p + t) <= offset: (R^T n) . p <= offset - n . t
        floor = np.concatenate([floor[:3] @ T[:3, :3], [floor[3] - floor[:3] @ T[:3, 3]]])
    return _nlink.pack(geom, segment_radii(arm), floor, pairs, rates, keep)


def _packed(arm, floor):
    """:func:`nlink_pack` of ``arm`` and the packed ``floor`` without rates, cached on the arm per floor."""
    cache = arm.__dict__.setdefault("_self_packs", {})  # beside its fields, as functools.cached_property stores
    key = floor.tobytes()
    if key not in cache:
        cache[key] = nlink_pack(arm, floor)
    return cache[key]


def packed_q_self_clearances(arm, q, floor):
    """The compiled self-clearances (N, P + n) of configurations q (N, 1 + n) (rad), ``floor`` packed
    (:func:`pack_floor`); n = 3: (N, 6).

    The fused n = 3 kernel (its FK of the chain points is the paper's) for arms of 3 links
    without offsets; otherwise the n-link kernel (:mod:`redkin._backend.nlink_distance`: the capsules of
    :mod:`.capsules`, from q).
    """
    if len(arm.links) == 3 and not arm.has_offsets:
        geom = (arm.base_height,) + tuple(arm.links)
        return _kernel_q(q, geom, arm.link_radii, floor)
    return _nlink.self_clearances_q(q, *_packed(arm, np.asarray(floor, dtype=float)))


def q_self_clearances(arm, q, floor=FLOOR):
    """:func:`self_clearances` without input checks: q (..., 1 + n) float rad."""
    if COMPILED_DISTANCE:
        shape, nj = q.shape[:-1], q.shape[-1]
        out = packed_q_self_clearances(arm, q.reshape(-1, nj), pack_floor(floor))
        return out.reshape(shape + out.shape[-1:])
    return numpy_self_clearances(arm, chain_points(arm, q), floor)


def _floor_arg(floor):
    if isinstance(floor, Scene):
        return floor.floor
    if floor is not None and not isinstance(floor, Plane):
        raise TypeError(f"floor must be a Plane, a Scene or None, got {floor!r}")
    return floor


def self_clearances(arm: ArmModel, q: ArrayLike, floor: Plane | None = FLOOR) -> FloatArray:
    """Signed self-clearances (m) of configurations q: each tested capsule pair, then each link to the floor.

    Parameters
    ----------
    arm : ArmModel
        Its ``link_radii`` (1 + n,) (m) are the capsules' radii (any n >= 1 planar links).
    q : array_like, (..., 1 + n)
        Joint angles (rad).
    floor : Plane, Scene or None
        The floor half-space (default z <= 0); a Scene gives its ``floor``; None: no floor (``inf`` there).

    Returns
    -------
    ndarray, (..., P + n)
        m, < 0 = overlap, in :func:`self_names` order (P = n (n - 1) / 2 pairs); n = 3: (..., 6),
        :data:`SELF_NAMES`: l3 / column, l4 / column, l4 / l2, then l2, l3, l4 / floor.

    Examples
    --------
    >>> from redkin import powercube
    >>> self_clearances(powercube(), [0.0, 0.0, 0.0, 0.0]).round(3).tolist()    # stretched out along x
    [0.21, 0.52, 0.21, 0.245, 0.255, 0.265]
    """
    nj = 1 + len(arm.links)
    q = np.asarray(as_joints(q, n=nj), dtype=float)
    if q.shape[-1:] != (nj,):
        raise ValueError(f"q must have shape (..., {nj}), got {q.shape}")
    return q_self_clearances(arm, q, _floor_arg(floor))


def self_clearance(arm: ArmModel, q: ArrayLike, floor: Plane | None = FLOOR) -> FloatArray:
    """The smallest self-clearance (m) of configurations q, ``(...)``; < 0 = the arm hits itself or the floor.

    Arguments as :func:`self_clearances`.

    Examples
    --------
    >>> from redkin import powercube
    >>> round(float(self_clearance(powercube(), [0.0, 0.0, 0.0, 0.0])), 3)    # B-C 0.3 m off the column, less radii
    0.21
    """
    return self_clearances(arm, q, floor).min(axis=-1)


#: m: a Lipschitz bound decides a configuration only where it clears 0 by more than this (far above rounding).
DECIDE = _nlink.DECIDE


def self_rates(arm: ArmModel) -> FloatArray:
    """(P + n, 1 + n) m/rad: how much each self-clearance entry (:func:`self_names` order) can change per radian of
    each joint, so that ``|c_e(q') - c_e(q)| <= sum_j rates[e, j] |q'_j - q_j|`` (the straight joint-space move).

    A pair (a, b) (a < b) changes only with the joints between its capsules (a < j <= b: those move b but
    not a; the others move both rigidly), by at most the distance of b's points from the joint's axis;
    a link k over the fixed floor with every joint j <= k, likewise. That distance is, for the yaw joint (0,
    the z axis through O), ``|a| + |d| + l_2 + ... + l_{k+1}`` (the offsets and the chain's reach), for a pitch
    joint j >= 1 (its axis through chain point j) the chain's length from there to capsule k's far end (the
    bound of :func:`redkin.hardware.safety.motion_radii`). Clearances are 1-Lipschitz in the capsules' points.

    Examples
    --------
    >>> from redkin import powercube
    >>> self_rates(powercube()).round(2).tolist()[:3]                     # l3 / column, l4 / column, l4 / l2
    [[0.0, 0.6, 0.3, 0.0], [0.0, 0.8, 0.5, 0.2], [0.0, 0.0, 0.5, 0.2]]
    """
    n = len(arm.links)
    lengths = np.concatenate([[0.0], np.asarray(arm.links, dtype=float)])
    offset = abs(float(arm.lateral_offset)) + abs(float(arm.radial_offset))

    def reach(k, j):                                     # capsule k's points from joint j's axis (m), at most
        return offset + lengths[1:k + 1].sum() if j == 0 else lengths[j:k + 1].sum()

    rows = [[reach(b, j) if a < j <= b else 0.0 for j in range(n + 1)] for a, b in self_pairs(n)]
    rows += [[reach(k, j) if j <= k else 0.0 for j in range(n + 1)] for k in floor_links(n)]
    return np.array(rows)


class SelfFree:
    """Whether configurations are free of self-collision: exactly ``q_self_clearances(arm, q, floor).min(-1) >= 0``,
    computing the clearances only where a Lipschitz bound (:func:`self_rates`) from a configuration whose
    clearances are known does not decide.

    Known configurations: the free ones of the largest clearance in each of the last ``keep`` calls that
    computed some (the searches' next candidates lie near them), bounding every entry by their smallest
    clearance and each joint's largest rate. Within a call, compiled (:func:`redkin._backend.nlink_distance.self_free_q`):
    the last configuration computed, bounding the next ones entry by entry (the searches' batches are lines and
    grids, neighbours next to each other). The NumPy twin: the known ones for batches of at most ``line``
    configurations; in a larger batch, every ``stride``-th of them, bounding its neighbours in the batch's order
    entry by entry. A configuration is decided free where the bound stays above :data:`DECIDE`, colliding where
    one entry's stays below ``-DECIDE``; the rest are computed. ``floor`` a Plane or None, as
    :func:`q_self_clearances`.

    Examples
    --------
    >>> from redkin import powercube
    >>> arm = powercube()
    >>> free = SelfFree(arm, FLOOR)
    >>> free(np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, -3.0916, 1.5208]])).tolist(), free.computed
    ([True, False], 2)
    >>> free(np.array([[0.0, 0.01, 0.0, 0.0], [0.0, 0.0, 0.0, 0.02]])).tolist(), free.computed   # near the first
    ([True, True], 2)
    """

    def __init__(self, arm: ArmModel, floor: Plane | None = FLOOR, keep: int = 4, line: int = 64, stride: int = 16):
        self.arm, self.floor, self.keep, self.line, self.stride = arm, floor, int(keep), int(line), int(stride)
        self.rates = np.ascontiguousarray(self_rates(arm))   # (E, 1 + n)
        self.rate = self.rates.max(axis=0)              # (1 + n,): every entry's, at most
        self._q = np.zeros((self.keep, self.rate.size))  # (NumPy) the known free configurations (a ring), their
        self._c = np.full(self.keep, -np.inf)           # smallest clearance (-inf: an empty slot)
        self._next = self._computed = 0
        self._pack = nlink_pack(arm, pack_floor(floor), self.rates, self.keep) if COMPILED_DISTANCE else None

    @property
    def computed(self) -> int:
        """How many configurations' clearances were computed."""
        return self._computed if self._pack is None else _nlink.computed(self._pack[0])

    def __call__(self, q: FloatArray, ok: np.ndarray | None = None) -> np.ndarray:
        """(K,) bool: q (K, 1 + n) rad free of self-collision (and ``ok`` (K,) bool, if given: False elsewhere)."""
        q = np.ascontiguousarray(q, dtype=float)
        if self._pack is not None:
            ok = np.ones(q.shape[0], dtype=bool) if ok is None else np.ascontiguousarray(ok, dtype=bool)
            return _nlink.self_free_q(q, ok, *self._pack)
        if ok is not None:
            free = np.zeros(q.shape[0], dtype=bool)
            if ok.any():
                free[ok] = self(q[ok])
            return free
        free = np.zeros(q.shape[0], dtype=bool)
        todo = np.arange(q.shape[0])
        if np.isfinite(self._c).any() and todo.size <= self.line:
            free = (self._c - np.abs(q[:, None] - self._q) @ self.rate).max(axis=-1) > DECIDE
            todo = np.flatnonzero(~free)
        elif todo.size > self.line:                      # every stride-th computed, bounding its neighbours
            pick = todo[::self.stride]
            c = self._exact(q[pick])
            left = todo // self.stride
            k = np.stack([left, np.minimum(left + 1, pick.size - 1)])
            step = np.abs(q[None] - q[pick[k]]) @ self.rates.T
            low = (c[k] - step).min(axis=-1).max(axis=0)
            high = (c[k] + step).min(axis=-1).min(axis=0)
            free = low > DECIDE
            free[pick] = c.min(axis=-1) >= 0.0
            open_ = ~free & ~(high < -DECIDE)
            open_[pick] = False
            todo = np.flatnonzero(open_)
        if todo.size:
            free[todo] = self._exact(q[todo]).min(axis=-1) >= 0.0
        return free

    def _exact(self, q):
        """The clearances (K, E) of q (K, 1 + n) (NumPy twin); the free one of the largest clearance is kept."""
        c = q_self_clearances(self.arm, q, self.floor)
        self._computed += q.shape[0]
        low = c.min(axis=-1)
        k = int(np.argmax(low))
        if low[k] > DECIDE:
            self._q[self._next], self._c[self._next] = q[k], low[k]
            self._next = (self._next + 1) % self.keep
        return c

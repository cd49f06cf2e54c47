"""Forward kinematics, Jacobian, manipulability and null space (paper §2.2, §4).

Every function takes the arm first and joint angles ``q`` of shape ``(..., 4)``
(rad), ``(..., 1 + n)`` for an arm of n planar links (eqs. 40-42: the link angles
``phi_i = q2 + ... + q_{i+1}`` and the sums over the links run over all n); lengths are in metres.

Inputs: real numbers only (complex, strings, bools raise TypeError), finite.
Every function depends on ``q`` through its sines and cosines only, so any
finite ``q`` is valid: joint angles beyond +-2^20 rad are first reduced exactly
mod 2 pi (:func:`redkin.wrap`), which also keeps the sums ``q2 + q3 + q4``
finite (``q = 1e308`` gives the pose of ``wrap(1e308)``, not NaN). With the
arm's lengths bounded (:class:`redkin.models.ArmModel`), every result is finite.

Offsets (issue 20): with the arm's ``lateral_offset`` d the chain plane lies at
distance d from the yaw axis along the pitch axes, and with its ``radial_offset`` a
the shoulder lies a in front of the yaw axis, so a point (m, n) of the
planar chain is ``Rz(q1) (a + m, d, l1 + n)`` in the base frame O; with its
``base_transform`` T every point and direction is then given in the link frame,
``p = T @ p_O``. For d = 0 and no T the arithmetic is exactly the paper's
(the same operations, bit for bit).
"""
from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Callable, TypeVar, cast

import numpy as np

from .._backend import forward as _F
from .._numeric import WRAP_FAST_BOUND, as_joints, as_real, wrap
from .._typing import ArrayLike, FloatArray

if TYPE_CHECKING:
    from ..models.arm import ArmModel

__all__ = ["fk", "position", "planar_position", "joint_positions", "jacobian", "planar_jacobian",
           "manipulability", "singular_values", "null_space", "redundant_angle"]


def _q(q, nj=4) -> FloatArray:
    """Checked joint angles (..., nj) (rad); beyond +-2^20 rad reduced exactly mod 2 pi.

    One pass in the common case: ``|q| <= 2^20`` everywhere is also the finiteness check.
    """
    q = as_real(q, "q")
    if q.shape[-1:] != (nj,):
        raise ValueError(f"q must have shape (..., {nj}), got {q.shape}")
    if not (np.abs(q) <= WRAP_FAST_BOUND).all():
        if not np.isfinite(q).all():
            raise ValueError("q contains NaN or infinity")
        q = wrap(q)
    return q


def _nj(arm):
    return len(arm.links) + 1


_K = _F.forward                                        # the compiled kernel, or None
_direct = None                                         # its entry point (_backend.forward.direct), once compiled
_GEOMETRY = "_forward_geometry"
_POSITION, _FRAME, _JACOBIAN = _F.POSITION, _F.FRAME, _F.JACOBIAN
_empty, _F64 = np.empty, np.dtype(np.float64)


def _geometry(arm):
    """The forward kernel's geometry array of ``arm`` (:func:`redkin._backend.forward.geometry`), cached on the arm
    beside its fields (as functools.cached_property stores; private: :func:`_one_configuration` passes it to the
    kernel), with the results' shapes of one configuration (the kernel's two dimensions) by ``what``.

    The first call compiles the kernel (or loads it from Numba's cache) and takes its entry point.
    """
    global _direct
    hit = arm.__dict__.get(_GEOMETRY)
    if hit is None:
        if _direct is None:
            _direct = _F.direct()
        g = _F.geometry(arm.base_height, arm.links, arm.lateral_offset, arm.radial_offset, arm.base_transform)
        shapes = ((1, 3), (4, 4), (3, len(arm.links) + 1))   # indexed by what: POSITION, FRAME, JACOBIAN = 0, 1, 2
        hit = arm.__dict__[_GEOMETRY] = (g, shapes)
    return hit[0]


_Fn = TypeVar("_Fn", bound=Callable[..., FloatArray])


def _one_configuration(what: int, shape: tuple[int, ...] | None = None) -> Callable[[_Fn], _Fn]:
    """Decorator: the function gets a fast path for one configuration, ``what`` (:mod:`redkin._backend.forward`) as
    a new array (of ``shape`` if given, else the kernel's two dimensions), and runs its own body for the rest.

    The common call: ``q`` a float64 (1 + n,) array, one call of the kernel's entry point
    (:func:`redkin._backend.forward.direct`, whose argument types these tests guarantee: an array
    of the builtin float64 dtype and one dimension; the kernel refuses other strides and sizes). Anything
    else (no kernel, another type, dtype, shape or layout, angles beyond +-2^20 rad, NaN; the arm's
    first call) runs the function, which checks and converts it (:func:`_many`). A decorator, not a helper
    the functions call: one Python call less (about 60 ns of a call of about 0.7 us).
    """
    def wrap(body: _Fn) -> _Fn:
        @functools.wraps(body)
        def fast(arm, q):
            try:
                g, shapes = arm._forward_geometry      # (AttributeError until _many's first call; without Numba)
                if q.ndim == 1 and q.dtype is _F64:    # (AttributeError: not an array)
                    out = _empty(shapes[what])
                    if _direct(g, q, what, out):
                        if shape is not None:
                            out.shape = shape
                        return out
            except (AttributeError, TypeError):        # (TypeError: an object with ndim and dtype, not an array)
                pass
            return body(arm, q)
        return cast(_Fn, fast)
    return wrap


def _many(arm, q, what, tail, twin):
    """``what`` of any ``q`` (..., 1 + n), checked, (..., *tail): the compiled kernel, or ``twin`` without it.

    :func:`_q`'s checks (real numbers, the shape; NaN and infinity raise; beyond +-2^20 rad
    reduced exactly); for the kernel the angles are made contiguous (it refuses angles beyond
    +-2^20 rad and NaN, which are then checked and reduced).
    """
    nj = len(arm.links) + 1
    if _K is None:
        return twin(arm, _q(q, nj))
    q = as_real(q, "q")
    if q.shape[-1:] != (nj,):
        raise ValueError(f"q must have shape (..., {nj}), got {q.shape}")
    q = np.ascontiguousarray(q)
    out = np.empty(q.shape[:-1] + tail)
    rows = out.reshape(-1, tail[-1])                    # (a view) the kernel's two dimensions
    g = _geometry(arm)
    if not _K(g, q.reshape(-1), what, rows):
        if not np.isfinite(q).all():
            raise ValueError("q contains NaN or infinity")
        _K(g, wrap(q).reshape(-1), what, rows)
    return out


def to_link(arm: ArmModel, p: FloatArray) -> FloatArray:
    """Points ``p`` (..., 3) in the base frame O to the frame of targets and results: ``T @ p`` (m).

    The identity (the same array) without a ``base_transform``.
    """
    T = arm.base_transform
    if T is None:
        return p
    return p @ T[:3, :3].T + T[:3, 3]


def _planar(arm, q):
    """Cumulative link angles and their cos/sin: q2, q2+q3, q2+q3+q4, ... (eq. 40)."""
    phi = np.cumsum(q[..., 1:], axis=-1)
    return phi, np.cos(phi), np.sin(phi)


def planar_position(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """End point (m, n) in the arm plane relative to the shoulder A, eq. (13).

    Returns ``(..., 2)``: m along the direction of q1, n up.

    Examples
    --------
    >>> from redkin import powercube
    >>> planar_position(powercube(), [0, 0, 0, 0])
    array([0.8, 0. ])
    """
    return _planar_position(arm, _q(q, _nj(arm)))


def _planar_position(arm, q):
    _, c, s = _planar(arm, q)
    L = np.asarray(arm.links)
    return np.stack([c @ L, s @ L], axis=-1)


@_one_configuration(_POSITION, (3,))
def position(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """End point D in the base frame, eqs. (12), (14), (15); with the offsets ``T @ Rz(q1) (m, d, l1 + n)``.

    Parameters
    ----------
    arm : Arm
    q : array_like, (..., 4) or (..., 1 + n)
        Joint angles (rad).

    Returns
    -------
    ndarray, (..., 3)
        x, y, z (m): eqs. (12), (14), (15); for n links eqs. (41)-(42).

    Examples
    --------
    >>> from redkin import powercube
    >>> position(powercube(), [0, 1.5707963267948966, 0, 0]).round(12)
    array([0. , 0. , 1.1])
    """
    return _many(arm, q, _POSITION, (3,), _position_numpy)


def _position_numpy(arm, q):
    """:func:`position` of checked ``q`` on NumPy arrays (the compiled kernel's twin)."""
    return to_link(arm, _position(arm, q))


def _position(arm, q):
    """The end point in the base frame O (before the base transform), (..., 3)."""
    mn = _planar_position(arm, q)
    m, n = mn[..., 0], mn[..., 1]
    d = arm.lateral_offset
    if arm.radial_offset != 0.0:
        m = m + arm.radial_offset
    if d != 0.0:
        c1, s1 = np.cos(q[..., 0]), np.sin(q[..., 0])
        return np.stack([m * c1 - d * s1, m * s1 + d * c1, arm.base_height + n], axis=-1)
    return np.stack([m * np.cos(q[..., 0]), m * np.sin(q[..., 0]), arm.base_height + n], axis=-1)


@_one_configuration(_FRAME)
def fk(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """Homogeneous transform of the end frame to the base, eq. (11).

    Returns ``(..., 4, 4)``. Columns: x5 = (c1 c234, s1 c234, s234) along the
    last link, y5 = (-c1 s234, -s1 s234, c234), z5 = (s1, -c1, 0) along the
    pitch axes, and the position of eq. (12) (with the lateral offset d:
    ``Rz(q1) (m, d, l1 + n)``); with a base transform, ``base_transform @`` that.

    Examples
    --------
    >>> from redkin import powercube
    >>> fk(powercube(), [0, 0, 0, 0])[:3, 3]
    array([0.8, 0. , 0.3])
    """
    return _many(arm, q, _FRAME, (4, 4), _fk_numpy)


def _fk_numpy(arm, q):
    """:func:`fk` of checked ``q`` on NumPy arrays (the compiled kernel's twin)."""
    c1, s1 = np.cos(q[..., 0]), np.sin(q[..., 0])
    phi, c, s = _planar(arm, q)
    c234, s234 = c[..., -1], s[..., -1]
    T = np.zeros(q.shape[:-1] + (4, 4))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 2] = c1 * c234, -c1 * s234, s1
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2] = s1 * c234, -s1 * s234, -c1
    T[..., 2, 0], T[..., 2, 1] = s234, c234
    T[..., :3, 3] = _position(arm, q)
    T[..., 3, 3] = 1.0
    if arm.base_transform is not None:                 # the end frame in the link frame: T_base @ T_O
        T = arm.base_transform @ T
    return T


def joint_positions(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """The points of Fig. 3: base O, shoulder A, elbow B, wrist C, end D.

    Returns ``(..., 5, 3)`` in the base frame (m); ``(..., n + 2, 3)`` for n links (every joint, then D).
    With a lateral offset d the shoulder and every later point lie in the chain
    plane, ``Rz(q1) (m_k, d, l1 + n_k)``, and O stays the base frame's origin
    on the yaw axis (the column O-A leans by atan(d / l1)); with a base
    transform the points are in the link frame (T @ p). These are the points
    of the obstacle capsules, the viewer and the figures.

    Examples
    --------
    >>> from redkin import powercube
    >>> joint_positions(powercube(), [0, 0, 0, 0])[:, 0].round(12)
    array([0. , 0. , 0.3, 0.6, 0.8])
    """
    q = _q(q, _nj(arm))
    _, c, s = _planar(arm, q)
    L = np.asarray(arm.links)
    m = np.concatenate([np.zeros(q.shape[:-1] + (2,)), np.cumsum(c * L, axis=-1)], axis=-1)
    n = np.concatenate([np.zeros(q.shape[:-1] + (2,)), np.cumsum(s * L, axis=-1)], axis=-1)
    n[..., 1:] += arm.base_height
    if arm.radial_offset != 0.0:
        m[..., 1:] += arm.radial_offset                 # A .. D: the shoulder a in front of the yaw axis
    c1, s1 = np.cos(q[..., 0])[..., None], np.sin(q[..., 0])[..., None]
    d = arm.lateral_offset
    if d == 0.0:
        return to_link(arm, np.stack([m * c1, m * s1, n], axis=-1))
    dd = np.zeros(m.shape)
    dd[..., 1:] = d                                     # O on the yaw axis; A .. D in the plane at d
    return to_link(arm, np.stack([m * c1 - dd * s1, m * s1 + dd * c1, n], axis=-1))


def planar_jacobian(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """Jacobian of (m, n) of eq. (13) with respect to (q2, q3, q4), ``(..., 2, 3)``; ``(..., 2, n)`` for n links."""
    return _planar_jacobian(arm, _q(q, _nj(arm)))


def _planar_jacobian(arm, q):
    _, c, s = _planar(arm, q)
    L = np.asarray(arm.links)
    # d/dq_j of sum_k L_k cos(phi_k) over k >= j: reversed cumulative sums
    dm = -np.flip(np.cumsum(np.flip(s * L, -1), -1), -1)
    dn = np.flip(np.cumsum(np.flip(c * L, -1), -1), -1)
    return np.stack([dm, dn], axis=-2)


@_one_configuration(_JACOBIAN)
def jacobian(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """Analytic position Jacobian dp/dq, eq. (17), ``(..., 3, 4)``; ``(..., 3, 1 + n)`` for n links.

    Replaces the paper's eq. (16), which drops the l4 terms and has sign
    errors (docs/errata.md, E3). With m, n of eq. (13) and c1, s1 = cos, sin q1:

    ``J[:, 0] = (-m s1, m c1, 0)``;
    ``J[:, j] = (c1 dm/dq_j, s1 dm/dq_j, dn/dq_j)`` for j = 2..4, where
    ``dm/dq_j = -sum_{k>=j} l_k sin(phi_k)``, ``dn/dq_j = sum_{k>=j} l_k cos(phi_k)``
    and ``phi_k = q2 + ... + q_k``. With the lateral offset d,
    ``J[:, 0] = (-m s1 - d c1, m c1 - d s1, 0)`` (= z x p; m + a with the radial offset a); with a base
    transform T every column is rotated by T's rotation.

    Examples
    --------
    >>> from redkin import powercube
    >>> jacobian(powercube(), [0, 0, 0, 0]).round(12) + 0.0
    array([[0. , 0. , 0. , 0. ],
           [0.8, 0. , 0. , 0. ],
           [0. , 0.8, 0.5, 0.2]])
    """
    return _many(arm, q, _JACOBIAN, (3, len(arm.links) + 1), _jacobian_numpy)


def _jacobian_numpy(arm, q):
    """:func:`jacobian` of checked ``q`` on NumPy arrays (the compiled kernel's twin)."""
    c1, s1 = np.cos(q[..., 0]), np.sin(q[..., 0])
    m = _planar_position(arm, q)[..., 0]
    if arm.radial_offset != 0.0:
        m = m + arm.radial_offset
    Jp = _planar_jacobian(arm, q)
    J = np.empty(q.shape[:-1] + (3, q.shape[-1]))
    d = arm.lateral_offset
    if d == 0.0:
        J[..., 0, 0], J[..., 1, 0], J[..., 2, 0] = -m * s1, m * c1, 0.0
    else:
        J[..., 0, 0], J[..., 1, 0], J[..., 2, 0] = -m * s1 - d * c1, m * c1 - d * s1, 0.0
    J[..., 0, 1:] = c1[..., None] * Jp[..., 0, :]
    J[..., 1, 1:] = s1[..., None] * Jp[..., 0, :]
    J[..., 2, 1:] = Jp[..., 1, :]
    if arm.base_transform is not None:
        J = arm.base_transform[:3, :3] @ J
    return J


def manipulability(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """Yoshikawa manipulability ``sqrt(det(J J^T))``, eq. (45), ``(...)``.

    Computed in closed form: column 1 of J is orthogonal to the others, so
    ``det(J J^T) = m^2 det(Jp Jp^T)`` with Jp the 2x3 planar Jacobian. The same
    with the offsets: the lateral offset adds to column 1 a part along the pitch
    plane's m direction, which lies in the span of the other columns (the
    Gram determinant keeps ``m^2``), and the base transform rotates J. Equal to
    the product of the three singular values of J (eq. 46 corrected: singular
    values, not eigenvalues; docs/errata.md, E8). Unit: m^3.

    Examples
    --------
    >>> from redkin import powercube
    >>> float(manipulability(powercube(), [0, 0, 0, 0]))
    0.0
    """
    q = _q(q, _nj(arm))
    m = _planar_position(arm, q)[..., 0]
    if arm.radial_offset != 0.0:
        m = m + arm.radial_offset                        # column 1 has the end point's distance a + m from the axis
    Jp = _planar_jacobian(arm, q)
    a, b = Jp[..., 0, :], Jp[..., 1, :]
    det2 = np.einsum("...i,...i", a, a) * np.einsum("...i,...i", b, b) - np.einsum("...i,...i", a, b) ** 2
    return np.abs(m) * np.sqrt(np.maximum(det2, 0.0))


def singular_values(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """Singular values of J, descending, ``(..., 3)`` (eq. 46, corrected)."""
    return np.linalg.svd(jacobian(arm, q), compute_uv=False)  # type: ignore[return-value]  # float64 in, float64 out


def null_space(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """Unit vector spanning ker J: the self-motion direction, ``(..., 4)``.

    For an arm of n != 3 links: ``(..., n - 2, 1 + n)``, orthonormal rows spanning
    the planar self-motions (from the SVD of the planar Jacobian; the sign of each row is not continuous).

    Self-motion keeps q1 fixed: the vector is ``(0, n)`` with n the cross
    product of the two rows (dm/dq, dn/dq) of the planar Jacobian, normalised.
    Written in the links' relative angles it has no cancellation:
    ``n = (l3 l4 sin q4, -(l2 l4 sin(q3+q4) + l3 l4 sin q4), l2 l3 sin q3 + l2 l4 sin(q3+q4))``,
    so it stays accurate next to the aligned-links singularity. Its
    orientation is continuous in q. Where the kernel is not one-dimensional
    (all three links aligned, n = 0 to rounding) the vector is NaN. On the
    base axis (m = 0) the kernel is two-dimensional; the vector returned is
    still the planar self-motion direction.

    Examples
    --------
    >>> from redkin import powercube
    >>> import numpy as np
    >>> q = [0.2, 0.3, -0.6, 0.9]
    >>> bool(np.allclose(jacobian(powercube(), q) @ null_space(powercube(), q), 0))
    True
    """
    q = _q(q, _nj(arm))
    if len(arm.links) != 3:
        return _null_space_n(arm, q)
    l2, l3, l4 = arm.links
    s3, s4 = np.sin(q[..., 2]), np.sin(q[..., 3])
    s34 = s3 * np.cos(q[..., 3]) + np.cos(q[..., 2]) * s4   # sin(q3 + q4) without rounding q3 + q4
    n = np.stack([l3 * l4 * s4, -(l2 * l4 * s34 + l3 * l4 * s4), l2 * l3 * s3 + l2 * l4 * s34], axis=-1)
    big = np.abs(n).max(axis=-1, keepdims=True)          # scale first: |n|^2 may underflow
    with np.errstate(invalid="ignore", divide="ignore"):
        n = np.where(big > 0, n / big, np.nan)
        n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    return np.concatenate([np.where(np.isnan(n[..., :1]), np.nan, 0.0), n], axis=-1)


def _null_space_n(arm, q):
    """n links: an orthonormal basis of the planar self-motions, ``(..., n - 2, 1 + n)`` (rows; q1 component 0).

    The right singular vectors of the 2 x n planar Jacobian beyond its rank 2
    (at a singularity, rank 1, the basis still has n - 2 rows: the kernel has
    one dimension more and one of its directions is left out).
    """
    Jp = _planar_jacobian(arm, q)
    _, _, vt = np.linalg.svd(Jp)                         # (..., n, n)
    basis = vt[..., 2:, :]
    return np.concatenate([np.zeros(basis.shape[:-1] + (1,)), basis], axis=-1)


def redundant_angle(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """The redundant angle eps = q2 + q3 + q4 (+ ... : the last link's angle phi_n) of configurations q, wrapped to (-pi, pi] (rad), ``(...)``.

    The sum is taken of the exactly reduced joint angles (:func:`redkin.wrap`), so
    it is finite and right to a few ulps for any finite q (``q2 + q3 + q4`` itself
    loses digits for large q and overflows for q = 1e308).

    Examples
    --------
    >>> from redkin import powercube
    >>> float(redundant_angle(powercube(), [0.0, 0.5, -0.25, 0.25]))
    0.5
    >>> bool(abs(redundant_angle(powercube(), [1e308] * 4)) <= np.pi)
    True
    """
    return wrap(wrap(_q_any(arm, q)[..., 1:]).sum(axis=-1))


def _q_any(arm, q) -> FloatArray:
    return as_joints(q) if len(arm.links) == 3 else _q(q, _nj(arm))

"""Closed-form inverse kinematics, every branch, eqs. (19)-(39) corrected.

For a target p = (x, y, z) and a redundant angle eps (the angle of the last link
to the horizontal, eq. 33), each branch ``(base, elbow)`` gives at most one
configuration:

* ``base=+1``: q1 = atan2(y, x) (eq. 35 with atan2), the end point in front of
  the base, m = +sqrt(x^2 + y^2) >= 0 in eq. (13);
  ``base=-1``: q1 + pi, the arm reaching back over its own axis, m <= 0.
* The wrist C = (x'', y'') - l4 (cos eps, sin eps) (eqs. 36-39).
* ``cos q3 = (S^2 - l2^2 - l3^2) / (2 l2 l3)`` with S = |AC| (eqs. 29-31,
  corrected: arccos, not arctan, and ``- x'^2 - y'^2``) decides reach;
  ``elbow=+1`` takes q3 >= 0, ``elbow=-1`` q3 <= 0.
* The angles themselves are taken with atan2 against the triangle's doubled
  area ``K = l2 l3 sin|q3|`` (Heron's formula, factored):
  ``|q3| = atan2(K, (S^2 - l2^2 - l3^2)/2)`` and the angle at the shoulder
  ``alpha = atan2(K, (S^2 + l2^2 - l3^2)/2)`` (eq. 27), so that
  ``q2 = atan2(y', x') - elbow * alpha`` (eqs. 19, 28). This equals the paper's
  arccos forms but keeps full accuracy at full stretch and with the wrist near
  the shoulder, where arccos loses half the digits.
* ``q4 = eps - q2 - q3`` (eq. 34).

Angles are wrapped to (-pi, pi]; where that value is outside a joint's limits
an equivalent value +-2 pi inside them is used; if none exists the branch is
invalid and its status names the joint.

Offsets (issue 20). A target is given in the link frame; with the arm's
``base_transform`` T it is first taken to the base frame O, ``p_O = T^-1 p``.
With the ``lateral_offset`` d the chain plane lies at ``Rz(q1) (., d, .)``, so
with ``r = hypot(x, y)`` the planar reach is ``rho = sqrt(r^2 - d^2)``:
``base=+1`` has ``m = +rho`` and ``q1 = atan2(y, x) - asin(d / r)``, ``base=-1``
has ``m = -rho`` and ``q1 = atan2(y, x) + asin(d / r) + pi`` (turning the plane
through pi puts the offset on the other side of the axis). With the
``radial_offset`` a (the shoulder a in front of the yaw axis along the arm) q1 is
the same and the end point lies at ``m - a`` from the shoulder. A target inside the
offset cylinder (r < |d|) is out of reach on every branch
(``Status.INSIDE_OFFSET``); q1 is never free for d != 0.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from .._backend import ik as K
from .._backend import solve as B
from .._numeric import TAU, WRAP_FAST_BOUND, as_points, as_real, wrap, wrap_float
from .._typing import ArrayLike, FloatArray
from .solution import BRANCHES, DEFAULT_BRANCH, INVALID, TOO_FAR_BIT, IKSolution, Status, branch_index, describe, \
    new_solution, parse_branch

if TYPE_CHECKING:
    from ..models.arm import ArmModel

__all__ = ["Status", "IKSolution", "ik", "ik_all", "planar_ik", "Shortfall", "shortfall", "BRANCHES", "DEFAULT_BRANCH", "branch_index",
           "to_base", "planar_target",
           "parse_branch", "describe", "wrap", "INVALID", "TOO_FAR_BIT", "REACH_TOL", "LIMIT_TOL", "SHOULDER_TOL"]


#: |cos q3| may exceed 1 by this much (rounding) and still count as reachable.
REACH_TOL = K.REACH_TOL
#: A joint may exceed a limit by this much (rad, rounding); it is then clipped onto the limit.
LIMIT_TOL = K.LIMIT_TOL
#: S (|AC|, m) at or below this fraction of l2 + l3 counts as the wrist at the shoulder.
SHOULDER_TOL = K.SHOULDER_TOL

_BOUND = WRAP_FAST_BOUND
_SCALARS = frozenset((float, int, np.float64))
_F64 = np.dtype(np.float64)


def to_base(arm: ArmModel, p: FloatArray) -> FloatArray:
    """Targets ``p`` (..., 3) in the link frame to the arm's base frame O: ``T^-1 p = R^T (p - t)`` (m).

    The same array without a ``base_transform``.
    """
    T = arm.base_transform
    if T is None:
        return p
    if p.shape == (3,) or p.shape == (1, 3):         # one target: plain floats, the same operations
        x, y, z = p.reshape(3).tolist()
        a0, a1, a2, b0, b1, b2, c0, c1, c2, t0, t1, t2 = _inverse_floats(T)
        u, v, w = x - t0, y - t1, z - t2
        return np.array(((u * a0 + v * a1) + w * a2, (u * b0 + v * b1) + w * b2,
                         (u * c0 + v * c1) + w * c2)).reshape(p.shape)
    if p.dtype == np.float64 and p.ndim >= 2:         # the compiled pass: one loop, no temporaries
        out = K.base_points(np.ascontiguousarray(p.reshape(-1, 3)), np.array(_inverse_floats(T)))
        if out is not None:
            return out.reshape(p.shape)
    u = p - T[:3, 3]
    # x'_j = (u0 R0j + u1 R1j) + u2 R2j: the operations, in the order, of the one-target path (the same floats)
    return (u[..., 0:1] * T[0, :3] + u[..., 1:2] * T[1, :3]) + u[..., 2:3] * T[2, :3]


_INVERSES: dict = {}


def _inverse_floats(T):
    """A base transform as 12 plain floats for T^-1 (R column-major, i.e. R^T row-major, then t), cached."""
    hit = _INVERSES.get(id(T))
    if hit is not None and hit[0] is T:
        return hit[1]
    v = tuple(T[:3, :3].T.ravel().tolist()) + tuple(T[:3, 3].tolist())
    if len(_INVERSES) >= 16:
        _INVERSES.clear()
    _INVERSES[id(T)] = (T, v)           # holds T, so its id is not reused while cached
    return v


def planar_target(arm, p, base):
    """(m, n) of targets ``p`` (..., 3) in O (after :func:`to_base`) in the chain plane of branch ``base``, and q1.

    ``m = base * rho - a`` with ``rho = sqrt(r^2 - d^2)`` (``r = hypot(x, y)``; rho = r
    for d = 0; NaN inside the offset cylinder r < |d|; a the radial offset), ``n = z - l1`` (m);
    q1 (rad, unwrapped): ``atan2(y, x)`` (+ pi for base -1) for d = 0, else
    ``atan2(y, x) -+ atan2(d, rho)`` (+ pi for base -1).
    """
    x, y = p[..., 0], p[..., 1]
    r = np.hypot(x, y)
    d, ar = arm.lateral_offset, arm.radial_offset
    th = np.arctan2(y, x)
    if d == 0.0:
        m = base * r if ar == 0.0 else base * r - ar
        return m, p[..., 2] - arm.base_height, th + (0.0 if base > 0 else math.pi)
    ad = abs(d)
    with np.errstate(invalid="ignore"):
        rho = np.where(r < ad * (1.0 - K.OFFSET_TOL), np.nan, np.sqrt(np.maximum((r - ad) * (r + ad), 0.0)))
    a = np.arctan2(d, rho)
    m = base * rho if ar == 0.0 else base * rho - ar
    return m, p[..., 2] - arm.base_height, (th - a) if base > 0 else (th + a + math.pi)


def _finite(a):
    """All of ``a`` finite; large arrays by their sum (one pass, no temporary array): NaN, inf and inf - inf
    make it non-finite, so a finite sum proves every value finite; only a sum that overflows (or a non-finite
    value) takes the exact check."""
    if a.size > 4096:
        with np.errstate(over="ignore", invalid="ignore"):
            if math.isfinite(a.sum()):
                return True
    return bool(np.isfinite(a).all())


def _angles(v, name):
    """An angle argument (eps or a hint) as float64, finite; values beyond +-2^20 rad reduced exactly by wrap."""
    a = as_real(v, name)
    if a.ndim == 0:
        f = float(a)
        if -_BOUND <= f <= _BOUND:
            return a
        if not math.isfinite(f):
            raise ValueError(f"{name} contains NaN or infinity")
        return np.asarray(wrap_float(f))
    if a.size and not (a.min() >= -_BOUND and a.max() <= _BOUND):      # NaN fails both
        if not np.isfinite(a).all():
            raise ValueError(f"{name} contains NaN or infinity")
        a = wrap(a)
    return a


def prepare(arm, p, phi, q1, q2):
    """Validate and flatten the inputs: (batch shape, P (N, 3), PHI (N, n - 2), H1, H2 (N,)), views where possible.

    ``phi`` is the checked redundant angles of :func:`redundant` (..., n - 2). Every check of
    the public functions: real numbers (complex, strings and bools raise InputTypeError, a
    TypeError), shapes, finiteness; the hints beyond +-2^20 rad are reduced exactly
    (:func:`redkin.wrap`) so that the kernel's own reduction is exact. The inputs are never modified.
    """
    p = as_real(p, "p")
    if p.ndim == 0 or p.shape[-1] != 3:
        raise ValueError(f"p must have shape (..., 3), got {p.shape}")
    if p.size and not _finite(p):
        raise ValueError("p contains NaN or infinity")
    p = to_base(arm, p)                                   # the target in the base frame O (issue 20)
    q1 = _angles(arm.default_hints[0] if q1 is None else q1, "q1_hint")
    q2 = _angles(arm.default_hints[1] if q2 is None else q2, "q2_hint")
    d = phi.shape[-1]
    if p.ndim == 1 and phi.ndim == 1 and not (q1.ndim or q2.ndim):      # one target: no broadcasting to do
        return (), p.reshape(1, 3), phi.reshape(1, d), q1.reshape(1), q2.reshape(1)
    shape = p.shape[:-1]
    if phi.ndim > 1 or q1.ndim or q2.ndim:
        try:
            shape = np.broadcast_shapes(shape, phi.shape[:-1], q1.shape, q2.shape)
        except ValueError:
            raise ValueError(f"p {p.shape}, the redundant angles {phi.shape[:-1]} and the hints do not "
                             f"broadcast") from None
    n = math.prod(shape)
    return shape, _spread(p, shape, n, (3,)), _spread(phi, shape, n, (d,)), _spread(q1, shape, n), _spread(q2, shape, n)


def _spread(v, shape, n, tail=()):
    """``v`` broadcast to ``shape + tail``, as (n, *tail): a view where ``v`` has that shape, a read-only view of
    stride 0 where ``v`` is one value for every target (a hint, a scalar eps: the lean kernel takes it as that one
    value, with no array of n to fill and read; the general kernel makes it contiguous), else a new C-contiguous
    array filled in one pass (the kernels' layout: no second copy)."""
    if v.shape == shape + tail:
        return v.reshape((n,) + tail)
    if v.ndim == len(tail):
        return np.broadcast_to(v, (n,) + tail)
    out = np.empty((n,) + tail)
    out.reshape(shape + tail)[...] = v
    return out


def redundant(arm, eps, phi):
    """The redundant angles (..., n - 2) rad, checked: ``phi``, or for n = 3 eps (...) as (..., 1).

    For n = 3, eps and ``phi`` are the same angle (a scalar ``phi`` or one of shape (..., 1));
    an arm of n != 3 links takes ``phi`` (none for n = 2). Values beyond +-2^20 rad are reduced
    exactly (:func:`redkin.wrap`).
    """
    n = len(arm.links)
    if phi is not None and eps is not None:
        raise ValueError("give eps or phi, not both")
    if phi is None:
        if n == 3:
            return _angles(eps, "eps")[..., None]
        if eps is not None:
            raise ValueError(f"an arm of {n} links takes phi= (..., {n - 2}), the absolute angles of links 3..{n} "
                             f"(rad), not eps")
        if n == 2:
            return np.zeros(0)
        raise ValueError(f"an arm of {n} links needs phi (..., {n - 2}): the absolute angles of links 3..{n} (rad)")
    a = _angles(phi, "phi")
    if a.ndim == 0 and n == 3:
        a = a[None]
    if a.ndim == 0 or a.shape[-1] != n - 2:
        raise ValueError(f"phi must have shape (..., {n - 2}) for an arm of {n} links (the absolute angles of links "
                         f"3..{n}, rad), got shape {a.shape}")
    return a


def _scalar_angle(v, default):
    """A scalar eps or hint as a float within +-2^20 (reduced exactly beyond), or None if not a plain finite scalar."""
    if v is None:
        return default
    if type(v) not in _SCALARS:
        return None
    if type(v) is int:
        try:
            f = float(v)
        except OverflowError:
            return None
    else:
        f = v
    if -_BOUND <= f <= _BOUND:
        return f
    return wrap_float(f) if math.isfinite(f) else None


def plain_point(p):
    """``(x, y, z)`` as floats of one finite target given as a (3,) float64 array or 3 plain reals, else None.

    None sends everything else (NaN and infinity too) to the general checks, which raise their errors.
    """
    tp = type(p)
    if tp is np.ndarray:
        if p.shape != (3,) or p.dtype is not _F64:  # (a float64 dtype that is not the builtin one: the general path)
            return None
        x, y, z = p.tolist()
    elif tp is list or tp is tuple:
        if len(p) != 3:
            return None
        x, y, z = p
        if type(x) is not float or type(y) is not float or type(z) is not float:
            if not (type(x) in _SCALARS and type(y) in _SCALARS and type(z) in _SCALARS):
                return None
            try:
                x, y, z = float(x), float(y), float(z)
            except OverflowError:
                return None
    else:
        return None
    if x - x + y - y + z - z != 0.0:                  # NaN or infinity
        return None
    return x, y, z


def _one(arm, p, eps, q1, q2, sel, phi=None):
    """The single-target path: p a list, tuple or (3,) float64 array, eps (or for n = 3 ``phi``: one plain
    scalar or a list or tuple of one) and the hints plain scalars.

    Returns the IKSolution, or None where the inputs are anything else or the
    backend has no single-target kernel for this arm (the general path then
    checks them and raises its errors). Same checks as :func:`prepare`: every value a real, finite float (bools, strings and
    complex values are not plain scalars, so they go to the general path).
    """
    if phi is not None:                               # n = 3: phi is eps (one angle); eps and phi: the checked path
        if eps is not None or len(arm.links) != 3:
            return None
        eps = phi[0] if (type(phi) is tuple or type(phi) is list) and len(phi) == 1 else phi
    e = eps if type(eps) is float and -_BOUND <= eps <= _BOUND else _scalar_angle(eps, None)
    if e is None:
        return None
    try:
        geo, (h1, h2), Ti, call = arm._ik_one         # (AttributeError until the arm's first call)
    except AttributeError:
        geo, call = arm.packed, B.single(arm.packed)
        T = arm.base_transform
        Ti = None if T is None else _inverse_floats(T)
        arm.__dict__["_ik_one"] = (geo, arm.default_hints, Ti, call)   # beside its fields, as cached_property stores
        h1, h2 = arm.default_hints
    if call is None:
        return None
    if q1 is not None:
        h1 = _scalar_angle(q1, h1)
    if q2 is not None:
        h2 = _scalar_angle(q2, h2)
    if h1 is None or h2 is None:
        return None
    v = plain_point(p)
    if v is None:
        return None
    x, y, z = v
    if Ti is not None:                                # the target in the base frame O: T^-1 p
        a0, a1, a2, b0, b1, b2, c0, c1, c2, t0, t1, t2 = Ti
        u, v, w = x - t0, y - t1, z - t2
        x, y, z = (u * a0 + v * a1) + w * a2, (u * b0 + v * b1) + w * b2, (u * c0 + v * c1) + w * c2
    Q, ST, OK = call(geo, x, y, z, e, h1, h2, sel)
    return new_solution(Q, OK, ST, BRANCHES if sel < 0 else _ONE_BRANCH[sel])


_ONE = B.solve_one is not None      # the compiled single-target kernel is there
_ONE_BRANCH = tuple((b,) for b in BRANCHES)
#: (base, elbow) -> the branch's index in BRANCHES (a dict of ints: 1.0 and NumPy ints hash alike, bools are refused)
_SELECT = {b: k for k, b in enumerate(BRANCHES)}


def _view(a, shape, name):
    """``a`` reshaped to ``shape`` without a copy (ValueError naming the argument if that needs one)."""
    v = a.view()
    try:
        v.shape = shape
    except AttributeError:
        raise ValueError(f"out {name} cannot be written through a reshape (not a view); "
                         f"pass C-contiguous arrays or an earlier IKSolution") from None
    return v


def _out_buffers(out, shape, n, inputs):
    """The kernel's views (O (4, 4, n), ST (4, n)) of the caller's ``out`` arrays, and the ok view (n, 4)."""
    if isinstance(out, IKSolution):
        if out.branches != BRANCHES:
            raise ValueError("out must be an IKSolution of ik_all (all four branches)")
        q, ok, st = out.q, out.ok, out.status
    else:
        try:
            q, ok, st = out
        except (TypeError, ValueError):
            raise ValueError("out must be an IKSolution of ik_all or a tuple (q, ok, status)") from None
    for name, a, dt, sh in (("q", q, np.float64, shape + (4, 4)), ("ok", ok, np.bool_, shape + (4,)),
                            ("status", st, np.uint8, shape + (4,))):
        if not isinstance(a, np.ndarray) or a.dtype != dt or a.shape != sh:
            got = f"{a.dtype} {a.shape}" if isinstance(a, np.ndarray) else type(a).__name__
            raise ValueError(f"out {name} must be a {np.dtype(dt).name} array of shape {sh}, got {got}")
        if not a.flags.writeable:
            raise ValueError(f"out {name} is read-only")
        if any(np.may_share_memory(a, b) for b in inputs):
            raise ValueError(f"out {name} overlaps an input")
    if np.may_share_memory(q, ok) or np.may_share_memory(q, st) or np.may_share_memory(ok, st):
        raise ValueError("out arrays overlap each other")
    O = _view(q, (n, 4, 4), "q").transpose(1, 2, 0)
    ST = _view(st, (n, 4), "status").T
    return (O, ST), _view(ok, (n, 4), "ok"), (q, ok, st)


def ik_all(arm: ArmModel, p: ArrayLike, eps: ArrayLike | None = None, q1_hint: ArrayLike | None = None,
           q2_hint: ArrayLike | None = None, *, out: IKSolution | tuple | None = None,
           phi: ArrayLike | None = None) -> IKSolution:
    """All four IK branches for targets ``p`` at redundant angles ``eps``.

    The one IK entry for every n. For an arm of n != 3 links (eqs. 40-42) give
    ``phi`` (..., n - 2), the absolute angles of links 3..n (rad), instead of eps
    (``status`` is then uint16). For n = 3 ``phi`` (..., 1) or a scalar is eps. The
    backend chooses the kernel (:mod:`redkin._backend.solve`: the lean one for n = 3).

    Parameters
    ----------
    arm : Arm
    p : array_like, (..., 3)
        End point D in the base frame (m).
    eps : array_like
        Redundant angle eps = q2 + q3 + q4 (rad), broadcast against ``p[..., 0]``.
        Any finite value: it is reduced exactly mod 2 pi (:func:`redkin.wrap`),
        so eps = 1e16 is the angle ``wrap(1e16)``, to rounding.
    q1_hint, q2_hint : array_like, optional
        Values (rad) for a free joint: q1 where the target is on the base axis
        (x = y = 0), q2 where the wrist is at the shoulder. Default
        ``arm.default_hints``: 0, or the nearest limit where 0 is outside the
        joint's limits. Broadcast against ``p[..., 0]``.
    out : IKSolution or (q, ok, status), optional
        Arrays to write the result into, for callers in a loop: an earlier
        result of ``ik_all`` with the same batch shape (fastest: its layout is
        the kernel's), or three writable arrays: ``q`` float64 (..., 4, 4),
        ``ok`` bool (..., 4), ``status`` uint8 (..., 4) (any layout that a
        reshape to (n, 4, 4) / (n, 4) can view; C-contiguous arrays are fine,
        but are written through one more copy). They must not overlap the inputs
        or each other. The returned IKSolution holds these same arrays.

    Returns
    -------
    IKSolution
        ``q`` (..., 4, 1 + n) with branches in :data:`BRANCHES` order,
        ``ok`` and ``status`` (..., 4).

    Raises
    ------
    TypeError
        (:class:`redkin._numeric.InputTypeError`, also a ValueError) for
        complex, string, bool or other non-real inputs.
    ValueError
        For NaN or infinity, shapes that do not broadcast, or unusable ``out``.

    Notes
    -----
    One target with scalar eps (p a list, tuple or (3,) float64 array) takes a
    lean path: the same checks on plain floats and one compiled call.

    Examples
    --------
    >>> from redkin import powercube
    >>> arm = powercube()
    >>> sol = ik_all(arm, [0.45, 0.0, 0.35], -1.0)
    >>> sol.ok.tolist()
    [True, True, True, True]
    >>> bool(np.allclose(arm.position(sol.q[0]), [0.45, 0, 0.35]))
    True
    """
    if out is None and _ONE:
        sol = _one(arm, p, eps, q1_hint, q2_hint, -1, phi)
        if sol is not None:
            return sol
    return _solve(arm, p, eps, phi, q1_hint, q2_hint, None, out)


def _solve(arm, p, eps, phi, q1_hint, q2_hint, branch, out):
    """The general path of :func:`ik_all` and :func:`ik`, every n: check, flatten, run the backend's kernel."""
    geo = arm.packed
    if out is not None and not B.lean(geo):
        raise ValueError(f"out= is for arms of 3 links; this arm has {len(arm.links)}")
    shape, *args = prepare(arm, p, redundant(arm, eps, phi), q1_hint, q2_hint)
    if out is None:
        Q, ST = B.solve(geo, *args, branch)
        if branch is None:
            return new_solution(Q.reshape(shape + Q.shape[1:]), (ST < TOO_FAR_BIT).reshape(shape + (4,)),
                                ST.reshape(shape + (4,)), BRANCHES)
        return new_solution(Q.reshape(shape + Q.shape[1:]), (ST < TOO_FAR_BIT).reshape(shape), ST.reshape(shape),
                            (BRANCHES[branch],))
    bufs, okv, (q, ok, st) = _out_buffers(out, shape, args[0].shape[0], args)
    _, STv = B.solve(geo, *args, None, bufs)
    np.less(STv, TOO_FAR_BIT, out=okv)
    return new_solution(q, ok, st, BRANCHES)


def ik(arm: ArmModel, p: ArrayLike, eps: ArrayLike | None = None, base: int = +1, elbow: int = +1,
       q1_hint: ArrayLike | None = None, q2_hint: ArrayLike | None = None, *,
       phi: ArrayLike | None = None) -> IKSolution:
    """One IK branch ``(base, elbow)``; see :func:`ik_all` and the module docstring.

    Returns an :class:`IKSolution` with ``q`` (..., 1 + n) and ``ok``, ``status`` (...).

    Examples
    --------
    >>> from redkin import powercube
    >>> sol = ik(powercube(), [0.45, 0.0, 0.35], -1.0, base=+1, elbow=-1)
    >>> bool(sol.ok), round(float(sol.q[2]), 6)
    (True, -1.656596)
    """
    try:
        k = _SELECT.get((base, elbow))
    except TypeError:                                 # unhashable: not +-1
        k = None
    if k is None or type(base) is bool or type(elbow) is bool:
        raise ValueError(f"base and elbow must each be +1 or -1, got base={base!r}, elbow={elbow!r}")
    if _ONE:
        sol = _one(arm, p, eps, q1_hint, q2_hint, k, phi)
        if sol is not None:
            return sol
    return _solve(arm, p, eps, phi, q1_hint, q2_hint, k, None)


def planar_ik(arm: ArmModel, p: ArrayLike, eps: ArrayLike, base: int = +1, elbow: int = +1) -> FloatArray:
    """q2, q3, q4 of one branch before wrapping and limits, with the reach clipped, ``(..., 3)`` rad.

    The same formulas as :func:`ik` (eqs. 27-34 with atan2 and Heron's area),
    but continuous in eps and defined out of reach (the angles of the nearest
    reachable triangle: the links aligned or folded), for evaluating the joints
    at the exact ends of a feasible interval, where rounding may put the point
    just outside ``ik``'s tolerances. ``p`` (..., 3) m, ``eps`` (...) rad.

    Examples
    --------
    >>> from redkin import powercube
    >>> q = planar_ik(powercube(), [0.45, 0.0, 0.35], -1.0, elbow=-1)
    >>> bool(np.allclose(q, ik(powercube(), [0.45, 0, 0.35], -1.0, elbow=-1).q[1:]))
    True
    """
    p = to_base(arm, as_points(p))
    eps = _angles(eps, "eps")                    # beyond +-2^20 rad reduced exactly (continuity is moot there)
    l2, l3, l4 = arm.links
    m, n, _ = planar_target(arm, p, base)
    xp, yp = m - l4 * np.cos(eps), n - l4 * np.sin(eps)
    _, _, a3, alpha, phi = K.elbow_angles(l2, l3, xp, yp)
    q3 = elbow * a3
    q2 = phi - elbow * alpha
    return np.stack(np.broadcast_arrays(q2, q3, eps - q2 - q3), axis=-1)


class Shortfall(NamedTuple):
    """How far one branch is from valid at one target (:func:`shortfall`); SI units."""

    q: np.ndarray | None        #: (4,) rad: the branch's angles wrapped to (-pi, pi], before the limits; None out of reach
    reach_excess: float | None  #: m: how far the wrist C is outside the reachable annulus; None if reachable
    limit_excess: np.ndarray    #: (4,) rad: per joint, the distance of its nearest equivalent (+-2 pi) to the limits


def shortfall(arm: ArmModel, p: ArrayLike, eps: ArrayLike, base: int = +1, elbow: int = +1,
              q1_hint: float | None = None) -> Shortfall:
    """Why a branch is invalid at one target ``p`` (3,) (m) and ``eps`` (rad), in numbers.

    Out of reach (eqs. 29-31): ``reach_excess`` = |AC| - (l2 + l3), or
    |l2 - l3| - |AC| (m), or inside the offset cylinder |d| - hypot(x, y), and ``q`` None. Otherwise ``q`` are the angles of
    eqs. (27)-(35) (:func:`planar_ik`, q1 from atan2 or the hint) wrapped to
    (-pi, pi], and ``limit_excess[j]`` is how far q_j (or an equivalent +-2 pi)
    lies outside joint j's limits, 0 inside them.

    Examples
    --------
    >>> from redkin import powercube
    >>> s = shortfall(powercube("lwa"), [0.45, 0.0, 0.35], -1.0, base=+1, elbow=+1)
    >>> s.reach_excess is None, s.limit_excess.round(4).tolist()
    (True, [0.0, 0.0, 0.0, 0.4265])
    """
    p = as_points(p)
    if p.shape != (3,):
        raise ValueError(f"p must have shape (3,), got {p.shape}")
    e = float(wrap(as_real(eps, "eps")))
    l2, l3, l4 = arm.links
    pO = to_base(arm, p)
    if arm.lateral_offset == 0.0 and arm.radial_offset == 0.0:
        m, n, q1 = base * math.hypot(pO[0], pO[1]), pO[2] - arm.base_height, math.atan2(pO[1], pO[0])
        q1 += 0.0 if base > 0 else math.pi
    else:
        m, n, q1 = (float(v) for v in planar_target(arm, pO, base))
    if m != m:                                    # inside the offset cylinder: how far inside (m)
        return Shortfall(None, abs(arm.lateral_offset) - math.hypot(pO[0], pO[1]), np.zeros(4))
    S = math.hypot(m - l4 * math.cos(e), n - l4 * math.sin(e))
    excess = max(S - (l2 + l3), abs(l2 - l3) - S)
    if excess > REACH_TOL * (l2 + l3):
        return Shortfall(None, excess, np.zeros(4))
    if pO[0] == 0 and pO[1] == 0 and arm.lateral_offset == 0.0:
        q1 = (arm.default_hints[0] if q1_hint is None else float(q1_hint)) + (0.0 if base > 0 else math.pi)
    q = wrap(np.concatenate([[q1], planar_ik(arm, p, e, base, elbow)]))
    cands = q[:, None] + TAU * np.arange(-2, 3)
    lo, hi = arm.limits[:, :1], arm.limits[:, 1:]
    d = np.maximum(0.0, np.maximum(lo - cands, cands - hi)).min(axis=1)
    return Shortfall(q, None, np.where(d <= LIMIT_TOL, 0.0, d))

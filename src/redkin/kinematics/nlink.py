"""Inverse kinematics of an arm of n planar links, "in segments" (paper eqs. 40-42, made exact).

An arm of n links (:class:`redkin.models.ArmModel` with ``len(links) == n``)
has 1 + n joints and n - 2 redundant parameters. redkin takes them as the
absolute angles ``phi = (phi_3, ..., phi_n)`` of links 3..n to the horizontal
(rad; eq. 40: ``phi_i = q2 + ... + q_{i+1}``), so that for n = 3, ``phi = (eps,)``.
For each branch ``(base, elbow)`` the solution is closed form:

1. peel links n, n-1, ..., 3 off the end point in the arm plane:
   ``(x', y') = (base * hypot(x, y), z - l1) - sum_{k=3..n} l_k (cos phi_k, sin phi_k)``
   (eq. 41 read backwards; the base rotation of eq. 42 gives q1 = atan2(y, x), + pi for base -1);
2. the two-link cosine law for links 1 and 2 (eqs. 19-31, with atan2 and Heron's area as for n = 3);
3. ``q4 = phi_3 - q2 - q3`` and ``q_{k+1} = phi_k - phi_{k-1}`` for k = 4..n (eq. 40).

Every joint is wrapped and fitted into its limits as for n = 3; the status
bits (:class:`redkin.kinematics.Status`) are the same, with ``Q5_LIMIT`` ...
for the joints beyond q4 (status arrays are uint16). The kernel is
:func:`redkin._backend.nlink.solve_n` (compiled with Numba, and its NumPy twin).
:func:`redkin.kinematics.ik_all` is the one IK entry for every n (the backend runs
this kernel for n != 3 and the lean special kernel for n = 3);
:func:`ik_all_n` runs the general kernel on any n, n = 3 included, whose results
reproduce the special kernel's bit for bit (the tests check it).
"""
from __future__ import annotations

from typing import TYPE_CHECKING


import numpy as np

from .._backend import solve as B
from .._numeric import as_real, wrap
from .._typing import ArrayLike, FloatArray

if TYPE_CHECKING:
    from ..models.arm import ArmModel
from .inverse import planar_target, prepare, redundant, to_base
from .solution import BRANCHES, TOO_FAR_BIT, IKSolution

__all__ = ["ik_all_n", "planar_ik_n", "branch_of_n"]


def ik_all_n(arm: ArmModel, p: ArrayLike, phi: ArrayLike, q1_hint: ArrayLike | None = None,
             q2_hint: ArrayLike | None = None, branch: int | None = None, backend: str | None = None) -> IKSolution:
    """Every IK branch of an n-link arm (any n >= 2, n = 3 included) at the link angles ``phi``.

    Parameters
    ----------
    arm : ArmModel or Arm
        Any number n of planar links.
    p : array_like, (..., 3)
        End point in the base frame (m).
    phi : array_like, (..., n - 2)
        Absolute angles of links 3..n to the horizontal (rad); for n = 3 eps
        (a scalar or (..., 1)); ignored (may be None) for n = 2.
    q1_hint, q2_hint : array_like, optional
        The free joints on the base axis / with the wrist at the shoulder (rad),
        default ``arm.default_hints``.
    branch : int, optional
        None: all four branches in :data:`BRANCHES` order; 0-3: that one.
    backend : {None, "numpy"}
        ``"numpy"`` forces the NumPy twin (for tests and benchmarks).

    Returns
    -------
    IKSolution
        ``q`` (..., 4, 1 + n) (or (..., 1 + n) for one branch), ``ok``,
        ``status`` uint16 (bits of :class:`redkin.kinematics.Status`).

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> arm = ArmModel(0.30, (0.30, 0.30, 0.20, 0.15))
    >>> sol = ik_all_n(arm, [0.5, 0.1, 0.4], (-0.5, 0.3))
    >>> sol.ok.tolist()                       # base -1 is out of reach here
    [True, True, False, False]
    >>> from redkin.kinematics import position
    >>> bool(np.allclose(position(arm, sol.q[1]), [0.5, 0.1, 0.4], atol=1e-12))
    True
    """
    shape, P, PHI, H1, H2 = prepare(arm, p, redundant(arm, None, phi), q1_hint, q2_hint)
    Q, ST = B.general(arm.packed, P, PHI, H1, H2, branch, backend)
    nj = len(arm.links) + 1
    if branch is None:
        return IKSolution(Q.reshape(shape + (4, nj)), (ST < TOO_FAR_BIT).reshape(shape + (4,)),
                          ST.reshape(shape + (4,)), BRANCHES)
    return IKSolution(Q.reshape(shape + (nj,)), (ST < TOO_FAR_BIT).reshape(shape), ST.reshape(shape),
                      (BRANCHES[branch],))


def planar_ik_n(arm: ArmModel, p: ArrayLike, phi: ArrayLike, base: int = +1, elbow: int = +1) -> FloatArray:
    """q2 .. q_{1+n} of one branch before wrapping and limits, reach clipped, ``(..., n)`` rad.

    The n-link counterpart of :func:`redkin.kinematics.planar_ik` (continuous in
    phi; out of reach the angles of the nearest reachable triangle).

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> planar_ik_n(ArmModel(0.3, (0.3, 0.3, 0.2, 0.1)), [0.9, 0.0, 0.3], (0.0, 0.0)).round(6).tolist()
    [0.0, 0.0, 0.0, 0.0]
    """
    n = len(arm.links)
    p = np.asarray(as_real(p, "p"), dtype=float)
    phi = np.asarray(as_real(np.zeros(0) if phi is None else phi, "phi"), dtype=float)
    L = np.asarray(arm.links)
    m, z, _ = planar_target(arm, to_base(arm, p), base)   # m = base * sqrt(r^2 - d^2) with a lateral offset
    xp = m - (np.cos(phi) @ L[2:] if n > 2 else 0.0)
    yp = z - (np.sin(phi) @ L[2:] if n > 2 else 0.0)
    l2, l3 = L[0], L[1]
    S2 = xp * xp + yp * yp
    S = np.sqrt(S2)
    heron = ((l2 + l3) - S) * ((l2 + l3) + S) * (S - (l2 - l3)) * (S + (l2 - l3))
    area2 = 0.5 * np.sqrt(np.maximum(heron, 0.0))
    a3 = np.arctan2(area2, 0.5 * (S2 - l2 * l2 - l3 * l3))
    alpha = np.arctan2(area2, 0.5 * (S2 + l2 * l2 - l3 * l3))
    q2 = np.arctan2(yp, xp) - elbow * alpha
    q3 = elbow * a3
    absolute = [q2, q2 + q3] + [phi[..., k] for k in range(n - 2)]
    out = [absolute[0]] + [absolute[k] - absolute[k - 1] for k in range(1, n)]
    return np.stack(np.broadcast_arrays(*out), axis=-1)


def branch_of_n(arm: ArmModel, q: ArrayLike) -> tuple:
    """The IK branch ``(base, elbow)`` a configuration ``q`` (1 + n,) rad of an n-link arm is on.

    As :func:`redkin.redundancy.branch_of` for n = 3: ``base`` +1 where the end point
    is in front of the base in the arm plane of q1 (``sum_k l_k cos(phi_k) >= 0``),
    ``elbow`` the sign of q3 wrapped to (-pi, pi] (+1 at 0).

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> branch_of_n(ArmModel(0.3, (0.3, 0.3, 0.2, 0.15)), [0.0, 0.5, -1.0, 0.2, 0.1])
    (1, -1)
    """
    q = np.asarray(as_real(q, "q"), dtype=float)
    n = len(arm.links)
    if q.shape != (1 + n,):
        raise ValueError(f"q must have shape ({1 + n},) for an arm of {n} links, got {q.shape}")
    m = float(np.dot(np.asarray(arm.links, dtype=float), np.cos(np.cumsum(q[1:]))))
    return (1 if m >= 0 else -1, 1 if float(wrap(q[2])) >= 0 else -1)

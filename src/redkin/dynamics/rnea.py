"""Inverse dynamics by recursive Newton-Euler, and what follows from it (paper eq. 47's tau).

Every function takes the arm first and joint arrays of shape ``(..., n + 1)``
(rad, rad/s, rad/s^2; n the number of links), with any leading batch shape, and
returns N m (or kg m^2, J). The equation of motion is

    tau = M(q) qdd + c(q, qd) + g(q)

with gravity ``GRAVITY`` along the world's -z: -z of the base frame O, or with a
``base_transform`` of rotation R (a tilted yaw axis) ``-R^T e_z`` in O. The kernel is :mod:`redkin._backend.rnea`
(compiled with Numba; hand-written for a yaw + parallel-pitch chain: 1-2 M
samples/s per core, see benchmarks/bench_dynamics.py). No joint friction,
damping or motor inertia (armature): the simulator adds those on its own side.
"""
from __future__ import annotations

import numpy as np

from .._backend import rnea as _k
from .._numeric import as_real
from .._typing import ArrayLike, FloatArray
from ..models.arm import ArmModel
from .model import NO_GRAVITY, DynamicsModel, dynamics_model

__all__ = ["rnea", "inverse_dynamics", "mass_matrix", "gravity_torque", "bias_torque", "kinetic_energy", "potential_energy"]


def _joints(v, n, name) -> FloatArray:
    a = as_real(v, name)
    if a.shape[-1:] != (n,):
        raise ValueError(f"{name} must have shape (..., {n}), got {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name} contains NaN or infinity")
    return a


def _run(model, q, qd, qdd, g):
    shape = np.broadcast_shapes(q.shape, qd.shape, qdd.shape)
    B = model.n_joints
    flat = [np.ascontiguousarray(np.broadcast_to(x, shape).reshape(-1, B), dtype=float) for x in (q, qd, qdd)]
    return _k.rnea(model._kernel_args[0], g, *flat).reshape(shape)   # (packed, writable: the dispatcher's fast path)


def rnea(model: DynamicsModel, q: FloatArray, qd: FloatArray, qdd: FloatArray, out: FloatArray | None = None,
         gravity: bool = True) -> FloatArray:
    """The fast path for loops (a controller): inverse dynamics of a :class:`DynamicsModel`, no input checks.

    ``q``, ``qd``, ``qdd`` C-contiguous float64 arrays (N, B); ``out`` an
    optional (N, B) float64 array written in place. Returns tau (N, B) (N m).

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.dynamics import dynamics_model
    >>> z = np.zeros((1, 4))
    >>> rnea(dynamics_model(powercube()), z, z, z).round(3).tolist()
    [[0.0, 62.877, 21.275, 3.118]]
    """
    P, g, g0 = model._kernel_args                      # (writable copies: the dispatcher types them faster)  # type: ignore[attr-defined]
    return _k.rnea(P, g if gravity else g0, q, qd, qdd, out)


def inverse_dynamics(arm: ArmModel, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, gravity: bool = True) -> FloatArray:
    """Joint torques that give ``qdd`` at ``(q, qd)``: recursive Newton-Euler (the tau of eq. 47).

    Parameters
    ----------
    arm : ArmModel
        Its ``inertia`` (payload included).
    q, qd, qdd : array_like, (..., n + 1)
        rad, rad/s, rad/s^2; broadcast together.
    gravity : bool
        False: without gravity (``M qdd + c``).

    Returns
    -------
    ndarray, (..., n + 1)
        N m; joint 1's about the vertical axis, the pitch joints' positive in
        the sense of a positive angle.

    Examples
    --------
    >>> from redkin import powercube
    >>> inverse_dynamics(powercube(), [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]).round(3)
    array([ 0.   , 62.877, 21.275,  3.118])
    """
    # One sample of float64 (n + 1,) arrays: one kernel call. AttributeError until the arm's first checked call
    # (no _rnea_args) and for inputs that are not arrays (no ndim, dtype); the kernel's 1: written, tau finite.
    try:
        P, g, g0, n = arm._rnea_args  # type: ignore[attr-defined]
        if q.ndim == qd.ndim == qdd.ndim == 1 and q.dtype is qd.dtype is qdd.dtype is _F64:  # type: ignore[union-attr]
            tau = _empty(n)
            if _direct(P, g if gravity else g0, q, qd, qdd, tau) == 1:  # type: ignore[misc]
                return tau
    except (AttributeError, TypeError):                   # (TypeError: an object with ndim and dtype, not an array)
        pass
    model = dynamics_model(arm)
    n = model.n_joints
    tau = _run(model, _joints(q, n, "q"), _joints(qd, n, "qd"), _joints(qdd, n, "qdd"),
               model.base_acceleration(gravity))
    if _k.rnea_serial is not None and _ARGS not in arm.__dict__:
        _one_sample(arm, model)
    return tau


_ARGS = "_rnea_args"
_F64, _empty = np.dtype(np.float64), np.empty
_direct = None                                            # the kernel's entry point (_backend.rnea.direct)


def _one_sample(arm, model):
    """Set up the one-sample call of :func:`inverse_dynamics` on ``arm``: ``arm._rnea_args`` = (P, g, g0, n) of its
    DynamicsModel (beside its fields, as functools.cached_property stores), and the kernel's entry point.

    That call passes the arrays it checked (ndarrays of dtype float64 and one dimension) to the kernel's entry
    point (:func:`redkin._backend.rnea.direct`), which returns 1 where it wrote a finite tau, else nothing to take
    (0 for any other size or stride, 2 where tau is not finite (a NaN or an infinity in the inputs gives a non-finite tau)); the checked
    path then raises its error or, for finite inputs, returns the same overflowed tau.
    """
    global _direct
    if _direct is None:
        _direct = _k.direct()
    arm.__dict__[_ARGS] = model._kernel_args + (model.n_joints,)


def gravity_torque(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """g(q): the torques that hold the arm still at q (N m), (..., n + 1). Joint 1's is 0 (vertical axis).

    Examples
    --------
    >>> from redkin import powercube
    >>> gravity_torque(powercube(), [0.3, 1.5707963267948966, 0, 0]).round(9).tolist()
    [0.0, 0.0, 0.0, 0.0]
    """
    model = dynamics_model(arm)
    q = _joints(q, model.n_joints, "q")
    z = np.zeros(q.shape)
    return _run(model, q, z, z, model.base_acceleration())


def bias_torque(arm: ArmModel, q: ArrayLike, qd: ArrayLike) -> FloatArray:
    """c(q, qd): Coriolis and centrifugal torques (N m), (..., n + 1); gravity not included.

    Examples
    --------
    >>> from redkin import powercube
    >>> (bias_torque(powercube(), [0, 0, 0, 0], [1.0, 0, 0, 0]).round(3) + 0.0).tolist()    # q1 spinning: no pitch torque
    [0.0, 0.0, 0.0, 0.0]
    """
    model = dynamics_model(arm)
    n = model.n_joints
    q, qd = _joints(q, n, "q"), _joints(qd, n, "qd")
    return _run(model, q, qd, np.zeros(np.broadcast_shapes(q.shape, qd.shape)), NO_GRAVITY)


def mass_matrix(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """M(q): the joint-space inertia matrix (kg m^2), (..., n + 1, n + 1), symmetric positive definite.

    Column j is the inverse dynamics at ``qd = 0``, ``qdd = e_j`` without gravity.

    Examples
    --------
    >>> from redkin import powercube
    >>> M = mass_matrix(powercube(), [0, 0.5, -1.0, 0.3])
    >>> M.shape, bool(np.allclose(M, M.T))
    ((4, 4), True)
    """
    model = dynamics_model(arm)
    n = model.n_joints
    q = _joints(q, n, "q")
    z = np.zeros(q.shape)
    E = np.eye(n)
    cols = [_run(model, q, z, np.broadcast_to(E[j], q.shape), NO_GRAVITY) for j in range(n)]
    M = np.stack(cols, axis=-1)
    return 0.5 * (M + np.swapaxes(M, -1, -2))


def kinetic_energy(arm: ArmModel, q: ArrayLike, qd: ArrayLike) -> FloatArray:
    """``qd^T M(q) qd / 2`` (J), (...).

    Examples
    --------
    >>> from redkin import powercube
    >>> float(kinetic_energy(powercube(), [0, 0, 0, 0], [0, 0, 0, 0]))
    0.0
    """
    model = dynamics_model(arm)
    qd = _joints(qd, model.n_joints, "qd")
    tau = _run(model, _joints(q, model.n_joints, "q"), np.zeros(qd.shape), qd, NO_GRAVITY)   # M qd
    return 0.5 * np.sum(tau * qd, axis=-1)


def potential_energy(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """Gravitational potential energy ``sum m_k g z_k`` (J) of the bodies' centres of mass above the base, (...).

    ``z_k`` is the height along the world's vertical (``up . p_k``, p_k in O: a tilted yaw axis counts).

    Examples
    --------
    >>> from redkin import powercube
    >>> round(float(potential_energy(powercube(), [0, 0, 0, 0])), 4)
    65.0583
    """
    from .model import merged_bodies
    model = dynamics_model(arm)
    q = _joints(q, model.n_joints, "q")
    theta = np.cumsum(q[..., 1:], axis=-1)
    base = merged_bodies(arm)
    s, c = np.sin(theta), np.cos(theta)
    # height of pitch body k's origin: l1 + sum_{j<k} l_j sin(theta_j); its com at (cx, cz) in the link plane
    links = np.array(arm.links)
    z0 = arm.base_height + np.concatenate([np.zeros(q.shape[:-1] + (1,)), np.cumsum(links * s, axis=-1)[..., :-1]],
                                          axis=-1)
    cx = np.array([b[1][0] for b in base[1:]])
    cz = np.array([b[1][2] for b in base[1:]])
    m = np.array([b[0] for b in base])
    z = z0 + cx * s + cz * c
    if model.up[2] == 1.0:                              # the yaw axis vertical: the heights alone
        return model.gravity * (m[0] * base[0][1][2] + np.sum(m[1:] * z, axis=-1))
    # a tilted yaw axis: up . p of every centre of mass, p = Rz(q1) (body-0 frame point)
    cy = np.array([b[1][1] for b in base[1:]])
    x0 = arm.radial_offset + np.concatenate([np.zeros(q.shape[:-1] + (1,)), np.cumsum(links * c, axis=-1)[..., :-1]],
                                            axis=-1)
    x, y = x0 + cx * c - cz * s, arm.lateral_offset + cy
    c0x, c0y, c0z = base[0][1]
    X = np.concatenate([np.full(q.shape[:-1] + (1,), c0x), x], axis=-1)
    Y = np.concatenate([np.full(q.shape[:-1] + (1,), c0y), np.broadcast_to(y, x.shape)], axis=-1)
    Z = np.concatenate([np.full(q.shape[:-1] + (1,), c0z), z], axis=-1)
    c1, s1 = np.cos(q[..., :1]), np.sin(q[..., :1])
    u = model.up
    h = u[0] * (c1 * X - s1 * Y) + u[1] * (s1 * X + c1 * Y) + u[2] * Z
    return model.gravity * np.sum(m * h, axis=-1)

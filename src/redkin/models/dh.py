"""Generic modified (Craig) Denavit-Hartenberg chains, paper eqs. (1)-(10).

A chain is a sequence of :class:`DHRow`; each row is the transform from frame
i-1 to frame i, ``Rot_x(alpha) Trans_x(a) Rot_z(theta) Trans_z(d)`` (eq. 5).
A row is either a revolute joint (``joint`` is the index of its entry in ``q``)
or fixed (``joint is None``; ``theta`` is then its constant angle). Locking a
joint at a value turns its row into a fixed row, which is how the paper turns
the 6-DOF PowerCube kit into its 4-DOF arm (joints 4 and 6 locked).

All functions take leading batch dimensions: ``q`` is ``(..., n_joints)`` and
transforms are ``(..., 4, 4)``.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .._numeric import as_real
from .._typing import ArrayLike, FloatArray

__all__ = ["DHRow", "Chain", "dh_transform"]


def dh_transform(a: ArrayLike, alpha: ArrayLike, d: ArrayLike, theta: ArrayLike) -> FloatArray:
    """Modified D-H link transform ``{}^{i-1}_i T``, eq. (5), corrected.

    Parameters
    ----------
    a, alpha, d, theta : array_like
        Link length a_{i-1} (m), twist alpha_{i-1} (rad), offset d_i (m) and
        joint angle theta_i (rad); broadcast against each other.

    Returns
    -------
    ndarray, shape ``broadcast(...) + (4, 4)``

    Notes
    -----
    The paper's eq. (5) prints the (3, 4) entry as ``-d_i cos(alpha)``; the
    product of eqs. (1)-(4) gives ``+d_i cos(alpha)`` (see docs/errata.md, E1).

    Examples
    --------
    >>> float(dh_transform(0.0, 0.0, 0.3, 0.0)[2, 3])
    0.3
    """
    a, alpha, d, theta = np.broadcast_arrays(*(as_real(v, n) for v, n in ((a, "a"), (alpha, "alpha"), (d, "d"),
                                                                          (theta, "theta"))))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    T = np.zeros(a.shape + (4, 4))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 3] = ct, -st, a
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2], T[..., 1, 3] = st * ca, ct * ca, -sa, -sa * d
    T[..., 2, 0], T[..., 2, 1], T[..., 2, 2], T[..., 2, 3] = st * sa, ct * sa, ca, ca * d
    T[..., 3, 3] = 1.0
    return T


@dataclass(frozen=True)
class DHRow:
    """One row of a modified D-H table (Table 1 layout).

    ``a`` = a_{i-1} (m), ``alpha`` = alpha_{i-1} (rad), ``d`` = d_i (m);
    ``joint`` is the index into ``q`` of this row's revolute joint, or ``None``
    for a fixed row whose angle is ``theta`` (rad). For a joint row, ``theta``
    is an offset added to ``q[joint]``.
    """

    a: float
    alpha: float
    d: float
    joint: int | None = None
    theta: float = 0.0

    def __repr__(self) -> str:
        j = "fixed" if self.joint is None else f"q[{self.joint}]"
        return f"DHRow(a={self.a:g}, alpha={np.degrees(self.alpha):g}deg, d={self.d:g}, {j}, theta={self.theta:g})"


@dataclass(frozen=True)
class Chain:
    """A serial chain of modified D-H rows.

    Examples
    --------
    >>> c = Chain((DHRow(0, 0, 0.3, 0), DHRow(0.5, 0, 0, None)))
    >>> c.n_joints
    1
    >>> c.fk([0.0])[:3, 3]
    array([0.5, 0. , 0.3])
    """

    rows: tuple[DHRow, ...]

    def __post_init__(self):
        object.__setattr__(self, "rows", tuple(self.rows))
        idx = sorted(r.joint for r in self.rows if r.joint is not None)
        if idx != list(range(len(idx))):
            raise ValueError(f"joint indices must be 0..n-1, each once; got {idx}")

    @property
    def n_joints(self) -> int:
        return sum(r.joint is not None for r in self.rows)

    def _angles(self, q) -> FloatArray:
        q = as_real(q, "q")                      # complex, strings, bools: TypeError
        if q.shape[-1:] != (self.n_joints,):
            raise ValueError(f"q must have shape (..., {self.n_joints}), got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise ValueError("q contains NaN or infinity")
        return q

    def frames(self, q: ArrayLike) -> FloatArray:
        """Transforms of every frame to the base, ``(..., n_rows, 4, 4)``."""
        q = self._angles(q)
        out = np.empty(q.shape[:-1] + (len(self.rows), 4, 4))
        T = np.broadcast_to(np.eye(4), q.shape[:-1] + (4, 4))
        for i, r in enumerate(self.rows):
            theta = r.theta if r.joint is None else q[..., r.joint] + r.theta
            T = T @ dh_transform(r.a, r.alpha, r.d, theta)
            out[..., i, :, :] = T
        return out

    def fk(self, q: ArrayLike) -> FloatArray:
        """End-frame transform ``{}^0_n T`` (the product of eq. 11), ``(..., 4, 4)``."""
        return self.frames(q)[..., -1, :, :]

    def lock(self, locked: dict[int, float]) -> "Chain":
        """A chain with the joints ``locked`` ({joint index: angle}) made fixed.

        The remaining joints keep their order and are renumbered 0..m-1. Locking turns a joint row
        into a fixed row with ``theta = offset + value``.
        """
        bad = set(locked) - {r.joint for r in self.rows if r.joint is not None}
        if bad:
            raise ValueError(f"no such joints to lock: {sorted(bad)}")
        kept = sorted(r.joint for r in self.rows if r.joint is not None and r.joint not in locked)
        new_index = {j: i for i, j in enumerate(kept)}
        rows = []
        for r in self.rows:
            if r.joint is None:
                rows.append(r)
            elif r.joint in locked:
                rows.append(replace(r, joint=None, theta=r.theta + float(locked[r.joint])))
            else:
                rows.append(replace(r, joint=new_index[r.joint]))
        return Chain(tuple(rows))

    def __repr__(self) -> str:
        body = "\n".join(f"  {r!r}" for r in self.rows)
        return f"Chain({self.n_joints} joints, {len(self.rows)} rows:\n{body})"

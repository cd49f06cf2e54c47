"""Inertial parameters of the arm's bodies: :class:`LinkInertia` (one rigid body) and :class:`Inertia` (the arm).

Body frames (what ``com`` and ``inertia`` are expressed in): every frame is the
base frame at q = 0. Body 0 turns with q1 about z, its origin at the base O.
Pitch body k (k = 1..n, joint q_{k+1}) has its origin on its joint axis (the
shoulder A for k = 1), x along the link towards the next joint, z up in the arm
plane at q = 0 and y along the joint axis; a positive joint angle raises the
link (it turns about -y). The payload is held at the end point D, its centre
of mass at ``com`` in the last link's frame shifted to D.

:func:`estimate` builds the PowerCube defaults (docs/dynamics.md says which
numbers are cited and which are estimates).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .._numeric import as_float, as_real
from .._typing import ArrayLike

__all__ = ["LinkInertia", "Inertia", "estimate", "default_torque_limits", "POWERCUBE_MASSES", "LINK_DENSITY",
           "MODULE_RADIUS", "LWA_EFFORTS"]

#: Joint effort limits (N m) of the 7 joints of SCHUNK's LWA in ipa320/schunk_modular_robotics
#: ``schunk_description/urdf/lwa/lwa.urdf.xacro`` (``<limit effort=...>`` of arm_1_joint..arm_7_joint).
LWA_EFFORTS = (370.0, 370.0, 176.0, 176.0, 41.6, 20.1, 9.6)

#: Moving masses (kg) of the rotating column (q1) and of the three pitch links of the paper's arm, from the
#: measured module masses in ipa320/schunk_modular_robotics ``schunk_description/urdf/lwa_extended/
#: lwa_extended.urdf.xacro`` (the commented ``<mass value=...>`` of arm_1..arm_7_link): q1 body = link 1
#: (5.9907); link l2 = links 2 + 3 (5.734939 + 4.214668); link l3 = links 4 + 5 (3.669819 + 2.313272);
#: link l4 = links 6 + 7 (2.057856 + 1.120198). Cited; how they are spread along a link is an estimate.
POWERCUBE_MASSES = (5.9907, 5.734939 + 4.214668, 3.669819 + 2.313272, 2.057856 + 1.120198)
#: kg/m of a pitch link when the arm does not have three links: the preset links' total mass over their
#: total length (0.8 m). An estimate.
LINK_DENSITY = sum(POWERCUBE_MASSES[1:]) / 0.8
#: Radius (m) of the solid cylinders that stand in for the modules and tubes. An estimate (PowerCube
#: PR 070-110 modules are 70-110 mm across).
MODULE_RADIUS = 0.05


def _vec3(v, name):
    a = np.array(as_real(v, name), dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be 3 finite numbers (m), got {v!r}")
    return tuple(float(x) + 0.0 for x in a)


@dataclass(frozen=True, eq=True)
class LinkInertia:
    """One rigid body: mass, centre of mass, rotational inertia about the centre of mass (immutable, equal by value).

    Parameters
    ----------
    mass : float
        kg, > 0.
    com : (3,) array_like
        Centre of mass (m) in the body frame (module docstring).
    inertia : (3, 3) or (6,) array_like
        Inertia tensor about the centre of mass (kg m^2) in the body frame, a
        symmetric positive-definite matrix or ``(ixx, iyy, izz, ixy, ixz, iyz)``.

    Examples
    --------
    >>> b = LinkInertia.cylinder(2.0, 0.3, 0.05)
    >>> b.com, round(float(b.matrix[1, 1]), 6)
    ((0.15, 0.0, 0.0), 0.01625)
    """

    mass: float
    com: tuple = (0.0, 0.0, 0.0)
    inertia: tuple = field(default=(0.0, 0.0, 0.0, 0.0, 0.0, 0.0))

    def __post_init__(self):
        m = as_float(self.mass, "mass")
        if not (math.isfinite(m) and m > 0):
            raise ValueError(f"mass must be > 0 (kg), got {self.mass!r}")
        com = _vec3(self.com, "com")
        I = np.array(as_real(self.inertia, "inertia"), dtype=float)
        if I.shape == (6,):
            ixx, iyy, izz, ixy, ixz, iyz = I
            I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        if I.shape != (3, 3) or not np.all(np.isfinite(I)):
            raise ValueError(f"inertia must be a (3, 3) matrix or 6 values (kg m^2), got shape {I.shape}")
        if not np.allclose(I, I.T, rtol=1e-12, atol=1e-15):
            raise ValueError("inertia must be symmetric")
        ev = np.linalg.eigvalsh(I)
        if not ev[0] > 0:
            raise ValueError(f"inertia must be positive definite (kg m^2), its eigenvalues are {ev.tolist()}")
        s = sorted(ev)
        if s[0] + s[1] < s[2] * (1 - 1e-9):
            raise ValueError(f"inertia violates the triangle inequality of a rigid body: eigenvalues {ev.tolist()}")
        object.__setattr__(self, "mass", m + 0.0)
        object.__setattr__(self, "com", com)
        vals = (I[0, 0], I[1, 1], I[2, 2], 0.5 * (I[0, 1] + I[1, 0]), 0.5 * (I[0, 2] + I[2, 0]), 0.5 * (I[1, 2] + I[2, 1]))
        object.__setattr__(self, "inertia", tuple(float(v) + 0.0 for v in vals))

    @property
    def matrix(self) -> np.ndarray:
        """The (3, 3) inertia tensor about the centre of mass (kg m^2), a new array."""
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])

    @classmethod
    def cylinder(cls, mass: float, length: float, radius: float, axis: str = "x", start: float = 0.0) -> LinkInertia:
        """A solid cylinder of ``length`` (m) along ``axis`` from ``start`` (m) on it, centred on the axis.

        Examples
        --------
        >>> LinkInertia.cylinder(1.0, 0.3, 0.05, axis="z").com
        (0.0, 0.0, 0.15)
        """
        k = "xyz".index(axis)
        ia = 0.5 * mass * radius ** 2
        it = mass * (3 * radius ** 2 + length ** 2) / 12
        d = [it, it, it]
        d[k] = ia
        com = [0.0, 0.0, 0.0]
        com[k] = start + 0.5 * length
        return cls(mass, com, (d[0], d[1], d[2], 0.0, 0.0, 0.0))  # type: ignore[arg-type]  # com: a list


@dataclass(frozen=True, eq=True)
class Inertia:
    """The inertial parameters of a whole arm: one :class:`LinkInertia` per body and an optional payload.

    Parameters
    ----------
    bodies : sequence of LinkInertia
        Body 0 (turning with q1) and the n pitch links, in order (n + 1 bodies).
    payload : LinkInertia, optional
        Held at the end point D; ``com`` relative to D in the last link's frame.

    Examples
    --------
    >>> from redkin import powercube
    >>> arm = powercube()
    >>> [round(b.mass, 3) for b in arm.inertia.bodies]
    [5.991, 9.95, 5.983, 3.178]
    >>> arm.inertia.with_payload(1.0).payload.mass
    1.0
    """

    bodies: tuple
    payload: LinkInertia | None = None

    def __post_init__(self):
        bodies = tuple(self.bodies)
        if len(bodies) < 2 or not all(isinstance(b, LinkInertia) for b in bodies):
            raise TypeError("bodies must be a sequence of at least two LinkInertia (body 0 and the pitch links)")
        if self.payload is not None and not isinstance(self.payload, LinkInertia):
            raise TypeError(f"payload must be a LinkInertia or None, got {self.payload!r}")
        object.__setattr__(self, "bodies", bodies)

    def with_payload(self, mass: float, com: ArrayLike = (0.0, 0.0, 0.0),
                     inertia: ArrayLike | None = None) -> "Inertia":
        """A copy holding a payload of ``mass`` (kg) at ``com`` (m, from D); default a 5 cm solid sphere.

        ``mass`` 0 (or None) removes the payload.
        """
        if mass is None or (not isinstance(mass, bool) and isinstance(mass, (int, float)) and mass == 0):
            return Inertia(self.bodies, None)
        m = as_float(mass, "mass")
        if not (math.isfinite(m) and m > 0):
            raise ValueError(f"payload mass must be >= 0 (kg), got {mass!r}")
        if inertia is None:
            i = 0.4 * m * 0.05 ** 2
            inertia = (i, i, i, 0.0, 0.0, 0.0)
        return Inertia(self.bodies, LinkInertia(m, com, inertia))  # type: ignore[arg-type]  # array_like: checked there

    @property
    def total_mass(self) -> float:
        """kg, bodies and payload."""
        return sum(b.mass for b in self.bodies) + (self.payload.mass if self.payload else 0.0)


def estimate(base_height: float, links: Sequence[float]) -> Inertia:
    """The default inertial parameters: PowerCube module masses on solid cylinders along the links (estimate).

    Body 0: :data:`POWERCUBE_MASSES` [0] on a vertical cylinder from the base to
    the shoulder. Pitch link k: its cited mass (three links) or
    :data:`LINK_DENSITY` x its length (any other number of links), spread as a
    solid cylinder of radius :data:`MODULE_RADIUS` along the link.

    Examples
    --------
    >>> round(float(estimate(0.3, (0.3, 0.3, 0.2)).bodies[1].matrix[2, 2]), 5)
    0.08084
    """
    links = tuple(float(v) for v in links)
    masses = POWERCUBE_MASSES[1:] if len(links) == 3 else tuple(LINK_DENSITY * v for v in links)
    h = abs(float(base_height)) or 0.1
    bodies = [LinkInertia.cylinder(POWERCUBE_MASSES[0], h, MODULE_RADIUS, axis="z",
                                   start=min(0.0, float(base_height)))]
    bodies += [LinkInertia.cylinder(m, length, MODULE_RADIUS, axis="x") for m, length in zip(masses, links)]
    return Inertia(tuple(bodies))


def default_torque_limits(n_links: int) -> tuple:
    """The default torque limits (N m) of an arm with ``n_links`` pitch links, from :data:`LWA_EFFORTS`.

    q1 (the base yaw module) takes the LWA's joint 1 (370); the pitch joints take
    the LWA's pitch joints 2, 4, 6 in order (370, 176, 20.1) — the same module
    sizes along the chain; pitch joints beyond the third take 20.1 (the wrist module's).

    Examples
    --------
    >>> default_torque_limits(3)
    (370.0, 370.0, 176.0, 20.1)
    """
    pitch = (LWA_EFFORTS[1], LWA_EFFORTS[3], LWA_EFFORTS[5])
    return (LWA_EFFORTS[0],) + tuple(pitch[min(k, 2)] for k in range(int(n_links)))

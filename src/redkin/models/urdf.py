"""URDF import and export of yaw + planar-chain arms.

:func:`read_tree` reads a URDF file into a :class:`redkin.models.structure.Tree`
(joints, link inertials) and :func:`load_chain` fits it with the one structure
detection of :mod:`redkin.models.structure` (shared with MJCF,
:mod:`redkin.models.mjcf`): a yaw joint with its axis anywhere in the base link
(``ArmModel.base_transform``), then parallel pitch joints whose plane may lie
beside the yaw axis (``ArmModel.lateral_offset``); signs, zeros, names and locks
become the arm's :class:`~redkin.models.convention.JointConvention`. Strict by
default; ``tol=`` accepts CAD rounding and records ``arm.model_error``.

The file is read strictly (the standard library's expat parser, no recovering
parser): a file that is not well-formed XML is refused naming its line and
column; so are an empty file, a root element other than ``<robot>``, a xacro
file (run ``xacro`` first), duplicate joint or link names, a joint whose parent
or child is not a link, a link that is the child of two joints, numbers that are
not numbers (an axis of 2 numbers, a NaN), and a joint limit with
``lower > upper``. Every refusal is a :class:`URDFStructureError` (a ValueError).
Semantics follow urdfdom: ``rpy`` is roll-pitch-yaw about the fixed x, y, z
axes (R = Rz(yaw) Ry(pitch) Rx(roll)); the default axis is (1, 0, 0); a
``continuous`` joint, or one without ``lower`` and ``upper``, gets [-pi, pi]; a
missing ``velocity`` is no speed limit (inf); the largest finite double (what
:func:`to_urdf` writes for "no limit", since urdfdom needs finite numbers) reads
back as inf.

Masses and inertias (the ``<inertial>`` of the links) become ``ArmModel.inertia``
in the body frames of :mod:`redkin.models.inertia` (see
:mod:`redkin.models.structure`): links on fixed and locked joints merge into the
body they ride on, side branches (a gripper) into the body they hang from with
their own joints held at zero, the tip and what hangs below it is the payload.
A negative or non-finite mass, a mass with no ``<inertia>``, a zero mass with a
non-zero inertia, and an inertia that is not a rigid body's are refused naming
the link; inertials that look like placeholders (a link below 0.05 kg, or a
zero inertia tensor) give a :class:`~redkin.models.structure.PlaceholderInertiaWarning`.
"""
from __future__ import annotations

import math
import os
import sys
from typing import Mapping
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .._io import atomic_file
from .arm import ArmModel, ArmT, joint_origins
from .structure import (AXIS_TOL, POINT_TOL, JointSpec, LoadedChain, StructureError, Tree, detect,
                        link_inertial)

__all__ = ["URDFStructureError", "UrdfChain", "read_tree", "load_chain", "from_urdf", "to_urdf", "urdf_text",
           "AXIS_TOL", "POINT_TOL", "DATA", "NO_LIMIT"]

#: The URDFs shipped with redkin (the paper's 4-DOF arm, a 5-link variant, a 7-joint LWA-like chain).
DATA = Path(__file__).parent / "data"
#: What :func:`to_urdf` writes for an unlimited speed or torque (urdfdom needs a finite number); read back as inf.
NO_LIMIT = sys.float_info.max

#: The refusal of a chain (a ValueError): the structure detection's error, under its URDF name.
URDFStructureError = StructureError
#: A URDF chain read as an arm (:class:`redkin.models.structure.LoadedChain`).
UrdfChain = LoadedChain

_XACRO = ("http://www.ros.org/wiki/xacro", "http://ros.org/wiki/xacro", "http://wiki.ros.org/xacro")
_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def _rpy(r, p, y):
    """urdfdom's rotation of ``rpy``: R = Rz(y) Ry(p) Rx(r) (fixed axes); exactly the identity at zero."""
    if r == p == y == 0.0:
        return np.eye(3)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _numbers(el, attr, n, where, default=None):
    """``n`` finite floats from the attribute ``attr`` of ``el`` (default when absent), or a URDFStructureError."""
    txt = None if el is None else el.get(attr)
    if txt is None:
        return default
    parts = txt.split()
    try:
        vals = [float(v) for v in parts]
    except ValueError:
        vals = None
    if vals is None or len(vals) != n or not all(math.isfinite(v) for v in vals):
        what = f"{n} finite numbers" if n > 1 else "a finite number"
        raise URDFStructureError(f"{where}: <{el.tag} {attr}=\"{txt}\"> must be {what}, got "
                                 f"{len(parts)} value{'s' if len(parts) != 1 else ''}"
                                 + ("" if vals is None or len(vals) != n else " that are not all finite"))
    return vals if n > 1 else vals[0]


def _origin(el, where):
    """The 4x4 transform of an ``<origin>`` element (identity when absent)."""
    T = np.eye(4)
    if el is not None:
        T[:3, 3] = _numbers(el, "xyz", 3, where, [0.0, 0.0, 0.0])
        T[:3, :3] = _rpy(*_numbers(el, "rpy", 3, where, [0.0, 0.0, 0.0]))
    return T


def _parse(path):
    """The root element of a well-formed URDF file; every unreadable file is a URDFStructureError."""
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise URDFStructureError(f"{path}: cannot read the file ({e.strerror or e})") from None
    if not data.strip():
        raise URDFStructureError(f"{path}: the file is empty, not a URDF")
    try:
        root = ET.fromstring(data)                 # expat: strict, no recovery
    except ET.ParseError as e:
        raise URDFStructureError(f"{path}: not well-formed XML ({e}); nothing was read") from None
    xacro = [el.tag for el in root.iter() if isinstance(el.tag, str) and el.tag.startswith("{")
             and el.tag[1:].split("}")[0] in _XACRO]
    exprs = any("${" in v or "$(" in v for el in root.iter() for v in el.attrib.values())
    if xacro or exprs:
        what = f"xacro:{xacro[0].split('}')[1]} elements" if xacro else "${...} / $(...) expressions"
        raise URDFStructureError(f"{path}: a xacro file ({what}), not a URDF: expand it first with "
                                 f"`xacro {Path(path).name} > robot.urdf` and load the output")
    if root.tag != "robot":
        raise URDFStructureError(f"{path}: the root element is <{root.tag}>, not <robot>: not a URDF")
    return root


def _named(root, tag, path):
    """``(name, element)`` of every ``<tag>`` of ``root``; URDFStructureError for a missing or repeated name."""
    seen = set()
    for k, el in enumerate(root.findall(tag)):
        nm = el.get("name")
        if not nm:
            raise URDFStructureError(f"{path}: <{tag}> number {k + 1} has no name")
        if nm in seen:
            raise URDFStructureError(f"{path}: two {tag}s are named {nm!r}")
        seen.add(nm)
        yield nm, el


def read_tree(path: str | os.PathLike) -> Tree:
    """The joints and link inertials of a URDF file, checked (module docstring).

    Examples
    --------
    >>> t = read_tree(DATA / "powercube_4dof.urdf")
    >>> [j.name for j in t.joints][:2], t.joints[1].limits
    (['arm_1_joint', 'arm_2_joint'], (-1.97, 1.97))
    """
    root = _parse(path)
    links, inertials = [], {}  # type: ignore[var-annotated]
    for nm, el in _named(root, "link", path):
        links.append(nm)
        ine = el.find("inertial")
        if ine is None:
            inertials[nm] = None
            continue
        where = f"{path}: link {nm!r}: <inertial>"
        mass = _numbers(ine.find("mass"), "value", 1, where)
        I_el = ine.find("inertia")
        I = None
        if I_el is not None:
            ixx, ixy, ixz, iyy, iyz, izz = (_numbers(I_el, a, 1, where, 0.0)
                                            for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
            I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        try:
            inertials[nm] = link_inertial(nm, mass, _origin(ine.find("origin"), where), I)
        except URDFStructureError as e:
            raise URDFStructureError(f"{path}: {e}") from None
    joints, parent_of = [], {}  # type: ignore[var-annotated]
    for nm, el in _named(root, "joint", path):
        jt = el.get("type")
        if jt not in _TYPES:
            raise URDFStructureError(f"{path}: joint {nm!r}: type {jt!r} is not a URDF joint type "
                                     f"({', '.join(_TYPES)})")
        ends = []
        for tag in ("parent", "child"):
            e = el.find(tag)  # type: ignore[misc]  # a new name, not the except clause's
            lk = None if e is None else e.get("link")
            if lk is None:
                raise URDFStructureError(f"{path}: joint {nm!r} has no <{tag} link=...>")
            if lk not in inertials:
                raise URDFStructureError(f"{path}: joint {nm!r}: its {tag} {lk!r} is not a <link> of the file")
            ends.append(lk)
        if ends[1] in parent_of:
            raise URDFStructureError(f"{path}: link {ends[1]!r} is the child of two joints ({parent_of[ends[1]]!r} "
                                     f"and {nm!r})")
        parent_of[ends[1]] = nm
        where = f"{path}: joint {nm!r}"
        axis = np.array(_numbers(el.find("axis"), "xyz", 3, where, [1.0, 0.0, 0.0]))
        if jt in ("revolute", "continuous", "prismatic") and not np.any(axis):
            raise URDFStructureError(f"{path}: joint {nm!r}: <axis xyz=\"{el.find('axis').get('xyz')}\"> has "
                                     f"zero length")
        lim = el.find("limit")
        limits = velocity = effort = None
        if lim is not None:
            lo, hi = _numbers(lim, "lower", 1, where), _numbers(lim, "upper", 1, where)
            if lo is not None and hi is not None:
                if lo > hi:
                    raise URDFStructureError(f"{path}: joint {nm!r}: <limit lower=\"{lim.get('lower')}\" "
                                             f"upper=\"{lim.get('upper')}\">: lower is above upper")
                limits = (lo, hi)
            velocity = _numbers(lim, "velocity", 1, where)
            effort = _numbers(lim, "effort", 1, where)
            velocity = math.inf if velocity == NO_LIMIT else velocity
            effort = math.inf if effort == NO_LIMIT else effort
        mimic = el.find("mimic")
        joints.append(JointSpec(nm, jt, ends[0], ends[1], _origin(el.find("origin"), where), axis, limits,
                                velocity, effort, None if mimic is None else mimic.get("joint")))
    return Tree(root.get("name") or "urdf", tuple(joints), inertials, source=str(path), links=tuple(links))


def load_chain(path: str | os.PathLike, base: str | None = None, tip: str | None = None,
               lock: Mapping[str, float] | None = None, name: str | None = None, tol: float | None = None) -> UrdfChain:
    """Read a URDF file as a yaw + planar-chain arm (:func:`redkin.models.structure.detect`).

    Parameters
    ----------
    path : str or Path
        The URDF file (plain URDF; a xacro file is refused: expand it first).
    base, tip : str, optional
        The links the chain runs between; default the root link and the only leaf
        (a branching tree needs ``tip``).
    lock : dict, optional
        ``{joint name: value}`` (rad, or m for a prismatic joint): joints held fixed,
        each on the chain, finite and within its limits.
    name : str, optional
        The arm's name; default the robot's name.
    tol : float, optional
        Accept the structure within ``tol`` (rad and m) and record ``arm.model_error``;
        default strict.

    Returns
    -------
    UrdfChain

    Raises
    ------
    URDFStructureError
        (a ValueError) naming the joint and the test it failed.

    Examples
    --------
    >>> ch = load_chain(DATA / "lwa_like_7dof.urdf", lock={"arm_3_joint": 0.0, "arm_5_joint": 0.0, "arm_7_joint": 0.0})
    >>> ch.arm.links, ch.joint_names[1], ch.signs[1], round(ch.offsets[1], 6)
    ((0.3, 0.3, 0.2), 'arm_2_joint', -1.0, 1.570796)
    >>> ch.body_links[1], ch.arm.torque_limits.tolist()       # two LWA modules merged into link l2
    (('arm_2_link', 'arm_3_link'), [370.0, 370.0, 176.0, 20.1])
    """
    return detect(read_tree(path), base, tip, lock, tol=tol, name=name)


def from_urdf(path: str | os.PathLike, base: str | None = None, tip: str | None = None,
              lock: Mapping[str, float] | None = None, cls: type[ArmT] = ArmModel,  # type: ignore[assignment]
              name: str | None = None,
              tol: float | None = None) -> ArmT:
    """The arm of a URDF chain (:func:`load_chain`), built as ``cls`` (``redkin.from_urdf`` passes ``redkin.Arm``).

    Examples
    --------
    >>> from_urdf(DATA / "powercube_5link.urdf").links
    (0.3, 0.25, 0.2, 0.15, 0.1)
    """
    a = load_chain(path, base, tip, lock, name, tol=tol).arm
    return a if cls is ArmModel else as_class(a, cls)  # type: ignore[return-value]  # a is an ArmModel


def as_class(arm, cls):
    """The same arm value built as ``cls`` (a subclass of ArmModel, e.g. ``redkin.Arm``)."""
    import dataclasses
    return cls(**{f.name: getattr(arm, f.name) for f in dataclasses.fields(ArmModel)})


def _inertial(link, body):
    """Write ``body`` (a LinkInertia, or None: nothing) as the ``<inertial>`` of the XML element ``link``."""
    if body is None:
        return
    el = ET.SubElement(link, "inertial")
    ET.SubElement(el, "origin", xyz=" ".join(repr(float(v)) for v in body.com), rpy="0.0 0.0 0.0")
    ET.SubElement(el, "mass", value=repr(float(body.mass)))
    ixx, iyy, izz, ixy, ixz, iyz = (repr(float(v)) for v in body.inertia)
    ET.SubElement(el, "inertia", ixx=ixx, ixy=ixy, ixz=ixz, iyy=iyy, iyz=iyz, izz=izz)


def _limit(v):
    """A speed or torque limit as URDF text: finite (inf is written as NO_LIMIT)."""
    return repr(NO_LIMIT if math.isinf(v) else float(v))


def _rpy_of(R):
    """``(roll, pitch, yaw)`` of a rotation matrix, the inverse of :func:`_rpy`."""
    return (math.atan2(R[2, 1], R[2, 2]), math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0])),
            math.atan2(R[1, 0], R[0, 0]))


def urdf_text(arm: ArmModel) -> str:
    """The URDF (XML text) of an arm in the model's own convention: zero pose = every link horizontal.

    Links ``base_link``, ``link_1`` .. ``link_{1+n}``, ``tool0``; joints ``joint_1``
    (yaw, axis +z, its origin the base transform: the pose of the model's base
    frame O in ``base_link``) .. ``joint_{1+n}`` (pitch, axis -y; ``joint_2`` at
    ``(0, d, l1)``, d the lateral offset), ``tool0_joint`` (fixed).
    Body k's inertial parameters (``arm.inertia``) are the ``<inertial>`` of
    ``link_{k+1}``, whose frame is the body frame; the payload's that of
    ``tool0`` (at the end point); ``effort`` = ``arm.torque_limits``.
    Numbers are written with ``repr`` (shortest round-trip form), so reading
    the file back gives the same floats; an infinite speed or torque limit is
    written as :data:`NO_LIMIT` (urdfdom, e.g. Pinocchio's parser, needs finite
    numbers), which :func:`read_tree` reads back as inf. The robot's joint
    convention is not written (the file is in the model's; ``arm.to_robot``).

    Examples
    --------
    >>> from redkin.models import powercube
    >>> '<mass value="5.9907" />' in urdf_text(powercube())
    True
    """
    rob = ET.Element("robot", name=arm.name)
    ET.SubElement(rob, "link", name="base_link")
    n = len(arm.links)
    xyz = joint_origins(arm)
    rpy = [(0.0, 0.0, 0.0)] * (n + 1)
    if arm.base_transform is not None:
        T = arm.base_transform
        xyz[0] = tuple(T[:3, 3])
        rpy[0] = _rpy_of(T[:3, :3])
    parent = "base_link"
    for j in range(n + 1):
        child = f"link_{j + 1}"
        _inertial(ET.SubElement(rob, "link", name=child), arm.inertia.bodies[j])
        jt = ET.SubElement(rob, "joint", name=f"joint_{j + 1}", type="revolute")
        ET.SubElement(jt, "parent", link=parent)
        ET.SubElement(jt, "child", link=child)
        ET.SubElement(jt, "origin", xyz=" ".join(map(repr, map(float, xyz[j]))),
                      rpy=" ".join(map(repr, map(float, rpy[j]))))
        ET.SubElement(jt, "axis", xyz="0.0 0.0 1.0" if j == 0 else "0.0 -1.0 0.0")
        lo, hi = arm.limits[j]
        ET.SubElement(jt, "limit", lower=repr(float(lo)), upper=repr(float(hi)),
                      velocity=_limit(arm.speed_limits[j]), effort=_limit(arm.torque_limits[j]))
        parent = child
    _inertial(ET.SubElement(rob, "link", name="tool0"), arm.inertia.payload)
    jt = ET.SubElement(rob, "joint", name="tool0_joint", type="fixed")
    ET.SubElement(jt, "parent", link=parent)
    ET.SubElement(jt, "child", link="tool0")
    ET.SubElement(jt, "origin", xyz=f"{float(arm.links[-1])!r} 0.0 0.0", rpy="0.0 0.0 0.0")
    ET.indent(rob)
    return '<?xml version="1.0"?>\n' + ET.tostring(rob, encoding="unicode") + "\n"


def to_urdf(arm: ArmModel, path: str | os.PathLike) -> Path:
    """Write :func:`urdf_text` of ``arm`` to ``path`` (atomically); :func:`from_urdf` reads back an equal arm."""
    path = Path(path)
    with atomic_file(path, "w") as f:
        f.write(urdf_text(arm))
    return path

"""MJCF import of yaw + planar-chain arms (MuJoCo's own parser and compiler, the ``sim`` extra).

:func:`read_tree` compiles the file with ``mujoco.MjModel.from_xml_path`` (so
includes, defaults, ``<compiler angle=...>``, ``euler``/``axisangle``/``quat``
orientations and ``autolimits`` mean what MuJoCo says they mean) and reads the
body and joint frames of the compiled model into the
:class:`redkin.models.structure.Tree` that :func:`redkin.models.structure.detect`
fits, the one structure detection shared with URDF. So MuJoCo Menagerie-style
models load like their URDFs.

The mapping: every body is a link (``world`` is the root); a body's pose in its
parent (``body_pos``, ``body_quat``) is a fixed transform; each of its joints
(hinge: revolute, slide: prismatic, ball and free: refused unless the chain
avoids them) turns about its axis through its anchor ``jnt_pos`` in the body
frame, in order (as MuJoCo applies them), with its value measured from
``qpos0`` (the joint's ``ref``). Sites are links too (fixed on their body), so a
site such as ``attachment_site`` can be the ``tip``. Limits are the joint
``range`` when limited (else [-pi, pi]); torque limits the joint's
``actuatorfrcrange`` or its actuator's ``forcerange`` times the gear; MJCF has
no speed limits (inf). A joint equality (``<equality><joint joint1=...>``) makes
``joint1`` a mimic joint. Masses and inertias are the compiled bodies'
(``body_mass``, ``body_ipos``, ``body_iquat``, ``body_inertia``).
"""
from __future__ import annotations

import os
from typing import Mapping

from pathlib import Path

import numpy as np

from .arm import ArmModel
from .structure import JointSpec, LoadedChain, StructureError, Tree, detect, link_inertial, rot

__all__ = ["read_tree", "load_chain", "from_mjcf"]


def _mujoco():
    try:
        import mujoco
    except ImportError as e:  # pragma: no cover - the sim extra is installed in the tests
        raise ImportError("MJCF import needs MuJoCo: pip install 'redkin[sim]'") from e
    return mujoco


def _quat(q):
    """Rotation matrix of a MuJoCo quaternion (w, x, y, z); exactly the identity for (1, 0, 0, 0)."""
    w, x, y, z = (float(v) for v in q)
    if (w, x, y, z) == (1.0, 0.0, 0.0, 0.0):
        return np.eye(3)
    n = w * w + x * x + y * y + z * z
    s = 2.0 / n
    return np.array([[1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
                     [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
                     [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)]])


def _pose(pos, quat):
    T = np.eye(4)
    T[:3, :3] = _quat(quat)
    T[:3, 3] = np.asarray(pos, dtype=float)
    return T


def _trans(v):
    T = np.eye(4)
    T[:3, 3] = v
    return T


def read_tree(path: str | os.PathLike) -> Tree:
    """The bodies, joints, sites and inertials of an MJCF file, compiled by MuJoCo (module docstring)."""
    mujoco = _mujoco()
    p = Path(path)
    if not p.is_file():
        raise StructureError(f"{path}: no such MJCF file")
    try:
        m = mujoco.MjModel.from_xml_path(str(p))
    except Exception as e:  # noqa: BLE001 - MuJoCo's parse/compile errors (ValueError, mujoco.FatalError)
        first = str(e).strip().splitlines()
        raise StructureError(f"{path}: MuJoCo cannot read it ({' '.join(first[:2]) or type(e).__name__})") from None
    name = lambda kind, i: mujoco.mj_id2name(m, kind, i)  # noqa: E731
    bodies = [name(mujoco.mjtObj.mjOBJ_BODY, i) or f"body{i}" for i in range(m.nbody)]
    types = {int(mujoco.mjtJoint.mjJNT_HINGE): "revolute", int(mujoco.mjtJoint.mjJNT_SLIDE): "prismatic",
             int(mujoco.mjtJoint.mjJNT_BALL): "ball", int(mujoco.mjtJoint.mjJNT_FREE): "floating"}
    mimic = {}
    for e in range(m.neq):  # type: ignore[misc]  # a new name, not the except clause's
        if int(m.eq_type[e]) == int(mujoco.mjtEq.mjEQ_JOINT) and int(m.eq_obj2id[e]) >= 0:
            mimic[int(m.eq_obj1id[e])] = name(mujoco.mjtObj.mjOBJ_JOINT, int(m.eq_obj2id[e]))
    effort = {}
    for a in range(m.nu):
        if int(m.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT) and m.actuator_forcelimited[a]:
            effort[int(m.actuator_trnid[a, 0])] = float(np.abs(m.actuator_forcerange[a]).max() *
                                                        abs(m.actuator_gear[a, 0]))
    inertials, links, joints = {}, list(bodies), []
    for b in range(m.nbody):
        mass = float(m.body_mass[b])
        O = _pose(m.body_ipos[b], m.body_iquat[b])
        inertials[bodies[b]] = None if b == 0 else link_inertial(bodies[b], mass, O, np.diag(m.body_inertia[b]))
        if b == 0:
            continue
        parent = bodies[int(m.body_parentid[b])]
        X = _pose(m.body_pos[b], m.body_quat[b])
        jids = [j for j in range(m.njnt) if int(m.jnt_bodyid[j]) == b]
        link = parent
        for k, j in enumerate(jids):
            jn = name(mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}"
            jt = types[int(m.jnt_type[j])]
            anchor = np.asarray(m.jnt_pos[j], dtype=float)
            axis = np.asarray(m.jnt_axis[j], dtype=float)
            ref = float(m.qpos0[m.jnt_qposadr[j]]) if jt in ("revolute", "prismatic") else 0.0
            origin = (X if k == 0 else np.eye(4)) @ _trans(anchor)
            if ref:
                M = np.eye(4)
                if jt == "revolute":
                    M[:3, :3] = rot(axis / np.linalg.norm(axis), -ref)
                else:
                    M[:3, 3] = -ref * axis / np.linalg.norm(axis)
                origin = origin @ M
            frac = getattr(m, "jnt_actfrclimited", None)
            eff = float(np.abs(m.jnt_actfrcrange[j]).max()) if frac is not None and frac[j] else effort.get(j)
            limits = (float(m.jnt_range[j, 0]), float(m.jnt_range[j, 1])) if m.jnt_limited[j] else None
            mid = f"{bodies[b]}:{jn}"
            joints.append(JointSpec(jn, jt, link, mid, origin, axis, limits, None, eff, mimic.get(j)))
            links.append(mid)
            inertials[mid] = None
            joints.append(JointSpec(f"{mid}:anchor", "fixed", mid, bodies[b] if k == len(jids) - 1 else
                                    f"{mid}:out", _trans(-anchor), np.zeros(3)))
            if k < len(jids) - 1:
                links.append(f"{mid}:out")
                inertials[f"{mid}:out"] = None
                link = f"{mid}:out"
        if not jids:
            joints.append(JointSpec(f"{bodies[b]}:weld", "fixed", parent, bodies[b], X, np.zeros(3)))
    taken = set(links)
    for s in range(m.nsite):
        sn = name(mujoco.mjtObj.mjOBJ_SITE, s)
        if not sn or sn in taken:
            continue
        links.append(sn)
        inertials[sn] = None
        joints.append(JointSpec(f"{sn}:site", "fixed", bodies[int(m.site_bodyid[s])], sn,
                                _pose(m.site_pos[s], m.site_quat[s]), np.zeros(3)))
    model = m.names[:m.names.index(b"\0")].decode() if m.names else ""
    return Tree(model or p.stem, tuple(joints), inertials, source=str(path), links=tuple(links))


def load_chain(path: str | os.PathLike, base: str | None = None, tip: str | None = None,
               lock: Mapping[str, float] | None = None, name: str | None = None,
               tol: float | None = None) -> LoadedChain:
    """Read an MJCF file as a yaw + planar-chain arm (:func:`redkin.models.structure.detect`).

    ``base``/``tip``: body (or site) names, default the world and the only leaf;
    ``lock``: ``{joint name: value}``; ``tol``: as :func:`redkin.models.urdf.load_chain`.
    """
    return detect(read_tree(path), base, tip, lock, tol=tol, name=name)


def from_mjcf(path, base=None, tip=None, lock=None, cls=ArmModel, name=None, tol=None):
    """The arm of an MJCF chain (:func:`load_chain`), built as ``cls`` (``redkin.from_mjcf`` passes ``redkin.Arm``).

    Examples
    --------
    >>> from redkin.models.urdf import DATA
    >>> from_mjcf(DATA / "powercube_4dof.xml").links
    (0.3, 0.3, 0.2)
    """
    from .urdf import as_class
    a = load_chain(path, base, tip, lock, name, tol=tol).arm
    return a if cls is ArmModel else as_class(a, cls)



"""Every constraint a trajectory was asked to meet, checked per sample: the flags and the violations.

A :class:`redkin.planning.Trajectory` is checked against the kinds of :data:`KINDS`
that apply to it (:func:`checked`):

* ``limits`` — always: the sample has a configuration within the joint limits
  (the IK succeeded on the branch; ``Trajectory.valid``);
* ``speed`` — where ``arm.speed_limits`` is finite: ``|q̇_j| <= limit_j``;
* ``accel`` — where ``arm.accel_limits`` is finite (default inf: not checked): ``|q̈_j| <= limit_j``;
* ``torque`` — with ``track(..., torque_limits=True)``: ``|tau_j| <= arm.torque_limits_j``
  (inverse dynamics, :mod:`redkin.dynamics`);
* ``collision`` — with ``obstacles=``: every link capsule at least ``margin`` from every
  obstacle (``params["margin"]``); a value below 0 is a collision, between 0 and the
  margin "within the margin";
* ``self_collision`` — with ``self_collision=True`` (track's default, every n):
  the self-clearance (:mod:`redkin.obstacles.selfcollision`) >= 0.

:func:`flags` gives one bool array per checked kind (True = meets), :func:`meets` their
conjunction (what a file's ``ok`` column holds), :func:`violations` the list of
:class:`Violation` (kind, joint or link, sample range, worst value and limit).
A sample without a configuration fails ``limits`` only; the other kinds are not
evaluated there.

Examples
--------
>>> from redkin import powercube, paths
>>> tr = powercube().track(paths.eq43(), 0.05, "constant", eps=-0.5)
>>> checked(tr)
('limits', 'speed', 'accel', 'self_collision')
>>> [str(v) for v in violations(tr)][:1]
['speed: q1, samples 30-36 (t 1.5-1.8 s), worst 2.441 rad/s (limit 2 rad/s)']
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._numeric import runs
from ..obstacles import FLOOR, LINK_NAMES, Scene
from ..obstacles.clearance import q_clearances
from ..obstacles.selfcollision import q_self_clearances, self_names
from .summary import span_reason

__all__ = ["KINDS", "Violation", "checked", "flags", "meets", "violations", "FLAG_COLUMNS", "headline"]

#: The kinds of constraint, in the order of the files' flag columns.
KINDS = ("limits", "speed", "accel", "torque", "collision", "self_collision")
#: The file column of each kind's flag.
FLAG_COLUMNS = {k: f"ok_{k}" for k in KINDS}


@dataclass(frozen=True)
class Violation:
    """One run of samples where one joint or link breaks one kind of constraint.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    where : str
        The joint (``"q2"``) or the link pair (``"link B-C (l3) / column O-A"``,
        ``"link A-B (l2) / obstacle 0 (sphere)"``); for ``limits`` the reason.
    start, stop : int
        The samples ``start .. stop - 1``.
    t_start, t_end : float
        s; the times of the first and last of them.
    worst : float
        The worst value there (rad/s, rad/s^2, N m; m for the clearances: the smallest); NaN for ``limits``.
    limit : float
        The bound it breaks (same unit); NaN for ``limits``.
    unit : str
    """

    kind: str
    where: str
    start: int
    stop: int
    t_start: float
    t_end: float
    worst: float
    limit: float
    unit: str = ""

    @property
    def samples(self) -> int:
        return self.stop - self.start

    def to_dict(self) -> dict:
        """JSON-ready (None for NaN)."""
        f = lambda v: None if not math.isfinite(v) else float(v)  # noqa: E731
        return {"kind": self.kind, "where": self.where, "start": self.start, "stop": self.stop,
                "t_start": self.t_start, "t_end": self.t_end, "worst": f(self.worst), "limit": f(self.limit),
                "unit": self.unit}

    def __str__(self):
        head = f"{self.kind}: {self.where}, samples {self.start}-{self.stop - 1} (t {self.t_start:g}-{self.t_end:g} s)"
        if math.isnan(self.worst):
            return head
        return f"{head}, worst {self.worst:.4g} {self.unit} (limit {self.limit:.4g} {self.unit})"


def _scene(tr):
    doc = tr.params.get("obstacles")
    return None if doc is None else Scene.from_dict(doc)


def checked(tr) -> tuple:
    """The kinds of :data:`KINDS` that trajectory ``tr`` was asked to meet (see the module docstring)."""
    arm = tr.arm
    out = ["limits"]
    if np.any(np.isfinite(arm.speed_limits)):
        out.append("speed")
    if np.any(np.isfinite(arm.accel_limits)):
        out.append("accel")
    if tr.params.get("torque_limits") is not None:
        out.append("torque")
    scene = _scene(tr)
    if scene is not None and len(scene):
        out.append("collision")
    if "self_collision" in tr.params:
        out.append("self_collision")
    if "file_flags" in tr.params:                        # read from a file: what it checked and we cannot redo
        out += [k for k in tr.params["file_flags"] if k not in out]
    return tuple(k for k in KINDS if k in out)


def _valid(tr):
    return tr.valid & np.all(np.isfinite(tr.q), axis=1)


def _per_joint(tr, values, limits, valid):
    """(N, J) bool: |values| <= limits where valid (True elsewhere)."""
    lim = np.broadcast_to(np.asarray(limits, dtype=float), values.shape[-1:])
    with np.errstate(invalid="ignore"):
        bad = valid[:, None] & (np.abs(np.nan_to_num(values, nan=0.0)) > lim)
    return ~bad


def _clearances(tr):
    """(obstacle clearances (N, 4, n) or None, their margin, self-clearances (N, P + n) or None); NaN where invalid."""
    valid = _valid(tr)
    q = np.where(valid[:, None], tr.q, 0.0)
    scene = _scene(tr)
    obs = None
    if scene is not None and len(scene):
        obs = np.where(valid[:, None, None], q_clearances(tr.arm, q, scene, tr.t), np.nan)
    own = None
    if "self_collision" in tr.params:
        own = np.where(valid[:, None], q_self_clearances(tr.arm, q, FLOOR if scene is None else scene.floor), np.nan)
    return obs, float(tr.params.get("margin", 0.0)), own


def _matrices(tr):
    """Per kind: (ok matrix (N, J) bool, values (N, J), limits (J,), names, unit, worst = max or min)."""
    valid = _valid(tr)
    kinds = checked(tr)
    arm = tr.arm
    names = [f"q{j + 1}" for j in range(tr.q.shape[-1])]
    out = {}
    if "speed" in kinds:
        out["speed"] = (_per_joint(tr, tr.qd, arm.speed_limits, valid), np.abs(tr.qd), np.asarray(arm.speed_limits),
                        names, "rad/s", np.max)
    if "accel" in kinds:
        out["accel"] = (_per_joint(tr, tr.qdd, arm.accel_limits, valid), np.abs(tr.qdd), np.asarray(arm.accel_limits),
                        names, "rad/s^2", np.max)
    if "torque" in kinds and "torque" not in tr.params.get("file_flags", {}):
        tau = tr.tau
        out["torque"] = (_per_joint(tr, tau, arm.torque_limits, valid), np.abs(tau), np.asarray(arm.torque_limits),
                         names, "N m", np.max)
    if "collision" in kinds or "self_collision" in kinds:
        obs, margin, own = _clearances(tr)
        if obs is not None:
            scene = _scene(tr)
            n = obs.shape[-1]
            vals = obs.reshape(obs.shape[0], -1)
            pair = [f"{LINK_NAMES[k]} / obstacle {j} ({scene[j].kind})" for k in range(4) for j in range(n)]
            ok = ~(valid[:, None] & ~(np.nan_to_num(vals, nan=np.inf) >= margin))
            out["collision"] = (ok, vals, np.full(vals.shape[1], margin), pair, "m", np.min)
        if own is not None:
            ok = ~(valid[:, None] & ~(np.nan_to_num(own, nan=np.inf) >= 0.0))
            out["self_collision"] = (ok, own, np.zeros(own.shape[1]), list(self_names(len(arm.links))), "m", np.min)
    return out


def flags(tr) -> dict:
    """One bool array (N,) per checked kind (:func:`checked`), True where the sample meets it.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> f = flags(powercube().track(paths.eq43(), 0.05))
    >>> sorted(f), bool(f["limits"].all())
    (['accel', 'limits', 'self_collision', 'speed'], True)
    """
    out = {"limits": np.asarray(tr.valid, dtype=bool).copy()}
    for kind, (ok, *_rest) in _matrices(tr).items():
        out[kind] = ok.all(axis=1)
    for kind, v in tr.params.get("file_flags", {}).items():
        if kind not in out:
            out[kind] = np.asarray(v, dtype=bool)
    return {k: out[k] for k in KINDS if k in out}


def meets(tr) -> np.ndarray:
    """(N,) bool: the sample meets every constraint the trajectory was asked to meet (all of :func:`flags`)."""
    f = flags(tr)
    return np.logical_and.reduce(list(f.values())) if f else np.ones(tr.t.size, dtype=bool)


def violations(tr) -> tuple:
    """Every :class:`Violation` of trajectory ``tr``: kind, joint or link, sample range, worst value and limit.

    In :data:`KINDS` order, then by joint or link, then by time. ``limits``: the
    runs of samples without a valid configuration, with the reason
    (:func:`redkin.planning.summary.span_reason`).
    """
    t = tr.t
    out = []
    for a, b in runs(~np.asarray(tr.valid, dtype=bool)):
        out.append(Violation("limits", span_reason(tr.status[a:b]), int(a), int(b), float(t[a]), float(t[b - 1]),
                             math.nan, math.nan))
    mats = _matrices(tr)
    for kind in KINDS:
        if kind in mats:
            ok, vals, lim, names, unit, worst = mats[kind]
            for j, name in enumerate(names):
                for a, b in runs(~ok[:, j]):
                    out.append(Violation(kind, name, int(a), int(b), float(t[a]), float(t[b - 1]),
                                         float(worst(vals[a:b, j])), float(lim[j]), unit))
        elif kind in tr.params.get("file_flags", {}):
            for a, b in runs(~np.asarray(tr.params["file_flags"][kind], dtype=bool)):
                out.append(Violation(kind, "(from the file)", int(a), int(b), float(t[a]), float(t[b - 1]),
                                     math.nan, math.nan))
    return tuple(out)


def headline(tr) -> str:
    """One line: how many samples fail which kinds (``""`` if every sample meets every constraint).

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> headline(powercube().track(paths.eq43(), 0.05, "constant", eps=-0.5))
    '61 of 61 samples violate a constraint (speed 14, accel 61, self_collision 61)'
    """
    f = flags(tr)
    bad = ~meets(tr)
    if not bad.any():
        return ""
    kinds = ", ".join(f"{k} {int(np.count_nonzero(~v))}" for k, v in f.items() if not v.all())
    return f"{int(bad.sum())} of {bad.size} samples violate a constraint ({kinds})"

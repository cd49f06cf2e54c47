"""The :class:`Trajectory` value: what :func:`redkin.planning.track` returns (paper §4).

A Trajectory holds the sampled joint trajectory of one IK branch: joint
angles, eps, finite-difference velocities and accelerations, validity with
reasons, the policy that chose eps and its parameters. It is immutable (its
arrays are read-only copies) and compares by value: arrays element by element
with NaN equal to NaN, the arm, the policy and the path by value (a path of a
user's callable by the identity of the callable). It can be pickled.
:meth:`Trajectory.report` and :meth:`Trajectory.summary` derive from it
(:mod:`redkin.planning.summary`).

Files (what a controller reads, and back):

* :meth:`Trajectory.to_csv` / :meth:`Trajectory.from_csv` — a plain CSV with
  the unit in every header cell (``t [s],q1 [rad],...``), radians or degrees,
  q, eps, q̇ and q̈ by default; times rounded to the decimals of the dt grid
  (``0.3``, not ``0.30000000000000004``); every other value with ``repr``
  (17 significant digits: in radians a file reads back bit for bit), or to
  ``digits`` significant digits. Written atomically.
* :meth:`Trajectory.to_json` / :meth:`Trajectory.from_json` — everything: the
  arrays, the arm, the path (its definition, for the built-in paths), the
  policy, the parameters; reads back a trajectory equal to the one written.
"""
from __future__ import annotations

import copy
import csv
import decimal
import functools
import importlib
import io
import json
import math
import os
import re
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import IO, Any, Mapping, Sequence

import numpy as np

from .._io import write_text
from .._numeric import TAU, runs, wrap
from .._numeric.differences import finite_difference
from .._typing import ArrayLike, Branch, RunningViewer
from ..kinematics import forward, inverse
from ..kinematics.nlink import branch_of_n
from ..models.arm import ArmModel
from ..models.convention import model_convention
from .torque import torque_of
from ..obstacles import FLOOR, Scene, self_clearance
from ..obstacles import clearance as obstacle_clearance
from ..redundancy import branch_of
from . import retime as _retime
from . import serial
from . import summary as _summary
from . import violations as _violations
from .objectives import margins, min_margin
from .paths import Path, sampled
from .policies import DEFAULT_EPS_RATE, Choice, Policy, Problem
from .summary import SINGULAR_BOUND

__all__ = ["Trajectory", "TrackInfo", "Recorded", "SINGULAR_BOUND", "CSV_COLUMNS", "finite_difference"]

#: The column groups of :meth:`Trajectory.to_csv`, in the order they are written, with their units (rad / deg).
CSV_COLUMNS = {
    "t": (("t",), ("s", "s")),
    "p": (("x", "y", "z"), ("m", "m")),
    "q": (("q1", "q2", "q3", "q4"), ("rad", "deg")),
    "eps": (("eps",), ("rad", "deg")),
    "qd": (("qd1", "qd2", "qd3", "qd4"), ("rad/s", "deg/s")),
    "qdd": (("qdd1", "qdd2", "qdd3", "qdd4"), ("rad/s^2", "deg/s^2")),
    "manipulability": (("manipulability",), ("m^3", "m^3")),
    "ok": (("ok",), (None, None)),
    "status": (("status",), (None, None)),
}
_DEFAULT_COLUMNS = ("t", "q", "eps", "qd", "qdd", "ok")
#: The default columns for an arm of n != 3 links: the n - 2 link angles phi instead of eps (eps is phi_n).
_DEFAULT_COLUMNS_N = ("t", "q", "phi", "qd", "qdd", "ok")   # (n = 2 links: the n = 3 columns, eps = q2 + q3)
_ANGULAR = {"q", "eps", "qd", "qdd", "phi"}
_CELL = re.compile(r"^\s*([A-Za-z_][A-Za-z_0-9./:-]*)\s*(?:\[\s*([^\]]*?)\s*\])?\s*$")   # ./:- robot names
_FORMAT = "redkin-trajectory"


def csv_columns(n_joints):
    """The column groups of :meth:`Trajectory.to_csv` for an arm of ``n_joints`` = 1 + n joints.

    For 4 joints (n = 3) :data:`CSV_COLUMNS` plus the group ``"phi"`` (``phi3`` = eps); for
    n links ``q1..q{1+n}``, ``qd...``, ``qdd...`` and ``phi3..phi{n}`` (the absolute link angles).

    Examples
    --------
    >>> csv_columns(5)["phi"][0], csv_columns(5)["q"][0][-1]
    (('phi3', 'phi4'), 'q5')
    """
    if n_joints == 4:
        return dict(CSV_COLUMNS, phi=(("phi3",), ("rad", "deg")))
    cols = dict(CSV_COLUMNS)
    for g, prefix in (("q", "q"), ("qd", "qd"), ("qdd", "qdd")):
        cols[g] = (tuple(f"{prefix}{j}" for j in range(1, n_joints + 1)), CSV_COLUMNS[g][1])
    cols["phi"] = (tuple(f"phi{k}" for k in range(3, n_joints)), ("rad", "deg"))
    return cols


def phi_of(q, ok):
    """The absolute angles of links 3..n, ``phi_k = q2 + ... + q_{k+1}`` (eq. 40), (N, n - 2) rad.

    Continuous (unwrapped) along each valid run, starting in (-pi, pi]; NaN where ``ok`` is False.

    Examples
    --------
    >>> phi_of(np.array([[0.0, 0.5, 1.0, -0.5, 0.25]]), np.array([True])).tolist()
    [[1.0, 1.25]]
    """
    phi = np.where(ok[:, None], np.cumsum(q[:, 1:], axis=1)[:, 2:], np.nan)
    for a, b in runs(ok):
        phi[a:b] = np.unwrap(phi[a:b], axis=0)
        phi[a:b] -= TAU * np.round((phi[a] - wrap(phi[a])) / TAU)
    return phi


def _decimals(x) -> int:
    """Digits after the point of the shortest repr of x (0 for an integer value)."""
    e = decimal.Decimal(repr(float(x))).as_tuple().exponent
    return max(0, -int(e)) if isinstance(e, int) else 0


@serial.register
@dataclass(frozen=True)
class Recorded(Policy):
    """The policy of a trajectory read from a file that does not define it (a CSV file, or a user's policy).

    It holds the name (what reports print) and the rate bound; it cannot choose eps.
    """

    label: str = "recorded"
    eps_rate: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "label", str(self.label))
        object.__setattr__(self, "name", self.label)

    def choose(self, problem: Problem) -> Choice:
        raise TypeError(f"policy {self.label!r} was read from a file and cannot choose eps")

_ARRAYS = ("t", "p", "q", "eps", "qd", "qdd", "valid", "status", "manipulability")


@dataclass(frozen=True)
class TrackInfo:
    """What :func:`redkin.planning.track` recorded about a trajectory (frozen; every field None when not recorded).

    Attributes
    ----------
    eps_rate : float or None
        rad/s; the rate bound of the continuity check (the policy's, else 1).
    grid_step, smooth : float or None
        rad, s; the DP's grid step and smoothing width (n = 3).
    phi_rate : float or None
        rad/s; the bound on every |dphi_k/dt| (n >= 4).
    grid : int or None
        Points per angle of the search's first grid (n >= 4).
    rest : bool or None
        Whether the rate bound kept to the path's pace (``rest``).
    eps_rate_unbounded : bool or None
        True: the bound allowed half a turn per step and was taken as unbounded.
    branch_choice : mapping or None
        ``branch="auto"``: the feasible samples and measure per branch.
    start : mapping or None
        ``start=q``: its q, branch, the offset (m) to the path's first point and the eps (phi) started at.
    torque : mapping or None
        ``torque_limits=True``: the scale used, the violating samples, the tries, the spans without eps.
    obstacles : mapping or None
        The scene (:meth:`redkin.obstacles.Scene.to_dict`) the clearance is measured against.
    margin : float or None
        m; the clearance margin.
    unavoidable : tuple of int or None
        Samples where no eps avoids the obstacles by ``margin`` (``"clearance"``).
    self_collision : mapping or None
        ``self_collision=True`` (track's default, n = 3): ``{"unavoidable": [...]}``, the
        samples where every feasible eps hits the arm itself or the floor
        (:func:`redkin.planning.track.self_free`; n >= 4: where every point of the phi grid does,
        :meth:`redkin.planning.search.PhiSets.unavoidable`; n = 2: None); its presence makes the flags check it.
    emptied : mapping or None
        The samples where a constraint emptied the feasible set: kind -> sample indices
        (:func:`redkin.planning.feasible.combine`, kinds of its ``CUT_ORDER``); the set
        before that cut was kept there (``eps_range``: none, the sample is invalid). n >= 4:
        ``self_collision`` also lists where no free phi was within the rate bound (:mod:`redkin.planning.search`).
    file_flags : mapping or None
        Read from a CSV (:meth:`Trajectory.from_csv`): the ``ok_<kind>`` columns it held
        (kind -> list of bool), the checks that cannot be redone from the file.
    values : mapping
        What the policy (or :func:`redkin.planning.joint_move`) reported besides: a
        Constant's ``eps``, ``drawn``, ``seed``; the search; the repulsive drift; ...

    Notes
    -----
    :meth:`to_dict` is the JSON form (the ``params`` of the files, unchanged), :meth:`from_dict` reads it.

    Examples
    --------
    >>> TrackInfo.from_dict({"eps_rate": 1.0, "rest": True, "eps": -0.5}).values
    {'eps': -0.5}
    """

    eps_rate: float | None = None
    grid_step: float | None = None
    smooth: float | None = None
    phi_rate: float | None = None
    grid: int | None = None
    rest: bool | None = None
    eps_rate_unbounded: bool | None = None
    branch_choice: Mapping | None = None
    start: Mapping | None = None
    torque: Mapping | None = None
    obstacles: Mapping | None = None
    margin: float | None = None
    unavoidable: tuple | None = None
    self_collision: Mapping | None = None
    emptied: Mapping | None = None
    file_flags: Mapping | None = None
    values: Mapping = field(default_factory=dict)

    #: Field -> key of the JSON form, where they differ.
    KEYS = MappingProxyType({"torque": "torque_limits"})

    def __post_init__(self):
        if self.unavoidable is not None:
            object.__setattr__(self, "unavoidable", tuple(int(i) for i in self.unavoidable))
        object.__setattr__(self, "values", dict(self.values))

    def to_dict(self) -> dict:
        """The JSON-ready form (``Trajectory.params``): the recorded fields by key, then :attr:`values`."""
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name != "values" and v is not None:
                out[self.KEYS.get(f.name, f.name)] = list(v) if f.name == "unavoidable" else copy.deepcopy(v)
        out.update(copy.deepcopy(self.values))
        return out

    @classmethod
    def from_dict(cls, d) -> "TrackInfo":
        """Read :meth:`to_dict`'s form (or an older file's ``params``): known keys to fields, the rest to values."""
        names = {cls.KEYS.get(f.name, f.name): f.name for f in fields(cls) if f.name != "values"}
        known = {names[k]: v for k, v in dict(d).items() if k in names}
        return cls(**known, values={k: v for k, v in dict(d).items() if k not in names})

    def get(self, key, default=None):
        """The value of a JSON key (:meth:`to_dict`), or ``default``."""
        return self.to_dict().get(key, default)


def _frozen(a):
    a = np.array(a, copy=True)
    a.flags.writeable = False
    return a


def _same(a, b):
    return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")


def _rebuild(cls, values):
    return cls(**values)


@dataclass(frozen=True, eq=False, kw_only=True)
class Trajectory:
    """A joint trajectory tracking a Cartesian path on one IK branch (immutable, equal by value).

    Attributes (N samples)
    ----------------------
    t : (N,) s
        Sample times ``start, start + dt, ..., end``.
    p : (N, 3) m
        Path targets at ``t``.
    q : (N, 4) rad
        ((N, 1 + n) for an arm of n links.) Joint angles, NaN where invalid; unwrapped along each valid run on
        joints without limits (so they may leave (-pi, pi]).
    eps : (N,) rad
        The redundant angle q2 + q3 + q4, continuous (unwrapped); NaN where invalid.
        For n links the tool's angle q2 + ... + q_{1+n} (= phi_n).
    qd, qdd : (N, 4) rad/s, rad/s^2
        ``np.gradient(q, t)`` and ``np.gradient(qd, t)`` on each valid run
        (central differences, one-sided at the ends); NaN where invalid.
    valid : (N,) bool
        Valid samples: eps is in the branch's feasible set and the IK succeeded (a
        configuration within the joint limits exists: ``flags["limits"]``). Read-only
        :attr:`ok` is the narrower "meets every constraint the track was asked to meet".
    status : (N,) uint8
        :class:`redkin.inverse.Status` bits of the IK at the sample's eps (at an
        invalid sample: at the last valid eps before it, else the next valid one,
        else 0 rad; a :class:`~redkin.planning.policies.Constant` at its eps) —
        which joint or the reach failed.
    manipulability : (N,) m^3
        Eq. (45) at q; NaN where invalid.
    jumps : tuple of int
        Samples ``i`` (policies with a rate bound) where the step from ``i - 1``
        moved eps by more than ``eps_rate * dt`` plus one grid step, to stay
        feasible: eps was pinned to a boundary of the feasible set that moves
        faster (e.g. two joints at their limits at once), or the interval holding
        it vanished (the DP then takes the smallest step that reaches a feasible
        eps). q may move fast there; the continuity check lists these steps
        instead of testing them. Empty on the paper's paths with the preset and
        +-2.2 rad limits.
    arm : ArmModel
    path : Path
    policy : Policy
        The policy object that chose eps (``policy.name`` is what reports print).
    branch : (base, elbow)
    dt : float
        s.
    info : TrackInfo
        What the track recorded (the rate bound, the start, the branch choice, the
        torque cut, the obstacles and margin, what the policy reported); a mapping
        (the files' ``params``) is read by :meth:`TrackInfo.from_dict`.
        :attr:`params` is its JSON form.
    phi : (N, n - 2) rad
        The absolute angles of links 3..n (:mod:`redkin.kinematics.nlink`), continuous;
        NaN where invalid. For n = 3 ``eps[:, None]``; default (None) derived from q.
    """

    t: np.ndarray
    p: np.ndarray
    q: np.ndarray
    eps: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    valid: np.ndarray
    status: np.ndarray
    manipulability: np.ndarray
    jumps: tuple
    arm: ArmModel
    path: Path
    policy: Policy
    branch: tuple
    dt: float
    info: TrackInfo = field(default_factory=TrackInfo)
    phi: np.ndarray | None = None

    def __post_init__(self):
        if not isinstance(self.info, TrackInfo):
            object.__setattr__(self, "info", TrackInfo.from_dict(self.info))
        if not isinstance(self.policy, Policy):
            raise TypeError(f"policy must be a redkin.planning.policies.Policy, got {self.policy!r}")
        for name in _ARRAYS:
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "jumps", tuple(int(i) for i in self.jumps))
        object.__setattr__(self, "branch", tuple(int(b) for b in self.branch))
        object.__setattr__(self, "dt", float(self.dt))
        if self.phi is None:
            phi = self.eps[:, None] if self.q.shape[-1] == 4 else phi_of(self.q, self.valid)
            object.__setattr__(self, "phi", phi)
        object.__setattr__(self, "phi", _frozen(np.asarray(self.phi, dtype=float)))
        if self.phi.shape != (self.t.size, self.q.shape[-1] - 3):
            raise ValueError(f"phi must have shape ({self.t.size}, {self.q.shape[-1] - 3}), got {self.phi.shape}")

    # -- value semantics ----------------------------------------------------------------------
    def __eq__(self, other):
        if not isinstance(other, Trajectory):
            return NotImplemented
        return (self.path == other.path and self.arm == other.arm and self.policy == other.policy
                and self.branch == other.branch and self.dt == other.dt and self.jumps == other.jumps
                and self.info == other.info
                and all(_same(getattr(self, k), getattr(other, k)) for k in _ARRAYS + ("phi",)))

    def __hash__(self):
        return hash((self.path, self.arm, self.policy, self.branch, self.dt, self.t.size))

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self

    def __reduce__(self):
        return _rebuild, (type(self), {f.name: getattr(self, f.name) for f in fields(self)})

    @property
    def params(self) -> Mapping:
        """:attr:`info` in its JSON form (read-only): the keys the files hold."""
        return MappingProxyType(self.info.to_dict())

    def show(self, **options: Any) -> RunningViewer:       # the viewer, loaded when called
        """Play this trajectory back in the interactive viewer (:func:`redkin.viz.viewer.show`).

        The viewer (the ``viewer`` extra, viser) is imported when called, not with
        redkin (as :meth:`redkin.Arm.show`). ``**options``: ``host=``, ``port=``
        (0: any free port), ``scene=``, ``margin=``. Returns the running ``Viewer`` (``.play()``,
        ``.pause()``, ``.show_sample(i)``, ``.stop()``).

        Examples
        --------
        >>> from redkin import powercube, paths
        >>> v = powercube().track(paths.eq43(), 0.1, "constant", eps=-0.5).show(port=0)   # doctest: +ELLIPSIS
        redkin view: http://127.0.0.1:...
        >>> v.state.sample, round(v.state.eps, 6)
        (0, -0.5)
        >>> v.stop()
        """
        return importlib.import_module("redkin.viz.viewer").show(self.arm, traj=self, **options)

    # -- derived quantities -------------------------------------------------------------------
    @functools.cached_property
    def tau(self) -> np.ndarray:
        """Joint torques (N, 1 + n) (N m) of q, qd, qdd by inverse dynamics (:mod:`redkin.dynamics`); NaN if invalid."""
        return torque_of(self.arm, self.q, self.qd, self.qdd, self.valid)

    @functools.cached_property
    def clearance(self) -> np.ndarray:
        """Smallest link-obstacle clearance (m) per sample, (N,), against track's ``obstacles=`` (moving ones at t).

        NaN where the sample is invalid or the trajectory has no obstacles
        (:func:`redkin.obstacles.clearance`; < 0 = collision).
        """
        doc = self.info.obstacles
        if doc is None:
            return _frozen(np.full(self.t.size, np.nan))
        c = obstacle_clearance(self.arm, np.nan_to_num(self.q), Scene.from_dict(doc), self.t, self_collision=False)
        return _frozen(np.where(self.valid, c, np.nan))

    @functools.cached_property
    def self_clearance(self) -> np.ndarray:
        """Smallest self-clearance (m) per sample, (N,): the arm against its column, its links and the floor.

        :func:`redkin.obstacles.self_clearance` (the floor of track's ``obstacles=``, else z = 0);
        NaN where the sample is invalid; < 0 = the arm hits itself or the floor. Arms of every n links.
        """
        doc = self.info.obstacles
        floor = FLOOR if doc is None else Scene.from_dict(doc).floor
        c = self_clearance(self.arm, np.nan_to_num(self.q), floor)
        return _frozen(np.where(self.valid, c, np.nan))

    # -- the constraints: flags and violations (redkin.planning.violations) ---------------------
    @functools.cached_property
    def flags(self) -> Mapping:
        """One bool array (N,) per constraint kind checked, True where the sample meets it.

        Keys in :data:`redkin.planning.violations.KINDS` order, only the kinds
        this trajectory was asked to meet (``limits`` always; ``speed``, ``accel``
        where the arm has those limits; ``torque`` with ``torque_limits=True``;
        ``collision`` with ``obstacles=``; ``self_collision`` by default).
        The files' ``ok_<kind>`` columns.
        """
        return MappingProxyType({k: _frozen(v) for k, v in _violations.flags(self).items()})

    @functools.cached_property
    def ok(self) -> np.ndarray:
        """(N,) bool: the sample meets every constraint the track was asked to meet (every :attr:`flags`).

        The files' ``ok`` column, what ``redkin play`` requires of every sample. :attr:`valid`
        is the narrower validity (a configuration within the joint limits exists there:
        ``flags["limits"]``); ``ok`` implies ``valid``.

        Examples
        --------
        >>> from redkin import powercube, paths
        >>> tr = powercube().track(paths.eq43(), 0.05, "constant", eps=-0.5)
        >>> bool(tr.valid.all()), bool(tr.ok.any())          # every sample reached, none within every limit
        (True, False)
        """
        return _frozen(np.logical_and.reduce(list(self.flags.values())))

    @property
    def meets(self) -> np.ndarray:
        """The former name of :attr:`ok` (every constraint met); kept for older code."""
        return self.ok

    def violations(self) -> tuple:
        """Every violation: kind, joint or link, sample range, worst value and limit (:mod:`redkin.planning.violations`).

        Examples
        --------
        >>> from redkin import powercube, paths
        >>> tr = powercube().track(paths.eq43(), 0.05, "constant", eps=-0.5)
        >>> sorted({v.kind for v in tr.violations()})
        ['accel', 'self_collision', 'speed']
        """
        return _violations.violations(self)

    @property
    def margin(self) -> np.ndarray:
        """Smallest normalised joint-limit margin over the limited joints, (N,); NaN if none/invalid."""
        return min_margin(margins(self.arm, self.q))

    def retime(self, speed: ArrayLike | None = None, accel: ArrayLike | None = None, torque: bool = True,
               jerk: ArrayLike | None = None, dt: float | None = None) -> "Trajectory":
        """The same path, fastest within the speed, acceleration and torque limits (:mod:`redkin.planning.retime`)."""
        return _retime.retime(self, speed, accel, torque, jerk, dt)

    def reasons(self) -> np.ndarray:
        """Text of every sample's status, (N,) of str."""
        return np.array([inverse.describe(s) for s in self.status], dtype=object)

    def step_bound(self, eps_rate: float | None = None) -> np.ndarray:
        """Continuity bound on max_j |dq_j| per step, (N-1,) rad; NaN where a sample is invalid.

        ``2 * max(||Ja^-1(q_i)||, ||Ja^-1(q_i+1)||) * sqrt(|dp|^2 + (eps_rate dt)^2)``
        with ``Ja = [J; 0 1 1 1]`` the Jacobian of (p, eps) (eq. 17 with eq. 33),
        for n links ``Ja = [J; dphi/dq]`` and ``(n - 2) (eps_rate dt)^2`` (every phi_k at the rate bound),
        ``dp`` the path step (its speed times dt) and ``eps_rate`` the allowed
        |d eps/dt| (default: the policy's rate bound, else 1 rad/s): the
        first-order step of q, doubled for the second-order terms. It depends
        on dt, the path's speed and the rate bound only, not on the eps chosen,
        so an eps that jumps (a random draw per sample) exceeds it. Infinite at
        a singularity of Ja (where eps is not a coordinate of the self-motion).
        """
        w = self.policy.eps_rate if eps_rate is None else eps_rate
        w = DEFAULT_EPS_RATE if w is None or not np.isfinite(w) else float(w)
        ok = self.valid[:-1] & self.valid[1:]
        q = np.where(self.valid[:, None], self.q, 0.0)
        nj = q.shape[-1]
        rows = np.array([[0.0, 1, 1, 1]]) if nj == 4 else np.array(      # d phi_k / dq: ones on q2 .. q_{k+1}
            [[0.0] + [1.0 if j <= k + 2 else 0.0 for j in range(1, nj)] for k in range(nj - 3)]).reshape(-1, nj)
        Ja = np.concatenate([forward.jacobian(self.arm, q), np.broadcast_to(rows, (q.shape[0],) + rows.shape)], axis=1)
        s = np.linalg.svd(Ja, compute_uv=False)[:, -1]
        with np.errstate(divide="ignore"):
            inv = np.where(s > 0, 1.0 / s, np.inf)
        w = w if nj == 4 else w * math.sqrt(nj - 3)
        dx = np.concatenate([np.diff(self.p, axis=0), w * np.diff(self.t)[:, None]], axis=1)
        b = 2 * np.maximum(inv[:-1], inv[1:]) * np.linalg.norm(dx, axis=1)
        return np.where(ok, b, np.nan)

    # -- report -------------------------------------------------------------------------------
    def report(self) -> dict:
        """Validity, limits and smoothness, JSON-ready; see :func:`redkin.planning.summary.report`.

        Computed once per trajectory (it takes an SVD per sample); each call returns a fresh copy.
        """
        return copy.deepcopy(self._report)

    @functools.cached_property
    def _report(self) -> dict:
        return _summary.report(self)

    def summary(self) -> str:
        """The report as a text table; see :func:`redkin.planning.summary.summary`."""
        return _summary.summary(self, self._report)

    __str__ = summary

    def __repr__(self) -> str:
        return (f"Trajectory({self.path.name!r}, policy={self.policy.name!r}, "
                f"branch=({self.branch[0]:+d}, {self.branch[1]:+d}), "
                f"samples={self.t.size}, dt={self.dt:g} s, valid={int(self.valid.sum())}/{self.valid.size}, "
                f"ok={int(self.ok.sum())}/{self.ok.size})")

    # -- files -------------------------------------------------------------------------------
    def to_csv(self, file: str | os.PathLike | IO[str], unit: str = "rad", columns: Sequence[str] | None = None,
               digits: int | None = None, velocities: bool | None = None,
               convention: str = "model") -> None:
        """Write the samples as CSV, one row per sample, the unit in every header cell: what a controller reads.

        Parameters
        ----------
        file : str, os.PathLike or a text file object
            A file name is written atomically (under a temporary name, renamed when
            complete: :func:`redkin._io.atomic_file`); a file object is written to.
        unit : {"rad", "deg"}
            Angles and their rates: rad, rad/s, rad/s^2 or deg, deg/s, deg/s^2.
        columns : sequence of str, optional
            Column groups from :data:`CSV_COLUMNS` (``"t"``, ``"p"`` (x, y, z in m),
            ``"q"``, ``"eps"``, ``"qd"``, ``"qdd"``, ``"manipulability"``, ``"ok"``,
            ``"status"``) or single columns (``"q1"``, ``"qd3"``, ``"x"``, ...), in
            the order given. Default ``("t", "q", "eps", "qd", "qdd", "ok")``.
        digits : int, optional
            Significant digits of the values (default: all, ``repr``).
        velocities : bool, optional
            ``False`` drops ``qd`` and ``qdd`` from the default columns (the
            former signature).
        convention : {"model", "robot"}
            ``"robot"``: the joint columns in the robot's convention
            (``arm.convention``: the URDF's joint names, signs and zeros): ``q``
            as ``NAME [rad]``, ``qd`` as ``NAME.vel [rad/s]``, ``qdd`` as
            ``NAME.acc [rad/s^2]``, and each locked joint as a constant ``NAME``
            column after the angles, what the robot's driver reads. Default
            ``"model"`` (``q1 ..``).

        Notes
        -----
        Header ``t [s],q1 [rad],...,eps [rad],qd1 [rad/s],...,qdd1 [rad/s^2],...,ok``;
        invalid samples have ``ok = 0`` and ``nan`` angles. Times are rounded to
        the decimals of ``dt``, the start and the end (``0.3``, not
        ``0.30000000000000004``); :meth:`from_csv` reads the file back.

        Examples
        --------
        >>> import io
        >>> from redkin import powercube, paths
        >>> tr = powercube().track(paths.eq43(), 0.1, "constant", eps=-0.5)
        >>> buf = io.StringIO()
        >>> tr.to_csv(buf, unit="deg", columns=["t", "q1", "eps"])
        >>> buf.getvalue().splitlines()[:2]
        ['t [s],q1 [deg],eps [deg]', '0.0,90.0,-28.64788975654116']
        >>> buf.getvalue().splitlines()[4].split(",")[0]
        '0.3'
        """
        if unit not in ("rad", "deg"):
            raise ValueError(f"unit must be 'rad' or 'deg', got {unit!r}")
        if digits is not None and (isinstance(digits, bool) or not isinstance(digits, int) or not 1 <= digits <= 17):
            raise ValueError(f"digits must be an integer from 1 to 17, got {digits!r}")
        if columns is None:
            default = _DEFAULT_COLUMNS_N if self.q.shape[-1] > 4 else _DEFAULT_COLUMNS
            columns = tuple(c for c in default if velocities is not False or c not in ("qd", "qdd"))
        elif isinstance(columns, str):
            columns = (columns,)
        if convention not in ("model", "robot"):
            raise ValueError(f"convention must be 'model' or 'robot', got {convention!r}")
        cols = self._csv_columns(columns, unit)
        if convention == "robot":
            cols = _robot_columns(cols, self.arm, unit)
        td = min(15, max(_decimals(self.dt), _decimals(self.t[0]), _decimals(self.t[-1])))

        def num(v):
            if not math.isfinite(v):
                return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
            return repr(v) if digits is None else f"{v:.{digits}g}"

        lines = [",".join(h for h, _, _ in cols)]
        data = [(kind, np.asarray(a)) for _, kind, a in cols]
        for i in range(self.t.size):
            row = []
            for kind, a in data:
                v = a[i]
                if kind == "int":
                    row.append(str(int(v)))
                elif kind == "t":
                    row.append(repr(round(float(v), td)))
                else:
                    row.append(num(float(v)))
            lines.append(",".join(row))
        text = "\n".join(lines) + "\n"
        write_text(file, text, newline="")

    def _csv_columns(self, columns, unit):
        """(header cell, kind, values (N,)) per column."""
        ui = 0 if unit == "rad" else 1
        out = []
        groups = csv_columns(self.q.shape[-1])
        single = {n: (g, k) for g, (names, _) in groups.items() for k, n in enumerate(names)}
        for c in columns:
            if c in groups:
                picks = [(c, k) for k in range(len(groups[c][0]))]
            elif c in single:
                picks = [single[c]]
            else:
                raise ValueError(f"unknown column {c!r}; columns are {', '.join(groups)} or single ones "
                                 f"such as q1, qd2, x")
            for g, k in picks:
                names, units = groups[g]
                u = units[ui]
                if g == "ok":                             # every constraint, then one flag per kind checked
                    out.append(("ok", "int", self.ok))
                    out += [(_violations.FLAG_COLUMNS[kind], "int", f) for kind, f in self.flags.items()]
                    continue
                a = getattr(self, {"p": "p", "status": "status"}.get(g, g))
                a = a[:, k] if a.ndim == 2 else a
                if g in _ANGULAR and unit == "deg":
                    a = np.degrees(a)
                kind = "t" if g == "t" else ("int" if g in ("ok", "status") else "float")
                out.append((names[k] + (f" [{u}]" if u else ""), kind, a))
        return out

    @classmethod
    def from_csv(cls, file: str | os.PathLike | IO[str], arm: ArmModel, path: Path | None = None,
                 policy: Policy | None = None, branch: Branch | None = None,
                 convention: str | None = None) -> "Trajectory":
        """Read a trajectory written by :meth:`to_csv` (or any CSV with ``t`` and ``q1..q4`` columns;
        ``q1..q{1+n}`` and optionally ``phi3..phi{n}`` for an arm of n links).

        Parameters
        ----------
        file : str, os.PathLike or a text file object
        arm : ArmModel
            The arm the joint angles are for (the file does not hold it).
        path : Path, optional
            Default: :func:`redkin.planning.paths.sampled` through the end points.
        policy : Policy, optional
            Default: :class:`Recorded` (``"csv"``).
        branch : (base, elbow), optional
            Default: the branch of the first valid sample
            (:func:`redkin.redundancy.branch_of`).
        convention : {"model", "robot"}, optional
            The joint columns' convention (:meth:`to_csv`); default: the one the
            header has (``q1 ..``: model; the arm's joint names: robot, whose
            locked-joint columns must hold the lock values).

        Notes
        -----
        The header's units (``[rad]``/``[deg]``, ``[rad/s]``, ...; none: SI) are
        converted to SI. The validity (:attr:`valid`) is the file's ``ok_limits`` column (an older
        file's ``ok``); the other ``ok_*`` columns are kept where they cannot be checked again from the
        file. Columns missing from the file are derived: the validity from
        finite q, ``eps = q2 + q3 + q4`` (continuous), ``qd`` and ``qdd`` by
        finite differences (as :func:`redkin.planning.track`), ``p`` and the
        manipulability from q, ``status`` 0. What the file holds comes back to the
        precision written: in radians exactly, times as rounded, degrees to a
        rounding of the conversion (relative 1e-16).

        Examples
        --------
        >>> import io
        >>> from redkin import powercube, paths
        >>> arm = powercube()
        >>> tr = arm.track(paths.eq43(), 0.1, "constant", eps=-0.5)
        >>> buf = io.StringIO()
        >>> tr.to_csv(buf)
        >>> back = Trajectory.from_csv(io.StringIO(buf.getvalue()), arm)
        >>> bool(np.array_equal(back.q, tr.q) and np.array_equal(back.qdd, tr.qdd)), back.policy.name
        (True, 'csv')
        """
        label = "csv"
        if hasattr(file, "read"):
            text = file.read()
        else:
            label = os.path.splitext(os.path.basename(str(file)))[0] or "csv"
            with open(file, newline="", encoding="utf-8-sig") as fh:
                text = fh.read()
        rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)
                and not r[0].lstrip().startswith("#")]
        if not rows:
            raise ValueError(f"{label}: empty file; expected a header such as t [s],q1 [rad],...")
        if convention not in (None, "model", "robot"):
            raise ValueError(f"convention must be 'model' or 'robot', got {convention!r}")
        names, factor = [], []
        nj = len(arm.links) + 1
        groups = csv_columns(nj)
        conv = arm.convention or model_convention(nj)
        robot_cols = [c for nm in conv.names for c in (nm, nm + ".vel", nm + ".acc")] + [k for k, _ in conv.locked]
        angular = {n for g in _ANGULAR for n in groups[g][0]} | set(robot_cols)
        for cell in rows[0]:
            m = _CELL.match(cell)
            if not m:
                raise ValueError(f"{label}: header cell {cell!r} is not 'name [unit]'")
            n, u = m.group(1), m.group(2)
            if n in angular and u is not None and u.startswith("deg"):
                factor.append(math.pi / 180.0)
            elif n in angular and u is not None and not u.startswith("rad"):
                raise ValueError(f"{label}: column {n}: unit {u!r} is neither rad nor deg")
            else:
                factor.append(1.0)
            names.append(n)
        robot = convention == "robot" or (convention is None and "q1" not in names and all(
            nm in names for nm in conv.names))
        for need in ("t",) + (conv.names if robot else groups["q"][0]):
            if need not in names:
                raise ValueError(f"{label}: the header has no column {need!r}"
                                 + (f" (the {'robot' if robot else 'model'} convention: "
                                    f"{', '.join(conv.names if robot else groups['q'][0])})" if need != "t" else ""))
        data = {}
        for j, n in enumerate(names):
            vals = []
            for ln, r in enumerate(rows[1:], start=2):
                try:
                    vals.append(float(r[j]))
                except (IndexError, ValueError):
                    raise ValueError(f"{label} row {ln}: column {n} is not a number: "
                                     f"{r[j] if j < len(r) else '(missing)'!r}") from None
            a = np.array(vals, dtype=float)
            data[n] = a * factor[j] if factor[j] != 1.0 else a
        if robot:
            data = _from_robot_columns(data, conv, label)
        t = data["t"]
        if t.size == 0:
            raise ValueError(f"{label}: no data rows")
        if t.size > 1 and not np.all(np.diff(t) > 0):
            raise ValueError(f"{label}: times must be strictly increasing")
        q = np.stack([data[f"q{j}"] for j in range(1, nj + 1)], axis=1)
        # validity: the limits flag of a file with flag columns, the ok column of an older file, else finite q
        valid = "ok_limits" if "ok_limits" in data else "ok"
        ok = data[valid].astype(bool) if valid in data else np.all(np.isfinite(q), axis=1)
        file_flags = {k: [bool(v) for v in data[c]] for k, c in _violations.FLAG_COLUMNS.items()
                      if c in data and k != "limits"}
        q = np.where(ok[:, None], q, np.nan)
        phi, pn = None, groups["phi"][0]
        if nj > 4:                                    # n links: phi3..phi{n} from the file, else from q
            phi = np.stack([data[n] for n in pn], axis=1) if all(n in data for n in pn) else phi_of(q, ok)
            eps = phi[:, -1]
        elif "eps" in data:
            eps = data["eps"]
        else:                                         # the tool's angle q2 + ... (continuous)
            eps = np.where(ok, q[:, 1:].sum(axis=1), np.nan)
            for a, b in runs(ok):
                eps[a:b] = np.unwrap(eps[a:b])
                eps[a:b] -= TAU * np.round((eps[a] - wrap(eps[a])) / TAU)
        if nj == 3:
            phi = np.zeros((t.size, 0))
        group = lambda g: [data.get(n) for n in groups[g][0]]  # noqa: E731
        qd = np.stack(group("qd"), axis=1) if all(v is not None for v in group("qd")) else finite_difference(q, t, ok)  # type: ignore[arg-type]  # no None: checked
        qdd = (np.stack(group("qdd"), axis=1) if all(v is not None for v in group("qdd"))  # type: ignore[arg-type]  # no None: checked
               else finite_difference(qd, t, ok))
        safe = np.nan_to_num(q)
        if all(v is not None for v in group("p")):
            p = np.stack(group("p"), axis=1)  # type: ignore[arg-type]  # no None: checked
        else:
            p = np.where(ok[:, None], forward.position(arm, safe), np.nan)
        M = data["manipulability"] if "manipulability" in data else \
            np.where(ok, forward.manipulability(arm, safe), np.nan)
        status = data["status"].astype(np.uint8) if "status" in data else np.zeros(t.size, dtype=np.uint8)
        if branch is None:
            first = np.flatnonzero(ok)
            branch = inverse.DEFAULT_BRANCH if not first.size else \
                branch_of(arm, q[first[0]]) if nj == 4 else branch_of_n(arm, q[first[0]])
        dt = float(f"{np.median(np.diff(t)):.12g}") if t.size > 1 else 1.0
        if path is None:
            path = sampled(t, p, name=label) if np.isfinite(p).all(axis=1).any() else \
                sampled(t[:1], np.zeros((1, 3)), name=label)
        return cls(t=t, p=p, q=q, eps=eps, qd=qd, qdd=qdd, valid=ok, status=status, manipulability=M, jumps=(), arm=arm,
                   path=path, policy=policy or Recorded("csv"), branch=inverse.parse_branch(branch), dt=dt,
                   info=TrackInfo(file_flags=file_flags or None), phi=phi)

    def to_json(self, file: str | os.PathLike | IO[str] | None = None, indent: int | None = None) -> str | None:
        """Everything as JSON: the arrays, the arm, the path, the policy, the parameters; exact.

        ``file`` None returns the text; a file name is written atomically; a file
        object is written to. :meth:`from_json` reads it back to a trajectory
        equal to this one. Floats keep every bit; NaN and infinities are tagged
        (``{"$float": "nan"}``, ``null`` in arrays), so the file is strict JSON.
        A built-in path is written by its definition; a path of a user's
        callable as its samples, a policy that cannot be written (one holding a
        user's function) by its name (read back as :class:`Recorded`).

        Examples
        --------
        >>> from redkin import powercube, paths
        >>> arm = powercube()
        >>> tr = arm.track(paths.eq43(), 0.1, "manipulability")
        >>> Trajectory.from_json(tr.to_json(), arm) == tr
        True
        """
        try:
            fn = serial.encode(self.path.fn)
        except serial.NotSerializable:
            fn = None
        try:
            pol = serial.encode(self.policy)
        except serial.NotSerializable:
            pol = {"$recorded": {"label": self.policy.name,
                                 "eps_rate": serial.encode(None if self.policy.eps_rate is None
                                                           else float(self.policy.eps_rate))}}
        doc: dict[str, Any] = {"format": _FORMAT, "version": 1, "arm": serial.encode_arm(self.arm),
               "path": {"name": self.path.name, "start": self.path.start, "duration": self.path.duration, "fn": fn},
               "policy": pol, "branch": list(self.branch), "dt": self.dt, "jumps": list(self.jumps),
               "params": serial.encode(dict(self.params)),
               "arrays": {k: serial.encode(getattr(self, k)) for k in _ARRAYS}}
        if self.q.shape[-1] > 4:                          # n links: the n - 2 link angles too
            doc["arrays"]["phi"] = serial.encode(self.phi)
        # for readers without redkin (derived again on reading): every constraint, and one flag per kind
        doc["ok"] = [int(v) for v in self.ok]
        doc["flags"] = {_violations.FLAG_COLUMNS[k]: [int(v) for v in f] for k, f in self.flags.items()}
        doc["violations"] = [v.to_dict() for v in self.violations()]
        text = json.dumps(doc, indent=indent, allow_nan=False)
        if file is None:
            return text
        write_text(file, text)
        return None

    @classmethod
    def from_json(cls, source: str | os.PathLike | IO[str], arm: ArmModel | None = None) -> "Trajectory":
        """Read a trajectory written by :meth:`to_json`: ``source`` its text, a file name or a file object.

        ``arm``: the arm to use, e.g. your :class:`redkin.Arm` (it must have the
        file's numbers); default an :class:`redkin.models.ArmModel` made from them.
        """
        if hasattr(source, "read"):
            text = source.read()
        elif isinstance(source, str) and source.lstrip().startswith("{"):
            text = source
        else:
            with open(source, encoding="utf-8") as fh:
                text = fh.read()
        doc = json.loads(text)
        if not isinstance(doc, dict) or doc.get("format") != _FORMAT:
            raise ValueError("not a trajectory written by Trajectory.to_json")
        made: ArmModel = serial.decode_arm(doc["arm"])
        if arm is None:
            arm = made
        elif not (isinstance(arm, ArmModel) and ArmModel.__eq__(serial.decode_arm(doc["arm"], type(arm)), arm)):
            raise ValueError(f"arm {arm!r} is not the file's arm {made!r}")
        arrays = {k: serial.decode(v) for k, v in doc["arrays"].items()}
        if "valid" not in arrays and "ok" in arrays:      # a file of redkin <= 0.2: its "ok" array is the validity
            arrays["valid"] = arrays.pop("ok")
        pd = doc["path"]
        if pd["fn"] is None:
            path = sampled(arrays["t"], arrays["p"], name=pd["name"])
            path = Path(path.fn, pd["duration"], pd["start"], pd["name"])
        else:
            path = Path(serial.decode(pd["fn"], arms=(arm,)), pd["duration"], pd["start"], pd["name"])
        pol = doc["policy"]
        if isinstance(pol, dict) and "$recorded" in pol:
            policy = Recorded(pol["$recorded"]["label"], serial.decode(pol["$recorded"]["eps_rate"]))
        else:
            policy = serial.decode(pol, arms=(arm,))
        return cls(**{k: arrays[k] for k in _ARRAYS}, jumps=tuple(doc["jumps"]), arm=arm, path=path, policy=policy,
                   branch=tuple(doc["branch"]), dt=doc["dt"], info=TrackInfo.from_dict(serial.decode(doc["params"])),
                   phi=arrays.get("phi"))


def _robot_columns(cols, arm, unit):
    """:meth:`Trajectory.to_csv` columns in the robot's joint convention (``convention="robot"``)."""
    conv = arm.convention or model_convention(1 + len(arm.links))
    scale = 1.0 if unit == "rad" else 180.0 / math.pi
    out = []
    for header, kind, a in cols:
        m = re.match(r"^(qdd|qd|q)(\d+)( \[.*\])?$", header)
        if not m:
            out.append((header, kind, a))
            continue
        j = int(m.group(2)) - 1
        nm, s, o = conv.names[j], conv.signs[j], conv.offsets[j]
        if m.group(1) == "q":
            out.append((nm + (m.group(3) or ""), kind, s * (np.asarray(a) - o * scale)))
            if j == len(conv.names) - 1:
                for k, v in conv.locked:
                    out.append((k + (m.group(3) or ""), kind, np.where(np.isfinite(a), v * scale, np.nan)))
        else:
            out.append((nm + (".vel" if m.group(1) == "qd" else ".acc") + (m.group(3) or ""), kind, s * np.asarray(a)))
    return out


def _from_robot_columns(data, conv, label):
    """The model's ``q1..``, ``qd..``, ``qdd..`` columns of a file in the robot's convention (SI values)."""
    out = dict(data)
    for k, v in conv.locked:
        if k in data:
            bad = np.flatnonzero(np.isfinite(data[k]) & (np.abs(data[k] - v) > 1e-9 * max(1.0, abs(v))))
            if bad.size:
                raise ValueError(f"{label} row {bad[0] + 2}: locked joint {k} is {float(data[k][bad[0]])!r}, but this arm "
                                 f"holds it at {v!r}: the file is for another lock")
    for j, (nm, s, o) in enumerate(zip(conv.names, conv.signs, conv.offsets)):
        out[f"q{j + 1}"] = s * data[nm] + o
        for suffix, g in ((".vel", "qd"), (".acc", "qdd")):
            if nm + suffix in data:
                out[f"{g}{j + 1}"] = s * data[nm + suffix]
    return out

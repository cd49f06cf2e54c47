"""Check before send: a whole trajectory against the arm's limits and the modules' own limits.

Nothing moves before these checks pass. :func:`check_trajectory` checks every sample of a
trajectory at once (vectorised: 10^5 samples in a few ms) and refuses the first violation with a
:class:`SafetyError` naming the sample, its time, the joint, the module and which limit:

* every sample valid and finite (no NaN: an invalid IK sample is never sent);
* positions within the arm's limits (``arm.limits``, rad) and, as sent (float32, in the module's
  coordinates), within the modules' FMINPOS/FMAXPOS read back from them;
* the speed of every step, ``|q[i+1] - q[i]| / (t[i+1] - t[i])`` (what an FSTEP command asks of
  the module: it interpolates linearly), within ``arm.speed_limits`` and the modules' FMAXVEL;
* the acceleration at every inner sample, the change of the step speed from the step before it to
  the step after it over the mean of their times (the three-point second difference: what the
  FSTEP stream asks of the module there), within ``arm.accel_limits`` and the modules' FMAXACC;
* step times that the FSTEP time field carries exactly: whole milliseconds, 1..32767 ms;
* the joint torques within ``arm.torque_limits`` (N m): inverse dynamics
  (:func:`redkin.dynamics.inverse_dynamics`, the arm's ``inertia`` with its payload) of q with
  q' and q'' by central differences of the samples (the smooth motion the steps sample; the same
  torques as :attr:`redkin.Trajectory.tau`);
* the arm's own body, always (whatever flag columns a file carries): no two link capsules that share no
  joint, no link and the column, no link and the floor touch at a sample or anywhere on the motion between
  two samples, proven by :func:`check_motion` (a bound on the links' motion, halving the steps it does not
  prove), and with a ``scene`` its obstacles likewise (``margin`` m at the samples).

:func:`check_start` is the start rule: the modules must be within a tolerance of the trajectory's
first sample (or the driver moves there first, only when asked: ``play(..., approach=True)``).

Examples
--------
>>> import numpy as np, redkin
>>> arm = redkin.powercube("lwa")
>>> t = np.arange(3) * 0.01
>>> q = np.array([[0, 0, 0, 0], [0, 0.01, 0, 0], [0, 0.05, 0, 0.0]])
>>> check_trajectory(arm, t, q)
Traceback (most recent call last):
...
redkin.hardware.safety.SafetyError: step 1 -> 2 (t = 0.01 s): q2 (joint 2) would move at 4 rad/s, above its limit 2 rad/s (arm speed limit)
"""
from __future__ import annotations

from dataclasses import dataclass

from typing import TYPE_CHECKING, Sequence

import numpy as np

from .._typing import ArrayLike, IntArray
from ..models.arm import ArmModel

from ..dynamics import inverse_dynamics, torque_check
from .protocol import MAX_STEP_MS

if TYPE_CHECKING:
    from ..obstacles import Scene

__all__ = ["SafetyError", "ModuleLimits", "check_trajectory", "check_start", "check_first_step", "check_target",
           "check_flags", "step_times_ms", "FLAG_KINDS", "check_motion", "check_move"]

#: What each flag column of a trajectory file means (1 = meets, 0 = violates), for the messages.
FLAG_KINDS = {"ok": "not every constraint its track was asked to meet is met", "ok_limits": "a joint limit",
              "ok_speed": "a speed limit", "ok_accel": "an acceleration limit", "ok_torque": "a torque limit",
              "ok_collision": "an obstacle within the margin (collision)", "ok_self_collision": "a self-collision"}


class SafetyError(ValueError):
    """A check refused to move: ``sample`` (index or None), ``joint`` (0-based or None), ``module_id``, ``limit``."""

    def __init__(self, message: str, sample: int | None = None, joint: int | None = None, module_id: int | None = None,
                 limit: str | None = None):
        super().__init__(message)
        self.sample, self.joint, self.module_id, self.limit = sample, joint, module_id, limit


@dataclass(frozen=True)
class ModuleLimits:
    """The limits the modules report (FMINPOS, FMAXPOS rad; FMAXVEL rad/s; FMAXACC rad/s^2), module coordinates.

    One value per joint, in chain order; ``module_ids`` name them. Float32 values as read back.
    """

    module_ids: tuple
    min_pos: tuple
    max_pos: tuple
    max_vel: tuple
    max_acc: tuple

    def __post_init__(self):
        n = len(self.module_ids)
        for name in ("min_pos", "max_pos", "max_vel", "max_acc"):
            v = tuple(float(x) for x in getattr(self, name))
            if len(v) != n:
                raise ValueError(f"{name} must have one value per module ({n}), got {len(v)}")
            object.__setattr__(self, name, v)
        object.__setattr__(self, "module_ids", tuple(int(m) for m in self.module_ids))


def _where(t, i):
    return f"t = {float(t[i]):.10g} s"


def step_times_ms(t) -> np.ndarray:
    """The FSTEP time field of each step, ``round(1000 (t[i+1] - t[i]))`` ms, (N-1,) int; SafetyError if not exact.

    A step must be a whole number of milliseconds (to 1e-6 ms) in 1..32767 ms.

    Examples
    --------
    >>> step_times_ms([0.0, 0.01, 0.02]).tolist()
    [10, 10]
    """
    t = np.asarray(t, dtype=float)
    ms = np.diff(t) * 1000.0
    r = np.round(ms)
    bad = ~(np.abs(ms - r) <= 1e-6 * np.maximum(1.0, r)) | ~(r >= 1) | ~(r <= MAX_STEP_MS)
    if bad.any():
        i = int(np.argmax(bad))
        raise SafetyError(f"step {i} -> {i + 1} ({_where(t, i)}): dt = {ms[i]:.9g} ms; an FSTEP time must be a "
                          f"whole number of ms in 1..{MAX_STEP_MS}", sample=i + 1, limit="step time")
    return r.astype(np.int64)


def _first(mask):
    """(sample, joint) of the first True in a (N, n) mask, sample-major; None if none."""
    if not mask.any():
        return None
    k = int(np.argmax(mask.ravel()))
    return divmod(k, mask.shape[1])


def _module_coords(q, offsets, directions):
    return (np.asarray(directions, dtype=float) * q + np.asarray(offsets, dtype=float)).astype(np.float32)


def _accelerations(q, ms):
    """|change of step speed| / mean step time at the inner samples 1..N-2, (N-2, 4) rad/s^2 (steps ``ms`` in ms)."""
    if q.shape[0] < 3:
        return np.zeros((0, q.shape[1]))
    h = ms.astype(float) / 1000.0
    v = np.diff(q, axis=0) / h[:, None]
    return np.abs(np.diff(v, axis=0)) / (0.5 * (h[:-1] + h[1:]))[:, None]


#: Relative and absolute (rad/s^2) slack of the acceleration checks for the rounding of second differences
#: (1/dt^2 times the rounding of q: about 1e-12 rad/s^2 at dt = 1 ms), so that a move planned exactly at the
#: limit (a jerk-limited profile, a retimed path) is not refused for its last bit.
ACCEL_ROUNDING = 1e-9


def check_trajectory(arm: ArmModel, t: ArrayLike, q: ArrayLike, modules: ModuleLimits | None = None,
                     offsets: ArrayLike = 0.0, directions: ArrayLike = 1.0, ok: ArrayLike | None = None,
                     torque: bool = True, scene: Scene | None = None, margin: float = 0.0) -> IntArray:
    """Check a whole trajectory before anything is sent; raise :class:`SafetyError` at the first violation.

    Parameters
    ----------
    arm : ArmModel
        Its ``limits`` (4, 2) rad, ``speed_limits`` (4,) rad/s, ``accel_limits`` (4,) rad/s^2 and
        ``torque_limits`` (4,) N m.
    t : array_like, (N,)
        Sample times (s), N >= 2, steps of whole ms.
    q : array_like, (N, 4)
        Joint angles (rad).
    modules : ModuleLimits, optional
        The modules' FMINPOS/FMAXPOS/FMAXVEL/FMAXACC as read back (module coordinates).
    offsets, directions : float or (4,)
        Module coordinates ``directions * q + offsets`` (rad); default the joint angles.
    ok : array_like of bool, (N,), optional
        The trajectory's ``ok`` (every constraint of its track met): a sample marked not ok is refused
        (one without a configuration first; one with a configuration after the limit checks, so that
        a limit it breaks is named).
    torque : bool
        Also check the torques against ``arm.torque_limits`` (default True;
        :func:`check_target` turns it off: a target alone has no motion).
    scene : Scene, optional
        Obstacles the links must keep ``margin`` m from at every sample and never touch between them, and the
        floor of the self-collision check (default: none, the floor z = 0). The arm's own body is always
        checked: every sample and the whole motion between the samples must be proven clear of itself and the
        floor (:func:`check_motion`), whatever flags the file carries.
    margin : float
        m; the clearance to the scene's obstacles required at every sample (default 0).

    Returns
    -------
    ndarray, (N-1,) int
        The FSTEP time of each step (ms).
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise SafetyError(f"a trajectory needs at least 2 samples, got t of shape {t.shape}")
    if q.shape != (t.size, 4):
        raise SafetyError(f"q must have shape ({t.size}, 4) (rad), got {q.shape}")
    if not np.isfinite(t).all():
        i = int(np.argmax(~np.isfinite(t)))
        raise SafetyError(f"sample {i}: the time is {float(t[i])!r}", sample=i, limit="finite")
    not_ok = None if ok is None else ~np.asarray(ok, dtype=bool)
    if not_ok is not None and (not_ok & ~np.isfinite(q).all(axis=1)).any():
        i = int(np.argmax(not_ok & ~np.isfinite(q).all(axis=1)))
        raise SafetyError(f"sample {i} ({_where(t, i)}) is marked not ok (no IK solution); such a sample is "
                          f"never sent", sample=i, limit="valid")
    hit = _first(~np.isfinite(q))
    if hit:
        i, j = hit
        raise SafetyError(f"sample {i} ({_where(t, i)}): q{j + 1} is {float(q[i, j])!r}", sample=i, joint=j,
                          limit="finite")
    ms = step_times_ms(t)
    lim = np.asarray(arm.limits)
    for side, mask, name in (("below the lower", q < lim[:, 0], 0), ("above the upper", q > lim[:, 1], 1)):
        hit = _first(mask)
        if hit:
            i, j = hit
            raise SafetyError(f"sample {i} ({_where(t, i)}): q{j + 1} = {q[i, j]:.6g} rad is {side} limit "
                              f"{lim[j, name]:.6g} rad (arm limits)", sample=i, joint=j, limit="arm position")
    speed = np.abs(np.diff(q, axis=0)) / (ms[:, None] / 1000.0)
    _check_rate(t, "speed", speed, np.asarray(arm.speed_limits, dtype=float), "its limit {} (arm speed limit)",
                "arm speed")
    acc = _accelerations(q, ms)
    _check_rate(t, "accel", acc, np.broadcast_to(np.asarray(arm.accel_limits, dtype=float), (4,)),
                "its limit {} (arm acceleration limit)", "arm acceleration")
    if modules is not None:
        if len(modules.module_ids) != 4:
            raise SafetyError(f"the chain has {len(modules.module_ids)} modules; the arm has 4 joints")
        m = _module_coords(q, offsets, directions)
        lo = np.asarray(modules.min_pos, dtype=np.float32)
        hi = np.asarray(modules.max_pos, dtype=np.float32)
        for side, mask, vals, par in (("below", m < lo, lo, "FMINPOS"), ("above", m > hi, hi, "FMAXPOS")):
            hit = _first(mask)
            if hit:
                i, j = hit
                mid = modules.module_ids[j]
                raise SafetyError(f"sample {i} ({_where(t, i)}): q{j + 1} is sent to module {mid} as "
                                  f"{float(m[i, j]):.6g} rad, {side} the module's {par} {float(vals[j]):.6g} rad",
                                  sample=i, joint=j, module_id=mid, limit=par)
        mspeed = np.abs(np.diff(m.astype(float), axis=0)) / (ms[:, None] / 1000.0)
        _check_rate(t, "speed", mspeed, np.asarray(modules.max_vel, dtype=float), "the module's FMAXVEL {}",
                    "FMAXVEL", modules.module_ids)
        _check_rate(t, "accel", acc, np.asarray(modules.max_acc, dtype=float), "the module's FMAXACC {}",
                    "FMAXACC", modules.module_ids)
    if torque and t.size >= 3:
        qd = np.gradient(q, t, axis=0)
        tau = inverse_dynamics(arm, q, qd, np.gradient(qd, t, axis=0))
        chk = torque_check(arm, tau)
        hit = _first(chk.violated)
        if hit:
            i, j = hit
            lim_j = float(np.asarray(arm.torque_limits)[j])
            raise SafetyError(f"sample {i} ({_where(t, i)}): q{j + 1} (joint {j + 1}) needs {tau[i, j]:.6g} N m, "
                              f"beyond its torque limit {lim_j:.6g} N m (inverse dynamics of the samples)",
                              sample=i, joint=j, limit="torque")
    check_motion(arm, t, q, scene, margin, 0.0)     # the arm itself (always) and the scene, at and between samples
    if not_ok is not None and not_ok.any():            # what the limits above do not show (a collision, ...)
        i = int(np.argmax(not_ok))
        raise SafetyError(f"sample {i} ({_where(t, i)}) is marked not ok (a constraint of its track is not met: "
                          f"traj.violations() says which); such a sample is never sent", sample=i, limit="valid")
    return ms


#: Per rate kind: where it is (step i -> i + 1, or sample i + 1), the verb, the unit, the slack.
_RATES = {"speed": ("step {i} -> {k} ({w})", "move at", "rad/s", 0.0),
          "accel": ("sample {k} ({w})", "accelerate at", "rad/s^2", ACCEL_ROUNDING)}


def _check_rate(t, kind, values, bound, bound_text, limit, module_ids=None):
    """SafetyError at the first step where ``values`` (N - 1, 4) exceed ``bound`` (4,): the arm's limit or the
    module's (``module_ids``); accelerations with :data:`ACCEL_ROUNDING` of slack (a move planned at the limit
    passes)."""
    head, verb, unit, slack = _RATES[kind]
    hit = _first(values > bound * (1 + slack) + slack)
    if hit:
        i, j = hit
        mid = None if module_ids is None else module_ids[j]
        who = f"q{j + 1} (joint {j + 1})" if mid is None else f"module {mid} (q{j + 1})"
        where = head.format(i=i, k=i + 1, w=_where(t, i if kind == "speed" else i + 1))
        raise SafetyError(f"{where}: {who} would {verb} {values[i, j]:.6g} {unit}, above "
                          f"{bound_text.format(f'{bound[j]:.6g} {unit}')}", sample=i + 1, joint=j, module_id=mid,
                          limit=limit)


#: Most clearance evaluations the motion check may make per sample (with a floor of 100,000 in all) before it
#: refuses what it cannot prove.
MOTION_EVALS_PER_SAMPLE = 8
#: Most halvings of one step in the motion check (a step then is 2**-40 of its joint move).
MOTION_DEPTH = 40


def motion_radii(arm) -> np.ndarray:
    """(1 + n, 1 + n) m: ``R[k, j]`` bounds the distance of any point of capsule k (0 the column, k link k + 1)
    from the axis of joint j: how far the capsule's points move per radian of q_{j+1}.

    Joint 1 (yaw, the z axis through O): ``|a| + |d| + l_2 + ... + l_{k+1}`` (the horizontal reach of the
    chain up to the capsule's far end, plus the radial and lateral offsets a, d: the column's offset C-A
    turns at ``hypot(a, d)``); joint j >= 2 (pitch, its axis through chain point
    j - 1): the chain's length from that point to the capsule's far end, 0 where the capsule does not move
    with it. A rigid ``base_transform`` moves no distance.

    Examples
    --------
    >>> from redkin import powercube
    >>> motion_radii(powercube()).round(2).tolist()
    [[0.0, 0.0, 0.0, 0.0], [0.3, 0.3, 0.0, 0.0], [0.6, 0.6, 0.3, 0.0], [0.8, 0.8, 0.5, 0.2]]
    """
    lengths = np.concatenate([[0.0], np.asarray(arm.links, dtype=float)])
    k1 = lengths.size
    R = np.zeros((k1, k1))
    for k in range(k1):
        R[k, 0] = abs(float(arm.lateral_offset)) + lengths[1:k + 1].sum()
        if arm.radial_offset != 0.0:                  # the shoulder a in front of (behind) the yaw axis
            R[k, 0] += abs(float(arm.radial_offset))
        for j in range(1, k + 1):
            R[k, j] = lengths[j:k + 1].sum()
    return R


def _link_clearance(arm, q, scene, t):
    """(K, 1 + n) m: each capsule's smallest clearance to the scene's obstacles at configurations q (K, 1 + n),
    times t (in blocks of at most 2**21 capsule-obstacle pairs: bounded memory whatever K and the scene)."""
    from ..obstacles import clearances
    if not len(scene):
        return np.full(q.shape, np.inf)
    block = max(1, 2 ** 19 // len(scene))
    return np.concatenate([clearances(arm, q[a:a + block], scene, t[a:a + block]).min(axis=-1)
                           for a in range(0, q.shape[0], block)] or [np.zeros((0, q.shape[1]))])


def self_movers(n) -> np.ndarray:
    """(P + n, 1 + n): which capsules each self-clearance entry (:func:`redkin.obstacles.self_names` order) moves
    with: both capsules of a pair (their distance changes by at most the sum of their motions), one link over the
    floor (a fixed plane). The column moves only with a radial or lateral offset (its offset C-A turns with
    q1: :func:`motion_radii`, its row).

    Examples
    --------
    >>> self_movers(3).astype(int).tolist()
    [[1, 0, 1, 0], [1, 0, 0, 1], [0, 1, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    """
    from ..obstacles.selfcollision import floor_links, self_pairs
    pairs, links = self_pairs(n), floor_links(n)
    W = np.zeros((len(pairs) + len(links), n + 1))
    for c, (a, b) in enumerate(pairs):
        W[c, [a, b]] = 1.0
    for c, k in enumerate(links):
        W[len(pairs) + c, k] = 1.0
    return W


def _clearances(arm, q, scene, t, self_floor):
    """(K, 1 + n [+ P + n]) m: the capsules' clearances to the scene (:func:`_link_clearance`), then, unless
    ``self_floor`` is False, the self-clearances (:func:`redkin.obstacles.self_clearances`, that floor)."""
    c = _link_clearance(arm, q, scene, t)
    if self_floor is False:
        return c
    from ..obstacles.selfcollision import q_self_clearances
    return np.concatenate([c, q_self_clearances(arm, q, self_floor)], axis=1)


def _nearest(arm, q, scene, t, link):
    """The index of the obstacle nearest capsule ``link`` at configuration q (4,), time t."""
    from ..obstacles import clearances
    return int(np.argmin(clearances(arm, q, scene, t)[link]))


def check_motion(arm, t, q, scene, margin=0.0, floor=0.0, what="the trajectory", self_collision=True):
    """Refuse (SafetyError) a motion that comes within ``margin`` m of an obstacle at a sample, or that is not
    proven to stay ``floor`` m (default 0: no contact) from every obstacle between the samples; with
    ``self_collision`` (default) likewise a motion where the arm hits itself or the scene's floor
    (:mod:`redkin.obstacles.selfcollision`) at a sample (unless ``margin`` is -inf: the samples unchecked) or
    is not proven clear of itself (``floor`` m) between them.

    The modules move each joint from ``q[i]`` to ``q[i + 1]`` together, on the joint-space segment. On it no
    point of capsule k moves more than ``delta_k = sum_j |dq_j| R[k, j]`` (:func:`motion_radii`) from where
    it is at either end, nor an obstacle more than its speed times the step's time, so the clearance of the
    segment is at least ``(c_i + c_{i+1} - delta_k - 2 v dt) / 2`` with c the link's clearance at its ends
    (clearances are 1-Lipschitz in the points' motion). A step where that bound is below ``floor`` is halved at
    its midpoint (its clearance computed there), and so on, until every piece is proven, a midpoint is below
    ``floor`` (refused: where and how close), or more than :data:`MOTION_EVALS_PER_SAMPLE` evaluations per
    sample or :data:`MOTION_DEPTH` halvings would be needed (refused: not proven). Self-clearances get the
    same bound with ``delta`` the sum over the capsules the entry moves with (:func:`self_movers`: both
    capsules of a pair, the link alone over the fixed floor plane) and no obstacle speed.

    Parameters
    ----------
    arm : ArmModel (3 planar links)
    t : (N,) s, q : (N, 4) rad
        The samples; ``t`` places moving obstacles (pass equal times for a move whose timing is not known:
        the obstacles are then taken where they are then).
    scene : Scene or None
        None: no obstacles, the floor z = 0 (the arm's own body alone).
    margin : float
        m; the clearance required at every sample (self-clearance: 0, unless ``margin`` is -inf).
    floor : float
        m; the clearance proven between the samples.
    what : str
        How the messages name the motion.
    self_collision : bool
        Whether the arm's own capsules and the scene's ``floor`` are checked too.

    Examples
    --------
    >>> import numpy as np
    >>> from redkin import powercube
    >>> from redkin.obstacles import Scene, Sphere
    >>> q = np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])       # yaw 1 rad, arm stretched out
    >>> scene = Scene([Sphere((0.7 * np.cos(0.5), 0.7 * np.sin(0.5), 0.3), 0.05)])   # in between, not at the ends
    >>> check_motion(powercube(), [0.0, 1.0], q, scene, 0.02)
    Traceback (most recent call last):
    ...
    redkin.hardware.safety.SafetyError: the trajectory: the motion from sample 0 (t = 0 s) to sample 1 (t = 1 s) hits obstacle 0: link C-D (l4) comes to -0.085 m of it at 50% of the step (its ends are 0.2506 m and 0.2506 m clear); the motion between the samples is checked too
    """
    from ..obstacles import LINK_NAMES, Scene, as_scene
    from ..obstacles.selfcollision import self_names
    scene = Scene() if scene is None else as_scene(scene)
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    n1 = q.shape[1]
    self_floor = scene.floor if self_collision else False
    c = _clearances(arm, q, scene, t, self_floor)
    own = self_names(n1 - 1) if self_collision else ()
    need = np.concatenate([np.full(n1, margin), np.full(len(own), min(margin, 0.0))])
    low = ~(c >= need)
    if low.any():
        i, col = np.unravel_index(int(np.argmax(low)), low.shape)
        d = float(c[i, col])
        if col >= n1:
            raise SafetyError(f"{what}: sample {i} ({_where(t, i)}): the arm hits itself: {own[col - n1]} overlap by "
                              f"{-d:.4g} m (a self-collision)", sample=int(i), limit="self_collision")
        raise SafetyError(f"{what}: sample {i} ({_where(t, i)}): {LINK_NAMES[col]} is {d:.4g} m from obstacle "
                          f"{_nearest(arm, q[i], scene, t[i], col)} ({'colliding' if d < 0 else 'within'} the margin "
                          f"{margin:g} m; --obstacles)", sample=int(i), limit="obstacle")
    # the motion bound of each column: its capsules' (the scene's: one each; the arm's own: self_movers)
    W = np.eye(n1) if not own else np.concatenate([np.eye(n1), self_movers(n1 - 1)])
    R = W @ motion_radii(arm)
    v = max([float(o.speed) for o in scene] + [0.0]) * (np.arange(W.shape[0]) < n1)
    # the pieces still to prove: step index, parameter range [sa, sb] of the step, ends q, t, clearances
    idx = np.arange(t.size - 1)
    sa, sb = np.zeros(idx.size), np.ones(idx.size)
    qa, qb, ta, tb, ca, cb = q[:-1], q[1:], t[:-1], t[1:], c[:-1], c[1:]
    budget = max(100_000, MOTION_EVALS_PER_SAMPLE * t.size)
    for depth in range(MOTION_DEPTH + 1):
        delta = np.abs(qb - qa) @ R.T + 2 * v * np.abs(tb - ta)[:, None]
        todo = ~np.all((ca + cb - delta) / 2 >= floor, axis=1)
        if not todo.any():
            return
        idx, sa, sb, qa, qb, ta, tb, ca, cb = (x[todo] for x in (idx, sa, sb, qa, qb, ta, tb, ca, cb))
        budget -= idx.size
        if budget < 0 or depth == MOTION_DEPTH:
            i = int(idx[0])
            self_hit = not np.all((ca[0, n1:] + cb[0, n1:] - delta[0, n1:]) / 2 >= floor)
            raise SafetyError(f"{what}: the motion from sample {i} ({_where(t, i)}) to sample {i + 1} could not be "
                              f"proven clear of {'itself' if self_hit else 'the obstacles'} (it comes close to "
                              f"{'itself' if self_hit else 'them'} between the samples): choose a smaller --dt or a "
                              f"larger clearance", sample=i + 1, limit="self_collision" if self_hit else "obstacle")
        qm, tm, sm = (qa + qb) / 2, (ta + tb) / 2, (sa + sb) / 2
        cm = _clearances(arm, qm, scene, tm, self_floor)
        hit = ~(cm >= floor)
        if hit.any():
            r, link = np.unravel_index(int(np.argmax(hit)), hit.shape)
            i = int(idx[r])
            if link >= n1:
                verb = "hits itself" if cm[r, link] < 0 else f"comes within {floor:g} m of itself"
                raise SafetyError(f"{what}: the motion from sample {i} ({_where(t, i)}) to sample {i + 1} "
                                  f"({_where(t, i + 1)}) {verb}: the clearance of {own[link - n1]} is "
                                  f"{float(cm[r, link]):.4g} m "
                                  f"at {100 * sm[r]:.4g}% of the step (its ends are {float(c[i, link]):.4g} m and "
                                  f"{float(c[i + 1, link]):.4g} m clear; a self-collision); the motion between the "
                                  f"samples is checked too", sample=i + 1, limit="self_collision")
            k = _nearest(arm, qm[r], scene, tm[r], link)
            verb = "hits" if cm[r, link] < 0 else f"comes within {floor:g} m of"
            raise SafetyError(f"{what}: the motion from sample {i} ({_where(t, i)}) to sample {i + 1} "
                              f"({_where(t, i + 1)}) {verb} "
                              f"obstacle {k}: {LINK_NAMES[link]} comes to {float(cm[r, link]):.4g} m of it at "
                              f"{100 * sm[r]:.4g}% of the step (its ends are {float(c[i, link]):.4g} m and "
                              f"{float(c[i + 1, link]):.4g} m clear); the motion between the samples is checked too",
                              sample=i + 1, limit="obstacle")
        idx, sa, sb = np.concatenate([idx, idx]), np.concatenate([sa, sm]), np.concatenate([sm, sb])
        qa, qb = np.concatenate([qa, qm]), np.concatenate([qm, qb])
        ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
        ca, cb = np.concatenate([ca, cm]), np.concatenate([cm, cb])


def check_move(arm: ArmModel, q_from: ArrayLike, q_to: ArrayLike, t0: float = 0.0, scene: Scene | None = None,
               what: str = "the move") -> None:
    """Refuse (SafetyError) a joint-space move from ``q_from`` to ``q_to`` ((4,) rad) that is not proven clear of
    the arm itself, the floor and the scene's obstacles (:func:`check_motion` of the segment, the obstacles where
    they are at time ``t0``): an approach move, a module's own ramp. The start is where the arm is (not checked)."""
    check_motion(arm, [t0, t0], np.stack([np.asarray(q_from, dtype=float), np.asarray(q_to, dtype=float)]), scene,
                 -np.inf, 0.0, what)


def check_target(arm, q, modules: ModuleLimits | None = None, offsets=0.0, directions=1.0):
    """Check one target configuration ``q`` (4,) rad against the arm's and the modules' position limits."""
    q = np.asarray(q, dtype=float)
    if q.shape != (4,):
        raise SafetyError(f"the target must be 4 joint angles (rad), got shape {q.shape}")
    check_trajectory(arm.with_limits(speed_limits=[np.inf] * 4), [0.0, 1.0], np.stack([q, q]), modules,
                     offsets, directions, torque=False)


def check_start(q_now: ArrayLike, q0: ArrayLike, tolerance: float, module_ids: Sequence[int] | None = None) -> None:
    """The modules (``q_now`` (4,) rad) must be within ``tolerance`` rad of the first sample ``q0`` on every joint.

    Examples
    --------
    >>> check_start([0, 0, 0, 0.02], [0, 0, 0, 0], 0.01, (3, 4, 5, 6))
    Traceback (most recent call last):
    ...
    redkin.hardware.safety.SafetyError: module 6 (q4) is at 0.02 rad, 0.02 rad from the trajectory's first sample 0 rad (tolerance 0.01 rad); move there first (play(..., approach=True), redkin play --approach)
    """
    q_now = np.asarray(q_now, dtype=float)
    q0 = np.asarray(q0, dtype=float)
    d = np.abs(q_now - q0)
    _refuse_joint(~(d <= tolerance), module_ids, 0, lambda j, who: (
        f"{who} is at {q_now[j]:.6g} rad, {d[j]:.6g} rad from the trajectory's first sample {q0[j]:.6g} rad "
        f"(tolerance {tolerance:g} rad); move there first (play(..., approach=True), redkin play --approach)"))


def _refuse_joint(bad, module_ids, sample, message):
    """SafetyError (``limit="start"``) at the first joint j where ``bad`` (4,): ``message(j, who)`` with who the
    module (``module 6 (q4)``) or the joint (``q4``)."""
    if bad.any():
        j = int(np.argmax(bad))
        who = f"module {module_ids[j]} (q{j + 1})" if module_ids is not None else f"q{j + 1}"
        raise SafetyError(message(j, who), sample=sample, joint=j,
                          module_id=None if module_ids is None else module_ids[j], limit="start")


def check_first_step(arm, q_now, q1, ms0, modules: ModuleLimits | None = None, module_ids=None):
    """The first step as the modules will run it, from where they are (``q_now`` (4,) rad) to the sample
    ``q1`` in ``ms0`` ms, within the speed limits (the arm's and FMAXVEL): the start tolerance must not let
    it ask for more than the checked steps."""
    q_now = np.asarray(q_now, dtype=float)
    speed = np.abs(np.asarray(q1, dtype=float) - q_now) / (float(ms0) / 1000.0)
    vmax = np.asarray(arm.speed_limits, dtype=float)
    if modules is not None:
        vmax = np.minimum(vmax, np.asarray(modules.max_vel, dtype=float))
    _refuse_joint(~(speed <= vmax), module_ids, 1, lambda j, who: (
        f"the first step, from where {who} is ({q_now[j]:.6g} rad), would move it at {speed[j]:.6g} rad/s, above "
        f"{vmax[j]:.6g} rad/s; move to the first sample first (a smaller start_tolerance, or approach=True / "
        f"--approach)"))


def check_flags(t, flags, what="the file"):
    """Refuse a trajectory any of whose flags is 0 (or not 0/1): ``flags`` maps a column name (``ok``,
    ``ok_limits``, ``ok_speed``, ``ok_accel``, ``ok_torque``, ``ok_collision``, ``ok_self_collision``, any
    ``ok_*``) to its (N,) values. The message names the first flagged sample, its time, every kind flagged
    there and how many samples each kind flags.

    Examples
    --------
    >>> check_flags([0.0, 0.01, 0.02], {"ok": [1, 0, 0], "ok_accel": [1, 0, 0], "ok_speed": [1, 1, 0]})
    Traceback (most recent call last):
    ...
    redkin.hardware.safety.SafetyError: the file marks sample 1 (t = 0.01 s) as violating: ok_accel = 0 (an acceleration limit), ok = 0 (not every constraint its track was asked to meet is met); flagged samples: ok_accel 2, ok_speed 1, ok 2; a trajectory with a violation is never sent
    """
    t = np.asarray(t, dtype=float)
    names = sorted(flags, key=lambda k: (k == "ok", k))        # the kinds first, the summary flag last
    vals = {k: np.asarray(flags[k], dtype=float) for k in names}
    for k, v in vals.items():
        odd = ~((v == 0) | (v == 1))
        if odd.any():
            i = int(np.argmax(odd))
            raise SafetyError(f"{what}: column {k}, sample {i}: {float(v[i])!r} is not a flag "
                              f"(1 = meets, 0 = violates)",
                              sample=i, limit=k)
    bad = {k: v == 0 for k, v in vals.items()}
    if not any(b.any() for b in bad.values()):
        return
    i = min(int(np.argmax(b)) for b in bad.values() if b.any())
    here = [f"{k} = 0 ({FLAG_KINDS.get(k, k[3:] if k.startswith('ok_') else k)})" for k in names if bad[k][i]]
    counts = ", ".join(f"{k} {int(bad[k].sum())}" for k in names if bad[k].any())
    raise SafetyError(f"{what} marks sample {i} ({_where(t, i)}) as violating: {', '.join(here)}; flagged samples: "
                      f"{counts}; a trajectory with a violation is never sent", sample=i,
                      limit=next(k for k in names if bad[k][i]))

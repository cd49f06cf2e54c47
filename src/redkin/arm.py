""":class:`Arm`: the arm model with the library's functions as methods, and the :func:`powercube` preset.

:class:`Arm` is :class:`redkin.models.ArmModel` (the same immutable value:
geometry, limits, equal by value) plus methods, each one call of a function
of a layer below with the arm as its first argument and the function's own
signature minus ``arm`` (``tests/test_arm_methods.py`` checks every one). The
functions are the reference, with the full documentation; ``help(arm.ik_all)``
names the function to read.
"""
from __future__ import annotations

import dataclasses
import importlib
import os
import pathlib
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from . import dynamics, kinematics, redundancy
from . import obstacles as _obstacles
from .models import convention as _convention
from .models import mjcf as _mjcf_models
from .models import presets
from .models import urdf
from ._typing import ArrayLike, Branch, FloatArray, RunningViewer
from .kinematics import IKSolution, inverse
from .models.arm import ArmModel
from .obstacles import Scene, Shape
from .planning import BestEps, Policy, Trajectory
from .planning.objectives import Objective
from .planning.paths import Path
from .redundancy import JointRanges, NearestSolution, RedundantRange, RedundantRegion
from .redundancy.planar import SampledSet
from .redundancy.ik import Either
from .obstacles import ranges as _ranges
from .planning import optimum as _optimum
from .planning.objectives import DEFAULT_GRID_STEP
from .planning import timing as _timing
from .planning.track import track as _track
from .redundancy import ik as _ik
from .sim import mjcf as _mjcf

__all__ = ["Arm", "powercube", "YawPlanarArm", "from_urdf", "from_mjcf"]


@dataclasses.dataclass(frozen=True, eq=False, repr=False)   # frozen on the subclass too; ArmModel's eq and repr
class Arm(ArmModel):
    """A yaw joint and n planar pitch links (paper Fig. 2: n = 3), with methods.

    Parameters as :class:`redkin.models.ArmModel`: ``base_height`` (m),
    ``links`` (l2, ..., l_{n+1}) (m), ``limits`` (1 + n, 2) (rad), ``speed_limits``
    (1 + n,) (rad/s), ``name``, ``inertia`` (:class:`redkin.models.Inertia`),
    ``torque_limits`` (1 + n,) (N m).

    Every method takes leading batch dimensions where its function does: ``q``
    of shape ``(..., 1 + n)`` (rad), ``p`` of shape ``(..., 3)`` (m). Each is one
    call of the function it names, with the arm as its first argument.

    Examples
    --------
    >>> arm = Arm(base_height=0.30, links=(0.30, 0.30, 0.20))
    >>> arm.position([0, 0, 0, 0])
    array([0.8, 0. , 0.3])
    """

    # -- forward kinematics (redkin.kinematics.forward) ---------------------------------------
    def fk(self, q: ArrayLike) -> FloatArray:
        """End-effector transform (..., 4, 4) of ``q`` (..., 1 + n) rad, eq. (11): :func:`redkin.kinematics.fk`."""
        return kinematics.fk(self, q)

    def position(self, q: ArrayLike) -> FloatArray:
        """End point D (..., 3) m of ``q`` (..., 1 + n) rad, eqs. (12)/(15): :func:`redkin.kinematics.position`.

        Examples
        --------
        >>> powercube().position([0, 1.5707963267948966, 0, 0]).round(12)
        array([0. , 0. , 1.1])
        """
        return kinematics.position(self, q)

    def joint_positions(self, q: ArrayLike) -> FloatArray:
        """The chain's points O, A, ..., D (..., 2 + n, 3) m: :func:`redkin.kinematics.joint_positions`."""
        return kinematics.joint_positions(self, q)

    def jacobian(self, q: ArrayLike) -> FloatArray:
        """Position Jacobian dD/dq (..., 3, 1 + n) m/rad, eqs. (16)-(17) corrected: :func:`redkin.kinematics.jacobian`."""
        return kinematics.jacobian(self, q)

    def manipulability(self, q: ArrayLike) -> FloatArray:
        """Yoshikawa manipulability (...) m^3, eq. (45): :func:`redkin.kinematics.manipulability`."""
        return kinematics.manipulability(self, q)

    def null_space(self, q: ArrayLike) -> FloatArray:
        """Unit self-motion direction (..., 1 + n), the kernel of J: :func:`redkin.kinematics.null_space`."""
        return kinematics.null_space(self, q)

    # -- inverse kinematics (redkin.kinematics, redkin.redundancy) ----------------------------
    def ik(self, p: ArrayLike, eps: ArrayLike | None = None, base: int | Either = _ik.EITHER,
           elbow: int | Either = _ik.EITHER, q1_hint: ArrayLike | None = None, q2_hint: ArrayLike | None = None, *,
           q_seed: ArrayLike | None = None,
           weights: ArrayLike | None = None, norm: str = "l2", eps_range: tuple[float, float] | None = None,
           phi: ArrayLike | None = None) -> IKSolution | NearestSolution:
        """One IK branch at ``eps``, or (``q_seed=``) the nearest solution over every eps: :func:`redkin.redundancy.ik.ik`.

        Examples
        --------
        >>> arm = powercube("lwa")
        >>> arm.ik([0.45, 0.0, 0.35], -1.0, base=+1, elbow=-1).q.round(4).tolist()
        [0.0, 1.3965, -1.6566, -0.7399]
        """
        return _ik.ik(self, p, eps, base, elbow, q1_hint, q2_hint, q_seed=q_seed, weights=weights, norm=norm,
                      eps_range=eps_range, phi=phi)

    def ik_all(self, p: ArrayLike, eps: ArrayLike | None = None, q1_hint: ArrayLike | None = None,
               q2_hint: ArrayLike | None = None, *, out: IKSolution | tuple | None = None,
               phi: ArrayLike | None = None) -> IKSolution:
        """All four IK branches, ``q`` (..., 4, 1 + n), at ``eps`` (or ``phi``): :func:`redkin.kinematics.ik_all`.

        Examples
        --------
        >>> sols = powercube("lwa").ik_all([0.45, 0.0, 0.35], eps=-1.0)
        >>> sols.ok.tolist(), sols[0].reasons().item()
        ([False, True, False, False], 'q4 outside its limits')
        """
        return kinematics.ik_all(self, p, eps, q1_hint, q2_hint, out=out, phi=phi)

    # -- redundant space (redkin.redundancy, redkin.obstacles) --------------------------------
    def redundant_range(self, p: ArrayLike, q1_hint: float | None = None, *,
                        obstacles: Scene | Shape | Sequence[Shape] | str | os.PathLike | None = None,
                        margin: float = 0.0, t: float | None = None) -> RedundantRange:
        """Exact feasible eps set of one target per branch, collision-free with ``obstacles``: :func:`redkin.obstacles.ranges.redundant_range`."""
        return _ranges.redundant_range(self, p, q1_hint, obstacles=obstacles, margin=margin, t=t)

    def redundant_set(self, p: ArrayLike, q1_hint: float | None = None, slices: int = 720,
                      resolution: int | None = None) -> RedundantRange | RedundantRegion | SampledSet:
        """The feasible redundant parameters of one target, for any n: :func:`redkin.redundancy.redundant_set`."""
        return redundancy.redundant_set(self, p, q1_hint, slices, resolution)

    def to_urdf(self, path: str | os.PathLike) -> pathlib.Path:
        """Write the arm as a URDF file; :func:`from_urdf` reads it back equal: :func:`redkin.models.urdf.to_urdf`."""
        return urdf.to_urdf(self, path)

    # -- the robot's joint convention (redkin.models.convention) ---------------------------------
    @property
    def joint_names(self) -> tuple:
        """The robot's names of the 1 + n moving joints, model order: :func:`redkin.models.convention.joint_names`."""
        return _convention.joint_names(self)

    def to_robot(self, q: ArrayLike, as_dict: bool = True, locked: bool = False) -> dict[str, FloatArray] | FloatArray:
        """The robot's joint values (names, signs, zeros) of model configurations (..., 1 + n) (rad):
        :func:`redkin.models.convention.to_robot`."""
        return _convention.to_robot(self, q, as_dict, locked)

    def from_robot(self, cfg: dict[str, ArrayLike] | ArrayLike) -> np.ndarray:
        """Model configurations (..., 1 + n) (rad) of the robot's joint values (a dict or an array):
        :func:`redkin.models.convention.from_robot`."""
        return _convention.from_robot(self, cfg)

    # -- obstacles (redkin.obstacles) ---------------------------------------------------------
    def clearance(self, q: ArrayLike, scene: Scene | Shape | Sequence[Shape] | str | os.PathLike | None = None,
                  t: ArrayLike | None = None, self_collision: bool = True) -> FloatArray:
        """Smallest signed distance (...) m of the link capsules to ``scene`` and to the arm itself (no scene: the
        self-clearance alone): :func:`redkin.obstacles.clearance`."""
        return _obstacles.clearance(self, q, scene, t, self_collision)

    def clearances(self, q: ArrayLike, scene: Scene | Shape | Sequence[Shape] | str | os.PathLike,
                   t: ArrayLike | None = None) -> FloatArray:
        """Signed distance (..., 1 + n, n_obstacles) m of each capsule to each obstacle: :func:`redkin.obstacles.clearances`."""
        return _obstacles.clearances(self, q, scene, t)

    def self_motion(self, p: ArrayLike, eps: ArrayLike, q1_hint: float | None = None) -> inverse.IKSolution:
        """The configurations along ``eps`` with the end point held at ``p``: :func:`redkin.redundancy.self_motion`."""
        return redundancy.self_motion(self, p, eps, q1_hint)

    def joint_ranges(self, p: ArrayLike, eps_range: tuple[float, float], q1_hint: float | None = None) -> JointRanges:
        """Exact min/max of each joint over an eps range, Figs. 12-13: :func:`redkin.redundancy.joint_ranges`."""
        return redundancy.joint_ranges(self, p, eps_range, q1_hint)

    def redundancy_map(self, points: ArrayLike, q1_hint: ArrayLike | None = None) -> np.ndarray:
        """Measure (..., 4 branches) rad of the feasible eps set per target: :func:`redkin.redundancy.redundancy_map`."""
        return redundancy.redundancy_map(self, points, q1_hint)

    def best_eps(self, p: ArrayLike, objective: str | Objective | Callable[[ArmModel, FloatArray], ArrayLike] = "manipulability",
                 branch: Branch | str = "all", eps_range: tuple[float, float] | None = None,
                 grid_step: float = DEFAULT_GRID_STEP, iterations: int = 40) -> BestEps:
        """The eps that maximises an objective for one target, on every branch, with ties: :func:`redkin.best_eps`.

        Examples
        --------
        >>> r = powercube("lwa").best_eps([0.1, 0.15, 0.4])
        >>> r.best.branch, round(r.best.eps, 3), r.ties
        ((1, 1), 2.418, ((1, 1), (-1, 1)))
        """
        return _optimum.best_eps(self, p, objective, branch, eps_range, grid_step, iterations)

    # -- trajectories (redkin.planning) -------------------------------------------------------
    def track(self, path: Path | Callable[[FloatArray], ArrayLike], dt: float = 0.01,
              policy: Policy | str | Objective | Callable[..., ArrayLike] = "manipulability",
              branch: Branch | str | None = None, *, duration: float | None = None,
              eps_range: tuple[float, float] | None = None, start: ArrayLike | None = None,
              rest: str | bool = "auto", progress: Callable[[str], object] | None = None,
              torque_limits: bool = False, obstacles: Scene | None = None, margin: float | None = None,
              retime: bool | Mapping = False,
              self_collision: bool = True, **options: Any) -> Trajectory:
        """Follow a path with chosen, continuous eps (phi for n links), §4 eqs. (43)-(47): :func:`redkin.track`.

        Examples
        --------
        >>> from redkin import paths
        >>> tr = powercube().track(paths.eq43(), 0.1, "constant", eps=-0.5)
        >>> tr.q.shape, bool(tr.valid.all())
        ((31, 4), True)
        """
        return _track(self, path, dt, policy, branch, duration=duration, eps_range=eps_range, start=start, rest=rest,
                      progress=progress, torque_limits=torque_limits, obstacles=obstacles, margin=margin, retime=retime,
                      self_collision=self_collision, **options)

    def joint_move(self, q0: ArrayLike, q1: ArrayLike, duration: float | None = None, *, profile: str = "quintic",
                   max_speed: ArrayLike | None = None, max_accel: ArrayLike | None = None,
                   max_jerk: ArrayLike | None = None,
                   dt: float = 0.01, name: str = "joint_move") -> Trajectory:
        """A straight joint-space move from rest to rest (``jtraj``; ``profile="jerk"``: ruckig): :func:`redkin.joint_move`."""
        return _timing.joint_move(self, q0, q1, duration, profile=profile, max_speed=max_speed, max_accel=max_accel,
                                  max_jerk=max_jerk, dt=dt, name=name)

    # -- dynamics (redkin.dynamics) and simulation (redkin.sim) ---------------------------------
    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, gravity: bool = True) -> FloatArray:
        """Joint torques (..., 1 + n) N m by recursive Newton-Euler: :func:`redkin.dynamics.inverse_dynamics`.

        Examples
        --------
        >>> powercube().inverse_dynamics([0, 0, 0, 0], [0] * 4, [0] * 4).round(3).tolist()
        [0.0, 62.877, 21.275, 3.118]
        """
        return dynamics.inverse_dynamics(self, q, qd, qdd, gravity)

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """Joint-space inertia matrix M(q) (..., 1 + n, 1 + n) kg m^2: :func:`redkin.dynamics.mass_matrix`."""
        return dynamics.mass_matrix(self, q)

    def gravity_torque(self, q: ArrayLike) -> FloatArray:
        """g(q) (..., 1 + n) N m, the torques that hold the arm still: :func:`redkin.dynamics.gravity_torque`."""
        return dynamics.gravity_torque(self, q)

    def bias_torque(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """c(q, qd) (..., 1 + n) N m, Coriolis and centrifugal torques: :func:`redkin.dynamics.bias_torque`."""
        return dynamics.bias_torque(self, q, qd)

    def to_mjcf(self, timestep: float = 0.001, damping: ArrayLike = 0.0, armature: ArrayLike = 0.0, limits: bool = True,
                payload: bool = True, integrator: str = "Euler",
                energy: bool = False) -> str:
        """The MJCF text of the arm for MuJoCo, from the same parameters: :func:`redkin.sim.to_mjcf`."""
        return _mjcf.to_mjcf(self, timestep, damping, armature, limits, payload, integrator, energy)

    # -- the viewer (redkin.viz.viewer, loaded when called) ----------------------------------
    def show(self, q: ArrayLike | None = None, traj: Trajectory | None = None, *, host: str = "127.0.0.1",
             port: int = 8080, scene: Scene | None = None, margin: float = 0.0) -> RunningViewer:
        """Open the interactive redundancy explorer on this arm at ``q``: :func:`redkin.viz.viewer.show`.

        The viewer is a layer above this one and an optional extra (viser); it is
        imported when called, as pandas' ``DataFrame.plot`` loads its plotting
        backend, so that importing redkin never imports viser.
        """
        return importlib.import_module("redkin.viz.viewer").show(self, q, traj, host=host, port=port, scene=scene,
                                                                  margin=margin)


def powercube(limits: str = "paper") -> Arm:
    """The paper's SCHUNK PowerCube arm as an :class:`Arm`: :func:`redkin.models.powercube` with methods.

    ``limits`` is ``"paper"`` ([-pi, pi] on every joint) or ``"lwa"`` (SCHUNK's
    LWA URDF: +-3.1415 rad on q1, +-1.97 rad on q2-q4); 2.0 rad/s on every joint.

    Examples
    --------
    >>> powercube("lwa").limits[1].tolist()
    [-1.97, 1.97]
    """
    return presets.powercube(limits, cls=Arm)


#: The n-link arm class (eqs. 40-42): :class:`Arm` itself, which takes any n in 2..11 planar links;
#: n = 3 is the paper's arm (and :func:`powercube`). A second name for the same class, not a subclass.
YawPlanarArm = Arm


def from_urdf(path: str | os.PathLike, base: str | None = None, tip: str | None = None,
              lock: Mapping[str, float] | None = None, tol: float | None = None, name: str | None = None) -> Arm:
    """An :class:`Arm` read from a URDF chain (:func:`redkin.models.urdf.load_chain`: structure detected, tolerances).

    ``base``/``tip``: link names; ``lock``: ``{joint: value}`` (rad or m) held fixed;
    ``tol`` (rad and m): accept the structure within it (CAD rounding) and record
    ``arm.model_error`` (m); default strict. The arm keeps the robot's joint
    convention: ``arm.joint_names``, ``arm.to_robot(q)``, ``arm.from_robot(cfg)``.

    Examples
    --------
    >>> arm = from_urdf(urdf.DATA / "lwa_like_7dof.urdf", base="base_link", tip="tool0",
    ...                 lock={"arm_3_joint": 0.0, "arm_5_joint": 0.0, "arm_7_joint": 0.0})
    >>> arm.links, arm.n_links
    ((0.3, 0.3, 0.2), 3)
    """
    return urdf.from_urdf(path, base, tip, lock, cls=Arm, name=name, tol=tol)


def from_mjcf(path: str | os.PathLike, base: str | None = None, tip: str | None = None,
              lock: Mapping[str, float] | None = None, tol: float | None = None, name: str | None = None) -> Arm:
    """An :class:`Arm` read from an MJCF model (:func:`redkin.models.mjcf.load_chain`; MuJoCo compiles the file).

    Bodies (and sites) are the links (``base``/``tip`` are their names; default the
    world and the only leaf), joints by their names; the same structure detection
    as :func:`from_urdf`.

    Examples
    --------
    >>> arm = from_mjcf(urdf.DATA / "powercube_4dof.xml", tip="tool0")
    >>> arm.links, arm.joint_names[1], arm.convention.signs[1]
    ((0.3, 0.3, 0.2), 'shoulder', -1.0)
    """
    return _mjcf_models.from_mjcf(path, base, tip, lock, cls=Arm, name=name, tol=tol)

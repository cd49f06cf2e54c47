"""``redkin view``: the interactive redundancy explorer, a local web app built on viser.

:class:`Viewer` starts a viser server (its web client is in the viser wheel: the
page loads with no network) and draws the arm, a draggable target, the eps
slider with the feasible intervals of the branch, the joint bars, manipulability
and the joint-limit margin, and plays a trajectory back. Every number comes from
:mod:`redkin.viz.explorer` (the state logic, tested without a browser); this
module only moves viser's scene nodes and GUI elements.

With a scene (``scene=``, a :class:`redkin.Scene`) the obstacles are drawn;
each static obstacle except a plane has a translation gizmo (dragging it swaps
in a new Scene and re-applies the state); moving obstacles follow the state's
time (the playback time, else the *scene time* slider) and have no gizmo.

The page's state is also in the panel as JSON (``<pre id="redkin-state">``, SI
units, full precision: what the browser test reads and what a user copies).

From Python: ``redkin.viz.viewer.show(arm, q)``, ``arm.show(q)`` or
``traj.show()`` return a running :class:`Viewer` (``.url``, ``.stop()``,
``.wait()``); see docs/viewer.md. One builder serves every arm: an arm of n
planar links gets one slider per redundant parameter (n - 2 of them: eps for
n = 3, the link angles phi_k otherwise), each with its feasible track under it
(:mod:`redkin.viz.tracks`); the joints, names and limits come from the arm.
"""
from __future__ import annotations

import contextlib
import errno
import functools
import io
import json
import math
import socket
import threading
import time

import numpy as np

from .._typing import ArrayLike
from ..kinematics import forward as kinematics, inverse
from ..models.arm import ArmModel
from ..obstacles import Box, Capsule, Plane, Scene, Sphere
from ..planning import Trajectory
from . import explorer as X
from . import shapes, tracks, widgets

__all__ = ["Viewer", "show", "check_port", "DEFAULT_HOST", "DEFAULT_PORT"]

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8080
_LINK = (70, 130, 200)
_COLUMN = (110, 120, 135)
_JOINT = (60, 68, 82)
_BAD = (225, 50, 50)
_NEAR = (245, 150, 30)
_OBSTACLE = (150, 110, 80)
_PLANE = (170, 170, 160)
_BRANCH_LABELS = {b: "base %+d, elbow %+d" % b for b in inverse.BRANCHES}


def check_port(host, port):
    """Raise :class:`OSError` (EADDRINUSE, one line) if a server already listens on ``host:port``.

    viser itself would move to the next free port; ``redkin view --port`` means that port.
    ``port=0`` (any free port) is not checked.
    """
    if isinstance(port, bool) or not isinstance(port, (int, np.integer)):
        raise TypeError(f"port must be an int, got {port!r}")
    port = int(port)
    if not 0 <= port < 65536:
        raise ValueError(f"port must be in 0..65535 (0: any free port), got {port}")
    if port == 0:
        return
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)     # as asyncio's server does
        try:
            s.bind((host, port))
        except OSError as e:
            if e.errno == errno.EADDRINUSE:
                raise OSError(errno.EADDRINUSE, f"port {port} on {host} is in use; choose another --port") from None
            raise OSError(e.errno, f"cannot listen on {host}:{port}: {e.strerror}") from None


class Viewer:
    """A running redundancy explorer for one arm (a viser server in background threads).

    Parameters
    ----------
    arm : ArmModel or Arm
    q : array_like, (1 + n,), optional
        rad; the first configuration (its end point becomes the target).
        Default: :func:`redkin.viz.explorer.initial_state`. An arm of n planar
        links gets n - 2 sliders (:meth:`set_phi`; for n = 3 the eps slider, :meth:`set_eps`).
    traj : Trajectory, optional
        A trajectory of this arm to play back (its path is drawn, eps(t), the tool's angle, plotted).
    host, port :
        Where to listen (default 127.0.0.1:8080; the port must be free; 0: any free port).
    scene : Scene, optional
        Obstacles (:class:`redkin.Scene`; default: those ``traj`` was tracked among, if any; arms of 3
        planar links): drawn, with a second track layer of collision-free eps, the clearance, links red in
        collision (orange within ``margin``), and a "best ε for clearance" button.
    margin : float
        m; the clearance floor of the collision-free layer (default 0).

    Attributes
    ----------
    url : str
    state : ViewState
    pose : Pose
    scene : Scene or None
        The current obstacles (a new value after each gizmo drag).
    """

    def __init__(self, arm, q=None, traj=None, *, host=DEFAULT_HOST, port=DEFAULT_PORT, scene=None, margin=0.0):
        import viser
        from ..obstacles import as_scene
        if traj is not None and traj.q.shape[-1] != arm.n_links + 1:
            raise ValueError(f"traj: a trajectory of {traj.q.shape[-1]} joints; this arm has {arm.n_links + 1}")
        margin = float(margin)
        if not (math.isfinite(margin) and margin >= 0):
            raise ValueError(f"margin must be a finite length >= 0 (m), got {margin!r}")
        if scene is None and traj is not None and traj.info.obstacles is not None:
            from ..obstacles import Scene                    # a trajectory tracked among obstacles brings them
            scene = Scene.from_dict(traj.info.obstacles)
            margin = margin or float(traj.info.margin or 0.0)
        scene = None if scene is None else as_scene(scene, "scene")
        X.check_scene(arm, scene)
        check_port(host, port)
        self.arm, self.traj, self.margin = arm, traj, margin
        self._scene = scene
        self._lock = threading.RLock()
        self._pushing = False
        self._playing = threading.Event()
        self._player = None
        with contextlib.redirect_stdout(io.StringIO()):     # viser prints a banner; the CLI prints one line
            self.server = viser.ViserServer(host=host, port=int(port), label="redkin view", verbose=False)
        if int(port) and self.server.get_port() != int(port):
            self._stop_server()
            raise OSError(errno.EADDRINUSE, f"port {port} on {host} is in use; choose another --port")
        self.url = f"http://{'[' + host + ']' if ':' in host else host}:{self.server.get_port()}"
        self._state = self._pose = self._last_ok = None
        try:
            state = X.sample_state(traj, 0) if traj is not None else \
                X.initial_state(arm, q, scene=self._scene, margin=self.margin)
            self._build_scene(state)
            self._build_gui(state)
            self._apply(state, source="init")
        except BaseException:                                # bad q, bad trajectory: no server left behind
            self._stop_server()
            raise

    # -- public -----------------------------------------------------------------------------------
    @property
    def state(self):
        with self._lock:
            return self._state

    @property
    def pose(self):
        with self._lock:
            return self._pose

    @property
    def scene(self):
        with self._lock:
            return self._scene

    def set_scene(self, scene):
        """Swap in a new :class:`redkin.Scene` with the same obstacles' kinds (after a drag) and re-apply the state."""
        from ..obstacles import as_scene
        scene = as_scene(scene, "scene")
        with self._lock:
            if self._scene is None or len(scene) != len(self._scene):
                raise ValueError("set_scene: the new scene must have as many obstacles as the one drawn")
            self._scene = scene
            self._place_obstacles()
            self._apply(self._state, source="scene")

    def move_obstacle(self, k, d):
        """Move static obstacle ``k`` by ``d`` (m, (3,)) (what its gizmo does) and re-apply the state."""
        with self._lock:
            obs = list(self._scene)
            if obs[k].moving:
                raise ValueError(f"obstacle {k} moves with time; only static obstacles are dragged")
            obs[k] = obs[k].translated(d)
            self.set_scene(type(self._scene)(obs))

    def set_time(self, t):
        """Place moving obstacles at time ``t`` (s) (without a trajectory: the *scene time* slider)."""
        import dataclasses
        self.set_state(dataclasses.replace(self.state, t=float(t), sample=None))

    def set_state(self, state):
        """Show ``state`` (a :class:`redkin.viz.explorer.ViewState`); pauses playback."""
        self.pause()
        self._apply(state)

    def set_eps(self, eps):
        """An arm of 3 planar links: move eps (rad) at the current target and branch (``set_phi((eps,))``)."""
        d = self.arm.n_links - 2
        if d != 1:
            raise ValueError(f"set_eps: an arm of {self.arm.n_links} planar links has {d} redundant angles phi; "
                             f"use set_phi")
        self.set_phi((float(eps),))

    def set_target(self, p):
        """Move the target (m) keeping eps and branch."""
        import dataclasses
        self.set_state(dataclasses.replace(self.state, p=tuple(p), sample=None))

    def set_branch(self, branch):
        """Switch the IK branch ``(base, elbow)``."""
        import dataclasses
        self.set_state(dataclasses.replace(self.state, branch=branch, sample=None))

    def set_phi(self, phi):
        """Move the n - 2 redundant parameters phi (rad; (eps,) for n = 3) at the current target and branch."""
        import dataclasses
        phi = tuple(float(v) for v in np.asarray(phi, dtype=float).reshape(-1))
        if len(phi) != self.arm.n_links - 2:
            raise ValueError(f"set_phi: an arm of {self.arm.n_links} planar links takes {self.arm.n_links - 2} "
                             f"angles, got {len(phi)}")
        self.set_state(dataclasses.replace(self.state, phi=phi, sample=None))

    def best(self, objective):
        """Move phi (eps) to the best of ``objective`` ("manipulability", "limits", with a scene "clearance") on
        the current branch (with a scene: among the collision-free eps); False if none."""
        s = X.best_state(self.arm, self.state, objective, self.scene, self.margin)
        if s is None:
            return False
        self.set_state(s)
        return True

    def show_sample(self, i):
        """Show sample ``i`` of the loaded trajectory."""
        self._apply(X.sample_state(self.traj, i))

    def play(self):
        """Start (or resume) the playback of the loaded trajectory, in real time, looping."""
        if self.traj is None or self._playing.is_set():
            return
        self._playing.set()
        self._player = threading.Thread(target=self._play_loop, daemon=True, name="redkin-view-play")
        self._player.start()

    def pause(self):
        """Pause the playback."""
        self._playing.clear()
        p = self._player
        if p is not None and p is not threading.current_thread():
            p.join(timeout=2.0)
        self._player = None
        if self.traj is not None:
            with self._push():
                self._play_btn.label = "play"

    def wait(self):
        """Block until Ctrl-C (the CLI's loop)."""
        while True:
            time.sleep(3600)

    def stop(self):
        """Stop the playback and the server."""
        self.pause()
        self._stop_server()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()

    def __repr__(self):
        return f"Viewer({self.url}, {self.state})"

    # -- scene ------------------------------------------------------------------------------------
    def _stop_server(self):
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

    def _add_readouts(self, gui):
        """The folders every panel shares: joint bars, numbers, view options, the state JSON."""
        with gui.add_folder("Joints (deg)"):
            self._bars = gui.add_html("")
        with gui.add_folder("Numbers"):
            self._numbers = gui.add_markdown("")
        with gui.add_folder("View"):
            self._reach_box = gui.add_checkbox("reach sphere", initial_value=False)
        with gui.add_folder("State (SI, JSON)", expand_by_default=True):
            self._json = gui.add_html(widgets.state_html("{}"))

    def _build_scene(self, state):
        sc, arm = self.server.scene, self.arm
        # No HDR environment map: its prefiltering takes seconds in software WebGL (no GPU, as in CI);
        # a hemisphere light and viser's default directional light (with shadows) light the arm instead.
        sc.configure_environment_map(None)
        sc.add_light_hemisphere("/light/sky", sky_color=(255, 255, 255), ground_color=(120, 120, 130), intensity=2.2)
        r = [max(v, 0.004) for v in shapes.link_radii(arm)]         # a zero radius is drawn as a thin line
        reach = arm.reach + arm.base_height
        sc.add_grid("/floor", width=2 * reach, height=2 * reach, cell_size=0.1, section_size=0.5,
                    plane="xy", position=(0.0, 0.0, 0.0))
        # the column up the yaw axis (it stands still), then the offset a, d to the shoulder (turns with q1)
        col, off = shapes.arm_segments(arm, kinematics.joint_positions(arm, np.zeros(len(arm.links) + 1)))[:2]
        pos, wxyz, length = shapes.segment_frame(*col)
        v, f = shapes.capsule_mesh(r[0], length)
        self._column = [sc.add_mesh_simple("/arm/column", v, f, color=_COLUMN, position=pos, wxyz=wxyz)]
        length = float(np.linalg.norm(off[1] - off[0]))
        if length > 0.0:
            v, f = shapes.capsule_mesh(r[0], length)
            self._column.append(sc.add_mesh_simple("/arm/offset", v, f, color=_COLUMN))
        self._links = []
        for k, length in enumerate(arm.links):
            v, f = shapes.capsule_mesh(r[k + 1], length)
            self._links.append(sc.add_mesh_simple(f"/arm/link{k + 2}", v, f, color=_LINK))
        self._moving = [(1, h) for h in self._column[1:]] + [(k + 2, h) for k, h in enumerate(self._links)]
        self._joints = [sc.add_icosphere(f"/arm/joint{k}", radius=max(r[k - 1], r[k]) * 1.15, color=_JOINT,
                                         subdivisions=2) for k in range(1, len(arm.links) + 1)]
        self._tool = sc.add_icosphere("/arm/tool", radius=0.018, color=(250, 176, 5), subdivisions=2)
        self._target = sc.add_transform_controls("/target", scale=0.18, disable_rotations=True,
                                                 position=state.p, depth_test=False)
        sc.add_icosphere("/target/ball", radius=0.012, color=(230, 73, 128), subdivisions=2)
        self._reach = sc.add_icosphere("/reach", radius=arm.reach, color=(120, 160, 220), opacity=0.12,
                                       subdivisions=4, position=(0.0, 0.0, arm.base_height), visible=False,
                                       cast_shadow=False, receive_shadow=False)
        if self._scene is not None:
            self._build_obstacles(reach, state.t)
        if self.traj is not None:
            P = np.asarray(self.traj.p, dtype=float)
            ok = np.all(np.isfinite(P), axis=1)
            seg = np.stack([P[:-1], P[1:]], axis=1)[ok[:-1] & ok[1:]]
            if seg.size:
                sc.add_line_segments("/path", seg.astype(np.float32), (28, 126, 214), thickness=0.004)
        self.server.initial_camera.position = (0.95, -1.05, 0.75)
        self.server.initial_camera.look_at = (0.28, 0.0, 0.32)

        @self._target.on_update
        def _(event):
            if self._pushing or event.client is None:
                return
            self.pause()
            import dataclasses
            self._apply(dataclasses.replace(self.state, p=tuple(self._target.position), sample=None),
                        source="gizmo")

    def _build_obstacles(self, reach, t):
        """One node per obstacle at its anchor (a gizmo if static and bounded: not a plane), the mesh as its child."""
        sc = self.server.scene
        self._obstacle_nodes, self._anchors = [], []
        for k, o in enumerate(self._scene):
            a = o.anchor()
            self._anchors.append(a)
            name = f"/obstacles/{k}"
            if o.moving or not o.bounded:
                node = sc.add_frame(name, show_axes=False, position=a + o.shift(t))
            else:
                node = sc.add_transform_controls(name, scale=0.12, disable_rotations=True, position=a,
                                                 depth_test=False, opacity=0.8)
                node.on_update(lambda event, k=k: self._obstacle_dragged(event, k))
            self._obstacle_nodes.append(node)
            obstacle_mesh(o, sc, name + "/shape", a, reach)

    def _place_obstacles(self):
        """Moving obstacles at the state's time; static ones where the scene has them."""
        t = 0.0 if self._state is None else self._state.t
        with self._push():
            for o, a, node in zip(self._scene, self._anchors, self._obstacle_nodes):
                node.position = o.anchor() + o.shift(t) if o.moving else o.anchor()

    def _obstacle_dragged(self, event, k):
        if self._pushing or event.client is None:
            return
        with self._lock:
            new = np.asarray(self._obstacle_nodes[k].position, dtype=float)
            self.move_obstacle(k, new - self._scene[k].anchor())

    # -- GUI --------------------------------------------------------------------------------------
    def _build_gui(self, state):
        gui, arm = self.server.gui, self.arm
        n, sp = arm.n_links, tracks.space(arm)
        self._names = sp.names(arm)
        sym = self._names[0][0] if self._names else ""
        what = f"slide {'ε' if sym == 'ε' else 'a φ'}: the end point stays put" if self._names else \
            "the end point fixes the arm (up to the branch)"
        gui.add_markdown(f"**{arm.name}** · {n} planar links · drag the target or type it; {what}.")
        if self.traj is not None:
            tr = self.traj
            with gui.add_folder("Trajectory"):
                self._play_btn = gui.add_button("play")
                self._t = gui.add_slider("t (s)", min=float(tr.t[0]), max=float(max(tr.t[-1], tr.t[0] + tr.dt)),
                                         step=float(tr.dt), initial_value=float(tr.t[0]))
                self._series = gui.add_html(widgets.series_svg(tr.t, tr.eps, tr.t[0]))

            @self._play_btn.on_click
            def _(_):
                if self._playing.is_set():
                    self.pause()
                else:
                    self.play()

            @self._t.on_update
            def _(event):
                if self._pushing or event.client is None:
                    return
                self.pause()
                self.show_sample(X.sample_at(self.traj, self._t.value))
        with gui.add_folder("Target"):
            self._p = gui.add_vector3("p (m)", initial_value=tuple(round(v, 6) for v in state.p), step=0.001)
        title = "Redundant angle ε = " + "+".join(f"q{j}" for j in range(2, n + 2)) if sym == "ε" else \
            f"Redundant angles φ (absolute, links 3..{n})" if self._names else "Branch (no redundant angle)"
        with gui.add_folder(title):
            self._branch = gui.add_dropdown("branch", list(_BRANCH_LABELS.values()),
                                            initial_value=_BRANCH_LABELS[state.branch])
            self._phis, self._tracks = [], []
            for name, v in zip(self._names, state.phi):
                self._phis.append(gui.add_slider(f"{name} (deg)", min=-180.0, max=180.0, step=0.1,
                                                 initial_value=X.slider_from_eps(v)))
                self._tracks.append(gui.add_html(widgets.eps_track_svg([widgets.TrackLayer(())])))
            self._status = gui.add_markdown("")
            labels = dict(X.OBJECTIVE_LABELS, **(X.CLEARANCE_LABEL if self._scene is not None and
                                                  len(self._scene) else {}))
            self._best = {name: gui.add_button(f"best {sym} for {label}")
                          for name, label in labels.items()} if self._names else {}
        self._time = None
        if self._scene is not None and self._scene.moving and self.traj is None:
            with gui.add_folder("Scene"):
                self._time = gui.add_slider("scene time t (s)", min=0.0, max=10.0, step=0.05, initial_value=0.0)

            @self._time.on_update
            def _(event):
                if self._pushing or event.client is None:
                    return
                self.set_time(self._time.value)
        self._add_readouts(gui)

        @self._p.on_update
        def _(event):
            if self._pushing or event.client is None:
                return
            self.set_target(tuple(float(v) for v in self._p.value))

        for k, sl in enumerate(self._phis):
            sl.on_update(lambda event, k=k: self._phi_moved(event, k))

        @self._branch.on_update
        def _(event):
            if self._pushing or event.client is None:
                return
            self.set_branch(next(b for b, t in _BRANCH_LABELS.items() if t == self._branch.value))

        for name, btn in self._best.items():
            btn.on_click(lambda _e, name=name: self._best_clicked(name))

        @self._reach_box.on_update
        def _(_):
            self._reach.visible = bool(self._reach_box.value)

    def _phi_moved(self, event, k):
        if self._pushing or event.client is None:
            return
        phi = list(self.state.phi)
        phi[k] = X.eps_from_slider(self._phis[k].value)
        self.set_phi(phi)

    def _best_clicked(self, name):
        if not self.best(name):
            with self._push():
                what = "collision-free" if self.scene is not None and name != "clearance" else "feasible"
                sym = self._names[0][0]
            self._status.content = f"no {what} {sym} on branch {_BRANCH_LABELS[self.state.branch]}"

    # -- state -> page ----------------------------------------------------------------------------
    @contextlib.contextmanager
    def _push(self):
        with self._lock:
            old, self._pushing = self._pushing, True
            try:
                yield
            finally:
                self._pushing = old

    def _play_loop(self):
        tr = self.traj
        t0 = float(tr.t[self.state.sample or 0])
        start = time.monotonic()
        while self._playing.is_set():
            i = X.sample_at(tr, t0 + time.monotonic() - start)
            self._apply(X.sample_state(tr, i), source="play")
            time.sleep(max(float(tr.dt), 1 / 30))

    def _apply(self, state, source="api"):
        with self._lock:                                     # one state at a time, in the order they came
            self._apply_locked(state, source)

    def _apply_locked(self, state, source):
        arm = self.arm
        if state.sample is not None and self.traj is not None:
            pose = X.sample_pose(arm, self.traj, state.sample, self._scene, self.margin)
        else:
            pose = X.solve(arm, state, self._scene, self.margin)
        with self._push(), self.server.atomic():
            moved = self._state is None or self._state.t != state.t
            self._state, self._pose = state, pose
            if self._scene is not None and moved:
                self._place_obstacles()
            if pose.ok:
                self._last_ok = pose
            # valid: the pose; only joint limits fail: the pose they forbid (red); out of reach: the last valid one
            pts = pose.points_free if np.isfinite(pose.points_free).all() else \
                (None if self._last_ok is None else self._last_ok.points)
            if pts is not None:
                seg = shapes.arm_segments(arm, pts)
                for k, h in self._moving:                    # the offset (if any) and the links
                    h.position, h.wxyz, _ = shapes.segment_frame(*seg[k])
                for k, h in enumerate(self._joints):
                    h.position = pts[k + 1]
                self._tool.position = pts[-1]
            for k, h in enumerate(self._links):
                c = pose.link_clearance[k + 1]
                h.color = _BAD if (not pose.ok or c < 0) else _NEAR if c < self.margin else _LINK
            c0 = pose.link_clearance[0]
            for h in self._column:
                h.color = _BAD if c0 < 0 else _NEAR if c0 < self.margin else _COLUMN
            if source != "gizmo":
                self._target.position = state.p
            self._p.value = tuple(round(v, 6) for v in state.p)
            self._branch.value = _BRANCH_LABELS[state.branch]
            self._status.content = self._status_md(pose)
            for k, (sl, tr) in enumerate(zip(self._phis, self._tracks)):
                sl.value = X.slider_from_eps(state.phi[k])
                tr.content = widgets.eps_track_svg(self._layers(pose, k), state.phi[k])
            self._bars.content = widgets.joint_bars_svg(pose.bars)
            self._numbers.content = self._numbers_md(pose)
            if self._time is not None:
                self._time.value = state.t
            if self.traj is not None:
                i = state.sample
                if i is not None:
                    self._t.value = float(self.traj.t[i])
                self._series.content = widgets.series_svg(self.traj.t, self.traj.eps,
                                                          None if i is None else self.traj.t[i])
                self._play_btn.label = "pause" if self._playing.is_set() else "play"
            self._json.content = widgets.state_html(json.dumps(X.state_dict(pose)))

    def _layers(self, pose, k):
        """The track of slider ``k``: its feasible values, with a scene its collision-free ones above."""
        note = tracks.space(self.arm).note
        layers = [widgets.TrackLayer(X.track_segments(pose.tracks[k]), widgets.FEASIBLE,
                                     f"feasible {self._names[k]} (reach, joint limits){note}")]
        if pose.free_tracks is not None:
            label = "collision-free" + (f" (clearance ≥ {self.margin * 1000:g} mm)" if self.margin else "")
            layers.append(widgets.TrackLayer(X.track_segments(pose.free_tracks[k]), widgets.FREE, label))
        return layers

    def _status_md(self, pose):
        """The line under the sliders: their values, valid or why not, the feasible (and collision-free) sets."""
        state = pose.state
        head = ", ".join(f"{name} = {math.degrees(v):.2f}°" for name, v in zip(self._names, state.phi)) or \
            "no redundant angle"
        lines = [f"{head} · " + ("**valid**" if pose.ok else f"**invalid**: {pose.reason}")]

        def text(name, ivs):
            return ", ".join(f"every {name}" if b - a >= 2 * math.pi - 1e-9 else
                             f"[{math.degrees(a):.1f}°, {math.degrees(b):.1f}°]" for a, b in ivs) or "none"
        sp = tracks.space(self.arm)
        lines += [sp.heading] if sp.heading and self._names else []
        for k, name in enumerate(self._names):
            lines.append(sp.row.format(name=name, intervals=text(name, pose.tracks[k])))
            if pose.free_tracks is not None:
                lines.append(f"collision-free: {text(name, pose.free_tracks[k])}")
        return "  \n".join(lines)

    def _clearance_md(self, pose):
        if self._scene is None:
            return ""
        if not math.isfinite(pose.clearance):
            return "  \nclearance: —"
        from ..obstacles import LINK_NAMES
        k = int(np.argmin(pose.link_clearance))
        word = " **collision**" if pose.clearance < 0 else " **within the margin**" if pose.clearance < self.margin \
            else ""
        return f"  \nclearance: {pose.clearance * 1000:.1f} mm ({LINK_NAMES[k]}){word}"

    def _numbers_md(self, pose):
        if not pose.ok:
            return "manipulability: —  \nlimit margin: —" + self._clearance_md(pose)
        m = "—" if not math.isfinite(pose.margin) else \
            f"{math.degrees(pose.margin):.2f}° ({pose.bars[pose.margin_joint].name})"
        err = float(np.linalg.norm(pose.points[-1] - np.asarray(pose.state.p)))
        d = ", ".join(f"{v:.4f}" for v in pose.points[-1])
        return (f"manipulability: {pose.manipulability:.5f} m³  \nlimit margin: {m}  \n"
                f"end point D: ({d}) m, |D − p| = {err:.1e} m" + self._clearance_md(pose))


@functools.singledispatch
def obstacle_mesh(o, sc, name, a, reach):
    """Add the mesh of obstacle ``o`` to viser scene ``sc`` as node ``name``, relative to its anchor ``a`` (m);
    a plane is drawn ``3 * reach`` (m) wide. One function per shape type (``obstacle_mesh.register``)."""
    raise TypeError(f"the viewer cannot draw {o!r}")


@obstacle_mesh.register
def _(o: Sphere, sc, name, a, reach):
    sc.add_icosphere(name, radius=max(o.radius, 1e-3), color=_OBSTACLE, subdivisions=3, opacity=0.85)


@obstacle_mesh.register
def _(o: Capsule, sc, name, a, reach):
    v, f = shapes.capsule_mesh(max(o.radius, 1e-3), o.length)
    pos, wxyz, _ = shapes.segment_frame(np.array(o.p0) - a, np.array(o.p1) - a)
    sc.add_mesh_simple(name, v, f, color=_OBSTACLE, opacity=0.85, position=pos, wxyz=wxyz)


@obstacle_mesh.register
def _(o: Box, sc, name, a, reach):
    import viser.transforms as vtf
    sc.add_box(name, color=_OBSTACLE, dimensions=tuple(max(2 * h, 1e-3) for h in o.half_extents),
               wxyz=vtf.SO3.from_matrix(np.array(o.rotation)).wxyz, opacity=0.85)


@obstacle_mesh.register
def _(o: Plane, sc, name, a, reach):
    size, thick = 3 * reach, 0.004                               # a large thin slab just inside the half-space
    sc.add_box(name, color=_PLANE, dimensions=(size, size, thick), wxyz=shapes.quat_from_z(o.normal),
               position=-0.5 * thick * np.array(o.normal), opacity=0.35, cast_shadow=False)


def show(arm: ArmModel, q: ArrayLike | None = None, traj: Trajectory | None = None, *, host: str = DEFAULT_HOST,
         port: int = DEFAULT_PORT, scene: Scene | None = None, margin: float = 0.0) -> Viewer:
    """Open the viewer on ``arm`` at configuration ``q`` (rad) or playing ``traj``; prints and returns it.

    The server runs in background threads: in a notebook or a REPL the call
    returns at once (``viewer.url``, ``viewer.stop()``); a script keeps it open
    with ``viewer.wait()``.
    """
    v = Viewer(arm, q, traj, host=host, port=port, scene=scene, margin=margin)
    print(f"redkin view: {v.url}")
    return v

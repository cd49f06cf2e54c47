"""Dynamics and simulation benchmarks (issue 11).

Run: ``.venv/bin/python benchmarks/bench_dynamics.py [--samples N] [--repeat R]``.

Rows: ``redkin.dynamics.inverse_dynamics`` on N random (q, qd, qdd) (default
10^6; target >= 1 M samples/s), against MuJoCo's ``mj_inverse`` in a Python loop
(on 10^4 samples, scaled) and Pinocchio's best batch mode if ``pin`` is installed:
``rneaInParallel`` (OpenMP, the same number of threads as Numba's; samples as columns) where the build has it,
else ``rnea`` in a Python loop (both rows are printed where both exist), measured in the same run; then ``simulate`` of eq. (43), 3 s at
1 kHz under computed torque: the real-time factor (target >= 20x).
"""
from __future__ import annotations

import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import best_time, interleaved_min, machine_load, options, pinocchio_urdf, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin import dynamics, paths  # noqa: E402


def pinocchio_model(arm):
    """The arm as a Pinocchio model, joint by joint from the same parameters; ImportError without ``pin``."""
    import pinocchio as pin
    from redkin.dynamics.model import merged_bodies
    model = pin.Model()
    origins = [(0.0, 0.0, 0.0), (0.0, 0.0, arm.base_height)] + [(v, 0.0, 0.0) for v in arm.links[:-1]]
    parent = 0
    for k, ((m, c, I), p) in enumerate(zip(merged_bodies(arm), origins)):
        jm = pin.JointModelRZ() if k == 0 else pin.JointModelRevoluteUnaligned(np.array([0.0, -1.0, 0.0]))
        parent = model.addJoint(parent, jm, pin.SE3(np.eye(3), np.array(p, dtype=float)), f"q{k + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(m, np.array(c), I), pin.SE3.Identity())
    return pin, model


def main(argv=None):
    a = options(__doc__, argv, samples=1_000_000, repeat=3)
    arm = redkin.powercube().with_dynamics(payload=1.0)
    rng = np.random.default_rng(0)
    N = a.samples
    q, qd, qdd = (rng.uniform(-3, 3, (N, 4)) for _ in range(3))
    dynamics.inverse_dynamics(arm, q[:10], qd[:10], qdd[:10])               # compile
    t_ours = best_time(lambda: dynamics.inverse_dynamics(arm, q, qd, qdd), repeat=a.repeat)
    rows = [["redkin inverse_dynamics (batch)", f"{N}", f"{t_ours:.4f}", f"{N / t_ours / 1e6:.2f}", "1.0"]]
    import mujoco
    m = mujoco.MjModel.from_xml_string(redkin.sim.to_mjcf(arm, limits=False))
    d = mujoco.MjData(m)
    n_mj = min(N, 10_000)

    def mj_loop():
        for i in range(n_mj):
            d.qpos[:], d.qvel[:], d.qacc[:] = q[i], qd[i], qdd[i]
            mujoco.mj_inverse(m, d)
    t_mj = best_time(mj_loop, repeat=a.repeat) * N / n_mj
    rows.append(["MuJoCo mj_inverse (Python loop)", f"{n_mj} (scaled)", f"{t_mj:.4f}", f"{N / t_mj / 1e6:.3f}",
                 f"{t_mj / t_ours:.1f}"])
    try:
        pin, pm = pinocchio_model(arm)
    except ImportError:
        pin = None
        rows.append(["Pinocchio rnea", "not installed (pip: pin)", "-", "-", "-"])
    if pin is not None:
        pdata = pm.createData()

        def pin_loop():
            for i in range(n_mj):
                pin.rnea(pm, pdata, q[i], qd[i], qdd[i])
        t_pin = best_time(pin_loop, repeat=a.repeat) * N / n_mj
        rows.append(["Pinocchio rnea (Python loop)", f"{n_mj} (scaled)", f"{t_pin:.4f}", f"{N / t_pin / 1e6:.3f}",
                     f"{t_pin / t_ours:.1f}"])
        if hasattr(pin, "rneaInParallel"):              # its batch mode: OpenMP over the columns of (nq, N) arrays
            import numba
            threads = numba.get_num_threads()
            pool = pin.ModelPool(pm, threads)
            Q, V, A = (np.asfortranarray(x.T) for x in (q, qd, qdd))   # Eigen's column-major (nq, N), not copied
            tau = np.zeros((4, N), order="F")
            pin.rneaInParallel(threads, pool, Q, V, A, tau)
            agree = float(np.abs(tau.T - dynamics.inverse_dynamics(arm, q, qd, qdd)).max())
            t_par = best_time(lambda: pin.rneaInParallel(threads, pool, Q, V, A, tau), repeat=a.repeat)
            rows.append([f"Pinocchio rneaInParallel ({threads} threads, its batch mode; agree {agree:.0e} N m)",
                         f"{N}", f"{t_par:.4f}", f"{N / t_par / 1e6:.3f}", f"{t_par / t_ours:.1f}"])
        else:
            rows.append(["Pinocchio rneaInParallel", "absent from this build", "-", "-", "-"])
    print_table(f"inverse dynamics, {N} samples (target >= 1 M samples/s)",
                ["method", "samples", "time (s)", "M samples/s", "x slower than redkin"], rows)
    single_sample(arm)
    tr = redkin.powercube().track(paths.eq43(), 0.01)
    redkin.simulate(tr, "computed-torque", duration=0.05)                  # compile / warm up
    walls = []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        r = redkin.simulate(tr, "computed-torque")
        walls.append(time.perf_counter() - t0)
    w = min(walls)
    rep = r.report()
    print_table("simulate eq. (43), 3 s at 1 kHz, computed torque (target >= 20x real time)",
                ["run", "wall (s)", "real-time factor", "max error after 0.1 s (mm)"],
                [["best of %d" % a.repeat, f"{w:.3f}", f"{3.0 / w:.1f}", f"{rep['error_max_after_settle'] * 1e3:.3f}"]])
    return 0


def single_sample(arm, calls=200, rounds=150):
    """One sample of inverse dynamics: redkin's ``inverse_dynamics`` (q, qd, qdd (B,) arrays) against Pinocchio's
    ``rnea`` on the model Pinocchio reads from redkin's ``to_urdf`` of the same arm (issue 23: ratio <= 1)."""
    try:
        import pinocchio
    except ImportError:
        print("\nSingle-sample inverse dynamics: pinocchio not installed (pip: pin)")
        return []
    from redkin.models import urdf
    rows = []
    rng = np.random.default_rng(3)
    for label, a in (("paper arm + 1 kg payload (n = 3)", arm),
                     ("URDF powercube_5link (n = 5)", redkin.from_urdf(urdf.DATA / "powercube_5link.urdf"))):
        pin, m, d, _ = pinocchio_urdf(a)
        q, qd, qdd = rng.uniform(-2, 2, (3, a.n_links + 1))
        ours = lambda a=a, q=q, qd=qd, qdd=qdd: a.inverse_dynamics(q, qd, qdd)  # noqa: E731
        theirs = lambda m=m, d=d, q=q, qd=qd, qdd=qdd: pin.rnea(m, d, q, qd, qdd)  # noqa: E731
        agree = float(np.abs(ours() - theirs()).max())
        t_ours, t_pin = interleaved_min([ours, theirs], calls, rounds)
        rows.append([label, f"{t_ours * 1e6:.2f}", f"{t_pin * 1e6:.2f}", f"{t_ours / t_pin:.2f}", f"{agree:.1e}"])
    print_table(f"inverse dynamics of ONE sample, redkin vs Pinocchio {pinocchio.__version__} rnea on the same URDF "
                f"(us per call, minimum of {rounds} interleaved runs of {calls}; {machine_load()}; target ratio <= 1)",
                ["arm", "redkin us", "Pinocchio us", "ratio", "agree (N m)"], rows)
    return rows


if __name__ == "__main__":
    sys.exit(main())

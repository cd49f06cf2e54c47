"""Benchmarks of the kinematic model (issues 2, 8): batch IK, single-target IK latency, batch FK, validity.

Baselines, measured in the same run: a straightforward NumPy transcription of
the paper's eqs. (19)-(39) (corrected as docs/errata.md says) for ONE branch,
and the memory floor (allocating and writing ``ik_all``'s own output alone).
A "solution" is one (target, branch) pair: ``ik_all`` gives four per target.
``--validate`` also checks ``ik_all`` against the independent reference of
tests/kinematics/test_reference.py on 10^6 targets per arm (default: on).

Run: ``.venv/bin/python benchmarks/bench_kinematics.py [--n 1000000] [--no-validate]``.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_time, interleaved_min, machine_load, median_latency, pinocchio_urdf, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin._backend import ik as _kernels  # noqa: E402
from redkin.kinematics import inverse  # noqa: E402


def paper_ik_one_branch(arm, p, eps):
    """Eqs. (19)-(39) as printed, with the errata fixed (atan2, arccos, the sign), one branch, no limit checks."""
    l1 = arm.base_height
    l2, l3, l4 = arm.links
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    q1 = np.arctan2(y, x)                                                    # (35)
    xpp = np.sqrt(x ** 2 + y ** 2)                                           # (36)
    ypp = z - l1                                                             # (37)
    xp = xpp - l4 * np.cos(eps)                                              # (38)
    yp = ypp - l4 * np.sin(eps)                                              # (39)
    S = np.sqrt(xp ** 2 + yp ** 2)
    phi = np.arctan2(yp, xp)                                                 # (19)
    q2 = phi - np.arccos((xp ** 2 + yp ** 2 + l2 ** 2 - l3 ** 2) / (2 * S * l2))   # (28)
    q3 = np.pi - np.arccos((l2 ** 2 + l3 ** 2 - xp ** 2 - yp ** 2) / (2 * l2 * l3))  # (31)
    q4 = eps - q2 - q3                                                       # (34)
    return np.stack([q1, q2, q3, q4], axis=-1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="targets in the batch benchmarks")
    ap.add_argument("--no-validate", dest="validate", action="store_false",
                    help="skip the 10^6-target check against the independent reference")
    ap.add_argument("--offsets", action="store_true", help="only the table of the arms with offsets (issue 20)")
    ap.add_argument("--single", action="store_true", help="only the single-call table against Pinocchio (issue 23)")
    ap.add_argument("--batch", action="store_true", help="only the batch ik_all tables (issue 23, goal 3)")
    args = ap.parse_args(argv)
    if args.offsets:
        offsets()
        return
    if args.single:
        single_calls()
        return
    n = args.n
    arm = redkin.powercube("lwa")
    rng = np.random.default_rng(0)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (n, 4))
    p = arm.position(q)
    eps = q[:, 1:].sum(axis=1)

    with np.errstate(invalid="ignore"):
        t_base = best_time(lambda: paper_ik_one_branch(arm, p, eps), repeat=5)

    def write_floor():                        # ik_all's own output: q (n, 4, 4), ok (n, 4), status (n, 4)
        np.empty((4, 4, n)).fill(0.0)
        np.empty((4, n), dtype=np.bool_).fill(False)
        np.empty((4, n), dtype=np.uint8).fill(0)
    buf = arm.ik_all(p, eps)
    fresh, reuse = (lambda: arm.ik_all(p, eps)), (lambda: arm.ik_all(p, eps, out=buf))
    fill_threads = threaded_fill_floor(n)
    t_floor, t_all, t_out, t_tfloor = (best_time(f, repeat=5) for f in (write_floor, fresh, reuse, fill_threads))
    c_floor, c_all, c_out, c_tfloor = (best_cpu_time(f) for f in (write_floor, fresh, reuse, fill_threads))
    kern = " (Numba)" if _kernels.ik_serial else " (NumPy)"

    def row(name, t, sols, c=None):
        return [name, f"{sols:,}", f"{t * 1e3:.1f}", f"{sols / t / 1e6:.2f}", f"{(sols / t) / (n / t_base):.2f}",
                f"{t / t_floor:.2f}", "-" if c is None else f"{c * 1e3:.1f}", "-" if c is None else f"{c / c_floor:.2f}"]
    rows = [row("NumPy transcription of eqs. (19)-(39), 1 branch (baseline)", t_base, n),
            row("redkin ik_all, 4 branches + limit checks" + kern, t_all, 4 * n, c_all),
            row("redkin ik_all(..., out=earlier result), reused buffers" + kern, t_out, 4 * n, c_out)]
    if _kernels.ik_serial is not None:
        _, P, PHI, H1, H2 = inverse.prepare(arm, p, inverse.redundant(arm, eps, None), None, None)
        E = np.ascontiguousarray(PHI[:, 0])
        t_np = best_time(lambda: _kernels.ik_numpy(arm.packed, P[:, 0], P[:, 1], P[:, 2], E, H1, H2,
                                                   (1.0, -1.0), (1.0, -1.0)), repeat=3)
        rows.append(row("redkin NumPy fallback (REDKIN_NO_NUMBA=1), 4 branches", t_np, 4 * n))
    rows.append(row("floor: allocating and filling ik_all's output alone (q, ok, status), NumPy: 1 thread",
                    t_floor, 4 * n, c_floor))
    threads = _threads()
    rows.append(row(f"floor, the same with {threads} threads (the call's): first touch and fill in each thread",
                    t_tfloor, 4 * n, c_tfloor))
    rows.append([f"  fresh ik_all / the {threads}-thread floor", "", "", "", "", f"{t_all / t_tfloor:.2f}", "",
                 f"{c_all / c_tfloor:.2f}"])
    print_table(f"Batch IK on {n:,} targets (solutions = target x branch; ratio = solutions/s vs baseline; "
                f"x floor = time / floor time (the 1-thread floor), target <= 1.5 for the fresh call; CPU = process "
                f"time of all threads, the per-core cost, steadier under load; best of 5; {machine_load()})",
                ["method", "solutions", "ms", "M solutions/s", "ratio", "x floor", "CPU ms", "x floor (CPU)"], rows)
    if _kernels.ik_serial is not None:
        fresh_call_parts(arm, p, eps, buf, c_all, c_out, c_floor)
        arithmetic_floor(p, t_out, c_out, n, (t_floor, c_floor, t_tfloor, c_tfloor))
    if args.batch:
        return

    x, e = p[0].copy(), float(eps[0])
    xl = x.tolist()
    x1, e1 = x[None], np.array([e])
    lat = [["ik_all(p list, eps float) through the public API", f"{median_latency(lambda: arm.ik_all(xl, e)) * 1e6:.2f}"],
           ["ik_all(p (3,) array, eps float)", f"{median_latency(lambda: arm.ik_all(x, e)) * 1e6:.2f}"],
           ["ik(p (3,), eps, base, elbow)", f"{median_latency(lambda: arm.ik(x, e, +1, -1)) * 1e6:.2f}"],
           ["ik_all(p (1, 3), eps (1,)): the batch path on one target", f"{median_latency(lambda: arm.ik_all(x1, e1)) * 1e6:.2f}"],
           ["baseline transcription on one target", f"{median_latency(lambda: paper_ik_one_branch(arm, x1, e1)) * 1e6:.2f}"],
           ["position(q) of one configuration (q (4,) array)", f"{median_latency(lambda: arm.position(q[0])) * 1e6:.2f}"],
           ["position(q) of a batch of one, q (1, 4)", f"{median_latency(lambda: arm.position(q[:1])) * 1e6:.2f}"]]
    print_table("Single-target latency (median over 5 runs of 2000 calls; target <= 5 us for IK)",
                ["call", "us / call"], lat)

    t_pos = best_time(lambda: arm.position(q), repeat=5)
    t_fk = best_time(lambda: arm.fk(q), repeat=3)
    t_jac = best_time(lambda: arm.jacobian(q), repeat=3)
    t_man = best_time(lambda: arm.manipulability(q), repeat=3)
    print_table(f"Batch forward kinematics on {n:,} configurations",
                ["call", "ms", "M configurations/s"],
                [[name, f"{t * 1e3:.1f}", f"{n / t / 1e6:.2f}"] for name, t in
                 (("position(q), eq. (12)", t_pos), ("fk(q) 4x4, eq. (11)", t_fk), ("jacobian(q)", t_jac),
                  ("manipulability(q), eq. (45)", t_man))])
    offsets()
    single_calls()
    if args.validate:
        validate(10 * (n // 10 // 100_000) or 1)


def _threads():
    """The threads of the compiled parallel kernels (Numba's), 1 without Numba."""
    try:
        import numba
    except ImportError:
        return 1
    return numba.get_num_threads()


def threaded_fill_floor(n):
    """``ik_all``'s output (q (4, 4, n), status (4, n), ok (4, n)) allocated and filled by Numba's threads, as
    the fresh call's kernel first-touches its pages in its threads: the fill floor for the same thread count
    (without Numba, NumPy's 1-thread fill of q)."""
    try:
        import numba
    except ImportError:
        return lambda: np.empty((4, 4, n)).fill(0.0)

    @numba.njit(parallel=True)
    def fill(O, ST, OK):                     # O (16, n), ST and OK (4, n): row loops, which LLVM makes memsets
        for c in numba.prange(64):
            a, b = c * O.shape[1] // 64, (c + 1) * O.shape[1] // 64
            for k in range(16):
                for i in range(a, b):
                    O[k, i] = 0.0
            for k in range(4):
                for i in range(a, b):
                    ST[k, i] = 0
                    OK[k, i] = False

    def run():
        fill(np.empty((4, 4, n)).reshape(16, n), np.empty((4, n), dtype=np.uint8), np.empty((4, n), dtype=np.bool_))
    return run


def best_cpu_time(fn, repeat=5):
    """Best CPU time (s) of one call of ``fn()``, after a warm-up call: the process time of all its threads
    (user + system), i.e. the summed per-core cost, which the machine's load moves less than wall time."""
    fn()
    runs = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        runs.append(time.process_time() - t0)
    return min(runs)


def fresh_call_parts(arm, p, eps, buf, c_all, c_out, c_floor):
    """Where a fresh ``ik_all`` call's CPU time goes: the checks, the kernel, the outputs' first touch, the ok pass."""
    red = inverse.redundant(arm, eps, None)
    c_prep = best_cpu_time(lambda: inverse.prepare(arm, p, red, None, None))
    _, P, PHI, H1, H2 = inverse.prepare(arm, p, red, None, None)
    n = P.shape[0]
    bufs = (buf.q.reshape(n, 4, 4).transpose(1, 2, 0), buf.status.reshape(n, 4).T)
    c_kernel = best_cpu_time(lambda: _kernels.solve(arm.packed, P, PHI[:, 0], H1, H2, None, bufs))
    c_ok = best_cpu_time(lambda: bufs[1].T < _kernels.TOO_FAR)           # as inverse._solve makes a fresh ok

    def ms(c):
        return f"{c * 1e3:.1f}"
    print_table(f"Where the fresh ik_all call's time goes ({n:,} targets; CPU ms, best of 5; {machine_load()})",
                ["part", "CPU ms", "x output floor"],
                [["fresh ik_all(p, eps)", ms(c_all), f"{c_all / c_floor:.2f}"],
                 ["  checks and flattening (inverse.prepare: finiteness, shapes, hints)", ms(c_prep),
                  f"{c_prep / c_floor:.2f}"],
                 ["  the kernel into reused buffers (_backend.ik.solve)", ms(c_kernel), f"{c_kernel / c_floor:.2f}"],
                 ["  the ok flags (status < TOO_FAR, one pass)", ms(c_ok), f"{c_ok / c_floor:.2f}"],
                 ["  fresh - out=: allocating the outputs (pages first touched by the kernel)", ms(c_all - c_out),
                  f"{(c_all - c_out) / c_floor:.2f}"],
                 ["floor: allocating and filling the outputs alone", ms(c_floor), "1.00"]])


#: The operations of the n = 3 IK kernel per target (all four branches), counted in redkin/_backend/ik.py
#: and vmath.py for d = 0: shared_terms (hypot: 1 division, 1 sqrt; q1: 1 atan2 and 1 wrap; q1 + pi: 1 wrap;
#: eps: 1 wrap, 1 sincos) and per base branch (x 2) _elbow_pair (2 sqrt, 1 division for cos q3, 3 atan2)
#: and 2 q4 wraps. vmath.atan2 is Cephes' atan: 2 divisions and 10 multiply-adds; a wrap is a ceil and 3
#: multiply-adds; sincos 2 polynomials of degree 6 (about 14 multiply-adds). Its output: 16 float64 and 4
#: status bytes per target.
KERNEL_OPS = {"division": 1 + 2 * 1 + 7 * 2, "sqrt": 1 + 2 * 2, "atan2 (Cephes polynomial)": 7,
              "sincos (polynomial)": 1, "wrap (ceil + 3 fma)": 3 + 2 * 2, "limit fits": 2 + 4 * 3,
              "stores (float64 + status bytes)": "16 + 4"}


def floor_kernel(nd, ns):
    """A Numba kernel doing ``nd`` divisions and ``ns`` square roots per target, all independent (so that
    they vectorise: the loop is straight-line code, generated), and storing 16 floats and 4 bytes per target
    into arrays of the IK kernel's layout, O (4, 4, N) and ST (4, N); in parallel over the targets."""
    import math
    import numba
    body = [f"        d{k} = (x + {k}.0) / (x + {2 * k + 1}.0)" for k in range(nd)]
    body += [f"        s{k} = math.sqrt(x + {k}.0)" for k in range(ns)]
    terms = " + ".join([f"d{k}" for k in range(nd)] + [f"s{k}" for k in range(ns)])
    src = "\n".join(["def div_sqrt(X, O, ST):", "    for i in numba.prange(X.shape[0]):", "        x = X[i]", *body,
                      f"        acc = {terms}", "        for b in range(4):", "            for j in range(4):",
                      "                O[b, j, i] = acc + j", "            ST[b, i] = acc > b"]) + "\n"
    scope = {"math": math, "numba": numba}
    exec(src, scope)                                  # noqa: S102 - generated straight-line code, ours
    return numba.njit(parallel=True, error_model="numpy")(scope["div_sqrt"])


def arithmetic_floor(p, t_out, c_out, n, fill=None):
    """Time per (target, branch) per core of ``ik_all(out=)`` next to the floor of its divisions, square roots
    and stores.

    The floor kernel (:func:`floor_kernel`) performs the kernel's count of divisions and square roots per
    target (:data:`KERNEL_OPS`: they share the one divider unit and cannot be removed without changing the
    formulas), independent of each other and vectorised (SIMD, checked in its machine code: an honest floor
    must use the vector units the IK kernel uses), and writes the IK kernel's output (16 floats and 4 bytes
    per target), on the same cores with the same threads: a lower bound of the IK kernel's time that ignores
    its ~250 multiplies, adds, compares and selects per target. Per core: wall time x threads, and CPU time
    (process time of all threads), which load moves less. ``fill``: (wall, CPU) of the 1-thread and the
    threaded allocate-and-fill floors, to print how far above them this arithmetic floor already is.
    """
    import re

    import numba
    nd, ns = KERNEL_OPS["division"], KERNEL_OPS["sqrt"]
    div_sqrt = floor_kernel(nd, ns)
    X = np.ascontiguousarray(np.abs(p[:, 0]) + 1.0)
    O, ST = _kernels.buffers(n)
    div_sqrt(X, O, ST)
    asm = "\n".join(div_sqrt.inspect_asm().values())
    simd = sorted(set(re.findall(r"vdivpd\s+[^,\n]*%([yz])mm", asm)))
    t_floor = best_time(lambda: div_sqrt(X, O, ST), repeat=5)
    c_floor = best_cpu_time(lambda: div_sqrt(X, O, ST))
    cores = numba.get_num_threads()
    per = lambda t: t / (4 * n) * 1e9   # noqa: E731 - ns per (target, branch) of one core
    simd_note = f"SIMD: vdivpd on {'/'.join(r + 'mm' for r in simd)}" if simd else "NOT vectorised (scalar divisions)"
    print_table(f"ik_all(out=) against its arithmetic floor ({n:,} targets, {cores} threads; ns per target and "
                f"branch per core: wall x threads, and CPU; {machine_load()})",
                ["what", "wall ns / (target x branch) / core", "x floor", "CPU ns / (target x branch)", "x floor (CPU)"],
                [["ik_all(p, eps, out=earlier result)", f"{per(t_out * cores):.2f}", f"{t_out / t_floor:.2f}",
                  f"{per(c_out):.2f}", f"{c_out / c_floor:.2f}"],
                 [f"floor: {nd} divisions + {ns} sqrt + the 16 + 4 stores per target ({simd_note})",
                  f"{per(t_floor * cores):.2f}", "1.00", f"{per(c_floor):.2f}", "1.00"]]
                + [[f"  kernel operations per target: {k}", str(v), "", "", ""] for k, v in KERNEL_OPS.items()]
                + ([] if fill is None else
                   [["  this floor (outputs already allocated) / the allocate-and-fill floor, 1 thread (wall, CPU)", "",
                     f"{t_floor / fill[0]:.2f}",
                     "", f"{c_floor / fill[1]:.2f}"],
                    [f"  this floor (outputs already allocated) / the allocate-and-fill floor, {cores} threads (wall, CPU)",
                     "",
                     f"{t_floor / fill[2]:.2f}", "", f"{c_floor / fill[3]:.2f}"]]))


def offset_arm(arm):
    """``arm`` with a radial offset (30.6 mm, SO-100's shoulder), a lateral offset (5.2 mm, LWA4P's) and a base
    transform (yaw axis 12 mm off the base link origin, turned 0.3 rad, 77 mm up: OpenManipulator-X-like), issue 20."""
    import dataclasses
    c, s = np.cos(0.3), np.sin(0.3)
    T = np.array([[c, -s, 0, 0.012], [s, c, 0, 0.0], [0, 0, 1, 0.077], [0, 0, 0, 1]])
    return dataclasses.replace(arm, radial_offset=0.0306, lateral_offset=0.0052, base_transform=T,
                               name=arm.name + "+offsets")


def offsets():
    """Single-target ik_all (and a batch) on the paper arm and on the same arm with offsets (issue 20: <= 1.2x)."""
    arm = redkin.powercube("lwa")
    off = offset_arm(arm)
    rng = np.random.default_rng(1)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (100_000, 4))
    e = q[:, 1:].sum(axis=1)
    rows = []
    for label, fn in (("ik_all(p list, eps float)", lambda a, p: a.ik_all(p.tolist(), float(e[0]))),  # noqa: B023
                      ("ik_all(p (3,) array, eps float)", lambda a, p: a.ik_all(p, float(e[0]))),
                      ("ik_all batch of 10^5 targets (per target)", None)):
        t = [[], []]
        for _ in range(3):                                            # interleaved: the machine's load hits both
            for k, a in enumerate((arm, off)):
                p = a.position(q)                                     # the same configurations on both arms
                if fn is None:
                    t[k].append(best_time(lambda: a.ik_all(p, e), repeat=3) / p.shape[0])  # noqa: B023
                else:
                    t[k].append(best_time(lambda: fn(a, p[0]), repeat=20, number=200))  # noqa: B023
        t = [min(v) for v in t]
        rows.append([label, f"{t[0] * 1e6:.3f}", f"{t[1] * 1e6:.3f}", f"{t[1] / t[0]:.2f}"])
    print_table("IK with offsets (radial 30.6 mm, lateral 5.2 mm, base transform): paper arm (lwa limits) vs the same arm with "
                "offsets, the same configurations (best of 3 x 20 runs, interleaved; target ratio <= 1.2)",
                ["call", "paper arm us", "offset arm us", "ratio"], rows)
    return rows


def single_arms():
    """The arms of the single-call table: the paper's (n = 3), the same read from a URDF file, with offsets, 5 links."""
    from redkin.models import urdf
    arm = redkin.powercube("lwa")
    return [("paper arm (n = 3)", arm),
            ("URDF powercube_4dof (n = 3)", redkin.from_urdf(urdf.DATA / "powercube_4dof.urdf")),
            ("offset arm (issue 20, n = 3)", offset_arm(arm)),
            ("URDF powercube_5link (n = 5)", redkin.from_urdf(urdf.DATA / "powercube_5link.urdf"))]


def python_floor():
    """The cheapest call that returns a new small array: a bare Python function call, ``np.empty(4)`` and one
    ``math.cos`` (what any Python wrapper of a kernel costs at least; measured in the same run as the calls)."""
    import math

    def floor(x=0.3):
        out = np.empty(4)
        out[0] = math.cos(x)
        return out
    return floor


def single_calls(calls=200, rounds=150):
    """One call of position, fk, jacobian, inverse_dynamics (redkin vs Pinocchio on the same URDF), ik, ik_all,
    redundant_range (issue 23), each next to the Python floor (:func:`python_floor`) measured in the same run.

    Pinocchio reads the file redkin's ``to_urdf`` writes; its calls are the cheapest that give the same result
    from q: ``forwardKinematics`` + ``updateFramePlacement`` (position, fk), ``computeFrameJacobian``
    (LOCAL_WORLD_ALIGNED, the 3 position rows), ``rnea`` (inverse dynamics: the paper arm with a 1 kg payload).
    Like for like: each call computes from q alone and returns a new array (Pinocchio's ``translation.copy()``,
    ``homogeneous``, the Jacobian and ``rnea``'s tau are copies, not views of its ``data``: checked); redkin's fk is
    the same 4 x 4; Pinocchio's Jacobian computes 6 rows (angular too), of which the 3 position rows are read.
    "agree" is the largest difference of the two results (m, N m; for fk of the end frames' origins, whose
    axes follow each library's convention). Every function is timed interleaved with the floor and
    Pinocchio's call (minimum over ``rounds`` runs of ``calls`` calls), so that the machine's load hits all alike.
    """
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        print("\nSingle calls vs Pinocchio: pinocchio not installed (pip: pin)")
        return []
    floor = python_floor()
    rows = []
    rng = np.random.default_rng(7)
    t_floor_all = []

    def row(label, name, fns, target=None, agree=None, slow=False):
        t = interleaved_min([floor] + fns, calls // 5 if slow else calls, rounds)
        t_floor_all.append(t[0])
        ours, theirs = t[1], (t[2] if len(t) > 2 else None)
        rows.append([label, name, f"{ours * 1e6:.2f}", f"{ours / t[0]:.1f}",
                     "-" if theirs is None else f"{theirs * 1e6:.2f}", "-" if theirs is None else f"{theirs / t[0]:.1f}",
                     f"{ours / theirs:.2f}" if theirs is not None else target,
                     "-" if agree is None else f"{agree:.1e}"])
    for label, arm in single_arms():
        pin, m, d, fid = pinocchio_urdf(arm)
        q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1]) * 0.8
        p = arm.position(q)

        def pin_pos(q=q, m=m, d=d, fid=fid):
            pin.forwardKinematics(m, d, q)
            return pin.updateFramePlacement(m, d, fid).translation.copy()

        def pin_fk(q=q, m=m, d=d, fid=fid):
            pin.forwardKinematics(m, d, q)
            return pin.updateFramePlacement(m, d, fid).homogeneous

        def pin_jac(q=q, m=m, d=d, fid=fid):
            return pin.computeFrameJacobian(m, d, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        for name, ours, theirs in (("position(q)", lambda a=arm, q=q: a.position(q), pin_pos),
                                   ("fk(q)", lambda a=arm, q=q: a.fk(q), pin_fk),
                                   ("jacobian(q)", lambda a=arm, q=q: a.jacobian(q), pin_jac)):
            a, b = ours(), theirs()
            if a.shape == (4, 4):                    # the end frames' axes follow each one's convention: positions
                a, b = a[:3, 3], b[:3, 3]
            row(label, name, [ours, theirs], agree=float(np.abs(a - b).max()))
        dyn = arm.with_dynamics(payload=1.0) if arm.n_links == 3 and "URDF" not in label else arm
        pin, m, d, _ = pinocchio_urdf(dyn)
        s = rng.uniform(-2, 2, (3, arm.n_links + 1))
        ours = lambda a=dyn, s=s: a.inverse_dynamics(s[0], s[1], s[2])  # noqa: E731
        theirs = lambda m=m, d=d, s=s: pin.rnea(m, d, s[0], s[1], s[2])  # noqa: E731
        row(label + (" + 1 kg payload" if dyn is not arm else ""), "inverse_dynamics(q, qd, qdd)", [ours, theirs],
            agree=float(np.abs(ours() - theirs()).max()))
        if arm.n_links == 3:
            e = float(q[1:].sum())
            eps360 = np.radians(np.arange(-180.0, 180.0, 1.0))
            row(label, "ik_all(p (3,), eps)", [lambda a=arm, p=p, e=e: a.ik_all(p, e)], "target <= 2 us idle")
            row(label, "ik(p (3,), eps, +1, -1)", [lambda a=arm, p=p, e=e: a.ik(p, e, +1, -1)],
                "2.61 us before issue 19")
            row(label, "ik_all(p (3,), 360 eps)", [lambda a=arm, p=p: a.ik_all(p, eps360)],
                "37 us before issue 19", slow=True)
            row(label, "redundant_range(p (3,))", [lambda a=arm, p=p: a.redundant_range(p)], "target <= 15 us",
                slow=True)
    print_table(f"Single calls, redkin vs Pinocchio {pinocchio.__version__} on the same URDF (us per call, the "
                f"minimum of {rounds} runs of {calls} calls interleaved with the floor and Pinocchio; x floor = time / "
                f"the Python floor (a bare call + np.empty(4) + math.cos: {min(t_floor_all) * 1e6:.2f} us here); "
                f"{machine_load()}; target ratio <= 1)",
                ["arm", "call", "redkin us", "x floor", "Pinocchio us", "x floor", "ratio", "agree"], rows)
    return rows


def validate(chunks):
    """ik_all against the independent reference (tests/kinematics/test_reference.py), chunks x 10^5 targets per arm."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "kinematics"))
    import test_reference as R
    rows = []
    for name, arm in sorted(R.ARMS.items()):
        t0 = time.perf_counter()
        undecided = 0
        for c in range(chunks):                       # chunks of 10^5: the D-H frames of 10^6 would take 640 MB
            R.check_complete(arm, 100_000, seed=1000 + c)
            undecided += R.check_sound(arm, 100_000, seed=2000 + c)
        n = chunks * 100_000
        rows.append([name, f"{n:,} + {n:,}", "0", "0", f"{undecided} of {4 * n:,}", f"{time.perf_counter() - t0:.1f}"])
    print_table("ik_all validity vs an independent reference (D-H product, law of cosines; every check passed)",
                ["arm", "configurations + random (p, eps)", "missed", "false valid", "undecided by the reference", "s"],
                rows)


if __name__ == "__main__":
    main()

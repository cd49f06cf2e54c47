"""Obstacle benchmarks (issue 10): collision-free sets, clearance rate, tracking, the 10^5 sweep, 200 scenes.

Run: ``.venv/bin/python benchmarks/bench_obstacles.py [--scenes 200] [--sweep 20] [--dt 0.05] [--quick]
[--parts 1,2,3,4,5]``.

1. **Free set of one target** (all four branches) with 5 and 50 spheres: target
   <= 1 ms with 5; in the same run the obstacles alone (``self_collision=False``: the floor of the
   self-collision cost) and the baseline: dense sampling at 10^4 eps per
   branch (batched IK + clearance), which resolves only 6e-4 rad.
2. **Clearance of 10^6 configurations** against 10 obstacles (spheres, capsules,
   boxes, a plane): rate; baseline: coal (FCL) distance calls, one per link-obstacle pair.
3. **track(eq43, dt=0.01)** with 3 obstacles: ``"clearance"`` (target <= 1 s), ``"repulsive"``, ``"constant"``.
4. **Sweep**: the free sets of random targets and scenes against 10^5 eps per
   branch: disagreements must lie within one sample step of an interval end.
5. **Scenes**: seeded random scenes (1-3 spheres near the swept arm of eq. 43,
   :func:`redkin.analysis.scenes.scene_near_path`, seeds 0..n-1): per policy the
   share of scenes without collision and never within the margin, the mean and
   minimum clearance, the path error; the check that ``"clearance"`` never
   collides where a collision-free continuous eps exists; the repulsive
   baseline's failures with their seeds (below the margin; oscillation: eps
   reversing direction more than 6 times). With self-collision on (track's default):
   eq. (43)'s ends fold the arm onto itself for every eps, so the claim is checked
   per sample: wherever some eps is collision-free (obstacles and self) the policy's
   is, and every sample where none is carries ok = 0 (its flags).
6. **Self-clearance against coal** on 10^5 random configurations (6 capsule pairs and
   capsule-floor distances each), to 1e-9 m; the folded posture
   q = (0, 0, -pi + 0.05, pi/2 - 0.05) is reported colliding.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(1, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))
from _common import best_time, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin import Box, Capsule, Plane, Scene, Sphere, paths  # noqa: E402
from redkin.obstacles import clearance, clearances, self_clearance  # noqa: E402
from redkin.obstacles.freeset import free_range, free_sets  # noqa: E402
from redkin.analysis.scenes import scene_near_path  # noqa: E402
from redkin.planning.avoidance import free_along, free_path_exists  # noqa: E402
from redkin.planning.feasible import FeasibleSets, feasible_sets  # noqa: E402

MARGIN = 0.02


def spheres(rng, n):
    return Scene([Sphere(rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 0.9]), rng.uniform(0.03, 0.08)) for _ in range(n)])


def dense(arm, p, scene, n):
    """Baseline: the free set by sampling n eps per branch (batched IK, the scene's clearance >= MARGIN and the
    self-clearance >= 0, what :func:`free_range` decides with its default ``self_collision=True``); bool (n, 4)."""
    e = np.linspace(-math.pi, math.pi, n, endpoint=False)
    sols = arm.ik_all(np.broadcast_to(p, (n, 3)), e)
    q = np.nan_to_num(sols.q)
    return sols.ok & (clearance(arm, q, scene, self_collision=False) >= MARGIN) & (self_clearance(arm, q, scene) >= 0.0)


def bench_free_sets(arm, repeat):
    rng = np.random.default_rng(1)
    p = np.array([0.3, 0.2, 0.45])
    rows = []
    for n in (5, 50):
        scene = spheres(rng, n)
        t = best_time(lambda: free_range(arm, p, scene, MARGIN), repeat=repeat, number=5)
        t0 = best_time(lambda: free_range(arm, p, scene, MARGIN, self_collision=False), repeat=repeat, number=5)
        tb = best_time(lambda: dense(arm, p, scene, 10000), repeat=max(1, repeat // 2))
        _, evals = free_sets(arm, p[None], scene, MARGIN)
        rows.append([f"{n} spheres", f"{1e3 * t:.2f}", f"{1e3 * t0:.2f}", f"{evals}", f"{1e3 * tb:.2f}",
                     f"{tb / t:.1f}", "<= 1 ms" if n == 5 else "report",
                     "met" if (n != 5 or t <= 1e-3) else "NOT met"])
    print_table("1. Collision-free eps set of one target, 4 branches (margin 2 cm)",
                ["scene", "exact (ms)", "obstacles only (ms)", "clearance evals", "dense 1e4/branch (ms)",
                 "dense/exact", "target", "status"], rows)


def mixed_scene(rng, n=10):
    out = []
    for k in range(n - 1):
        c = rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 0.9])
        if k % 3 == 0:
            out.append(Sphere(c, rng.uniform(0.03, 0.08)))
        elif k % 3 == 1:
            out.append(Capsule(c, c + rng.normal(size=3) * 0.2, rng.uniform(0.01, 0.05)))
        else:
            out.append(Box(c, rng.uniform(0.02, 0.1, 3)))
    out.append(Plane((0, 0, 1), 0.0))
    return Scene(out)


def bench_clearance(arm, n):
    import coal
    from coal_oracle import capsule
    rng = np.random.default_rng(2)
    scene = mixed_scene(rng)
    q = rng.uniform(-math.pi, math.pi, (n, 4))
    t = best_time(lambda: clearance(arm, q, scene), repeat=3)
    # baseline: coal, one distance call per link-obstacle pair, on 500 configurations
    m = 500
    geoms = []
    for s in scene:
        if isinstance(s, Sphere):
            g, T = coal.Sphere(s.radius), coal.Transform3s()
            T.setTranslation(np.array(s.center))
        elif isinstance(s, Capsule):
            g, T = capsule(s.p0, s.p1, s.radius)
        elif isinstance(s, Box):
            g, T = coal.Box(*(2 * np.array(s.half_extents))), coal.Transform3s()
            T.setTranslation(np.array(s.center))
        else:
            g, T = coal.Halfspace(np.array(s.normal), s.offset), coal.Transform3s()
        geoms.append((g, T))
    pts = arm.joint_positions(q[:m])
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    t0 = time.perf_counter()
    ref = np.empty((m, 4, len(scene)))
    for i in range(m):
        for k in range(4):
            link, Tl = capsule(pts[i, k], pts[i, k + 1], arm.link_radii[k])
            for j, (g, T) in enumerate(geoms):
                res.clear()
                ref[i, k, j] = coal.distance(link, Tl, g, T, req, res)
    tc = (time.perf_counter() - t0) / m
    ours = clearances(arm, q[:m], scene)
    ok = np.isfinite(ours) & (ref > 1e-6) & (ours > 1e-6)
    rate = n / t
    print_table(f"2. Clearance of {n:.0e} configurations against 10 obstacles (3 spheres, 3 capsules, 3 boxes, "
                "a plane)", ["method", "configurations/s", "us/configuration", "ratio"],
                [["redkin (compiled kernel, chain points from q)", f"{rate:,.0f}", f"{1e6 / rate:.2f}", "1"],
                 ["coal, 40 distance calls/configuration", f"{1 / tc:,.0f}", f"{1e6 * tc:.1f}",
                  f"{tc * rate:.1f}x slower"]])
    print(f"   agreement with coal on separated pairs: max |diff| {np.abs(ours - ref)[ok].max():.1e} m")


def bench_track(arm, repeat):
    scene = Scene([Plane((0, 0, 1), 0.0), Sphere((0.0, 0.3, 0.2), 0.06), Sphere((0.2, 0.25, 0.6), 0.05)])
    rows = []
    times = {}
    for pol, kw in (("constant", {"eps": math.pi / 2}), ("repulsive", {}), ("clearance", {}),
                    ("clearance", {"maximize": "manipulability"})):
        t = best_time(lambda: arm.track(paths.eq43(), 0.01, pol, obstacles=scene, margin=MARGIN, **kw),
                      repeat=repeat)
        tr = arm.track(paths.eq43(), 0.01, pol, obstacles=scene, margin=MARGIN, **kw)
        name = pol + (" (manipulability)" if kw.get("maximize") else "")
        times[name] = t
        rows.append([name, f"{t:.3f}", f"{100 * np.nanmin(tr.clearance):.2f}", str(int(np.sum(tr.clearance < 0))),
                     "<= 1 s" if name == "clearance" else "report",
                     ("met" if t <= 1.0 else "NOT met") if name == "clearance" else ""])
    print_table("3. track(eq43, dt=0.01, 301 samples) with 3 obstacles (floor + 2 spheres), margin 2 cm",
                ["policy", "time (s)", "min clearance (cm)", "samples colliding", "target", "status"], rows)
    print(f"   clearance / repulsive time: {times['clearance'] / times['repulsive']:.1f}")


def random_case(rng, arm):
    """A random reachable target and a scene of 1-3 spheres, capsules or boxes, half the time with a floor."""
    while True:
        p = rng.uniform([-0.5, -0.5, -0.1], [0.5, 0.5, 0.8])
        if 0.15 < np.linalg.norm(p - [0, 0, arm.base_height]) < 0.75:
            break
    shapes = []
    for _ in range(int(rng.integers(1, 4))):
        kind, c = rng.integers(0, 3), rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 0.9])
        shapes.append(Sphere(c, rng.uniform(0.03, 0.1)) if kind == 0 else
                      Capsule(c, c + rng.normal(size=3) * 0.2, rng.uniform(0.01, 0.05)) if kind == 1 else
                      Box(c, rng.uniform(0.02, 0.1, 3)))
    if rng.uniform() < 0.5:
        shapes.append(Plane((0, 0, 1), rng.uniform(-0.2, 0.1)))
    return p, Scene(shapes)


def bench_sweep(arm, n_cases, n_eps):
    rng = np.random.default_rng(3)
    worst, dis, total = 0.0, 0, 0
    step = 2 * math.pi / n_eps
    t_exact = t_dense = 0.0
    e = np.linspace(-math.pi, math.pi, n_eps, endpoint=False)
    for _ in range(n_cases):
        p, scene = random_case(rng, arm)
        t0 = time.perf_counter()
        rr = free_range(arm, p, scene, MARGIN)
        plain = arm.redundant_range(p)
        t1 = time.perf_counter()
        truth = dense(arm, p, scene, n_eps)
        t_dense += time.perf_counter() - t1
        t_exact += t1 - t0
        ours = rr.contains(e)
        for k in range(4):
            bad = np.flatnonzero(truth[:, k] != ours[:, k])
            total += n_eps
            if bad.size:
                ends = np.array([v for iv in rr.intervals(k) + plain.intervals(k) for v in iv])
                d = np.abs(((e[bad, None] - ends[None, :]) + math.pi) % (2 * math.pi) - math.pi).min(axis=1)
                worst = max(worst, float(d.max() / step))
                dis += bad.size
    print_table(f"4. Free sets vs dense sampling: {n_cases} random targets and scenes x 4 branches x {n_eps:.0e} eps",
                ["samples", "disagreements", "worst distance to an end (sample steps)", "status",
                 "exact (s)", "dense (s)"],
                [[f"{total:,}", str(dis), f"{worst:.3f}", "ok" if worst <= 1.0 else "FAIL",
                  f"{t_exact:.2f}", f"{t_dense:.2f}"]])


def bench_scenes(arm, n, dt, self_collision=True):
    path = paths.eq43()
    t = path.times(dt)
    P = path(t)
    fs = feasible_sets(arm, P, (1, 1))
    e_const = math.pi / 2            # the best constant eps by mean manipulability (report/obstacles.py)
    stats = {p: {"free": 0, "clear": 0, "min": [], "mean": [], "err": []} for p in ("constant", "repulsive", "clearance")}
    exists_n, violations, rep_fail, osc, drift, unflagged, n_none = 0, [], [], [], [], [], []
    t0 = time.perf_counter()
    for seed in range(n):
        scene = scene_near_path(arm, path, np.random.default_rng(seed))
        free, empty = free_along(arm, P, scene, MARGIN, t, (1, 1), fs, self_collision=self_collision)
        keep = ~empty                     # where some eps is collision-free (obstacles and self): continuous there?
        exists = free_path_exists(FeasibleSets(free.intervals[keep], free.counts[keep]))
        exists_n += exists
        for pol, kw in (("constant", {"eps": e_const}), ("repulsive", {}), ("clearance", {})):
            tr = arm.track(path, dt, pol, obstacles=scene, margin=MARGIN, self_collision=self_collision, **kw)
            c = tr.clearance
            s = stats[pol]
            s["free"] += bool(np.nanmin(c) >= 0)
            s["clear"] += bool(np.nanmin(c) >= MARGIN - 1e-9)
            s["min"].append(float(np.nanmin(c)))
            s["mean"].append(float(np.nanmean(c)))
            s["err"].append(float(np.nanmax(np.linalg.norm(arm.position(tr.q[tr.valid]) - tr.p[tr.valid], axis=1))))
            if pol == "clearance":
                none = np.zeros(t.size, dtype=bool)
                none[tr.params["unavoidable"]] = True
                hit = ~none & (np.nan_to_num(c, nan=-1) < MARGIN - 1e-9)
                if self_collision:
                    hit |= ~none & (np.nan_to_num(tr.self_clearance, nan=-1) < -1e-9)
                if exists and (hit.any() or not tr.valid.all()):
                    violations.append(seed)
                unflagged.append(int(np.count_nonzero(none & tr.ok)))
                n_none.append(int(none.sum()))
            if pol == "repulsive":
                drift.append(tr.params["drift_max"])
                if np.nanmin(c) < MARGIN:
                    rep_fail.append((seed, float(np.nanmin(c))))
                de = np.diff(tr.eps)
                rev = int(np.sum(np.sign(de[1:]) * np.sign(de[:-1]) < 0) if de.size > 1 else 0)
                if rev > 6:
                    osc.append((seed, rev))
    el = time.perf_counter() - t0
    rows = [[pol, f"{100 * s['free'] / n:.1f}", f"{100 * s['clear'] / n:.1f}", f"{100 * np.mean(s['mean']):.2f}",
             f"{100 * np.mean(s['min']):.2f}", f"{100 * np.min(s['min']):.2f}", f"{max(s['err']):.1e}"]
            for pol, s in stats.items()]
    print_table(f"5. {n} seeded random scenes near the eq. (43) path (dt = {dt} s, margin 2 cm, branch (+1, +1), "
                f"constant eps = 90 deg); {el:.0f} s",
                ["policy", "no collision (%)", "never within margin (%)", "mean clearance (cm)",
                 "mean of min clearance (cm)", "worst min clearance (cm)", "max path error (m)"], rows)
    print(f"   self-collision {'on' if self_collision else 'off (the obstacles alone)'}. A continuous eps collision-free (obstacles >= margin{', self >= 0' if self_collision else ''}) over every "
          f"sample where some eps is exists (exact sets) in {exists_n} of {n} scenes; the clearance policy collides "
          f"or comes within the margin at such a sample in: {len(violations)} {violations[:20]} "
          f"({'ok' if not violations else 'FAIL'})")
    print(f"   samples where no eps is collision-free: {sum(n_none)} over the {n} scenes (min {min(n_none)}, max "
          f"{max(n_none)} per scene); of them with ok = 1: {sum(unflagged)} "
          f"({'ok: every one flagged' if not sum(unflagged) else 'FAIL'})")
    print(f"   repulsive drift: max {max(drift):.1e} m, mean {np.mean(drift):.1e} m (its integrated q; the other "
          "policies meet the path to the printed path error)")
    print(f"   repulsive below the margin in {len(rep_fail)} scenes (seed, min clearance m): "
          + ", ".join(f"{s} ({c:.3f})" for s, c in rep_fail))
    print(f"   repulsive oscillating (eps reverses > 6 times) in {len(osc)} scenes (seed, reversals): "
          + ", ".join(f"{s} ({r})" for s, r in osc))


def bench_self_coal(arm, n):
    """Self-clearance of n random configurations against coal (capsule-capsule, capsule-halfspace), <= 1e-9 m."""
    import coal
    from coal_oracle import capsule, frame, request
    from redkin.obstacles import FLOOR, self_clearances
    from redkin.obstacles.selfcollision import SELF_PAIRS, chain_points
    rng = np.random.default_rng(21)
    lim = np.asarray(arm.limits)
    q = rng.uniform(lim[:, 0], lim[:, 1], (n, 4))
    t0 = time.perf_counter()
    ours = self_clearances(arm, q)
    t_ours = time.perf_counter() - t0

    req = request()
    half = coal.Halfspace(np.array(FLOOR.normal), FLOOR.offset)
    pts = chain_points(arm, q)
    r = arm.link_radii
    ref = np.empty((n, 6))
    t0 = time.perf_counter()
    for i in range(n):
        caps = [capsule(pts[i, k], pts[i, k + 1], r[k]) for k in range(4)]
        for c, (a, b) in enumerate(SELF_PAIRS):
            ref[i, c] = coal.distance(*caps[a], *caps[b], req, coal.DistanceResult())
        for c, k in enumerate((1, 2, 3)):
            ref[i, 3 + c] = coal.distance(*caps[k], half, frame(), req, coal.DistanceResult())
    t_coal = time.perf_counter() - t0
    pos = (ref > 1e-6) & (ours > 1e-6)
    neg = ref < -1e-6
    # coal's capsule-capsule GJK is off by up to ~2e-7 m on (near-)parallel pairs (docs/obstacles.md): there the
    # reference is the closest-point bounded least-squares problem solved by SciPy's BVLS active-set method
    from scipy.optimize import lsq_linear
    off = np.argwhere(pos[:, :3] & (np.abs(ours - ref)[:, :3] > 1e-9))
    bv_err, par = 0.0, []
    for i, c in off:
        a, b = SELF_PAIRS[c]
        A = np.stack([pts[i, a + 1] - pts[i, a], pts[i, b] - pts[i, b + 1]], axis=1)
        sol = lsq_linear(A, pts[i, b] - pts[i, a], bounds=(0, 1), method="bvls", tol=1e-15)
        bv = math.sqrt(2 * sol.cost) - r[a] - r[b]
        bv_err = max(bv_err, abs(ours[i, c] - bv))
        u, v = A[:, 0] / np.linalg.norm(A[:, 0]), A[:, 1] / np.linalg.norm(A[:, 1])
        par.append(math.degrees(math.asin(min(1.0, np.linalg.norm(np.cross(u, v))))))
        ref[i, c] = bv
    err_pos = float(np.abs(ours - ref)[pos].max())
    err_neg = float(np.abs(ours - ref)[neg].max()) if neg.any() else 0.0
    sign = bool(np.all(np.sign(ours[np.abs(ref) > 1e-6]) == np.sign(ref[np.abs(ref) > 1e-6])))
    folded = float(arm.clearance((0.0, 0.0, -math.pi + 0.05, math.pi / 2 - 0.05)))
    print_table(f"6. Self-clearance vs coal: {n:,} random configurations x 6 distances (capsule pairs, floor)",
                ["distances", "separated", "max |ours - coal| separated (m)", "overlapping",
                 "max |ours - coal| overlapping (m)", "signs agree", "status", "ours (s)", "coal (s)"],
                [[f"{ref.size:,}", f"{int(pos.sum()):,}", f"{err_pos:.1e}", f"{int(neg.sum()):,}", f"{err_neg:.1e}",
                  str(sign), "ok" if err_pos <= 1e-9 and sign else "FAIL", f"{t_ours:.3f}", f"{t_coal:.1f}"]])
    print(f"   {len(off)} separated capsule pairs where coal is off by more than 1e-9 m (angle between the segments: "
          f"max {max(par, default=0):.2g} deg: near-parallel): against BVLS there, max |ours - BVLS| = {bv_err:.1e} m "
          f"(the table's reference for them)")
    print(f"   folded posture q = (0, 0, -pi + 0.05, pi/2 - 0.05): arm.clearance(q) = {folded:.4f} m "
          f"({'colliding' if folded < 0 else 'NOT colliding: FAIL'})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=200)
    ap.add_argument("--sweep", type=int, default=20, help="random targets/scenes of the 10^5 sweep")
    ap.add_argument("--dt", type=float, default=0.05, help="sample step of the scene study (s)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="small sizes (smoke run)")
    ap.add_argument("--parts", default="1,2,3,4,5,6", help="which parts to run, e.g. 1,2,3")
    ap.add_argument("--no-self-collision", action="store_true",
                    help="part 5 with the obstacles alone (track's self_collision=False)")
    ap.add_argument("--configs", type=int, default=10 ** 5, help="random configurations of part 6")
    a = ap.parse_args(argv)
    if a.quick:
        a.scenes, a.sweep, a.repeat = 6, 2, 2
    arm = redkin.powercube()
    parts = {int(v) for v in a.parts.split(",")}
    print(f"load average at the start: {os.getloadavg()[0]:.1f}")
    if 1 in parts:
        bench_free_sets(arm, a.repeat)
    if 2 in parts:
        bench_clearance(arm, 10 ** 5 if a.quick else 10 ** 6)
    if 3 in parts:
        bench_track(arm, max(1, a.repeat // 2))
    if 4 in parts:
        bench_sweep(arm, a.sweep, 10 ** 5)
    if 5 in parts:
        bench_scenes(arm, a.scenes, a.dt, not a.no_self_collision)
    if 6 in parts:
        bench_self_coal(arm, 10 ** 4 if a.quick else a.configs)


if __name__ == "__main__":
    main()

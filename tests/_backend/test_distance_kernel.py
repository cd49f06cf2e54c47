"""The compiled clearance kernel against its NumPy twin (the formulas of redkin.obstacles.distance)."""
import numpy as np
import pytest

import redkin
from redkin import Box, Capsule, Plane, Scene, Sphere
from redkin._backend import COMPILED
from redkin.obstacles import Linear, Waypoints
from redkin.obstacles.clearance import clearances, numpy_clearances, segment_clearances


@pytest.mark.skipif(not COMPILED, reason="Numba not installed or switched off")
def test_kernel_equals_numpy_twin():
    rng = np.random.default_rng(11)
    arm = redkin.powercube()
    q = rng.uniform(-3.2, 3.2, (3000, 4))
    pts = arm.joint_positions(q)
    shapes = []
    for k in range(12):
        c = rng.uniform(-0.5, 0.5, 3) + [0, 0, 0.3]
        R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        R *= np.sign(np.linalg.det(R))
        motion = Linear(rng.normal(size=3) * 0.1) if k % 4 == 0 else \
            Waypoints((0.0, 1.0, 2.5), rng.normal(size=(3, 3)) * 0.1) if k % 4 == 1 else None
        shapes.append([Sphere(c, rng.uniform(0.02, 0.2), motion=motion),
                       Capsule(c, c + rng.normal(size=3) * 0.3, rng.uniform(0, 0.1), motion=motion),
                       Box(c, rng.uniform(0.01, 0.3, 3), R if k % 2 else None, motion=motion)][k % 3])
    shapes.append(Plane(rng.normal(size=3), 0.1))
    scene = Scene(shapes)
    t = rng.uniform(0, 3, 3000)
    a, b = segment_clearances(arm, pts, scene, t), numpy_clearances(arm, pts, scene, t)
    assert np.array_equal(np.isinf(a), np.isinf(b))
    fin = np.isfinite(b)
    assert np.count_nonzero(b[fin] < 0) > 1000 and np.count_nonzero(b[fin] > 0) > 1000
    assert np.abs(a[fin] - b[fin]).max() <= 1e-12
    c = clearances(arm, q, scene, t)                     # the kernel that computes the chain points itself
    assert np.array_equal(np.isinf(c), np.isinf(b)) and np.abs(c[fin] - b[fin]).max() <= 1e-12

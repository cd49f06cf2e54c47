"""The compiled free-set path (redkin._backend.freeset) against the NumPy path of redkin.obstacles.freeset: the
same intervals, bit for bit, on random targets and scenes (obstacles, floors, margins, moving shapes, the
self-collision check on and off), and fewer clearance evaluations (its cells kept whole where the terms' own
bounds decide them)."""
import numpy as np
import pytest

import redkin
from redkin._backend import freeset as F
from redkin.obstacles import Box, Capsule, Linear, Plane, Scene, Sphere
from redkin.obstacles import freeset as FS

pytestmark = pytest.mark.skipif(not F.COMPILED_FREESET, reason="the compiled kernels (Numba) are not in use")


def _scene(rng):
    shapes = []
    for _ in range(int(rng.integers(0, 5))):
        kind, c = int(rng.integers(0, 3)), rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 0.9])
        motion = Linear(tuple(rng.normal(size=3) * 0.1)) if rng.uniform() < 0.2 else None
        shapes.append(Sphere(c, rng.uniform(0.03, 0.1), motion=motion) if kind == 0 else
                      Capsule(c, c + rng.normal(size=3) * 0.2, rng.uniform(0.01, 0.05)) if kind == 1 else
                      Box(c, rng.uniform(0.02, 0.1, 3)))
    u = rng.uniform()
    return Scene(shapes, Plane((0, 0, 1), rng.uniform(-0.2, 0.1))) if u < 0.5 else \
        Scene(shapes, None) if u < 0.7 else Scene(shapes)


@pytest.mark.parametrize("seed", range(3))
def test_the_compiled_path_gives_the_numpy_paths_sets_bit_for_bit(seed, monkeypatch):
    arm = redkin.powercube("lwa") if seed == 2 else redkin.powercube()
    rng = np.random.default_rng(seed)
    for _ in range(12):
        P = rng.uniform([-0.6, -0.6, -0.2], [0.6, 0.6, 0.9], (int(rng.integers(1, 12)), 3))
        scene, margin = _scene(rng), float(rng.uniform(0.0, 0.05))
        own = bool(rng.uniform() < 0.8)
        t = rng.uniform(0.0, 2.0, P.shape[0]) if scene.moving else None
        fast, n_fast = FS.free_sets(arm, P, scene, margin, t, self_collision=own)
        with monkeypatch.context() as m:
            m.setattr(F, "COMPILED_FREESET", False)
            slow, n_slow = FS.free_sets(arm, P, scene, margin, t, self_collision=own)
        assert fast == slow
        assert n_fast <= n_slow


def test_the_compiled_path_keeps_cells_whole_where_the_terms_decide_them(monkeypatch):
    arm = redkin.powercube()
    P = redkin.paths.eq43()(np.linspace(0.0, 3.0, 40))
    floor = Scene([], Plane((0, 0, 1), 0.0))
    fast, n_fast = FS.free_sets(arm, P, floor, branches=[0])
    monkeypatch.setattr(F, "COMPILED_FREESET", False)
    slow, n_slow = FS.free_sets(arm, P, floor, branches=[0])
    assert fast == slow and any(s[0] != arm.redundant_range(p).sets[0] for s, p in zip(fast, P))
    assert n_fast < 0.9 * n_slow

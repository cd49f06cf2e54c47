"""The compiled kernels' one signature each (redkin._backend.kernel): the wrappers normalise every layout
(strided views, broadcast scalars, read-only arrays, lists) to it, so no call compiles a second version,
and the answers do not depend on the layout they came in."""
import numpy as np
import pytest

import redkin
from redkin import _backend as B
from redkin._backend import candidates, distance, ik, nearest, nlink, rnea  # noqa: F401  (importing declares the kernels)

pytestmark = pytest.mark.skipif(not B.COMPILED, reason="the compiled kernels (Numba) are not in use")


def test_signature_tokens_give_contiguous_arrays_read_only_unless_written():
    a, f, s = B.signature("d2 d B1w")
    assert (a.dtype, a.ndim, a.layout, a.mutable) == (B.NUMBA.float64, 2, "C", False)
    assert f == B.NUMBA.float64
    assert (s.dtype, s.ndim, s.layout, s.mutable) == (B.NUMBA.uint8, 1, "C", True)
    assert B.signature("q ? H0w") == (B.NUMBA.int64, B.NUMBA.boolean, B.NUMBA.types.Array(B.NUMBA.uint16, 0, "C"))


def test_a_strided_argument_raises_instead_of_compiling_a_second_version():
    arm = redkin.powercube()
    arm.ik_all([0.4, 0.1, 0.5], 0.0)                                    # compiles (or loads) ik_one
    P = np.zeros((8, 3))
    E = np.zeros(16)[::2]                                               # strided: not the declared layout
    ik.solve(arm.packed, P, E, np.zeros(8), np.zeros(8))                # the wrapper makes it contiguous
    with pytest.raises(TypeError):
        ik.ik_serial(P, E, np.zeros(8), np.zeros(8), arm.packed, *ik.buffers(8), 1)
    assert len(ik.ik_serial.signatures) == 1


def _odd(a):
    """``a`` as a read-only, strided view of a bigger array (the same values)."""
    a = np.asarray(a, dtype=float)
    big = np.empty(a.shape + (2,))
    big[..., 0] = a
    v = big[..., 0]
    v.flags.writeable = False
    return v


def test_every_public_path_runs_one_signature_per_kernel_whatever_the_layout():
    arm = redkin.powercube("lwa")
    rng = np.random.default_rng(3)
    P = rng.uniform(-0.5, 0.5, (5000, 3)) + [0.0, 0.0, 0.3]
    q = rng.uniform(-1.0, 1.0, (5000, 4))
    five = redkin.Arm(0.30, (0.30, 0.25, 0.20, 0.15))
    scene = redkin.obstacles.Scene([redkin.obstacles.Sphere((0.3, 0.0, 0.5), 0.05)])
    for n in (7, 5000):                                                # the serial and the parallel builds
        for layout in (np.asarray, _odd):
            a, b = arm.ik_all(layout(P[:n]), layout(np.zeros(n))), arm.ik_all(P[:n], np.zeros(n))
            np.testing.assert_array_equal(a.q, b.q)
            np.testing.assert_array_equal(a.status, b.status)
            arm.ik_all(layout(P[:n]), 0.5)                             # a broadcast scalar eps
            five.ik_all(layout(P[:n]), phi=layout(np.zeros((n, 2))))
            np.testing.assert_array_equal(arm.inverse_dynamics(layout(q[:n]), layout(q[:n]), layout(q[:n])),
                                          arm.inverse_dynamics(q[:n], q[:n], q[:n]))
            np.testing.assert_array_equal(arm.clearance(layout(q[:n]), scene), arm.clearance(q[:n], scene))
            np.testing.assert_array_equal(arm.clearance(layout(q[:n])), arm.clearance(q[:n]))
            redkin.redundancy_map(arm, layout(P[:n]))
    arm.redundant_range(_odd([0.45, 0.0, 0.35]))
    arm.ik([0.45, 0.0, 0.35], -1.0, base=+1, elbow=-1)                 # one branch
    arm.ik_all([0.45, 0.0, 0.35], -1.0)
    many = {name: len(d.signatures) for name, d, _ in B.KERNELS if len(d.signatures) > 1}
    assert not many


def test_in_threads_splits_the_range_into_one_part_per_thread_and_waits_for_every_part():
    seen, n = [], 1001

    def part(out, a, b):
        seen.append((a, b))
        out[a:b] += 1

    out = np.zeros(n)
    B.in_threads(part, n, out)
    assert sorted(seen)[0][0] == 0 and sorted(seen)[-1][1] == n and (out == 1).all()
    assert len(seen) == min(B.NUMBA.get_num_threads(), n)
    assert all(a == b0 for (_, a), (b0, _) in zip(sorted(seen), sorted(seen)[1:]))    # contiguous, no gap

    def failing(out, a, b):
        raise ValueError("a part failed")

    with pytest.raises(ValueError, match="a part failed"):
        B.in_threads(failing, n, out)

"""The branch-free Cephes functions of the IK kernel (redkin._backend.vmath) against the C library.

The module claims "a few ulp". References: Python's math (the platform libm, itself within
about 1 ulp); each function is checked as the kernel gets it (compiled when Numba is in use)
and as plain Python (``py_func``), over its whole range and at its edge values.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from redkin._backend import COMPILED
from redkin._backend import vmath as V
from redkin._numeric import wrap as np_wrap

PI = math.pi
N = 4000
IMPLS = {"kernel": lambda f: f, "python": lambda f: getattr(f, "py_func", f)}


def ulps(got, ref):
    """|got - ref| in units of the last place of ref (of the smallest subnormal at 0)."""
    return abs(got - ref) / math.ulp(abs(ref) if ref else 5e-324)


def signed_wide(rng, n):
    """Magnitudes log-uniform over 1e-320 .. 1e300 (subnormals included), random signs."""
    return (10.0 ** rng.uniform(-320, 300, n)) * np.where(rng.random(n) < 0.5, -1.0, 1.0)


@pytest.mark.parametrize("impl", IMPLS)
def test_atan2_within_2_ulp(impl):
    atan2 = IMPLS[impl](V.atan2)
    rng = np.random.default_rng(1)
    pairs = list(zip(rng.uniform(-1, 1, N), rng.uniform(-1, 1, N)))
    pairs += list(zip(signed_wide(rng, N), signed_wide(rng, N)))
    pairs += [(y, x) for y in (1e-310, -3e-320, 1.0, -2.5) for x in (5e-324, -1e-300, 1e300, -7.0)]
    worst = max(ulps(atan2(y, x), math.atan2(y, x)) for y, x in pairs)
    assert worst <= 2, worst


@pytest.mark.parametrize("impl", IMPLS)
def test_atan2_edge_values(impl):
    atan2 = IMPLS[impl](V.atan2)
    assert atan2(0.0, 0.0) == 0.0                                    # documented: 0 for (0, 0)
    assert atan2(0.0, -1.0) == PI and atan2(-0.0, -1.0) == PI        # documented: the sign of a zero y is ignored
    assert atan2(1.0, 0.0) == PI / 2 and atan2(-1.0, 0.0) == -PI / 2
    assert atan2(1.0, 1.0) == pytest.approx(PI / 4, abs=2e-16)
    assert atan2(5e-324, 5e-324) == pytest.approx(PI / 4, abs=2e-16)   # subnormals are lifted, not flushed
    assert atan2(1e300, -1e300) == pytest.approx(3 * PI / 4, abs=5e-16)


@pytest.mark.parametrize("impl", IMPLS)
def test_atan_ratio_within_2_ulp(impl):
    f = IMPLS[impl](V.atan_ratio)
    rng = np.random.default_rng(2)
    a, b = rng.uniform(0, 1, N), rng.uniform(0, 1, N)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    lo[:3], hi[:3] = (0.0, 0.66, 1.0), (1.0, 1.0, 1.0)                 # 0, the range switch, pi/4
    assert max(ulps(f(x, y), math.atan(x / y)) for x, y in zip(lo, hi)) <= 2


@pytest.mark.parametrize("impl", IMPLS)
def test_acos_within_4_ulp(impl):
    acos = IMPLS[impl](V.acos)
    rng = np.random.default_rng(3)
    c = np.concatenate([rng.uniform(-1, 1, N), [-1.0, 1.0, 0.0, -0.0, 1 - 2**-53, -1 + 2**-53, 1e-300]])
    assert max(ulps(acos(v), math.acos(v)) for v in c) <= 4
    assert acos(1.0) == 0.0 and acos(-1.0) == PI


def cos_sin_error(cos_sin, a):
    return max(max(abs(c - math.cos(v)), abs(s - math.sin(v))) for v in a for c, s in [cos_sin(v)])


@pytest.mark.parametrize("impl", IMPLS)
def test_cos_sin_within_4e_16(impl):
    """Absolute error (the kernel's use: coordinates of order 1 m) over |a| <= 50 rad. At the
    quadrant boundaries (multiples of pi/4), where the wrapped and reduced argument changes
    branch, the wrap may put a on the other side of +-pi (tests/_numeric/test_angles.py):
    there the bound is 4e-16 plus one ulp of a."""
    cos_sin = IMPLS[impl](V.cos_sin)
    rng = np.random.default_rng(4)
    assert cos_sin_error(cos_sin, np.concatenate([rng.uniform(-50, 50, N), [0.0, -0.0, 1e-300, PI, -PI]])) <= 4e-16
    for v in np.arange(-63, 64) * PI / 4:
        assert cos_sin_error(cos_sin, [v]) <= 4e-16 + math.ulp(v), v


@pytest.mark.parametrize("impl", IMPLS)
def test_wrap_is_the_numpy_wrap(impl):
    """The kernel's scalar wrap (2 pi in three parts, for |a| <= 2^20) is within an ulp or two of the
    exact array wrap of redkin._numeric (tested for exactness in tests/_numeric/test_wrap_exact.py)."""
    wrap = IMPLS[impl](V.wrap)
    rng = np.random.default_rng(5)
    a = np.concatenate([rng.uniform(-100, 100, N), np.arange(-20, 21) * PI, [5e-324, -0.0, 1e6 + 0.5]])
    k = np.array([wrap(v) for v in a])
    assert np.all((k > -PI) & (k <= PI))
    err = np.abs(np.mod(k - np_wrap(a) + PI, 2 * PI) - PI)        # the difference as an angle
    assert np.all(err <= 2 * np.spacing(np.maximum(np.abs(a), PI))), a[np.argmax(err)]


@pytest.mark.skipif(not COMPILED, reason="Numba not in use: the functions are plain Python")
def test_compiled_equals_python():
    rng = np.random.default_rng(6)
    x, y, a = rng.uniform(-2, 2, 500), rng.uniform(-2, 2, 500), rng.uniform(-40, 40, 500)
    for f, args in ((V.atan2, zip(y, x)), (V.acos, zip(np.clip(x / 2, -1, 1))), (V.cos_sin, zip(a)), (V.wrap, zip(a))):
        args = list(args)
        np.testing.assert_array_max_ulp(np.array([f(*v) for v in args], float),
                                        np.array([f.py_func(*v) for v in args], float), maxulp=1)

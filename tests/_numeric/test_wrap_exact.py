"""wrap is exact for every finite float (issue 8, defect 5: wrap(1e20) returned -3891.9).

The reference is independent of redkin's code: pi comes from the series of the
``decimal`` module's documentation (a different method from redkin's Machin
formula in integers), checked against 100 digits written out below, and the
residue ``a - k 2 pi`` is taken in 420-digit decimal arithmetic on the exact
value of the float (``Decimal(float)`` is exact).
"""
from __future__ import annotations

import math
from decimal import Decimal, localcontext

import numpy as np
import pytest

import redkin
from redkin._backend import vmath
from redkin._numeric import angles
from redkin._numeric.checks import InputTypeError

#: pi to 100 decimals (the well-known digits; the computed value below must agree with them).
PI_100 = ("3.14159265358979323846264338327950288419716939937510"
          "58209749445923078164062862089986280348253421170679")
DIGITS = 420       # > 1280 bits: enough for k up to 2^1022 and residues down to 2^-70


def _pi(prec):
    """pi by the series of the Python ``decimal`` docs' recipe (3 + 1/8 + 9/640 + ...), ``prec`` digits."""
    with localcontext() as ctx:
        ctx.prec = prec + 5
        three = Decimal(3)
        lasts, t, s, n, na, d, da = 0, three, 3, 1, 0, 0, 24
        while s != lasts:
            lasts = s
            n, na = n + na, na + 8
            d, da = d + da, da + 32
            t = (t * n) / d
            s += t
        ctx.prec = prec
        return +s


PI = _pi(DIGITS)
with localcontext() as _ctx:
    _ctx.prec = DIGITS
    TWO_PI = 2 * PI                  # (in the default context this would round to 28 digits)


def reference(a: float) -> Decimal:
    """The exact residue of the float ``a`` in (-pi, pi], to ~DIGITS digits."""
    with localcontext() as ctx:
        ctx.prec = DIGITS
        x = Decimal(a)
        k = (x / TWO_PI).to_integral_value()
        r = x - k * TWO_PI
        while r > PI:
            r -= TWO_PI
        while r <= -PI:
            r += TWO_PI
        return r


def ulp_error(a: float, w: float) -> float:
    """|w - residue(a)| as an angle (mod 2 pi), in ulps of the residue."""
    r = reference(a)
    with localcontext() as ctx:
        ctx.prec = DIGITS
        d = Decimal(w) - r
        if d > PI:
            d -= TWO_PI
        if d < -PI:
            d += TWO_PI
    return abs(float(d)) / math.ulp(abs(float(r)))


def test_reference_pi_is_pi():
    assert str(PI)[:len(PI_100)] == PI_100
    assert float(PI) == math.pi
    # redkin's own 1280-bit 2 pi (Machin, integers) agrees with the independent one to 2^-1280
    with localcontext() as ctx:
        ctx.prec = DIGITS
        ours = Decimal(angles._T_FIXED) / Decimal(2) ** angles._BITS
        assert abs(ours - TWO_PI) < Decimal(2) ** -1279


def test_tau_parts():
    c1, c2, c3 = angles.TAU_PARTS
    for c in (c1, c2):                                    # 35 significant bits: k c exact for |k| < 2^18
        m, _ = math.frexp(c)
        assert (m * 2 ** 35).is_integer()
    with localcontext() as ctx:
        ctx.prec = DIGITS
        assert abs(Decimal(c1) + Decimal(c2) + Decimal(c3) - TWO_PI) < Decimal(2) ** -118


def test_the_issue_values():
    assert abs(float(redkin.wrap(1e20))) <= math.pi            # was -3891.9
    assert float(redkin.wrap(1e20)) == float(reference(1e20))
    for a in (1e12, 1e16, 1e22, 2.0 ** 1000, 1e308, -1e308, 1.7976931348623157e308):
        assert float(redkin.wrap(a)) == float(reference(a)), a


def _samples(rng):
    xs = [rng.uniform(-10, 10, 2000), rng.uniform(-2 ** 20, 2 ** 20, 2000),
          10.0 ** rng.uniform(-8, 308, 2000) * rng.choice([-1.0, 1.0], 2000)]
    # floats nearest to multiples of 2 pi (results down to ~1e-18): the hard cases of any reduction
    ks = np.concatenate([np.arange(1, 300), rng.integers(300, 2 ** 17, 300)])
    near = np.array([float(Decimal(int(k)) * TWO_PI) for k in ks])
    big = np.array([float(Decimal(int(k)) * TWO_PI) for k in rng.integers(2 ** 17, 2 ** 62, 200)])
    xs += [near, np.nextafter(near, np.inf), np.nextafter(near, -np.inf), big]
    # odd multiples of pi (the (-pi, pi] boundary), and the fast path's bound
    odd = np.array([float(Decimal(int(k)) * PI) for k in range(-101, 102, 2)])
    xs += [odd, np.nextafter(odd, np.inf), np.nextafter(odd, -np.inf),
           [2.0 ** 20, np.nextafter(2.0 ** 20, np.inf), -2.0 ** 20, 5e-324, -5e-324, 0.0, -0.0, 1e-300]]
    return np.concatenate(xs)


def test_wrap_is_correctly_rounded(rng):
    """Every sample within half an ulp of the exact residue (correctly rounded), but next to +-pi,
    where a result -float(pi) is written float(pi) (the documented convention): there within one ulp."""
    xs = _samples(rng)
    w = redkin.wrap(xs)
    assert w.shape == xs.shape and w.dtype == np.float64
    assert np.all((w > -math.pi) & (w <= math.pi))
    errs = np.array([ulp_error(float(a), float(b)) for a, b in zip(xs, w)])
    boundary = np.abs(np.abs(w) - math.pi) < 1e-15        # results -float(pi) are written float(pi): <= 1 ulp
    assert errs[~boundary].max() <= 0.5 + 1e-9, xs[~boundary][errs[~boundary].argmax()]
    assert errs[boundary].max(initial=0) <= 1.0 + 1e-9


def test_wrap_scalar_and_float_paths_agree(rng):
    xs = _samples(rng)[::7]
    w = redkin.wrap(xs)
    for a, b in zip(xs, w):
        assert float(redkin.wrap(float(a))) == b                       # 0-d path
        assert angles.wrap_float(float(a)) == pytest.approx(b, rel=0, abs=4.5e-16)
    assert isinstance(redkin.wrap(1.0), np.floating)


def test_wrap_conventions():
    assert float(redkin.wrap(-math.pi)) == math.pi
    assert float(redkin.wrap(math.pi)) == math.pi
    out = redkin.wrap(np.array([np.inf, -np.inf, np.nan, 1.0]))          # not angles: NaN, no warning
    assert np.isnan(out[:3]).all() and out[3] == 1.0
    assert redkin.wrap(np.zeros((2, 0, 3))).shape == (2, 0, 3)
    assert redkin.wrap([[1e20, 1.0], [7.0, -7.0]]).shape == (2, 2)


def test_wrap_does_not_modify_its_input():
    a = np.array([1e20, 7.0, -7.0, np.nan])
    keep = a.copy()
    redkin.wrap(a)
    np.testing.assert_array_equal(a, keep)


@pytest.mark.parametrize("bad", [1j, [1.0, 2j], "1.0", ["1", 2], True, np.array([True]), None, b"1"])
def test_wrap_refuses_non_real(bad):
    with pytest.raises(TypeError):
        redkin.wrap(bad)


def test_input_type_error_is_also_a_value_error():
    with pytest.raises(ValueError):
        redkin.wrap("x")
    assert issubclass(InputTypeError, TypeError) and issubclass(InputTypeError, ValueError)


def test_angdiff_wraps_exactly():
    assert float(redkin.kinematics.inverse.wrap(1e20)) == float(reference(1e20))
    from redkin._numeric import angdiff
    assert float(angdiff(1e20, 0.0)) == float(reference(1e20))


def test_kernel_wrap_on_its_range(rng):
    """vmath.wrap (the kernel's, for |a| <= 2^20): within about one ulp of pi of the exact residue."""
    xs = np.concatenate([rng.uniform(-2 ** 20, 2 ** 20, 300), rng.uniform(-20, 20, 300)])
    for a in xs:
        w = vmath.wrap(float(a))
        d = abs(float(Decimal(w) - reference(float(a))))
        assert min(d, 2 * math.pi - d) <= 5e-16, a

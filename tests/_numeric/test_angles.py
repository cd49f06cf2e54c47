"""Angles (redkin._numeric.angles): wrap to (-pi, pi] and angdiff, against exact decimal arithmetic.

The reference computes a - k 2 pi with pi to 60 digits from the exact value of the float a,
then measures the error round the circle (an answer of +pi for -pi + tiny is the same angle).
"""
from __future__ import annotations

import math
from decimal import Decimal, getcontext

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from redkin._numeric import TAU, angdiff, wrap
from redkin._numeric.angles import TAU_LO

getcontext().prec = 60
PI_D = Decimal("3.14159265358979323846264338327950288419716939937510582097494459")
TAU_D = 2 * PI_D
#: |a| up to 7 turns: k 2 pi is then exact in floating point (float(2 pi) ends in three zero bits).
MODERATE = 7 * math.pi + 2.0


def exact_wrap(a: float) -> Decimal:
    """a - k 2 pi in (-pi, pi], exactly (60 digits)."""
    d = Decimal(float(a))
    k = ((d - PI_D) / TAU_D).to_integral_value(rounding="ROUND_CEILING")
    return d - k * TAU_D


def circular_error(w: float, r: Decimal) -> float:
    e = Decimal(float(w)) - r
    return float(min(abs(e), abs(e - TAU_D), abs(e + TAU_D)))


def test_constants():
    assert TAU == 2 * math.pi
    assert Decimal(TAU) + Decimal(TAU_LO) - TAU_D < Decimal("1e-31")      # the low part of 2 pi


def test_range_half_open():
    rng = np.random.default_rng(0)
    a = np.concatenate([rng.uniform(-1e4, 1e4, 20_000), np.arange(-50, 51) * math.pi,
                        np.nextafter(np.arange(-50, 51) * math.pi, np.inf), [-math.pi, math.pi, 0.0, -0.0, 5e-324]])
    w = wrap(a)
    assert np.all(w > -math.pi) and np.all(w <= math.pi)
    assert wrap(-math.pi) == math.pi and wrap(math.pi) == math.pi
    assert w.shape == a.shape and wrap(np.zeros((2, 3))).shape == (2, 3)
    assert wrap(np.float64(1.0)).shape == ()


def test_exact_for_moderate_inputs():
    """|a| <= 7 turns: correctly rounded (<= half an ulp of the answer) away from the cut at +-pi;
    within a few ulp of a from the cut the answer may be the other end (+pi for -pi + tiny), an
    error below two ulp of a (the resolution of the input itself)."""
    rng = np.random.default_rng(1)
    k = np.arange(-14, 15)
    a = np.concatenate([rng.uniform(-MODERATE, MODERATE, 20_000), k * math.pi, k * math.pi / 2,
                        np.nextafter(k * math.pi, np.inf), np.nextafter(k * math.pi, -np.inf)])
    a = a[np.abs(a) <= MODERATE]
    w = wrap(a)
    for x, v in zip(w.tolist(), a.tolist()):
        r = exact_wrap(v)
        err = circular_error(x, r)
        if abs(float(r)) < math.pi - 4 * math.ulp(v):
            assert err <= 0.5 * math.ulp(float(r)) + 1e-31, (v, x, float(r))
        else:
            assert err <= 2 * math.ulp(v), (v, x, float(r))


def test_identity_inside_the_range():
    rng = np.random.default_rng(3)
    a = np.concatenate([rng.uniform(-math.pi, math.pi, 100_000), [math.pi, np.nextafter(math.pi, 0), 0.0, -0.0,
                                                                    -3.0]])
    a = a[a > -math.pi]
    np.testing.assert_array_equal(wrap(a), a)


@given(a=st.floats(-MODERATE, MODERATE), b=st.floats(-MODERATE, MODERATE))
def test_angdiff_is_the_wrapped_difference(a, b):
    d = float(angdiff(a, b))
    assert -math.pi < d <= math.pi
    exact = Decimal(a) - Decimal(b)
    k = ((exact - PI_D) / TAU_D).to_integral_value(rounding="ROUND_CEILING")
    r = exact - k * TAU_D
    # one rounding in a - b (half an ulp of 2 * MODERATE), then wrap as above
    assert circular_error(d, r) <= 0.5 * math.ulp(2 * MODERATE) + math.ulp(math.pi)
    if abs(d) < math.pi - 1e-12:
        assert float(angdiff(b, a)) == -d                               # antisymmetric inside the cut


def test_angdiff_examples_and_broadcasting():
    assert float(angdiff(0.1, -0.1)) == pytest.approx(0.2, abs=1e-16)
    assert float(angdiff(3.0, -3.0)) == pytest.approx(6.0 - TAU, abs=1e-15)     # the short way round
    assert float(angdiff(-3.0, 3.0)) == pytest.approx(TAU - 6.0, abs=1e-15)
    assert float(angdiff(math.pi, 0.0)) == math.pi and float(angdiff(0.0, math.pi)) == math.pi   # never -pi
    out = angdiff(np.zeros((3, 1)), np.linspace(-1, 1, 4))
    assert out.shape == (3, 4)
    np.testing.assert_allclose(out, np.broadcast_to(-np.linspace(-1, 1, 4), (3, 4)), atol=1e-16)

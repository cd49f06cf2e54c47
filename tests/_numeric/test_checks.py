"""Input checks (redkin._numeric.checks): what they accept, and errors that name the argument
(the message wording is free; the name must be in it)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from redkin._numeric import as_float, as_joints, as_points, positive

NOT_NUMBERS = ["abc", None, [1.0, 2.0], {}, object()]
NOT_FINITE = [math.nan, math.inf, -math.inf, "nan", np.float32("inf")]


@pytest.mark.parametrize("v, expected", [(0.5, 0.5), (2, 2.0), (np.float32(0.25), 0.25),
                                         (np.array(3.0), 3.0), (-0.0, 0.0), (-1e308, -1e308)])
def test_as_float_accepts_finite_numbers(v, expected):
    got = as_float(v, "dt")
    assert type(got) is float and got == expected


@pytest.mark.parametrize("v", ["1.5", "0.1", b"1", 1j, True])
def test_strings_complex_and_bools_are_type_errors(v):
    """A number written as text is refused, not parsed (issue 8: a string eps was accepted)."""
    for fn in (as_float, positive):
        with pytest.raises(TypeError, match="dt"):
            fn(v, "dt")


@pytest.mark.parametrize("v", NOT_NUMBERS + NOT_FINITE)
def test_as_float_rejects_naming_the_argument(v):
    with pytest.raises(ValueError, match="eps_rate"):
        as_float(v, "eps_rate")


@pytest.mark.parametrize("v, expected", [(2, 2.0), (1e-300, 1e-300)])
def test_positive_accepts(v, expected):
    got = positive(v, "duration")
    assert type(got) is float and got == expected


@pytest.mark.parametrize("v", [0, 0.0, -0.0, -1e-300, -5] + NOT_NUMBERS + NOT_FINITE)
def test_positive_rejects_naming_the_argument(v):
    with pytest.raises(ValueError, match="duration"):
        positive(v, "duration")


@pytest.mark.parametrize("shape", [(3,), (5, 3), (2, 4, 3), (0, 3)])
def test_as_points_shapes(shape):
    p = np.arange(math.prod(shape), dtype=np.int64).reshape(shape)
    out = as_points(p)
    assert out.shape == shape and out.dtype == float
    np.testing.assert_array_equal(out, p)
    assert as_points(p.tolist() if shape != (0, 3) else p).shape == shape


@pytest.mark.parametrize("bad", [0.5, [0.1, 0.2], np.zeros((3, 2)), np.zeros((2, 3, 4))])
def test_as_points_bad_shape_names_argument_and_shape(bad):
    with pytest.raises(ValueError, match="points"):
        as_points(bad, "points")


@pytest.mark.parametrize("bad", [[np.nan, 0, 0], [[0, 0, 0], [0, np.inf, 0]], [0, 0, -np.inf]])
def test_as_points_not_finite(bad):
    with pytest.raises(ValueError, match=r"\bp\b.*(NaN|finite)"):
        as_points(bad)


@pytest.mark.parametrize("n, shape", [(4, (4,)), (4, (7, 4)), (6, (2, 3, 6)), (1, (1,))])
def test_as_joints_shapes(n, shape):
    out = as_joints(np.ones(shape, dtype=np.float32), n)
    assert out.shape == shape and out.dtype == float


@pytest.mark.parametrize("bad", [0.0, [0.1, 0.2, 0.3], np.zeros((4, 2)), np.zeros(5)])
def test_as_joints_bad_shape(bad):
    with pytest.raises(ValueError, match="q0"):
        as_joints(bad, name="q0")


def test_as_joints_not_finite_and_input_untouched():
    q = np.array([[0.0, 1.0, 2.0, 3.0], [0.0, np.nan, 0.0, 0.0]])
    saved = q.copy()
    with pytest.raises(ValueError, match=r"\bq\b.*(NaN|finite)"):
        as_joints(q)
    np.testing.assert_array_equal(q, saved)
    assert q.flags.writeable

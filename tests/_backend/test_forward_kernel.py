"""The forward kernel (redkin/_backend/forward.py) against its NumPy twin (the array code of kinematics/forward.py),
on arms of 2 to 7 links with and without offsets and base transforms; one configuration and a batch give the same
numbers bit for bit (one path); every input layout runs the kernel's one signature or the checked path.

The kernel and the twin are each checked against the D-H transform product and finite differences in
tests/kinematics (test_forward.py, test_offsets.py, test_reference.py): here, that they agree."""
import numpy as np
import pytest

from redkin import _backend as B
from redkin._backend import forward as F
from redkin.kinematics import forward as K
from redkin.models import ArmModel
from offset_arms import ARMS as OFFSET_ARMS

pytestmark = pytest.mark.skipif(not B.COMPILED, reason="the compiled kernels (Numba) are not in use")

ARMS = {"paper": ArmModel(0.30, (0.30, 0.30, 0.20)), "two links": ArmModel(0.2, (0.4, 0.3)),
        "five links": ArmModel(0.3, (0.3, 0.25, 0.2, 0.15, 0.1)),
        "seven links, offsets": ArmModel(0.3, (0.2,) * 7, radial_offset=0.02, lateral_offset=-0.03,
                                         base_transform=OFFSET_ARMS["T only"].base_transform),
        **{f"offsets {k}": a for k, a in OFFSET_ARMS.items()}}
CALLS = {"position": (K.position, K._position_numpy), "fk": (K.fk, K._fk_numpy),
         "jacobian": (K.jacobian, K._jacobian_numpy)}


@pytest.mark.parametrize("what", CALLS)
@pytest.mark.parametrize("name", sorted(ARMS))
def test_kernel_equals_the_numpy_twin_and_one_configuration_equals_the_batch(name, what):
    arm = ARMS[name]
    fn, twin = CALLS[what]
    rng = np.random.default_rng(5)
    q = rng.uniform(-4, 4, (300, arm.n_links + 1))
    q[:20] = np.round(q[:20])                                   # exact angles: zeros, sign of zero, aligned links
    q[20, :] = 0.0
    got = fn(arm, q)
    np.testing.assert_allclose(got, twin(arm, q), rtol=0, atol=1e-15)
    for i in range(0, 300, 7):
        assert np.array_equal(fn(arm, q[i]), got[i])             # one configuration: the same numbers
        assert np.array_equal(fn(arm, q[i].tolist()), got[i])
    assert np.array_equal(fn(arm, q.reshape(3, 100, -1)), got.reshape((3, 100) + got.shape[1:]))
    assert fn(arm, q[:0]).shape == (0,) + got.shape[1:]


@pytest.mark.parametrize("what", CALLS)
def test_every_layout_and_dtype_gives_the_contiguous_answer_with_one_signature(what):
    arm = ARMS["offsets a<0, d, T, limits"]
    fn, _ = CALLS[what]
    q = np.random.default_rng(6).uniform(-2, 2, (6, 4))
    ref = fn(arm, q)
    ro = q.copy()
    ro.setflags(write=False)
    wide = np.zeros((6, 8))
    wide[:, ::2] = q
    for v in (ro, wide[:, ::2], np.asfortranarray(q)):
        assert np.array_equal(fn(arm, v), ref)
        assert np.array_equal(fn(arm, v[2]), ref[2])
    assert np.array_equal(fn(arm, q[2].astype(np.float32)), fn(arm, q[2].astype(np.float32).astype(float)))
    assert np.array_equal(fn(arm, [1, 0, -1, 2]), fn(arm, np.array([1.0, 0.0, -1.0, 2.0])))
    assert np.array_equal(fn(arm, tuple(q[3])), ref[3])
    assert len(F.forward.signatures) == 1


@pytest.mark.parametrize("what", CALLS)
def test_large_angles_are_reduced_and_nan_and_bools_refused(what):
    arm = ARMS["offsets d"]
    fn, _ = CALLS[what]
    q = np.array([0.3, -0.7, 1.1, 0.4])
    big = q + 2 * np.pi * 2.0 ** 40                           # beyond 2^20 rad: reduced exactly (redkin.wrap)
    np.testing.assert_allclose(fn(arm, big), fn(arm, K.wrap(big)), rtol=0, atol=0)
    np.testing.assert_allclose(fn(arm, np.stack([q, big])), fn(arm, np.stack([q, K.wrap(big)])), rtol=0, atol=0)
    assert np.isfinite(fn(arm, np.full(4, 1e308))).all()
    for bad in (np.array([0.0, np.nan, 0.0, 0.0]), np.array([[0.0] * 4, [np.inf, 0, 0, 0]])):
        with pytest.raises(ValueError, match="NaN or infinity"):
            fn(arm, bad)
    for bad in (np.array([True, False, True, True]), np.zeros(4, complex), ["a", 0, 0, 0]):
        with pytest.raises(TypeError):
            fn(arm, bad)
    q_before = q.copy()
    fn(arm, q)
    assert np.array_equal(q, q_before)


class _ArrayLike:
    """Not an ndarray, but with an array's ``ndim`` and ``dtype`` (as a pandas Series has): the entry point refuses it."""

    def __init__(self, a):
        self.a, self.ndim, self.dtype = a, a.ndim, a.dtype

    def __array__(self, dtype=None, copy=None):
        return self.a


@pytest.mark.parametrize("what", CALLS)
def test_one_configuration_through_the_entry_point_only_where_it_reads_it_right(what):
    """One configuration runs the kernel's entry point (no dispatcher: _backend/entry.py) after two attribute
    checks; every array the entry point would misread takes the checked path and gives the contiguous float64
    answer: int64 (the same item size as float64), reversed and every-other strides, byte-swapped float64, an
    ndarray subclass, a non-array with ndim and dtype; a wrong size raises. The result is a new array each call."""
    arm = ARMS["offsets a<0, d, T, limits"]
    fn, twin = CALLS[what]
    q = np.array([0.3, -0.7, 1.1, 0.4])
    ref = fn(arm, q)
    np.testing.assert_allclose(ref, twin(arm, q), rtol=0, atol=1e-15)
    wide = np.zeros(8)
    wide[::2] = q
    qi = np.array([1, 0, -1, 2])
    assert np.array_equal(fn(arm, qi), fn(arm, qi.astype(float)))
    for v in (q[::-1].copy()[::-1], wide[::2], q.astype(">f8"), np.ma.masked_array(q), _ArrayLike(q), q.copy()):
        assert np.array_equal(fn(arm, v), ref)
    for bad in (q[:3], np.concatenate([q, q]), np.zeros(0)):
        with pytest.raises(ValueError, match="shape"):
            fn(arm, bad)
    a, b = fn(arm, q), fn(arm, q)
    assert a is not b and not np.shares_memory(a, b) and a.flags.writeable and a.flags.owndata
    a[...] = 7.0
    assert np.array_equal(fn(arm, q), ref)

"""IKSolution indexes and explains itself (issue 9): a branch by index or (base, elbow), iteration, len,
valid(), best(key=...) / best(near=...), best_index for batches, reasons()."""
from __future__ import annotations

import math

import numpy as np
import pytest

import redkin
from redkin.kinematics import BRANCHES, IKSolution, ik, ik_all

P = [0.45, 0.0, 0.35]


def test_indexing_by_index_and_by_branch_gives_the_one_branch_solution():
    arm = redkin.powercube("lwa")
    sols = ik_all(arm, P, -1.0)
    assert len(sols) == 4 and [s.branch for s in sols] == list(BRANCHES)
    for k, b in enumerate(BRANCHES):
        one = ik(arm, P, -1.0, base=b[0], elbow=b[1])
        for key in (k, b, k - 4):
            s = sols[key]
            assert isinstance(s, IKSolution) and s.branches == (b,) and s.branch == b
            np.testing.assert_array_equal(s.q, one.q)
            assert s.ok == one.ok and s.status == one.status
    assert sols[(+1, -1)].reasons().item() == "ok" and sols[0].reasons().item() == "q4 outside its limits"


def test_a_one_branch_solution_indexes_itself():
    s = ik(redkin.powercube(), P, -1.0, base=-1, elbow=1)
    assert len(s) == 1 and s[0] is s and s[(-1, 1)] is s and s.branch == (-1, 1)
    with pytest.raises(KeyError, match="not in this solution"):
        s[(1, 1)]


@pytest.mark.parametrize("key, err", [(4, IndexError), (-5, IndexError), ((0, 1), KeyError), ("a", KeyError),
                                      ((1, 2), KeyError)])
def test_bad_keys(key, err):
    with pytest.raises(err):
        ik_all(redkin.powercube(), P, -1.0)[key]


def test_branch_of_a_four_branch_solution_asks_to_index():
    with pytest.raises(ValueError, match="index it"):
        ik_all(redkin.powercube(), P, -1.0).branch


def test_valid_lists_the_valid_branches():
    assert [s.branch for s in ik_all(redkin.powercube("lwa"), P, -1.0).valid()] == [(1, -1)]
    assert len(ik_all(redkin.powercube(), P, -1.0).valid()) == 4
    assert ik_all(redkin.powercube(), [2.0, 0, 0], -1.0).valid() == []


def test_best_by_key_and_by_distance_against_a_hand_loop():
    arm = redkin.powercube()
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = rng.uniform(-math.pi, math.pi, 4)
        p, e = arm.position(q), q[1:].sum()
        sols = ik_all(arm, p, e)
        M = [float(arm.manipulability(s.q)) if s.ok else -np.inf for s in sols]
        assert sols.best(key=arm.manipulability).branch == BRANCHES[int(np.argmax(M))]
        seed = rng.uniform(-math.pi, math.pi, 4)
        w = rng.uniform(0.1, 2.0, 4)
        d = [float(np.sum(w * ((s.q - seed + math.pi) % (2 * math.pi) - math.pi) ** 2)) if s.ok else np.inf
             for s in sols]
        assert sols.best(near=seed, weights=w).branch == BRANCHES[int(np.argmin(d))]
        assert sols.best(near=q).branch == redkin.redundancy.branch_of(arm, q) or \
            min(d) < 1e-9 or abs(math.sin(q[2])) < 1e-6


def test_best_is_none_without_a_valid_branch_and_refuses_batches():
    arm = redkin.powercube()
    assert ik_all(arm, [2.0, 0, 0], -1.0).best(key=arm.manipulability) is None
    batch = ik_all(arm, [P, [2.0, 0, 0], [0.3, 0.1, 0.5]], -1.0)
    with pytest.raises(ValueError, match="best_index"):
        batch.best(key=arm.manipulability)
    idx = batch.best_index(key=arm.manipulability)
    assert idx.shape == (3,) and idx[1] == -1
    for i, p in ((0, P), (2, [0.3, 0.1, 0.5])):
        assert BRANCHES[idx[i]] == ik_all(arm, p, -1.0).best(key=arm.manipulability).branch


def test_best_needs_one_criterion_and_a_key_of_the_right_shape():
    arm = redkin.powercube()
    sols = ik_all(arm, P, -1.0)
    with pytest.raises(ValueError, match="not both"):
        sols.best()
    with pytest.raises(ValueError, match="not both"):
        sols.best(key=arm.manipulability, near=[0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"q\[\.\.\., j\]"):
        sols.best(key=lambda q: float(q[0, 0]))             # one value, not one per branch
    with pytest.raises(ValueError, match="weights"):
        sols.best(near=[0, 0, 0, 0], weights=[1, 1])

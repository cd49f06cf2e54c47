"""The IK of the loaded 3-link arms in the URDF's own FK (issue 20): every valid branch of ``arm.ik_all`` lies within
the limits and ``arm.to_robot(q)`` drives yourdfpy's FK of the file back onto the target (<= 1e-9 m, plus the
arm's model_error with tol=), and every target from a configuration within the limits has a valid branch.

200 deterministic targets per arm here; 10^4 per arm through Pinocchio in benchmarks/bench_urdf_real.py.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from .oracles import ARMS, yourdfpy_fk
from .test_structure import load

THREE_LINK = [a for a in ARMS if load(*a).n_links == 3]


@pytest.mark.parametrize("f,tip,lock,tol", THREE_LINK, ids=lambda v: v.name if isinstance(v, Path) else None)
def test_every_valid_branch_reaches_the_target_in_the_urdf_fk(f, tip, lock, tol):
    arm = load(f, tip, lock, tol)
    rng = np.random.default_rng(20)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (200, 4))
    p = yourdfpy_fk(f, arm, q, tip)
    sol = arm.ik_all(p, eps=q[:, 1:].sum(1))
    assert sol.ok.any(1).all()
    for b in range(4):
        ok = sol.ok[:, b]
        if ok.any():
            qb = sol.q[ok, b]
            assert np.all((qb >= arm.limits[:, 0]) & (qb <= arm.limits[:, 1]))
            err = np.linalg.norm(yourdfpy_fk(f, arm, qb, tip) - p[ok], axis=1).max()
            assert err <= 1e-9 + arm.model_error, (b, err)

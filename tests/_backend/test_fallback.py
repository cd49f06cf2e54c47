"""The whole package without Numba (REDKIN_NO_NUMBA=1): the one switch selects the NumPy twins,
and they give this process's answers (the compiled kernels' when Numba is in use)."""
import os
import subprocess
import sys

import numpy as np

import redkin
from redkin._backend import COMPILED
from conftest import angdiff, ik_edge_inputs

SCRIPT = r"""
import sys, numpy as np, redkin
import redkin._backend as B, redkin._backend.ik as K, redkin._backend.candidates as C
assert B.NUMBA is None and not B.COMPILED
assert K.ik_serial is None and C._cand_serial is None and C._arc_compiled is None
d = np.load(sys.argv[1])
arm = redkin.powercube("lwa")
edge = arm.ik_all(d["P"], d["E"], q1_hint=d["H1"], q2_hint=d["H2"])
rand = arm.ik_all(d["Pr"], d["Er"])
sets = [rr.sets for rr in redkin.redundant_ranges(arm, d["Pr"][:50])]
np.savez(sys.argv[1], q=edge.q, status=edge.status, qr=rand.q, statusr=rand.status,
         measure=redkin.redundancy_map(arm, d["Pr"][:50]), n_intervals=[[len(x) for x in s] for s in sets])
"""


def agree(arm, a, b):
    """Same statuses and NaNs; same end points to 1e-12 m; same angles to 1e-7 rad (stretched or
    folded arms turn one ulp of cos q3 into ~1e-8 rad, see tests/_backend/test_ik.py)."""
    (qa, sa), (qb, sb) = a, b
    np.testing.assert_array_equal(sa, sb)
    np.testing.assert_array_equal(np.isnan(qa), np.isnan(qb))
    ok = ~np.isnan(qa[..., 0])
    assert np.abs(angdiff(qa[ok], qb[ok])).max(initial=0) <= 1e-7
    np.testing.assert_allclose(arm.position(qa[ok]), arm.position(qb[ok]), rtol=0, atol=1e-12)


def test_no_numba_env_var_selects_numpy_and_agrees(tmp_path):
    rng = np.random.default_rng(7)
    arm = redkin.powercube("lwa")
    P, E, H1, H2 = ik_edge_inputs()
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (500, 4))
    Pr = arm.position(q)
    Er = q[:, 1:].sum(1) + rng.normal(size=500) * 0.2
    path = tmp_path / "io.npz"
    np.savez(path, P=P, E=E, H1=H1, H2=H2, Pr=Pr, Er=Er)
    env = {**os.environ, "REDKIN_NO_NUMBA": "1"}
    subprocess.run([sys.executable, "-c", SCRIPT, str(path)], check=True, env=env, timeout=300)
    slow = np.load(path)

    edge = arm.ik_all(P, E, q1_hint=H1, q2_hint=H2)
    rand = arm.ik_all(Pr, Er)
    assert rand.ok.sum() > 500                          # the comparison is not over NaNs only
    if COMPILED:
        agree(arm, (edge.q, edge.status), (slow["q"], slow["status"]))
        agree(arm, (rand.q, rand.status), (slow["qr"], slow["statusr"]))
    else:                                               # this process runs the twins too: identical
        np.testing.assert_array_equal(slow["q"], edge.q)
        np.testing.assert_array_equal(slow["qr"], rand.q)
    sets = [rr.sets for rr in redkin.redundant_ranges(arm, Pr[:50])]
    np.testing.assert_array_equal(slow["n_intervals"], [[len(x) for x in s] for s in sets])
    np.testing.assert_allclose(slow["measure"], redkin.redundancy_map(arm, Pr[:50]), rtol=0, atol=1e-9)
    assert redkin.redundancy_map(arm, Pr[:50]).sum() > 10

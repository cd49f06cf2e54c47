"""The whole package without Numba (REDKIN_NO_NUMBA=1): same answers as the compiled kernels."""
import json
import os
import subprocess
import sys

import numpy as np

import redkin
from redkin._backend import ik as _kernels

SCRIPT = r"""
import json, numpy as np, redkin
from redkin._backend import ik as _kernels
rng = np.random.default_rng(7)
arm = redkin.powercube("lwa")
q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (500, 4))
p = arm.position(q)
sols = arm.ik_all(p, q[:, 1:].sum(1) + rng.normal(size=500) * 0.2)
rr = [arm.redundant_range(x).measure().tolist() for x in p[:50]]
print(json.dumps({"numba": _kernels.ik_serial is not None, "q": np.nan_to_num(sols.q, nan=99).tolist(),
                  "status": sols.status.tolist(), "measure": rr}))
"""


def run(no_numba):
    env = dict(os.environ)
    env.pop("REDKIN_NO_NUMBA", None)
    if no_numba:
        env["REDKIN_NO_NUMBA"] = "1"
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def test_numpy_fallback_matches_numba():
    fast, slow = run(False), run(True)
    assert fast["numba"] == (_kernels.ik_serial is not None)
    assert slow["numba"] is False
    assert fast["status"] == slow["status"]
    np.testing.assert_allclose(fast["q"], slow["q"], atol=1e-9)
    np.testing.assert_allclose(fast["measure"], slow["measure"], atol=1e-9)
    assert redkin.__version__

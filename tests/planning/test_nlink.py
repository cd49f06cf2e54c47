"""track for n-link arms (planning/nlink.py): valid, reaches the path, phi continuous within its rate bound,
and the optimising policies beat holding the first sample's phi."""
import numpy as np
import pytest

import redkin
from redkin.planning import paths

ARM4 = redkin.YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15), [(-3.1415, 3.1415)] + [(-1.97, 1.97)] * 4)


@pytest.mark.parametrize("policy", ["manipulability", "limits"])
def test_track_n_links(policy):
    tr = ARM4.track(paths.eq43(), dt=0.02, policy=policy, phi_rate=1.0)
    assert tr.ok.all() and tr.q.shape == (len(tr.t), 5)
    np.testing.assert_allclose(ARM4.position(tr.q), tr.p, atol=1e-12)
    assert tr.max_phi_rate() <= 1.0 + 1e-9
    held = ARM4.track(paths.eq43(), dt=0.02, policy="constant", phi=tr.phi[0])
    if held.ok.all():
        assert tr.objective.mean() >= held.objective.mean()
    if policy == "manipulability":
        np.testing.assert_allclose(tr.objective, ARM4.manipulability(tr.q))


def test_track_n_errors():
    with pytest.raises(ValueError, match="policy for an arm of 4 links must be one of"):
        ARM4.track(paths.eq43(), dt=0.02, policy="mid-range")
    with pytest.raises(ValueError, match="needs phi="):
        ARM4.track(paths.eq43(), dt=0.02, policy="constant")

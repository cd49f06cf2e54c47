"""Fixtures of the hardware tests; the shared cases are in cases.py."""
import pytest

from hardware.cases import eq43_lwa


@pytest.fixture(scope="session")
def traj():
    tr = eq43_lwa()
    assert tr.valid.all()
    return tr

"""Fixtures of the report tests: one small report, built once per session and parsed."""
from __future__ import annotations

import functools

import pytest

import redkin
from redkin.report import build_report
from redkin.report.kinematics import kinematics_section
from redkin.report.redundancy import redundancy_section
from redkin.report.trajectory import trajectory_section
from report.page import parse_page

#: The report's sections at small sizes, so the suite stays fast (the numbers are checked, not the timing).
SMALL = [functools.partial(kinematics_section, n=2000, n_jacobian=50),
         functools.partial(redundancy_section, samples=3600, repeats=2, map_n=24),
         functools.partial(trajectory_section, dt=0.05, frames=3)]


@pytest.hookimpl(tryfirst=True)        # before pytest-xdist reads the groups (its loadgroup node ids)
def pytest_collection_modifyitems(items):
    """The tests of :func:`small_report` in one xdist group: under ``pytest -n 2 --dist loadgroup`` one worker
    builds the report (the costliest fixture of the suite); spread over both workers, each built it."""
    for item in items:
        if "small_report" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.xdist_group("report"))


@pytest.fixture(scope="session")
def small_report(tmp_path_factory):
    """``(out, page)``: the report of the paper arm with :data:`SMALL` sections, built once per test session."""
    out = tmp_path_factory.mktemp("report")
    path = build_report(redkin.powercube(), out, sections=SMALL, quiet=True)
    return out, parse_page(path.read_text(encoding="utf-8"))

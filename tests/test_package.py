"""The package as users get it: the sdist and wheel that ``python -m build`` makes from this tree.

Built once per run (``--no-isolation``: the venv's setuptools, no download); the checks read the archives,
not the source tree, so a file missing from the package data or a version given twice fails here.
"""
from __future__ import annotations

import email
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

import redkin

ROOT = Path(__file__).resolve().parents[1]
pytest.importorskip("build")
#: One xdist worker builds the package (the module fixture): setuptools writes its release tree
#: (redkin-0.1.0/) and src/redkin.egg-info in the checkout, so two builds at once break each other.
pytestmark = pytest.mark.xdist_group("package")


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    r = subprocess.run([sys.executable, "-m", "build", "--sdist", "--wheel", "--no-isolation", "--outdir", str(out),
                        str(ROOT)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    (whl,) = out.glob("redkin-*.whl")
    (sdist,) = out.glob("redkin-*.tar.gz")
    return whl, sdist


def test_wheel_holds_the_package_data_and_the_licence(dist):
    names = set(zipfile.ZipFile(dist[0]).namelist())
    shipped = {p.relative_to(ROOT / "src").as_posix() for p in (ROOT / "src/redkin/models/data").iterdir()}
    assert shipped and shipped <= names, shipped - names                     # every shipped URDF/MJCF
    assert "redkin/py.typed" in names
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    modules = {p.relative_to(ROOT / "src").as_posix() for p in (ROOT / "src/redkin").rglob("*.py")}
    assert modules <= names, sorted(modules - names)[:5]


def test_wheel_metadata_single_sourced_version_extras_and_entry_point(dist):
    zf = zipfile.ZipFile(dist[0])
    meta_name = next(n for n in zf.namelist() if n.endswith(".dist-info/METADATA"))
    meta = email.message_from_bytes(zf.read(meta_name))
    assert meta["Version"] == redkin.__version__
    assert meta["License-Expression"] == "MIT"
    extras = set(meta.get_all("Provides-Extra"))
    assert {"all", "fast", "sim", "hardware", "urdf", "viewer", "study", "motion"} <= extras
    all_reqs = [r for r in meta.get_all("Requires-Dist") if 'extra == "all"' in r]
    for extra in ("fast", "sim", "hardware", "urdf", "viewer", "study", "motion"):
        assert any(f"redkin[" in r and extra in r for r in all_reqs), (extra, all_reqs)
    ep = zf.read(next(n for n in zf.namelist() if n.endswith(".dist-info/entry_points.txt"))).decode()
    assert "redkin = redkin.cli:entry" in ep


def test_sdist_holds_licence_changelog_citation(dist):
    names = {n.split("/", 1)[1] for n in tarfile.open(dist[1]).getnames() if "/" in n}
    assert {"LICENSE", "CHANGELOG.md", "CITATION.cff", "README.md", "pyproject.toml", "src/redkin/py.typed"} <= names


def test_version_option_prints_the_package_version():
    r = subprocess.run([sys.executable, "-m", "redkin", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and redkin.__version__ in r.stdout, r.stdout + r.stderr


def test_citation_cites_the_paper_and_the_changelog_has_this_version():
    yaml = pytest.importorskip("yaml")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert cff["version"] == redkin.__version__ and cff["license"] == "MIT"
    assert cff["preferred-citation"]["doi"] == "10.3390/math10040574"
    log = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert f"## [{redkin.__version__}]" in log and "## [Unreleased]" in log

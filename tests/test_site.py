"""The documentation site (mkdocs.yml, ``make docs``): built strict (any warning fails), offline, complete, and
used in a real browser: the search box finds ``redundant_range`` and leads to its API entry.

The suite builds ``mkdocs-quick.yml`` (the same site with a one-section gallery, to keep the run short);
``make docs`` builds the whole gallery.
"""
from __future__ import annotations

import contextlib
import functools
import http.server
import importlib
import inspect
import re
import subprocess
import sys
import threading
from pathlib import Path

import pytest

pytestmark = pytest.mark.xdist_group("browser")   # with the viewer's browser tests, under --dist loadgroup
pytest.importorskip("mkdocs")
pytest.importorskip("mkdocstrings")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "viz"))
import browser as B  # noqa: E402  (tests/viz/browser.py: the system Chromium and its flags)

#: The modules whose ``__all__`` the API reference documents (docs/api/*.md).
API_MODULES = ["redkin.arm", "redkin.kinematics", "redkin.redundancy", "redkin.planning", "redkin.planning.paths",
               "redkin.obstacles", "redkin.dynamics", "redkin.models", "redkin.models.urdf", "redkin.models.inertia",
               "redkin.sim", "redkin.hardware", "redkin.analysis"]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "-q", "-f", str(ROOT / "mkdocs-quick.yml"),
                        "-d", str(out)], capture_output=True, text=True, cwd=ROOT,
                       env={**__import__("os").environ, "NO_MKDOCS_2_WARNING": "1"})
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]        # strict: a warning is a failure
    return out


def test_site_builds_strict_and_needs_no_network(site):
    pages = list(site.rglob("*.html"))
    assert len(pages) > 20
    remote = re.compile(r'<(?:script|link|img)[^>]+(?:src|href)="(?:https?:)?//', re.I)
    for page in pages:
        assert not remote.search(page.read_text(encoding="utf-8")), page     # no CDN scripts, fonts or images


def test_every_public_name_is_in_the_api_reference(site):
    text = "".join(p.read_text(encoding="utf-8") for p in (site / "api").glob("*.html"))
    for modname in API_MODULES:
        mod = importlib.import_module(modname)
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.ismodule(obj):
                continue
            assert f">{name}<" in text or f"`{name}`" in text or f"<code>{name}</code>" in text, f"{modname}.{name}"


def test_gallery_shows_the_report_figures(site):
    gallery = (site / "gallery.html").read_text(encoding="utf-8")
    images = re.findall(r'<img [^>]*src="(gallery/[^"]+)"', gallery)
    assert images and all((site / img).stat().st_size > 1000 for img in images)


@contextlib.contextmanager
def _serve(folder):
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(folder))
    handler.log_message = lambda *a: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


@pytest.mark.skipif(B.chromium_path() is None, reason="no Chromium at /usr/bin/chromium (.ci/run installs it)")
def test_search_finds_redundant_range_and_its_api_entry(site, tmp_path):
    sync = pytest.importorskip("playwright.sync_api")
    with _serve(site) as url, sync.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=B.chromium_path(), args=B.CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.goto(f"{url}/index.html")
            page.screenshot(path=str(tmp_path / "home.png"))
            page.locator("label.md-search__icon, .md-search__input").first.click()
            # Material builds the search index in a worker and answers key events: wait until the
            # result meta leaves "Initializing search", then type (a bare fill() sends no keyup and
            # is answered only if the worker happens to become ready after it). The waits are long
            # because a loaded 2-core machine takes tens of seconds here.
            meta = page.locator(".md-search-result__meta")
            page.wait_for_function(
                "el => el && el.textContent && !/initializ/i.test(el.textContent)",
                arg=meta.element_handle(timeout=60_000), timeout=120_000)
            page.locator("input.md-search__input").press_sequentially("redundant_range")
            hit = page.locator(".md-search-result__item a", has_text="redundant_range").first
            hit.wait_for(timeout=60_000)
            hit.click()
            page.wait_for_url(re.compile(r"api/redundancy\.html"), timeout=60_000)
            entry = page.locator('[id="redkin.redundancy.redundant_range"]')
            entry.wait_for(timeout=60_000)
            section = entry.locator("xpath=following-sibling::div[contains(@class, 'doc-contents')][1]")
            signature = page.locator(".doc-signature", has_text="redundant_range(").first
            assert "arm" in signature.inner_text()
            code = section.locator("pre code", has_text=">>>").first               # the example, as code
            assert "redundant_range" in code.inner_text()
            entry.scroll_into_view_if_needed()
            page.screenshot(path=str(tmp_path / "api.png"))
        finally:
            browser.close()

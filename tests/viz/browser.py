"""Drive ``redkin view`` in a real headless Chromium (Debian's /usr/bin/chromium through Playwright's Python API).

Shared by tests/viz/test_viewer_browser.py and the README screenshots:

    PYTHONPATH=src .venv/bin/python tests/viz/browser.py docs/img

writes docs/img/viewer.png (the explorer), docs/img/viewer_scene.png (with the obstacles of
docs/examples/viewer_scene.json, eps in a collision) and docs/img/viewer_traj.png (playback of eq43)
(``make screenshots``). Playwright's own browser download is not used: ``executable_path``
points at the system Chromium.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run"]


def chromium_path():
    """The system Chromium, or None."""
    for p in ("/usr/bin/chromium", "/usr/bin/chromium-browser", shutil.which("chromium") or ""):
        if p and os.path.exists(p):
            return p
    return None


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _sigint_as_a_terminal_gives_it():
    """In the child: SIGINT unblocked and at its default disposition, as a shell starts a command. An ignored or
    blocked SIGINT is inherited across exec, so a test process that left one so (the suite's earlier tests)
    would make the viewer deaf to Ctrl-C (seen in full-suite runs: the viewer killed after 60 s, exit -9)."""
    signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT])
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@contextlib.contextmanager
def viewer_process(*args, port=None, timeout=30.0):
    """``python -m redkin view --port <free> ARGS`` in a subprocess; yields (url, process); stops it (SIGINT)."""
    port = port or free_port()
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "redkin", "view", "--port", str(port), *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            preexec_fn=_sigint_as_a_terminal_gives_it)
    try:
        seen = []
        for _ in range(5):                          # a loaded arm's line (--urdf) comes first, then the URL
            line = proc.stdout.readline()           # "redkin view: http://127.0.0.1:PORT (Ctrl-C stops)"
            seen.append(line)
            if "http://" in line or not line:
                break
        if "http://" not in line:
            proc.kill()
            raise RuntimeError(f"redkin view did not start: {seen!r} {proc.stderr.read()!r}")
        url = next(w for w in line.split() if w.startswith("http://"))
        yield url, proc
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=60)      # a viewer in a Numba compile at load 15+ took over 10 s
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for f in (proc.stdout, proc.stderr):
            f.close()


@contextlib.contextmanager
def browser_page(width=1200, height=800):
    """A Playwright page in the system Chromium, offline: every request not to 127.0.0.1 is blocked and recorded.

    Yields ``(page, external)``: ``external`` lists the blocked URLs (the viewer must need none).
    """
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": width, "height": height})
            external = []

            def route(r):
                u = r.request.url
                if u.startswith(("http://127.0.0.1", "ws://127.0.0.1", "data:", "blob:")):
                    r.continue_()
                else:
                    external.append(u)
                    r.abort()
            page.route("**/*", route)
            yield page, external
        finally:
            browser.close()


def read_state(page, timeout=30.0):
    """The page's state JSON (``<pre id="redkin-state">``), once the server has sent it."""
    loc = page.locator("#redkin-state")
    loc.wait_for(state="attached", timeout=timeout * 1000)
    end = time.monotonic() + timeout
    while True:
        text = loc.text_content() or ""
        if text.strip() not in ("", "{}"):
            return json.loads(text)
        if time.monotonic() > end:
            raise TimeoutError("no state from the server")
        time.sleep(0.05)


def wait_state_change(page, old, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        s = read_state(page)
        if s != old:
            return s
        time.sleep(0.05)
    raise TimeoutError("the server's state did not change")


def click_and_wait(page, click, old, tries=3, timeout=10.0):
    """Do ``click()`` and wait for the server's state to differ from ``old``; click again (up to ``tries``
    times) when nothing arrives within ``timeout`` s: just after the page loads, software-WebGL
    rendering can delay the panel's layout so that the first click lands before the control
    takes input (seen about once in four runs on a loaded 2-core machine)."""
    for k in range(tries):
        click()
        try:
            return wait_state_change(page, old, timeout=timeout)
        except TimeoutError:
            if k == tries - 1:
                raise


def eps_slider(page):
    """The eps slider's root element: the one whose id the label "ε (deg)" names (viser's Mantine slider)."""
    uid = page.locator("label", has_text="ε (deg)").first.get_attribute("for")
    return page.locator(f"[id='{uid}']")


def eps_thumb(page):
    """The eps slider's thumb (role=slider; aria-valuenow is the value the page shows, in degrees)."""
    return eps_slider(page).get_by_role("slider")


def drag_eps(page, fraction):
    """Click the eps slider's track at ``fraction`` (0 = -180 deg, 1 = 180 deg) with the mouse."""
    box = eps_slider(page).locator(".mantine-Slider-track").bounding_box()
    page.mouse.click(box["x"] + fraction * box["width"], box["y"] + box["height"] / 2)


def type_target_x(page, x):
    """Type ``x`` (m) into the target's first field (viser's vector input: the label's id is on its x field)."""
    uid = page.locator("label", has_text="p (m)").first.get_attribute("for")
    page.locator(f"input[id='{uid}']").fill(str(x))


def wait_rendered(page, timeout=10.0):
    """Wait until the 3-D canvas exists and has drawn a few frames."""
    page.locator("canvas").first.wait_for(state="visible", timeout=timeout * 1000)
    page.wait_for_timeout(1200)


def dismiss_notifications(page):
    """Close viser's toasts (headless Chromium renders in software: "Software WebGL rendering detected")."""
    buttons = page.locator(".mantine-Notification-closeButton")
    for k in range(buttons.count()):
        buttons.nth(k).click()
    page.wait_for_timeout(300)


def screenshots(out):
    """Write viewer.png (the explorer, lwa limits, reach sphere on), viewer_scene.png (with a scene) and
    viewer_traj.png (eq43 playback) to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with viewer_process("--limits", "lwa") as (url, _), browser_page() as (page, _):
        page.goto(url)
        s = read_state(page)
        wait_rendered(page)
        click_and_wait(page, lambda: drag_eps(page, (-70 + 180) / 360), s)
        page.get_by_text("reach sphere", exact=True).click()
        dismiss_notifications(page)
        page.wait_for_timeout(800)
        page.screenshot(path=str(out / "viewer.png"))
    with viewer_process("--limits", "lwa", "--scene", str(ROOT / "docs" / "examples" / "viewer_scene.json")) \
            as (url, _), browser_page() as (page, _):
        page.goto(url)
        s = read_state(page)
        wait_rendered(page)
        click_and_wait(page, lambda: drag_eps(page, (-85 + 180) / 360), s)   # into the ball: link B-C red
        dismiss_notifications(page)
        page.wait_for_timeout(800)
        page.screenshot(path=str(out / "viewer_scene.png"))
    with viewer_process("--traj", "eq43") as (url, _), browser_page() as (page, _):
        page.goto(url)
        read_state(page)
        wait_rendered(page)
        page.get_by_role("button", name="play").click()
        end = time.monotonic() + 20
        while (read_state(page)["sample"] or 0) < 110 and time.monotonic() < end:   # ~1.1 s into eq. (43)
            page.wait_for_timeout(100)
        page.get_by_role("button", name="pause").click()
        dismiss_notifications(page)
        page.wait_for_timeout(500)
        page.screenshot(path=str(out / "viewer_traj.png"))
    return [out / "viewer.png", out / "viewer_scene.png", out / "viewer_traj.png"]


def screenshot_nlink(out):
    """Write viewer_nlink.png: the 5-link URDF arm (three phi sliders, their sampled tracks) to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    urdf = ROOT / "src" / "redkin" / "models" / "data" / "powercube_5link.urdf"
    with viewer_process("--urdf", str(urdf)) as (url, _), browser_page() as (page, _):
        page.goto(url)
        s = read_state(page)
        wait_rendered(page)
        click_and_wait(page, lambda: drag_slider(page, "φ4 (deg)", (-40 + 180) / 360), s)
        dismiss_notifications(page)
        page.wait_for_timeout(800)
        page.screenshot(path=str(out / "viewer_nlink.png"))
    return [out / "viewer_nlink.png"]


def labelled_slider(page, label):
    """The slider whose label reads ``label`` (e.g. "φ3 (deg)")."""
    uid = page.locator("label", has_text=label).first.get_attribute("for")
    return page.locator(f"[id='{uid}']")


def drag_slider(page, label, fraction):
    """Click the track of the slider labelled ``label`` at ``fraction`` (0 = its minimum, 1 = its maximum)."""
    box = labelled_slider(page, label).locator(".mantine-Slider-track").bounding_box()
    page.mouse.click(box["x"] + fraction * box["width"], box["y"] + box["height"] / 2)


if __name__ == "__main__":
    dest = sys.argv[1] if len(sys.argv) > 1 else ROOT / "docs" / "img"
    for f in screenshots(dest) + screenshot_nlink(dest):
        print(f"wrote {f}")

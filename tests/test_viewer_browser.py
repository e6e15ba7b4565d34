"""End to end in headless Chromium: a /viewer link opens viser with its selection, the time slider
poses the bodies, a screenshot shows the scene, a selection made inside the viewer reaches the page's
header and export links, and closed tabs leave nothing running.

A real viser server from ``start_viewer`` and a real uvicorn serving the viewer's routes, both on
loopback, over the in-memory source (the service's own wiring is checked in test_viewer_routes).
Software WebGL keeps a core busy, so pages are closed as soon as they have been checked.
"""

from __future__ import annotations

import socket
import threading

import numpy as np
import pytest
import uvicorn
from fastapi import FastAPI

from quadtune.viewer import MemoryViewerSource, Selection, export_playback, pose_at, start_viewer
from quadtune.viewer.routes import router
from quadtune.viewer.scene import ROOT, wind_text

from .conftest import STABLE_GAINS
from .support.browser import chromium_available
from .support.live_server import wait_until

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not chromium_available(), reason="Debian's chromium is not installed")]


def _canvas_pixels(frame, path) -> np.ndarray:
    """The viser canvas as an RGB array (a screenshot of the element, as composited by Chromium)."""
    from PIL import Image

    frame.locator("canvas").first.screenshot(path=str(path))
    return np.asarray(Image.open(path).convert("RGB"), dtype=float)


def _drawn(pixels: np.ndarray) -> bool:
    """Not a blank frame: varied colours, as a drawn scene has and a cleared canvas has not."""
    return bool(pixels.std() > 15.0 and len(np.unique(pixels.reshape(-1, 3), axis=0)) > 200)


def _canvas_if_drawn(frame, path, unlike: np.ndarray | None = None) -> tuple[np.ndarray] | None:
    """The canvas pixels (in a 1-tuple, so wait_until can test it) once the scene is drawn and, given
    ``unlike``, differs from that earlier frame; None until then."""
    pixels = _canvas_pixels(frame, path)
    if not _drawn(pixels):
        return None
    if unlike is not None and pixels.shape == unlike.shape and not np.any(pixels != unlike):
        return None
    return (pixels,)


@pytest.fixture(scope="module")
def stack():
    source = MemoryViewerSource()
    source.add_gains(1, STABLE_GAINS, scenarios=("circle",), label="stable", algorithm="fpa")
    source.add_gains(2, STABLE_GAINS * 1.3, scenarios=("circle",), label="stiffer", algorithm="pso")
    handle = start_viewer(source, host="127.0.0.1", port=0)
    app = FastAPI()
    app.include_router(router)
    app.state.viewer, app.state.viewer_source = handle, source
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    wait_until(lambda: server.started, 20, "uvicorn")
    try:
        yield handle, f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(10)
        handle.stop()


def test_link_opens_selection_slider_poses_and_tabs_clean_up(stack, browser, artifacts_dir, tmp_path):
    from PIL import Image

    handle, url = stack
    # small pages: software WebGL's cost per frame goes with its pixels, and each playwright action in
    # the frame waits for animation frames (at 1200 × 800 and 800 × 600 this test took ~41 s under load 4-5)
    page = browser.new_page(width=800, height=520)
    try:
        page.goto(f"{url}/viewer?jobs=1,2&scenario=circle&wind=1", timeout=30_000)
        session = wait_until(lambda: next(iter(handle.sessions.values()), None), 60, "the tab's viser session")
        assert session.selection == Selection((1, 2), "circle", True)
        frame = page.frame_locator("#viser")
        frame.locator("canvas").first.wait_for(timeout=60_000)
        frame.get_by_text("t = 0.00 s").wait_for(timeout=60_000)
        wait_until(lambda: session.scene is not None and f"{ROOT}/runs/1/wind" in session.scene.names, 30, "the scene")

        canvas_shot = tmp_path / "canvas.png"  # polled frames, not kept
        before = wait_until(lambda: _canvas_if_drawn(frame, canvas_shot), 60, "the scene drawn at t = 0")[0]

        # Move the time slider with the mouse, at about 60 % of its track.
        track = frame.locator(".mantine-Slider-root").first
        box = track.bounding_box()
        page.mouse.click(box["x"] + 0.6 * box["width"], box["y"] + box["height"] / 2)
        t = wait_until(lambda: (v := float(session._gui["time"].value)) > 5.0 and v, 30, "the slider to move")
        assert 10.0 < t < 25.0
        body = session.scene.nodes[f"{ROOT}/runs/0/body"]
        expected = pose_at(session.scene.runs[0].trajectory, t)
        wait_until(lambda: np.allclose(body.position, expected.position, atol=1e-9)
                   and np.allclose(body.wxyz, expected.wxyz, atol=1e-9), 10, "the body posed at the slider's time")
        frame.get_by_text(f"t = {t:.2f} s").first.wait_for(timeout=30_000)
        # the wind arrow's label (viser's LabelHandle; drawn in WebGL) says the force at this time
        force = wind_text(float(np.linalg.norm(session.scene.poses[0].wind_force)))
        assert session.scene.nodes[f"{ROOT}/runs/0/wind_label"].text == force
        # software WebGL draws the new poses a few frames later: wait until the canvas shows them
        wait_until(lambda: _canvas_if_drawn(frame, canvas_shot, unlike=before), 30, "the canvas redrawn at t")
        shot = artifacts_dir / "viewer.png"
        page.screenshot(path=str(shot))
        pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
        assert _drawn(pixels), "blank screenshot"

        # Play: this tab's clock runs in its own thread and advances the slider.
        frame.get_by_role("button", name="Play").click()
        wait_until(lambda: session.thread_alive and float(session._gui["time"].value) > t + 0.3, 20, "playback")

        # A second tab with another selection is independent; closing it removes only its session.
        other = browser.new_page(width=480, height=360)
        try:
            other.goto(f"{handle.url}/?websocket=ws://127.0.0.1:{handle.port}/select/2/circle/0", timeout=30_000)
            wait_until(lambda: len(handle.sessions) == 2, 60, "the second session")
            second = next(s for s in handle.sessions.values() if s is not session)
            assert second.selection == Selection((2,), "circle", False) and not second.playing
        finally:
            browser.close_page(other)
        wait_until(lambda: list(handle.sessions.values()) == [session], 20, "the second tab's session to end")
        assert session.thread_alive

        # Unticking job 2 inside the viewer: the page's header and export links follow (its 2-s poll).
        frame.get_by_label("#2 stiffer", exact=True).click()
        wait_until(lambda: session.selection.jobs == (1,), 20, "the viewer to drop job 2")
        page.wait_for_function("() => document.getElementById('sel').textContent.startsWith('jobs 1 ')", timeout=20_000)
        assert "jobs=1&" in page.get_attribute("#export-html", "href")
    finally:
        browser.close_page(page)
    wait_until(lambda: not handle.sessions, 20, "the first tab's session to end")
    wait_until(lambda: not session.thread_alive, 5, "the playback thread to stop")


def test_exported_page_plays_from_disk(stack, browser, tmp_path, artifacts_dir):
    """The offline export opens from a file:// URL (the embedded client opens no websocket) and
    plays on its own time bar."""
    from PIL import Image

    handle, _ = stack
    path = tmp_path / "playback.html"
    export_playback(handle.source, Selection((1, 2), "circle", True), fmt="html", path=path, fps=5)
    page = browser.new_page(width=800, height=520)
    try:
        page.goto(path.as_uri(), timeout=30_000)
        page.locator("canvas").first.wait_for(timeout=60_000)
        shot = artifacts_dir / "viewer-export.png"

        def drawn() -> bool:  # the embedded client fades the scene in: poll until it shows
            page.screenshot(path=str(shot))
            return _drawn(np.asarray(Image.open(shot).convert("RGB"), dtype=float))

        wait_until(drawn, 40, "the offline playback to draw (blank screenshot)")
        assert not browser.log(page).page_errors
    finally:
        browser.close_page(page)

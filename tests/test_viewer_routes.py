"""The viewer's HTTP side: the /viewer link page, /api/viewer/info, and the offline exports."""

from __future__ import annotations

import io
import re

import pytest
import zstandard
from fastapi import FastAPI
from fastapi.testclient import TestClient

from quadtune.viewer import MemoryViewerSource, Selection, export_playback
from quadtune.viewer.routes import router

from .conftest import STABLE_GAINS


@pytest.fixture(scope="module")
def source() -> MemoryViewerSource:
    src = MemoryViewerSource()
    src.add_gains(1, STABLE_GAINS, scenarios=("circle",), label="stable")
    return src


class _FakeHandle:
    """What the routes use of a ViewerHandle: its port, its per-process instance and the tabs."""

    port = 18080
    instance = "abc123"

    def __init__(self) -> None:
        self.tabs: dict[str, Selection] = {}

    def selection_of(self, tab: str) -> Selection | None:
        return self.tabs.get(tab)


@pytest.fixture()
def app(source) -> FastAPI:
    app = FastAPI()
    app.include_router(router)
    app.state.viewer = None
    app.state.viewer_source = source
    return app


def test_page_without_viewer_says_so(app):
    r = TestClient(app).get("/viewer?jobs=1&scenario=circle&wind=0")
    assert r.status_code == 200 and "--no-viewer" in r.text
    assert "cdn" not in r.text.lower() and "<script src" not in r.text


def test_page_embeds_viser_with_selection(app):
    app.state.viewer = _FakeHandle()
    r = TestClient(app).get("/viewer?jobs=1,2&scenario=lemniscate&wind=1")
    assert r.status_code == 200
    cfg = re.search(r"const cfg = (\{.*?\});", r.text).group(1)
    assert '"port": 18080' in cfg and '"/select/1,2/lemniscate/1"' in cfg
    assert "iframe id='viser'" in r.text
    assert "/api/viewer/export?jobs=1,2&amp;scenario=lemniscate&amp;wind=1&amp;format=viser" in r.text
    info = TestClient(app).get("/api/viewer/info?job=3&scenario=circle").json()
    assert info["enabled"] and info["port"] == 18080
    assert info["embed_url"] == "http://testserver:18080/?websocket=ws://testserver:18080/select/3/circle/0"


def test_unknown_job_says_not_found_and_a_partial_one_warns(app):
    app.state.viewer = _FakeHandle()
    r = TestClient(app).get("/viewer?jobs=9999&scenario=circle&wind=0")
    assert r.status_code == 404 and "No job 9999 with a stored flight" in r.text
    assert "<iframe" not in r.text  # it must not silently show another job
    r = TestClient(app).get("/viewer?jobs=1,9999&scenario=circle&wind=0")
    assert r.status_code == 200 and "not found: job 9999" in r.text and "iframe id='viser'" in r.text
    # the embedded page's way back opens the dashboard in the whole window, not inside the iframe
    assert '<a id="to-dashboard" href="/" target="_top">' in r.text


def test_info_reports_the_instance_and_what_a_tab_shows_now(app):
    handle = _FakeHandle()
    app.state.viewer = handle
    client = TestClient(app)
    info = client.get("/api/viewer/info?tab=t1").json()
    assert info["instance"] == "abc123" and info["selection"] is None  # not connected yet
    handle.tabs["t1"] = Selection((1, 4), "circle", True)  # chosen inside the viewer
    info = client.get("/api/viewer/info?tab=t1").json()
    assert info["selection"] == {"jobs": [1, 4], "scenario": "circle", "wind": True}


def test_export_viser_file_and_html(app):
    client = TestClient(app)
    r = client.get("/api/viewer/export?job=1&scenario=circle&wind=0")
    assert r.status_code == 200 and 'filename="quadtune-jobs1-circle-wind0.viser"' in r.headers["content-disposition"]
    # .viser = 8-byte size + one zstd frame holding msgpack metadata and buffers.
    size = int.from_bytes(r.content[:8], "little")
    inner = zstandard.ZstdDecompressor().stream_reader(io.BytesIO(r.content[8:])).read()
    assert len(inner) == size and b"durationSeconds" in inner and b"/qt/runs/0/body" in inner
    page = client.get("/api/viewer/export?job=1&scenario=circle&wind=0&format=html")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert "window.__VISER_EMBED_DATA__=" in page.text  # the recording is inlined: opens from disk
    assert client.get("/api/viewer/export?job=9&scenario=circle").status_code == 404
    assert client.get("/api/viewer/export?scenario=circle").status_code == 422
    assert client.get("/api/viewer/export?job=1").status_code == 422


def test_export_function_writes_file(source, tmp_path):
    path = tmp_path / "circle.viser"
    data = export_playback(source, Selection((1,), "circle", True), path=path, fps=5)
    assert path.read_bytes() == data and len(data) > 10_000
    with pytest.raises(LookupError):
        export_playback(source, Selection((1,), "step", False))


def test_service_app_includes_viewer_routes(tmp_path):
    """The service's wiring: its app serves /viewer and reads its store through the source."""
    api = pytest.importorskip("quadtune.api.app")
    from quadtune.api.settings import Settings

    app = api.create_app(Settings(data_dir=tmp_path, viewer=False, workers=1, allowed_hosts=("testserver",)))
    client = TestClient(app)  # no lifespan: the job manager's workers are not needed here
    assert app.state.viewer is None and app.state.viewer_source.list_jobs() == []
    assert "--no-viewer" in client.get("/viewer?jobs=1&scenario=circle").text
    assert client.get("/api/viewer/export?job=1&scenario=circle").status_code == 404
    assert client.get("/api/viewer/info").json()["enabled"] is False

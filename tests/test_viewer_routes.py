"""The viewer's HTTP side: the /viewer link page, /api/viewer/info, and the offline exports."""

from __future__ import annotations

import io
import re

import pytest
import zstandard
from fastapi import FastAPI
from fastapi.testclient import TestClient

from quadtune.api.app import add_error_handlers
from quadtune.viewer import MemoryViewerSource, Selection, export_playback
from quadtune.viewer.routes import router

from .conftest import STABLE_GAINS


@pytest.fixture(scope="module")
def source() -> MemoryViewerSource:
    src = MemoryViewerSource()
    src.add_gains(1, STABLE_GAINS, scenarios=("circle",), label="stable")
    src.add(2, "circle", False, src.trajectories[(1, "circle", False)], label="a copy")  # a second job, cheaply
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
    add_error_handlers(app)  # NotFound -> 404, as the service answers it
    app.state.viewer = None
    app.state.viewer_source = source
    return app


def test_page_without_viewer_says_so(app):
    r = TestClient(app).get("/viewer?jobs=1&scenario=circle&wind=0")
    assert r.status_code == 200 and "--no-viewer" in r.text
    assert "cdn" not in r.text.lower() and "<script src" not in r.text
    # the ids are looked up without the viewer too: an unknown one is a 404 page that says so
    r = TestClient(app).get("/viewer?jobs=9999&scenario=circle&wind=0")
    assert r.status_code == 404 and r.headers["content-type"].startswith("text/html")
    assert "No job 9999 with a stored flight" in r.text and "--no-viewer" not in r.text


def test_page_embeds_viser_with_selection(app):
    app.state.viewer = _FakeHandle()
    r = TestClient(app).get("/viewer?jobs=1,2&scenario=lemniscate&wind=1")
    assert r.status_code == 200
    cfg = re.search(r"const cfg = (\{.*?\});", r.text).group(1)
    assert '"port": 18080' in cfg and '"/select/1,2/lemniscate/1"' in cfg
    assert "iframe id='viser'" in r.text
    assert "/api/viewer/export?jobs=1,2&amp;scenario=lemniscate&amp;wind=1&amp;format=viser" in r.text
    info = TestClient(app).get("/api/viewer/info?job=2&scenario=circle").json()
    assert info["enabled"] and info["port"] == 18080
    assert info["embed_url"] == "http://testserver:18080/?websocket=ws://testserver:18080/select/2/circle/0"


def test_unknown_job_says_not_found_and_a_partial_one_warns(app):
    app.state.viewer = _FakeHandle()
    r = TestClient(app).get("/viewer?jobs=9999&scenario=circle&wind=0")
    assert r.status_code == 404 and "No job 9999 with a stored flight" in r.text
    assert "<iframe" not in r.text  # it must not silently show another job
    r = TestClient(app).get("/viewer?jobs=1,9999&scenario=circle&wind=0")
    assert r.status_code == 200 and "not found: job 9999" in r.text and "iframe id='viser'" in r.text
    # its export links name only the job it found (the export answers 404 for the other)
    assert "/api/viewer/export?jobs=1&amp;scenario=circle&amp;wind=0&amp;format=html" in r.text
    # the embedded page's way back opens the dashboard in the whole window, not inside the iframe
    assert '<a id="to-dashboard" href="/" target="_top">' in r.text


@pytest.mark.parametrize("viewer", [False, True])
def test_rest_routes_answer_404_naming_an_unknown_job(app, viewer):
    """/api/viewer/info and the export look the ids up: an id without a stored flight is a 404 whose
    detail names it (never an answer about the other jobs, or the newest one), viewer on or off."""
    app.state.viewer = _FakeHandle() if viewer else None
    client = TestClient(app)
    for url, named in [("/api/viewer/info?job=9999", "job 9999 not found"),
                       ("/api/viewer/info?jobs=1,9999,9998&scenario=circle", "jobs 9999, 9998 not found"),
                       ("/api/viewer/export?job=9999&scenario=circle", "job 9999 not found"),
                       ("/api/viewer/export?jobs=1,9999&scenario=circle&format=html", "job 9999 not found")]:
        r = client.get(url)
        assert r.status_code == 404 and r.json()["detail"].startswith(named), (url, r.status_code, r.text)
    assert client.get("/api/viewer/info?jobs=1,2&scenario=circle").status_code == 200
    # junk in jobs= is a 422 naming the field (not dropped, which would answer about the others)
    for junk in ("abc", "1,\u00b9", str(2**63), "0"):
        for path in ("/api/viewer/info", "/viewer", "/api/viewer/export?scenario=circle&"):
            r = client.get(f"{path}{'' if path.endswith('&') else '?'}jobs={junk}")
            assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["query", "jobs"], (path, junk, r.text)
    assert client.get("/api/viewer/info").status_code == 200  # no ids: the newest job, nothing to look up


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
    page = client.get("/viewer?jobs=1&scenario=circle")  # an empty store: job 1 is unknown
    assert page.status_code == 404 and "No job 1 with a stored flight" in page.text
    assert client.get("/viewer?scenario=circle").status_code == 200  # no ids: nothing to look up
    assert client.get("/api/viewer/export?job=1&scenario=circle").json()["detail"].startswith("job 1 not found")
    assert client.get("/api/viewer/info?job=1").status_code == 404
    assert client.get("/api/viewer/info").json()["enabled"] is False

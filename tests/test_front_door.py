"""The front door of the real service and of its viser playback port (issue 21): security headers
on every page, and the viser port under the service's Host and Origin rules — a cross-site page or
a DNS-rebinding name can neither open the viewer's WebSocket nor fetch its files."""

from __future__ import annotations

import asyncio
import base64
import hashlib
import re

import httpx
import pytest
import websockets
from websockets.exceptions import InvalidStatus

from tests.support.live_server import live_server


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("front-door"), workers=1, viewer=True) as srv:
        with httpx.Client(base_url=srv.url, timeout=30) as client:
            yield srv, client


def _csp(r: httpx.Response) -> dict[str, list[str]]:
    policy = r.headers["content-security-policy"]
    return {d.split()[0]: d.split()[1:] for d in policy.split(";") if d.strip()}


@pytest.mark.parametrize("path", ["/", "/index.html", "/api/info", "/api/jobs", "/docs", "/redoc", "/viewer",
                                  "/api/jobs/424242", "/no-such-file", "/vendor/plotly.min.js"])
def test_every_answer_carries_the_security_headers(served, path):
    _, client = served
    r = client.get(path)
    assert r.headers["x-frame-options"] == "SAMEORIGIN"
    assert r.headers["x-content-type-options"] == "nosniff"
    assert r.headers["referrer-policy"] == "same-origin"
    csp = _csp(r)
    assert csp["frame-ancestors"] == ["'self'"] and csp["object-src"] == ["'none'"]
    assert "'unsafe-inline'" not in csp["script-src"] and "'unsafe-eval'" not in csp["script-src"]


def test_refusals_carry_them_too(served):
    srv, _ = served
    r = httpx.get(srv.url + "/api/info", headers={"Host": "evil.example"})
    assert r.status_code == 421 and r.headers["x-frame-options"] == "SAMEORIGIN"


@pytest.mark.parametrize("path", ["/docs", "/redoc", "/viewer"])
def test_pages_with_inline_scripts_allow_exactly_theirs(served, path):
    """A page's own inline scripts run by hash; anything injected would have another hash."""
    _, client = served
    r = client.get(path)
    scripts = re.findall(r"<script(?![^>]*\bsrc=)[^>]*>(.*?)</script>", r.text, re.S)
    hashes = {f"'sha256-{base64.b64encode(hashlib.sha256(s.encode()).digest()).decode()}'" for s in scripts}
    allowed = set(_csp(r)["script-src"])
    assert hashes <= allowed and allowed - hashes == {"'self'"}


def test_viewer_page_frames_only_the_playback_port(served):
    srv, client = served
    port = int(client.get("/api/info").json()["viser_url"].rsplit(":", 1)[1])
    csp = _csp(client.get("/viewer"))
    assert csp["frame-src"] == ["'self'", f"http://127.0.0.1:{port}"]


def _viser(srv, client) -> tuple[str, int]:
    url = client.get("/api/info").json()["viser_url"]
    return url, int(url.rsplit(":", 1)[1])


async def _handshake(port: int, name: str = "127.0.0.1", **headers) -> int:
    """The HTTP status of a WebSocket handshake to 127.0.0.1 naming ``name`` in its Host header,
    offering viser's protocol (101 when accepted)."""
    try:
        async with websockets.connect(f"ws://{name}:{port}/", host="127.0.0.1", port=port, additional_headers=headers,
                                      subprotocols=[websockets.Subprotocol("viser-v1.1.1")],
                                      open_timeout=10) as ws:
            assert ws.response is not None
            return ws.response.status_code
    except InvalidStatus as exc:
        return exc.response.status_code


def test_viser_websocket_refuses_foreign_origins_and_hosts(served):
    srv, client = served
    url, port = _viser(srv, client)
    own = f"http://127.0.0.1:{port}"
    assert asyncio.run(_handshake(port, Origin=own)) == 101  # viser's own client page
    assert asyncio.run(_handshake(port)) == 101  # no Origin: not a browser
    assert asyncio.run(_handshake(port, Origin="http://evil.example")) == 403
    assert asyncio.run(_handshake(port, Origin=srv.url)) == 403  # the service's port is another origin
    assert asyncio.run(_handshake(port, "rebind.example", Origin=f"http://rebind.example:{port}")) == 421
    assert asyncio.run(_handshake(port, "rebind.example")) == 421
    assert asyncio.run(_handshake(port, "localhost", Origin=f"http://localhost:{port}")) == 101


def test_viser_files_refuse_foreign_hosts(served):
    srv, client = served
    url, port = _viser(srv, client)
    assert httpx.get(url + "/", timeout=10).status_code == 200
    r = httpx.get(url + "/", headers={"Host": f"rebind.example:{port}"}, timeout=10)
    assert r.status_code == 421 and "allowed-host" in r.text
    assert httpx.get(url + "/", headers={"Host": f"localhost:{port}"}, timeout=10).status_code == 200

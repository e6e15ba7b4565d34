"""``/docs`` and ``/redoc`` work offline: their pages reference only the service's own files, the
files load, and Swagger UI renders the API in a real Chromium that is refused every other host."""

from __future__ import annotations

import re
from urllib.parse import urlsplit

import httpx
import pytest

from tests.support.browser import chromium_available, launch_browser
from tests.support.live_server import live_server


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("docs"), workers=1) as srv:
        yield srv


def _asset_urls(html: str) -> list[str]:
    return re.findall(r"""(?:src|href)\s*=\s*["']([^"']+)["']""", html) + re.findall(r"""url:\s*'([^']+)'""", html)


@pytest.mark.parametrize("page", ["/docs", "/redoc"])
def test_docs_pages_reference_only_local_assets_that_load(server, page):
    with httpx.Client(base_url=server.url, timeout=30) as c:
        r = c.get(page)
        assert r.status_code == 200 and "text/html" in r.headers["content-type"]
        urls = _asset_urls(r.text)
        assert urls, r.text
        for url in urls:
            parts = urlsplit(url)
            assert not parts.scheme and not parts.netloc, f"{page} loads {url} from elsewhere"
            got = c.get(url)
            assert got.status_code == 200 and len(got.content) > 100, url
        assert "cdn" not in r.text.lower() and "googleapis" not in r.text


@pytest.mark.browser
@pytest.mark.skipif(not chromium_available(), reason="needs Debian's chromium")
def test_swagger_ui_renders_offline(server):
    with launch_browser() as browser:
        page = browser.new_page()
        foreign: list[str] = []

        def only_local(route):
            host = urlsplit(route.request.url).netloc
            if host == f"127.0.0.1:{server.port}":
                route.continue_()
            else:
                foreign.append(route.request.url)
                route.abort()

        page.route("**/*", only_local)
        page.goto(f"{server.url}/docs")
        page.wait_for_function("() => document.querySelectorAll('.opblock').length > 10", timeout=60_000)
        assert "/api/jobs/{job_id}/cancel" in page.content()
        browser.screenshot(page, "docs-offline")
        errors = browser.log(page).errors
        browser.close_page(page)
        assert not foreign, foreign
        assert not errors, errors

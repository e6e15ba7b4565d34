"""Shared fixtures. Test artefacts (screenshots, reports) go to ``test-artifacts/`` at the root."""

from __future__ import annotations

from pathlib import Path

import httpx
import numpy as np
import pytest

from tests.support.live_server import live_server

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "test-artifacts"

# A hand-picked stable gain vector ([kp, ki, kd] for x, y, z, phi, theta, psi).
STABLE_GAINS = np.array([2, 0.5, 2, 2, 0.5, 2, 6, 1, 3, 2, 0.2, 0.5, 2, 0.2, 0.5, 2, 0.1, 0.5], dtype=float)


def pytest_sessionstart(session):
    """Compile the kernel once, up front, into numba's on-disk cache, so that the servers, workers
    and CLI processes the tests start load it instead of each compiling it again."""
    from quadtune import simulate

    simulate(STABLE_GAINS, "step", duration=0.1)


def pytest_collection_modifyitems(config, items):
    """The units of work of ``make test``'s pytest-xdist workers (``--dist loadgroup``): each test
    file is one group, run whole on one worker, so that its module-scoped server and browser start
    once. The files with a ``browser`` test form one group together: Chromium renders with
    software WebGL, and two of them side by side on 2 cores made page screenshots run past their
    30-s timeout; one at a time, beside tests that do not draw, they keep the pace of a serial run.
    A test that names its own ``xdist_group`` keeps it; without ``--dist loadgroup`` nothing changes."""
    if not getattr(config.option, "loadgroup", False):
        return
    browser_files = {item.path for item in items if item.get_closest_marker("browser")}
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            group = "browser" if item.path in browser_files else item.path.name
            item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture(scope="module")
def server(tmp_path_factory, request):
    """A real service (uvicorn on 127.0.0.1, two worker processes, its own SQLite file) shared by
    one test module; a module that needs other settings defines its own ``server``."""
    name = request.module.__name__.rsplit(".", 1)[-1]
    with live_server(tmp_path_factory.mktemp(name), workers=2) as srv:
        yield srv


@pytest.fixture(scope="module")
def client(server):
    """An HTTP client of the module's ``server``."""
    with httpx.Client(base_url=server.url, timeout=30.0) as c:
        yield c


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium (Debian's, driven by Playwright) shared by a test module."""
    from tests.support.browser import launch_browser

    with launch_browser() as b:
        yield b


@pytest.fixture
def page(browser, server, request):
    """A fresh page of the module's ``browser``; after the test no JavaScript error may have been
    logged in it but those the module lists in ``EXPECTED`` (statuses its tests provoke on purpose).
    ``PAGE_TIMEOUT_MS`` in the module overrides the 30-s default timeout."""
    expected = getattr(request.module, "EXPECTED", ())
    p = browser.new_page()
    p.set_default_timeout(getattr(request.module, "PAGE_TIMEOUT_MS", 30_000))
    yield p
    errors = [e for e in browser.log(p).errors if not any(x in e for x in expected)]
    browser.close_page(p)
    assert not errors, f"JavaScript errors in the page: {errors}\n--- server log ---\n{server.log()[-3000:]}"


@pytest.fixture
def stable_gains() -> np.ndarray:
    return STABLE_GAINS.copy()


@pytest.fixture(scope="session")
def artifacts_dir() -> Path:
    ARTIFACTS.mkdir(exist_ok=True)
    return ARTIFACTS

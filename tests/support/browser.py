"""Drive Debian's Chromium through the Python ``playwright`` package for end-to-end tests.

Never ``playwright install``: it downloads a browser, and these machines have no network for that.
The ``/usr/bin/chromium`` entry point is a wrapper script, so the real binary is named directly.
Every page opened through :class:`Browser` records console errors and uncaught page errors, so a
test can assert that the dashboard ran without a JavaScript error, and screenshots land in
``test-artifacts/`` at the repository root where CI keeps them.
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM = Path("/usr/lib/chromium/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-dev-shm-usage",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    # Chromium ≥ 137 no longer falls back to software WebGL on its own; plotly's 3-D plots and the
    # viser client need WebGL, and SwiftShader is the only renderer a headless CI machine has.
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",
]
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"


def chromium_available() -> bool:
    """True when Debian's chromium binary is installed (tests skip cleanly otherwise)."""
    return CHROMIUM.exists()


@dataclass
class PageLog:
    """What went wrong in one page: console ``error`` messages and uncaught exceptions."""

    console_errors: list[str] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)

    @property
    def errors(self) -> list[str]:
        return [*self.page_errors, *self.console_errors]

    def clear(self) -> None:
        self.console_errors.clear()
        self.page_errors.clear()


class Browser:
    """One headless Chromium shared by a test module; pages opened here are watched for errors."""

    def __init__(self, browser, artifacts: Path = ARTIFACTS) -> None:
        self._browser = browser
        self.artifacts = artifacts
        self.logs: dict[object, PageLog] = {}

    def new_page(self, *, width: int = 1366, height: int = 900):
        """A fresh page (own context: no shared storage) whose errors are recorded in ``log(page)``."""
        context = self._browser.new_context(viewport={"width": width, "height": height})
        page = context.new_page()
        log = PageLog()

        def on_console(msg) -> None:
            if msg.type == "error":
                loc = msg.location or {}
                log.console_errors.append(f"{msg.text} ({loc.get('url', '')}:{loc.get('lineNumber', '')})")

        page.on("console", on_console)
        page.on("pageerror", lambda exc: log.page_errors.append(str(exc)))
        self.logs[page] = log
        return page

    def log(self, page) -> PageLog:
        return self.logs[page]

    def screenshot(self, page, name: str, *, full_page: bool = True) -> Path:
        """Save ``test-artifacts/<name>.png`` and return its path."""
        self.artifacts.mkdir(parents=True, exist_ok=True)
        safe = re.sub(r"[^A-Za-z0-9_.-]+", "-", name).strip("-") or "page"
        path = self.artifacts / f"{safe}.png"
        page.screenshot(path=str(path), full_page=full_page)
        return path

    def close_page(self, page) -> None:
        """Close the page and its context promptly (software WebGL keeps a core busy)."""
        with contextlib.suppress(Exception):
            page.context.close()


@contextlib.contextmanager
def launch_browser(*, headless: bool = True, artifacts: Path = ARTIFACTS) -> Iterator[Browser]:
    """Launch Debian's Chromium through playwright; close it (and its pages) on exit."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), headless=headless, args=CHROMIUM_ARGS)
        try:
            yield Browser(browser, artifacts)
        finally:
            browser.close()

"""The HTTP service: ``create_app(settings)`` and ``server.serve_cli(args)``.

The two names are loaded on first use (PEP 562), not at import: ``quadtune.viewer.routes`` imports
``quadtune.api.deps`` and ``quadtune.api.app`` imports the viewer's routes, so an eager import of
``app`` here would make ``import quadtune.viewer.routes`` a circular import.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from quadtune.api.app import create_app
    from quadtune.api.settings import Settings

__all__ = ["Settings", "create_app"]


def __getattr__(name: str) -> Any:
    if name == "create_app":
        from quadtune.api.app import create_app

        return create_app
    if name == "Settings":
        from quadtune.api.settings import Settings

        return Settings
    raise AttributeError(f"module 'quadtune.api' has no attribute {name!r}")

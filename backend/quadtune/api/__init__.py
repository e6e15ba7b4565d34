"""The HTTP service: ``create_app(settings)`` and ``server.serve_cli(args)``."""

from quadtune.api.app import create_app
from quadtune.api.settings import Settings

__all__ = ["Settings", "create_app"]

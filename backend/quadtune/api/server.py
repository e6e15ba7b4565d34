"""``quadtune serve``: uvicorn + the worker pool + the 3-D viewer, from the CLI's arguments."""

from __future__ import annotations

import logging
import os
from pathlib import Path

from quadtune.api.settings import Settings


def settings_from_args(args) -> Settings:
    return Settings(
        data_dir=Path(args.data_dir),
        database_url=args.database_url,
        workers=args.workers or os.cpu_count() or 1,
        host=args.host,
        port=args.port,
        viser_port=args.viser_port,
        viewer=not args.no_viewer,
    )


def serve_cli(args) -> int:
    import uvicorn

    from quadtune.api.app import create_app

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    settings = settings_from_args(args)
    app = create_app(settings)
    # a short graceful window: open SSE streams must not hold a SIGTERM up for long
    uvicorn.run(app, host=settings.host, port=settings.port, log_level="info", timeout_graceful_shutdown=3)
    return 0

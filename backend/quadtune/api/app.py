"""The FastAPI application factory: store + job manager + routers + static files."""

from __future__ import annotations

import contextlib
import logging
import re
from pathlib import Path

import anyio.to_thread
import plotly
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse
from fastapi.staticfiles import StaticFiles
from sqlalchemy.exc import OperationalError
from sqlalchemy.exc import TimeoutError as PoolTimeout

from quadtune.api.docs import add_docs, add_schema_fixes
from quadtune.api.guards import RETRY_AFTER_S, Guards
from quadtune.api.routers import events, experiments, export, info, jobs
from quadtune.api.settings import Settings
from quadtune.api.validation import printable, validation_error_handler
from quadtune.errors import ConfigError, Conflict, NotFound
from quadtune.jobs import JobManager, make_executor
from quadtune.jobs.journal import SuccessJournal, storage_reason
from quadtune.jobs.studies import Crosschecks, RobustnessStudies
from quadtune.store import open_store
from quadtune.store.folder import IdRecord, check_store
from quadtune.store.viewer_source import StoreViewerSource
from quadtune.version import __version__
from quadtune.viewer.routes import router as viewer_router

log = logging.getLogger("quadtune.api")
REPO_ROOT = Path(__file__).resolve().parents[3]


def plotly_js() -> Path | None:
    """The plotly package's own bundled plotly.min.js (no CDN anywhere; plotly is a dependency)."""
    path = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    return path if path.is_file() else None


def _start_viewer(app: FastAPI, settings: Settings) -> None:
    """The viser 3-D viewer over the store's ``ViewerSource``, when wanted; the service runs without it."""
    app.state.viewer = None
    if not settings.viewer:
        return
    from quadtune.viewer import start_viewer  # viser is a dependency; imported only when the viewer is wanted

    try:
        app.state.viewer = start_viewer(app.state.viewer_source, host=settings.host, port=settings.viser_port,
                                        allowed_hosts=served_hosts(settings))
    except ConfigError as exc:  # its port is taken (quadtune serve checks it before it starts)
        log.error("the 3-D viewer did not start: %s", exc)
    except Exception:  # the service is useful without playback
        log.exception("the 3-D viewer did not start")


def served_hosts(settings: Settings) -> tuple[str, ...]:
    """The host names the service and its viser port answer to (beside IPs and localhost)."""
    bound = () if settings.host in ("0.0.0.0", "::", "") else (settings.host,)
    return (*bound, *settings.allowed_hosts)


#: The domain errors the routers raise, and the HTTP status each becomes (one place, not per route).
ERROR_STATUS: dict[type[Exception], int] = {NotFound: 404, Conflict: 409, ConfigError: 422}


def add_error_handlers(app: FastAPI) -> None:
    """Answer ``NotFound``/``Conflict``/``ConfigError`` with 404/409/422 and ``{"detail": message}``."""
    for exc_type, status in ERROR_STATUS.items():
        async def handler(_request: Request, exc: Exception, status: int = status) -> JSONResponse:
            return JSONResponse({"detail": printable(str(exc))}, status_code=status)

        app.add_exception_handler(exc_type, handler)


async def storage_error_handler(_request: Request, exc: Exception) -> JSONResponse:
    """The store cannot write (a full disk, a read-only folder) or is locked: 503 with the reason
    in one line (e.g. "disk full (database or disk is full)"), not a bare 500."""
    log.error("store error: %s", storage_reason(exc))
    return JSONResponse({"detail": f"the store cannot serve this request: {storage_reason(exc)}"}, status_code=503)


async def busy_handler(_request: Request, exc: Exception) -> JSONResponse:
    """No database connection came free in time (a crowd beyond what the admission limit let
    through): a fast 503 the client can retry, never a 30-s wait or a 500."""
    log.warning("store busy: %s", storage_reason(exc))
    return JSONResponse({"detail": "the service is busy; retry shortly"}, status_code=503,
                        headers={"Retry-After": str(RETRY_AFTER_S)})


class FrontendFiles(StaticFiles):
    """The dashboard's files at ``/``. Mounted last, this mount also receives requests whose path
    is an API route but whose method is not: it answers those 405 with the methods the OpenAPI
    schema documents for that path in ``Allow`` (not the static files' GET, HEAD)."""

    def __init__(self, app: FastAPI, **kwargs):
        super().__init__(**kwargs)
        self._app = app
        self._paths: list[tuple[re.Pattern, set[str]]] | None = None

    def allowed(self, path: str) -> set[str]:
        if self._paths is None:
            self._paths = [(re.compile("^" + re.sub(r"\\{[^/]+?\\}", "[^/]+", re.escape(p)) + "$"),
                            {m.upper() for m in ops})
                           for p, ops in self._app.openapi().get("paths", {}).items()]
        for pattern, methods in self._paths:
            if pattern.match(path):
                return methods | ({"HEAD"} if "GET" in methods else set())
        return {"GET", "HEAD"}

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] == "http" and scope["method"] not in ("GET", "HEAD"):
            allow = ", ".join(sorted(self.allowed(scope["path"])))
            await JSONResponse({"detail": "method not allowed"}, status_code=405, headers={"Allow": allow})(
                scope, receive, send)
            return
        await super().__call__(scope, receive, send)


def create_app(settings: Settings | None = None, *, executor=None) -> FastAPI:
    settings = settings or Settings()
    Path(settings.data_dir).mkdir(parents=True, exist_ok=True)
    engine, factory = open_store(settings.url(), settings.request_threads)
    ids = None
    if settings.database_url is None:  # SQLite in the data folder: check it against the folder's records
        try:
            check_store(engine, Path(settings.data_dir), start_anew=settings.start_anew)
        except ConfigError:
            engine.dispose()
            raise
        ids = IdRecord(Path(settings.data_dir))
    manager = JobManager(factory, executor or make_executor(settings.workers, settings.checkpoint_every_s,
                                                           settings.dask_scheduler),
                         max_attempts=settings.max_attempts, heartbeat_s=settings.heartbeat_s,
                         journal=SuccessJournal(Path(settings.data_dir) / "succeeded.log"), ids=ids,
                         shared=not settings.url().startswith("sqlite"), lease_s=settings.lease_s)
    studies = RobustnessStudies(factory, manager.events)
    crosschecks = Crosschecks(factory, manager.events)

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI):
        # request handlers' threads: as many as the pool has connections for them (store.db)
        anyio.to_thread.current_default_thread_limiter().total_tokens = settings.request_threads
        manager.start()
        studies.start()
        crosschecks.start()
        _start_viewer(app, settings)
        try:
            yield
        finally:
            manager.stop()  # running jobs checkpoint and return to the queue
            studies.stop()  # unfinished robustness studies run again at the next start
            crosschecks.stop()  # so do unfinished cross-checks
            if app.state.viewer is not None:
                with contextlib.suppress(Exception):
                    app.state.viewer.stop()
            engine.dispose()

    # every route names its operation (``create_job``...: short, stable, what a generated client
    # calls); one that does not gets its function's name, never FastAPI's long path-derived id
    app = FastAPI(title="quadtune", version=__version__, lifespan=lifespan, docs_url=None, redoc_url=None,
                  generate_unique_id_function=lambda route: route.name,
                  description="Tune a quadrotor's cascaded PID gains; track and compare tuning runs.")
    app.state.settings = settings
    app.state.engine = engine
    app.state.session_factory = factory
    app.state.manager = manager
    app.state.studies = studies
    app.state.crosschecks = crosschecks
    app.state.viewer = None
    app.state.viewer_source = StoreViewerSource(factory)
    add_error_handlers(app)

    app.add_exception_handler(RequestValidationError, validation_error_handler)  # type: ignore[arg-type]  # Starlette types handlers for Exception
    app.add_exception_handler(OperationalError, storage_error_handler)
    app.add_exception_handler(PoolTimeout, busy_handler)
    app.add_middleware(Guards, allowed_hosts=served_hosts(settings), max_body_bytes=settings.max_body_bytes,
                       api_token=settings.api_token, max_in_flight=settings.max_requests_in_flight)

    add_docs(app)  # Swagger UI and ReDoc from the service's own files (no CDN)
    add_schema_fixes(app)
    for r in (info.router, jobs.router, experiments.router, events.router, export.router):
        app.include_router(r)
    app.include_router(viewer_router)

    plotly_path = plotly_js()
    if plotly_path is not None:
        @app.get("/vendor/plotly.min.js", include_in_schema=False)
        def plotly_min_js() -> FileResponse:
            return FileResponse(plotly_path, media_type="application/javascript")

    frontend = settings.frontend_dir or REPO_ROOT / "frontend"
    if Path(frontend).is_dir():
        app.mount("/", FrontendFiles(app, directory=frontend, html=True), name="frontend")
    return app

"""``quadtune serve``: uvicorn + the worker pool + the 3-D viewer, from the CLI's arguments.

uvicorn runs with the limits of docs/service.md: a connection cap (``limit_concurrency``, the
file-descriptor limit raised to fit), a keep-alive timeout, a bounded request head, and a
header-read timeout — uvicorn has none of its own, so a connection that has not sent a complete
request head within ``timeout_header_s`` is closed (:class:`HeaderTimeoutH11Protocol`).
"""

from __future__ import annotations

import logging
import signal
import sys
from collections.abc import Callable
from pathlib import Path

from pydantic import ValidationError

from quadtune.api.settings import Settings
from quadtune.errors import ConfigError
from quadtune.jsonfile import check_writable_folder

EXIT_USAGE = 2
EXIT_START_FAILED = 3  # uvicorn's own status when the server never started (e.g. the port is taken)
STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT)  # docker stop / systemd, and Ctrl-C
HEADERS_MAX_BYTES = 64 * 1024  # h11's limit on an incomplete request head
FD_RESERVE = 128  # descriptors kept for the database, worker pipes, logs and the viewer
_held: list = []  # the data folder's lock file, open for the life of ``quadtune serve``


# the ``quadtune serve`` flag of each Settings field that has one (the others are variables only)
_FLAGS = {"data_dir": "--data-dir", "database_url": "--database-url", "workers": "--workers", "host": "--host",
          "port": "--port", "viser_port": "--viser-port", "allowed_hosts": "--allowed-host",
          "dask_scheduler": "--dask-scheduler", "viewer": "--no-viewer"}


def settings_from_args(args) -> Settings:
    """The flags that were given override the environment (``QUADTUNE_*``) and Settings' defaults.

    A value Settings refuses, from a flag or a variable, is a ``ConfigError`` (exit status 2) that
    names that flag or variable: pydantic's own ValidationError is a traceback of several lines."""
    given = {"data_dir": args.data_dir, "database_url": args.database_url, "workers": args.workers,
             "host": args.host, "port": args.port, "viser_port": args.viser_port,
             "allowed_hosts": tuple(args.allowed_host) if getattr(args, "allowed_host", None) else None,
             "dask_scheduler": getattr(args, "dask_scheduler", None) or None,
             "viewer": False if args.no_viewer else None}
    flags = {k: v for k, v in given.items() if v is not None}
    try:
        return Settings(**flags)
    except ValidationError as exc:  # one line naming the flag, or the variable it came from
        error = exc.errors()[0]
        field = str(error["loc"][0]) if error["loc"] else ""
        name = _FLAGS.get(field, field) if field in flags else (
            field if field.startswith("QUADTUNE_") else f"QUADTUNE_{field.upper()}")
        raise ConfigError(f"{name}: {error['msg']} (got {error.get('input')!r})") from None


def data_dir_problem(data_dir: Path) -> str | None:
    """Why the service cannot keep its data in ``data_dir`` (one line), or None when it can."""
    try:
        check_writable_folder(data_dir, "data folder")
    except ConfigError as exc:
        return str(exc)
    return None


def header_timeout_protocol(timeout_s: float):
    """uvicorn's h11 protocol, closing connections whose request head is not complete in time."""
    from uvicorn.protocols.http.h11_impl import H11Protocol

    class HeaderTimeoutH11Protocol(H11Protocol):
        """Armed when the connection opens and after each response: if no new request (cycle) has
        started when it fires, the head is still incomplete (or was never sent) and it closes."""

        def connection_made(self, transport) -> None:
            super().connection_made(transport)
            self._arm_head_timer()

        def on_response_complete(self) -> None:
            super().on_response_complete()
            self._arm_head_timer()

        def _arm_head_timer(self) -> None:
            armed_cycle = self.cycle

            def fire() -> None:
                if self.cycle is armed_cycle and not self.transport.is_closing():
                    self.transport.close()

            self.loop.call_later(timeout_s, fire)

    return HeaderTimeoutH11Protocol


def fit_fd_limit(connections: int) -> int:
    """Raise the soft file-descriptor limit towards ``connections + FD_RESERVE``; the connection cap
    that fits under the limit obtained."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not POSIX
        return connections
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    want = connections + FD_RESERVE
    if soft != resource.RLIM_INFINITY and soft < want:
        new = want if hard == resource.RLIM_INFINITY else min(want, hard)
        try:
            resource.setrlimit(resource.RLIMIT_NOFILE, (new, hard))
            soft = new
        except (ValueError, OSError):
            pass
    if soft == resource.RLIM_INFINITY:
        return connections
    return max(16, min(connections, soft - FD_RESERVE))


def run_until_stopped(server) -> int:
    """Run a ``uvicorn.Server`` until SIGTERM or SIGINT has stopped it gracefully; the exit status.

    While it serves, uvicorn handles both signals itself: it stops accepting, lets requests finish
    and runs the lifespan's shutdown (running jobs checkpoint and go back to the queue). Then it
    raises the signal again for the handler that was installed before it, so that the process
    "dies of" the signal; with Python's default SIGTERM handler that turns a completed graceful stop
    into exit status -15, which ``docker stop`` and systemd report as a failure. The handler
    installed here is that earlier one: it asks the server to exit (a no-op after uvicorn's
    shutdown, and a graceful stop for a signal that comes before uvicorn has installed its own) and
    returns, so a graceful stop exits 0 on either signal. A second Ctrl-C still forces the exit
    (uvicorn's own handler); SIGKILL is what ends the service without a shutdown."""

    def stop(_sig: int, _frame) -> None:
        server.should_exit = True

    previous = {sig: signal.signal(sig, stop) for sig in STOP_SIGNALS}
    try:
        server.run()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0 if server.started else EXIT_START_FAILED


def closing_server(config, on_shutdown: Callable[[], None]):
    """A ``uvicorn.Server`` that calls ``on_shutdown`` as its graceful shutdown begins, before it
    waits for open connections (the event bus's ``close``: SSE streams end instead of running into
    ``timeout_graceful_shutdown``)."""
    import uvicorn

    class Server(uvicorn.Server):
        async def shutdown(self, sockets=None) -> None:
            on_shutdown()
            await super().shutdown(sockets)

    return Server(config)


def serve_cli(args) -> int:
    import uvicorn

    from quadtune.api.app import create_app

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    settings = settings_from_args(args)
    if settings.dask_scheduler:  # before the store's start-up logs, so the message is the only line
        from quadtune.jobs.dask_executor import check_scheduler_address

        check_scheduler_address(settings.dask_scheduler)
    if settings.database_url is None:
        problem = data_dir_problem(Path(settings.data_dir))
        if problem:
            print(f"quadtune: error: {problem}", file=sys.stderr)
            return EXIT_USAGE
        # one server per data folder (store.folder): held until this process exits, however it exits
        from quadtune.store.folder import lock_folder

        _held.append(lock_folder(Path(settings.data_dir)))
    if settings.viewer:  # one line and exit status 2, not a viewer on another port (viser moves silently)
        from quadtune.viewer.server import check_viewer_port

        check_viewer_port(settings.host, settings.viser_port)
    app = create_app(settings)
    # a short graceful window for slow requests (open SSE streams end at once: closing_server)
    config = uvicorn.Config(app, host=settings.host, port=settings.port, log_level="info",
                            timeout_graceful_shutdown=3, http=header_timeout_protocol(settings.timeout_header_s),
                            timeout_keep_alive=int(max(1, settings.timeout_keep_alive_s)),
                            h11_max_incomplete_event_size=HEADERS_MAX_BYTES,
                            limit_concurrency=fit_fd_limit(settings.limit_concurrency))
    return run_until_stopped(closing_server(config, app.state.manager.events.close))

"""Engine and sessions: SQLite in WAL mode with a busy timeout by default, any SQLAlchemy URL else.

Only the service process writes (workers send their results back to it); transactions are short.

Pool and threads (docs/service.md, "Load"): SQLite in WAL mode serves any number of readers beside
its one writer, so nothing is gained by making requests queue for a connection. Request handlers
run on ``REQUEST_THREADS`` threads (the service sets anyio's limiter to it) and the pool holds one
connection for each plus ``POOL_RESERVE`` for the job loop, the robustness studies and the viewer:
a request never waits for a connection while another thread sits idle, and SQLAlchemy's default
(5 + 10 overflow, 30-s timeout) is what made 60 readers time out. Should the pool still run dry
(code outside these threads), a checkout gives up after ``POOL_TIMEOUT_S`` and the API answers 503.
"""

from __future__ import annotations

from pathlib import Path

from sqlalchemy import Engine, create_engine, event, make_url
from sqlalchemy.exc import ArgumentError, DBAPIError
from sqlalchemy.orm import Session, sessionmaker

from quadtune.errors import ConfigError
from quadtune.store.migrations import migrate

BUSY_TIMEOUT_MS = 10_000
REQUEST_THREADS = 16  # 2 cores: more threads only add GIL contention, not throughput
POOL_RESERVE = 8
POOL_TIMEOUT_S = 5.0


def sqlite_url(data_dir: str | Path) -> str:
    path = Path(data_dir).resolve() / "quadtune.sqlite3"
    return f"sqlite:///{path}"


def make_engine(url: str, request_threads: int = REQUEST_THREADS) -> Engine:
    """An engine for ``url`` whose pool fits ``request_threads`` (above); on SQLite: WAL, busy
    timeout, foreign keys, synchronous=NORMAL."""
    is_sqlite = url.startswith("sqlite")
    kwargs: dict = {}
    if ":memory:" not in url and not url.rstrip("/").endswith("sqlite:"):  # a file or a server: a QueuePool
        kwargs.update(pool_size=request_threads + POOL_RESERVE, max_overflow=POOL_RESERVE,
                      pool_timeout=POOL_TIMEOUT_S, pool_pre_ping=not is_sqlite)
    if is_sqlite:
        kwargs["connect_args"] = {"check_same_thread": False, "timeout": BUSY_TIMEOUT_MS / 1000}
    engine = create_engine(url, **kwargs)
    if is_sqlite:

        @event.listens_for(engine, "connect")
        def _pragmas(dbapi_conn, _record):  # DB-API connection
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute(f"PRAGMA busy_timeout={BUSY_TIMEOUT_MS}")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.execute("PRAGMA foreign_keys=ON")
            cur.close()

    return engine


def open_store(url: str, request_threads: int = REQUEST_THREADS) -> tuple[Engine, sessionmaker[Session]]:
    """Engine + session factory, with the schema created or migrated to the current version.

    A URL that does not parse, names a dialect or driver that is not installed, or a database that
    cannot be opened is a ``ConfigError`` naming the URL (password hidden): it is the user's
    ``--database-url`` / ``QUADTUNE_DATABASE_URL``, and SQLAlchemy's own errors are tracebacks."""
    shown = _shown(url)
    try:
        engine = make_engine(url, request_threads)
    except (ArgumentError, ImportError) as exc:  # NoSuchModuleError is an ArgumentError
        raise ConfigError(f"database URL {shown}: {_first_line(exc)}") from None
    try:
        conn = engine.connect()
    except DBAPIError as exc:
        engine.dispose()
        raise ConfigError(f"cannot open the database {shown}: {_first_line(exc.orig or exc)}") from None
    try:
        with conn, conn.begin():
            migrate(conn)
    except DBAPIError as exc:  # a damaged file: "database disk image is malformed", "file is not a database"
        engine.dispose()
        raise ConfigError(f"the database {shown} is damaged ({_first_line(exc.orig or exc)}); restore it from "
                          "a backup, or move it aside and start anew (docs/service.md, \"Recovery\")") from None
    return engine, sessionmaker(engine, expire_on_commit=False)


def _shown(url: str) -> str:
    try:
        return make_url(url).render_as_string(hide_password=True)
    except ArgumentError:
        return repr(url)


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]

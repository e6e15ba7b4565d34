"""The data folder's own records, kept beside the SQLite database (docs/service.md, "One server
per data folder" and "Recovery"):

- ``quadtune.lock``: held (``flock``) by the one server that uses the folder, with its PID inside.
  Two servers on one folder both ran the same queued jobs (68 of 800 convergence rows were lost);
  a second one now exits with status 2 naming the folder and that PID. The kernel drops the lock
  when the holder dies, SIGKILL included, so a crash never leaves the folder locked.
- ``issued.log``: one line per id handed out (``jobs 17``), appended after the commit. With
  ``succeeded.log`` (the journal of successes) it says which ids the folder has seen, so a database
  that comes back empty or short (a 0-byte file, a lost write-ahead log, the wrong file restored)
  is refused instead of silently starting over at job 1 — and ids are never given twice, even
  when the database is lost and started anew.
"""

from __future__ import annotations

import contextlib
import logging
import os
from pathlib import Path
from typing import IO

from sqlalchemy import Engine, func, insert, select, text, update
from sqlalchemy.exc import DBAPIError

from quadtune.errors import ConfigError
from quadtune.store.models import Experiment, IdHighWater, Job

log = logging.getLogger("quadtune.store")
LOCK_NAME = "quadtune.lock"
ISSUED_NAME = "issued.log"
SUCCEEDED_NAME = "succeeded.log"
TABLES: dict[str, type[Job] | type[Experiment]] = {"jobs": Job, "experiments": Experiment}


def lock_folder(data_dir: Path) -> IO[str]:
    """Hold the folder's exclusive lock for this process's life (keep the returned file open), or
    ``ConfigError`` naming the folder and the PID that holds it."""
    import fcntl

    path = Path(data_dir) / LOCK_NAME
    f = open(path, "a+")  # noqa: SIM115  (held open: the lock lives as long as the file)
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.seek(0)
        holder = f.read().strip() or "unknown"
        f.close()
        raise ConfigError(f"the data folder {Path(data_dir).resolve()} is in use by another quadtune server "
                          f"(PID {holder}); stop it, or give this one another --data-dir") from None
    f.seek(0)
    f.truncate()
    f.write(f"{os.getpid()}\n")
    f.flush()
    return f


class IdRecord:
    """``issued.log``: the ids this folder's servers have handed out."""

    def __init__(self, data_dir: Path):
        self.path = Path(data_dir) / ISSUED_NAME
        self.succeeded = Path(data_dir) / SUCCEEDED_NAME

    def issued(self, table: str, ids: list[int]) -> None:
        if not ids:
            return
        try:
            with self.path.open("a") as f:
                f.write("".join(f"{table} {int(i)}\n" for i in ids))
        except OSError as exc:  # a record, not the data: never fail a submission over it
            log.warning("%s not written: %s", self.path, exc)

    def highest(self) -> dict[str, int]:
        """The highest id of each table the records know (0 when none)."""
        top = dict.fromkeys(TABLES, 0)
        with contextlib.suppress(OSError):
            for line in self.path.read_text().splitlines():
                table, _, value = line.partition(" ")
                if table in top and value.strip().isdigit():
                    top[table] = max(top[table], int(value))
        with contextlib.suppress(OSError):
            ids = [int(v) for v in self.succeeded.read_text().split() if v.isdigit()]
            top["jobs"] = max([top["jobs"], *ids])
        return top


def check_store(engine: Engine, data_dir: Path, *, start_anew: bool = False) -> None:
    """On start, against a SQLite database in ``data_dir``: SQLite's quick integrity check, then
    the database's id high-water marks against the folder's records. A damaged database, or one
    that has handed out fewer ids than the folder has seen, is a ``ConfigError`` (one line, exit
    status 2) saying how to recover; with ``start_anew`` a short database is accepted and its
    high-water marks raised to the records', so no id is given twice."""
    db = Path(data_dir).resolve() / "quadtune.sqlite3"
    try:
        with engine.connect() as conn:
            result = [r[0] for r in conn.execute(text("PRAGMA quick_check"))]
    except DBAPIError as exc:
        raise ConfigError(damaged(db, str(exc.orig or exc))) from None
    if result != ["ok"]:
        raise ConfigError(damaged(db, result[0] if result else "no answer"))
    records = IdRecord(data_dir).highest()
    with engine.begin() as conn:
        for table, model in TABLES.items():
            mark = conn.scalar(select(IdHighWater.last_id).where(IdHighWater.name == table)) or 0
            top = max(mark, conn.scalar(select(func.coalesce(func.max(model.id), 0))) or 0)
            if top >= records[table]:
                continue
            if not start_anew:
                raise ConfigError(
                    f"the database {db} has handed out {table} ids up to {top}, but this folder's records "
                    f"({ISSUED_NAME}, {SUCCEEDED_NAME}) show ids up to {records[table]}: it was emptied, damaged "
                    "or replaced. Restore it from a backup, or start anew with QUADTUNE_START_ANEW=1 (new ids "
                    "continue above the old ones; docs/service.md, \"Recovery\")")
            log.warning("starting anew: %s ids continue above %d (the folder's records)", table, records[table])
            if conn.scalar(select(IdHighWater.name).where(IdHighWater.name == table)) is None:
                conn.execute(insert(IdHighWater).values(name=table, last_id=records[table]))
            else:
                conn.execute(update(IdHighWater).where(IdHighWater.name == table).values(last_id=records[table]))


def damaged(db: Path, reason: str) -> str:
    first = (reason.strip().splitlines() or ["damaged"])[0][:200]
    return (f"the database {db} is damaged ({first}); restore it from a backup, or move it aside and start "
            "anew with QUADTUNE_START_ANEW=1 (docs/service.md, \"Recovery\")")

"""Explicit schema versioning: a ``schema_version`` table and an ordered list of migrations.

A new database runs every migration in order; an existing one runs those above its version. To
change the schema, append a function (never edit an old one) — e.g. ``ALTER TABLE jobs ADD ...`` —
and bump nothing else: ``SCHEMA_VERSION`` is the length of the list.
"""

from __future__ import annotations

from collections.abc import Callable

from sqlalchemy import Connection, inspect, select, text

from quadtune.store.models import Base, SchemaVersion


def _v1_initial(conn: Connection) -> None:
    """Version 1: every table of ``store.models`` as first released."""
    Base.metadata.create_all(conn)


def _add_column_if_missing(conn: Connection, table: str, column: str, ddl_type: str) -> None:
    # v1 is ``create_all`` of today's models, so a database created by this code already has it.
    if column not in {c["name"] for c in inspect(conn).get_columns(table)}:
        conn.execute(text(f"ALTER TABLE {table} ADD COLUMN {column} {ddl_type}"))


def _v2_steps_and_exit_reasons(conn: Connection) -> None:
    """Version 2 (exact early abandoning): ``jobs.steps_simulated`` (RK4 steps a run integrated)
    and ``evaluations.exit_reason`` (why each evaluation flight ended), both nullable."""
    _add_column_if_missing(conn, "jobs", "steps_simulated", "INTEGER")
    _add_column_if_missing(conn, "evaluations", "exit_reason", "VARCHAR(16)")


MIGRATIONS: list[Callable[[Connection], None]] = [_v1_initial, _v2_steps_and_exit_reasons]
SCHEMA_VERSION = len(MIGRATIONS)


def current_version(conn: Connection) -> int:
    if not inspect(conn).has_table("schema_version"):
        return 0
    v = conn.execute(select(SchemaVersion.version)).scalar()
    return int(v or 0)


def migrate(conn: Connection) -> int:
    """Bring the schema up to ``SCHEMA_VERSION``; returns the version it was at before."""
    before = current_version(conn)
    if before > SCHEMA_VERSION:
        raise RuntimeError(f"database schema {before} is newer than this code's {SCHEMA_VERSION}")
    for version in range(before + 1, SCHEMA_VERSION + 1):
        MIGRATIONS[version - 1](conn)
        conn.execute(SchemaVersion.__table__.delete())
        conn.execute(SchemaVersion.__table__.insert().values(version=version))
    return before

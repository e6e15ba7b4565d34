"""The store's schema, versioned with Alembic: revisions ship with the package (``store/alembic``)
and ``open_store`` runs ``upgrade head`` on start.

- A new database runs every revision from ``0001`` (the v1 schema, frozen as first released).
- A database made before Alembic (a ``schema_version`` table at 1, or at 2 after the short-lived
  hand-written v2 of commit 59a355f) is stamped at the matching revision first, then upgraded.
- A schema change is a new file in ``alembic/versions`` whose ``down_revision`` is the current head
  (there is always exactly one head; tests/test_migrations.py checks it, and that the revisions
  build exactly what ``store.models`` declares).
"""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Connection, inspect, text

SCRIPT_LOCATION = Path(__file__).resolve().parent / "alembic"
V1_REVISION = "0001"  # what a pre-Alembic database at schema_version 1 is
PRE_ALEMBIC = {1: "0001", 2: "0002"}  # the hand-rolled schema_version → the revision with the same DDL


def alembic_config(conn: Connection | None = None) -> Config:
    """An Alembic config for the packaged scripts, bound to ``conn`` (no alembic.ini needed)."""
    cfg = Config()
    cfg.set_main_option("script_location", str(SCRIPT_LOCATION))
    cfg.attributes["connection"] = conn
    return cfg


def head_revision() -> str:
    """The one head of the revision graph (``RuntimeError`` if a merge left two)."""
    heads = ScriptDirectory.from_config(alembic_config()).get_heads()
    if len(heads) != 1:
        raise RuntimeError(f"the store's migrations have {len(heads)} heads: {', '.join(heads)}")
    return heads[0]


def current_revision(conn: Connection) -> str | None:
    """The revision the database is at (for a pre-Alembic database: the revision its
    ``schema_version`` corresponds to, ``PRE_ALEMBIC``); None if it is empty."""
    rev = MigrationContext.configure(conn).get_current_revision()
    if rev is None and inspect(conn).has_table("schema_version"):
        version = conn.execute(text("SELECT version FROM schema_version")).scalar()
        if version not in PRE_ALEMBIC:
            raise RuntimeError(f"unknown pre-Alembic schema version {version!r}")
        return PRE_ALEMBIC[version]
    return rev


def migrate(conn: Connection) -> str | None:
    """Bring the schema to the head revision; returns the revision it was at before (None: empty)."""
    before = current_revision(conn)
    known = {s.revision for s in ScriptDirectory.from_config(alembic_config()).walk_revisions()}
    if before is not None and before not in known:
        raise RuntimeError(f"database schema {before} is newer than this code's (head {head_revision()})")
    cfg = alembic_config(conn)
    if before is not None and MigrationContext.configure(conn).get_current_revision() is None:
        command.stamp(cfg, before)  # a pre-Alembic database: record where it is, then upgrade
    command.upgrade(cfg, "head")
    return before

"""The store's Alembic revisions: one head, v1 frozen as first released, an upgrade from a real v1
file, and revisions that build exactly what ``store.models`` declares."""

from __future__ import annotations

import shutil
import sqlite3
from pathlib import Path

from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import create_engine, text

from quadtune.store import head_revision, open_store
from quadtune.store import repository as repo
from quadtune.store.migrations import V1_REVISION, alembic_config
from quadtune.store.models import Base

# made by the code of commit a58a401 (before Alembic): see tests/data/make_store_v1.py
V1_FILE = Path(__file__).parent / "data" / "store-v1-a58a401.sqlite3"


def _ddl(path: Path) -> dict[str, str]:
    with sqlite3.connect(path) as db:
        rows = db.execute("SELECT name, sql FROM sqlite_master WHERE sql IS NOT NULL AND name != 'alembic_version'")
        return {name: " ".join(sql.split()) for name, sql in rows}


def test_exactly_one_head():
    heads = ScriptDirectory.from_config(alembic_config()).get_heads()
    assert heads == [head_revision()], heads


def test_revision_0001_is_the_v1_schema(tmp_path):
    """Revision 0001 on an empty file writes the same DDL, table by table, as the v1 code did."""
    path = tmp_path / "v1.sqlite3"
    engine = create_engine(f"sqlite:///{path}")
    with engine.begin() as conn:
        command.upgrade(alembic_config(conn), V1_REVISION)
    engine.dispose()
    assert _ddl(path) == _ddl(V1_FILE)


def test_upgrade_a_v1_database_keeps_its_data(tmp_path):
    path = tmp_path / "old.sqlite3"
    shutil.copy(V1_FILE, path)
    engine, factory = open_store(f"sqlite:///{path}")
    with engine.connect() as c:
        assert c.execute(text("SELECT version_num FROM alembic_version")).scalar() == head_revision()
    with factory() as s:
        jobs, total = repo.list_jobs(s, newest_first=False)
        assert total == 3 and [j.status for j in jobs] == ["succeeded", "cancelled", "queued"]
        done = repo.job_dict(s, jobs[0])
        assert len(done["gains"]) == 18 and done["best_cost"] > 0
        assert {repo.job_dict(s, j)["engine_version"] for j in jobs} == {1}  # revision 0007's default
        # revision 0009: each old job flew the paper model, and its config now says so
        from quadtune import QuadParams
        assert all(repo.job_dict(s, j)["config"]["vehicle"] == QuadParams().to_dict() for j in jobs)
        assert len(repo.convergence(s, [jobs[0].id])) == 2 and len(repo.evaluations(s, [jobs[0].id])) == 6
        assert repo.trajectory_blob(s, jobs[0].id, "step", False)
    engine.dispose()
    engine, _ = open_store(f"sqlite:///{path}")  # reopening: already at head, nothing to do
    engine.dispose()


def test_revisions_build_what_the_models_declare(tmp_path):
    """A model change without a revision (or a revision without the model change) fails here."""
    engine, _ = open_store(f"sqlite:///{tmp_path / 'new.sqlite3'}")
    with engine.connect() as conn:
        diff = compare_metadata(MigrationContext.configure(conn, opts={"compare_type": True}), Base.metadata)
    engine.dispose()
    assert diff == []

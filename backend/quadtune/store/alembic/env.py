"""The Alembic environment of the quadtune store, run by ``quadtune.store.migrations``.

It only ever migrates the connection it is handed (``config.attributes["connection"]``): the
service's own engine, inside the transaction ``open_store`` opened. ``target_metadata`` is the live
models', so that ``alembic revision --autogenerate`` (and tests/test_migrations.py) can compare them
with what the revisions build.
"""

from __future__ import annotations

from alembic import context

from quadtune.store.models import Base

connection = context.config.attributes["connection"]
context.configure(
    connection=connection,
    target_metadata=Base.metadata,
    render_as_batch=True,  # SQLite cannot ALTER most things: batch mode copies the table instead
    compare_type=True,
)
with context.begin_transaction():
    context.run_migrations()

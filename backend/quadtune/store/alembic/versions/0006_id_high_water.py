"""Ids are never given twice: ``id_high_water`` holds the highest id ``jobs`` and ``experiments``
have handed out (``repository.next_id``), seeded with the ids a database already holds. SQLite
reuses max(id) + 1, so a deleted newest job's id went to the next job.

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-17
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0006"
down_revision = "0005"
branch_labels = None
depends_on = None


def upgrade() -> None:
    table = op.create_table(
        "id_high_water",
        sa.Column("name", sa.String(length=40), primary_key=True),
        sa.Column("last_id", sa.Integer(), nullable=False),
    )
    conn = op.get_bind()
    rows = [{"name": name, "last_id": conn.execute(sa.text(f"SELECT coalesce(max(id), 0) FROM {name}")).scalar()}
            for name in ("jobs", "experiments")]
    op.bulk_insert(table, rows)


def downgrade() -> None:
    op.drop_table("id_high_water")

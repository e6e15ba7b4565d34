"""The dashboard as an experiment tracker: ``jobs.tags`` (a JSON list of short strings),
``jobs.notes`` and ``experiments.notes`` (free text), all nullable and editable after submission
(``PATCH /api/jobs/{id}``, ``PATCH /api/experiments/{id}``). Rows made before this revision have
none (the API reports ``[]`` and ``""``).

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-14
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0005"
down_revision = "0004"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("jobs") as batch:
        batch.add_column(sa.Column("tags", sa.JSON(), nullable=True))
        batch.add_column(sa.Column("notes", sa.Text(), nullable=True))
    with op.batch_alter_table("experiments") as batch:
        batch.add_column(sa.Column("notes", sa.Text(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("experiments") as batch:
        batch.drop_column("notes")
    with op.batch_alter_table("jobs") as batch:
        batch.drop_column("notes")
        batch.drop_column("tags")

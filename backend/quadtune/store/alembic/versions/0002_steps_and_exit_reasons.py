"""Exact early abandoning: ``jobs.steps_simulated`` (RK4 steps a run integrated, lower with
pruning) and ``evaluations.exit_reason`` (``ExitReason.label`` of each evaluation flight). Both
nullable: jobs finished before this revision have neither. (Was schema_version 2 of commit 59a355f.)

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-14
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("jobs") as batch:
        batch.add_column(sa.Column("steps_simulated", sa.Integer(), nullable=True))
    with op.batch_alter_table("evaluations") as batch:
        batch.add_column(sa.Column("exit_reason", sa.String(16), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("evaluations") as batch:
        batch.drop_column("exit_reason")
    with op.batch_alter_table("jobs") as batch:
        batch.drop_column("steps_simulated")

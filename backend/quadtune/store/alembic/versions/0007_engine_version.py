"""``jobs.engine_version``: the version of the numbers (``quadtune.version.ENGINE_VERSION``) of the
code that made each job, so that a comparison never pools runs of two engines as one problem and a
resumed run never mixes them. Jobs stored before this revision were made by engine 1 (today's RK4
kernel), which the server default gives them.

Revision ID: 0007
Revises: 0006
Create Date: 2026-12-22
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0007"
down_revision = "0006"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("jobs") as batch:
        batch.add_column(sa.Column("engine_version", sa.Integer(), nullable=False, server_default="1"))


def downgrade() -> None:
    with op.batch_alter_table("jobs") as batch:
        batch.drop_column("engine_version")

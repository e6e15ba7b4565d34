"""``jobs.lease_owner`` and ``jobs.lease_expires``: the server running a job holds a lease on it,
renewed by its job loop; another server sharing the database takes over only a job whose lease has
expired (a dead peer's), never a live one's (docs/service.md, "Several servers, one database").
Jobs stored before this revision have no lease.

Revision ID: 0008
Revises: 0007
Create Date: 2026-12-22
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0008"
down_revision = "0007"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("jobs") as batch:
        batch.add_column(sa.Column("lease_owner", sa.String(length=80), nullable=True))
        batch.add_column(sa.Column("lease_expires", sa.DateTime(timezone=True), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("jobs") as batch:
        batch.drop_column("lease_expires")
        batch.drop_column("lease_owner")

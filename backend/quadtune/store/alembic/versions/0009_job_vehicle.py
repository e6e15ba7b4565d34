"""Jobs' configs name their vehicle: ``config["vehicle"]``, the ``quadtune.QuadParams`` fields
with the model's choices (docs/engine.md, "The vehicle model"). Every job stored before this
revision flew the paper model — eq. 1 as printed, the lever reading, ideal actuators, Table 1 —
which this revision writes into its config, so that its set-up names it like a new job's.

The vehicle is written as literal values, not read from ``quadtune.model``: a revision must keep
meaning what it meant when it was written.

Revision ID: 0009
Revises: 0008
Create Date: 2026-12-22
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0009"
down_revision = "0008"
branch_labels = None
depends_on = None

PAPER_VEHICLE = {
    "m": 1.0, "L": 0.25, "g": 9.81, "Ix": 0.02, "Iy": 0.02, "Iz": 0.04, "Kx": 0.1, "Ky": 0.1, "Kz": 0.2,
    "c_min": 0.1, "attitude_input": "lever", "dynamics": "paper", "rotors": None,
}

jobs = sa.table("jobs", sa.column("id", sa.Integer), sa.column("config", sa.JSON))


def upgrade() -> None:
    bind = op.get_bind()
    for job_id, config in bind.execute(sa.select(jobs.c.id, jobs.c.config)).all():
        if isinstance(config, dict) and "vehicle" not in config:
            bind.execute(jobs.update().where(jobs.c.id == job_id).values(config={**config, "vehicle": PAPER_VEHICLE}))


def downgrade() -> None:
    bind = op.get_bind()
    for job_id, config in bind.execute(sa.select(jobs.c.id, jobs.c.config)).all():
        if isinstance(config, dict) and config.get("vehicle") == PAPER_VEHICLE:
            bind.execute(jobs.update().where(jobs.c.id == job_id).values(
                config={k: v for k, v in config.items() if k != "vehicle"}))

"""v1: the schema as released before Alembic (commit a58a401, ``schema_version`` = 1).

Frozen: every column is written out here, never read from the live models or from
``quadtune.names``, so editing a metric or a model can not change what version 1 means. A database
made by that code is stamped at this revision on first open (``quadtune.store.migrations``).

Revision ID: 0001
Revises:
Create Date: 2026-12-14
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None

# results: the 18 gains, [kp, ki, kd] per axis x, y, z, phi, theta, psi
V1_GAIN_COLUMNS = (
    "kp_x", "ki_x", "kd_x", "kp_y", "ki_y", "kd_y", "kp_z", "ki_z", "kd_z",
    "kp_phi", "ki_phi", "kd_phi", "kp_theta", "ki_theta", "kd_theta", "kp_psi", "ki_psi", "kd_psi",
)
# evaluations: the metrics, then the five step figures per position axis
V1_METRIC_COLUMNS = (
    "rmse", "mae", "iae", "itae", "control_effort",
    "overshoot_pct_x", "settling_time_s_x", "settling_time_5pct_s_x", "rise_time_s_x", "steady_state_error_x",
    "overshoot_pct_y", "settling_time_s_y", "settling_time_5pct_s_y", "rise_time_s_y", "steady_state_error_y",
    "overshoot_pct_z", "settling_time_s_z", "settling_time_5pct_s_z", "rise_time_s_z", "steady_state_error_z",
)


def _job_fk() -> sa.ForeignKeyConstraint:
    return sa.ForeignKeyConstraint(["job_id"], ["jobs.id"], ondelete="CASCADE")


def upgrade() -> None:
    op.create_table(
        "schema_version",
        sa.Column("version", sa.Integer(), nullable=False),
        sa.PrimaryKeyConstraint("version"),
    )
    op.create_table(
        "experiments",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(200), nullable=False),
        sa.Column("preset", sa.String(40), nullable=True),
        sa.Column("config", sa.JSON(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("id"),
    )
    op.create_table(
        "jobs",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("experiment_id", sa.Integer(), nullable=True),
        sa.Column("label", sa.String(200), nullable=False),
        sa.Column("status", sa.String(16), nullable=False),
        sa.Column("algorithm", sa.String(40), nullable=False),
        sa.Column("scenario", sa.String(40), nullable=False),
        sa.Column("scenarios", sa.JSON(), nullable=False),
        sa.Column("population", sa.Integer(), nullable=False),
        sa.Column("iterations", sa.Integer(), nullable=False),
        sa.Column("seed", sa.Integer(), nullable=False),
        sa.Column("wind_seeds", sa.JSON(), nullable=False),
        sa.Column("alpha", sa.Float(), nullable=False),
        sa.Column("duration", sa.Float(), nullable=True),
        sa.Column("hyper", sa.JSON(), nullable=False),
        sa.Column("lower", sa.JSON(), nullable=False),
        sa.Column("upper", sa.JSON(), nullable=False),
        sa.Column("config", sa.JSON(), nullable=False),
        sa.Column("code_version", sa.String(80), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("started_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("finished_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("iteration", sa.Integer(), nullable=False),
        sa.Column("evaluations", sa.Integer(), nullable=False),
        sa.Column("elapsed_s", sa.Float(), nullable=False),
        sa.Column("best_cost", sa.Float(), nullable=True),
        sa.Column("error", sa.Text(), nullable=True),
        sa.Column("attempts", sa.Integer(), nullable=False),
        sa.PrimaryKeyConstraint("id"),
        sa.ForeignKeyConstraint(["experiment_id"], ["experiments.id"], ondelete="CASCADE"),
    )
    for col in ("experiment_id", "status", "algorithm", "scenario"):
        op.create_index(f"ix_jobs_{col}", "jobs", [col])
    op.create_table(
        "convergence",
        sa.Column("job_id", sa.Integer(), nullable=False),
        sa.Column("iteration", sa.Integer(), nullable=False),
        sa.Column("best_cost", sa.Float(), nullable=False),
        sa.Column("mean_cost", sa.Float(), nullable=False),
        sa.Column("evaluations", sa.Integer(), nullable=False),
        sa.Column("elapsed_s", sa.Float(), nullable=False),
        sa.PrimaryKeyConstraint("job_id", "iteration"),
        _job_fk(),
    )
    op.create_table(
        "results",
        sa.Column("job_id", sa.Integer(), nullable=False),
        sa.Column("best_cost", sa.Float(), nullable=False),
        sa.Column("evaluations", sa.Integer(), nullable=False),
        sa.Column("elapsed_s", sa.Float(), nullable=False),
        *[sa.Column(name, sa.Float(), nullable=False) for name in V1_GAIN_COLUMNS],
        sa.PrimaryKeyConstraint("job_id"),
        _job_fk(),
    )
    op.create_table(
        "evaluations",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("job_id", sa.Integer(), nullable=False),
        sa.Column("scenario", sa.String(40), nullable=False),
        sa.Column("wind", sa.Boolean(), nullable=False),
        sa.Column("wind_seed", sa.Integer(), nullable=True),
        sa.Column("diverged", sa.Boolean(), nullable=False),
        *[sa.Column(name, sa.Float(), nullable=True) for name in V1_METRIC_COLUMNS],
        sa.PrimaryKeyConstraint("id"),
        sa.UniqueConstraint("job_id", "scenario", "wind", name="uq_evaluation"),
        _job_fk(),
    )
    op.create_index("ix_evaluations_job_id", "evaluations", ["job_id"])
    op.create_table(
        "trajectories",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("job_id", sa.Integer(), nullable=False),
        sa.Column("scenario", sa.String(40), nullable=False),
        sa.Column("wind", sa.Boolean(), nullable=False),
        sa.Column("data", sa.LargeBinary(), nullable=False),
        sa.PrimaryKeyConstraint("id"),
        sa.UniqueConstraint("job_id", "scenario", "wind", name="uq_trajectory"),
        _job_fk(),
    )
    op.create_index("ix_trajectories_job_id", "trajectories", ["job_id"])
    op.create_table(
        "checkpoints",
        sa.Column("job_id", sa.Integer(), nullable=False),
        sa.Column("iteration", sa.Integer(), nullable=False),
        sa.Column("state", sa.Text(), nullable=False),
        sa.Column("saved_at", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("job_id"),
        _job_fk(),
    )
    op.execute("INSERT INTO schema_version (version) VALUES (1)")


def downgrade() -> None:
    for table in ("checkpoints", "trajectories", "evaluations", "results", "convergence", "jobs", "experiments",
                  "schema_version"):
        op.drop_table(table)

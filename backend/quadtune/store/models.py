"""The tables (SQLAlchemy 2 declarative): experiments, jobs, convergence rows, results, evaluations,
trajectories and checkpoints.

Gains and metrics are typed numeric columns named after ``GAIN_NAMES`` and ``METRIC_FIELDS`` so
that SQL (and any SQL tool) can sort, filter and aggregate them; configuration that is only ever
read back whole (scenario specs, bounds, hyper-parameters) is JSON.

These classes are the *current* schema; the database gets there through the Alembic revisions in
``store/alembic/versions`` (``store.migrations``). Change a table here only together with a new
revision — tests/test_migrations.py fails when the two disagree.
"""

from __future__ import annotations

from datetime import UTC, datetime
from typing import TYPE_CHECKING

from sqlalchemy import (
    JSON,
    Boolean,
    Column,
    DateTime,
    Float,
    ForeignKey,
    Integer,
    LargeBinary,
    String,
    Table,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column

from quadtune.names import GAIN_NAMES, METRIC_FIELDS
from quadtune.store.status import FINISHED, JobStatus

# SQLite's INTEGER, the type of every id column: a larger id names no row, and must not reach a
# query (it would overflow). The API refuses such ids with a 404/422 naming the field.
ID_MAX = 2**63 - 1

__all__ = ["FINISHED", "JobStatus"]  # re-exported: the status column's vocabulary


def utcnow() -> datetime:
    return datetime.now(UTC)


class Base(DeclarativeBase):
    pass


class IdHighWater(Base):
    """The highest id each table (``jobs``, ``experiments``) has handed out (revision 0006). SQLite
    gives a new row max(id) + 1, so deleting the newest job gave its id to the next one, and every
    link, export or report naming it silently meant another run; ``repository.next_id`` counts
    from here instead, so an id is never given twice."""

    __tablename__ = "id_high_water"
    name: Mapped[str] = mapped_column(String(40), primary_key=True)
    last_id: Mapped[int] = mapped_column(Integer)


class Experiment(Base):
    __tablename__ = "experiments"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    preset: Mapped[str | None] = mapped_column(String(40), nullable=True)
    config: Mapped[dict] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    notes: Mapped[str | None] = mapped_column(Text, nullable=True)  # schema version 3


class Job(Base):
    __tablename__ = "jobs"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    experiment_id: Mapped[int | None] = mapped_column(
        ForeignKey("experiments.id", ondelete="CASCADE"), nullable=True, index=True
    )
    label: Mapped[str] = mapped_column(String(200), default="")
    status: Mapped[str] = mapped_column(String(16), index=True, default=JobStatus.QUEUED)  # a JobStatus
    algorithm: Mapped[str] = mapped_column(String(40), index=True)
    scenario: Mapped[str] = mapped_column(String(40), index=True)  # first tuning scenario's name
    scenarios: Mapped[list] = mapped_column(JSON)
    population: Mapped[int] = mapped_column(Integer)
    iterations: Mapped[int] = mapped_column(Integer)
    seed: Mapped[int] = mapped_column(Integer)
    wind_seeds: Mapped[list] = mapped_column(JSON)
    alpha: Mapped[float] = mapped_column(Float)
    duration: Mapped[float | None] = mapped_column(Float, nullable=True)
    hyper: Mapped[dict] = mapped_column(JSON)
    lower: Mapped[list] = mapped_column(JSON)
    upper: Mapped[list] = mapped_column(JSON)
    config: Mapped[dict] = mapped_column(JSON)
    code_version: Mapped[str] = mapped_column(String(80))
    # ``quadtune.version.ENGINE_VERSION`` of the code that made the job (revision 0007; older jobs: 1)
    engine_version: Mapped[int] = mapped_column(Integer, default=1, server_default="1")
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    started_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    iteration: Mapped[int] = mapped_column(Integer, default=0)  # completed iterations
    evaluations: Mapped[int] = mapped_column(Integer, default=0)
    elapsed_s: Mapped[float] = mapped_column(Float, default=0.0)
    best_cost: Mapped[float | None] = mapped_column(Float, nullable=True)
    error: Mapped[str | None] = mapped_column(Text, nullable=True)
    attempts: Mapped[int] = mapped_column(Integer, default=0)
    # the server running it (revision 0008): its owner id and when the lease lapses unless renewed
    lease_owner: Mapped[str | None] = mapped_column(String(80), nullable=True, default=None)
    lease_expires: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True, default=None)
    # RK4 steps the run integrated (``TuneResult.steps_simulated``; lower with exact pruning).
    # Null for jobs finished before Alembic revision 0002.
    steps_simulated: Mapped[int | None] = mapped_column(Integer, nullable=True)
    # What people write about a run after the fact (schema version 3): short tags and free notes.
    tags: Mapped[list | None] = mapped_column(JSON, nullable=True)
    notes: Mapped[str | None] = mapped_column(Text, nullable=True)


class ConvergenceRow(Base):
    __tablename__ = "convergence"
    job_id: Mapped[int] = mapped_column(ForeignKey("jobs.id", ondelete="CASCADE"), primary_key=True)
    iteration: Mapped[int] = mapped_column(Integer, primary_key=True)  # 0-based
    best_cost: Mapped[float] = mapped_column(Float)
    mean_cost: Mapped[float] = mapped_column(Float)
    evaluations: Mapped[int] = mapped_column(Integer)
    elapsed_s: Mapped[float] = mapped_column(Float)


results_table = Table(
    "results",
    Base.metadata,
    Column("job_id", Integer, ForeignKey("jobs.id", ondelete="CASCADE"), primary_key=True),
    Column("best_cost", Float, nullable=False),
    Column("evaluations", Integer, nullable=False),
    Column("elapsed_s", Float, nullable=False),
    *[Column(name, Float, nullable=False) for name in GAIN_NAMES],
)


class Result(Base):
    """The best gains (18 numeric columns, ``GAIN_NAMES``) and cost of a succeeded job."""

    __table__ = results_table
    if TYPE_CHECKING:  # the fixed columns, for the type checker (the table above is the schema)
        job_id: Mapped[int]
        best_cost: Mapped[float]
        evaluations: Mapped[int]
        elapsed_s: Mapped[float]

    @property
    def gains(self) -> list[float]:
        return [float(getattr(self, n)) for n in GAIN_NAMES]


evaluations_table = Table(
    "evaluations",
    Base.metadata,
    Column("id", Integer, primary_key=True),
    Column("job_id", Integer, ForeignKey("jobs.id", ondelete="CASCADE"), nullable=False, index=True),
    Column("scenario", String(40), nullable=False),
    Column("wind", Boolean, nullable=False),
    Column("wind_seed", Integer, nullable=True),
    Column("diverged", Boolean, nullable=False),
    # ``ExitReason.label`` of the flight ("completed", "non_finite", "tilt", "too_far"); null before 0002.
    Column("exit_reason", String(16), nullable=True),
    *[Column(name, Float, nullable=True) for name in METRIC_FIELDS],
    UniqueConstraint("job_id", "scenario", "wind", name="uq_evaluation"),
)


class EvaluationRow(Base):
    """Metrics of a job's best gains on one scenario × wind setting (``METRIC_FIELDS`` columns)."""

    __table__ = evaluations_table
    if TYPE_CHECKING:  # the fixed columns, for the type checker (the table above is the schema)
        id: Mapped[int]
        job_id: Mapped[int]
        scenario: Mapped[str]
        wind: Mapped[bool]
        wind_seed: Mapped[int | None]
        diverged: Mapped[bool]
        exit_reason: Mapped[str | None]

    def to_dict(self) -> dict:
        """Keyed by ``EVALUATION_FIELDS``, in that order."""
        out: dict = {"scenario": self.scenario, "wind": bool(self.wind), "wind_seed": self.wind_seed,
               "diverged": bool(self.diverged), "exit_reason": self.exit_reason}
        out.update({name: getattr(self, name) for name in METRIC_FIELDS})
        return out


#: The keys of ``EvaluationRow.to_dict`` (an export's columns even when it has no rows).
EVALUATION_FIELDS = ("scenario", "wind", "wind_seed", "diverged", "exit_reason", *METRIC_FIELDS)


class TrajectoryRow(Base):
    """A ``Trajectory.to_bytes()`` blob (float32, delta-coded, byte-shuffled, zlib; older rows: npz)."""

    __tablename__ = "trajectories"
    __table_args__ = (UniqueConstraint("job_id", "scenario", "wind", name="uq_trajectory"),)
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    job_id: Mapped[int] = mapped_column(ForeignKey("jobs.id", ondelete="CASCADE"), index=True)
    scenario: Mapped[str] = mapped_column(String(40))
    wind: Mapped[bool] = mapped_column(Boolean)
    data: Mapped[bytes] = mapped_column(LargeBinary)


class Analysis(Base):
    """An analysis of a job's best gains (docs/engine.md): ``kind`` "stability" (stored with every
    succeeded job) or "robustness" (a Monte Carlo study asked for over the API, run in the
    background). ``summary`` is what lists show; ``data`` the per-sample arrays of a study."""

    __tablename__ = "analyses"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    job_id: Mapped[int] = mapped_column(ForeignKey("jobs.id", ondelete="CASCADE"), index=True)
    kind: Mapped[str] = mapped_column(String(16))  # an AnalysisKind
    status: Mapped[str] = mapped_column(String(16), default=JobStatus.QUEUED)  # a JobStatus
    config: Mapped[dict] = mapped_column(JSON)
    summary: Mapped[dict | None] = mapped_column(JSON, nullable=True)
    data: Mapped[dict | None] = mapped_column(JSON, nullable=True)
    error: Mapped[str | None] = mapped_column(Text, nullable=True)
    code_version: Mapped[str] = mapped_column(String(80))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)


class Checkpoint(Base):
    """The latest optimizer ``state_dict()`` of a job (JSON text: floats round-trip exactly)."""

    __tablename__ = "checkpoints"
    job_id: Mapped[int] = mapped_column(ForeignKey("jobs.id", ondelete="CASCADE"), primary_key=True)
    iteration: Mapped[int] = mapped_column(Integer)  # completed iterations in the state
    state: Mapped[str] = mapped_column(Text)
    saved_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)

"""The store on a real SQLite file: schema revision, WAL, claims, resume bookkeeping, viewer source."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from alembic import command
from sqlalchemy import create_engine, inspect, text

from quadtune.evaluation import METRIC_FIELDS
from quadtune.jobs import normalize_config
from quadtune.sim.trajectory import Trajectory
from quadtune.store import head_revision, open_store, sqlite_url
from quadtune.store import repository as repo
from quadtune.store.migrations import alembic_config
from quadtune.store.viewer_source import StoreViewerSource


def _store(tmp_path):
    return open_store(sqlite_url(tmp_path))


def test_schema_wal_and_typed_columns(tmp_path):
    engine, _ = _store(tmp_path)
    with engine.connect() as c:
        assert c.execute(text("PRAGMA journal_mode")).scalar() == "wal"
        assert c.execute(text("SELECT version_num FROM alembic_version")).scalar() == head_revision()
        cols = {r[1]: r[2] for r in c.execute(text("PRAGMA table_info(results)"))}
        assert cols["kp_x"] == "FLOAT" and cols["kd_psi"] == "FLOAT"
        ecols = {r[1]: r[2] for r in c.execute(text("PRAGMA table_info(evaluations)"))}
        assert all(ecols[m] == "FLOAT" for m in METRIC_FIELDS)
    engine.dispose()
    engine, _ = _store(tmp_path)  # reopening migrates nothing and keeps the version
    with engine.connect() as c:
        assert c.execute(text("SELECT version_num FROM alembic_version")).all() == [(head_revision(),)]


def test_v1_database_gains_steps_and_exit_reason_columns(tmp_path):
    """Revision 0002 adds jobs.steps_simulated and evaluations.exit_reason to a version-1 file (the
    real v1 file made by the code before Alembic: tests/data/store-v1-a58a401.sqlite3)."""
    path = tmp_path / "quadtune.sqlite3"
    shutil.copy(Path(__file__).parent / "data" / "store-v1-a58a401.sqlite3", path)
    engine, _ = _store(tmp_path)
    with engine.connect() as c:
        assert c.execute(text("SELECT version_num FROM alembic_version")).scalar() == head_revision()
        assert "steps_simulated" in {r[1] for r in c.execute(text("PRAGMA table_info(jobs)"))}
        assert "exit_reason" in {r[1] for r in c.execute(text("PRAGMA table_info(evaluations)"))}
    engine.dispose()


def test_pre_alembic_v2_database_is_stamped_then_upgraded(tmp_path):
    """A file at the hand-written schema_version 2 (commit 59a355f) already has 0002's columns."""
    engine = create_engine(sqlite_url(tmp_path))
    with engine.begin() as c:
        command.upgrade(alembic_config(c), "0002")
        c.execute(text("DROP TABLE alembic_version"))
        c.execute(text("UPDATE schema_version SET version = 2"))
    engine.dispose()
    engine, _ = _store(tmp_path)
    with engine.connect() as c:
        assert c.execute(text("SELECT version_num FROM alembic_version")).scalar() == head_revision()
        assert "steps_simulated" in {r[1] for r in c.execute(text("PRAGMA table_info(jobs)"))}
        assert not inspect(c).has_table("schema_version")
    engine.dispose()


def test_claim_order_and_resume_drops_rows_past_checkpoint(tmp_path):
    _, factory = _store(tmp_path)
    cfg = normalize_config("pso", ["step"], 8, 10, 1)
    with factory.begin() as s:
        a = repo.create_job(s, cfg, code_version="x").id
        b = repo.create_job(s, cfg, code_version="x").id
    with factory.begin() as s:
        job, state = repo.claim_next(s)
        assert job.id == a and state is None and job.attempts == 1
        rows = [{"iteration": i, "best_cost": 10.0 - i, "mean_cost": 20.0, "evaluations": 8 * (i + 1),
                 "elapsed_s": 0.1 * i} for i in range(6)]
        repo.record_progress(s, a, rows)
        repo.save_checkpoint(s, a, 4, json.dumps({"nfev": 32, "elapsed_s": 0.3}))
    with factory.begin() as s:  # crash: the job is requeued, claimed again, rows 4 and 5 go
        assert repo.requeue_running(s) == [a]
    with factory.begin() as s:
        job, state = repo.claim_next(s)
        assert job.id == a and state == {"nfev": 32, "elapsed_s": 0.3} and job.attempts == 2
        assert job.iteration == 4 and job.evaluations == 32
        assert [r.iteration for r in repo.convergence(s, [a])] == [0, 1, 2, 3]
    with factory.begin() as s:
        assert repo.claim_next(s)[0].id == b
        assert repo.claim_next(s) is None


def test_viewer_source_lists_only_jobs_with_trajectories(tmp_path):
    from quadtune import simulate

    _, factory = _store(tmp_path)
    cfg = normalize_config("fpa", ["step"], 8, 2, 0)
    with factory.begin() as s:
        a = repo.create_job(s, cfg, code_version="x").id
        repo.create_job(s, cfg, code_version="x")
        repo.claim_next(s)
    traj = Trajectory.from_result(simulate([2.0, 0.1, 1.5] * 2 + [6.0, 1.0, 3.0] + [1.5, 0.2, 0.5] * 3, "step"))
    result = {"gains": [1.0] * 18, "cost": 1.5, "evaluations": 16, "elapsed_s": 0.1}
    evals = [{"scenario": "step", "wind": False, "wind_seed": None, "diverged": False, "rmse": 0.1}]
    with factory.begin() as s:
        assert repo.record_success(s, a, result, evals, [("step", False, traj.to_bytes())])
    src = StoreViewerSource(factory)
    listed = src.list_jobs()
    assert [j["id"] for j in listed] == [a]
    assert listed[0]["trajectories"] == [{"scenario": "step", "wind": False}] and listed[0]["status"] == "succeeded"
    loaded = src.load(a, "step", False)
    assert loaded is not None and loaded.position.shape == traj.position.shape
    assert src.load(a, "circle", False) is None


def test_ids_of_deleted_jobs_and_experiments_are_never_given_again(tmp_path):
    """SQLite hands out max(id) + 1, so deleting the newest job made the next one "job 7" again:
    links (/viewer?jobs=7, /api/compare?jobs=…), exported CSVs and reports naming job 7 then
    silently meant another run. Ids only ever grow, across restarts too; a v1 file's counters
    start past the ids it already holds."""
    cfg = normalize_config("pso", ["step"], 8, 10, 1)
    _, factory = _store(tmp_path)
    with factory.begin() as s:
        exp = repo.create_experiment(s, "first", None, {}).id
        first = repo.create_job(s, cfg, code_version="x", experiment_id=exp).id
        s.get(repo.Job, first).status = "cancelled"
    with factory.begin() as s:
        assert repo.delete_experiment(s, exp)
    _, factory = _store(tmp_path)  # a restart on the same file
    with factory.begin() as s:
        assert repo.create_experiment(s, "second", None, {}).id == exp + 1
        assert repo.create_job(s, cfg, code_version="x").id == first + 1

    v1 = tmp_path / "v1"
    v1.mkdir()
    shutil.copy(Path(__file__).parent / "data" / "store-v1-a58a401.sqlite3", v1 / "quadtune.sqlite3")
    engine, factory = _store(v1)
    with engine.connect() as c:
        top = c.execute(text("SELECT max(id) FROM jobs")).scalar()
    with factory.begin() as s:
        assert repo.create_job(s, cfg, code_version="x").id == top + 1

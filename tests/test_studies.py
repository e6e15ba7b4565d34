"""Robustness studies as the service runs them: a real SQLite store, a real spawned study worker;
a study left unfinished when the service stops runs again at the next start."""

from __future__ import annotations

import threading

from quadtune.jobs import normalize_config
from quadtune.jobs.events import EventBus
from quadtune.jobs.studies import RobustnessStudies
from quadtune.store import open_store
from quadtune.store import repository as repo
from quadtune.store.status import JobStatus
from tests.test_stability import PSO_STEP

STUDY = {"scenario": "circle", "samples": 16, "seed": 2, "spread": 0.1, "wind": True}


def _succeeded_job(factory) -> int:
    cfg = normalize_config("pso", ["step"], 8, 2, 0)
    with factory.begin() as s:
        job = repo.create_job(s, cfg, code_version="test")
        job.status = JobStatus.RUNNING
        s.flush()
        repo.record_success(s, job.id, {"gains": PSO_STEP.tolist(), "cost": 1.0, "evaluations": 16,
                                        "elapsed_s": 0.1, "steps_simulated": 1}, [], [])
        return job.id


def test_an_unfinished_study_runs_again_at_the_next_start(tmp_path):
    engine, factory = open_store(f"sqlite:///{tmp_path / 'q.sqlite3'}")
    try:
        job_id = _succeeded_job(factory)
        first = RobustnessStudies(factory, EventBus())
        study = first.submit(job_id, STUDY)
        first.stop()  # the service stops before the spawned worker could answer
        with factory() as s:
            assert s.get(repo.Analysis, study["id"]).status in (JobStatus.QUEUED, JobStatus.RUNNING)

        bus = EventBus()
        done = threading.Event()
        seen: list[dict] = []

        def listen(kind: str, data: dict) -> None:
            if kind == "robustness":
                seen.append(data)
                if data["analysis"]["status"] in (JobStatus.SUCCEEDED, JobStatus.FAILED):
                    done.set()

        bus.listen(listen)
        second = RobustnessStudies(factory, bus)
        second.start()
        try:
            assert done.wait(120), seen
        finally:
            second.stop()
        final = seen[-1]["analysis"]
        assert final["id"] == study["id"] and final["status"] == JobStatus.SUCCEEDED, final
        with factory() as s:
            row = s.get(repo.Analysis, study["id"])
            assert len(row.data["metrics"]["rmse"]) == 16 and row.summary["samples"] == 16
            assert row.finished_at is not None
    finally:
        engine.dispose()

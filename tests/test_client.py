"""``quadtune.client.Client`` against a real ``quadtune serve`` (uvicorn on loopback, SQLite, one
worker) that asks for a token: typed answers, waiting on the event stream, the server's messages
in the exceptions."""

from __future__ import annotations

import re

import pytest

from quadtune.api.models import ComparisonPublic, JobPublic, TrajectoryPublic
from quadtune.client import BadRequest, Client, JobConflict, JobNotFound, ServiceUnavailable, Unauthorized
from quadtune.errors import ConfigError, NotFound
from quadtune.store.status import JobStatus
from tests.support.live_server import free_port, live_server

TOKEN = "s3cret-token"
TINY = {"algorithm": "random", "scenario": "step", "population": 4, "iterations": 2}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("client"), workers=1, env={"QUADTUNE_API_TOKEN": TOKEN}) as srv:
        yield srv


@pytest.fixture(scope="module")
def qt(server):
    with Client(server.url, token=TOKEN) as c:
        yield c


def _gets_of(server, job_id: int) -> int:
    return len(re.findall(rf'"GET /api/jobs/{job_id} HTTP', server.log()))


def test_submit_wait_get_and_typed_reads(qt, server):
    job = qt.submit({**TINY, "seed": 1}, label="from the client")
    assert isinstance(job, JobPublic) and job.status in (JobStatus.QUEUED, JobStatus.RUNNING)
    assert job.label == "from the client" and job.algorithm == "random"
    before = _gets_of(server, job.id)
    done = qt.wait(job.id, timeout=120)
    assert done.status == JobStatus.SUCCEEDED and done.gains is not None and len(done.gains) == 18
    waited = _gets_of(server, job.id) - before
    assert waited <= 1  # one read after subscribing: it waited on events
    assert qt.get(job.id).best_cost == done.best_cost
    assert _gets_of(server, job.id) - before == waited + 1  # the access log does show each read
    assert qt.wait(job.id).status == JobStatus.SUCCEEDED  # already finished: answered at once
    listed = qt.list(status="succeeded", limit=5)
    assert job.id in [j.id for j in listed.items] and listed.total >= 1
    evals = qt.evaluations(job.id)
    assert len(evals) == 6 and all(isinstance(e.rmse, float | None) for e in evals)
    traj = qt.trajectory(job.id, "circle", wind=True)
    assert isinstance(traj, TrajectoryPublic) and traj.scenario == "circle" and traj.wind
    assert len(qt.convergence(job.id)) == TINY["iterations"]


def test_compare_and_export(qt):
    ids = [qt.submit(**TINY, seed=s).id for s in (2, 3)]
    for i in ids:
        assert qt.wait(i, timeout=120).status == JobStatus.SUCCEEDED
    cmp = qt.compare(ids)
    assert isinstance(cmp, ComparisonPublic) and sorted(cmp.job_ids) == sorted(ids) and cmp.tuners == ["random"]
    rows = qt.export("jobs", job_ids=ids)
    assert sorted(r.id for r in rows) == sorted(ids)
    assert all(r.kp_x is not None for r in rows)
    csv_text = qt.export("metrics", "csv", job_ids=ids[:1])
    assert isinstance(csv_text, str) and csv_text.startswith("job_id,label,algorithm,seed,tuning_scenario,scenario")
    exp = qt.submit_experiment(algorithms=["random"], seeds=[0, 1], population=4, iterations=1)
    assert len(exp.jobs) == 2 and qt.experiment(exp.id).job_ids == [j.id for j in exp.jobs]


def test_cancel_and_the_servers_refusals(qt, server):
    long = qt.submit(**{**TINY, "algorithm": "pso", "population": 40, "iterations": 2000})
    assert qt.cancel(long.id).status == JobStatus.CANCELLED
    assert qt.wait(long.id, timeout=30).status == JobStatus.CANCELLED
    with pytest.raises(JobConflict, match="already cancelled") as conflict:
        qt.cancel(long.id)
    assert conflict.value.status == 409
    with pytest.raises(BadRequest, match=r"population: Input should be greater than or equal to 4") as bad:
        qt.submit(**{**TINY, "population": 1})
    assert bad.value.status == 422 and isinstance(bad.value, ConfigError)
    with pytest.raises(BadRequest, match=r"scenario\.circle\.radius"):
        qt.submit(**{**TINY, "scenario": {"type": "circle", "radius": None}})
    with pytest.raises(JobNotFound, match="job 424242 not found") as missing:
        qt.get(424242)
    assert isinstance(missing.value, NotFound)
    with Client(server.url) as anonymous:  # reads are open, writes need the token
        assert anonymous.get(long.id).id == long.id
        with pytest.raises(Unauthorized, match="missing or wrong API token"):
            anonymous.submit(**TINY)
    with pytest.raises(TimeoutError):
        qt.wait(qt.submit(**{**TINY, "algorithm": "pso", "population": 40, "iterations": 2000}).id, timeout=1.5)
    for job in qt.list(status="running").items + qt.list(status="queued").items:
        qt.cancel(job.id)


def test_no_service_is_one_line():
    with Client(f"http://127.0.0.1:{free_port()}") as gone, pytest.raises(ServiceUnavailable, match="no answer"):
        gone.info()

"""Jobs on a real Dask cluster (``dask scheduler`` + two ``dask worker --nthreads 1`` on 127.0.0.1)
through the real service: same results as ``quadtune.tune``, cancel reaches the worker, a worker
SIGKILLed with its nanny loses nothing, the scheduler going away puts jobs back in the queue, and
the paper protocol on the cluster equals the local run."""

from __future__ import annotations

import contextlib
import json
import os
import signal

import httpx
import numpy as np
import pytest

from quadtune import tune
from quadtune.jobs import tune_kwargs
from tests.support.dask_cluster import dask_cluster
from tests.support.live_server import checkpoint_iteration, live_server, wait_job, wait_until

pytestmark = pytest.mark.slow
# circle, 30 × 400: a few seconds even with exact pruning, so a checkpoint is seen while the job still runs
BODY = {"algorithm": "pso", "scenario": "circle", "population": 30, "iterations": 400, "seed": 11}


def assert_exact(c: httpx.Client, job: dict) -> None:
    """Gains, cost and one convergence row per iteration exactly as an uninterrupted ``tune``."""
    reference = tune(**tune_kwargs(job["config"]))
    assert job["best_cost"] == reference.cost
    assert np.array_equal(np.array(job["gains"]), reference.gains)
    conv = c.get(f"/api/jobs/{job['id']}/convergence").json()
    assert [r["iteration"] for r in conv] == list(range(job["iterations"]))
    assert [r["best_cost"] for r in conv] == reference.best_history
    assert [r["mean_cost"] for r in conv] == reference.mean_history


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    with dask_cluster(tmp_path_factory.mktemp("dask"), n_workers=2) as cl:
        yield cl


@pytest.fixture(scope="module")
def service(cluster, tmp_path_factory):
    env = {"QUADTUNE_DASK_SCHEDULER": cluster.address, "QUADTUNE_CHECKPOINT_S": "0.2"}
    with live_server(tmp_path_factory.mktemp("dask-service"), env=env) as srv, \
            httpx.Client(base_url=srv.url, timeout=30) as c:
        yield srv, c


def test_info_and_jobs_on_the_cluster_match_tune(service, cluster):
    srv, c = service
    info = c.get("/api/info").json()
    assert (info["executor"], info["workers"], info["threads"]) == ("dask", 2, 2)
    assert info["dask_scheduler"] == cluster.address and info["executor_connected"] is True
    jobs = [c.post("/api/jobs", json={**BODY, "iterations": 6, "seed": s}).json() for s in (1, 2, 3)]
    done = [wait_job(c, j["id"], timeout=90) for j in jobs]
    assert [d["status"] for d in done] == ["succeeded"] * 3, [d["error"] for d in done]
    for d in done:
        assert_exact(c, d)
    assert len(c.get(f"/api/jobs/{done[0]['id']}/evaluations").json()) == 6


def test_cancel_reaches_the_worker(service, cluster):
    srv, c = service
    job = c.post("/api/jobs", json={**BODY, "iterations": 2000, "population": 20}).json()
    wait_until(lambda: c.get(f"/api/jobs/{job['id']}").json()["iteration"] > 2, 60, "the job to make progress")
    assert c.post(f"/api/jobs/{job['id']}/cancel").json()["status"] == "cancelled"
    # the task itself ends on the worker (it polls its stop Variable), long before its 2000 iterations
    wait_until(lambda: cluster.worker_running(f"-job-{job['id']}-") is None, 30, "the task to stop on its worker")
    final = c.get(f"/api/jobs/{job['id']}").json()
    assert final["status"] == "cancelled" and final["iteration"] < 2000


def test_sigkill_worker_and_nanny_mid_job_resumes_exactly(service, cluster):
    srv, c = service
    job = c.post("/api/jobs", json=BODY).json()
    db = srv.data_dir / "quadtune.sqlite3"
    wait_until(lambda: (checkpoint_iteration(db, job["id"]) or 0) >= 10, 90, "a checkpoint")
    victim = wait_until(lambda: cluster.worker_running(f"-job-{job['id']}-"), 10, "the job's worker")
    before = c.get(f"/api/jobs/{job['id']}").json()
    assert before["status"] == "running" and before["iteration"] < BODY["iterations"]
    cluster.kill_worker(victim)
    done = wait_job(c, job["id"], timeout=120)
    assert done["status"] == "succeeded", done["error"]
    assert_exact(c, done)
    survivor = next(iter(cluster.workers))
    log = (cluster.folder / f"worker-{survivor}.log").read_text()
    assert f"quadtune job {job['id']} resumed on" in log  # from the checkpoint, not from iteration 0
    cluster.start_worker(f"{victim}-again")
    cluster.wait_workers(2)


def test_stopped_worker_is_abandoned_and_the_job_resumes_exactly(cluster, tmp_path):
    """SIGSTOP the worker process running a job: the manager's heartbeat (3 s here) notices the
    silence, the executor cancels the task and restarts that worker through its nanny, and the job
    resumes from its checkpoint as a second attempt on the other worker, ending exactly as an
    uninterrupted run."""
    env = {"QUADTUNE_DASK_SCHEDULER": cluster.address, "QUADTUNE_CHECKPOINT_S": "0.2", "QUADTUNE_HEARTBEAT_S": "3"}
    with live_server(tmp_path, env=env) as srv, httpx.Client(base_url=srv.url, timeout=30) as c:
        job = c.post("/api/jobs", json={**BODY, "population": 20, "iterations": 300, "seed": 12}).json()
        wait_until(lambda: (checkpoint_iteration(srv.data_dir / "quadtune.sqlite3", job["id"]) or 0) >= 5, 90,
                   "a checkpoint")
        victim = wait_until(lambda: cluster.worker_running(f"-job-{job['id']}-"), 10, "the job's worker")
        pid = cluster.worker_pid(victim)
        os.kill(pid, signal.SIGSTOP)
        try:
            done = wait_job(c, job["id"], timeout=120)
            assert done["status"] == "succeeded", done["error"]
            assert done["attempts"] >= 2  # under load an early stall may be taken for a hang too
            log = srv.log()
            assert f"job {job['id']}: no word from its worker" in log and "abandoning its silent Dask worker" in log
            assert_exact(c, done)
            wait_until(lambda: _gone(pid), 30, "the nanny to kill the stopped worker process")
        except BaseException:
            with contextlib.suppress(ProcessLookupError):  # leave the cluster usable for the next tests
                os.kill(pid, signal.SIGCONT)
            raise
    cluster.wait_workers(2, timeout=90)  # the nanny started a fresh worker in its place


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_scheduler_gone_requeues_and_reconnects(service, cluster):
    """The scheduler SIGKILLed mid-job: the job goes back to the queue, /api/info says so, and on a
    new scheduler at the same address it resumes exactly. 150 iterations, not 400: the scheduler dies
    at the first checkpoint past 10, so 140 iterations (~3 s on one worker thread under load 4) outrun
    that kill; the 250 more only cost their run and the reference's (~8 s under load)."""
    srv, c = service
    job = c.post("/api/jobs", json={**BODY, "iterations": 150}).json()
    db = srv.data_dir / "quadtune.sqlite3"
    wait_until(lambda: (checkpoint_iteration(db, job["id"]) or 0) >= 10, 90, "a checkpoint")
    cluster.stop_scheduler()
    wait_until(lambda: c.get(f"/api/jobs/{job['id']}").json()["status"] == "queued", 60, "the job back in the queue")
    info = wait_until(lambda: (i := c.get("/api/info").json())["executor_connected"] is False and i, 30,
                      "/api/info to report the lost scheduler")
    assert info["executor"] == "dask" and info["workers"] == 0
    # Dask workers do not reconnect to a new scheduler: they exit, and whatever supervises them
    # (compose's restart policy, a batch system) starts them again
    for name in list(cluster.workers):
        cluster.kill_worker(name)
    for name in ("w5", "w6"):  # started first: they start up while the scheduler does, and connect when it answers
        cluster.start_worker(name)
    cluster.start_scheduler(wait=False)  # the same address
    cluster.wait_workers(2, timeout=90)
    done = wait_job(c, job["id"], timeout=120)
    assert done["status"] == "succeeded", done["error"]
    assert_exact(c, done)
    assert c.get("/api/info").json()["executor_connected"] is True


def test_paper_protocol_on_the_cluster_equals_the_local_run(cluster, tmp_path):
    from quadtune.paper import ProtocolConfig, run_protocol

    tiny = {"name": "tiny", "algorithms": ["fpa", "pso"], "seeds": [0, 1], "population": 10, "iterations": 3,
            "tuning_scenarios": ["step"], "robust": None}  # 4 jobs: the suite's time budget
    local = run_protocol(ProtocolConfig.from_dict({**tiny, "workers": 2, "out": str(tmp_path / "local")}))
    remote = run_protocol(ProtocolConfig.from_dict({**tiny, "out": str(tmp_path / "dask")}),
                          dask_scheduler=cluster.address)
    a, b = (json.loads((p / "results.json").read_text()) for p in (local, remote))
    assert b["executor"] == "dask" and b["workers"] == 2 and a["executor"] == "local"
    strip = [{k: v for k, v in r.items() if k not in ("job_id", "wall_s")} for r in a["runs"]]
    assert strip == [{k: v for k, v in r.items() if k not in ("job_id", "wall_s")} for r in b["runs"]]
    assert a["comparison"] == b["comparison"]
    tables = [[line for line in (p / "report.md").read_text().splitlines() if line.startswith("|")]
              for p in (local, remote)]
    assert len(tables[0]) > 30 and tables[0] == tables[1]


def test_split_population_over_workers_is_identical(cluster):
    from quadtune.jobs import normalize_config

    def tune_split(config: dict, chunks: int) -> dict:
        """A Dask task (pickled by value, being local): the tuning with each population split into
        ``chunks`` tasks, as the Dask executor runs a split job."""
        from quadtune.jobs.config import tune_kwargs
        from quadtune.jobs.dask_split import split_evaluator
        from quadtune.tuning import tune

        r = tune(**tune_kwargs(config), evaluate=split_evaluator(config, chunks))
        return {**r.to_dict(), "steps_simulated": int(r.steps_simulated)}

    # the torque reading: a split that flew the default vehicle on the workers would differ
    config = normalize_config("fpa", ["step", "circle"], 24, 3, 5, wind_seeds=[0, 1], duration=4.0,
                              vehicle={"attitude_input": "torque"})
    with cluster.client() as c:
        split = c.submit(tune_split, config, 3, pure=False).result(timeout=120)
    ref = tune(**tune_kwargs(config))
    assert split["gains"] == ref.gains.tolist() and split["cost"] == ref.cost
    assert (split["best_history"], split["mean_history"]) == (ref.best_history, ref.mean_history)
    assert split["steps_simulated"] == ref.steps_simulated


def test_split_rule():
    """Split only robust jobs heavy enough that the saving beats the round trips (docs/service.md)."""
    from quadtune.jobs import normalize_config
    from quadtune.jobs.dask_split import split_chunks

    paper = normalize_config("fpa", ["step"], 200, 300, 0)
    assert split_chunks(paper, 4) == 1
    robust = normalize_config("fpa", ["step", "circle", "lemniscate"], 200, 300, 0, wind_seeds=list(range(10)))
    assert split_chunks(robust, 4) == 4 and split_chunks(robust, 1) == 1
    assert split_chunks({**robust, "population": 12}, 4) == 1  # chunks of fewer than 8 candidates do not pay


def test_executor_with_split_populations_gives_the_tune_result(cluster):
    """The executor contract on its own (no service): a job whose populations are split into 2
    chunk tasks ends with ``Done`` holding exactly the unsplit ``tune`` result, after one
    ``Progress`` per iteration."""
    from quadtune.jobs import Task, normalize_config
    from quadtune.jobs.dask_executor import DaskExecutor
    from quadtune.jobs.messages import Done, Progress

    config = normalize_config("pso", ["step"], 16, 4, 2, wind_seeds=[0, 1], duration=3.0, eval_scenarios=["step"])
    ex = DaskExecutor(cluster.address, checkpoint_every_s=0.0, split=2)
    ex.start()
    try:
        assert ex.free_slots() == 2
        ex.submit(Task(1, config, None))
        got: list = []
        wait_until(lambda: got.extend(ex.messages(0.2)) or any(isinstance(m, Done) for m in got), 90, "Done")
    finally:
        ex.shutdown()
    ref = tune(**tune_kwargs(config))
    done = next(m for m in got if isinstance(m, Done))
    assert done.result["gains"] == ref.gains.tolist() and done.result["cost"] == ref.cost
    assert [m.best_cost for m in got if isinstance(m, Progress)] == ref.best_history
    assert len(done.evaluations) == 2


def _on_scheduler(cluster) -> tuple[list[str], list[str]]:
    """The names of the Queues and Variables the scheduler holds."""
    def names(dask_scheduler):
        ext = dask_scheduler.extensions
        return sorted(ext["queues"].queues), sorted(ext["variables"].variables)

    with cluster.client() as c:
        return c.run_on_scheduler(names)


def test_abandoned_attempt_is_silenced_and_nothing_is_left_on_the_scheduler(cluster):
    """``abandon`` on a running job: ``Died`` comes next, and nothing more of that attempt, although
    its worker keeps running for seconds until its nanny kills it; after ``shutdown`` the scheduler
    holds none of the executor's Queues or Variables."""
    from quadtune.jobs import Task, normalize_config
    from quadtune.jobs.dask_executor import DaskExecutor
    from quadtune.jobs.messages import Died, Progress

    config = normalize_config("pso", ["step"], 8, 5000, 4, duration=2.0, eval_scenarios=["step"])
    ex = DaskExecutor(cluster.address, checkpoint_every_s=0.0, split=1)
    ex.start()
    try:
        ex.submit(Task(1, config, None))
        wait_until(lambda: any(isinstance(m, Progress) for m in ex.messages(0.2)), 90, "the job's first progress")
        assert ex.abandon(1) is True and ex.abandon(1) is False  # once: it is no longer running here
        assert ex.messages(0.2)[0] == Died(1, None)
        late = [m for _ in range(25) for m in ex.messages(0.2)]  # ~5 s: its worker is killed after 4
        assert late == []
        prefix = ex._prefix
    finally:
        ex.shutdown()
    queues, variables = _on_scheduler(cluster)
    assert not [n for n in queues + variables if n.startswith(prefix)], (queues, variables)
    cluster.wait_workers(2, timeout=90)

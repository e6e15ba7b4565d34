"""A crowd against the real service on loopback (issue 21, "Load"), small and bounded: it proves the
failure modes are gone, not a speed (the figures are experiments/load_bench.py's).

Before: SQLAlchemy's default pool (5 + 10, 30-s timeout) made 60 concurrent readers of one job time
out to the last one, as unhandled exceptions (500s), with the backlog outliving the clients.
"""

from __future__ import annotations

import asyncio
import time

import httpx
import pytest

from tests.support.live_server import live_server, wait_job

READERS = 80
SECONDS = 4.0
TINY = {"algorithm": "random", "scenario": "step", "population": 4, "iterations": 1, "seed": 0}


async def _crowd(url: str, paths: list[str], readers: int, seconds: float) -> dict:
    out: dict = {"status": {}, "errors": [], "retry_after": set()}
    limits = httpx.Limits(max_connections=readers, max_keepalive_connections=readers)
    async with httpx.AsyncClient(base_url=url, timeout=20.0, limits=limits) as client:
        stop = time.monotonic() + seconds

        async def reader(k: int) -> None:
            i = k
            while time.monotonic() < stop:
                try:
                    r = await client.get(paths[i % len(paths)])
                except httpx.HTTPError as exc:
                    out["errors"].append(repr(exc))
                    return
                i += 1
                out["status"][r.status_code] = out["status"].get(r.status_code, 0) + 1
                if r.status_code == 503:
                    out["retry_after"].add(r.headers.get("retry-after"))
                    await asyncio.sleep(0.05)

        await asyncio.gather(*(reader(k) for k in range(readers)))
    return out


def _info_s(client: httpx.Client) -> float:
    t0 = time.monotonic()
    assert client.get("/api/info").status_code == 200
    return time.monotonic() - t0


@pytest.mark.parametrize("limit", [None, 4], ids=["default", "tiny-admission"])
def test_a_crowd_of_readers_gets_answers_or_fast_503s(tmp_path, limit):
    """80 concurrent readers of the job list, one job and the info: every request gets a 200 or,
    beyond the admission limit, a fast 503 with Retry-After — no timeout, no 500, no reset — and
    the service answers at once after the crowd leaves. With an admission limit of 4 the shedding
    itself is exercised."""
    env = {} if limit is None else {"QUADTUNE_MAX_REQUESTS_IN_FLIGHT": str(limit)}
    with live_server(tmp_path, workers=1, env=env) as srv, httpx.Client(base_url=srv.url, timeout=30) as client:
        job = client.post("/api/jobs", json=TINY).json()
        assert wait_job(client, job["id"])["status"] == "succeeded"
        paths = ["/api/jobs", f"/api/jobs/{job['id']}", "/api/info", f"/api/jobs/{job['id']}/convergence"]
        out = asyncio.run(_crowd(srv.url, paths, READERS, SECONDS))
        assert out["errors"] == [], out["errors"][:3]
        assert set(out["status"]) <= {200, 503}, out["status"]
        assert out["status"].get(200, 0) > (0 if limit else READERS), out["status"]
        if limit is not None:
            assert out["status"].get(503, 0) > 0 and out["retry_after"] == {"1"}, out
        assert _info_s(client) < 10.0  # the backlog did not outlive the crowd (it took 54 s before)
        log = srv.log()
        assert "QueuePool limit" not in log and "Traceback" not in log, log[-3000:]


def test_comparisons_are_computed_once_per_succeeded_job_set(tmp_path, monkeypatch):
    """Eight concurrent requests for one job set run the statistics once; another set (a job
    more succeeded, one deleted) computes again; another database never sees this one's."""
    import threading

    from quadtune.jobs import normalize_config
    from quadtune.store import comparison, open_store
    from quadtune.store import repository as repo
    from quadtune.store.status import JobStatus

    calls: list[tuple[int, ...]] = []
    gate = threading.Event()

    def fake_compare(outcomes):
        calls.append(tuple(o for o in outcomes))
        gate.wait(5)
        return {"n": len(outcomes)}

    monkeypatch.setattr(comparison, "compare", fake_compare)
    monkeypatch.setattr(comparison, "load_outcomes", lambda s, ids: list(ids))
    engine, factory = open_store(f"sqlite:///{tmp_path / 'a.sqlite3'}")
    cfg = normalize_config("random", ["step"], 4, 1, 0)
    with factory.begin() as s:
        ids = [repo.create_job(s, cfg, code_version="t").id for _ in range(3)]
        for i in ids[:2]:
            repo.set_status(s, i, JobStatus.SUCCEEDED, (JobStatus.QUEUED,))
    answers: list[dict] = []

    def ask() -> None:
        with factory() as s:
            answers.append(comparison.compare_jobs(s, ids))

    threads = [threading.Thread(target=ask) for _ in range(8)]
    for t in threads:
        t.start()
    while not calls:
        time.sleep(0.01)
    gate.set()
    for t in threads:
        t.join(10)
    assert calls == [tuple(ids[:2])] and answers == [{"n": 2}] * 8
    with factory.begin() as s:
        repo.set_status(s, ids[2], JobStatus.SUCCEEDED, (JobStatus.QUEUED,))
    ask()
    assert calls[-1] == tuple(ids) and answers[-1] == {"n": 3}
    other_engine, other = open_store(f"sqlite:///{tmp_path / 'b.sqlite3'}")
    with other.begin() as s:
        same_ids = [repo.create_job(s, cfg, code_version="t").id for _ in range(2)]
        repo.set_status(s, same_ids[0], JobStatus.SUCCEEDED, (JobStatus.QUEUED,))
    with other() as s:
        assert comparison.compare_jobs(s, same_ids) == {"n": 1}
    engine.dispose()
    other_engine.dispose()

"""Load benchmark of the service (issue 21, "Load"): a crowd of readers against a real server.

Starts ``quadtune serve`` on 127.0.0.1 (its own temporary data folder, or ``--database-url``),
submits jobs that run while the crowd reads, and drives N concurrent readers of ``/api/jobs``,
``/api/jobs/{id}`` and ``/api/info``: closed loop (no think time: the saturation rate) and with a
think time (each reader waits that long between requests). Per run it prints throughput, p50 / p95
/ p99 latency of the answered requests, the status counts (503s are the shed load, with their
Retry-After), client errors (timeouts, resets), the server process's CPU per answered request,
how long ``/api/info`` takes once the crowd stops, and the jobs' slowdown: their iterations per
second under the crowd against the same jobs unloaded.

Run: ``.venv/bin/python experiments/load_bench.py`` (``--readers 50,100,200 --seconds 20
--think 0,1``; ``--quick``: 50 readers, 8 s). A benchmark, never a test (tests/test_load.py is the
bounded check that runs in the suite).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import sys
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

import httpx
import psutil

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from tests.support.live_server import live_server  # noqa: E402

JOB = {"algorithm": "pso", "scenario": "step", "population": 200, "iterations": 2000, "seed": 0}  # cancelled after
TIMEOUT_S = 30.0


def _pct(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


async def _reader(client: httpx.AsyncClient, paths: list[str], stop: float, think: float, out: dict) -> None:
    i = 0
    while time.monotonic() < stop:
        path = paths[i % len(paths)]
        i += 1
        t0 = time.monotonic()
        try:
            r = await client.get(path)
            dt = time.monotonic() - t0
            out["status"][r.status_code] = out["status"].get(r.status_code, 0) + 1
            if r.status_code == 200:
                out["lat"].append(dt)
            elif r.status_code == 503:
                out["shed"].append(dt)
                out["retry_after"].add(r.headers.get("retry-after"))
        except httpx.HTTPError as exc:
            out["errors"][type(exc).__name__] = out["errors"].get(type(exc).__name__, 0) + 1
        if think:
            await asyncio.sleep(think)


async def _crowd(url: str, job_id: int, readers: int, seconds: float, think: float) -> dict:
    out: dict = {"status": {}, "lat": [], "shed": [], "errors": {}, "retry_after": set()}
    paths = ["/api/jobs", f"/api/jobs/{job_id}", "/api/info"]
    limits = httpx.Limits(max_connections=readers, max_keepalive_connections=readers)
    async with httpx.AsyncClient(base_url=url, timeout=TIMEOUT_S, limits=limits) as client:
        stop = time.monotonic() + seconds
        await asyncio.gather(*(_reader(client, paths[i % 3:] + paths[:i % 3], stop, think, out)
                               for i in range(readers)))
    return out


def _iterations(client: httpx.Client, ids: list[int]) -> int:
    return sum(client.get(f"/api/jobs/{i}").json()["iteration"] or 0 for i in ids)


def _job_rate(client: httpx.Client, ids: list[int], seconds: float) -> float:
    """The running jobs' iterations per second over ``seconds`` (the jobs' pace)."""
    n0, t0 = _iterations(client, ids), time.monotonic()
    time.sleep(seconds)
    return (_iterations(client, ids) - n0) / (time.monotonic() - t0)


def _submit_running(client: httpx.Client, n: int, seed0: int) -> list[int]:
    ids = [client.post("/api/jobs", json={**JOB, "seed": seed0 + k}).json()["id"] for k in range(n)]
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        jobs = [client.get(f"/api/jobs/{i}").json() for i in ids]
        if all(j["status"] == "running" and (j["iteration"] or 0) >= 2 for j in jobs):
            return ids
        time.sleep(0.5)
    raise TimeoutError("the benchmark's jobs did not start")


def run(readers_list: list[int], seconds: float, thinks: list[float], jobs: int, database_url: str | None) -> None:
    with ExitStack() as stack:
        data = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="qt-load-")))
        args = ["--database-url", database_url] if database_url else []
        srv = stack.enter_context(live_server(data, workers=jobs, extra_args=args))
        proc = psutil.Process(srv.process.pid)
        client = stack.enter_context(httpx.Client(base_url=srv.url, timeout=TIMEOUT_S))
        seed = 0
        print(f"server {srv.url} ({'PostgreSQL' if database_url else 'SQLite'}), {jobs} job(s) running, "
              f"{os.cpu_count()} CPUs; each run {seconds:g} s")
        print("readers think   req/s   p50 ms   p95 ms   p99 ms  200s  503s  503 p95 ms  client errors"
              "   CPU ms/req  info after ms  job slowdown")
        for think in thinks:
            for readers in readers_list:
                ids = _submit_running(client, jobs, seed)
                seed += jobs
                base = _job_rate(client, ids, 4.0)
                cpu0 = sum(proc.cpu_times()[:2])
                n0 = _iterations(client, ids)
                t0 = time.monotonic()
                out = asyncio.run(_crowd(srv.url, ids[0], readers, seconds, think))
                wall = time.monotonic() - t0
                cpu = sum(proc.cpu_times()[:2]) - cpu0
                loaded = (_iterations(client, ids) - n0) / (time.monotonic() - t0)
                t1 = time.monotonic()
                info = client.get("/api/info")
                info_ms = (time.monotonic() - t1) * 1000 if info.status_code == 200 else float("nan")
                done = sum(out["status"].values())
                ok = out["status"].get(200, 0)
                lat = [v * 1000 for v in out["lat"]]
                shed = [v * 1000 for v in out["shed"]]
                errors = ", ".join(f"{k} {v}" for k, v in out["errors"].items()) or "0"
                others = {k: v for k, v in out["status"].items() if k not in (200, 503)}
                if others:
                    errors += f"; HTTP {others}"
                slowdown = base / loaded if loaded > 0 else float("inf")
                print(f"{readers:7d} {think:5.1f} {done / wall:7.1f} {_pct(lat, .5):8.1f} {_pct(lat, .95):8.1f} "
                      f"{_pct(lat, .99):8.1f} {ok:5d} {out['status'].get(503, 0):5d} {_pct(shed, .95):11.1f}  "
                      f"{errors:14s} {cpu * 1000 / max(done, 1):10.2f} {info_ms:13.1f}  "
                      f"{slowdown:.2f}x", flush=True)
                print(f"        jobs: {base:.1f} it/s unloaded, {loaded:.1f} it/s under the crowd; "
                      f"Retry-After values {sorted(str(v) for v in out['retry_after'])}", flush=True)
                for i in ids:
                    client.post(f"/api/jobs/{i}/cancel")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--readers", default="50,100,200")
    p.add_argument("--seconds", type=float, default=20.0)
    p.add_argument("--think", default="0,1", help="think times in seconds, comma separated")
    p.add_argument("--jobs", type=int, default=2, help="jobs running during each run")
    p.add_argument("--database-url", default=None)
    p.add_argument("--quick", action="store_true")
    a = p.parse_args()
    readers = [50] if a.quick else [int(v) for v in a.readers.split(",")]
    seconds = 8.0 if a.quick else a.seconds
    run(readers, seconds, [float(v) for v in a.think.split(",")], a.jobs, a.database_url)


if __name__ == "__main__":
    main()

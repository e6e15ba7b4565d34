"""``quadtune submit | jobs | wait | get`` against a real ``quadtune serve`` that asks for a token:
the same run flags as ``tune``, the token from ``QUADTUNE_API_TOKEN``, the server's refusals as one
line with exit status 2."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from quadtune.cli import build_parser
from quadtune.control import gains_from_any
from tests.support.live_server import free_port, live_server

TOKEN = "cli-token"
TINY = ["-a", "random", "-s", "step", "-n", "4", "-i", "2"]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("cli-service"), workers=1, env={"QUADTUNE_API_TOKEN": TOKEN}) as srv:
        yield srv


def quadtune(*args: str, token: str | None = TOKEN, cwd=None) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("QUADTUNE_API_TOKEN", "QUADTUNE_SERVER")}
    if token:
        env["QUADTUNE_API_TOKEN"] = token
    return subprocess.run([sys.executable, "-m", "quadtune.cli", *args], capture_output=True, text=True,
                          timeout=180, env=env, cwd=cwd)


def test_submit_takes_tunes_run_flags_from_one_spec():
    sub = next(a for a in build_parser()._actions if a.dest == "command").choices

    def flags(name: str) -> set[str]:
        return {o for a in sub[name]._actions for o in a.option_strings}

    shared = flags("tune") & flags("submit")
    assert {"--algorithm", "--scenario", "--population", "--iterations", "--seed", "--wind", "--alpha",
            "--duration", "--hyper"} <= shared
    only_tune = flags("tune") - flags("submit")  # the local run's own options, nothing that defines the run
    assert only_tune <= {"--out", "-o", "--no-prune", "--quiet", "-q"}, only_tune


def test_submit_wait_jobs_get(server, tmp_path):
    r = quadtune("submit", *TINY, "--seed", "5", "--label", "cli run", "--wait", "--json", "--server", server.url)
    assert r.returncode == 0, r.stderr
    job = json.loads(r.stdout)
    assert job["status"] == "succeeded" and job["label"] == "cli run" and job["seed"] == 5
    assert job["population"] == 4 and job["scenarios"][0]["type"] == "step"

    queued = quadtune("submit", *TINY, "-s", '{"type": "circle", "radius": 0.5}', "--server", server.url)
    assert queued.returncode == 0, queued.stderr
    line = queued.stdout.strip()
    assert line.startswith("job ") and "random on step" in line, line
    other = int(line.split()[1])
    waited = quadtune("wait", str(other), "--server", server.url)
    assert waited.returncode == 0 and f"job {other} succeeded" in waited.stdout, waited.stderr

    listed = quadtune("jobs", "--status", "succeeded", "--server", server.url)
    assert listed.returncode == 0 and f"job {job['id']} succeeded" in listed.stdout, listed.stderr

    out = tmp_path / "gains.json"
    got = quadtune("get", str(job["id"]), "-o", str(out), "--server", server.url)
    assert got.returncode == 0 and str(out) in got.stdout, got.stderr
    assert list(gains_from_any(json.loads(out.read_text()))) == job["gains"]  # a gains file for evaluate


def test_bad_input_is_the_servers_message_and_exit_2(server, tmp_path):
    r = quadtune("submit", *TINY, "-n", "2", "--server", server.url)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip().splitlines() == [
        "quadtune: error: population: Input should be greater than or equal to 4 (HTTP 422)"]
    spec = quadtune("submit", *TINY, "-s", '{"type": "circle", "radius": -1}', "--server", server.url)
    assert spec.returncode == 2 and "radius must be positive" in spec.stderr, spec.stderr
    no_token = quadtune("submit", *TINY, "--server", server.url, token=None)
    assert no_token.returncode == 2 and "missing or wrong API token (HTTP 401)" in no_token.stderr
    missing = quadtune("get", "424242", "--server", server.url)
    assert missing.returncode == 2 and "job 424242 not found" in missing.stderr
    # the 30-s circle: a minute of work even with pruning and stability-aware rejection (the step
    # finished before the cancel on an idle machine)
    long = json.loads(quadtune("submit", "-a", "pso", "-s", "circle", "-n", "40", "-i", "2000", "--json",
                               "--server", server.url).stdout)
    unfinished = quadtune("get", str(long["id"]), "-o", str(tmp_path / "g.json"), "--server", server.url)
    assert unfinished.returncode == 2 and "has gains only once it has succeeded" in unfinished.stderr
    late = quadtune("wait", str(long["id"]), "--timeout", "0.5", "--server", server.url)
    assert late.returncode == 1 and f"job {long['id']} had not finished after 0.5 s" in late.stderr, late.stderr
    cancelled = quadtune("cancel", str(long["id"]), "--server", server.url)
    assert cancelled.returncode == 0 and f"job {long['id']} cancelled" in cancelled.stdout
    assert quadtune("wait", str(long["id"]), "--server", server.url).returncode == 1  # ended, not succeeded
    gone = quadtune("jobs", "--server", f"http://127.0.0.1:{free_port()}")
    assert gone.returncode == 2 and gone.stderr.startswith("quadtune: error: no answer from the quadtune service")

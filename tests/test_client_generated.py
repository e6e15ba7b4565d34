"""The OpenAPI document is a contract a generator can use whole: openapi-python-client (a current
release, the test extra) generates a client from the live ``/openapi.json`` with no warning, and
that client submits a job and reads its typed trajectory, evaluations and a comparison. Every
parsed object's ``additional_properties`` is empty: the schema declares every key the service
sends, at every depth.

Waiting is quadtune's own client (``quadtune.client.Client.wait``, on the event stream): a
generated client has no server-sent events.
"""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

import httpx
import pytest

from quadtune.client import Client as QuadtuneClient
from tests.support.live_server import live_server

PACKAGE = "quadtune_generated_client"


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("generated"), workers=1) as srv:
        yield srv


@pytest.fixture(scope="module")
def generated(server, tmp_path_factory):
    """The generated package, imported from a fresh folder."""
    root = tmp_path_factory.mktemp("gen")
    schema = root / "openapi.json"
    schema.write_bytes(httpx.get(f"{server.url}/openapi.json", timeout=30).content)
    tool = Path(sys.executable).with_name("openapi-python-client")
    env = {**os.environ, "PATH": f"{tool.parent}{os.pathsep}{os.environ.get('PATH', '')}"}  # its ruff hook
    r = subprocess.run([str(tool), "generate", "--path", str(schema), "--output-path", str(root / PACKAGE),
                        "--meta", "none"], capture_output=True, text=True, timeout=300, env=env, cwd=root)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "warning" not in out.lower() and "error" not in out.lower(), out  # every operation, whole
    sys.path.insert(0, str(root))
    try:
        yield importlib.import_module(PACKAGE)
    finally:
        sys.path.remove(str(root))


def _is_map(obj) -> bool:
    """A generated model with no declared field: a map keyed by data (metric, tuner, parameter names)."""
    return [a.name for a in getattr(type(obj), "__attrs_attrs__", ())] == ["additional_properties"]


def _declared(obj, where: str = "$") -> list[str]:
    """Keys of ``obj`` (a generated model, at any depth) that the schema did not declare."""
    if not hasattr(type(obj), "__attrs_attrs__"):
        return []
    extra = getattr(obj, "additional_properties", {})  # absent where the schema forbids extra keys
    if _is_map(obj):
        values = list(extra.items())
        out: list[str] = []
    else:
        values = [(a.name, getattr(obj, a.name)) for a in type(obj).__attrs_attrs__
                  if a.name != "additional_properties"]
        out = [f"{where}.{k}" for k in extra]
    for key, value in values:
        for i, item in enumerate(value) if isinstance(value, list) else [(None, value)]:
            out += _declared(item, f"{where}.{key}" + ("" if i is None else f"[{i}]"))
    return out


def test_a_generated_client_submits_waits_and_reads_typed_results(generated, server):
    from quadtune_generated_client.api.experiments import compare_jobs
    from quadtune_generated_client.api.jobs import create_job, get_job, get_job_evaluations, get_job_trajectory
    from quadtune_generated_client.models import (
        Algorithm,
        ComparisonPublic,
        EvaluationRowPublic,
        FlightExit,
        JobCreate,
        JobPublic,
        JobStatus,
        NamedScenario,
        StepScenario,
        TrajectoryPublic,
    )

    api = generated.Client(base_url=server.url, raise_on_unexpected_status=True)
    ids = []
    for seed, scenario in ((1, NamedScenario.STEP), (2, StepScenario(type_="step", target=[1.0, 1.0, 1.0]))):
        job = create_job.sync(client=api, body=JobCreate(algorithm=Algorithm.RANDOM, scenario=scenario,
                                                         population=4, iterations=2, seed=seed))
        assert isinstance(job, JobPublic) and job.status in (JobStatus.QUEUED, JobStatus.RUNNING)
        ids.append(job.id)
    with QuadtuneClient(server.url) as qt:
        for i in ids:
            assert qt.wait(i, timeout=120).status == "succeeded"

    job = get_job.sync(job_id=ids[0], client=api)
    assert isinstance(job, JobPublic) and job.status == JobStatus.SUCCEEDED and len(job.gains) == 18
    assert job.config.algorithm == Algorithm.RANDOM and job.config.population == 4
    # the vehicle model and the objective's options are typed fields of the config, not free keys
    assert job.config.vehicle.attitude_input == "lever" and job.config.vehicle.dynamics == "paper"
    assert job.config.require_stable is True and not job.config.additional_properties
    assert not _declared(job), _declared(job)

    traj = get_job_trajectory.sync(job_id=ids[0], client=api, scenario=NamedScenario.CIRCLE, wind=True)
    assert isinstance(traj, TrajectoryPublic) and traj.scenario == NamedScenario.CIRCLE and traj.wind
    assert len(traj.position) == len(traj.t) == len(traj.reference) and len(traj.control) == len(traj.t) - 1
    assert all(len(p) == 3 for p in traj.position) and isinstance(traj.diverged, bool)
    assert not _declared(traj)

    evals = get_job_evaluations.sync(job_id=ids[0], client=api)
    assert len(evals) == 6 and all(isinstance(e, EvaluationRowPublic) for e in evals)
    assert {e.exit_reason for e in evals} <= set(FlightExit) and all(isinstance(e.rmse, float) for e in evals)
    assert not [p for e in evals for p in _declared(e)]

    cmp = compare_jobs.sync(client=api, jobs=",".join(map(str, ids)))
    assert isinstance(cmp, ComparisonPublic) and sorted(cmp.job_ids) == sorted(ids)
    assert cmp.tuners == ["random"] and cmp.groups and cmp.groups[0].metrics["rmse"].n >= 1
    assert not _declared(cmp), sorted({re.sub(r"\[\d+\]", "[]", p) for p in _declared(cmp)})

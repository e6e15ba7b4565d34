"""The deployment files say what docs/service.md says: the service, a Dask scheduler with its
dashboard on loopback only, a scalable worker service from the project's image, and a Dockerfile
that installs quadtune (so ``dask worker`` finds ``run_job``)."""

from __future__ import annotations

from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def compose() -> dict:
    return yaml.safe_load((ROOT / "docker-compose.yml").read_text())


def test_compose_runs_the_service_on_a_dask_cluster():
    services = compose()["services"]
    assert set(services) == {"quadtune", "scheduler", "worker"}
    images = {name: s["image"] for name, s in services.items()}
    assert len(set(images.values())) == 1 and all(s["build"] == "." for s in services.values())  # one image
    q = services["quadtune"]
    assert q["environment"]["QUADTUNE_DASK_SCHEDULER"].endswith("tcp://scheduler:8786}")
    assert sorted(q["ports"]) == ["127.0.0.1:8000:8000", "127.0.0.1:8080:8080"]
    assert "scheduler" in q["depends_on"] and q["stop_signal"] == "SIGTERM"
    sched = services["scheduler"]
    assert sched["command"][:2] == ["dask", "scheduler"] and "8786" in sched["command"]
    assert sched["ports"] == ["127.0.0.1:8787:8787"]  # the Dask dashboard on loopback, the scheduler port unpublished
    worker = services["worker"]
    assert worker["command"][:3] == ["dask", "worker", "tcp://scheduler:8786"]
    assert "ports" not in worker and "container_name" not in worker  # nothing that stops --scale worker=4
    assert worker["restart"] == "unless-stopped"
    for s in services.values():  # every published port is on the host's loopback
        assert all(str(p).startswith("127.0.0.1:") for p in s.get("ports", []))


def test_dockerfile_installs_quadtune_with_distributed():
    text = (ROOT / "Dockerfile").read_text()
    assert "RUN pip install '.[rotorpy,postgres]'" in text and 'CMD ["quadtune", "serve"' in text
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert "\nrotorpy = [" in pyproject and "\npostgres = [" in pyproject  # the extras the image installs
    assert '"distributed>=' in pyproject  # the image's `dask` CLI comes with quadtune's dependencies


def test_serve_flag_and_environment_choose_the_dask_executor(monkeypatch):
    """``--dask-scheduler`` wins, ``QUADTUNE_DASK_SCHEDULER`` is the default, neither → the local pool."""
    from quadtune.api.server import settings_from_args
    from quadtune.cli import build_parser
    from quadtune.jobs import LocalProcessExecutor, make_executor
    from quadtune.jobs.dask_executor import DaskExecutor

    def settings(*argv: str):
        return settings_from_args(build_parser().parse_args(["serve", *argv]))

    monkeypatch.delenv("QUADTUNE_DASK_SCHEDULER", raising=False)
    assert settings().dask_scheduler is None
    assert isinstance(make_executor(2, dask_scheduler=settings().dask_scheduler), LocalProcessExecutor)
    monkeypatch.setenv("QUADTUNE_DASK_SCHEDULER", "tcp://cluster:8786")
    assert settings().dask_scheduler == "tcp://cluster:8786"
    assert settings("--dask-scheduler", "tcp://10.0.0.1:8786").dask_scheduler == "tcp://10.0.0.1:8786"
    ex = make_executor(2, dask_scheduler=settings().dask_scheduler)  # built, not connected
    assert isinstance(ex, DaskExecutor) and ex.address == "tcp://cluster:8786"
    assert ex.info() == {"executor": "dask", "scheduler": "tcp://cluster:8786", "connected": False, "workers": 0,
                         "threads": 0}

"""An in-memory :class:`~quadtune.viewer.source.ViewerSource`: flights held in a dict.

For tests, demos and the dashboard's browser tests, where no store is wanted. ``from_gains``
flies gain vectors with :func:`quadtune.evaluation.evaluate_gains`, the same path the service
uses to produce the trajectories it stores.
"""

from __future__ import annotations

from collections.abc import Sequence

from quadtune.evaluation import DEFAULT_WIND_SEED, evaluate_gains
from quadtune.sim.trajectory import Trajectory


class MemoryViewerSource:
    """Jobs ``{id: {"label", "algorithm", "seed", "status"}}`` with trajectories keyed by
    ``(job_id, scenario, wind)``."""

    def __init__(self) -> None:
        self.jobs: dict[int, dict] = {}
        self.trajectories: dict[tuple[int, str, bool], Trajectory] = {}

    def add(self, job_id: int, scenario: str, wind: bool, trajectory: Trajectory, *, label: str | None = None,
            algorithm: str = "manual", seed: int = 0) -> None:
        job = self.jobs.setdefault(job_id, {"id": job_id, "label": label or f"job {job_id}",
                                            "algorithm": algorithm, "seed": seed, "status": "succeeded"})
        if label:
            job["label"] = label
        self.trajectories[(job_id, scenario, bool(wind))] = trajectory

    def add_gains(self, job_id: int, gains, *, scenarios: Sequence[str] = ("circle",),
                  wind_seeds: Sequence[int | None] = (None, DEFAULT_WIND_SEED), label: str | None = None,
                  algorithm: str = "manual", seed: int = 0) -> None:
        """Fly ``gains`` on ``scenarios`` × wind settings and hold the flights as job ``job_id``."""
        for ev in evaluate_gains(gains, scenarios, wind_seeds):
            self.add(job_id, ev.scenario, ev.wind, ev.trajectory, label=label, algorithm=algorithm, seed=seed)

    def list_jobs(self) -> list[dict]:
        out = []
        for job_id, job in sorted(self.jobs.items()):
            trs = [{"scenario": s, "wind": w} for (j, s, w) in self.trajectories if j == job_id]
            if trs:
                out.append({**job, "trajectories": trs})
        return out

    def load(self, job_id: int, scenario: str, wind: bool) -> Trajectory | None:
        return self.trajectories.get((int(job_id), scenario, bool(wind)))

"""The store seen by the 3-D viewer (its ``ViewerSource``): which jobs have trajectories, and loading one."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker

from quadtune.sim.trajectory import Trajectory
from quadtune.store import repository as repo
from quadtune.store.models import Job


class StoreViewerSource:
    """Read-only: the viewer runs in the service process and never writes."""

    def __init__(self, session_factory: sessionmaker[Session]):
        self._factory = session_factory

    def list_jobs(self) -> list[dict]:
        with self._factory() as s:
            index = repo.trajectory_index(s)
            if not index:
                return []
            jobs = s.scalars(select(Job).where(Job.id.in_(list(index))).order_by(Job.id)).all()
            return [
                {
                    "id": j.id,
                    "label": f"#{j.id} {j.label}",
                    "algorithm": j.algorithm,
                    "seed": j.seed,
                    "status": j.status,
                    "trajectories": [{"scenario": sc, "wind": w} for sc, w in index[j.id]],
                }
                for j in jobs
            ]

    def load(self, job_id: int, scenario: str, wind: bool) -> Trajectory | None:
        with self._factory() as s:
            blob = repo.trajectory_blob(s, int(job_id), scenario, bool(wind))
        return None if blob is None else Trajectory.from_bytes(blob)

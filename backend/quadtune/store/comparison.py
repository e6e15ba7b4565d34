"""The store side of the comparison: load succeeded jobs as ``JobOutcome`` records and hand them to
the one pure ``quadtune.comparison.compare`` (docs/api.md "Comparison")."""

from __future__ import annotations

import threading
import weakref
from collections import OrderedDict, defaultdict

from sqlalchemy import select
from sqlalchemy.orm import Session

from quadtune.comparison import JobOutcome, compare
from quadtune.external.modes import CrosscheckMode
from quadtune.names import METRIC_FIELDS
from quadtune.scenarios import get_scenario
from quadtune.setups import setup_of
from quadtune.store import repository as repo
from quadtune.store.status import JobStatus


def load_outcomes(s: Session, job_ids: list[int]) -> list[JobOutcome]:
    """The succeeded ones among ``job_ids``, in job-id order, with their flights and curves."""
    jobs, _ = repo.list_jobs(s, ids=job_ids, status=JobStatus.SUCCEEDED, limit=10_000, newest_first=False)
    ids = [j.id for j in jobs]
    flights: dict[int, list[dict]] = defaultdict(list)
    for r in repo.evaluations(s, ids):
        flights[r.job_id].append({"scenario": r.scenario, "wind": bool(r.wind), "wind_seed": r.wind_seed,
                                  "diverged": bool(r.diverged), **{m: getattr(r, m) for m in METRIC_FIELDS}})
    best: dict[int, list[float]] = defaultdict(list)
    mean: dict[int, list[float]] = defaultdict(list)
    done: dict[int, list[int]] = defaultdict(list)
    for c in repo.convergence(s, ids):
        best[c.job_id].append(c.best_cost)
        mean[c.job_id].append(c.mean_cost)
        done[c.job_id].append(int(c.evaluations))
    out = []
    for j, d in zip(jobs, repo.jobs_dicts(s, jobs)):
        setup = setup_of(d["config"], d["engine_version"])
        out.append(JobOutcome(
            job_id=j.id, algorithm=j.algorithm, seed=j.seed, cost=float(d["best_cost"]),
            tuning_scenario=setup.problem.scenario_label, setup=setup,
            gains=tuple(d["gains"] or ()), evaluations=tuple(flights.get(j.id, ())),
            best_history=tuple(best.get(j.id, ())), mean_history=tuple(mean.get(j.id, ())),
            evaluation_history=tuple(done.get(j.id, ())),
            wall_s=float(j.elapsed_s or 0.0), extra={"config": d["config"]},
        ))
    return out


CACHE_SIZE = 32  # comparisons kept (each a few hundred KB at most)


class ComparisonCache:
    """Comparisons by the set of succeeded jobs they cover (docs/service.md, "Load").

    A succeeded job's gains, flights and curves never change (a retry is a new job, a deleted one
    leaves the set), so the tuple of succeeded ids among those asked for names a comparison
    exactly: one cheap id query per request, the statistics once per job set. Concurrent requests
    for the same set wait for the first one's result instead of computing it again (eight
    `/api/compare` over 100 jobs took 13-15 s each when each computed its own)."""

    def __init__(self, size: int = CACHE_SIZE):
        self.size = size
        self._done: OrderedDict[tuple[int, ...], dict] = OrderedDict()
        self._running: dict[tuple[int, ...], threading.Event] = {}
        self._lock = threading.Lock()

    def get(self, s: Session, job_ids: list[int]) -> dict:
        from quadtune.store.models import Job

        key = tuple(s.scalars(select(Job.id).where(Job.id.in_(job_ids), Job.status == JobStatus.SUCCEEDED)
                              .order_by(Job.id)))
        while True:
            with self._lock:
                if key in self._done:
                    self._done.move_to_end(key)
                    return self._done[key]
                wait = self._running.get(key)
                if wait is None:
                    self._running[key] = threading.Event()
                    break
            wait.wait()  # another request computes it; then look again (it may have failed)
        try:
            result = compare(load_outcomes(s, list(key)))
            with self._lock:
                self._done[key] = result
                while len(self._done) > self.size:
                    self._done.popitem(last=False)
            return result
        finally:
            with self._lock:
                self._running.pop(key).set()


_CACHES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # engine → its ComparisonCache
_CACHES_LOCK = threading.Lock()


def compare_jobs(s: Session, job_ids: list[int]) -> dict:
    """The comparison of the succeeded ones among ``job_ids`` (cached by that set, per database)."""
    engine = s.get_bind()
    with _CACHES_LOCK:
        cache = _CACHES.get(engine)
        if cache is None:
            cache = _CACHES[engine] = ComparisonCache()
    return cache.get(s, job_ids)


def transfer_of_jobs(s: Session, job_ids: list[int]) -> dict:
    """The transfer table (``quadtune.transfer``) of the succeeded jobs among ``job_ids``, from their
    stored cross-checks: per job the latest succeeded one in RotorPy's full model on its set-up's
    flight scenario without wind (``flight_scenario``), as the paper report flies them. Jobs without
    one are listed in ``missing`` with the scenario to fly."""
    from quadtune.transfer import TransferEntry, flight_scenario, transfer_rows

    entries, missing = [], []
    for o in load_outcomes(s, job_ids):
        scenario = flight_scenario(o)
        wanted = get_scenario(scenario).to_dict()
        done = [a.summary for a in repo.job_analyses(s, o.job_id)
                if a.kind == repo.AnalysisKind.CROSSCHECK and a.status == JobStatus.SUCCEEDED and a.summary
                and a.config.get("mode") == CrosscheckMode.FULL and a.config.get("wind_seed") is None
                and get_scenario(a.config["scenario"]).to_dict() == wanted]
        if done and done[-1] is not None:
            entries.append(TransferEntry.from_summary(o.algorithm, o.tuning_scenario, o.seed, done[-1], o.job_id))
        else:
            missing.append({"job_id": o.job_id, "scenario": scenario})
    return {"rows": [r.to_dict() for r in transfer_rows(entries)],
            "flights": [{"job_id": e.job_id, "algorithm": e.algorithm, "setup": e.setup, "model": e.model,
                         "seed": e.seed, "survived": e.survived, "exit_reason": e.exit_reason,
                         "rmse_ratio": e.rmse_ratio, "itae_ratio": e.itae_ratio} for e in entries],
            "missing": missing}

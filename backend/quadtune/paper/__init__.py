"""The paper's protocol as one experiment: tune with FPA, PSO and CMA-ES over seeds (Table 2's
settings) on each of step, circle and lemniscate (and the step under wind: the robust row), evaluate
every tuned controller on step, circle and lemniscate without and with wind, and write a report
folder with the analogues of Tables 3–4 and Figures 3–9 beside the paper's own numbers.

It is the service's pipeline without the HTTP server: the experiment's jobs go into a store (an
SQLite file in the report folder), run through an ``Executor`` on the worker's ``run_job``, and
the report renders the one comparison (``quadtune.comparison.compare``) the dashboard shows.

``run_protocol(config)`` is the Python API; ``run_paper_cli(args)`` serves ``quadtune paper``.
"""

from __future__ import annotations

import datetime as _dt
import sys
import time
from pathlib import Path

from quadtune.errors import ConfigError
from quadtune.jsonfile import check_writable_folder
from quadtune.paper.config import EXPERIMENTS_DIR, ProtocolConfig, RobustRow

__all__ = ["EXPERIMENTS_DIR", "ProtocolConfig", "run_paper_cli", "run_protocol"]


def _default_out(config: ProtocolConfig) -> Path:
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%SZ")
    return Path("reports") / f"{config.name}-{stamp}"


STORE_NAME = "paper.sqlite3"  # the protocol's store, inside the report folder unless told otherwise


def protocol_jobs(config: ProtocolConfig) -> list[tuple[dict, str]]:
    """The experiment's jobs, in queue order (tuning set-up, algorithm, seed): normalised job configs
    and labels.

    Each algorithm × seed is tuned on every ``tuning_scenarios`` entry separately (eq. 6 over the
    tested trajectory), then the robust row (``config.robust``: the step under several wind seeds).
    Every job is evaluated on ``scenarios`` without and with wind ``wind_seed`` by the worker's
    ``run_job``, exactly like a job submitted to the service. The reproduction tunes the paper's own
    objective, plain eq. 6 (``require_stable=False``); ``config.stable_scenarios`` are tuned again
    with stability-aware tuning, last, as the stability-aware set-ups reported beside it."""
    from quadtune.jobs import normalize_config
    from quadtune.setups import scenario_label

    def job(alg: str, scen: str, seed: int, wind_seeds=(), stable: bool = False) -> tuple[dict, str]:
        cfg = normalize_config(alg, [scen], config.population, config.iterations, seed, wind_seeds=wind_seeds,
                               alpha=config.alpha, hyper=config.hyper.get(alg), eval_scenarios=config.scenarios,
                               eval_wind_seed=config.wind_seed, require_stable=stable)
        return cfg, f"{alg} {scenario_label([scen], wind_seeds)}{' stable' if stable else ''} seed {seed}"

    out = [job(alg, scen, seed)
           for scen in config.tuning_scenarios for alg in config.algorithms for seed in config.seeds]
    if config.robust is not None:
        out += [job(alg, config.robust.scenario, seed, config.robust.wind_seeds)
                for alg in config.robust_algorithms() for seed in config.seeds]
    out += [job(alg, scen, seed, stable=True)
            for scen in config.stable_scenarios for alg in config.algorithms for seed in config.seeds]
    return out


def _experiment_key(config: ProtocolConfig) -> dict:
    """What makes two runs the same experiment (where the report goes, how many workers, and the
    robust row's report-only settings do not: a store made before they existed still resumes)."""
    key = {k: v for k, v in config.to_dict().items() if k not in ("out", "workers")}
    if key.get("robust"):
        key["robust"] = {k: v for k, v in key["robust"].items() if k not in RobustRow.REPORT_ONLY}
    return key


def submit_protocol(manager, config: ProtocolConfig) -> list[int]:
    """Create the experiment in the manager's store, or find the same one left by an interrupted run
    (its finished jobs are kept, failed or cancelled ones queued again); returns its job ids."""
    from quadtune.store import repository as repo
    from quadtune.store.status import RETRYABLE, JobStatus

    key = _experiment_key(config)
    with manager.factory.begin() as s:
        for exp in repo.list_experiments(s):
            if exp.preset == "paper" and exp.config == key:
                jobs, _ = repo.list_jobs(s, experiment_id=exp.id, limit=100_000, newest_first=False)
                for job in jobs:
                    repo.set_status(s, job.id, JobStatus.QUEUED, tuple(RETRYABLE))
                return [j.id for j in jobs]
    created = manager.submit_batch(config.name, "paper", key, protocol_jobs(config))
    return [j["id"] for j in created["jobs"]]


def run_protocol(config: ProtocolConfig | dict | str | Path, progress=None, *, database_url: str | None = None,
                 executor=None, dask_scheduler: str | None = None) -> Path:
    """Create the protocol's experiment in a store, run its jobs, render the report; returns its folder.

    ``config`` is a ``ProtocolConfig``, its dict form, or the path of a JSON protocol file. The store
    is ``database_url`` (default: ``paper.sqlite3`` in the report folder, so that running the same
    command again resumes an interrupted run). Jobs run on ``executor`` (default: the local worker
    pool with ``config.worker_count()`` spawned processes, or the Dask cluster at ``dask_scheduler``),
    so a script calling this must do so under ``if __name__ == "__main__":``."""
    from quadtune.jobs import make_executor
    from quadtune.jobs.driver import make_manager, run_jobs
    from quadtune.paper.report import machine, write_documents, write_figures
    from quadtune.paper.tables import View
    from quadtune.store import open_store
    from quadtune.store.comparison import compare_jobs, load_outcomes
    from quadtune.version import code_version

    if isinstance(config, dict):
        config = ProtocolConfig.from_dict(config)
    elif isinstance(config, (str, Path)):
        config = ProtocolConfig.load(config)
    out = check_writable_folder(Path(config.out) if config.out else _default_out(config), "report folder (--out)")
    say = progress or (lambda _msg: None)
    engine, factory = open_store(database_url or f"sqlite:///{(out / STORE_NAME).resolve()}")
    try:
        workers = config.worker_count()
        executor = executor or make_executor(workers, dask_scheduler=dask_scheduler)
        manager = make_manager(factory, executor)
        t0 = time.perf_counter()
        job_ids = submit_protocol(manager, config)
        ran_on: dict = {}

        def finished(job: dict) -> None:
            ran_on.update(executor.info())  # while the cluster is up (a stopped one reports no workers)
            say(f"{job['label']}: J = {job['best_cost']:.6g} ({job['elapsed_s']:.1f} s)")

        run_jobs(manager, job_ids, finished)
        tuned_s = time.perf_counter() - t0
        with factory.begin() as s:
            outcomes = load_outcomes(s, job_ids)
            cmp = compare_jobs(s, job_ids)
    finally:
        engine.dispose()
    meta = {
        "config": config.to_dict(),
        "code_version": code_version(),
        "executor": ran_on.get("executor", executor.kind),
        "workers": ran_on.get("workers", workers),
        "threads": ran_on.get("threads"),
        "machine": machine(),
        "store": database_url or STORE_NAME,
        "tuning_and_evaluation_wall_s": tuned_s,
        "run_wall_sum_s": sum(o.wall_s for o in outcomes),
    }
    view = View.of(cmp, list(config.algorithms), len(config.seeds))
    made = write_figures(out, view, config)
    meta["wall_s"] = time.perf_counter() - t0  # tuning, evaluation and figures
    meta["finished_at"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    write_documents(out, outcomes, view, config, meta, made)
    return out


def config_from_args(args) -> ProtocolConfig:
    """The protocol file (``--config``; ``--quick`` → experiments/paper-quick.json; else the paper's
    defaults) with the command line's overrides on top. Raises ValueError with a one-line message."""
    if args.config:
        base = ProtocolConfig.load(args.config)
    elif args.quick:
        base = ProtocolConfig.load(EXPERIMENTS_DIR / "paper-quick.json")
    else:
        base = ProtocolConfig()
    def names(text: str | None, flag: str) -> tuple[str, ...] | None:
        if text is None:
            return None
        out = tuple(a.strip() for a in text.split(",") if a.strip())
        if not out:
            raise ConfigError(f"{flag} needs at least one name")
        return out

    return base.with_overrides(
        algorithms=names(args.algorithms, "--algorithms"),
        tuning_scenarios=names(getattr(args, "tuning_scenarios", None), "--tuning-scenarios"),
        robust=False if getattr(args, "no_robust", False) else None,
        seeds=tuple(args.seeds) if args.seeds is not None else None,
        population=args.population,
        iterations=args.iterations,
        out=args.out,
    )


def run_paper_cli(args) -> int:
    """``quadtune paper``: a bad protocol raises ``ConfigError`` (the CLI's exit status 2)."""
    try:
        config = config_from_args(args)
    except (ValueError, TypeError) as exc:  # reading the protocol only: its values are the user's
        raise ConfigError(str(exc).splitlines()[0]) from None
    from quadtune.jobs.driver import JobsFailed

    try:
        out = run_protocol(config, progress=lambda msg: print(msg, file=sys.stderr, flush=True),
                           database_url=getattr(args, "database_url", None),
                           dask_scheduler=getattr(args, "dask_scheduler", None))
    except JobsFailed as exc:  # a run that went wrong is not a usage error: exit status 1
        print(f"quadtune: error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {out / 'report.md'} ({out / 'report.html'}, results.json, figures/)")
    return 0

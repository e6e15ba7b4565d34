"""The paper's protocol as one experiment: tune with FPA and PSO over seeds (Table 2's settings),
evaluate on step, circle and lemniscate without and with wind, and write a report folder with the
analogues of Tables 3–4 and Figures 3–9 beside the paper's own numbers.

``run_protocol(config)`` is the Python API; ``run_paper_cli(args)`` serves ``quadtune paper``.
"""

from __future__ import annotations

import datetime as _dt
import sys
import time
from pathlib import Path

from quadtune.errors import ConfigError
from quadtune.paper.config import EXPERIMENTS_DIR, ProtocolConfig

__all__ = ["EXPERIMENTS_DIR", "ProtocolConfig", "run_paper_cli", "run_protocol"]


def _default_out(config: ProtocolConfig) -> Path:
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%SZ")
    return Path("reports") / f"{config.name}-{stamp}"


def run_protocol(config: ProtocolConfig | dict | str | Path, progress=None) -> Path:
    """Run every (algorithm, seed), aggregate, and write the report folder; returns its path.

    ``config`` is a ``ProtocolConfig``, its dict form, or the path of a JSON protocol file. With
    more than one worker the runs go to a spawn-context process pool, so a script calling this must
    do so under ``if __name__ == "__main__":`` (or set ``workers=1``)."""
    from quadtune.paper.aggregate import aggregate
    from quadtune.paper.report import machine, write_documents, write_figures
    from quadtune.paper.runner import choose_workers, run_all
    from quadtune.version import code_version

    if isinstance(config, dict):
        config = ProtocolConfig.from_dict(config)
    elif isinstance(config, (str, Path)):
        config = ProtocolConfig.load(config)
    out = Path(config.out) if config.out else _default_out(config)
    t0 = time.perf_counter()
    runs = run_all(config, progress)
    tuned_s = time.perf_counter() - t0
    agg = aggregate(runs, list(config.algorithms), list(config.scenarios))
    meta = {
        "config": config.to_dict(),
        "code_version": code_version(),
        "workers": choose_workers(config),
        "machine": machine(),
        "tuning_and_evaluation_wall_s": tuned_s,
        "run_wall_sum_s": sum(r["wall_s"] for r in runs),
    }
    made = write_figures(out, runs, agg, list(config.scenarios), config.wind_seed)
    meta["wall_s"] = time.perf_counter() - t0  # tuning, evaluation and figures
    meta["finished_at"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    write_documents(out, runs, agg, config, meta, made)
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
    algorithms = None
    # cli.py's default is "fpa,pso": it overrides a protocol file only when the user changed it.
    if args.algorithms and (not (args.config or args.quick) or args.algorithms != "fpa,pso"):
        algorithms = tuple(a.strip() for a in args.algorithms.split(",") if a.strip())
        if not algorithms:
            raise ConfigError("--algorithms needs at least one name")
    return base.with_overrides(
        algorithms=algorithms,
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
    out = run_protocol(config, progress=lambda msg: print(msg, file=sys.stderr, flush=True))
    print(f"wrote {out / 'report.md'} ({out / 'report.html'}, results.json, figures/)")
    return 0

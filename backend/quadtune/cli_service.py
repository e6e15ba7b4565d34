"""``quadtune submit | jobs | wait | cancel | get``: the command line of a running service's jobs, over
``quadtune.client`` (docs/service.md, "From the command line").

``submit`` takes exactly ``tune``'s run flags (``quadtune.cli.add_job_arguments``, one spec) and
queues that run instead of flying it here. Every command talks to ``--server`` (default
``$QUADTUNE_SERVER``, else http://127.0.0.1:8000) with the token in ``$QUADTUNE_API_TOKEN``. A
refusal is the server's own message on one line with exit status 2 (``quadtune: error:
population: Input should be greater than or equal to 4 (HTTP 422)``); a job that ended failed or
cancelled, or had not ended by ``--timeout``, is exit status 1 from ``submit --wait`` and ``wait``.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from quadtune.cli import add_job_arguments, job_fields
from quadtune.errors import Conflict
from quadtune.jsonfile import check_writable_file

if TYPE_CHECKING:
    from quadtune.api.models import JobPublic
    from quadtune.client import Client

SERVER_ENV = "QUADTUNE_SERVER"
DEFAULT_SERVER = "http://127.0.0.1:8000"
EXIT_JOB_FAILED = 1  # the job ran and ended failed or cancelled (not a usage error)


def _client(args) -> Client:
    from quadtune.client import TOKEN_ENV, Client

    return Client(args.server, token=os.environ.get(TOKEN_ENV) or None)


def _line(job: JobPublic) -> str:
    """One job as one line: id, status, what it tunes, how far, its best cost."""
    cost = "-" if job.best_cost is None else f"{job.best_cost:.6g}"
    done = f"{job.iteration or 0}/{job.iterations}"
    label = f"  {job.label}" if job.label else ""
    return (f"job {job.id} {job.status}: {job.algorithm} on {job.scenario}, "
            f"{job.population} × {job.iterations}, seed {job.seed}; iteration {done}, best cost {cost}{label}")


def _show(job: JobPublic, as_json: bool) -> None:
    print(job.model_dump_json(indent=2) if as_json else _line(job))


def _finished(job: JobPublic) -> int:
    return 0 if job.status == "succeeded" else EXIT_JOB_FAILED


def _wait(qt: Client, job_id: int, timeout: float | None) -> JobPublic | None:
    """The finished job, or None after one line on stderr when ``timeout`` ran out first."""
    try:
        return qt.wait(job_id, timeout=timeout)
    except TimeoutError as exc:
        print(f"quadtune: {exc}", file=sys.stderr)
        return None


def _cmd_submit(args) -> int:
    fields = job_fields(args)
    if args.label is not None:
        fields["label"] = args.label
    if args.experiment_id is not None:
        fields["experiment_id"] = args.experiment_id
    with _client(args) as qt:
        job = qt.submit(fields)
        if args.wait:
            if not args.json:
                print(_line(job), file=sys.stderr)
            done = _wait(qt, job.id, args.timeout)
            if done is None:
                return EXIT_JOB_FAILED
            _show(done, args.json)
            return _finished(done)
    _show(job, args.json)
    return 0


def _cmd_jobs(args) -> int:
    with _client(args) as qt:
        page = qt.list(status=args.status, algorithm=args.algorithm, scenario=args.scenario_filter,
                       experiment_id=args.experiment_id, limit=args.limit, offset=args.offset)
    if args.json:
        print(page.model_dump_json(indent=2))
        return 0
    for job in page.items:
        print(_line(job))
    print(f"{len(page.items)} of {page.total} job(s)", file=sys.stderr)
    return 0


def _cmd_wait(args) -> int:
    with _client(args) as qt:
        job = _wait(qt, args.id, args.timeout)
    if job is None:
        return EXIT_JOB_FAILED
    _show(job, args.json)
    return _finished(job)


def _cmd_cancel(args) -> int:
    with _client(args) as qt:
        _show(qt.cancel(args.id), args.json)
    return 0


def _cmd_get(args) -> int:
    if args.out:  # before asking the service
        check_writable_file(args.out, "output file (--out)")
    with _client(args) as qt:
        job = qt.get(args.id)
    if not args.out:
        _show(job, args.json)
        return 0
    if job.gains is None:
        raise Conflict(f"job {job.id} is {job.status}: a job has gains only once it has succeeded")
    # the job object itself: its "gains" make it a gains file for evaluate and analyze
    Path(args.out).write_text(job.model_dump_json(indent=2) + "\n")
    print(f"job {job.id}: best cost {job.best_cost:.6g}; wrote {args.out}")
    return 0


def _id(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a job id is a whole number, not {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"a job id is at least 1, not {value}")
    return value


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--server", default=os.environ.get(SERVER_ENV) or DEFAULT_SERVER,
                        help=f"the service's URL (default ${SERVER_ENV}, else {DEFAULT_SERVER}); "
                             "the token is $QUADTUNE_API_TOKEN")
    parser.add_argument("--json", action="store_true", help="print the job object(s) as JSON")


def _timeout(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                        help="give up waiting after this long (default: wait until it ends)")


def add_service_commands(sub) -> None:
    """``submit``, ``jobs``, ``wait`` and ``get`` on the CLI's subcommand parsers."""
    s = sub.add_parser("submit", help="queue a tuning job on a running service (the same run flags as tune)")
    add_job_arguments(s)
    s.add_argument("--label", default=None, help="the job's label")
    s.add_argument("--experiment-id", type=_id, default=None, help="file the job under this experiment")
    s.add_argument("--wait", action="store_true", help="wait until it ends; exit status 1 unless it succeeded")
    _timeout(s)
    _common(s)
    s.set_defaults(func=_cmd_submit)

    j = sub.add_parser("jobs", help="list a running service's jobs, newest first")
    j.add_argument("--status", default=None, help="only jobs in this status (queued, running, succeeded, ...)")
    j.add_argument("--algorithm", "-a", default=None, help="only this tuner's jobs")
    j.add_argument("--scenario", "-s", dest="scenario_filter", default=None, help="only jobs tuned on this scenario")
    j.add_argument("--experiment-id", type=_id, default=None, help="only this experiment's jobs")
    j.add_argument("--limit", type=int, default=50, help="at most this many (default 50; the service allows 500)")
    j.add_argument("--offset", type=int, default=0, help="skip this many of the newest")
    _common(j)
    j.set_defaults(func=_cmd_jobs)

    w = sub.add_parser("wait", help="wait until a job ends (on the event stream); exit status 1 unless it succeeded")
    w.add_argument("id", type=_id, help="the job's id")
    _timeout(w)
    _common(w)
    w.set_defaults(func=_cmd_wait)

    c = sub.add_parser("cancel", help="cancel a queued or running job")
    c.add_argument("id", type=_id, help="the job's id")
    _common(c)
    c.set_defaults(func=_cmd_cancel)

    g = sub.add_parser("get", help="show a job, or write its result (gains included) to a file")
    g.add_argument("id", type=_id, help="the job's id")
    g.add_argument("--out", "-o", default=None,
                   help="write the job object, its gains included, here: a gains file for evaluate and analyze")
    _common(g)
    g.set_defaults(func=_cmd_get)

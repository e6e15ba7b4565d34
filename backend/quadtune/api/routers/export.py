"""``/api/export/{jobs,convergence,metrics}.{csv,json}``: the stored rows, flat, for other tools
(six operations: each export as CSV and as typed JSON).

Every convergence and metrics row says whose it is (job id, label, algorithm, seed, tuning
scenario), and a CSV's file name says what it holds (``convergence-job-7.csv``,
``metrics-experiment-3.csv``): a downloaded file read later, away from the page that made it,
still names its run."""

from __future__ import annotations

import csv
import io
import json
from types import GenericAlias
from typing import Annotated

from fastapi import APIRouter, Query
from fastapi.responses import JSONResponse, Response
from sqlalchemy.orm import Session

from quadtune.api.deps import ExperimentFilter, SessionDep, parse_ids
from quadtune.api.models import (
    CSV,
    READ,
    ConvergenceExportRowPublic,
    JobExportRowPublic,
    MetricsExportRowPublic,
    responses,
)
from quadtune.control import GAIN_NAMES
from quadtune.scenarios import get_scenario
from quadtune.store import repository as repo
from quadtune.store.models import EVALUATION_FIELDS
from quadtune.store.serialize import CONVERGENCE_FIELDS, convergence_to_dict

router = APIRouter(prefix="/api/export", tags=["export"])
JobsFilter = Annotated[str | None, Query(description="only these jobs: a comma list of ids")]
JOB_COLUMNS = ("id", "experiment_id", "label", "tags", "notes", "status", "algorithm", "scenario", "scenarios",
               "scenario_specs", "population", "iterations", "seed", "alpha", "wind_seeds", "created_at", "started_at",
               "finished_at", "elapsed_s", "tuning_s", "evaluations", "best_cost", *GAIN_NAMES, "code_version",
               "engine_version")
WHOSE = ("job_id", "label", "algorithm", "seed", "tuning_scenario")  # the run a convergence or metric row is of
COLUMNS = {"jobs": JOB_COLUMNS, "convergence": (*WHOSE, *CONVERGENCE_FIELDS),
           "metrics": (*WHOSE, *EVALUATION_FIELDS)}


def _whose(job) -> dict:
    scen = "+".join(s if isinstance(s, str) else str(s.get("type")) for s in (job.scenarios or [job.scenario]))
    return {"job_id": job.id, "label": job.label, "algorithm": job.algorithm, "seed": job.seed, "tuning_scenario": scen}


def _file_name(kind: str, experiment_id: int | None, ids: list[int] | None) -> str:
    """``convergence-job-7``, ``convergence-jobs-7-8``, ``convergence-experiment-3`` or ``convergence-all``."""
    if experiment_id is not None:
        return f"{kind}-experiment-{experiment_id}"
    if ids:
        return f"{kind}-job-{ids[0]}" if len(ids) == 1 else f"{kind}-jobs-{'-'.join(map(str, ids[:20]))}"
    return f"{kind}-all"


def _jobs(s: Session, experiment_id: int | None, jobs: str | None):
    ids = parse_ids(jobs)
    if experiment_id is not None:
        repo.require_experiment(s, experiment_id)
    if ids:
        repo.require_jobs(s, ids)
    found, _ = repo.list_jobs(s, experiment_id=experiment_id, ids=ids, limit=100_000, newest_first=False)
    return found


def _job_rows(s: Session, jobs, fmt: str) -> list[dict]:
    """One flat row per job. The CSV's cells are scalars (scenario names "+"-joined with their
    specs as JSON beside them, wind seeds space-joined, tags comma-joined); the JSON keeps the lists
    as lists (``scenarios`` the names, ``scenario_specs`` the specs), as the job object has them."""
    rows = []
    for d in repo.jobs_dicts(s, jobs):
        gains = d["gains"] or [None] * len(GAIN_NAMES)
        row = {k: d[k] for k in JOB_COLUMNS if k in d}
        names = [get_scenario(spec).name for spec in d["scenarios"]]
        row["scenarios"], row["scenario_specs"] = names, d["scenarios"]
        if fmt == "csv":
            row["scenarios"] = "+".join(names)
            row["scenario_specs"] = json.dumps(d["scenarios"], separators=(",", ":"))
            row["wind_seeds"] = " ".join(map(str, d["wind_seeds"]))
            row["tags"] = ", ".join(d["tags"])  # tags hold no commas (JobUpdate)
        row.update(dict(zip(GAIN_NAMES, gains, strict=True)))
        rows.append({k: row.get(k) for k in JOB_COLUMNS})
    return rows


# A spreadsheet runs a cell that starts with one of these as a formula (CSV injection, OWASP):
# ``=cmd|' /C calc'!A0`` in a label would run on the machine of whoever opens the export.
FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def csv_cell(value):
    """A text cell that a spreadsheet would read as a formula gets a leading ``'`` (OWASP's
    neutralisation); numbers are never touched (a negative cost stays a number)."""
    if isinstance(value, str) and value.startswith(FORMULA_START):
        return "'" + value
    return value


def _render(rows: list[dict], fmt: str, name: str, file_name: str = "") -> Response:
    if fmt == "json":
        return JSONResponse(rows)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS[name])  # the header also when there are no rows
    w.writeheader()
    w.writerows({k: csv_cell(v) for k, v in row.items()} for row in rows)
    return Response(buf.getvalue(), media_type="text/csv",
                    headers={"Content-Disposition": f'attachment; filename="{file_name or name}.csv"'})


def _rows(s: Session, kind: str, fmt: str, experiment_id: int | None, jobs: str | None) -> list[dict]:
    found = _jobs(s, experiment_id, jobs)
    if kind == "jobs":
        return _job_rows(s, found, fmt)
    whose = {j.id: _whose(j) for j in found}
    if kind == "convergence":
        return [{**whose[r.job_id], **convergence_to_dict(r)} for r in repo.convergence(s, list(whose))]
    return [{**whose[r.job_id], **r.to_dict()} for r in repo.evaluations(s, list(whose))]


#: Each export's JSON row model; every export is two operations, one per media type, so each has
#: one response schema (``export_jobs_csv``: text/csv; ``export_jobs_json``: a typed array).
ROW_MODELS = {"jobs": JobExportRowPublic, "convergence": ConvergenceExportRowPublic,
              "metrics": MetricsExportRowPublic}
WHAT = {"jobs": "one row per job, its gains as columns", "convergence": "one row per job and completed iteration",
        "metrics": "one row per evaluation flight of the jobs' best gains"}


def _add_exports(kind: str) -> None:
    def export_csv(s: SessionDep, experiment_id: ExperimentFilter = None, jobs: JobsFilter = None) -> Response:
        return _render(_rows(s, kind, "csv", experiment_id, jobs), "csv", kind,
                       _file_name(kind, experiment_id, parse_ids(jobs)))

    def export_json(s: SessionDep, experiment_id: ExperimentFilter = None, jobs: JobsFilter = None) -> Response:
        return _render(_rows(s, kind, "json", experiment_id, jobs), "json", kind)

    rows = GenericAlias(list, (ROW_MODELS[kind],))  # list[the row model], the model chosen at run time
    for fmt, endpoint in (("csv", export_csv), ("json", export_json)):
        csv_only = fmt == "csv"
        router.add_api_route(f"/{kind}.{fmt}", endpoint, methods=["GET"], operation_id=f"export_{kind}_{fmt}",
                             summary=f"Export {kind} as {fmt.upper()}", description=WHAT[kind] + ".",
                             response_class=Response if csv_only else JSONResponse,
                             response_model=None if csv_only else rows,
                             responses={**CSV, **responses(*READ, 404)} if csv_only else responses(*READ, 404))


for _kind in COLUMNS:
    _add_exports(_kind)

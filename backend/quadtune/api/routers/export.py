"""``/api/export/{jobs,convergence,metrics}.{csv,json}``: the stored rows, flat, for other tools."""

from __future__ import annotations

import csv
import io
from typing import Literal

from fastapi import APIRouter
from fastapi.responses import JSONResponse, Response
from sqlalchemy.orm import Session

from quadtune.api.deps import ExperimentFilter, SessionDep, parse_ids
from quadtune.api.models import CSV, READ, responses
from quadtune.control import GAIN_NAMES
from quadtune.store import repository as repo
from quadtune.store.models import EVALUATION_FIELDS
from quadtune.store.serialize import CONVERGENCE_FIELDS, convergence_to_dict

router = APIRouter(prefix="/api/export", tags=["export"])
JOB_COLUMNS = ("id", "experiment_id", "label", "tags", "notes", "status", "algorithm", "scenario", "population",
               "iterations", "seed", "alpha", "wind_seeds", "created_at", "started_at", "finished_at", "elapsed_s",
               "evaluations", "best_cost", *GAIN_NAMES, "code_version")
COLUMNS = {"jobs": JOB_COLUMNS, "convergence": ("job_id", *CONVERGENCE_FIELDS),
           "metrics": ("job_id", "algorithm", "seed", *EVALUATION_FIELDS)}


def _jobs(s: Session, experiment_id: int | None, jobs: str | None):
    ids = parse_ids(jobs)
    if experiment_id is not None:
        repo.require_experiment(s, experiment_id)
    if ids:
        repo.require_jobs(s, ids)
    found, _ = repo.list_jobs(s, experiment_id=experiment_id, ids=ids, limit=100_000, newest_first=False)
    return found


def _job_rows(s: Session, jobs, fmt: str) -> list[dict]:
    """One flat row per job. The CSV's cells are scalars (wind seeds space-joined, tags
    comma-joined); the JSON keeps both as lists, as the job object has them."""
    rows = []
    for d in repo.jobs_dicts(s, jobs):
        gains = d["gains"] or [None] * len(GAIN_NAMES)
        row = {k: d[k] for k in JOB_COLUMNS if k in d}
        if fmt == "csv":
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


def _render(rows: list[dict], fmt: str, name: str) -> Response:
    if fmt == "json":
        return JSONResponse(rows)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS[name])  # the header also when there are no rows
    w.writeheader()
    w.writerows({k: csv_cell(v) for k, v in row.items()} for row in rows)
    return Response(buf.getvalue(), media_type="text/csv",
                    headers={"Content-Disposition": f'attachment; filename="{name}.csv"'})


@router.get("/{kind}.{fmt}", response_class=Response, responses={**CSV, **responses(*READ, 404)})
def export(kind: Literal["jobs", "convergence", "metrics"], fmt: Literal["csv", "json"], s: SessionDep,
           experiment_id: ExperimentFilter = None, jobs: str | None = None) -> Response:
    found = _jobs(s, experiment_id, jobs)
    if kind == "jobs":
        rows = _job_rows(s, found, fmt)
    elif kind == "convergence":
        rows = [{"job_id": r.job_id, **convergence_to_dict(r)} for r in repo.convergence(s, [j.id for j in found])]
    else:
        by_id = {j.id: j for j in found}
        rows = [{"job_id": r.job_id, "algorithm": by_id[r.job_id].algorithm, "seed": by_id[r.job_id].seed,
                 **r.to_dict()} for r in repo.evaluations(s, list(by_id))]
    return _render(rows, fmt, kind)

"""What the manager knows outside the database: the jobs it reported succeeded, and the one-line
reason a write failed.

SQLite in WAL mode keeps recent commits in ``quadtune.sqlite3-wal`` until a checkpoint copies them
into the database file. Delete that file after a crash (a well-meant clean-up) and those commits
are gone without a word: succeeded jobs are ``running`` again and the restart requeues them. The
journal — one job id per line, appended after each success commit — lets the next start say so.
"""

from __future__ import annotations

import logging
from pathlib import Path

from sqlalchemy import select
from sqlalchemy.orm import Session

from quadtune.store.models import Job
from quadtune.store.status import JobStatus

log = logging.getLogger("quadtune.jobs")


class SuccessJournal:
    def __init__(self, path: Path):
        self.path = Path(path)

    def succeeded(self, job_id: int) -> None:
        try:
            with self.path.open("a") as f:
                f.write(f"{int(job_id)}\n")
        except OSError as exc:  # the journal is a diagnosis aid: never let it fail a job
            log.debug("success journal %s not written: %s", self.path, exc)

    def ids(self) -> set[int]:
        try:
            text = self.path.read_text()
        except OSError:
            return set()
        return {int(line) for line in text.split() if line.isdigit()}

    def lost(self, s: Session) -> dict[int, str]:
        """Jobs the journal saw succeed that the database now has in another state: id → status."""
        ids = sorted(self.ids())
        out: dict[int, str] = {}
        for i in range(0, len(ids), 500):
            chunk = ids[i:i + 500]
            for job_id, status in s.execute(select(Job.id, Job.status).where(Job.id.in_(chunk))):
                if status != JobStatus.SUCCEEDED:
                    out[job_id] = str(status)
        return out


def storage_reason(exc: BaseException) -> str:
    """One line saying why a write failed, with "disk full" / "read-only" spelled out."""
    text = str(getattr(exc, "orig", None) or exc).strip().splitlines()
    msg = text[0][:300] if text else type(exc).__name__
    low = msg.lower()
    if "disk is full" in low or "no space left" in low:
        return f"disk full ({msg})"
    if "readonly" in low or "read-only" in low:
        return f"the data folder is read-only ({msg})"
    return f"{type(exc).__name__}: {msg}"

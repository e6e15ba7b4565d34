"""Where the viewer gets flights from, and what a playback selection is.

``ViewerSource`` is the viewer's one seam to the data (docs/viewer.md): the service implements it
over the store
(``quadtune.store.viewer_source.StoreViewerSource``); tests use an in-memory one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol
from urllib.parse import quote, unquote

from quadtune.sim.trajectory import Trajectory
from quadtune.store.models import ID_MAX


class ViewerSource(Protocol):
    def list_jobs(self) -> list[dict]:
        """``[{"id", "label", "algorithm", "seed", "status", "trajectories": [{"scenario", "wind"}]}]``,
        only jobs with stored trajectories."""

    def load(self, job_id: int, scenario: str, wind: bool) -> Trajectory | None: ...


@dataclass(frozen=True)
class Selection:
    """Which jobs to overlay, on which scenario, with or without wind."""

    jobs: tuple[int, ...] = ()
    scenario: str | None = None
    wind: bool = False

    @classmethod
    def from_query(cls, jobs: str | None, scenario: str | None, wind: str | bool | None) -> Selection:
        """Parse the page's query (``jobs=1,2&scenario=lemniscate&wind=0``); lenient on junk ids: an id
        that is not ASCII digits (``str.isdigit`` also takes "¹", which ``int`` refuses) or lies outside
        SQLite's 1..2^63-1 (it would overflow the query) is dropped, not a server error."""
        ids = tuple(int(j) for j in (jobs or "").replace(" ", "").split(",")
                    if j.isascii() and j.isdigit() and 1 <= int(j) <= ID_MAX)
        if isinstance(wind, str):
            wind_on = wind.strip().lower() in ("1", "true", "yes", "on")
        else:
            wind_on = bool(wind)
        return cls(ids, scenario or None, wind_on)

    def to_path(self) -> str:
        """The websocket path that carries this selection: ``/select/<jobs>/<scenario>/<wind>``.
        Path segments (not a query) because the whole URL travels inside viser's own
        ``?websocket=`` parameter, where a second ``&`` would split it."""
        jobs = ",".join(str(j) for j in self.jobs) or "-"
        return f"/select/{jobs}/{quote(self.scenario or '-', safe='')}/{int(self.wind)}"

    @classmethod
    def from_path(cls, path: str | None) -> Selection | None:
        """Inverse of :meth:`to_path`; None for any other path (a plain viser client)."""
        if not path:
            return None
        parts = path.split("?", 1)[0].strip("/").split("/")
        if len(parts) not in (4, 5) or parts[0] != "select":
            return None
        scen = unquote(parts[2])
        return cls.from_query(parts[1] if parts[1] != "-" else "", None if scen == "-" else scen, parts[3])


def tab_from_path(path: str | None) -> str | None:
    """The page's tab token, an optional fifth segment ``/select/<jobs>/<scenario>/<wind>/<tab>``:
    the /viewer page asks ``/api/viewer/info?tab=`` for what that tab shows now."""
    if not path:
        return None
    parts = path.split("?", 1)[0].strip("/").split("/")
    return parts[4] if len(parts) == 5 and parts[0] == "select" and parts[4].isalnum() else None


def available(jobs: list[dict]) -> tuple[list[str], dict[int, dict]]:
    """Scenario names found in ``jobs`` (first-seen order) and the jobs by id."""
    scenarios: list[str] = []
    for job in jobs:
        for tr in job.get("trajectories", []):
            if tr["scenario"] not in scenarios:
                scenarios.append(tr["scenario"])
    return scenarios, {int(j["id"]): j for j in jobs}


def has_trajectory(job: dict, scenario: str, wind: bool) -> bool:
    return any(tr["scenario"] == scenario and bool(tr["wind"]) == wind for tr in job.get("trajectories", []))


def resolve(selection: Selection | None, jobs: list[dict]) -> Selection:
    """Fill a partial or missing selection from what the source holds: unknown ids are dropped, a
    missing scenario becomes the first job's first one, and no jobs means the newest job that has
    the scenario with that wind setting."""
    sel = selection or Selection()
    scenarios, by_id = available(jobs)
    ids = tuple(j for j in sel.jobs if j in by_id)
    scenario = sel.scenario
    if scenario is None or scenario not in scenarios:
        first = next((by_id[j] for j in ids), jobs[0] if jobs else None)
        trs = first.get("trajectories", []) if first else []
        match = [tr for tr in trs if bool(tr["wind"]) == sel.wind] or trs
        scenario = match[0]["scenario"] if match else None
    if not ids and scenario is not None:
        newest = sorted((j for j in jobs if has_trajectory(j, scenario, sel.wind)), key=lambda j: -int(j["id"]))
        ids = (int(newest[0]["id"]),) if newest else ()
    return Selection(ids, scenario, sel.wind)

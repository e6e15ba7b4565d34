"""The dashboard as an experiment tracker, end to end: a real ``quadtune serve`` (uvicorn, SQLite
file, worker processes, the viser viewer) and Debian's Chromium through playwright.

Covered here: tags and notes on jobs (REST and page), the experiments page (rename, notes, delete
with its jobs), filters and sort in the URL, bulk cancel, the analysis views and config diff of the
compare page, no sideways scrolling at 390 and 1400 px on every page (with screenshots of each in
test-artifacts/), the dark theme, the viewer's "not found", and recovery after a real restart
(SIGTERM, started again on the same port) of both the pages and the 3-D viewer.

One server and one browser for the module (the restart test has its own server: it stops it);
budgets are tiny so the file stays near a minute and a half on 2 cores.
"""

from __future__ import annotations

import contextlib
import re
from pathlib import Path

import httpx
import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from tests.support.browser import chromium_available
from tests.support.live_server import free_port, live_server, wait_job, wait_until

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not chromium_available(), reason="Debian's chromium is not installed (make chromium)"),
]

TINY = {"population": 10, "iterations": 4}
# 4xx answers the tests provoke on purpose, and the refused connections while the service is down
EXPECTED = ("status of 404", "status of 409", "status of 422", "ERR_CONNECTION_REFUSED", "ERR_EMPTY_RESPONSE",
            "net::ERR_", "EventSource")
WIDTHS = (390, 1400)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("tracker"), workers=2, viewer=True) as srv:
        yield srv


@pytest.fixture(scope="module")
def runs(client):
    """An experiment of two tiny jobs (FPA, PSO) and one robust job (step + circle), all finished."""
    r = client.post("/api/experiments", json={"name": "tiny pair", "algorithms": ["fpa", "pso"], "seeds": [0],
                                               "scenarios": ["step"], **TINY})
    assert r.status_code == 201, r.text
    exp = r.json()
    r = client.post("/api/jobs", json={"algorithm": "pso", "scenarios": ["step", "circle"], "seed": 3, **TINY})
    assert r.status_code == 201, r.text
    robust = r.json()["id"]
    jobs = [wait_job(client, i, timeout=90.0) for i in [*exp["job_ids"], robust]]
    assert all(j["status"] == "succeeded" for j in jobs), jobs
    return {"experiment": exp["id"], "pair": exp["job_ids"], "robust": robust}


def _open(page, url: str, route: str) -> None:
    page.goto(f"{url}/{route}", timeout=120_000)
    page.wait_for_selector("#live-status[data-state='live']")


# What "fits" means at a width (issue 26): the page never scrolls sideways; a table box never runs past
# the screen, and a table wider than its box scrolls inside it (at 1400 px only the config diff, up to
# 12 runs side by side, and a jobs table with columns the user added may: Table 3/4 blocks, the jobs
# and metrics tables fit); a caption spans its
# table (on a phone it had shrunk to one word a line); no plot toolbar covers a plot title; a plot is
# no wider than the screen and its text is at least 11 px.
FITS = """() => {
  const doc = document.documentElement;
  const out = [];
  const W = window.innerWidth;
  if (doc.scrollWidth > W + 1) out.push(`page ${doc.scrollWidth} > ${W}`);
  const visible = (el) => el.getClientRects().length > 0 && !el.closest('[hidden], details:not([open])');
  for (const w of document.querySelectorAll('.table-wrap')) {
    if (!visible(w)) continue;
    const t = w.querySelector('table');
    const name = t?.id || t?.className;
    const right = w.getBoundingClientRect().right;
    if (right > W + 1) out.push(`table box ${name} ends at ${right}`);
    const scrolls = w.scrollWidth > w.clientWidth + 1;
    const own = ['auto', 'scroll'].includes(getComputedStyle(w).overflowX);
    if (scrolls && !own) out.push(`table ${name} overflows its box`);
    const wideByChoice = t?.id === 'config-diff-table' || t?.classList.contains('chosen-columns');
    if (scrolls && W >= 1400 && !wideByChoice) {
      out.push(`table ${name} ${w.scrollWidth} > ${w.clientWidth}`);
    }
  }
  for (const c of document.querySelectorAll('caption')) {
    const t = c.closest('table');
    if (!visible(c) || c.classList.contains('sr-only')) continue;
    if (c.getBoundingClientRect().width < 0.6 * Math.min(t.getBoundingClientRect().width, W - 40))
      out.push(`caption "${c.textContent.slice(0, 30)}" ${Math.round(c.getBoundingClientRect().width)} px wide`);
  }
  const hit = (a, b) => a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom;
  for (const p of document.querySelectorAll('.plotted')) {
    if (!visible(p) || !p._fullLayout) continue;
    const bar = p.querySelector('.modebar');
    for (const title of p.querySelectorAll('.gtitle')) {
      if (bar && hit(bar.getBoundingClientRect(), title.getBoundingClientRect())) out.push(`toolbar on ${p.id}`);
    }
    if (p._fullLayout.width > W) out.push(`plot ${p.id} ${p._fullLayout.width} px wide`);
    if (p._fullLayout.font.size < 11) out.push(`plot ${p.id} text ${p._fullLayout.font.size} px`);
  }
  return out;
}"""


def _fits(page, browser, name: str) -> None:
    """Neither the page nor any table scrolls sideways; then a screenshot of the page."""
    with contextlib.suppress(PlaywrightTimeout):  # plotly redraws a moment after a resize
        page.wait_for_function(f"() => ({FITS})().length === 0", timeout=5_000)
    assert page.evaluate(FITS) == [], name
    browser.screenshot(page, name)


# ---- REST: tags, notes, experiments ---------------------------------------------------------------


def test_tags_and_notes_over_rest(client, runs):
    job_id = runs["robust"]
    r = client.patch(f"/api/jobs/{job_id}", json={"tags": ["baseline", " windy ", "Baseline"], "notes": "first try"})
    assert r.status_code == 200, r.text
    assert (r.json()["tags"], r.json()["notes"]) == (["baseline", "windy"], "first try")
    # only what describes the run may change; a bad tag names its field
    r = client.patch(f"/api/jobs/{job_id}", json={"seed": 4})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][-1] == "seed"
    r = client.patch(f"/api/jobs/{job_id}", json={"tags": [""]})
    assert r.status_code == 422 and "tags" in r.json()["detail"][0]["loc"]
    assert client.patch("/api/jobs/99999", json={"notes": "x"}).status_code == 404
    assert client.get(f"/api/jobs/{job_id}").json()["tags"] == ["baseline", "windy"]


def test_experiment_rename_and_notes_over_rest(client, runs):
    exp = runs["experiment"]
    r = client.patch(f"/api/experiments/{exp}", json={"name": "renamed pair", "notes": "for Table 3"})
    assert r.status_code == 200 and (r.json()["name"], r.json()["notes"]) == ("renamed pair", "for Table 3")
    assert client.patch(f"/api/experiments/{exp}", json={"name": ""}).status_code == 422
    assert client.patch("/api/experiments/9999", json={"name": "x"}).status_code == 404


def test_bounds_and_hyper_parameters_are_refused_by_field_in_plain_words(client):
    """Issue 26: a negative lower bound (gains are non-negative) and a bound of 1e9 are 422s naming
    the bound, in a sentence (not pydantic's "Input should be…"); a bad hyper-parameter names itself
    in loc, for a job and for each algorithm of an experiment."""
    lower = [0.0] * 18
    lower[3] = -1.0
    upper = [8.0] * 18
    upper[5] = 1e9
    r = client.post("/api/jobs", json={"algorithm": "fpa", "lower": lower, "upper": upper, **TINY})
    assert r.status_code == 422, r.text
    by_loc = {tuple(d["loc"]): d["msg"] for d in r.json()["detail"]}
    assert set(by_loc) == {("body", "lower", 3), ("body", "upper", 5)}, by_loc
    assert all("between 0 and 1,000,000" in m and "non-negative" in m for m in by_loc.values()), by_loc
    assert not any(m.startswith(("Input should", "Value error")) for m in by_loc.values())
    r = client.post("/api/jobs", json={"algorithm": "fpa", "hyper": {"p": 7}, **TINY})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "hyper", "p"], r.text
    assert r.json()["detail"][0]["msg"] == "fpa hyper-parameter p must be a finite number in [0, 1]"
    r = client.post("/api/experiments", json={"algorithms": ["pso", "cmaes"], "hyper": {"cmaes": {"sigma0": 2}},
                                               **TINY})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "hyper", "cmaes", "sigma0"], r.text
    meta = client.get("/api/meta").json()
    assert meta["limits"]["gain_bound_max"] == 1e6 and meta["algorithms"]["fpa"]["ranges"]["p"] == [0.0, 1.0]


def test_elapsed_is_wall_time_and_exports_say_whose_rows_they_are(client, runs):
    """Issue 26: elapsed_s is the job's wall time (start to end: start-up, tuning, evaluation
    flights), the tuning loop alone is tuning_s; a convergence CSV names its job in every row and in
    its file name; /api/estimate gives the speed the forms estimate with."""
    from datetime import datetime

    job = client.get(f"/api/jobs/{runs['pair'][0]}").json()
    wall = (datetime.fromisoformat(job["finished_at"]) - datetime.fromisoformat(job["started_at"])).total_seconds()
    assert job["elapsed_s"] == pytest.approx(wall, abs=1e-3)
    assert 0 < job["tuning_s"] < job["elapsed_s"]
    r = client.get("/api/export/convergence.csv", params={"jobs": str(job["id"])})
    assert f'filename="convergence-job-{job["id"]}.csv"' in r.headers["content-disposition"]
    header, first = r.text.splitlines()[:2]
    assert header.startswith("job_id,label,algorithm,seed,tuning_scenario,iteration")
    assert first.startswith(f"{job['id']},{job['label']},{job['algorithm']},{job['seed']},step,0,")
    r = client.get("/api/export/metrics.csv", params={"experiment_id": runs["experiment"]})
    assert f'filename="metrics-experiment-{runs["experiment"]}.csv"' in r.headers["content-disposition"]
    speed = client.get("/api/estimate").json()
    assert speed["workers"] == 2 and speed["flight_seconds_per_s"] > 0 and speed["overhead_s"] >= 0
    assert speed["source"] == "default" and speed["measured_jobs"] == 0  # tiny jobs do not time the kernel


def test_filter_language_over_rest(client, runs):
    """Issue 26 step 2: ?filter= on jobs and experiments; a filter that cannot run is a 422 on
    filter naming the bad token."""
    pso = runs["pair"][1]
    r = client.get("/api/jobs", params={"filter": 'algorithm = "pso" and scenario = "step" and seed = 0'})
    assert r.status_code == 200 and [j["id"] for j in r.json()["items"]] == [pso] and r.json()["total"] == 1
    r = client.get("/api/jobs", params={"filter": 'algorithm = "pso" and best_cost < 1e9 and hyper.w >= 0'})
    assert {j["id"] for j in r.json()["items"]} >= {pso}
    r = client.get("/api/jobs", params={"filter": "best_cost <"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["query", "filter"]
    assert "unexpected the end of the filter at position 12" in r.json()["detail"][0]["msg"]
    r = client.get("/api/jobs", params={"filter": 'colour = "red"'})
    assert r.status_code == 422 and "unknown field 'colour'" in r.json()["detail"][0]["msg"]
    r = client.get("/api/experiments", params={"filter": 'name ilike "%PAIR%"'})
    assert r.status_code == 200 and runs["experiment"] in [e["id"] for e in r.json()]
    assert client.get("/api/experiments", params={"filter": "seed = 1"}).status_code == 422


# ---- pages ----------------------------------------------------------------------------------------


NOTE = "the gains look sane"


def test_job_page_edits_tags_and_notes_and_jobs_page_finds_them(page, browser, server, client, runs):
    job_id = runs["pair"][0]
    _open(page, server.url, f"#/jobs/{job_id}")
    page.wait_for_selector("#job-notes-form")
    page.fill("#job-tags", "tuned, keep")
    page.fill("#job-notes", NOTE)
    page.click("#save-notes")
    page.wait_for_function(f"() => fetch('/api/jobs/{job_id}').then(r => r.json()).then(j => j.notes === '{NOTE}')")
    stored = client.get(f"/api/jobs/{job_id}").json()
    assert (stored["tags"], stored["notes"]) == (["tuned", "keep"], NOTE)
    # shown as a column and searchable, and the search lands in the URL
    _open(page, server.url, "#/jobs")
    page.fill("#filter-text", "keep")
    page.wait_for_function("() => document.querySelectorAll('#jobs-table tbody tr[data-job-id]').length === 1")
    row = page.locator(f"#jobs-table tr[data-job-id='{job_id}']")
    cell = row.locator(".tags-cell").inner_text()
    assert "tuned" in cell and NOTE in cell
    assert "q=keep" in page.url
    page.fill("#filter-text", "")


@pytest.mark.parametrize("width", WIDTHS)
def test_form_puts_each_error_beside_its_field_and_drops_stale_ones(page, server, width):
    """Issue 26: a hyper-parameter out of its range, a bound of 1e9 and a negative lower bound are
    refused beside their fields (not in the banner), in words; editing a field drops its message."""
    page.set_viewport_size({"width": width, "height": 900})
    _open(page, server.url, "#/new")
    page.fill("#f-hyper-fpa-p", "7")
    page.click("#bounds-details summary")
    page.fill("#f-upper-5", "1e9")
    page.fill("#f-lower-3", "-1")
    page.click("#submit")
    page.wait_for_selector("#f-hyper-fpa-p[aria-invalid='true']")
    beside = {f: page.inner_text(f"#err-{f}") for f in ("hyper-fpa-p", "upper-5", "lower-3")}
    assert beside["hyper-fpa-p"] == "must be at most 1", beside
    assert beside["upper-5"] == "must be at most 1,000,000" and beside["lower-3"] == "must be at least 0", beside
    assert page.inner_text("#form-errors") == ""  # nothing only in the banner
    page.fill("#f-upper-5", "3")
    assert page.get_attribute("#f-upper-5", "aria-invalid") is None
    assert page.inner_text("#err-upper-5") == ""
    assert page.get_attribute("#f-lower-3", "aria-invalid") == "true"  # the others keep theirs


def test_paper_preset_says_what_it_queues_and_how_long_before_submitting(page, server, client):
    """Issue 26: the preset's toast and the estimate name the jobs /api/meta's preset queues (the
    same count docs/dashboard.md gives), with a time from /api/estimate before anything is sent."""
    preset = client.get("/api/meta").json()["presets"]["paper"]
    n = len(preset["algorithms"]) * len(preset["seeds"]) * len(preset["scenarios"])
    docs = (Path(__file__).resolve().parents[1] / "docs" / "dashboard.md").read_text()
    assert f"{n} jobs" in docs and all(a in docs for a in ("FPA, PSO and CMA-ES", "step, circle and lemniscate"))
    _open(page, server.url, "#/new")
    page.wait_for_function("() => document.getElementById('estimate').textContent.startsWith('Estimated time')")
    assert "1 job(s)" in page.inner_text("#estimate")
    page.click("#preset-paper")
    page.wait_for_function(f"() => document.getElementById('estimate').textContent.includes('for {n} job(s)')")
    assert f"{n} jobs" in page.inner_text("#toasts")
    speed = client.get("/api/estimate").json()
    assert f"on {speed['workers']} worker(s)" in page.inner_text("#estimate")


@pytest.mark.parametrize("width", WIDTHS)
def test_jobs_list_shows_labels_and_clears_its_filters(page, browser, server, runs, width):
    """Issue 26: the label is a column; status=all from an old link is the "all" filter, not a
    blank one; *Clear filters* drops every filter of a past visit (and from the URL)."""
    page.set_viewport_size({"width": width, "height": 900})
    _open(page, server.url, "#/jobs?status=all&algorithm=pso")
    page.wait_for_selector("#jobs-table tbody tr[data-job-id]")
    assert page.input_value("#filter-status") == "" and page.input_value("#filter-algorithm") == "pso"
    label = page.locator(f"#jobs-table tr[data-job-id='{runs['pair'][1]}'] td.label-cell").inner_text()
    assert label == "pso step seed 0"
    assert page.locator("#jobs-table th[data-key='label']").count() == 1
    shown = page.locator("#jobs-table tbody tr[data-job-id]").count()
    _open(page, server.url, "#/jobs")  # a later visit: the last filters of the session still apply
    page.wait_for_function(f"() => document.querySelectorAll('#jobs-table tbody tr[data-job-id]').length === {shown}")
    assert page.is_enabled("#clear-filters")
    page.click("#clear-filters")
    page.wait_for_function("() => !location.hash.includes('algorithm=')")
    assert page.input_value("#filter-algorithm") == "" and page.is_disabled("#clear-filters")
    assert page.locator("#jobs-table tbody tr[data-job-id]").count() > shown
    _fits(page, browser, f"dashboard-jobs-cleared-{width}")


def test_jobs_page_runs_a_filter_query_and_names_a_bad_token(page, server, runs):
    """Issue 26 step 2: the Filter box runs the service's search language; the query lands in the
    URL; a bad one shows the server's message beside the box and changes nothing."""
    _open(page, server.url, "#/jobs")
    page.wait_for_selector("#jobs-table tbody tr[data-job-id]")
    page.fill("#filter-query", 'algorithm = "pso" and seed = 0 and scenario = "step"')
    page.press("#filter-query", "Enter")
    page.wait_for_function("() => document.querySelectorAll('#jobs-table tbody tr[data-job-id]').length === 1")
    assert page.locator(f"#jobs-table tr[data-job-id='{runs['pair'][1]}']").count() == 1
    page.wait_for_function("() => decodeURIComponent(location.hash).includes('filter=algorithm')")
    page.fill("#filter-query", "seed <")
    page.press("#filter-query", "Enter")
    page.wait_for_function("() => document.getElementById('filter-query-error').textContent.length > 0")
    assert "unexpected the end of the filter" in page.inner_text("#filter-query-error")
    assert page.get_attribute("#filter-query", "aria-invalid") == "true"
    assert page.locator("#jobs-table tbody tr[data-job-id]").count() == 1  # the last good query stands
    page.click("#clear-filters")
    page.wait_for_function("() => document.querySelectorAll('#jobs-table tbody tr[data-job-id]').length > 1")
    assert page.inner_text("#filter-query-error") == ""


@pytest.mark.parametrize("width", WIDTHS)
def test_column_chooser_adds_configuration_fields_kept_in_the_url(page, browser, server, client, runs, width):
    """Issue 26 step 2: any configuration or result field as a column; the choice is in the URL."""
    page.set_viewport_size({"width": width, "height": 900})
    pso = runs["pair"][1]
    _open(page, server.url, "#/jobs?cols=alpha,hyper.w")
    cell = page.locator(f"#jobs-table tr[data-job-id='{pso}'] td[data-col='hyper.w']")
    cell.wait_for()
    assert cell.inner_text() == f"{client.get(f'/api/jobs/{pso}').json()['hyper']['w']:g}"
    assert page.locator("#jobs-table th[data-key='alpha']").count() == 1
    page.click("#column-chooser summary")
    page.check("#column-chooser input[value='evaluations']")
    page.wait_for_selector("#jobs-table th[data-key='evaluations']")
    assert "cols=alpha%2Cevaluations%2Chyper.w" in page.url or "cols=alpha,evaluations,hyper.w" in page.url, page.url
    evals = page.locator(f"#jobs-table tr[data-job-id='{pso}'] td[data-col='evaluations']").inner_text()
    assert int(evals.replace(",", "")) == client.get(f"/api/jobs/{pso}").json()["evaluations"]
    _fits(page, browser, f"dashboard-jobs-columns-{width}")


def test_robust_job_is_titled_by_all_its_scenarios(page, server, runs):
    _open(page, server.url, f"#/jobs/{runs['robust']}")
    page.wait_for_selector("#metrics-table")
    assert "robust: step + circle" in page.text_content("h1")
    assert "evaluations so far" not in page.text_content("#job-evaluations")  # finished: the final count
    _open(page, server.url, "#/jobs?scenario=circle")  # a filter in the URL: robust jobs count for each scenario
    page.wait_for_selector(f"#jobs-table tr[data-job-id='{runs['robust']}']")
    assert page.input_value("#filter-scenario") == "circle"
    assert page.locator("#jobs-table tbody tr[data-job-id]").count() == 1


def test_filters_and_sort_come_from_the_url_and_go_back_into_it(page, server, runs):
    _open(page, server.url, "#/jobs?algorithm=pso&sort=best_cost&dir=asc")
    page.wait_for_selector("#jobs-table tbody tr[data-job-id]")
    assert page.input_value("#filter-algorithm") == "pso"
    assert page.get_attribute("#jobs-table th[data-key='best_cost']", "aria-sort") == "ascending"
    shown = page.locator("#jobs-table tbody tr[data-job-id]").evaluate_all("rows => rows.map(r => r.dataset.jobId)")
    assert sorted(map(int, shown)) == sorted([runs["pair"][1], runs["robust"]])
    page.select_option("#filter-status", "succeeded")
    page.wait_for_function("() => location.hash.includes('status=succeeded')")
    assert "algorithm=pso" in page.url and "sort=best_cost" in page.url


def test_job_statuses_come_from_the_server(page, server, runs):
    """The status filter, sort order and actions follow /api/meta's job_statuses (the JobStatus enum);
    a status the dashboard has no symbol for shows the fallback symbol and a console warning."""
    warnings: list[str] = []
    page.on("console", lambda m: warnings.append(m.text) if m.type == "warning" else None)
    job_id = runs["pair"][0]

    def newer_server(route, *, meta: bool) -> None:  # a server with a status this dashboard predates
        response = route.fetch()
        body = response.json()
        if meta:
            body["job_statuses"]["all"].append("archived")
            body["job_statuses"]["finished"].append("archived")
        else:
            for job in body["items"]:
                if job["id"] == job_id:
                    job["status"] = "archived"
        route.fulfill(response=response, json=body)

    page.route("**/api/meta", lambda route: newer_server(route, meta=True))
    page.route(re.compile(r".*/api/jobs\?.*"), lambda route: newer_server(route, meta=False))
    _open(page, server.url, "#/jobs")
    badge = page.locator(f"#jobs-table tr[data-job-id='{job_id}'] .status[data-status='archived']")
    badge.wait_for()
    assert badge.inner_text().split() == ["?", "archived"]
    options = page.locator("#filter-status option").evaluate_all("os => os.map(o => o.value)")
    assert options == ["", "queued", "running", "succeeded", "failed", "cancelled", "archived"]
    row = page.locator(f"#jobs-table tr[data-job-id='{job_id}']")
    assert row.locator("button[data-action='delete']").count() == 1  # finished, so deletable
    assert row.locator("button[data-action='retry'], button[data-action='cancel']").count() == 0
    got = page.evaluate("import('/js/format.js').then(m => [m.statusSymbol('succeeded'), [...m.RETRYABLE].sort()])")
    assert got == ["✓", ["cancelled", "failed"]]
    assert any("archived" in w for w in warnings), warnings


def test_bulk_cancel_of_selected_jobs(page, server, client):
    # still running when cancelled: ~0.1 s per iteration idle (10 × 2,000 on the step ended within seconds)
    long = {"algorithm": "fpa", "scenario": "circle", "population": 100, "iterations": 2000}
    ids = [client.post("/api/jobs", json={**long, "seed": s}).json()["id"] for s in (11, 12)]
    _open(page, server.url, "#/jobs")
    for i in ids:
        page.check(f"#jobs-table tr[data-job-id='{i}'] input[type=checkbox]")
    assert page.text_content("#bulk-cancel") == "Cancel selected (2)"
    page.click("#bulk-cancel")
    for i in ids:
        page.wait_for_selector(f"#jobs-table tr[data-job-id='{i}'][data-status='cancelled']")
        assert wait_job(client, i)["status"] == "cancelled"
    assert page.text_content("#bulk-delete") == "Delete selected (2)"
    page.on("dialog", lambda d: d.accept())
    page.click("#bulk-delete")
    for i in ids:
        page.wait_for_selector(f"#jobs-table tr[data-job-id='{i}']", state="detached")
        assert client.get(f"/api/jobs/{i}").status_code == 404


def test_compare_page_draws_the_gain_analysis_and_the_config_diff(page, browser, server, runs):
    ids = [*runs["pair"], runs["robust"]]
    _open(page, server.url, f"#/compare?jobs={','.join(map(str, ids))}")
    page.wait_for_function("() => document.querySelector('#gains-slice')?.data?.length > 0")
    dims = page.evaluate("document.querySelector('#gains-parcoords').data[0].dimensions.map(d => d.label)")
    assert len(dims) == 19 and dims[0] == "kp_x" and dims[-1] == "log₁₀ J"  # 18 gains + the cost
    # one problem at a time (issue 24): the step pair, then the step + circle job alone
    options = page.eval_on_selector_all("#gains-problem option", "els => els.map(e => e.textContent)")
    assert options == ["step (2 runs)", "step+circle (1 run)"]
    colours = page.evaluate("document.querySelector('#gains-parcoords').data[0].line.color")
    assert colours == [0, 1]  # by algorithm: fpa, pso
    slice_x = page.evaluate("document.querySelector('#gains-slice').data.filter(t => t.xaxis === 'x')"
                            ".flatMap(t => t.x)")
    assert len(slice_x) == 2  # kp_x of each run of the step problem
    page.wait_for_selector("#config-diff-table tbody tr[data-key='algorithm']", state="attached")
    page.click("#sec-gains summary")  # a closed section of the compare page (issue 24)
    keys = page.locator("#config-diff-table tbody tr").evaluate_all("rows => rows.map(r => r.dataset.key)")
    assert "algorithm" in keys and "population" not in keys  # only the differences
    page.uncheck("#diff-only")
    page.wait_for_selector("#config-diff-table tbody tr[data-key='population']")
    # the data have CSV downloads, named after what they hold (numbers, not the tables' text)
    page.click("#sec-downloads summary")
    with page.expect_download() as dl:
        page.click("button[data-table='final-cost-summary']")
    assert dl.value.suggested_filename == f"compare-jobs-{'-'.join(map(str, ids))}-final-cost-summary.csv"
    assert open(dl.value.path()).read().startswith("setup,problem,algorithm,budget,n,mean,std")


def test_form_says_when_the_job_to_copy_is_gone_and_never_shows_minus_zero(page, server):
    """Issue 13 item 12: ``#/new?from=9999`` says there is no such job (the form shows the defaults), and
    a negative population gets a sentence, not "-0 simulations"."""
    _open(page, server.url, "#/new?from=9999")
    assert "No job 9999" in page.locator("#from-missing").inner_text()
    page.fill("#f-population", "-5")
    page.wait_for_function("() => document.getElementById('budget-hint').textContent"
                           ".includes('positive whole numbers')")
    assert "-0" not in page.locator("#budget-hint").inner_text()
    page.fill("#f-population", "20")
    page.wait_for_function("() => /^[0-9,.\\s]+ simulations per job/"
                           ".test(document.getElementById('budget-hint').textContent)")


def test_an_algorithm_keeps_its_colour_on_the_compare_page(page, server, client, runs):
    """PSO is drawn in PSO's colour of /api/meta's algorithm_colours (the reports' too), even where it is
    the only algorithm and so the first series."""
    pso = client.get("/api/meta").json()["algorithm_colours"]["pso"]
    _open(page, server.url, f"#/compare?jobs={runs['pair'][1]},{runs['robust']}")
    page.wait_for_function("() => document.querySelector('#gains-slice')?.data?.length > 0")
    page.wait_for_function("() => document.querySelector('#compare-convergence')?.data?.length > 0")
    slice_colours = page.evaluate("[...new Set(document.querySelector('#gains-slice').data.map(t => t.marker.color))]")
    medians = page.evaluate("document.querySelector('#compare-convergence').data"
                            ".filter(t => t.name?.includes('median')).map(t => t.line.color)")
    assert slice_colours == [pso] and medians and set(medians) == {pso}, (slice_colours, medians)


def test_experiments_page_renames_notes_and_deletes_with_its_jobs(page, browser, server, client):
    r = client.post("/api/experiments", json={"name": "to delete", "algorithms": ["random"], "seeds": [0, 1],
                                               "scenarios": ["step"], **TINY})
    assert r.status_code == 201, r.text
    exp = r.json()
    for i in exp["job_ids"]:
        wait_job(client, i)
    _open(page, server.url, "#/experiments")
    card = page.locator(f"section.experiment[data-experiment-id='{exp['id']}']")
    card.locator("input[type=text]").fill("renamed in the page")
    card.locator("button[data-action='rename']").click()
    page.wait_for_function(f"() => document.querySelector('#h-exp-{exp['id']}').textContent"
                           ".includes('renamed in the page')")
    card.locator("textarea").fill("notes from the page")
    card.locator("button[data-action='save-notes']").click()
    page.wait_for_function(f"() => fetch('/api/experiments/{exp['id']}').then(r => r.json())"
                           ".then(e => e.notes === 'notes from the page')")
    assert client.get(f"/api/experiments/{exp['id']}").json()["name"] == "renamed in the page"
    link = card.locator("a", has_text="Open its comparison")
    assert link.get_attribute("href") == f"#/compare?experiment={exp['id']}"
    page.on("dialog", lambda d: d.accept())
    card.locator("button[data-action='delete']").click()
    card.wait_for(state="detached")
    assert client.get(f"/api/experiments/{exp['id']}").status_code == 404
    assert all(client.get(f"/api/jobs/{i}").status_code == 404 for i in exp["job_ids"])


@pytest.mark.slow
def test_no_page_scrolls_sideways_at_390_and_1400_px(page, browser, server, runs):
    pages = {
        "jobs": "#/jobs", "job": f"#/jobs/{runs['pair'][0]}", "compare": f"#/compare?experiment={runs['experiment']}",
        "experiments": "#/experiments", "new": "#/new",
    }
    # each page is loaded once, then checked at both widths (plotly redraws on the resize)
    for name, route in [*pages.items(), ("viewer", None)]:
        page.set_viewport_size({"width": WIDTHS[-1], "height": 900})
        if route is None:
            page.goto(f"{server.url}/viewer?jobs={runs['pair'][0]}&scenario=step&wind=0")
            page.wait_for_selector("#export-html")
            page.wait_for_function("() => document.getElementById('viser')?.src")
            page.wait_for_load_state("load")
            assert page.get_attribute("meta[name=viewport]", "content") == "width=device-width, initial-scale=1"
        else:
            _open(page, server.url, route)
            page.wait_for_selector("main h1")
            if name == "compare":  # its sections are closed by default: opened, every plot and table is checked
                page.wait_for_selector("details.compare-section")
                for summary in page.query_selector_all("details.compare-section:not([open]) > summary"):
                    summary.click()
                assert not page.query_selector_all("details.compare-section:not([open])")
            if name in ("job", "compare"):
                page.wait_for_selector(".plotted")
        for width in reversed(WIDTHS):
            page.set_viewport_size({"width": width, "height": 900})
            _fits(page, browser, f"{'viewer' if route is None else 'dashboard-' + name}-{width}")


def test_dark_theme_follows_the_system_and_the_toggle(page, browser, server, runs):
    page.emulate_media(color_scheme="dark")
    _open(page, server.url, f"#/jobs/{runs['pair'][0]}")
    page.wait_for_selector("#convergence-plot.plotted")
    bg = page.evaluate("getComputedStyle(document.documentElement).backgroundColor")
    assert bg == "rgb(13, 17, 23)", bg
    assert page.evaluate("document.querySelector('#convergence-plot')._fullLayout.paper_bgcolor") == "#161b22"
    browser.screenshot(page, "dashboard-job-dark")
    # the toggle: auto → dark → light; light wins over the system's dark, plots follow
    page.click("#theme-button")
    page.click("#theme-button")
    assert page.text_content("#theme-button").endswith("light")
    assert page.evaluate("getComputedStyle(document.documentElement).backgroundColor") == "rgb(246, 248, 250)"
    page.wait_for_function("() => document.querySelector('#convergence-plot')._fullLayout.paper_bgcolor === '#ffffff'")


def test_viewer_says_when_a_job_is_not_found(page, server):
    r = page.goto(f"{server.url}/viewer?jobs=9999&scenario=step&wind=0")
    assert r.status == 404
    assert "No job 9999 with a stored flight" in page.text_content("body")
    assert page.locator("iframe").count() == 0


# ---- a real restart ---------------------------------------------------------------------------------


@pytest.mark.slow
def test_pages_and_viewer_recover_after_a_restart(browser, tmp_path):
    """SIGTERM the service, watch the pages say it is unreachable, start it again on the same port
    (and the same viser port) and watch them come back by themselves: no reload, no click."""
    port, viser_port = free_port(), free_port()
    data = tmp_path / "restart"
    p = browser.new_page()
    p.set_default_timeout(30_000)
    with live_server(data, workers=1, viewer=True, port=port, viser_port=viser_port) as srv:
        with httpx.Client(base_url=srv.url, timeout=10.0) as c:
            job_id = c.post("/api/jobs", json={"algorithm": "fpa", "seed": 0, **TINY}).json()["id"]
            assert wait_job(c, job_id)["status"] == "succeeded"
        viewer = browser.new_page(width=480, height=360)  # small: software WebGL keeps a core busy
        viewer.set_default_timeout(30_000)
        viewer.goto(f"{srv.url}/viewer?jobs={job_id}&scenario=step&wind=0")
        tab = re.search(r"/([a-z0-9]+)$", viewer.wait_for_selector("#viser").get_attribute("src")).group(1)
        _wait_tab_connected(srv.url, tab)
        _open(p, srv.url, "#/new")
        p.wait_for_selector("#new-job-form")
    # the service is down now
    p.wait_for_selector("#live-status:not([data-state='live'])")
    p.fill("#f-population", "10")
    p.fill("#f-iterations", "4")
    p.click("#submit")
    p.wait_for_selector("#form-errors li")
    assert "The service is unreachable" in p.text_content("#form-errors")
    p.evaluate(f"location.hash = '#/compare?jobs={job_id}'")
    p.wait_for_selector("main[data-state='unreachable']")
    assert p.text_content("main h1") == "The service is unreachable"
    viewer.wait_for_function("() => document.getElementById('conn').textContent.includes('unreachable')")
    with live_server(data, workers=1, viewer=True, port=port, viser_port=viser_port) as srv:
        p.wait_for_selector("#cost-table", timeout=60_000)  # the compare page came back by itself
        assert p.text_content("main h1") == "Compare"
        browser.screenshot(p, "dashboard-recovered", full_page=False)
        new_tab = _wait_new_viewer_tab(viewer, tab)
        _wait_tab_connected(srv.url, new_tab)  # the viewer's client connected to the new server
        assert viewer.text_content("#conn") == ""
    browser.close_page(viewer)
    browser.close_page(p)


def _tab_of(viewer) -> str:
    return re.search(r"/([a-z0-9]+)$", viewer.get_attribute("#viser", "src")).group(1)


def _wait_new_viewer_tab(viewer, old: str) -> str:
    """The /viewer page reloads its iframe once it sees the new server instance (same token, new load)."""
    viewer.wait_for_function("() => document.getElementById('conn').textContent === ''", timeout=60_000)
    return _tab_of(viewer)


def _wait_tab_connected(url: str, tab: str, timeout: float = 60.0) -> None:
    def connected() -> bool:
        with contextlib.suppress(httpx.HTTPError):
            return bool(httpx.get(f"{url}/api/viewer/info", params={"tab": tab}, timeout=5).json().get("selection"))
        return False

    wait_until(connected, timeout, f"viewer tab {tab} to connect to {url}", poll_s=0.2)

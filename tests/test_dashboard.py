"""End-to-end tests of the browser dashboard: a real ``quadtune serve`` (uvicorn, SQLite file, worker
processes) and Debian's Chromium driven by playwright. What the pages show is checked against the
REST API's own answers, and every page must run without a JavaScript error.

One server and one browser serve the whole module; budgets are tiny (population 20) so the file
runs in well under a minute and a half on 2 cores.
"""

from __future__ import annotations

import contextlib
import math
import re

import httpx
import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from tests.support.browser import chromium_available
from tests.support.live_server import live_server, wait_job, wait_until

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not chromium_available(), reason="Debian's chromium is not installed (make chromium)"),
]

SMALL = {"population": 20, "iterations": 15}
# A 422 answers the invalid form and a 401 the missing token; Chromium logs every 4xx resource as an error.
EXPECTED = ("the server responded with a status of 422", "the server responded with a status of 401")


@pytest.fixture(scope="module")
def pair(client):
    """Two small jobs (FPA and PSO, seed 0) submitted through the REST API, for the job and compare pages."""
    ids = []
    for algorithm in ("fpa", "pso"):
        r = client.post("/api/jobs", json={"algorithm": algorithm, "scenario": "step", "seed": 0, **SMALL})
        assert r.status_code == 201, r.text
        ids.append(r.json()["id"])
    jobs = [wait_job(client, i, timeout=60.0) for i in ids]
    assert [j["status"] for j in jobs] == ["succeeded", "succeeded"], jobs
    return jobs


def _narrow(page, browser, name: str) -> None:
    """A phone-sized screen: the page itself must not scroll sideways (wide tables scroll in their box)."""
    page.set_viewport_size({"width": 390, "height": 800})
    with contextlib.suppress(PlaywrightTimeout):  # plotly redraws its plots a moment after a resize
        page.wait_for_function("() => document.documentElement.scrollWidth <= window.innerWidth + 1", timeout=5_000)
    too_wide = page.evaluate("""() => document.documentElement.scrollWidth <= window.innerWidth + 1 ? [] :
      [...document.querySelectorAll('main *')].filter(e => e.getBoundingClientRect().right > window.innerWidth + 1)
        .slice(0, 8)
        .map(e => `${e.tagName}#${e.id}.${e.className} ${Math.round(e.getBoundingClientRect().right)}`)""")
    assert not too_wide, (name, too_wide)
    browser.screenshot(page, name)


def _open(page, server, route: str) -> None:
    page.goto(f"{server.url}/{route}")
    page.wait_for_selector("#live-status[data-state='live']")  # the SSE stream is connected


def test_submit_a_job_from_the_form_and_watch_it_finish(page, browser, server, client):
    _open(page, server, "#/new")
    page.wait_for_selector("#new-job-form")
    # Table 2 defaults come from /api/meta
    meta = client.get("/api/meta").json()
    assert page.input_value("#f-population") == str(meta["defaults"]["population"])
    assert page.input_value("#f-upper-6") == f"{meta['upper_bounds'][6]:g}"
    assert page.input_value("#f-hyper-fpa-gamma") == f"{meta['algorithms']['fpa']['defaults']['gamma']:g}"

    # Record every value the progress bars take, whatever page the SPA shows.
    page.evaluate("""() => {
      window.__progress = {};
      const seen = () => { for (const bar of document.querySelectorAll('progress[data-job-id]')) {
        const list = (window.__progress[bar.dataset.jobId] ||= []);
        const v = Number(bar.getAttribute('value'));
        if (list[list.length - 1] !== v) list.push(v);
      } };
      new MutationObserver(seen).observe(document.body,
        {subtree: true, childList: true, attributes: true, attributeFilter: ['value']});
    }""")
    page.select_option("#f-algorithm", "pso")
    page.fill("#f-population", "20")
    page.fill("#f-iterations", "60")
    page.fill("#f-seed", "7")
    page.fill("#f-label", "from the form")
    page.press("#f-label", "Enter")  # Enter submits the form

    page.wait_for_url("**/#/jobs?highlight=*")
    job_id = int(page.url.rsplit("=", 1)[1])
    row = f"#jobs-table tr[data-job-id='{job_id}']"
    page.wait_for_selector(f"{row}[data-status='succeeded']", timeout=60_000)
    # every job is loaded and no experiment is chosen: neither of these buttons may show
    assert not page.is_visible("#load-more")
    assert not page.get_by_role("button", name="Compare this experiment").is_visible()
    browser.screenshot(page, "dashboard-jobs")

    stored = client.get(f"/api/jobs/{job_id}").json()
    assert (stored["algorithm"], stored["population"], stored["iterations"], stored["seed"], stored["label"]) == (
        "pso", 20, 60, 7, "from the form")
    seen = page.evaluate(f"window.__progress['{job_id}'] || []")
    assert seen[-1] == 60, seen
    assert any(0 < v < 60 for v in seen), f"the progress bar never showed an intermediate value: {seen}"
    assert seen == sorted(seen), f"progress went backwards: {seen}"
    assert math.isclose(float(page.text_content(f"{row} .best-cost")), stored["best_cost"], rel_tol=1e-3)

    _narrow(page, browser, "dashboard-jobs-narrow")


def test_job_page_shows_convergence_and_the_stored_gains(page, browser, server, client, pair):
    job = pair[0]
    _open(page, server, f"#/jobs/{job['id']}")
    page.wait_for_selector("#gains-table td[data-gain='kp_x']")
    cells = page.eval_on_selector_all("#gains-table td[data-gain]",
                                      "els => els.map(e => [e.dataset.gain, e.textContent])")
    names = client.get("/api/meta").json()["gain_names"]
    axes, terms = ("x", "y", "z", "phi", "theta", "psi"), ("kp", "ki", "kd")
    assert [n for n, _ in cells] == [f"{t}_{a}" for a in axes for t in terms]  # by axis and term
    assert dict(cells) == {n: f"{g:.4f}" for n, g in zip(names, job["gains"], strict=True)}
    stored = client.get(f"/api/jobs/{job['id']}").json()
    assert page.text_content("#job-steps") == f"{stored['steps_simulated']:,} RK4 steps"

    rows = client.get(f"/api/jobs/{job['id']}/convergence").json()
    page.wait_for_function("() => document.getElementById('convergence-plot').data?.length === 2")
    plotted = page.evaluate("(() => { const d = document.getElementById('convergence-plot').data;"
                            " return [d[0].y, d[1].y]; })()")
    assert plotted[0] == [r["best_cost"] for r in rows]
    assert plotted[1] == [r["mean_cost"] for r in rows]
    assert len(plotted[0]) == SMALL["iterations"]
    assert page.is_checked("#conv-log")  # cost spans decades: log scale by default
    page.uncheck("#conv-log")
    page.wait_for_function("() => document.getElementById('convergence-plot').layout.yaxis.type === 'linear'")

    evals = client.get(f"/api/jobs/{job['id']}/evaluations").json()
    assert len(evals) == 6
    for ev in evals:
        row = f"#metrics-table tr[data-scenario='{ev['scenario']}'][data-wind='{str(ev['wind']).lower()}']"
        cell = page.text_content(f"{row} td[data-metric='rmse']")
        assert math.isclose(float(cell), ev["rmse"], rel_tol=1e-3), (ev["scenario"], cell, ev["rmse"])
    # each flight links to its 3-D playback
    links = page.eval_on_selector_all("#metrics-table a.viewer-link", "els => els.map(e => e.getAttribute('href'))")
    assert f"/viewer?jobs={job['id']}&scenario=circle&wind=1" in links and len(links) == 6
    page.wait_for_function("() => document.getElementById('plot-3d').data?.length >= 2")
    page.wait_for_function("() => document.getElementById('plot-axes').data?.length === 6")
    page.click("#flights button[data-scenario='lemniscate'][data-wind='true']")
    page.wait_for_function("() => (() => { const el = document.getElementById('plot-wind');"
                           " return !el.hidden && el.data?.length === 3; })()")
    assert page.get_attribute("#flights button[data-scenario='lemniscate'][data-wind='true']", "aria-pressed") == "true"
    # the embedded playback loads only when opened, and follows the chosen flight
    assert page.locator("#viewer-embed iframe").count() == 0
    page.click("#viewer-embed summary")
    src = page.get_attribute("#viewer-embed iframe", "src")
    assert src == f"/viewer?jobs={job['id']}&scenario=lemniscate&wind=1"
    page.frame_locator("#viewer-embed iframe").locator("text=3-D playback is off").wait_for()  # served with --no-viewer
    browser.screenshot(page, "dashboard-job")
    page.click("#viewer-embed summary")
    page.wait_for_selector("#viewer-embed iframe", state="detached")  # closed: no client left running
    _narrow(page, browser, "dashboard-job-narrow")


def test_job_page_updates_live_then_cancel(page, browser, server, client):
    # big enough to be still running while we watch (~0.1 s per iteration), cancelled after a few seconds
    r = client.post("/api/jobs", json={"algorithm": "fpa", "scenario": "circle", "seed": 3, "population": 100,
                                       "iterations": 2000})
    assert r.status_code == 201, r.text
    job_id = r.json()["id"]
    _open(page, server, f"#/jobs/{job_id}")
    # count the plot's live redraws: each extendTraces redraws the whole plot, so they are batched
    page.evaluate("""() => { const f = Plotly.extendTraces; window.__redraws = { n: 0, t0: performance.now() };
        Plotly.extendTraces = function (...a) { window.__redraws.n += 1; return f.apply(this, a); }; }""")
    page.wait_for_selector("#job-status .status[data-status='running']", timeout=30_000)
    page.wait_for_function("() => document.getElementById('convergence-plot').data?.[0].x.length >= 3")
    n0 = page.evaluate("document.getElementById('convergence-plot').data[0].x.length")
    bar0 = int(page.get_attribute("#job-progress progress", "value"))
    # the curve grows from pushed progress events, with no reload of the page
    page.wait_for_function(f"() => document.getElementById('convergence-plot').data[0].x.length >= {n0 + 10}")
    # the bar follows the same events (it rounds to its own steps, so wait for it rather than read it once)
    page.wait_for_function(f"() => Number(document.querySelector('#job-progress progress').value) > {bar0}")
    # at most one redraw per 250 ms however fast the events come (one per event froze the page)
    redraws, elapsed_ms = page.evaluate("[window.__redraws.n, performance.now() - window.__redraws.t0]")
    assert redraws <= elapsed_ms / 250 + 2, (redraws, elapsed_ms)
    page.click("#main button[data-action='cancel']")
    page.wait_for_selector("#job-status .status[data-status='cancelled']")
    stored = wait_job(client, job_id, timeout=60.0)
    assert stored["status"] == "cancelled" and stored["iteration"] < 2000
    # once the job has ended, the plot shows exactly what the store holds
    rows = [row["best_cost"] for row in client.get(f"/api/jobs/{job_id}/convergence").json()]
    plotted = "document.getElementById('convergence-plot').data[0].y"
    wait_until(lambda: page.evaluate(plotted) == rows, 10,
               f"the plot to show the {len(rows)} stored rows (it has {len(page.evaluate(plotted))})", poll_s=0.2)
    browser.screenshot(page, "dashboard-job-cancelled")

    # retry makes a new job with the same configuration and opens it
    page.click("#main button[data-action='retry']")
    page.wait_for_function(f"() => /^#\\/jobs\\/\\d+$/.test(location.hash) && location.hash !== '#/jobs/{job_id}'")
    retried = client.get(f"/api/jobs/{int(page.url.rsplit('/', 1)[1])}").json()
    assert retried["config"] == stored["config"] and retried["status"] in {"queued", "running"}
    page.wait_for_selector("#job-status .status[data-status='running']", timeout=30_000)
    page.click("#main button[data-action='cancel']")  # free the worker
    page.wait_for_selector("#job-status .status[data-status='cancelled']")

    # delete (after a confirmation) from the jobs page: the row goes, pushed by the `deleted` event
    page.click("nav a[data-route='jobs']")
    row = f"#jobs-table tr[data-job-id='{job_id}']"
    page.wait_for_selector(row)
    page.once("dialog", lambda dialog: dialog.accept())
    page.click(f"{row} button[data-action='delete']")
    page.wait_for_selector(row, state="detached")
    assert client.get(f"/api/jobs/{job_id}").status_code == 404


def _mean_of(text: str) -> float:
    """The mean of a "0.1439 ± 0.0012" cell (the ★ and the screen-reader "(best)" are around it)."""
    match = re.match(r"\s*([-+]?[0-9.]+(?:e[-+]?\d+)?)", text)
    assert match, text
    return float(match.group(1))


def test_compare_page_reads_the_metrics_of_two_jobs(page, browser, server, client, pair):
    ids = [j["id"] for j in pair]
    _open(page, server, f"#/compare?jobs={ids[0]},{ids[1]}")
    page.wait_for_selector(".compare-table", state="attached")  # in a closed section of the page
    page.click("#sec-tables summary")
    page.wait_for_function("() => document.getElementById('compare-convergence').data?.length === 6")
    checked = 0
    for job in pair:
        evals = {(e["scenario"], e["wind"]): e for e in client.get(f"/api/jobs/{job['id']}/evaluations").json()}
        for (scenario, wind), metrics in {("step", False): ["overshoot_pct_z", "settling_time_s_z"],
                                          ("circle", False): ["rmse", "mae", "iae", "itae"],
                                          ("lemniscate", True): ["rmse", "itae"]}.items():
            for metric in metrics:
                value = evals[(scenario, wind)][metric]
                sel = (f".compare-table td[data-tuner='{job['algorithm']}'][data-scenario='{scenario}']"
                       f"[data-wind='{str(wind).lower()}'][data-metric='{metric}']")
                text = page.text_content(sel)
                if value is None:
                    assert text.strip() == "—", (sel, text)
                    continue
                assert math.isclose(_mean_of(text), value, rel_tol=1e-3, abs_tol=1e-9), (sel, text, value)
                checked += 1
    assert checked >= 10
    # the paper's values in their own rows; one ★ per column where the two tuners differ
    paper = page.text_content(".compare-table tr.paper[data-paper='fpa'][data-scenario='circle'] td[data-metric=rmse]")
    assert paper == "0.1439"
    stars = page.eval_on_selector_all(".compare-table td.best[data-scenario='circle'][data-wind='false']",
                                      "els => els.map(e => e.dataset.metric)")
    assert sorted(stars) == sorted(set(stars)) and {"rmse", "mae", "iae", "itae"} <= set(stars)
    assert page.locator(".compare-table tr.pvalue").count() >= 3
    page.wait_for_function("() => document.querySelectorAll('#box-plots .plotted').length >= 4")
    # step responses: 3 reference traces + 2 jobs × 3 axes
    page.wait_for_function("() => document.getElementById('compare-steps').data?.length === 9")
    browser.screenshot(page, "dashboard-compare")
    _narrow(page, browser, "dashboard-compare-narrow")


def test_compare_groups_tuners_by_tuning_setup(page, browser, server, client):
    """Tuned on step and on circle: algorithms are compared within a set-up, and the paper's circle
    numbers sit beside the circle-tuned gains (reading A, the paper's text)."""
    r = client.post("/api/experiments", json={"name": "per scenario", "algorithms": ["fpa", "pso"], "seeds": [0],
                                              "scenarios": ["step", "circle"], "population": 12, "iterations": 3})
    assert r.status_code == 201, r.text
    exp = r.json()
    for j in exp["jobs"]:
        assert wait_job(client, j["id"], timeout=60.0)["status"] == "succeeded"
    _open(page, server, f"#/compare?experiment={exp['id']}")
    page.wait_for_selector(".compare-table tr.paper", state="attached")
    paper_row = ".compare-table tr.paper[data-paper='{}'][data-scenario='{}']"
    assert page.get_attribute(paper_row.format("fpa", "circle"), "data-setup") == "circle"
    assert page.get_attribute(paper_row.format("pso", "step"), "data-setup") == "step"
    pairs = set(page.eval_on_selector_all(".compare-table tr.pvalue", "els => els.map(e => e.dataset.pair)"))
    assert pairs == {"fpa · circle|pso · circle", "fpa · step|pso · step"}  # never fpa · circle vs fpa · step
    labels = page.eval_on_selector_all(".compare-table th.setup", "els => els.map(e => e.textContent)")
    assert "tuned on circle (reading A: the paper's text)" in labels
    assert "tuned on step (reading B: one controller for all)" in labels
    setups = page.eval_on_selector_all("#cost-table tbody tr", "els => els.map(e => e.dataset.setup)")
    assert setups == ["step", "step", "circle", "circle"]  # grouped, the step first
    browser.screenshot(page, "dashboard-compare-per-scenario")


def test_invalid_form_shows_the_message_beside_the_field(page, browser, server, client):
    posts = []
    page.on("request", lambda r: posts.append(r.url) if r.method == "POST" else None)
    _open(page, server, "#/new")
    page.wait_for_selector("#new-job-form")

    # checked in the browser, no request sent
    page.fill("#f-population", "3")
    page.click("#submit")
    assert "at least 4" in page.text_content("#err-population")
    assert page.get_attribute("#f-population", "aria-invalid") == "true"
    assert page.evaluate("document.activeElement.id") == "f-population"
    page.fill("#f-population", "20")
    page.fill("#f-iterations", "5")
    page.click("#bounds-details summary")
    page.fill("#f-upper-0", "0")
    page.press("#f-upper-0", "Enter")
    assert "upper bound must exceed" in page.text_content("#err-upper-0")
    assert page.text_content("#err-population") == ""
    assert posts == []

    # refused by the server: its 422 message appears beside the field its loc names
    page.fill("#f-upper-0", "8")
    page.fill("#f-duration", "500")
    page.click("#submit")
    page.wait_for_function("() => document.getElementById('err-duration').textContent.length > 0")
    body = {"algorithm": "fpa", "scenario": "step", "population": 20, "iterations": 5, "seed": 0, "duration": 500}
    r = client.post("/api/jobs", json=body)
    assert r.status_code == 422
    expected = next(d["msg"] for d in r.json()["detail"] if d["loc"][-1] == "duration")
    assert page.text_content("#err-duration") == expected
    assert page.get_attribute("#f-duration", "aria-invalid") == "true"
    assert len(posts) == 1 and "/api/jobs" in posts[0]
    assert page.url.endswith("#/new")  # still on the form
    browser.screenshot(page, "dashboard-new-invalid")

    # the paper preset fills Table 2's per-scenario protocol in (not submitted: 90 paper-scale jobs)
    page.click("#preset-paper")
    assert page.is_checked("#mode-experiment")
    assert page.is_checked("#f-algorithms-fpa") and page.is_checked("#f-algorithms-pso")
    assert page.is_checked("#f-algorithms-cmaes")
    assert all(page.is_checked(f"#f-scenarios-{s}") for s in ("step", "circle", "lemniscate"))
    assert (page.input_value("#f-population"), page.input_value("#f-iterations")) == ("200", "300")
    assert page.input_value("#f-seeds") == "0-9" and page.input_value("#f-duration") == ""
    assert page.text_content("#err-duration") == ""


def test_experiment_from_the_form_then_compare_it(page, browser, server, client):
    _open(page, server, "#/new")
    page.wait_for_selector("#new-job-form")
    page.check("#mode-experiment")
    page.fill("#f-name", "two tuners, two seeds")
    page.fill("#f-seeds", "0-1")
    page.fill("#f-population", "20")
    page.fill("#f-iterations", "5")
    page.click("#submit")
    page.wait_for_url("**/#/jobs?experiment=*")
    exp_id = int(page.url.rsplit("=", 1)[1])
    exp = client.get(f"/api/experiments/{exp_id}").json()
    assert exp["name"] == "two tuners, two seeds" and len(exp["job_ids"]) == 4
    for job_id in exp["job_ids"]:
        page.wait_for_selector(f"#jobs-table tr[data-job-id='{job_id}'][data-status='succeeded']", timeout=60_000)
    assert page.locator("#jobs-table tbody tr[data-job-id]").count() == 4  # filtered to the experiment

    page.click("nav a[data-route='compare']")
    page.select_option("#cmp-experiment", str(exp_id))
    page.click("#compare-form button[type='submit']")
    page.wait_for_url(f"**/#/compare?experiment={exp_id}")
    page.wait_for_selector(".compare-table", state="attached")
    cmp = client.get(f"/api/experiments/{exp_id}/comparison").json()
    for group in (g for g in cmp["groups"] if not g["wind"] and g["scenario"] == "lemniscate"):
        cell = page.locator(f".compare-table td[data-tuner='{group['tuner']}'][data-scenario='lemniscate']"
                            "[data-wind='false'][data-metric='iae']")
        assert float(cell.get_attribute("data-mean")) == group["metrics"]["iae"]["mean"]
        assert "±" in cell.text_content()  # two seeds: mean ± std
    assert page.text_content("#cost-table tr[data-tuner='fpa'] td:nth-of-type(1)") == "2"
    browser.screenshot(page, "dashboard-compare-experiment")


def test_token_protected_service_asks_for_the_token(browser, tmp_path):
    """With QUADTUNE_API_TOKEN set, a submission without it is refused with a hint; with it, it goes."""
    with live_server(tmp_path / "token", workers=1, env={"QUADTUNE_API_TOKEN": "s3cret"}) as srv:
        page = browser.new_page()
        try:
            _open(page, srv, "#/new")
            page.wait_for_selector("#new-job-form")
            assert page.text_content("#token-button") == "API token needed"
            page.fill("#f-population", "8")
            page.fill("#f-iterations", "2")
            page.click("#submit")
            page.wait_for_selector("#form-errors li")
            assert "API token" in page.text_content("#form-errors")
            page.click("#token-button")
            page.fill("#token-input", "s3cret")
            page.click("#token-dialog button[value='save']")
            page.click("#submit")
            page.wait_for_url("**/#/jobs?highlight=*")
            job = httpx.get(f"{srv.url}/api/jobs/{int(page.url.rsplit('=', 1)[1])}").json()
            assert (job["population"], job["iterations"]) == (8, 2)
            errors = [e for e in browser.log(page).errors if not any(x in e for x in EXPECTED)]
            assert not errors, errors
        finally:
            browser.close_page(page)

"""The compare page in Chromium on the seven-job case of tests/test_compare_api.py: four set-ups
named by what differs, the repeat badged and counted once, only the fair pair compared."""

from __future__ import annotations

import pytest

from tests.support.browser import chromium_available
from tests.test_compare_api import submit_seven

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not chromium_available(), reason="Debian's chromium is not installed (make chromium)"),
]


@pytest.fixture(scope="module")
def seven(client):
    return submit_seven(client)


def _open(page, server, route: str) -> None:
    page.goto(f"{server.url}/{route}", timeout=120_000)  # the shared machine can be slow to load plotly
    page.wait_for_selector("#live-status[data-state='live']")


def test_compare_page_keeps_the_seven_jobs_set_ups_apart(page, browser, server, client, seven):
    ids = [j["id"] for j in seven]
    _open(page, server, f"#/compare?jobs={','.join(map(str, ids))}")
    page.wait_for_selector("#setups-table tbody tr")
    names = page.eval_on_selector_all("#setups-table tbody tr", "els => els.map(e => e.dataset.tuner)")
    assert names == ["fpa", "fpa · 16 × 8", "fpa · α 5", "pso"]
    assert page.locator("#setups-table tr[data-tuner='fpa'] .tag.repeat").count() == 1
    assert page.locator("#setups-table .tag.repeat").count() == 1
    assert f"#{ids[0]} counted, #{ids[3]} left out" in page.text_content("#duplicates")
    jobs_cell = page.text_content("#setups-table tr[data-tuner='fpa'] td:last-child")
    assert jobs_cell == f"#{ids[0]}, #{ids[1]}"
    # ★ only among set-ups compared: fpa · 16 × 8 (the only 128-evaluation one) and fpa · α 5 get none
    starred = page.eval_on_selector_all("#cost-table td.best", "els => els.map(e => e.closest('tr').dataset.tuner)")
    assert len(starred) == 1 and starred[0] in ("fpa", "pso"), starred
    pairs = set(page.eval_on_selector_all(".compare-table tr.pvalue", "els => els.map(e => e.dataset.pair)"))
    assert pairs == {"fpa|pso"}  # never fpa vs fpa · 16 × 8 (budget) or fpa · α 5 (problem)
    page.click("#not-comparable summary")
    reasons = page.eval_on_selector_all("#not-comparable li", "els => els.map(e => e.textContent)")
    assert "fpa vs fpa · 16 × 8: different budgets: 32 vs 128 evaluations (8 × 4 vs 16 × 8)" in reasons
    assert len(reasons) == 5
    # statistics of the one fair pair, with the warning that two seeds a side cannot show anything
    pair = page.locator("#stats-pairs tr[data-pair='fpa|pso']")
    assert pair.count() == 1 and page.locator("#stats-pairs tbody tr").count() == 1
    assert "smallest possible p is 0.333" in pair.locator("td.warning").text_content()
    # anytime performance (a closed section), one problem at a time: the step problem holds three set-ups
    page.click("#sec-anytime summary")
    options = page.eval_on_selector_all("#anytime-problem option", "els => els.map(e => e.textContent)")
    assert options == ["step", "step · α 5"]
    rows = page.eval_on_selector_all("#ert-table tbody tr", "els => els.map(e => e.dataset.tuner)")
    assert rows == ["fpa", "fpa · 16 × 8", "pso"]
    page.wait_for_function("document.getElementById('compare-ecdf').data?.length === 3")
    page.wait_for_function("document.getElementById('compare-convergence').data?.length === 9")  # band, band, median
    page.select_option("#anytime-problem", index=1)
    page.wait_for_function("document.querySelectorAll('#ert-table tbody tr').length === 1")
    browser.screenshot(page, "compare-seven-jobs")


def test_compare_page_is_a_few_screens_tall_and_never_scrolls_sideways(page, browser, server, client, seven):
    ids = ",".join(str(j["id"]) for j in seven)
    for width, height in ((1400, 900), (390, 800)):
        page.set_viewport_size({"width": width, "height": height})
        _open(page, server, "#/jobs")  # then the compare page, mounted anew (its sections as by default)
        _open(page, server, f"#/compare?jobs={ids}")
        page.wait_for_selector("#stats-pairs")
        page.wait_for_function("document.getElementById('compare-ecdf')?.data?.length > 0")
        closed = page.eval_on_selector_all("details.compare-section:not([open])", "els => els.map(e => e.id)")
        assert closed == ["sec-tables", "sec-anytime", "sec-spread", "sec-gains", "sec-margins", "sec-downloads"]
        tall = page.evaluate("document.documentElement.scrollHeight / window.innerHeight")
        assert tall <= 5, (width, tall)
        assert page.evaluate("document.documentElement.scrollWidth <= window.innerWidth + 1"), width
        browser.screenshot(page, f"compare-seven-jobs-{width}")
        page.click("#sec-anytime summary")  # opened, the plot takes the section's width
        page.wait_for_function("""() => { const p = document.querySelector('#compare-convergence .main-svg');
          return p && p.getBoundingClientRect().width <= window.innerWidth; }""")
        assert page.evaluate("document.documentElement.scrollWidth <= window.innerWidth + 1"), width


TEXT_COLUMNS = {"setup", "setup_key", "problem", "problem_key", "algorithm", "scenario", "metric", "measure", "a", "b",
                "magnitude", "test", "problems", "tuner"}
LIST_COLUMNS = {"seeds", "job_ids", "repeats_left_out"}  # space-joined integers


def test_every_comparison_csv_parses_back_to_numbers(page, browser, server, client, seven):
    import csv

    ids = [j["id"] for j in seven]
    _open(page, server, f"#/compare?jobs={','.join(map(str, ids))}")
    page.wait_for_selector("#cmp-downloads button[data-table]", state="attached")
    page.click("#sec-downloads summary")
    names = page.eval_on_selector_all("#cmp-downloads button[data-table]:not([disabled])",
                                      "els => els.map(e => e.dataset.table)")
    expected = {"setups", "final-cost-summary", "metric-summaries", "pairwise-tests", "anytime-ert", "anytime-curves"}
    assert expected <= set(names)
    for name in names:
        with page.expect_download() as dl:
            page.click(f"button[data-table='{name}']")
        assert dl.value.suggested_filename == f"compare-jobs-{'-'.join(map(str, ids))}-{name}.csv"
        with open(dl.value.path(), newline="") as f:
            rows = list(csv.DictReader(f))
        assert rows, name
        for row in rows:
            for col, cell in row.items():
                if col in TEXT_COLUMNS or cell == "":
                    continue
                if col in LIST_COLUMNS:
                    assert all(tok.isdigit() for tok in cell.split()), (name, col, cell)
                else:
                    float(cell)  # a number, never "65.85 ± 17.08"
        if name == "final-cost-summary":
            fpa = next(r for r in rows if r["setup"] == "fpa")
            assert int(fpa["n"]) == 2 and float(fpa["best"]) == min(seven[0]["best_cost"], seven[1]["best_cost"])
        if name == "setups":
            assert next(r for r in rows if r["setup"] == "fpa")["repeats_left_out"] == str(ids[3])
    # the jobs page's CSV writes the scenarios' names and specs
    _open(page, server, "#/jobs")
    page.wait_for_selector(f"#jobs-table tr[data-job-id='{ids[0]}']")
    with page.expect_download() as dl:
        page.click("#export-jobs-csv")
    with open(dl.value.path(), newline="") as f:
        jobs = list(csv.DictReader(f))
    mine = [r for r in jobs if int(r["id"]) in ids]
    assert mine and all(r["scenarios"] == "step" for r in mine)
    assert all(r["scenario_specs"].startswith('[{"type":"step"') for r in mine)
    assert "[object Object]" not in open(dl.value.path()).read()


def test_three_tuners_on_two_problems_get_kruskal_dunn_and_a_cd_diagram(page, browser, server, client):
    r = client.post("/api/experiments", json={"name": "ranks", "algorithms": ["fpa", "pso", "random"], "seeds": [0],
                                              "scenarios": ["step", "circle"], "population": 8, "iterations": 2})
    assert r.status_code == 201, r.text
    exp = r.json()
    from tests.support.live_server import wait_job

    assert all(wait_job(client, j["id"], timeout=120.0)["status"] == "succeeded" for j in exp["jobs"])
    cmp = client.get(f"/api/experiments/{exp['id']}/comparison").json()
    (f,) = cmp["friedman"]
    assert sorted(f["problems"]) == ["circle", "step"] and sorted(f["tuners"]) == ["fpa", "pso", "random"]
    assert {k["problem"] for k in cmp["kruskal"] if k["metric"] == "cost"} == {"step", "circle"}
    _open(page, server, f"#/compare?experiment={exp['id']}")
    page.wait_for_selector("#stats-kruskal tr.kruskal")
    assert page.locator("#stats-kruskal tr.dunn").count() == 6  # three pairs on each of the two problems
    page.wait_for_function("document.getElementById('cd-diagram-0')?.data?.length >= 4")  # 3 tuners + the CD bar
    ranks = page.eval_on_selector_all(".stats-friedman tbody tr", "els => els.map(e => Number(e.dataset.rank))")
    assert ranks == sorted(ranks) and sum(ranks) == pytest.approx(6.0)  # 1 + 2 + 3 on average
    browser.screenshot(page, "compare-friedman")

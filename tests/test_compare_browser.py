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
    page.goto(f"{server.url}/{route}")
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
    browser.screenshot(page, "compare-seven-jobs")

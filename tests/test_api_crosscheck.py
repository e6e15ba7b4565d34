"""RotorPy cross-checks through the real service: POST /api/jobs/{id}/crosscheck queues background
work in the cross-check worker, ``crosscheck`` events push it live, the store keeps it, and the job
page shows it (Chromium). Flights are one second long."""

from __future__ import annotations

import json
import threading

import httpx
import pytest

from quadtune.api.models import CrosscheckPublic, JobAnalysesPublic, TransferPublic
from tests.support.browser import chromium_available
from tests.support.contract import assert_described
from tests.support.live_server import live_server, wait_job

SMALL = {"algorithm": "pso", "scenario": "step", "population": 8, "iterations": 3, "seed": 2}
CHECK = {"mode": "full", "scenario": "step", "duration": 1.0}
EXPECTED = ("the server responded with a status of 422",)  # JS errors the page fixture tolerates
PAGE_TIMEOUT_MS = 60_000


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("crosscheck"), workers=1) as srv:
        yield srv


@pytest.fixture(scope="module")
def job(client):
    created = client.post("/api/jobs", json=SMALL)
    assert created.status_code == 201, created.text
    done = wait_job(client, created.json()["id"], timeout=120)
    assert done["status"] == "succeeded", done["error"]
    return done


def _read_events(url: str, job_id: int, sink: list, ready: threading.Event) -> None:
    """Collect ``crosscheck`` events of one job until a cross-check finishes."""
    with httpx.Client(timeout=httpx.Timeout(180, read=180)) as c, c.stream(
        "GET", f"{url}/api/events", params={"job_id": job_id}
    ) as r:
        kind = None
        for line in r.iter_lines():
            if line.startswith(": connected"):
                ready.set()
            elif line.startswith("event: "):
                kind = line[7:]
            elif line.startswith("data: ") and kind == "crosscheck":
                sink.append(json.loads(line[6:]))
                if sink[-1]["analysis"]["status"] in ("succeeded", "failed"):
                    return


def test_a_crosscheck_runs_in_the_background_is_stored_and_pushed_live(server, client, job):
    meta = client.get("/api/meta").json()["crosscheck"]
    assert meta["unavailable"] is None and meta["modes"] == ["ideal", "full"]
    assert client.get(f"/api/jobs/{job['id']}/analysis").json()["crosschecks"] == []
    events: list = []
    ready = threading.Event()
    reader = threading.Thread(target=_read_events, args=(server.url, job["id"], events, ready), daemon=True)
    reader.start()
    assert ready.wait(30)
    r = client.post(f"/api/jobs/{job['id']}/crosscheck", json=CHECK)
    assert r.status_code == 202, r.text
    check = r.json()
    assert check["status"] in ("queued", "running") and check["kind"] == "crosscheck"
    assert check["config"] == {"sim": "rotorpy", "mode": "full", "scenario": "step", "duration": 1.0,
                               "wind_seed": None}
    assert_described(CrosscheckPublic, check)
    reader.join(timeout=200)
    assert events and events[-1]["analysis"]["status"] == "succeeded", events[-1:] or server.log()[-3000:]
    assert [e["analysis"]["status"] for e in events][:1] in (["queued"], ["running"])
    final = events[-1]["analysis"]
    assert final["id"] == check["id"]
    summary = final["summary"]
    assert summary["duration"] == 1.0 and summary["gains"] == job["gains"]
    assert summary["rotorpy"]["survived"] is summary["quadtune"]["survived"]
    stored = client.get(f"/api/jobs/{job['id']}/crosscheck/{check['id']}").json()
    assert stored["status"] == "succeeded" and stored["summary"] == summary
    assert_described(CrosscheckPublic, stored)
    doc = client.get(f"/api/jobs/{job['id']}/analysis").json()
    assert [a["id"] for a in doc["crosschecks"]] == [check["id"]] and doc["robustness"] == []
    assert_described(JobAnalysesPublic, doc)
    # same config, same numbers: the service's cross-check is the library's
    from quadtune import crosscheck

    local = crosscheck(job["gains"], "step", mode="full", duration=1.0).to_dict()
    for sim in ("rotorpy", "quadtune"):
        assert summary[sim] == local[sim]
    assert summary["max_gap_m"] == local["max_gap_m"]


def test_compare_transfer_table_reads_the_stored_full_mode_crosschecks(client, job):
    other = client.post("/api/jobs", json={**SMALL, "seed": 3}).json()
    assert wait_job(client, other["id"], timeout=120)["status"] == "succeeded"
    r = client.get("/api/compare/transfer", params={"jobs": f"{job['id']},{other['id']}"})
    assert r.status_code == 200, r.text
    doc = r.json()
    assert_described(TransferPublic, doc)
    stored = client.get(f"/api/jobs/{job['id']}/analysis").json()["crosschecks"][-1]["summary"]
    # the other job has no cross-check yet: its first tuning scenario (the stored spec) is what to fly
    assert [m["job_id"] for m in doc["missing"]] == [other["id"]]
    assert doc["missing"][0]["scenario"] == other["config"]["scenarios"][0]
    assert doc["missing"][0]["scenario"]["type"] == "step"
    (row,) = doc["rows"]
    assert (row["algorithm"], row["setup"], row["seeds"]) == ("pso", "step", 1)
    assert row["model"] == "paper dynamics, lever reading, ideal actuators"
    assert row["survived"] == int(stored["rotorpy"]["survived"]) and row["survival"] == row["survived"]
    assert row["rmse_ratio_median"] == stored["rmse_ratio"]
    assert doc["flights"][0]["job_id"] == job["id"]
    assert client.get("/api/compare/transfer", params={"jobs": "999999"}).status_code == 404


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"mode": "real"}, "mode"),
        ({"sim": "gazebo"}, "sim"),
        ({"duration": 0.0}, "duration"),
        ({"duration": 600.0}, "duration"),
        ({"scenario": "square"}, "scenario"),
        ({"scenario": {"type": "waypoints", "times": [0, 100], "points": [[0, 0, 1], [1, 1, 1]]}}, "duration"),
        ({"wind_seed": -1}, "wind_seed"),
        ({"samples": 3}, "samples"),
    ],
)
def test_bad_crosscheck_requests_name_the_field(client, job, body, field):
    r = client.post(f"/api/jobs/{job['id']}/crosscheck", json=body)
    assert r.status_code == 422, r.text
    assert field in json.dumps(r.json()["detail"])


def test_crosschecks_need_a_succeeded_job(client):
    assert client.post("/api/jobs/999999/crosscheck", json={}).status_code == 404
    queued = client.post("/api/jobs", json={**SMALL, "iterations": 400}).json()
    r = client.post(f"/api/jobs/{queued['id']}/crosscheck", json={})
    assert r.status_code == 409 and "no result" in r.json()["detail"]
    client.post(f"/api/jobs/{queued['id']}/cancel")
    assert client.get(f"/api/jobs/{queued['id']}/crosscheck/1").status_code == 404


@pytest.mark.browser
@pytest.mark.skipif(not chromium_available(), reason="Debian's chromium is not installed (make chromium)")
def test_job_page_starts_a_crosscheck_and_shows_it_live(page, browser, server, client, job):
    page.goto(f"{server.url}/#/jobs/{job['id']}")
    page.wait_for_selector("#live-status[data-state='live']")
    page.wait_for_selector("#xc-start")
    assert page.input_value("#xc-mode") == "full"
    page.fill("#xc-duration", "500")  # past the limit: the service's 422 is shown beside the form
    page.click("#xc-start")
    page.wait_for_function("() => document.getElementById('xc-message').textContent.includes('duration')")
    page.select_option("#xc-mode", "ideal")
    page.fill("#xc-duration", "0.5")
    page.click("#xc-start")
    page.wait_for_function("() => /Cross-check #\\d+ queued/.test(document.getElementById('xc-message').textContent)")
    check_id = int(page.inner_text("#xc-message").split("#")[1].split()[0])
    row = f"#xc-table tr[data-id='{check_id}'][data-sim='rotorpy']"
    page.wait_for_selector(row, timeout=180_000)  # pushed by the crosscheck event, no reload
    stored = client.get(f"/api/jobs/{job['id']}/crosscheck/{check_id}").json()
    assert stored["config"]["mode"] == "ideal" and stored["config"]["duration"] == 0.5
    assert page.get_attribute(row, "data-exit") == stored["summary"]["rotorpy"]["exit_reason"]
    assert page.locator(f"#xc-table tr[data-id='{check_id}'][data-sim='quadtune']").count() == 1
    browser.screenshot(page, "job-crosscheck")


@pytest.mark.browser
@pytest.mark.skipif(not chromium_available(), reason="Debian's chromium is not installed (make chromium)")
def test_compare_page_shows_the_transfer_table_and_flies_the_missing(page, browser, server, client, job):
    jobs = client.get("/api/jobs", params={"limit": 50}).json()
    ids = sorted(j["id"] for j in jobs["items"] if j["status"] == "succeeded")
    assert len(ids) >= 2, ids
    page.goto(f"{server.url}/#/compare?jobs={','.join(map(str, ids))}")
    page.click("#sec-margins summary")  # the compare page's transfer table sits in a closed section
    page.wait_for_selector("#cmp-transfer-table")
    before = client.get("/api/compare/transfer", params={"jobs": ",".join(map(str, ids))}).json()
    assert before["missing"]
    cell = "#cmp-transfer-table tr[data-algorithm='pso'][data-setup='step'] td[data-metric='survived']"
    row = before["rows"][0]
    assert page.inner_text(cell) == f"{row['survived']}/{row['seeds']}"
    page.fill("#cmp-transfer-duration", "0.3")
    page.click("#cmp-transfer-fly")  # one background cross-check per missing job, then the table again
    page.wait_for_function("() => document.getElementById('cmp-transfer-message')?.textContent.startsWith('Flew')",
                           timeout=180_000)
    after = client.get("/api/compare/transfer", params={"jobs": ",".join(map(str, ids))}).json()
    assert after["missing"] == [] and after["rows"][0]["seeds"] == len(ids)
    page.wait_for_function(f"() => document.querySelector(\"{cell}\")?.textContent.endsWith('/{len(ids)}')")
    browser.screenshot(page, "compare-transfer")

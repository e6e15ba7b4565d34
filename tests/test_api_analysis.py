"""Stability summaries and Monte Carlo robustness studies through the real service (and the job
page's panels in Chromium)."""

from __future__ import annotations

import json
import math
import threading

import httpx
import numpy as np
import pytest

from quadtune.api.models import AnalysisDataPublic, AnalysisPublic, JobAnalysesPublic
from tests.support.browser import chromium_available
from tests.support.contract import assert_described
from tests.support.live_server import live_server, wait_job

SMALL = {"algorithm": "pso", "scenario": "step", "population": 16, "iterations": 6, "seed": 1}
EXPECTED = ("the server responded with a status of 422",)  # JS errors the page fixture tolerates
PAGE_TIMEOUT_MS = 60_000
STUDY = {"scenario": "circle", "samples": 24, "seed": 5, "spread": 0.2, "wind": True}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("analysis"), workers=1) as srv:
        yield srv


@pytest.fixture(scope="module")
def job(client):
    created = client.post("/api/jobs", json=SMALL)
    assert created.status_code == 201, created.text
    done = wait_job(client, created.json()["id"], timeout=120)
    assert done["status"] == "succeeded", done["error"]
    return done


def _read_events(url: str, job_id: int, sink: list, ready: threading.Event) -> None:
    """Collect ``robustness`` events of one job until a study finishes."""
    with httpx.Client(timeout=httpx.Timeout(120, read=120)) as c, c.stream(
        "GET", f"{url}/api/events", params={"job_id": job_id}
    ) as r:
        kind = None
        for line in r.iter_lines():
            if line.startswith(": connected"):
                ready.set()
            elif line.startswith("event: "):
                kind = line[7:]
            elif line.startswith("data: ") and kind == "robustness":
                sink.append(json.loads(line[6:]))
                if sink[-1]["analysis"]["status"] in ("succeeded", "failed"):
                    return


def test_succeeded_job_has_its_stability_summary(client, job):
    doc = client.get(f"/api/jobs/{job['id']}/analysis").json()
    stab = doc["stability"]
    assert stab is not None and stab["discrete"] is True and stab["dt"] == 0.01
    assert isinstance(stab["stable"], bool) and stab["spectral_radius"] > 0
    assert set(stab["margins"]) == {"x", "y", "z", "phi", "theta", "psi"}
    assert len(stab["eigenvalues"]) == len(stab["states"])
    assert doc["robustness"] == []
    assert_described(JobAnalysesPublic, doc)  # the OpenAPI document describes every key of it


def test_robustness_study_runs_in_the_background_and_is_pushed_live(server, client, job):
    events: list = []
    ready = threading.Event()
    reader = threading.Thread(target=_read_events, args=(server.url, job["id"], events, ready), daemon=True)
    reader.start()
    assert ready.wait(30)
    r = client.post(f"/api/jobs/{job['id']}/robustness", json=STUDY)
    assert r.status_code == 202, r.text
    study = r.json()
    assert study["status"] in ("queued", "running") and study["config"]["samples"] == 24
    assert_described(AnalysisPublic, study)
    reader.join(timeout=150)
    assert events and events[-1]["analysis"]["status"] == "succeeded", events[-1:] or server.log()[-2000:]
    assert events[-1]["analysis"]["id"] == study["id"]
    summary = events[-1]["analysis"]["summary"]
    assert summary["samples"] == 24 and 0.0 <= summary["success_rate"] <= 1.0 and summary["wind"] is True
    full = client.get(f"/api/jobs/{job['id']}/robustness/{study['id']}").json()
    assert len(full["data"]["metrics"]["rmse"]) == 24 and len(full["data"]["params"]) == 24
    assert len(set(full["data"]["wind_seeds"])) == 24
    listed = client.get(f"/api/jobs/{job['id']}/analysis").json()["robustness"]
    assert [a["id"] for a in listed] == [study["id"]] and "data" not in listed[0]
    assert_described(AnalysisDataPublic, full)
    assert_described(JobAnalysesPublic, client.get(f"/api/jobs/{job['id']}/analysis").json())
    # same seed, same numbers: the study is the library's quadtune.robustness
    from quadtune import robustness

    local = robustness(job["gains"], "circle", samples=24, seed=5, spread=0.2, wind=True)
    # the same seed: the same vehicles and winds, metrics to the last bits (docs/engine.md, "Exactness")
    served = np.array([math.nan if v is None else v for v in full["data"]["metrics"]["rmse"]])
    assert np.allclose(served, local.metrics["rmse"], rtol=1e-13, atol=0.0, equal_nan=True)


def test_a_study_flies_the_vehicle_the_job_was_tuned_for(server, client):
    """A job tuned under the torque reading is studied under it: the study's numbers are the
    library's for that vehicle, not for the paper's (the studies flew the paper vehicle before)."""
    created = client.post("/api/jobs", json={**SMALL, "vehicle": {"attitude_input": "torque"}})
    assert created.status_code == 201, created.text
    done = wait_job(client, created.json()["id"], timeout=120)
    assert done["status"] == "succeeded", done["error"]
    events: list = []
    ready = threading.Event()
    reader = threading.Thread(target=_read_events, args=(server.url, done["id"], events, ready), daemon=True)
    reader.start()
    assert ready.wait(30)
    r = client.post(f"/api/jobs/{done['id']}/robustness", json={**STUDY, "samples": 6, "wind": False})
    assert r.status_code == 202, r.text
    reader.join(timeout=150)
    assert events and events[-1]["analysis"]["status"] == "succeeded", events[-1:]
    full = client.get(f"/api/jobs/{done['id']}/robustness/{r.json()['id']}").json()
    from quadtune import QuadParams, robustness

    kwargs = {"samples": 6, "seed": 5, "spread": 0.2, "wind": None}
    torque = robustness(done["gains"], "circle", params=QuadParams(attitude_input="torque"), **kwargs)
    paper = robustness(done["gains"], "circle", **kwargs)
    served = np.array([math.nan if v is None else v for v in full["data"]["metrics"]["rmse"]])
    assert np.allclose(served, torque.metrics["rmse"], rtol=1e-13, atol=0.0, equal_nan=True)
    assert not np.allclose(served, paper.metrics["rmse"], rtol=1e-6, equal_nan=True)


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"samples": 0}, "samples"),
        ({"samples": 100_000}, "samples"),
        ({"spread": 2.0}, "spread"),
        ({"spread": {"mass": 0.1}}, "spread"),
        ({"scenario": "square"}, "scenario"),
        ({"wind": "maybe"}, "wind"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_study_requests_name_the_field(client, job, body, field):
    r = client.post(f"/api/jobs/{job['id']}/robustness", json=body)
    assert r.status_code == 422, r.text
    assert field in json.dumps(r.json()["detail"])


def test_studies_need_a_succeeded_job(client):
    assert client.post("/api/jobs/999999/robustness", json={}).status_code == 404
    assert client.get("/api/jobs/999999/analysis").status_code == 404
    queued = client.post("/api/jobs", json={**SMALL, "iterations": 400}).json()
    r = client.post(f"/api/jobs/{queued['id']}/robustness", json={})
    assert r.status_code == 409 and "no result" in r.json()["detail"]
    client.post(f"/api/jobs/{queued['id']}/cancel")


# -- the job page's panels in Chromium ----------------------------------------------------------
@pytest.mark.browser
@pytest.mark.skipif(not chromium_available(), reason="Debian's chromium is not installed (make chromium)")
def test_job_page_shows_poles_margins_and_a_live_robustness_study(page, browser, server, client, job):
    stab = client.get(f"/api/jobs/{job['id']}/analysis").json()["stability"]
    page.goto(f"{server.url}/#/jobs/{job['id']}")
    page.wait_for_selector("#live-status[data-state='live']")
    verdict = page.wait_for_selector("#stability-verdict")
    assert verdict.get_attribute("data-stable") == str(stab["stable"]).lower()
    page.wait_for_function("() => document.getElementById('pole-map').data?.length === 2")
    # the s-plane by default (s = ln z / dt: the poles crowding z = 1 spread out), the z-plane a click away
    nonzero = [e for e in stab["eigenvalues"] if math.hypot(*e) > 1e-12]
    s_re = page.evaluate("document.getElementById('pole-map').data[1].x")
    assert s_re == pytest.approx([math.log(math.hypot(*e)) / stab["dt"] for e in nonzero], rel=1e-9, abs=1e-9)
    assert (max(s_re) < 0) == stab["stable"]
    page.click("#pole-plane")
    page.wait_for_function("() => document.getElementById('pole-map')._fullLayout.xaxis.title.text === 'Re z'")
    n_poles = page.evaluate("document.getElementById('pole-map').data[1].x.length")
    assert n_poles == len(stab["eigenvalues"])
    assert page.locator("#margins-table tbody tr").count() == 6
    pm_x = page.inner_text("#margins-table tr[data-axis='x'] td[data-metric='phase_margin_deg']")
    assert float(pm_x) == pytest.approx(stab["margins"]["x"]["phase_margin_deg"], rel=1e-3)

    # the study form offers the API's own defaults (/api/meta robustness, from RobustnessCreate)
    form = client.get("/api/meta").json()["robustness"]
    assert page.input_value("#rob-samples") == str(form["defaults"]["samples"])
    assert page.input_value("#rob-scenario") == form["defaults"]["scenario"]
    # a bad request: the service's 422 message is shown beside the form
    page.fill("#rob-samples", "0")
    page.click("#rob-start")
    page.wait_for_function("() => document.getElementById('rob-message').textContent.includes('samples')")
    # a study started from the page: its result arrives pushed, without reloading
    page.fill("#rob-samples", "12")
    page.select_option("#rob-scenario", "step")  # the job's own tuning scenario: its tiny budget flies it
    page.uncheck("#rob-wind")
    before = page.eval_on_selector_all("#rob-studies li", "els => els.map(e => e.dataset.id)")
    page.click("#rob-start")
    # the new study's row; its "queued" message may flash by (the events can beat the POST's answer)
    study_id = int(page.wait_for_function(
        "(before) => [...document.querySelectorAll('#rob-studies li')].map(e => e.dataset.id)"
        ".find(id => !before.includes(id))", arg=before).json_value())
    caption = "(document.querySelector('#rob-quantiles caption')?.textContent ?? '')"
    page.wait_for_function(f"() => {caption}.startsWith('Study #{study_id}:')", timeout=120_000)
    success = page.wait_for_selector("#rob-success")
    latest = client.get(f"/api/jobs/{job['id']}/robustness/{study_id}").json()
    assert latest["status"] == "succeeded" and latest["config"]["scenario"] == "step"
    assert latest["config"]["wind"] is False
    rate = latest["summary"]["success_rate"]
    assert float(success.get_attribute("data-rate")) == rate
    page.wait_for_function("() => document.getElementById('rob-itae').data?.length === 1")
    finished = page.evaluate("document.getElementById('rob-itae').data[0].x.length")
    assert finished == round(rate * 12)
    assert page.locator("#rob-quantiles tbody tr").count() == 4
    # issue 26: "Study #N queued" does not stay up once the study has ended
    page.wait_for_function("() => document.getElementById('rob-message').textContent === ''")
    browser.screenshot(page, "job-analysis")


@pytest.mark.browser
def test_compare_page_sets_tuners_side_by_side_on_margins_and_robustness(page, server, client, job):
    doc = client.get(f"/api/jobs/{job['id']}/analysis").json()
    page.goto(f"{server.url}/#/compare?jobs={job['id']}")
    page.click("#sec-margins summary")  # the margins section is closed by default; its table is read opened
    row = page.wait_for_selector("#cmp-analysis-table tr[data-tuner='pso']")
    assert row.query_selector("td[data-metric='stable']").inner_text() == f"{int(doc['stability']['stable'])}/1"
    done = [a for a in doc["robustness"] if a["status"] == "succeeded"]
    expected = f"{100 * done[-1]['summary']['success_rate']:.1f} %" if done else "—"
    assert row.query_selector("td[data-metric='success']").inner_text() == expected

"""The REST API against a real ``quadtune serve`` (uvicorn on loopback, SQLite file in tmp)."""

from __future__ import annotations

import json
import threading
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest

from quadtune.api.models import ComparisonPublic
from quadtune.control import GAIN_NAMES
from quadtune.version import ENGINE_VERSION
from tests.support.contract import assert_described
from tests.support.live_server import FINISHED
from tests.support.live_server import wait_job as wait_status

SMALL = {"algorithm": "pso", "scenario": "step", "population": 20, "iterations": 12, "seed": 3}



def read_sse(url: str, stop: threading.Event, sink: list, job_id: int) -> None:
    with httpx.Client(timeout=httpx.Timeout(60, read=60)) as c, c.stream("GET", f"{url}/api/events",
                                                                          params={"job_id": job_id}) as r:
        kind = None
        for line in r.iter_lines():
            if line.startswith("event: "):
                kind = line[7:]
            elif line.startswith("data: "):
                sink.append((kind, json.loads(line[6:])))
                if kind == "job" and sink[-1][1]["status"] in FINISHED:
                    return
            if stop.is_set():
                return


def test_info_and_meta(client):
    info = client.get("/api/info").json()
    assert info["workers"] == 2 and info["version"] and info["code_version"]
    assert info["engine_version"] == ENGINE_VERSION
    assert info["viser_url"] is None  # --no-viewer
    meta = client.get("/api/meta").json()
    assert set(meta["algorithms"]) >= {"fpa", "pso", "cmaes", "de", "random"}
    assert meta["algorithms"]["cmaes"]["defaults"] == {"sigma0": 0.3}
    assert meta["algorithms"]["pso"]["defaults"]["w"] == 0.7
    assert meta["gain_names"] == list(GAIN_NAMES) and len(meta["upper_bounds"]) == 18
    assert meta["defaults"]["population"] == 200 and meta["limits"]["budget_max"] == 600_000
    assert meta["job_statuses"]["all"] == ["queued", "running", "succeeded", "failed", "cancelled"]
    assert set(meta["job_statuses"]["finished"]) == {"succeeded", "failed", "cancelled"}
    assert meta["job_statuses"]["retryable"] == ["cancelled", "failed"]
    assert meta["robustness"] == {"defaults": {"samples": 500, "spread": 0.2, "scenario": "circle", "wind": True},
                                  "samples_max": 2000, "spread_max": 0.9}  # RobustnessCreate's own
    assert meta["limits"]["flight_seconds_max"] == 6_000_000


def test_submit_progress_results(server, client):
    """Submit, follow SSE progress to the end, then read gains, convergence, evaluations, trajectory."""
    created = client.post("/api/jobs", json=SMALL)
    assert created.status_code == 201, created.text
    job = created.json()
    assert job["status"] in ("queued", "running") and job["gains"] is None
    events: list = []
    stop = threading.Event()
    t = threading.Thread(target=read_sse, args=(server.url, stop, events, job["id"]), daemon=True)
    t.start()
    done = wait_status(client, job["id"])
    t.join(timeout=20)
    stop.set()
    assert done["status"] == "succeeded", done["error"]
    assert len(done["gains"]) == 18 and done["best_cost"] > 0
    assert done["engine_version"] == ENGINE_VERSION  # recorded with the job
    assert done["iteration"] == 12 and done["evaluations"] == 20 * 12 and done["finished_at"]
    # exact pruning: fewer RK4 steps than every candidate flying the whole 10-s step
    assert 0 < done["steps_simulated"] < done["evaluations"] * 1000
    conv = client.get(f"/api/jobs/{job['id']}/convergence").json()
    assert [r["iteration"] for r in conv] == list(range(12))
    assert all(a["best_cost"] >= b["best_cost"] for a, b in zip(conv, conv[1:], strict=False))
    assert conv[-1]["best_cost"] == done["best_cost"]
    # SSE: progress events (the job was subscribed to possibly after a few iterations) and the final job event
    kinds = [k for k, _ in events]
    assert "progress" in kinds or done["tuning_s"] < 0.5, kinds
    finals = [d for k, d in events if k == "job" and d["status"] == "succeeded"]
    assert finals and finals[-1]["gains"] == done["gains"]
    evals = client.get(f"/api/jobs/{job['id']}/evaluations").json()
    assert {(e["scenario"], e["wind"]) for e in evals} == {(s, w) for s in ("step", "circle", "lemniscate")
                                                           for w in (False, True)}
    step = next(e for e in evals if e["scenario"] == "step" and not e["wind"])
    assert isinstance(step["rmse"], float) and isinstance(step["overshoot_pct_x"], float)
    circle = next(e for e in evals if e["scenario"] == "circle")
    assert circle["overshoot_pct_x"] is None
    assert all(e["exit_reason"] in ("completed", "non_finite", "tilt", "too_far") for e in evals)
    assert all((e["exit_reason"] != "completed") == e["diverged"] for e in evals)
    traj = client.get(f"/api/jobs/{job['id']}/trajectory", params={"scenario": "circle", "wind": "true"}).json()
    assert traj["job_id"] == job["id"] and traj["wind"] is True and len(traj["t"]) == 3001
    assert len(traj["position"][0]) == 3 and len(traj["wind_force"]) == 3000
    assert any(abs(f[0]) > 0 for f in traj["wind_force"])
    # exports carry the same numbers
    rows = client.get("/api/export/jobs.json", params={"jobs": str(job["id"])}).json()
    assert rows[0]["best_cost"] == done["best_cost"] and rows[0]["kp_x"] == done["gains"][0]
    csv_text = client.get("/api/export/metrics.csv", params={"jobs": str(job["id"])}).text
    assert csv_text.splitlines()[0].startswith("job_id,label,algorithm,seed,tuning_scenario,scenario")
    assert len(csv_text.splitlines()) == 7
    assert len(client.get("/api/export/convergence.csv", params={"jobs": str(job["id"])}).text.splitlines()) == 13


def test_robust_jobs_are_evaluated_under_a_wind_they_were_not_tuned_on(client):
    """A job and an experiment tuned under wind seeds 0 and 1 fly their "with wind" evaluations
    under seed 2 (``unseen_wind_seed``), not under the first tuning seed."""
    tiny = {"population": 8, "iterations": 2, "wind_seeds": [0, 1]}
    job = client.post("/api/jobs", json={**tiny, "algorithm": "random", "scenario": "step"})
    assert job.status_code == 201, job.text
    exp = client.post("/api/experiments", json={**tiny, "algorithms": ["random"], "seeds": [0]})
    assert exp.status_code == 201, exp.text
    for job_id in (job.json()["id"], exp.json()["jobs"][0]["id"]):
        done = wait_status(client, job_id)
        assert done["status"] == "succeeded", done["error"]
        assert done["config"]["wind_seeds"] == [0, 1] and done["config"]["eval_wind_seed"] == 2
        evals = client.get(f"/api/jobs/{job_id}/evaluations").json()
        assert {e["wind_seed"] for e in evals if e["wind"]} == {2}


def test_jobs_fly_and_record_their_vehicle(client):
    """A job names its vehicle in its config (the paper model when none is given), flies it, and
    the two are different set-ups; an experiment's jobs carry the experiment's vehicle."""
    from quadtune import QuadParams, tune

    vehicle = {"attitude_input": "torque", "dynamics": "rigid-body", "rotors": {"layout": "x"}}
    tiny = {"population": 8, "iterations": 2, "algorithm": "random", "scenario": "step"}
    plain = client.post("/api/jobs", json=tiny).json()
    rich = client.post("/api/jobs", json={**tiny, "vehicle": vehicle})
    assert rich.status_code == 201, rich.text
    exp = client.post("/api/experiments", json={"population": 8, "iterations": 2, "algorithms": ["random"],
                                                "vehicle": {"attitude_input": "torque"}})
    assert exp.status_code == 201, exp.text
    assert plain["config"]["vehicle"] == QuadParams().to_dict()
    expected = QuadParams.from_dict(vehicle)
    assert rich.json()["config"]["vehicle"] == expected.to_dict()
    done = wait_status(client, rich.json()["id"])
    assert done["status"] == "succeeded", done["error"]
    assert done["best_cost"] == tune("random", "step", 8, 2, 0, params=expected).cost
    exp_job = wait_status(client, exp.json()["jobs"][0]["id"])
    assert exp_job["config"]["vehicle"]["attitude_input"] == "torque"
    wait_status(client, plain["id"])


@pytest.mark.parametrize("body,field", [
    ({"population": 2}, "population"),
    ({"population": 1001}, "population"),
    ({"iterations": 0}, "iterations"),
    ({"population": 1000, "iterations": 1000}, "iterations"),  # budget cap
    ({"algorithm": "ga"}, "algorithm"),
    ({"scenario": "moon"}, "scenario"),
    ({"hyper": {"zeta": 1}}, "hyper"),
    ({"algorithm": "cmaes", "hyper": {"sigma0": 2.0}}, "hyper"),
    ({"lower": [0.0] * 17}, "lower"),
    ({"lower": [1.0] * 18, "upper": [1.0] * 18}, "upper"),
    ({"seed": -1}, "seed"),
    ({"nonsense": 1}, "nonsense"),
    ({"vehicle": {"attitude_input": "moment"}}, "attitude_input"),
    ({"vehicle": {"m": -1.0}}, "m"),
    ({"vehicle": {"rotors": {"motor_time_constant": 2.0}}}, "motor_time_constant"),
    ({"vehicle": {"rotors": {"thrust_to_weight": 0.9}}}, "vehicle"),  # cannot hover
])
def test_validation_names_the_field(client, body, field):
    r = client.post("/api/jobs", json={**SMALL, **body})
    assert r.status_code == 422, r.text
    locs = [e["loc"] for e in r.json()["detail"]]
    assert any(field in loc for loc in locs), locs


def test_experiment_validation(client):
    r = client.post("/api/experiments", json={"algorithms": ["fpa", "nope"]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:2] == ["body", "algorithms"]
    r = client.post("/api/experiments", json={"hyper": {"pso": {"gamma": 1}}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][-1] == "hyper"
    r = client.post("/api/experiments", json={"lower": [0] * 18, "upper": [0] * 18})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][-1] == "upper"


def test_unknown_ids_404(client):
    for path in ("/api/jobs/99999", "/api/jobs/99999/convergence", "/api/jobs/99999/evaluations",
                 "/api/jobs/99999/trajectory", "/api/experiments/99999", "/api/experiments/99999/comparison"):
        assert client.get(path).status_code == 404, path
    assert client.post("/api/jobs/99999/cancel").status_code == 404
    assert client.delete("/api/jobs/99999").status_code == 404
    assert client.get("/api/compare", params={"jobs": "99999"}).status_code == 404


def test_cancel_running_and_queued_then_retry_and_delete(client):
    long = {**SMALL, "population": 40, "iterations": 2000}
    a = client.post("/api/jobs", json={**long, "seed": 11}).json()
    b = client.post("/api/jobs", json={**long, "seed": 12}).json()
    c = client.post("/api/jobs", json={**long, "seed": 13}).json()  # two workers: c waits in the queue
    wait_status(client, a["id"], {"running"})
    wait_status(client, b["id"], {"running"})  # both workers busy: c must still be waiting
    assert client.get(f"/api/jobs/{c['id']}").json()["status"] == "queued"
    cq = client.post(f"/api/jobs/{c['id']}/cancel").json()
    assert cq["status"] == "cancelled"
    ca = client.post(f"/api/jobs/{a['id']}/cancel").json()
    assert ca["status"] == "cancelled"
    client.post(f"/api/jobs/{b['id']}/cancel")
    a_now = client.get(f"/api/jobs/{a['id']}").json()
    assert a_now["status"] == "cancelled" and a_now["iteration"] < 2000
    assert client.post(f"/api/jobs/{a['id']}/cancel").status_code == 409
    r = client.post(f"/api/jobs/{a['id']}/retry")
    assert r.status_code == 201 and r.json()["id"] != a["id"] and r.json()["config"] == a["config"]
    wait_status(client, r.json()["id"], {"running"})  # the cancelled jobs' workers stopped and took it
    client.post(f"/api/jobs/{r.json()['id']}/cancel")
    running = client.post("/api/jobs", json={**long, "seed": 14}).json()
    assert client.delete(f"/api/jobs/{running['id']}").status_code == 409
    client.post(f"/api/jobs/{running['id']}/cancel")
    assert client.delete(f"/api/jobs/{c['id']}").status_code == 204
    assert client.get(f"/api/jobs/{c['id']}").status_code == 404


def test_concurrent_submissions_none_lost(client):
    """Dozens of submissions at once from threads: every one committed once, with a distinct id."""
    tiny = {"algorithm": "random", "scenario": "step", "population": 4, "iterations": 1, "label": "burst"}
    before = client.get("/api/jobs", params={"limit": 1}).json()["total"]

    def post(i: int) -> int:
        r = client.post("/api/jobs", json={**tiny, "seed": 1000 + i})
        assert r.status_code == 201, r.text
        return r.json()["id"]

    with ThreadPoolExecutor(12) as pool:
        ids = list(pool.map(post, range(36)))
    assert len(set(ids)) == 36
    listing = client.get("/api/jobs", params={"limit": 500}).json()
    assert listing["total"] == before + 36
    burst = [j for j in listing["items"] if j["label"] == "burst"]
    assert sorted(j["seed"] for j in burst) == [1000 + i for i in range(36)]
    for i in ids:
        client.post(f"/api/jobs/{i}/cancel")  # leave the workers to the other tests
    page = client.get("/api/jobs", params={"limit": 5, "offset": 5}).json()
    assert len(page["items"]) == 5 and page["offset"] == 5


def test_experiment_batch_and_comparison(client):
    r = client.post("/api/experiments", json={"name": "t", "algorithms": ["fpa", "pso", "cmaes"], "seeds": [0, 1],
                                              "scenarios": ["step"], "population": 16, "iterations": 6})
    assert r.status_code == 201, r.text
    exp = r.json()
    assert len(exp["jobs"]) == 6 and {j["algorithm"] for j in exp["jobs"]} == {"fpa", "pso", "cmaes"}
    for j in exp["jobs"]:
        assert wait_status(client, j["id"])["status"] == "succeeded"
    assert client.get("/api/jobs", params={"experiment_id": exp["id"]}).json()["total"] == 6
    cmp = client.get(f"/api/experiments/{exp['id']}/comparison").json()
    assert cmp["tuners"] == ["cmaes", "fpa", "pso"] and len(cmp["groups"]) == 3 * 3 * 2
    g = next(g for g in cmp["groups"] if g["tuner"] == "fpa" and g["scenario"] == "circle" and not g["wind"])
    assert g["metrics"]["rmse"]["n"] == 2 and len(g["metrics"]["rmse"]["values"]) == 2
    assert g["paper"]["rmse"] == pytest.approx(0.143865)
    p = [x for x in cmp["pvalues"] if x["scenario"] == "circle" and x["metric"] == "rmse" and not x["wind"]]
    assert len(p) == 3 and all(x["p"] is None or 0 <= x["p"] <= 1 for x in p)
    assert len(cmp["convergence"]["pso"]) == 2 and len(cmp["convergence"]["pso"][0]["best_cost"]) == 6
    same = client.get("/api/compare", params={"jobs": ",".join(str(j["id"]) for j in exp["jobs"])}).json()
    assert same == cmp
    assert_described(ComparisonPublic, cmp)  # /openapi.json describes every key of it
    listed = client.get("/api/experiments").json()
    assert any(e["id"] == exp["id"] and e["status_counts"] == {"succeeded": 6} for e in listed)
    upper = [2.0] * 18
    bounded = client.post("/api/experiments", json={"algorithms": ["random"], "seeds": [0], "population": 8,
                                                    "iterations": 1, "upper": upper}).json()
    assert bounded["jobs"][0]["upper"] == upper
    paper = client.post("/api/experiments", json={"preset": "paper", "seeds": [0], "iterations": 1}).json()
    # the per-scenario protocol: every algorithm tuned on each paper scenario separately
    assert [(j["algorithm"], j["scenario"], j["population"]) for j in paper["jobs"]] == [
        (a, s, 200) for s in ("step", "circle", "lemniscate") for a in ("fpa", "pso", "cmaes")]
    for j in paper["jobs"]:
        client.post(f"/api/jobs/{j['id']}/cancel")


def test_static_files(client):
    r = client.get("/vendor/plotly.min.js")
    assert r.status_code == 200 and len(r.content) > 1_000_000

"""The comparison through a real ``quadtune serve``: seven step jobs of four set-ups (issue: the
compare page pooled all five FPA jobs into one "fpa", counting seed 0 three times) — set-ups stay
apart, the repeat is flagged and counted once, and only fair pairs are compared."""

from __future__ import annotations

import pytest

from quadtune.api.models import ComparisonPublic
from tests.support.contract import assert_described
from tests.support.live_server import wait_job

# (algorithm, population, iterations, seed, alpha): FPA 8 × 4 seeds 0 and 1, FPA 16 × 8 seed 0, FPA
# 8 × 4 seed 0 again, FPA with α = 5 seed 2, PSO 8 × 4 seeds 0 and 1, all tuned on the step.
SEVEN = [("fpa", 8, 4, 0, 10.0), ("fpa", 8, 4, 1, 10.0), ("fpa", 16, 8, 0, 10.0), ("fpa", 8, 4, 0, 10.0),
         ("fpa", 8, 4, 2, 5.0), ("pso", 8, 4, 0, 10.0), ("pso", 8, 4, 1, 10.0)]


def submit_seven(client) -> list[dict]:
    """The seven jobs, submitted one by one and waited for (the Chromium test reuses this)."""
    ids = []
    for alg, pop, it, seed, alpha in SEVEN:
        r = client.post("/api/jobs", json={"algorithm": alg, "scenario": "step", "population": pop,
                                           "iterations": it, "seed": seed, "alpha": alpha})
        assert r.status_code == 201, r.text
        ids.append(r.json()["id"])
    jobs = [wait_job(client, i, timeout=120.0) for i in ids]
    assert [j["status"] for j in jobs] == ["succeeded"] * 7, [j["error"] for j in jobs]
    return jobs


@pytest.fixture(scope="module")
def seven(client):
    return submit_seven(client)


def test_seven_jobs_are_four_setups_with_one_repeat(client, seven):
    ids = [j["id"] for j in seven]
    r = client.get("/api/compare", params={"jobs": ",".join(map(str, ids))})
    assert r.status_code == 200, r.text
    cmp = r.json()
    assert_described(ComparisonPublic, cmp)
    assert cmp["job_ids"] == ids
    assert cmp["tuners"] == ["fpa", "fpa · 16 × 8", "fpa · α 5", "pso"]  # only what differs is named
    info = cmp["tuner_info"]
    assert info["fpa"]["job_ids"] == [ids[0], ids[1]] and info["fpa"]["seeds"] == [0, 1]  # the repeat left out
    assert info["fpa · 16 × 8"]["budget"] == 128 and info["pso"]["budget"] == 32
    assert cmp["duplicates"] == [{"setup": "fpa", "setup_key": info["fpa"]["setup_key"], "seed": 0,
                                  "kept": ids[0], "dropped": [ids[3]]}]
    # the repeat is counted once: seed 0's J appears once in fpa's summary
    assert [v["job_id"] for v in cmp["cost"]["fpa"]["values"]] == [ids[0], ids[1]]
    assert seven[3]["best_cost"] == seven[0]["best_cost"]  # a seeded run repeated gives the same J
    assert {p["label"] for p in cmp["problems"]} == {"step", "step · α 5"}
    assert cmp["tuning_setups"] == ["step", "step · α 5"]
    assert info["fpa · α 5"]["tuning_setup"] == "step · α 5" and info["pso"]["tuning_setup"] == "step"
    # no pooling: fpa is compared with pso (same problem, 32 evaluations each) and nothing else
    assert [(p["a"], p["b"]) for p in cmp["cost_pvalues"]] == [("fpa", "pso")]
    assert {(p["a"], p["b"]) for p in cmp["pvalues"]} == {("fpa", "pso")}
    reasons = {(e["a"], e["b"]): e["reason"] for e in cmp["not_comparable"]}
    assert reasons[("fpa", "fpa · 16 × 8")] == "different budgets: 32 vs 128 evaluations (8 × 4 vs 16 × 8)"
    assert reasons[("fpa", "fpa · α 5")] == "different problems (alpha 10.0 vs 5.0)"
    assert len(reasons) == 5  # every pair but (fpa, pso)
    for g in cmp["groups"]:
        assert len(g["job_ids"]) == len(set(g["seeds"]))  # one flight per seed per group
    assert {e["engine_version"] for e in (client.get(f"/api/jobs/{i}").json() for i in ids)} == {1}


def test_the_jobs_export_writes_scenario_names_and_specs(client, seven):
    import csv
    import io
    import json

    ids = ",".join(str(j["id"]) for j in seven)
    r = client.get("/api/export/jobs.csv", params={"jobs": ids})
    rows = list(csv.DictReader(io.StringIO(r.text)))
    assert [row["scenarios"] for row in rows] == ["step"] * 7  # names, never [object Object]
    assert json.loads(rows[0]["scenario_specs"]) == seven[0]["scenarios"]
    assert [int(row["engine_version"]) for row in rows] == [1] * 7
    assert all(float(row["best_cost"]) > 0 and float(row["kp_x"]) >= 0 for row in rows)
    as_json = client.get("/api/export/jobs.json", params={"jobs": ids}).json()
    assert as_json[0]["scenarios"] == ["step"] and as_json[0]["scenario_specs"] == seven[0]["scenarios"]
    assert as_json[0]["wind_seeds"] == []  # lists stay lists

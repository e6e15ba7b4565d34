"""The report's "beyond the paper" tables on hand-made outcomes (no tuning)."""

from __future__ import annotations

from quadtune.comparison import JobOutcome
from quadtune.paper.analysis import analysis_tables
from tests.test_stability import FPA_STEP_ARBITRARY_YAW, PSO_STEP


def _outcome(job_id, algorithm, seed, cost, gains, setup="step"):
    return JobOutcome(job_id=job_id, algorithm=algorithm, tuning_scenario=setup, seed=seed, cost=cost,
                      gains=tuple(float(g) for g in gains))


def test_margins_and_paired_monte_carlo_tables():
    outcomes = [
        _outcome(1, "pso", 0, 0.99, PSO_STEP),
        _outcome(2, "fpa", 0, 0.98, FPA_STEP_ARBITRARY_YAW),
        _outcome(3, "fpa", 1, 1.20, PSO_STEP * 0.9),
        _outcome(4, "fpa", 2, 0.50, PSO_STEP * 5, setup="circle"),  # another set-up: ignored
    ]
    margins, mc = analysis_tables(outcomes, ["fpa", "pso"], samples=12)
    rows = {r[0]: r for r in margins.rows}
    assert rows["pso"][1:3] == ["1/1", "0/1"]
    assert rows["fpa"][1:3] == ["1/2", "1/2"]  # seed 0's yaw is unstable, nothing else
    mc_rows = {r[0]: r for r in mc.rows}
    assert mc_rows["fpa"][1] == "0" and mc_rows["pso"][1] == "0"  # each algorithm's lowest-J step vector
    assert mc_rows["pso"][2] == "100.0%"
    # FPA seed 0 and PSO share every gain but the yaw, which only a perturbed vehicle excites
    # (Ix ≠ Iy couples roll and pitch rates into the yaw): close, but not identical, flights
    fpa_rmse, pso_rmse = float(mc_rows["fpa"][3]), float(mc_rows["pso"][3])
    assert abs(fpa_rmse - pso_rmse) < 0.05 * pso_rmse
    assert "12 vehicles" in mc.note and "fpa vs pso" in mc.note and "Wilcoxon" in mc.note


def test_nothing_without_step_tuned_runs():
    assert analysis_tables([_outcome(1, "pso", 0, 1.0, PSO_STEP, setup="circle")], ["pso"]) == []

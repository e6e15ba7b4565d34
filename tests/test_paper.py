"""The paper protocol end to end at a tiny budget: report folder, tables, the paper's numbers,
p-values, offline figures, results.json, CLI errors and determinism."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from quadtune.cli import main
from quadtune.comparison import group, pvalue
from quadtune.paper import ProtocolConfig, run_protocol
from quadtune.paper.tables import fmt
from quadtune.reference import PAPER_TABLE3, PAPER_TABLE4

# Two tuning set-ups (step, circle), a one-algorithm robust row and the stability-aware step beside
# them keep it small: 2 × 2 × 2 + 2 + 2 × 2 = 14 jobs.
TINY = {"name": "tiny", "algorithms": ["fpa", "pso"], "seeds": [0, 1], "population": 12, "iterations": 4,
        "tuning_scenarios": ["step", "circle"],
        "robust": {"scenario": "step", "wind_seeds": [1, 2], "algorithms": ["pso"]}, "analysis_samples": 12,
        "transfer_duration": 0.3, "stable_scenarios": ["step"]}
N_JOBS = 14


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "report"
    return run_protocol(ProtocolConfig.from_dict({**TINY, "workers": 1, "out": str(out)}))


def test_report_folder_has_tables_with_the_papers_numbers(report):
    md = (report / "report.md").read_text()
    for title in ("Table 3 analogue: step response, gains tuned on step (over 2 seeds)",
                  "Table 3 analogue: step response under wind", "## Which reading of the paper",
                  "Table 4 analogue, reading A — each trajectory flown with gains tuned on it",
                  "Table 4 analogue under wind, reading A", "Table 4 analogue, reading B — one controller for all",
                  "Table 4 readings against the paper", "Robust tuning under unseen winds: step-tuned vs "
                  "step+wind-tuned", "Tuned J: algorithms compared within each tuning set-up",
                  "Differences from the paper", "Convergence", "## Configuration",
                  "## Beyond the paper: stability margins, Monte Carlo robustness, transfer to RotorPy",
                  "Stability margins of the step-tuned gains", "Monte Carlo robustness of each algorithm's best",
                  "Transfer to RotorPy's full model", "Stability-aware tuning beside the paper's objective"):
        assert title in md, title
    # The paper's own values printed beside ours.
    assert f"| {fmt(PAPER_TABLE4['fpa']['lemniscate']['itae'])} |" in md
    assert f"| {fmt(PAPER_TABLE4['pso']['circle']['rmse'])} |" in md
    assert f"| {fmt(PAPER_TABLE3['pso']['x']['overshoot_pct'])} |" in md
    # Every Table 4 row ends in the pair's cell: p (two seeds a side is enough for the exact test) and A.
    rows = [line for line in md.splitlines() if line.startswith("| circle | RMSE")]
    assert len(rows) == 4  # readings A and B, without and with wind
    assert all(re.search(r"\| \d\.\d{3}( \((FPA|PSO) lower\))?, A=\d\.\d\d \|$", r) for r in rows), rows
    assert "p, A (FPA vs PSO)" in md
    # Two seeds a side: the exact test cannot reach 0.05, and the report says so beside the tables.
    assert "smallest possible p is 2/C(4, 2) = 0.333: no cell of this table can reach 0.05" in md
    readings = [line for line in md.splitlines() if line.startswith("| circle | FPA | RMSE")]
    assert len(readings) == 1 and readings[0].count("×") == 2  # ratio to the paper in both readings
    html_page = (report / "report.html").read_text()
    assert "<table>" in html_page and "Table 4 analogue" in html_page
    assert "0.1.0" in md  # code version recorded
    # the transfer table: one row per algorithm × tuning set-up × model, every seed flown in RotorPy
    transfer = [line for line in md.splitlines() if line.startswith(("| fpa | ", "| pso | ")) and "dynamics" in line]
    # fpa × (step, circle, step · stability-aware), pso × (step, circle, step+wind, step · stability-aware)
    assert len(transfer) == 7, transfer
    assert all(re.search(r"\| [0-2]/2 \|", r) for r in transfer), transfer


def test_figures_are_offline(report):
    figs = sorted((report / "figures").glob("*.html"))
    names = {f.name for f in figs}
    for expected in ("fig3_step_3d.html", "fig3_step_xyz.html", "fig4_circle_3d.html", "fig5_lemniscate_xyz.html",
                     "fig6_wind_forces_circle.html", "fig7_circle_wind_3d.html", "fig8_wind_forces_lemniscate.html",
                     "fig9_lemniscate_wind_xyz.html", "convergence_step.html", "convergence_circle.html",
                     "convergence_step_wind.html", "box_cost_step.html", "box_itae_circle.html",
                     "cd_diagram_0.html", "ecdf_step.html", "ecdf_step_wind.html"):
        assert expected in names, expected
    assert (report / "figures" / "plotly.min.js").stat().st_size > 1_000_000
    for f in figs:
        text = f.read_text()
        srcs = re.findall(r"<script[^>]*\bsrc=[\"']([^\"']+)", text)
        assert srcs == ["plotly.min.js"], (f.name, srcs)
        assert not re.search(r"<script[^>]*src=[\"'](https?:)?//", text)
        assert "cdn.plot.ly" not in text
    page = (report / "report.html").read_text()
    assert not re.search(r"(src|href)=[\"'](https?:)?//", page)


def test_results_json_holds_every_number(report):
    res = json.loads((report / "results.json").read_text())
    assert res["config"]["population"] == 12 and res["config"]["seeds"] == [0, 1]
    assert res["config"]["tuning_scenarios"] == ["step", "circle"] and res["config"]["robust"]["wind_seeds"] == [1, 2]
    assert res["code_version"].startswith("0.1.0")
    assert len(res["runs"]) == N_JOBS
    by_setup = {}
    for run in res["runs"]:
        by_setup.setdefault(run["tuning_setup"], []).append(run)
    assert {k: len(v) for k, v in by_setup.items()} == {"step": 8, "circle": 4, "step+wind": 2}
    # the reproduction tunes the paper's plain eq. 6; the stability-aware twins of the step tune with the gate
    stable = [r["config"]["objective"]["require_stable"] for r in res["runs"]]
    assert stable == [False] * 10 + [True] * 4
    assert "step · require_stable true" in res["comparison"]["tuning_setups"]
    assert "step" in res["comparison"]["tuning_setups"]
    run = by_setup["circle"][0]
    assert len(run["gains"]) == 18 and len(run["best_history"]) == 4
    assert [sc["type"] for sc in run["config"]["objective"]["scenarios"]] == ["circle"]  # tuned on the circle
    assert {(r["scenario"], r["wind"]) for r in run["evaluations_rows"]} == {
        (s, w) for s in ("step", "circle", "lemniscate") for w in (False, True)}
    robust = by_setup["step+wind"][0]
    assert robust["algorithm"] == "pso" and robust["config"]["objective"]["wind_seeds"] == [1, 2]
    assert {r["wind_seed"] for r in robust["evaluations_rows"] if r["wind"]} == {0}  # a wind it never saw
    cmp = res["comparison"]
    g = group(cmp, "fpa · circle", "circle", False)
    cell = g["metrics"]["rmse"]
    vals = [v["value"] for v in cell["values"]]
    assert cell["n"] == 2 and len(vals) == 2 and cell["best"] == min(vals)
    assert g["paper"]["rmse"] == PAPER_TABLE4["fpa"]["circle"]["rmse"]
    assert pvalue(cmp, "circle", True, "rmse", "fpa · circle", "pso · circle") is not None
    assert pvalue(cmp, "circle", False, "rmse", "fpa · step", "fpa · circle") is None  # other set-ups: not compared
    assert res["wall_s"] > 0


def test_report_is_rendered_from_its_store_and_a_rerun_resumes(report):
    """The store in the report folder holds the experiment; running again adds no job and renders
    the same tables, and the service's comparison of those jobs is the report's comparison."""
    from quadtune.paper import STORE_NAME
    from quadtune.store import open_store
    from quadtune.store import repository as repo
    from quadtune.store.comparison import compare_jobs

    res = json.loads((report / "results.json").read_text())
    engine, factory = open_store(f"sqlite:///{report / STORE_NAME}")
    with factory.begin() as s:
        (exp,) = repo.list_experiments(s)
        jobs, total = repo.list_jobs(s, experiment_id=exp.id, newest_first=False)
        assert total == N_JOBS and {j.status for j in jobs} == {"succeeded"}
        assert compare_jobs(s, [j.id for j in jobs]) == res["comparison"]
    engine.dispose()
    tables = [line for line in (report / "report.md").read_text().splitlines() if line.startswith("|")]
    again = run_protocol(ProtocolConfig.from_dict({**TINY, "workers": 1, "out": str(report)}))
    assert [line for line in (again / "report.md").read_text().splitlines() if line.startswith("|")] == tables
    engine, factory = open_store(f"sqlite:///{report / STORE_NAME}")
    with factory.begin() as s:
        assert repo.list_jobs(s)[1] == N_JOBS and len(repo.list_experiments(s)) == 1
    engine.dispose()


def test_same_config_and_seed_give_the_same_numbers_in_a_pool(report, tmp_path):
    """Determinism, and the process pool reproduces the in-process run exactly."""
    again = run_protocol(ProtocolConfig.from_dict({**TINY, "seeds": [1], "workers": 2, "out": str(tmp_path / "r")}))
    def key(r):
        return r["algorithm"], r["tuning_setup"], r["config"]["objective"]["require_stable"], r["seed"]

    first = {key(r): r for r in json.loads((report / "results.json").read_text())["runs"]}
    for r in json.loads((again / "results.json").read_text())["runs"]:
        ref = first[key(r)]
        assert r["gains"] == ref["gains"] and r["best_history"] == ref["best_history"]
        assert r["evaluations_rows"] == ref["evaluations_rows"]


@pytest.mark.parametrize("argv, needle", [
    (["paper", "--algorithms", "fpa,nope"], "unknown algorithm 'nope'"),
    (["paper", "--seeds", "0,0"], "a seed is listed twice"),
    (["paper", "--seeds=-1,2"], "seeds must be integers in [0, 4294967295], not [-1]"),
    (["paper", "--seeds", "4294967296"], "the number of seeds must be in [1, 100], not 4294967296"),
    (["paper", "--seeds", ",".join(map(str, range(101)))], "at most 100 seeds, not 101"),
    (["paper", "--config", "/nonexistent/protocol.json"], "cannot read protocol file"),
    (["paper", "--population", "2"], "population must be at least 4"),
    (["paper", "--tuning-scenarios", "step,moon"], "moon"),
    (["paper", "--algorithms", "fpa", "--tuning-scenarios", ","], "--tuning-scenarios needs at least one name"),
])
def test_cli_bad_values_exit_2_with_one_line(argv, needle, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:  # an option argparse's own type refuses: its one-line error, status 2
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1, err


def test_cli_bad_config_file_and_bad_type(tmp_path, capsys):
    bad = tmp_path / "p.json"
    bad.write_text('{"population": "many"}')
    assert main(["paper", "--config", str(bad)]) == 2
    assert "population must be an integer" in capsys.readouterr().err
    bad.write_text('{"popsize": 3}')
    assert main(["paper", "--config", str(bad)]) == 2
    assert "unknown protocol setting(s): popsize" in capsys.readouterr().err
    bad.write_text('{"robust": {"wind_seeds": [0, 1]}}')  # 0 is the evaluation wind: it must stay unseen
    assert main(["paper", "--config", str(bad)]) == 2
    assert "must not contain the evaluation wind_seed 0" in capsys.readouterr().err
    bad.write_text('{"robust": {"wind_seeds": [1], "algorithms": ["de"]}}')
    assert main(["paper", "--config", str(bad)]) == 2
    assert "robust.algorithms 'de' is not one of the protocol's algorithms" in capsys.readouterr().err
    bad.write_text('{"robust": {"wind_seeds": [1, 4], "eval_wind_seeds": [0, 4]}}')  # compared under unseen winds
    assert main(["paper", "--config", str(bad)]) == 2
    assert "robust.eval_wind_seeds must not contain a tuning wind seed (4)" in capsys.readouterr().err
    for setting, message in (('"wind_seed": -1', "wind_seed must be an integer in [0, 4294967295], not -1"),
                             ('"workers": 65', "workers must be 'auto' or an integer in [1, 64], not 65"),
                             ('"workers": true', "workers must be 'auto' or an integer in [1, 64], not True")):
        bad.write_text(f"{{{setting}}}")
        assert main(["paper", "--config", str(bad)]) == 2
        assert message in capsys.readouterr().err
    for hold in ("0", "10", "true", '"2"'):
        bad.write_text(f'{{"robust": {{"hold_s": {hold}}}}}')
        assert main(["paper", "--config", str(bad)]) == 2
        assert "robust.hold_s must be a number of seconds in (0, 10)" in capsys.readouterr().err


def test_cli_process_exits_2():
    proc = subprocess.run([sys.executable, "-m", "quadtune", "paper", "--iterations", "0"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "iterations" in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "quadtune", "paper", "--algorithms", "ga"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr.strip().startswith("quadtune: error: unknown algorithm 'ga'")


def test_experiment_files_load():
    from quadtune.paper import EXPERIMENTS_DIR, protocol_jobs

    full = ProtocolConfig.load(EXPERIMENTS_DIR / "paper.json")
    assert (full.population, full.iterations, len(full.seeds)) == (200, 300, 10)
    assert full.algorithms == ("fpa", "pso", "cmaes")
    assert full.tuning_scenarios == ("step", "circle", "lemniscate") and full.robust.wind_seeds == (1, 2, 3)
    assert full.robust.eval_wind_seeds == (0, 4, 5, 6, 7) and full.robust.hold_s == 2.0
    # per scenario, the reproduction (plain eq. 6), the robust row, the stability-aware twins
    assert full.job_count() == 3 * 10 * 3 + 3 * 10 + 3 * 10 * 3 == len(protocol_jobs(full))
    quick = ProtocolConfig.load(EXPERIMENTS_DIR / "paper-quick.json")
    assert quick.population * quick.iterations * len(quick.seeds) < full.population * full.iterations * 10
    assert quick.algorithms == full.algorithms and quick.tuning_scenarios == full.tuning_scenarios
    # a protocol file written before per-scenario tuning still loads, as a one-set-up protocol
    legacy = ProtocolConfig.from_dict({"tuning_scenario": "step", "robust": None})
    assert legacy.tuning_scenarios == ("step",) and legacy.robust is None


def test_a_job_is_never_evaluated_under_a_wind_it_was_tuned_on():
    from quadtune.errors import ConfigError
    from quadtune.jobs import normalize_config

    def seed(wind, **kw):
        return normalize_config("random", ["step"], 4, 1, 0, wind_seeds=wind, **kw)["eval_wind_seed"]

    assert seed([]) == 0 and seed([1, 2, 3]) == 0 and seed([0, 1, 3]) == 2 and seed([0], eval_wind_seed=7) == 7
    with pytest.raises(ConfigError, match="eval_wind_seed 1 is one of the tuning wind_seeds"):
        seed([1, 2], eval_wind_seed=1)


@pytest.mark.parametrize("key", ["wind_seeds", "eval_wind_seeds"])
@pytest.mark.parametrize(("seeds", "message"), [
    ([], "needs at least one wind seed"),
    ([8, 8], "lists a seed twice"),
    ([-1], "must be integers in [0, 4294967295]"),
    ([2.5], "must be integers in [0, 4294967295]"),
    ([2**32], "must be integers in [0, 4294967295]"),
])
def test_robust_wind_seed_lists_are_checked_alike(key, seeds, message):
    from quadtune.paper.config import RobustRow

    row = RobustRow.from_dict({key: seeds})
    assert row is not None
    assert f"robust.{key} {message}" in row.problems(("fpa",), eval_wind_seed=0)
    assert row.problems(("fpa",), eval_wind_seed=0) == [f"robust.{key} {message}"]


def test_protocol_jobs_tune_each_scenario_and_the_robust_row():
    from quadtune.paper import protocol_jobs

    config = ProtocolConfig.from_dict(TINY)
    jobs = protocol_jobs(config)
    assert [label for _, label in jobs] == [
        f"{a} {s} seed {seed}" for s in ("step", "circle") for a in ("fpa", "pso") for seed in (0, 1)
    ] + ["pso step+wind seed 0", "pso step+wind seed 1"] + [f"{a} step stable seed {seed}" for a in ("fpa", "pso")
                                                          for seed in (0, 1)]
    assert [cfg["require_stable"] for cfg, _ in jobs] == [False] * 10 + [True] * 4
    for cfg, label in jobs:
        assert cfg["eval_wind_seed"] == 0 and [s["type"] for s in cfg["eval_scenarios"]] == [
            "step", "circle", "lemniscate"]
        assert cfg["wind_seeds"] == ([1, 2] if "wind" in label else [])
    no_robust = config.with_overrides(robust=False)
    assert no_robust.robust is None and len(protocol_jobs(no_robust)) == 12


def _fake_outcomes(values: dict[str, list[float]], setup: str = "step", first_id: int = 1) -> list:
    """Job outcomes whose every metric of every flight equals the given per-seed value."""
    from quadtune.comparison import JobOutcome
    from quadtune.evaluation import METRIC_FIELDS

    out = []
    for alg, per_seed in values.items():
        for seed, v in enumerate(per_seed):
            rows = tuple({"scenario": s, "wind": w, "wind_seed": 0 if w else None, "diverged": False,
                          **{m: v for m in METRIC_FIELDS}} for s in ("step", "circle") for w in (False, True))
            out.append(JobOutcome(job_id=first_id + len(out), algorithm=alg, tuning_scenario=setup, seed=seed,
                                  cost=v if v is not None else 1e6, gains=(float(seed),) * 18, evaluations=rows))
    return out


def test_comparison_and_tables_on_hand_made_outcomes():
    """Summaries, p-values, A, ratios and the direction note on numbers one can check by hand."""
    from quadtune.comparison import compare
    from quadtune.paper.tables import View, effect_table, table3, table4
    from quadtune.stats import ranksum_pvalue

    fpa, pso = [1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0]
    cmp = compare(_fake_outcomes({"fpa": fpa, "pso": pso}))
    cell = group(cmp, "pso", "circle", True)["metrics"]["itae"]
    assert (cell["mean"], cell["best"], cell["median"], cell["worst"]) == (6.5, 5.0, 6.5, 8.0)
    p = ranksum_pvalue(fpa, pso)
    assert p == pytest.approx(2 / 70)  # complete separation, 4 a side: the smallest possible p
    assert pvalue(cmp, "circle", False, "rmse", "fpa", "pso") == p
    assert {t: c["best_job"]["seed"] for t, c in cmp["cost"].items()} == {"fpa": 0, "pso": 0}
    v = View.of(cmp, ["fpa", "pso"], 4)
    row = next(r for r in table4(v, ["circle"], False, "step").rows if r[1].startswith("RMSE"))
    # lead (2), FPA: mean ± std, best, median, paper, ratio (median / paper), PSO: the same, then p and A
    assert row[2] == "2.5 ± 1.29" and row[3] == "1" and row[4] == "2.5" and row[5] == "0.14386"
    assert row[6] == f"{2.5 / 0.143865:.2f}×"
    assert row[-1] == f"{p:.3f} (FPA lower), A=1.00"
    t3 = table3(v, False)
    assert t3.rows[1][1] == "overshoot [%]" and t3.rows[1][5] == "2.3" and t3.rows[1][10] == "43"
    assert "no cell of this table can reach" not in t3.note  # 4 seeds a side can reach 0.029
    eff = effect_table(v).rows
    assert eff[0][:2] == ["step", "FPA vs PSO"] and eff[0][4] == "1.00 (large)"
    assert eff[0][5] == "-4; HL -4 [-7, -1] at 97.1 %"  # 4 a side: the whole range, at 1 - 2/70
    # Reversed roles: the cell names the other algorithm, and A flips.
    v2 = View.of(compare(_fake_outcomes({"fpa": pso, "pso": fpa})), ["fpa", "pso"], 4)
    row2 = next(r for r in table4(v2, ["circle"], False, "step").rows if r[1].startswith("RMSE"))
    assert row2[-1] == f"{p:.3f} (PSO lower), A=0.00"


def test_tuners_are_compared_within_their_tuning_setup_only():
    """fpa · circle is compared with pso · circle, never with fpa · step; k/n and the 3-seed note."""
    from quadtune.comparison import compare, pair_stats
    from quadtune.paper.tables import View, table4

    outcomes = (_fake_outcomes({"fpa": [1.0, 2.0, 3.0], "pso": [4.0, 5.0, 6.0]}, "step")
                + _fake_outcomes({"fpa": [7.0, 8.0, 9.0], "pso": [1.0, 2.0, None]}, "circle", first_id=100))
    cmp = compare(outcomes)
    assert cmp["tuners"] == ["fpa · circle", "fpa · step", "pso · circle", "pso · step"]
    assert cmp["tuning_setups"] == ["circle", "step"]
    assert {frozenset((e["a"], e["b"])) for e in cmp["pvalues"]} == {
        frozenset(("fpa · step", "pso · step")), frozenset(("fpa · circle", "pso · circle"))}
    st = pair_stats(cmp, "circle", False, "itae", "pso · circle", "fpa · circle")
    assert st["a"] == "pso · circle" and st["a_lower"] == 1.0 and st["n"] == [2, 3]  # None is no value
    assert st["median_diff"]["diff"] == pytest.approx(1.5 - 8.0)
    v = View.of(cmp, ["fpa", "pso"], 3)
    t = table4(v, ["circle"], False, "own")
    row = next(r for r in t.rows if r[1].startswith("ITAE"))
    assert row[2].startswith("8 ± 1") and row[7] == "1.5 ± 0.707 (n=2/3)"  # the cell says it averages 2 of 3
    assert "2/C(6, 3) = 0.100: no cell of this table can reach 0.05" in t.note


def test_a_disturbed_step_settles_only_with_the_hold_left_inside_the_band():
    from types import SimpleNamespace

    from quadtune.paper.robust import held_band, held_settling_time

    t = np.linspace(0.0, 10.0, 1001)
    y = np.where(t < 5.0, 0.0, 1.0 + 0.01 * np.sin(t))  # inside ±2 % of the 1-m step from t = 5 s
    late = np.where(t < 9.5, 0.0, 1.0)  # enters the band 0.5 s before the flight ends
    ref = np.ones((len(t), 3))

    def flight(x):
        return SimpleNamespace(diverged=False, t=t, position=np.stack([x, x, x], axis=1), reference=ref)

    assert held_settling_time(flight(y), 0, 0.02, 2.0) == pytest.approx(5.0)
    assert np.isnan(held_settling_time(flight(late), 0, 0.02, 2.0))  # settled by the textbook rule, not held
    assert held_settling_time(flight(late), 0, 0.02, 0.4) == pytest.approx(9.5)
    assert held_band(flight(y), 0, 2.0) == pytest.approx(0.01 * np.max(np.abs(np.sin(t[t >= 8.0]))))
    assert held_band(SimpleNamespace(diverged=True), 0, 2.0) == np.inf


def test_robust_table_flies_both_rows_under_the_unseen_winds():
    from quadtune.comparison import JobOutcome
    from quadtune.paper.config import RobustRow
    from quadtune.paper.robust import robust_wind_table
    from tests.conftest import STABLE_GAINS

    stiffer = STABLE_GAINS.copy()
    stiffer[[1, 4]] = 1.5  # more integral action on x and y
    outs = [JobOutcome(i, "pso", setup, seed, 1.0, tuple(g))
            for i, (setup, seed, g) in enumerate([("step", 0, STABLE_GAINS), ("step", 1, STABLE_GAINS),
                                                   ("step+wind", 0, stiffer), ("step+wind", 1, stiffer)])]
    row = RobustRow(wind_seeds=(1, 2), eval_wind_seeds=(0, 4), hold_s=2.0)
    t = robust_wind_table(outs, ["pso", "fpa"], row)  # FPA has no runs: no columns
    assert t is not None and t.header == ["flight", "quantity", "PSO tuned on step", "PSO tuned on step+wind"]
    cells = {(r[0], r[1]): r[2:] for r in t.rows}
    settled = cells[("under wind (seeds 0, 4)", "z settled in 2% (±2 cm), ≥ 2 s held: k/n, median time")]
    assert all(re.fullmatch(r"[0-4]/4(: [\d.]+ s)?", c) for c in settled), settled  # 2 seeds × 2 winds
    band = cells[("under wind (seeds 0, 4)", "y band held over the last 2 s [cm]: median (worst)")]
    floor = cells[("under wind (seeds 0, 4)", "y floor: ±cm the 0.7 rad/s sinusoid alone forces (linearised)")]
    assert all(float(b.split()[0]) >= float(f.split()[0]) for b, f in zip(band, floor, strict=True))
    assert any(r[0] == "no wind" for r in t.rows)
    assert "seeds [0, 4], which no tuning saw" in t.note and "at least 2 s" in t.note
    assert robust_wind_table(outs[:2], ["pso"], row) is None  # no robust row to compare


def test_report_only_robust_settings_keep_the_experiment():
    from quadtune.paper import _experiment_key

    base = ProtocolConfig.from_dict(TINY)
    other = ProtocolConfig.from_dict({**TINY, "robust": {**TINY["robust"], "eval_wind_seeds": [3, 9], "hold_s": 1}})
    assert _experiment_key(base) == _experiment_key(other)  # a store from before these settings still resumes
    assert other.to_dict()["robust"]["eval_wind_seeds"] == [3, 9]

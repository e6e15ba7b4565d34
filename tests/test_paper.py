"""The paper protocol end to end at a tiny budget: report folder, tables, the paper's numbers,
p-values, offline figures, results.json, CLI errors and determinism."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from quadtune.cli import main
from quadtune.comparison import group, pvalue
from quadtune.paper import ProtocolConfig, run_protocol
from quadtune.paper.tables import fmt
from quadtune.reference import PAPER_TABLE3, PAPER_TABLE4

TINY = {"name": "tiny", "algorithms": ["fpa", "pso"], "seeds": [0, 1], "population": 12, "iterations": 4}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "report"
    return run_protocol(ProtocolConfig.from_dict({**TINY, "workers": 1, "out": str(out)}))


def test_report_folder_has_tables_with_the_papers_numbers(report):
    md = (report / "report.md").read_text()
    for title in ("Table 3 analogue: step response (over 2 seeds)", "Table 3 analogue: step response under wind",
                  "Table 4 analogue: tracking metrics (over 2 seeds)", "Table 4 analogue: tracking metrics under wind",
                  "Differences from the paper", "Convergence", "## Configuration"):
        assert title in md, title
    # The paper's own values printed beside ours.
    assert f"| {fmt(PAPER_TABLE4['fpa']['lemniscate']['itae'])} |" in md
    assert f"| {fmt(PAPER_TABLE4['pso']['circle']['rmse'])} |" in md
    assert f"| {fmt(PAPER_TABLE3['pso']['x']['overshoot_pct'])} |" in md
    # Every Table 4 row ends in a p-value cell: a number (two seeds a side is enough for the exact test).
    rows = [line for line in md.splitlines() if line.startswith("| circle | RMSE")]
    assert len(rows) == 2  # without and with wind
    assert all(re.search(r"\| \d\.\d{3}( \((FPA|PSO) lower\))? \|$", r) for r in rows), rows
    assert "p (FPA vs PSO)" in md
    html_page = (report / "report.html").read_text()
    assert "<table>" in html_page and "Table 4 analogue" in html_page
    assert "0.1.0" in md  # code version recorded


def test_figures_are_offline(report):
    figs = sorted((report / "figures").glob("*.html"))
    names = {f.name for f in figs}
    for expected in ("fig3_step_3d.html", "fig3_step_xyz.html", "fig4_circle_3d.html", "fig5_lemniscate_xyz.html",
                     "fig6_wind_forces_circle.html", "fig7_circle_wind_3d.html", "fig8_wind_forces_lemniscate.html",
                     "fig9_lemniscate_wind_xyz.html", "convergence.html", "box_cost.html"):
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
    assert res["code_version"].startswith("0.1.0")
    assert len(res["runs"]) == 4
    run = res["runs"][0]
    assert len(run["gains"]) == 18 and len(run["best_history"]) == 4
    assert {(r["scenario"], r["wind"]) for r in run["evaluations"]} == {
        (s, w) for s in ("step", "circle", "lemniscate") for w in (False, True)}
    cmp = res["comparison"]
    g = group(cmp, "fpa", "circle", False)
    cell = g["metrics"]["rmse"]
    vals = [v["value"] for v in cell["values"]]
    assert cell["n"] == 2 and len(vals) == 2 and cell["best"] == min(vals)
    assert g["paper"]["rmse"] == PAPER_TABLE4["fpa"]["circle"]["rmse"]
    assert pvalue(cmp, "circle", True, "rmse", "fpa", "pso") is not None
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
        assert total == 4 and {j.status for j in jobs} == {"succeeded"}
        assert compare_jobs(s, [j.id for j in jobs]) == res["comparison"]
    engine.dispose()
    tables = [line for line in (report / "report.md").read_text().splitlines() if line.startswith("|")]
    again = run_protocol(ProtocolConfig.from_dict({**TINY, "workers": 1, "out": str(report)}))
    assert [line for line in (again / "report.md").read_text().splitlines() if line.startswith("|")] == tables
    engine, factory = open_store(f"sqlite:///{report / STORE_NAME}")
    with factory.begin() as s:
        assert repo.list_jobs(s)[1] == 4 and len(repo.list_experiments(s)) == 1
    engine.dispose()


def test_same_config_and_seed_give_the_same_numbers_in_a_pool(report, tmp_path):
    """Determinism, and the process pool reproduces the in-process run exactly."""
    again = run_protocol(ProtocolConfig.from_dict({**TINY, "seeds": [1], "workers": 2, "out": str(tmp_path / "r")}))
    first = {(r["algorithm"], r["seed"]): r for r in json.loads((report / "results.json").read_text())["runs"]}
    for r in json.loads((again / "results.json").read_text())["runs"]:
        ref = first[(r["algorithm"], r["seed"])]
        assert r["gains"] == ref["gains"] and r["best_history"] == ref["best_history"]
        assert r["evaluations"] == ref["evaluations"]


@pytest.mark.parametrize("argv, needle", [
    (["paper", "--algorithms", "fpa,nope"], "unknown algorithm 'nope'"),
    (["paper", "--seeds", "0,0"], "a seed is listed twice"),
    (["paper", "--seeds=-1,2"], "non-negative"),
    (["paper", "--config", "/nonexistent/protocol.json"], "cannot read protocol file"),
    (["paper", "--population", "2"], "population must be at least 4"),
])
def test_cli_bad_values_exit_2_with_one_line(argv, needle, capsys):
    assert main(argv) == 2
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


def test_cli_process_exits_2():
    proc = subprocess.run([sys.executable, "-m", "quadtune", "paper", "--iterations", "0"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "iterations" in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "quadtune", "paper", "--algorithms", "ga"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr.strip().startswith("quadtune: error: unknown algorithm 'ga'")


def test_experiment_files_load():
    from quadtune.paper import EXPERIMENTS_DIR

    full = ProtocolConfig.load(EXPERIMENTS_DIR / "paper.json")
    assert (full.population, full.iterations, len(full.seeds), full.algorithms) == (200, 300, 10, ("fpa", "pso"))
    quick = ProtocolConfig.load(EXPERIMENTS_DIR / "paper-quick.json")
    assert quick.population * quick.iterations * len(quick.seeds) < full.population * full.iterations * 10


def _fake_outcomes(values: dict[str, list[float]]) -> list:
    """Job outcomes whose every metric of every flight equals the given per-seed value."""
    from quadtune.comparison import JobOutcome
    from quadtune.evaluation import METRIC_FIELDS

    out = []
    for alg, per_seed in values.items():
        for seed, v in enumerate(per_seed):
            rows = tuple({"scenario": s, "wind": w, "wind_seed": 0 if w else None, "diverged": False,
                          **{m: v for m in METRIC_FIELDS}} for s in ("step", "circle") for w in (False, True))
            out.append(JobOutcome(job_id=len(out) + 1, algorithm=alg, tuning_scenario="step", seed=seed, cost=v,
                                  gains=(float(seed),) * 18, evaluations=rows, best_history=(v + 1, v),
                                  mean_history=(v + 2, v + 1)))
    return out


def test_comparison_and_tables_on_hand_made_outcomes():
    """Summaries, p-values and the direction note on numbers one can check by hand."""
    from quadtune.comparison import compare
    from quadtune.paper.tables import View, cost_table, table3, table4
    from quadtune.stats import ranksum_pvalue

    fpa, pso = [1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0]
    cmp = compare(_fake_outcomes({"fpa": fpa, "pso": pso}))
    cell = group(cmp, "pso", "circle", True)["metrics"]["itae"]
    assert (cell["mean"], cell["best"], cell["median"], cell["worst"]) == (6.5, 5.0, 6.5, 8.0)
    p = ranksum_pvalue(fpa, pso)
    assert p is not None and p < 0.05
    assert pvalue(cmp, "circle", False, "rmse", "fpa", "pso") == p
    assert {t: c["best_job"]["seed"] for t, c in cmp["cost"].items()} == {"fpa": 0, "pso": 0}
    v = View.of(cmp, ["fpa", "pso"], 4)
    row = next(r for r in table4(v, ["circle"], False).rows if r[1].startswith("RMSE"))
    assert row[2] == "2.5 ± 1.29" and row[3] == "1" and row[4] == "2.5" and row[5] == "0.14386"
    assert row[-1] == f"{p:.3f} (FPA lower)"
    t3 = table3(v, False)
    assert t3.rows[1][1] == "overshoot [%]" and t3.rows[1][5] == "2.3" and t3.rows[1][9] == "43"
    assert "(FPA lower)" in cost_table(v).note
    # Reversed roles: the note names the other algorithm.
    v2 = View.of(compare(_fake_outcomes({"fpa": pso, "pso": fpa})), ["fpa", "pso"], 4)
    assert "(PSO lower)" in cost_table(v2).note

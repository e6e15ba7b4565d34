"""Write the report folder: report.md, report.html, results.json, plotly figures (Figures 3–9's
analogues, convergence, box plots) and the one local copy of plotly.js they share."""

from __future__ import annotations

import html
import json
import platform
import re
from dataclasses import asdict
from pathlib import Path

from quadtune import figures
from quadtune.comparison import JobOutcome, values
from quadtune.evaluation import evaluate_gains
from quadtune.paper import tables as T
from quadtune.paper.analysis import analysis_tables
from quadtune.paper.robust import robust_wind_table
from quadtune.paper.tables import Table, View
from quadtune.paper.transfer import transfer_table
from quadtune.scenarios import get_scenario

# The paper's figure numbers for its scenarios (without wind: 3, 4, 5; wind forces: 6, 8; with wind: 7, 9).
PAPER_FIGURES = {("step", False): 3, ("circle", False): 4, ("lemniscate", False): 5,
                 ("circle", True): 7, ("lemniscate", True): 9}
PAPER_WIND_FIGURES = {"circle": 6, "lemniscate": 8}

def scenario_durations_text() -> str:
    """"step 10 s, circle 30 s, lemniscate 30 s": each paper scenario's own ``default_duration``."""
    from quadtune.scenarios import PAPER_SCENARIOS, get_scenario

    return ", ".join(f"{name} {get_scenario(name).default_duration:g} s" for name in PAPER_SCENARIOS)


DIFFERENCES = """\
- **Roll reference (eq. 4).** The paper prints φ_d = (U_y cos ψ − U_x sin ψ)/g, which makes y unstable under
  eq. 1; we use the standard inversion φ_d = (U_x sin ψ − U_y cos ψ)/g, θ_d = (U_x cos ψ + U_y sin ψ)/g.
- **FPA direction (eq. 8).** The paper writes L·(x − g*), which moves away from the best; we use Yang's canonical
  x + γ·L ⊙ (g* − x) with a Mantegna Lévy step (λ = 1.5) and an explicit step scale γ (default from
  `experiments/gamma_sweep.py`).
- **Objective (eq. 6).** α is taken outside the integral: J = Σ ∫ t·|e_i| dt + α·Σ OS_i with the overshoot OS_i in
  metres, added once (α = {alpha} per metre).
- **Thrust.** "U_z directly regulates the altitude" is read as gravity feed-forward with tilt compensation.
- **PID details.** Zero-order hold of the controller over each RK4 step, derivative on measurement with
  reference-rate feed-forward, integral accumulated per step.
- **PSO.** Inertia-weight, synchronous, velocity clamped to 0.2·(ub − lb), positions clipped (no periodic wrap).
- **Durations** (not stated in the paper): {durations}.
- **Settling time and overshoot** (not defined in the paper): initial value subtracted, 2 % band, from t = 0.
- **Tuning per scenario.** Eq. 6 is integrated "over the duration of the tested trajectory", so each scenario is
  tuned on itself (reading A of Table 4); the step-tuned gains flown everywhere are kept as reading B ("one
  controller for all scenarios").
- **CMA-ES** (pycma, population = the protocol's, σ0 = 0.3 of each gain's range) is added as the strong baseline;
  the paper has FPA and PSO only, so its columns have no paper number.
- **Statistics.** The paper reports one run per algorithm; we report mean ± std, best and median over seeds, the
  two-sided exact Wilcoxon rank-sum p-value with the Vargha–Delaney A beside it, and, for J, the median difference
  with a seeded bootstrap interval. Algorithms are compared only within one tuning set-up. "Best" is the minimum
  over seeds of each figure separately.
- **Wind.** One wind realisation (seed {wind_seed}) for every "with wind" flight of Tables 3 and 4, eq. 18–20 with the
  signed drag F = ½ρC_dA·V|V| (docs/engine.md). The robust row is tuned under other wind seeds only, and its table
  flies it and the step-tuned gains under several further seeds none of them was tuned on.
- **Settling under wind** (the robust table): a disturbed step counts as settled into a band only with the last
  seconds of the flight held inside it, and the band it holds is reported in centimetres. Under this wind no gain
  vector within Table 2's bounds holds y inside the 2 % band (±1 cm): the 0.7 rad/s sinusoid of eq. 18 alone forces
  ±0.86 cm at best on the linearised loop, before any turbulence (`experiments/wind_floor.py --linear`; docs/paper.md,
  "Robust row").
"""


READING_TEXT = """\
The paper says of eq. 6 that "the integration is performed over the fixed time interval T, corresponding to the
duration of the tested trajectory": each trajectory's controller is tuned on that trajectory. **Reading A** (gains
tuned on the trajectory they fly) is the one that matches the paper's text; **reading B** (the step-tuned gains
flown on every trajectory, "one controller for all scenarios") is kept, clearly labelled, as the second reading.
Table 3 comes from the step-tuned gains in both readings. The readings table below gives each row's ratio to the
paper's number.
"""


def _flights(v: View, setup_of, scenario: str, wind: bool, wind_seed: int) -> dict:
    """Best-seed flights of each algorithm on one scenario, with the gains its reading A flies
    there (tuned on that scenario, else on the step), flown again from the stored gains, by label."""
    out = {}
    setup = setup_of(scenario)
    for a in v.algorithms:
        t = v.tuner(a, setup)
        if t is None:
            continue
        best = v.cmp["cost"][t]["best_job"]
        ev = evaluate_gains(best["gains"], [scenario], [wind_seed if wind else None])[0]
        out[f"{a.upper()} tuned on {setup} (seed {best['seed']})"] = ev.result
    return out


def scenario_names(config) -> list[str]:
    return [get_scenario(s).name for s in config.scenarios]


def robust_setup(config) -> str | None:
    return None if config.robust is None else config.robust.setup


def write_figures(folder: Path, v: View, config) -> list[tuple[str, str]]:
    """Every figure file, as (caption, relative path), in report order."""
    fig_dir = folder / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    made: list[tuple[str, str]] = []
    wind_seed = config.wind_seed
    setups = v.setups

    def setup_of(scen: str) -> str:
        own = T.reading_setup("own", scen)
        return own if own in setups else "step"

    def save(fig, name: str, caption: str) -> None:
        figures.write_figure(fig, fig_dir / name)
        made.append((caption, f"figures/{name}"))

    for setup in setups:
        tuners = {a: v.tuner(a, setup) for a in v.algorithms}
        tuners = {a: t for a, t in tuners.items() if t is not None}
        tag = re.sub(r"[^A-Za-z0-9_.-]+", "_", setup.replace("+", "_"))  # "step · require_stable true" → a plain name
        curves = {a.upper(): [c["best_cost"] for c in v.cmp["convergence"][t]] for a, t in tuners.items()}
        save(figures.convergence(curves, f"Convergence of the best J (eq. 6), tuned on {setup}"),
             f"convergence_{tag}.html", f"Convergence on {setup}: best J per iteration, median and mean over seeds "
             "with the min–max band")
        save(figures.box_over_seeds({a.upper(): values(v.cmp["cost"][t]) for a, t in tuners.items()},
                                    f"Tuned J over seeds, tuned on {setup}", "J (eq. 6)"), f"box_cost_{tag}.html",
             f"Tuned J over seeds on {setup} (box plot)")
    for k, f in enumerate(v.cmp.get("friedman", [])):
        over = ", ".join(f["problems"])
        save(figures.cd_diagram(f["mean_ranks"], f["cd"], f["cliques"],
                                f"Mean ranks of the tuned J over {over} (Friedman p = {f['p']:.3g})"),
             f"cd_diagram_{k}.html", f"Critical-difference diagram over {', '.join(f['problems'])} "
             f"(Nemenyi CD {f['cd']:.3g}; bars join algorithms not told apart)")
    for a in v.cmp.get("anytime", []):
        curves_ecdf = {name: (s["ecdf"]["evaluations"], s["ecdf"]["fraction"]) for name, s in a["setups"].items()}
        if curves_ecdf:
            tag = re.sub(r"[^A-Za-z0-9]+", "_", a["problem"]).strip("_")
            save(figures.ecdf(curves_ecdf, f"Fixed-target ECDF on {a['problem']} (J_best·(1 + 10^-k), k = 1…4)"),
                 f"ecdf_{tag}.html", f"Fixed-target ECDF on {a['problem']}: fraction of (seed, target) pairs "
                 "reached by evaluations")
    scenarios = scenario_names(config)
    for scen in scenarios:
        if get_scenario(scen).kind == "step":
            continue
        vals = {}
        for setup in dict.fromkeys((setup_of(scen), "step")):
            for a in v.algorithms:
                s = v.summary(a, setup, scen, False, "itae")
                if s is not None:
                    vals[f"{a.upper()} tuned on {setup}"] = values(s)
        save(figures.box_over_seeds(vals, f"ITAE on {scen} over seeds, both readings", "ITAE [m s²]"),
             f"box_itae_{scen}.html", f"ITAE on {scen} over seeds, reading A and reading B (box plot)")
    for wind in (False, True):
        for scen in scenarios:
            flights = _flights(v, setup_of, scen, wind, wind_seed)
            if not flights:
                continue
            num = PAPER_FIGURES.get((scen, wind))
            label = f"Figure {num} analogue: " if num else ""
            w = " under wind" if wind else ""
            tag = f"{scen}{'_wind' if wind else ''}"
            if wind and scen in PAPER_WIND_FIGURES:
                first = next(iter(flights.values()))
                n = PAPER_WIND_FIGURES[scen]
                save(figures.wind_forces(first, f"Wind forces during {scen} tracking (seed {wind_seed})"),
                     f"fig{n}_wind_forces_{scen}.html", f"Figure {n} analogue: wind forces on {scen} (eq. 18–20)")
            prefix = f"fig{num}_" if num else ""
            save(figures.trajectory_3d(flights, f"{scen}{w}: 3-D motion"), f"{prefix}{tag}_3d.html",
                 f"{label}{scen}{w}, 3-D motion (best seeds, gains tuned on {setup_of(scen)})")
            save(figures.positions_vs_time(flights, f"{scen}{w}: x, y, z against time"), f"{prefix}{tag}_xyz.html",
                 f"{label}{scen}{w}, x, y, z against time (best seeds, gains tuned on {setup_of(scen)})")
    return made


BEYOND_TEXT = (
    "The paper claims FPA's gains are the more robust. Two checks it does not make: the margins of the "
    "linearised closed loop at hover (docs/engine.md, \"Stability at hover\"), and each algorithm's best "
    "step-tuned gains flown on perturbed vehicles under wind (docs/engine.md, \"Monte Carlo robustness\"). "
    "And one the paper cannot make: every tuned vector flown in an independent simulator, RotorPy, with "
    "motors, speed limits and rotor drag (docs/engine.md, \"Cross-checking in RotorPy\"). "
    "And, beside the reproduction, the same scenarios tuned with stability-aware tuning (set-ups "
    "\"· require_stable true\": candidates unstable at hover are rejected; docs/engine.md, "
    "\"Stability-aware tuning\")."
)


def tables_for(v: View, config, outcomes: list[JobOutcome] | None = None) -> list[Table]:
    scenarios = scenario_names(config)
    tracking = [s for s in scenarios if get_scenario(s).kind != "step"]
    steps = [s for s in scenarios if get_scenario(s).kind == "step"]
    setups = v.setups
    out = [T.cost_table(v), T.effect_table(v)]
    out += [t for t in (T.kruskal_table(v), T.friedman_table(v)) if t is not None]
    if "step" in setups:
        for s in steps:
            out += [T.table3(v, False, s), T.table3(v, True, s)]
    own = [s for s in tracking if s in setups]
    if own:
        out += [T.table4(v, own, False, "own"), T.table4(v, own, True, "own")]
    if tracking and "step" in setups:
        out += [T.table4(v, tracking, False, "step"), T.table4(v, tracking, True, "step")]
    if own and "step" in setups:
        out.append(T.readings_table(v, own))
    rs = robust_setup(config)
    if rs is not None and rs in setups and "step" in setups and outcomes:
        robust = robust_wind_table(outcomes, list(config.robust_algorithms()), config.robust)
        if robust is not None:
            out.append(robust)
    out += [T.convergence_table(v)]
    out += [t for t in (T.anytime_table(v),) if t is not None]
    out += [T.gains_table(v)]
    return out


def _header_lines(meta: dict) -> list[str]:
    c = meta["config"]
    return [
        f"- code version: `{meta['code_version']}`",
        f"- algorithms: {', '.join(c['algorithms'])}; seeds: {c['seeds']}; population {c['population']} × "
        f"{c['iterations']} iterations; each tuned separately on {', '.join(c['tuning_scenarios'])} "
        f"(eq. 6, α = {c['alpha']})",
        "- robust row: " + ("none" if not c["robust"] else
                            f"{', '.join(c['robust']['algorithms'] or c['algorithms'])} tuned on "
                            f"{c['robust']['scenario']} under wind seeds {c['robust']['wind_seeds']}, compared "
                            f"with the step-tuned gains under the unseen wind seeds {c['robust']['eval_wind_seeds']} "
                            f"(settled: ≥ {c['robust']['hold_s']:g} s held inside the band)"),
        f"- evaluated on {', '.join(c['scenarios'])}, without wind and with wind seed {c['wind_seed']}",
        f"- wall time: {meta['wall_s']:.1f} s on {meta['machine']['cpus']} CPU(s), {meta['workers']} "
        f"{'Dask worker(s)' if meta.get('executor') == 'dask' else 'worker process(es)'}; "
        f"sum of per-job tuning times {meta['run_wall_sum_s']:.1f} s",
    ]


def write_documents(folder: Path, outcomes: list[JobOutcome], v: View, config, meta: dict,
                    made: list[tuple[str, str]]) -> None:
    """report.md, report.html and results.json, once the figures (``made``) are written.

    results.json holds every job's outcome (``runs``) and the comparison the tables were drawn from."""
    folder.mkdir(parents=True, exist_ok=True)
    tables = tables_for(v, config, outcomes)
    beyond = analysis_tables(outcomes, list(config.algorithms), config.analysis_samples)
    if config.transfer_duration != 0:  # 0: no RotorPy flights
        beyond.append(transfer_table(outcomes, list(config.algorithms), config.transfer_duration))
    diffs = DIFFERENCES.format(alpha=config.alpha, wind_seed=config.wind_seed, durations=scenario_durations_text())
    config_json = json.dumps(meta["config"], indent=2)

    md = [f"# Paper protocol report: {config.name}", "", *_header_lines(meta), "",
          "Our numbers beside the paper's (its Tables 3 and 4 report a single run per algorithm).", "",
          "## Which reading of the paper", "", READING_TEXT]
    md += [t.markdown() for t in tables]
    if beyond:
        md += ["## Beyond the paper: stability margins, Monte Carlo robustness, transfer to RotorPy", "",
               BEYOND_TEXT, ""]
        md += [t.markdown() for t in beyond]
    md += ["## Figures", ""] + [f"- [{cap}]({path})" for cap, path in made] + [""]
    md += ["## Differences from the paper", "", diffs, "## Configuration", "", "```json", config_json, "```", ""]
    (folder / "report.md").write_text("\n".join(md))

    style = ("body{font-family:sans-serif;max-width:1300px;margin:auto;padding:1em}"
             "table{border-collapse:collapse;margin:.5em 0;font-size:13px}"
             "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
             "iframe{width:100%;height:560px;border:1px solid #ddd}.note{font-size:12px;color:#555}")
    body = [f"<h1>Paper protocol report: {html.escape(config.name)}</h1><ul>"]
    body += [f"<li>{html.escape(line[2:])}</li>" for line in _header_lines(meta)] + ["</ul>"]
    body += ["<h2>Which reading of the paper</h2><p>" + html.escape(READING_TEXT.replace("**", "")) + "</p>"]
    body += [t.html() for t in tables]
    if beyond:
        body += ["<h2>Beyond the paper: stability margins, Monte Carlo robustness, transfer to RotorPy</h2><p>"
                 + html.escape(BEYOND_TEXT) + "</p>"]
        body += [t.html() for t in beyond]
    body += ["<h2>Figures</h2>"]
    body += [f"<h4>{html.escape(cap)}</h4><iframe src='{path}' loading='lazy'></iframe>" for cap, path in made]
    body += ["<h2>Differences from the paper</h2><pre style='white-space:pre-wrap'>" + html.escape(diffs) + "</pre>",
             "<h2>Configuration</h2><pre>" + html.escape(config_json) + "</pre>"]
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>quadtune paper report</title>"
            f"<style>{style}</style></head><body>{''.join(body)}</body></html>")
    (folder / "report.html").write_text(page)

    runs = [_run_record(o) for o in outcomes]
    results = {**meta, "runs": runs, "comparison": v.cmp, "figures": [{"caption": c, "path": p} for c, p in made]}
    (folder / "results.json").write_text(json.dumps(results, indent=1, allow_nan=False))


def _run_record(o: JobOutcome) -> dict:
    """One run in results.json: the outcome, its job config with the tuning objective under
    ``config.objective`` (scenarios as specs, wind seeds, α, stability-aware or not) and each flight's metrics in
    ``evaluations_rows``."""
    run = {**asdict(o), "gains": list(o.gains), "best_history": list(o.best_history),
           "mean_history": list(o.mean_history), "tuning_setup": o.tuning_scenario}
    run.pop("extra", None)
    run.pop("evaluations", None)
    cfg = dict(o.extra.get("config") or {})
    if cfg:
        cfg["objective"] = {"scenarios": cfg.get("scenarios"), "wind_seeds": cfg.get("wind_seeds"),
                            "alpha": cfg.get("alpha"), "duration": cfg.get("duration"),
                            "require_stable": bool(cfg.get("require_stable", False))}
    run["config"] = cfg
    run["evaluations_rows"] = list(o.evaluations)
    return run


def machine() -> dict:
    import os

    return {"cpus": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform()}

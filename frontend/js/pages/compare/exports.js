/**
 * Compare page panel: downloads that are data, not the page's text. Each CSV is built from the
 * /api/compare answer (docs/api.md "Comparison"), one row per observation, numbers in numeric
 * columns (n, mean, std, median, best, worst, p, A, …; wind as 0/1, lists space-joined), never a
 * display string such as "65.85 ± 17.08"; the file name says what it holds. The JSON is the whole
 * answer, lists kept as lists.
 */

import { download, h, toast } from "../../dom.js";
import { toCsv } from "../../format.js";

const SUMMARY = ["n", "mean", "std", "median", "best", "worst"];
const PAIR = ["n_a", "n_b", "p", "min_p", "a_lower", "magnitude", "median_diff", "hl", "hl_low", "hl_high", "hl_confidence"];

const bit = (w) => (w === null || w === undefined ? "" : w ? 1 : 0);
const summary = (s) => Object.fromEntries(SUMMARY.map((k) => [k, s?.[k] ?? ""]));
const pair = (p) => ({ n_a: p.n[0], n_b: p.n[1], p: p.p ?? "", min_p: p.min_p ?? "", a_lower: p.a_lower ?? "", magnitude: p.magnitude,
  median_diff: p.median_diff?.diff ?? "", hl: p.median_diff?.hl ?? "", hl_low: p.median_diff?.low ?? "", hl_high: p.median_diff?.high ?? "",
  hl_confidence: p.median_diff?.confidence ?? "" });

/** name → [columns, rows] of every data set the comparison holds. */
export function comparisonTables(cmp) {
  const info = cmp.tuner_info || {};
  const problem = (t) => info[t]?.tuning_setup ?? "";
  const dropped = (t) => (cmp.duplicates || []).filter((d) => d.setup === t).flatMap((d) => d.dropped);
  const out = {};
  out["setups"] = [["setup", "setup_key", "problem", "problem_key", "algorithm", "population", "iterations", "budget", "n_seeds", "seeds", "job_ids", "repeats_left_out"],
    (cmp.tuners || []).map((t) => ({ setup: t, setup_key: info[t]?.setup_key, problem: problem(t), problem_key: info[t]?.problem_key,
      algorithm: info[t]?.algorithm, population: info[t]?.population, iterations: info[t]?.iterations, budget: info[t]?.budget,
      n_seeds: (info[t]?.seeds || []).length, seeds: (info[t]?.seeds || []).join(" "), job_ids: (info[t]?.job_ids || []).join(" "), repeats_left_out: dropped(t).join(" ") }))];
  out["final-cost-summary"] = [["setup", "problem", "algorithm", "budget", ...SUMMARY, "best_job_id", "best_seed"],
    (cmp.tuners || []).filter((t) => cmp.cost?.[t]).map((t) => ({ setup: t, problem: problem(t), algorithm: info[t]?.algorithm, budget: info[t]?.budget,
      ...summary(cmp.cost[t]), best_job_id: cmp.cost[t].best_job?.job_id, best_seed: cmp.cost[t].best_job?.seed }))];
  out["metric-summaries"] = [["setup", "problem", "scenario", "wind", "metric", ...SUMMARY, "diverged", "paper"],
    (cmp.groups || []).flatMap((g) => Object.entries(g.metrics || {}).map(([m, s]) => ({ setup: g.tuner, problem: g.tuning_scenario, scenario: g.scenario,
      wind: bit(g.wind), metric: m, ...summary(s), diverged: g.diverged, paper: g.paper?.[m] ?? "" })))];
  out["pairwise-tests"] = [["measure", "scenario", "wind", "a", "b", ...PAIR],
    [...(cmp.cost_pvalues || []).map((p) => ({ measure: "cost", scenario: "", wind: "", a: p.a, b: p.b, ...pair(p) })),
      ...(cmp.pvalues || []).map((p) => ({ measure: p.metric, scenario: p.scenario, wind: bit(p.wind), a: p.a, b: p.b, ...pair(p) }))]];
  out["kruskal-dunn"] = [["problem", "budget", "measure", "scenario", "wind", "test", "a", "b", "statistic", "df", "p", "p_holm"],
    (cmp.kruskal || []).flatMap((k) => {
      const lead = { problem: k.problem, budget: k.budget, measure: k.metric, scenario: k.scenario ?? "", wind: bit(k.wind) };
      return [{ ...lead, test: "kruskal-wallis", a: "", b: "", statistic: k.h, df: k.df, p: k.p, p_holm: "" },
        ...k.dunn.map((d) => ({ ...lead, test: "dunn", a: d.a, b: d.b, statistic: d.z, df: "", p: d.p, p_holm: d.p_holm }))];
    })];
  out["friedman-ranks"] = [["budget", "problems", "tuner", "mean_rank", "cd", "alpha", "chi2", "df", "p", "n_blocks", "k"],
    (cmp.friedman || []).flatMap((f) => f.tuners.map((t) => ({ budget: f.budget, problems: f.problems.join(" "), tuner: t, mean_rank: f.mean_ranks[t],
      cd: f.cd, alpha: f.alpha, chi2: f.chi2, df: f.df, p: f.p, n_blocks: f.n_blocks, k: f.k })))];
  out["anytime-ert"] = [["problem", "setup", "target_k", "target", "j_best", "runs", "successes", "ert", "ecdf_final"],
    (cmp.anytime || []).flatMap((a) => Object.entries(a.setups || {}).flatMap(([t, s]) => a.targets.map((target, k) => ({
      problem: a.problem, setup: t, target_k: a.target_exponents[k], target, j_best: a.j_best, runs: s.runs, successes: s.successes[k],
      ert: s.ert[k] ?? "", ecdf_final: s.ecdf.fraction.length ? s.ecdf.fraction[s.ecdf.fraction.length - 1] : "" }))))];
  out["anytime-curves"] = [["problem", "setup", "evaluations", "median", "q25", "q75"],
    (cmp.anytime || []).flatMap((a) => Object.entries(a.setups || {}).flatMap(([t, s]) => s.evaluations.map((e, i) => ({
      problem: a.problem, setup: t, evaluations: e, median: s.median[i] ?? "", q25: s.q25[i] ?? "", q75: s.q75[i] ?? "" }))))];
  return out;
}

export function exportPanel(ctx) {
  const base = ctx.experiment ? `experiment-${ctx.experiment.id}` : `jobs-${ctx.cmp.job_ids.join("-")}`.slice(0, 80);
  const tables = comparisonTables(ctx.cmp);
  const buttons = Object.entries(tables).map(([name, [columns, rows]]) => {
    const file = `compare-${base}-${name}.csv`;
    return h("button", { type: "button", class: "small", dataset: { table: name }, disabled: !rows.length,
      title: `${rows.length} row(s)`, onclick: () => { download(file, toCsv(columns, rows), "text/csv"); toast(file); } }, `${name}.csv`);
  });
  return {
    el: h("section", { class: "card", id: "cmp-downloads", "aria-labelledby": "h-downloads" },
      h("h2", { id: "h-downloads" }, "Downloads"),
      h("div", { class: "row" },
        h("button", { type: "button", id: "export-comparison-json", onclick: () => download(`compare-${base}.json`, JSON.stringify(ctx.cmp, null, 2), "application/json") },
          "The comparison (JSON)"), buttons),
      h("p", { class: "hint" }, "CSV: one row per observation, numbers in their own columns (wind 0/1, lists space-joined); the JSON is the whole /api/compare answer.")),
  };
}

/**
 * Compare page panels: the final-cost table and the paper-style metric tables (Table 3: step,
 * settling time and overshoot per axis; Table 4: circle and lemniscate, RMSE, MAE, IAE, ITAE), with
 * mean ± standard deviation over seeds, the best marked ★, the paper's rows and rank-sum p-values.
 *
 * Tuners are grouped by tuning set-up (the API's `tuner_info[t].tuning_setup`): algorithms are
 * compared within one set-up (FPA vs PSO vs CMA-ES on circle-tuned gains), and the paper's numbers
 * sit beside the reading that matches the paper's text — on a trajectory, the gains tuned on that
 * trajectory (reading A); else the step-tuned ones (reading B, "one controller for all scenarios").
 */

import { h, labelCells } from "../../dom.js";
import { metricLabel, num, windLabel } from "../../format.js";

export const TABLE3 = ["settling_time_s_x", "settling_time_s_y", "settling_time_s_z", "overshoot_pct_x", "overshoot_pct_y", "overshoot_pct_z"];
export const TABLE4 = ["rmse", "mae", "iae", "itae", "control_effort"];

/** Final tuning cost J per tuner. */
export function costPanel(ctx) {
  return { el: costTable(ctx.cmp) };
}

/** Per wind condition: the step table (cf. Table 3) and the tracking table (cf. Table 4). */
export function metricTablesPanel(ctx) {
  const { cmp } = ctx;
  const winds = [...new Set(cmp.groups.map((g) => g.wind))].sort();
  const scenarios = [...new Set(cmp.groups.map((g) => g.scenario))];
  const stepScenarios = scenarios.filter((s) => s === "step");
  const trackScenarios = scenarios.filter((s) => s !== "step");
  const sections = [];
  for (const wind of winds) {
    sections.push(h("h2", {}, windLabel(wind) === "no wind" ? "Without wind" : "With wind"));
    if (stepScenarios.length) sections.push(metricTable(cmp, { scenarios: stepScenarios, metrics: TABLE3, wind, title: `Step response (cf. Table 3), ${windLabel(wind)}` }));
    if (trackScenarios.length) sections.push(metricTable(cmp, { scenarios: trackScenarios, metrics: TABLE4, wind, title: `Trajectory tracking (cf. Table 4), ${windLabel(wind)}` }));
  }
  return { el: sections };
}

/** mean ± std; "k/n" when only k of the group's n seeds have a value (never settled, or diverged). */
export function cellText(s, nTotal) {
  const partial = nTotal && s && s.n < nTotal ? ` (${s.n}/${nTotal})` : "";
  if (!s || s.mean === null || s.mean === undefined) return `—${partial}`;
  return (s.std === null || s.std === undefined || s.n < 2 ? `${num(s.mean)}` : `${num(s.mean)} ± ${num(s.std)}`) + partial;
}

/** The tuning set-up of a tuner (the algorithm's name alone when the API gives no tuner_info). */
export function setupOf(cmp, tuner) {
  return cmp.tuner_info?.[tuner]?.tuning_setup ?? cmp.groups.find((g) => g.tuner === tuner)?.tuning_scenario ?? "";
}

/** Set-ups in reading order: the step, the trajectories, then robust (under-wind) ones. */
export function orderedSetups(cmp) {
  const all = cmp.tuning_setups?.length ? cmp.tuning_setups : [...new Set(cmp.groups.map((g) => g.tuning_scenario))];
  const key = (s) => [s !== "step", s.endsWith("+wind"), s];
  return [...all].sort((a, b) => { const ka = key(a), kb = key(b); for (let i = 0; i < 3; i++) { if (ka[i] < kb[i]) return -1; if (ka[i] > kb[i]) return 1; } return 0; });
}

/** The set-up whose gains match the paper's reading on `scenario`: tuned on it, else the step. */
export function paperSetup(setups, scenario) {
  if (setups.includes(scenario)) return scenario;
  if (setups.includes("step")) return "step";
  return setups[0];
}

function setupLabel(setup, scenario, several) {
  if (!several) return `tuned on ${setup}`;
  if (setup === scenario && scenario !== "step") return `tuned on ${setup} (reading A: the paper's text)`;
  if (setup === "step" && scenario !== "step") return "tuned on step (reading B: one controller for all)";
  return `tuned on ${setup}`;
}

/** "p · A" of one pair entry: A = P(first tuner's value is lower). */
function pairText(p) {
  if (!p || (p.p == null && p.a_lower == null)) return "n/a";
  const pt = p.p == null ? "n/a" : `${num(p.p, 3)}${p.p < 0.05 ? " *" : ""}`;
  return p.a_lower == null ? pt : `${pt} · A=${num(p.a_lower, 2)}`;
}

function costTable(cmp) {
  const setups = orderedSetups(cmp);
  const several = setups.length > 1;
  const tuners = setups.flatMap((su) => cmp.tuners.filter((t) => setupOf(cmp, t) === su));
  // ★ among the set-ups compared with each other: one problem, one budget
  const classOf = (t) => `${setupOf(cmp, t)}|${cmp.tuner_info?.[t]?.budget ?? ""}`;
  const bestIn = {};
  for (const t of cmp.tuners) (bestIn[classOf(t)] ??= []).push(cmp.cost?.[t]?.mean ?? Infinity);
  for (const [k, means] of Object.entries(bestIn)) bestIn[k] = means.length > 1 ? Math.min(...means) : null;
  return h("section", { class: "card", "aria-labelledby": "h-cost" }, h("h2", { id: "h-cost" }, "Final tuning cost J (eq. 6)"),
    h("div", { class: "table-wrap" }, labelCells(h("table", { id: "cost-table" },
      h("thead", {}, h("tr", {}, [...(several ? ["tuned on"] : []), "tuner", "n", "mean ± std", "best", "median", "worst"].map((c, i) => h("th", { scope: "col", class: i > (several ? 1 : 0) ? "num" : "" }, c)))),
      h("tbody", {}, tuners.map((t) => {
        const s = cmp.cost?.[t] || {};
        const su = setupOf(cmp, t);
        const isBest = bestIn[classOf(t)] !== null && s.mean === bestIn[classOf(t)];
        return h("tr", { dataset: { tuner: t, setup: su } }, several ? h("th", { scope: "row", class: "setup" }, su) : null,
          h("th", { scope: "row" }, t), h("td", { class: "num" }, s.n ?? "—"),
          h("td", { class: `num${isBest ? " best" : ""}`, dataset: { metric: "cost", mean: s.mean ?? "" } }, cellText(s), isBest ? h("span", { class: "sr-only" }, " (best)") : ""),
          h("td", { class: "num" }, num(s.best)), h("td", { class: "num" }, num(s.median)), h("td", { class: "num" }, num(s.worst)));
      }))))),
    several ? h("p", { class: "hint" }, "J is what each run minimised: compare algorithms within one tuning set-up (★ marks the best mean among the set-ups compared: one problem, one budget).") : null);
}

/** A paper-style table: per scenario and tuning set-up, one row per tuner; the paper's rows beside
 * the set-up of the matching reading; p-values (with A) between tuners of the same set-up. */
function metricTable(cmp, { scenarios, metrics, wind, title }) {
  const showScenario = scenarios.length > 1 || scenarios[0] !== "step";
  const setups = orderedSetups(cmp);
  const several = setups.length > 1;
  const head = h("tr", {}, showScenario ? h("th", { scope: "col" }, "scenario") : null, several ? h("th", { scope: "col" }, "tuned on") : null,
    h("th", { scope: "col" }, "algorithm"), h("th", { scope: "col", class: "num" }, "n"), metrics.map((m) => h("th", { scope: "col", class: "num" }, metricLabel(m))));
  const rows = [];
  let minP = null;
  for (const scenario of scenarios) {
    const all = cmp.groups.filter((g) => g.scenario === scenario && g.wind === wind);
    if (!all.length) continue;
    const matching = paperSetup(setups, scenario);
    const blocks = setups.map((su) => {
      const groups = all.filter((g) => setupOf(cmp, g.tuner) === su);
      const paperAlgs = wind || su !== matching ? [] : [...new Set(groups.map((g) => g.algorithm))].filter((a) => {
        const g = groups.find((x) => x.algorithm === a);
        return g.paper && metrics.some((m) => g.paper[m] !== undefined);
      });
      const names = new Set(groups.map((g) => g.tuner));
      const pv = (cmp.pvalues || []).filter((p) => p.scenario === scenario && p.wind === wind && metrics.includes(p.metric) && names.has(p.a) && names.has(p.b));
      for (const p of pv) if (p.min_p != null) minP = minP === null ? p.min_p : Math.min(minP, p.min_p);
      const pairs = [...new Set(pv.map((p) => `${p.a}|${p.b}`))];
      return { su, groups, paperAlgs, pv, pairs, span: groups.length + paperAlgs.length + pairs.length };
    }).filter((b) => b.groups.length);
    const total = blocks.reduce((n, b) => n + b.span, 0);
    let first = true;
    for (const b of blocks) {
      let firstInBlock = true;
      const lead = () => {
        const cells = [first && showScenario ? h("th", { scope: "rowgroup", rowspan: total }, scenario) : null,
          firstInBlock && several ? h("th", { scope: "rowgroup", rowspan: b.span, class: "setup", dataset: { setup: b.su } }, setupLabel(b.su, scenario, several)) : null];
        first = false;
        firstInBlock = false;
        return cells;
      };
      // ★ among the set-ups compared with each other: this problem, one budget
      const budget = (g) => cmp.tuner_info?.[g.tuner]?.budget ?? "";
      const bestOf = (m, g) => {
        const rivals = b.groups.filter((x) => budget(x) === budget(g));
        const means = rivals.map((x) => x.metrics?.[m]?.mean).filter((v) => v !== null && v !== undefined);
        return rivals.length > 1 && means.length ? Math.min(...means) : null;
      };
      for (const g of b.groups) {
        const n = Math.max(0, ...metrics.map((m) => g.metrics?.[m]?.n ?? 0));
        const nSeeds = g.seeds?.length ?? n;
        rows.push(h("tr", { dataset: { tuner: g.tuner, scenario, wind: String(wind), setup: b.su } }, lead(),
          h("th", { scope: "row" }, g.tuner), h("td", { class: "num" }, nSeeds),
          metrics.map((m) => {
            const s = g.metrics?.[m];
            const isBest = bestOf(m, g) !== null && s && s.mean === bestOf(m, g);
            return h("td", { class: `num metric${isBest ? " best" : ""}`, dataset: { tuner: g.tuner, scenario, wind: String(wind), metric: m, mean: s?.mean ?? "", std: s?.std ?? "" },
              title: s ? `n=${s.n} · best ${num(s.best)} · median ${num(s.median)} · worst ${num(s.worst)}` : "" },
            cellText(s, nSeeds), isBest ? h("span", { class: "sr-only" }, " (best)") : "");
          })));
      }
      for (const alg of b.paperAlgs) {
        const paper = b.groups.find((g) => g.algorithm === alg).paper;
        rows.push(h("tr", { class: "paper", dataset: { paper: alg, scenario, setup: b.su } }, lead(),
          h("th", { scope: "row" }, `${alg.toUpperCase()} (paper)`), h("td", { class: "num" }, "—"),
          metrics.map((m) => h("td", { class: "num", dataset: { metric: m } }, paper[m] === undefined ? "—" : num(paper[m])))));
      }
      for (const pair of b.pairs) {
        const [a, c] = pair.split("|");
        rows.push(h("tr", { class: "pvalue", dataset: { pair, scenario, setup: b.su } }, lead(),
          h("th", { scope: "row" }, `rank-sum p · A (${a} vs ${c})`), h("td", { class: "num" }, "—"),
          metrics.map((m) => {
            const p = b.pv.find((x) => x.metric === m && `${x.a}|${x.b}` === pair);
            return h("td", { class: "num", dataset: { metric: m, p: p?.p ?? "", a: p?.a_lower ?? "" },
              title: p?.p == null ? "undefined: fewer than two seeds a side, or all values equal" : `median difference ${num(p.median_diff?.diff)} [${num(p.median_diff?.low)}, ${num(p.median_diff?.high)}]` },
            pairText(p));
          })));
      }
    }
  }
  const notes = ["Paper rows: the values the paper reports (no wind), beside the gains of the reading that matches its text. * p < 0.05. A = P(first tuner's value is lower); 0.5 = no effect."];
  if (minP !== null && minP >= 0.05) notes.push(`With so few seeds the smallest possible rank-sum p-value here is ${num(minP, 3)}: no cell can reach 0.05 — read A instead.`);
  if (several) notes.push("Algorithms are compared within one tuning set-up only.");
  return h("section", { class: "card" }, h("div", { class: "table-wrap" }, labelCells(h("table", { class: "compare-table", dataset: { wind: String(wind), kind: metrics === TABLE3 ? "step" : "tracking" } },
    h("caption", {}, title), h("thead", {}, head), h("tbody", {}, rows)))),
  notes.map((t) => h("p", { class: "hint" }, t)));
}

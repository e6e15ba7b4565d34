/**
 * Compare page panels: the final-cost table and the paper-style metric tables (Table 3: step,
 * settling time and overshoot per axis; Table 4: circle and lemniscate, RMSE, MAE, IAE, ITAE), with
 * mean ± standard deviation over seeds, the best marked ★, the paper's rows and rank-sum p-values.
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

export function cellText(s) {
  if (!s || s.mean === null || s.mean === undefined) return "—";
  return s.std === null || s.std === undefined || s.n < 2 ? `${num(s.mean)}` : `${num(s.mean)} ± ${num(s.std)}`;
}

function costTable(cmp) {
  const tuners = cmp.tuners;
  const best = Math.min(...tuners.map((t) => cmp.cost?.[t]?.mean ?? Infinity));
  return h("section", { class: "card", "aria-labelledby": "h-cost" }, h("h2", { id: "h-cost" }, "Final tuning cost J (eq. 6)"),
    h("div", { class: "table-wrap" }, labelCells(h("table", { id: "cost-table" },
      h("thead", {}, h("tr", {}, ["tuner", "n", "mean ± std", "best", "median", "worst"].map((c, i) => h("th", { scope: "col", class: i ? "num" : "" }, c)))),
      h("tbody", {}, tuners.map((t) => {
        const s = cmp.cost?.[t] || {};
        const isBest = tuners.length > 1 && s.mean === best;
        return h("tr", { dataset: { tuner: t } }, h("th", { scope: "row" }, t), h("td", { class: "num" }, s.n ?? "—"),
          h("td", { class: `num${isBest ? " best" : ""}`, dataset: { metric: "cost", mean: s.mean ?? "" } }, cellText(s), isBest ? h("span", { class: "sr-only" }, " (best)") : ""),
          h("td", { class: "num" }, num(s.best)), h("td", { class: "num" }, num(s.median)), h("td", { class: "num" }, num(s.worst)));
      }))))));
}

/** A paper-style table: per scenario, one row per tuner, then the paper's rows, then p-values. */
function metricTable(cmp, { scenarios, metrics, wind, title }) {
  const showScenario = scenarios.length > 1 || scenarios[0] !== "step";
  const head = h("tr", {}, showScenario ? h("th", { scope: "col" }, "scenario") : null, h("th", { scope: "col" }, "algorithm"),
    h("th", { scope: "col", class: "num" }, "n"), metrics.map((m) => h("th", { scope: "col", class: "num" }, metricLabel(m))));
  const rows = [];
  for (const scenario of scenarios) {
    const groups = cmp.groups.filter((g) => g.scenario === scenario && g.wind === wind);
    if (!groups.length) continue;
    const bestOf = Object.fromEntries(metrics.map((m) => {
      const means = groups.map((g) => g.metrics?.[m]?.mean).filter((v) => v !== null && v !== undefined);
      return [m, groups.length > 1 && means.length ? Math.min(...means) : null];
    }));
    const scenarioCell = (span) => (showScenario ? h("th", { scope: "rowgroup", rowspan: span }, scenario) : null);
    const paperAlgs = [...new Set(groups.map((g) => g.algorithm))].filter((a) => {
      const g = groups.find((x) => x.algorithm === a);
      return g.paper && metrics.some((m) => g.paper[m] !== undefined);
    });
    const pv = (cmp.pvalues || []).filter((p) => p.scenario === scenario && p.wind === wind && metrics.includes(p.metric));
    const pairs = [...new Set(pv.map((p) => `${p.a}|${p.b}`))];
    const span = groups.length + paperAlgs.length + pairs.length;
    groups.forEach((g, i) => {
      const n = Math.max(0, ...metrics.map((m) => g.metrics?.[m]?.n ?? 0));
      rows.push(h("tr", { dataset: { tuner: g.tuner, scenario, wind: String(wind) } },
        i === 0 ? scenarioCell(span) : null,
        h("th", { scope: "row" }, g.tuner), h("td", { class: "num" }, n),
        metrics.map((m) => {
          const s = g.metrics?.[m];
          const isBest = bestOf[m] !== null && s && s.mean === bestOf[m];
          return h("td", { class: `num metric${isBest ? " best" : ""}`, dataset: { tuner: g.tuner, scenario, wind: String(wind), metric: m, mean: s?.mean ?? "", std: s?.std ?? "" },
            title: s ? `n=${s.n} · best ${num(s.best)} · median ${num(s.median)} · worst ${num(s.worst)}` : "" },
          cellText(s), isBest ? h("span", { class: "sr-only" }, " (best)") : "");
        })));
    });
    for (const alg of paperAlgs) {
      const paper = groups.find((g) => g.algorithm === alg).paper;
      rows.push(h("tr", { class: "paper", dataset: { paper: alg, scenario } },
        h("th", { scope: "row" }, `${alg.toUpperCase()} (paper)`), h("td", { class: "num" }, "—"),
        metrics.map((m) => h("td", { class: "num", dataset: { metric: m } }, paper[m] === undefined ? "—" : num(paper[m])))));
    }
    for (const pair of pairs) {
      const [a, b] = pair.split("|");
      rows.push(h("tr", { class: "pvalue", dataset: { pair, scenario } },
        h("th", { scope: "row" }, `rank-sum p (${a} vs ${b})`), h("td", { class: "num" }, "—"),
        metrics.map((m) => {
          const p = pv.find((x) => x.metric === m && `${x.a}|${x.b}` === pair);
          return h("td", { class: "num", dataset: { metric: m }, title: p?.p == null ? "undefined: fewer than two seeds a side, or all values equal" : "" },
            p?.p == null ? "n/a" : `${num(p.p, 3)}${p.p < 0.05 ? " *" : ""}`);
        })));
    }
  }
  return h("section", { class: "card" }, h("div", { class: "table-wrap" }, labelCells(h("table", { class: "compare-table", dataset: { wind: String(wind), kind: metrics === TABLE3 ? "step" : "tracking" } },
    h("caption", {}, title), h("thead", {}, head), h("tbody", {}, rows)))),
  h("p", { class: "hint" }, "Paper rows: the values the paper reports (no wind). * p < 0.05."));
}

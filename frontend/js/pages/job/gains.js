/** Job page panel: the 18 best gains by axis and term, and the downloads (gains, metrics, convergence). */

import { download, fill, h } from "../../dom.js";
import { gain } from "../../format.js";

export const AXES = ["x", "y", "z", "phi", "theta", "psi"];
export const TERMS = ["kp", "ki", "kd"];

export function gainsPanel(ctx) {
  const el = h("section", { class: "card", id: "gains", "aria-labelledby": "h-gains" });

  function downloadGains() {
    const job = ctx.job;
    const byAxis = Object.fromEntries(AXES.map((axis, a) => [axis, Object.fromEntries(TERMS.map((t, k) => [t, job.gains[3 * a + k]]))]));
    const out = { job_id: job.id, algorithm: job.algorithm, seed: job.seed, scenario: job.scenario, best_cost: job.best_cost,
      code_version: job.code_version, gain_names: AXES.flatMap((axis) => TERMS.map((t) => `${t}_${axis}`)), gains: job.gains, by_axis: byAxis };
    download(`job-${job.id}-gains.json`, JSON.stringify(out, null, 2), "application/json");
  }

  function downloadMetrics() {
    const evaluations = ctx.evaluations;
    const cols = Object.keys(evaluations[0]);
    const cell = (v) => (v === null || v === undefined ? "" : /[",\n]/.test(String(v)) ? `"${String(v).replace(/"/g, '""')}"` : String(v));
    const lines = [["job_id", ...cols].join(","), ...evaluations.map((r) => [ctx.id, ...cols.map((c) => cell(r[c]))].join(","))];
    download(`job-${ctx.id}-metrics.csv`, `${lines.join("\n")}\n`, "text/csv");
  }

  function render() {
    const job = ctx.job;
    const g = job.gains;
    const table = h("table", { id: "gains-table" },
      h("caption", {}, g ? "Best gains found (search bounds on hover)" : "Gains: shown once the job has succeeded"),
      h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "axis"), TERMS.map((t) => h("th", { scope: "col", class: "num" }, t)))),
      h("tbody", {}, AXES.map((axis, a) => h("tr", { dataset: { axis } }, h("th", { scope: "row" }, axis), TERMS.map((term, t) => {
        const i = 3 * a + t;
        return h("td", { class: "num", dataset: { gain: `${term}_${axis}`, index: i },
          title: `bounds [${job.lower?.[i] ?? "?"}, ${job.upper?.[i] ?? "?"}]` }, g ? gain(g[i]) : "—");
      })))));
    const dl = h("div", { class: "row" },
      h("button", { type: "button", id: "download-gains", disabled: !g, onclick: downloadGains }, "Download gains (JSON)"),
      h("button", { type: "button", id: "download-metrics", disabled: !ctx.evaluations.length, onclick: downloadMetrics }, "Download metrics (CSV)"),
      h("a", { class: "button", href: `/api/export/convergence.csv?jobs=${job.id}`, download: `job-${job.id}-convergence.csv` }, "Convergence (CSV)"));
    fill(el, h("h2", { id: "h-gains" }, "Gains"), h("div", { class: "table-wrap" }, table), dl);
  }

  render();
  return { el, results: render };
}

/**
 * Compare page panels over the runs themselves (pages/compare/runs.js): which gains matter (a parallel-coordinates plot of
 * the 18 gains coloured by final cost, and a slice plot of each gain against the cost, the views
 * Optuna users rely on), the configuration differences of the runs ("only differences", as in
 * MLflow's compare view), and downloads of every table (CSV) and of the whole comparison (JSON).
 */

import { api, meta } from "../../api.js";
import { download, fill, h, labelCells, toast } from "../../dom.js";
import { num, tableCsv } from "../../format.js";
import { draw, styleOf } from "../../plots.js";

const DIFF_JOBS_MAX = 12; // columns of the config diff

/** The compared jobs (gains, cost, configuration), fetched once and shared by the panels below. */
function jobsOf(ctx) {
  ctx.jobsPromise ??= Promise.all(ctx.cmp.job_ids.map((id) => api.job(id)));
  return ctx.jobsPromise;
}

function gainNames(m) {
  return m?.gain_names || ["x", "y", "z", "phi", "theta", "psi"].flatMap((a) => ["kp", "ki", "kd"].map((t) => `${t}_${a}`));
}

export function gainsAnalysisPanel(ctx) {
  const par = h("div", { class: "plot", id: "gains-parcoords", role: "img", "aria-label": "Parallel coordinates: the 18 gains of each run, coloured by final cost" });
  const slice = h("div", { class: "plot", id: "gains-slice", role: "img", "aria-label": "Slice plot: each gain against the final cost" });
  const note = h("p", { class: "hint", "aria-live": "polite" });
  return {
    el: h("section", { class: "card", "aria-labelledby": "h-gains-analysis" },
      h("h2", { id: "h-gains-analysis" }, "Which gains matter"),
      h("p", { class: "hint" }, "Each line is one run's 18 gains; its colour is the run's final cost J (log scale, darker is lower). Drag along an axis to pick a range."),
      par, h("h3", {}, "Each gain against the final cost (slice plot)"), slice, note),
    async draw() {
      const [jobs, m] = await Promise.all([jobsOf(ctx), meta().catch(() => null)]);
      const runs = jobs.filter((j) => j.gains && Number.isFinite(j.best_cost));
      if (runs.length < 2) { note.textContent = "These plots need at least two succeeded runs."; par.hidden = true; slice.hidden = true; return; }
      const names = gainNames(m);
      const logCost = runs.map((j) => Math.log10(Math.max(j.best_cost, 1e-12)));
      await draw(par, [{
        type: "parcoords",
        line: { color: logCost, colorscale: "Viridis", reversescale: false, showscale: true, colorbar: { title: { text: "log₁₀ J" } } },
        dimensions: [...names.map((n, i) => ({ label: n, values: runs.map((j) => j.gains[i]) })),
          { label: "log₁₀ J", values: logCost }],
        customdata: runs.map((j) => j.id),
      }], { margin: { l: 50, r: 60, t: 50, b: 30 }, height: 420 });
      const algorithms = [...new Set(runs.map((j) => j.algorithm))];
      const traces = [];
      names.forEach((n, i) => {
        const axis = i === 0 ? "" : String(i + 1);
        algorithms.forEach((alg, k) => {
          const mine = runs.filter((j) => j.algorithm === alg);
          const st = styleOf(k, alg);
          traces.push({ type: "scatter", mode: "markers", name: alg, legendgroup: alg, showlegend: i === 0,
            x: mine.map((j) => j.gains[i]), y: mine.map((j) => j.best_cost), text: mine.map((j) => `job ${j.id}, seed ${j.seed}`),
            xaxis: `x${axis}`, yaxis: `y${axis}`, marker: { color: st.color, symbol: st.symbol, size: 7 } });
        });
      });
      const layout = { grid: { rows: 6, columns: 3, pattern: "independent", xgap: 0.12, ygap: 0.35 }, height: 1150, margin: { l: 50, r: 10, t: 40, b: 30 } };
      names.forEach((n, i) => {
        const axis = i === 0 ? "" : String(i + 1);
        layout[`xaxis${axis}`] = { title: { text: n } };
        layout[`yaxis${axis}`] = { type: "log", title: { text: i % 3 === 0 ? "J" : "" }, exponentformat: "power" };
      });
      await draw(slice, traces, layout);
      note.textContent = `${runs.length} run(s).`;
    },
  };
}

/** Flat "key → value" of a job's configuration, for the diff. */
function flatConfig(job) {
  const cfg = job.config || {};
  const out = {};
  const walk = (prefix, v) => {
    if (v && typeof v === "object" && !Array.isArray(v)) for (const [k, x] of Object.entries(v)) walk(prefix ? `${prefix}.${k}` : k, x);
    else out[prefix] = Array.isArray(v) ? JSON.stringify(v) : v;
  };
  walk("", cfg);
  out.label = job.label || "";
  out.code_version = job.code_version || "";
  return out;
}

export function configDiffPanel(ctx) {
  const only = h("input", { type: "checkbox", id: "diff-only", checked: true });
  const box = h("div", { class: "table-wrap", id: "config-diff" });
  let jobs = [];
  function render() {
    const shown = jobs.slice(0, DIFF_JOBS_MAX);
    const flat = shown.map(flatConfig);
    const keys = [...new Set(flat.flatMap((f) => Object.keys(f)))].sort();
    const differs = (k) => new Set(flat.map((f) => JSON.stringify(f[k] ?? null))).size > 1;
    const rows = keys.filter((k) => !only.checked || differs(k));
    const table = h("table", { id: "config-diff-table" },
      h("caption", {}, only.checked ? `Only the settings that differ (${rows.length} of ${keys.length})` : `All ${keys.length} settings`),
      h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "setting"), shown.map((j) => h("th", { scope: "col" }, h("a", { href: `#/jobs/${j.id}` }, `#${j.id}`), ` ${j.algorithm}`)))),
      h("tbody", {}, rows.length ? rows.map((k) => h("tr", { class: differs(k) ? "differs" : "", dataset: { key: k } }, h("th", { scope: "row" }, k),
        flat.map((f) => h("td", { class: "wrap mono" }, f[k] === undefined ? "—" : typeof f[k] === "number" ? num(f[k], 6) : String(f[k])))))
        : h("tr", {}, h("td", { colspan: shown.length + 1, class: "empty" }, "The runs share every setting."))));
    fill(box, labelCells(table), jobs.length > shown.length ? h("p", { class: "hint" }, `The first ${shown.length} of ${jobs.length} runs.`) : null);
  }
  only.addEventListener("change", render);
  return {
    el: h("section", { class: "card", "aria-labelledby": "h-diff" },
      h("div", { class: "row spread" }, h("h2", { id: "h-diff" }, "Configuration of the runs"),
        h("div", { class: "field inline" }, only, h("label", { for: "diff-only" }, "only differences"))), box),
    async draw() {
      jobs = await jobsOf(ctx);
      render();
    },
  };
}

/** A CSV button under every table of the comparison, and the whole comparison as JSON. */
export function exportPanel(ctx) {
  const base = ctx.experiment ? `experiment-${ctx.experiment.id}` : `jobs-${ctx.cmp.job_ids.join("-")}`.slice(0, 80);
  return {
    el: h("section", { class: "card row", "aria-label": "Downloads" },
      h("button", { type: "button", id: "export-comparison-json", onclick: () => download(`compare-${base}.json`, JSON.stringify(ctx.cmp, null, 2), "application/json") },
        "Download the comparison (JSON)"),
      h("span", { class: "hint" }, "Each table has its own CSV button below it.")),
    draw() {
      const tables = [...document.querySelectorAll("#compare-body table")].filter((t) => t.id !== "config-diff-table");
      tables.forEach((table, i) => {
        const wrap = table.closest(".table-wrap") || table;
        if (wrap.nextElementSibling?.classList.contains("table-export")) return;
        const kind = table.id || `${table.dataset.kind || "table"}-${table.dataset.wind === "true" ? "wind" : "nowind"}-${i}`;
        wrap.after(h("p", { class: "table-export" }, h("button", { type: "button", class: "small", dataset: { table: kind },
          onclick: () => { download(`compare-${base}-${kind}.csv`, tableCsv(table), "text/csv"); toast(`compare-${base}-${kind}.csv`); } }, "CSV")));
      });
    },
  };
}

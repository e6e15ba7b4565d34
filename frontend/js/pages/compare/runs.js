/**
 * Compare page panels over the runs themselves (pages/compare/runs.js): which gains matter (a parallel-coordinates plot of
 * the 18 gains and J coloured by algorithm, and a slice plot of each gain against the cost, the
 * views Optuna users rely on; one problem at a time, so that no axis mixes objectives), the configuration differences of the runs ("only differences", as in
 * MLflow's compare view).
 */

import { api, meta } from "../../api.js";
import { fill, h, labelCells, toast } from "../../dom.js";
import { num } from "../../format.js";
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

/** The problems of the comparison and the jobs counted on each (one objective per plot). */
function problemRuns(cmp) {
  return (cmp.problems || []).map((p) => ({
    label: p.label,
    ids: new Set(p.tuners.flatMap((t) => cmp.tuner_info?.[t]?.job_ids || [])),
  }));
}

export function gainsAnalysisPanel(ctx) {
  const problems = problemRuns(ctx.cmp);
  const choose = h("select", { id: "gains-problem" }, problems.map((p, i) => h("option", { value: String(i) }, `${p.label} (${p.ids.size} run${p.ids.size === 1 ? "" : "s"})`)));
  const par = h("div", { class: "plot", id: "gains-parcoords", role: "img", "aria-label": "Parallel coordinates: the 18 gains of each run of one problem, coloured by algorithm" });
  const slice = h("div", { class: "plot", id: "gains-slice", role: "img", "aria-label": "Slice plot: each gain against the final cost, one problem" });
  const legend = h("p", { class: "hint", id: "gains-legend" });
  const note = h("p", { class: "hint", "aria-live": "polite" });
  let all = [];
  let names = [];
  async function render() {
    const p = problems[Number(choose.value)];
    const runs = all.filter((j) => p?.ids.has(j.id) && j.gains && Number.isFinite(j.best_cost));
    par.hidden = slice.hidden = !runs.length;
    if (!runs.length) { note.textContent = "No succeeded run with gains on this problem."; fill(legend); return; }
    const algorithms = [...new Set(runs.map((j) => j.algorithm))];
    const colours = algorithms.map((a, k) => styleOf(k, a).color);
    const n = algorithms.length;
    const scale = n === 1 ? [[0, colours[0]], [1, colours[0]]] : colours.map((c, k) => [k / (n - 1), c]);
    fill(legend, "Colour: ", algorithms.map((a, k) => h("span", { class: "swatch", dataset: { algorithm: a } }, h("span", { style: `color:${colours[k]}` }, "■"), ` ${a} `)));
    const logCost = runs.map((j) => Math.log10(Math.max(j.best_cost, 1e-12)));
    await draw(par, [{
      type: "parcoords",
      line: { color: runs.map((j) => algorithms.indexOf(j.algorithm)), colorscale: scale, cmin: 0, cmax: Math.max(n - 1, 1), showscale: false },
      dimensions: [...names.map((nm, i) => ({ label: nm, values: runs.map((j) => j.gains[i]) })),
        { label: "log₁₀ J", values: logCost }],
      customdata: runs.map((j) => j.id),
    }], { margin: { l: 50, r: 60, t: 50, b: 30 }, height: 420 });
    const traces = [];
    names.forEach((nm, i) => {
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
    names.forEach((nm, i) => {
      const axis = i === 0 ? "" : String(i + 1);
      layout[`xaxis${axis}`] = { title: { text: nm } };
      layout[`yaxis${axis}`] = { type: "log", title: { text: i % 3 === 0 ? "J" : "" }, exponentformat: "power" };
    });
    await draw(slice, traces, layout);
    note.textContent = `${runs.length} run(s) of ${p.label}.`;
  }
  choose.addEventListener("change", () => { render().catch((e) => toast(`Could not draw the gains: ${e.message}`, { error: true })); });
  return {
    el: h("section", { class: "card", "aria-labelledby": "h-gains-analysis" },
      h("div", { class: "row spread" }, h("h2", { id: "h-gains-analysis" }, "Which gains matter"),
        h("div", { class: "field inline" }, h("label", { for: "gains-problem" }, "Problem"), choose)),
      h("p", { class: "hint" }, "One problem at a time, so that every J on an axis is the same objective. Each line is one run's 18 gains and its log₁₀ J, coloured by algorithm. Drag along an axis to pick a range."),
      legend, par, h("h3", {}, "Each gain against the final cost (slice plot)"), slice, note),
    async draw() {
      const [jobs, m] = await Promise.all([jobsOf(ctx), meta().catch(() => null)]);
      all = jobs;
      names = gainNames(m);
      await render();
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

/**
 * Compare: jobs or an experiment side by side, in the style of the paper's Tables 3 (step:
 * settling time and overshoot per axis) and 4 (circle, lemniscate: RMSE, MAE, IAE, ITAE), with
 * mean ± standard deviation over seeds, the best marked ★, the paper's values in their own rows and
 * the Wilcoxon rank-sum p-value; then convergence overlaid with a min–max band over seeds, box plots
 * of each metric over seeds, and the step responses overlaid.
 */

import { api } from "../api.js";
import { fill, h, toast } from "../dom.js";
import { metricLabel, num, parseIntList, windLabel } from "../format.js";
import { COLORS, DASHES, column, draw, logAxis, purgeAll, relayout, styleOf } from "../plots.js";

const TABLE3 = ["settling_time_s_x", "settling_time_s_y", "settling_time_s_z", "overshoot_pct_x", "overshoot_pct_y", "overshoot_pct_z"];
const TABLE4 = ["rmse", "mae", "iae", "itae", "control_effort"];
const STEP_JOBS_MAX = 16; // step responses drawn at most (each is a trajectory download)

export async function mount(root, _params, query) {
  const experiments = await api.experiments().catch(() => []);
  const expSelect = h("select", { id: "cmp-experiment", name: "experiment" }, h("option", { value: "" }, "— none —"),
    experiments.map((e) => h("option", { value: String(e.id) }, `#${e.id} ${e.name || ""} (${e.job_ids?.length ?? "?"} jobs)`)));
  const jobsInput = h("input", { id: "cmp-jobs", name: "jobs", type: "text", placeholder: "e.g. 3, 4, 7-9", "aria-describedby": "err-cmp" });
  const err = h("span", { class: "field-error", id: "err-cmp" });
  expSelect.value = query.get("experiment") || "";
  jobsInput.value = query.get("jobs") || "";
  const picker = h("form", { class: "card filters", id: "compare-form", onsubmit: (e) => {
    e.preventDefault();
    err.textContent = "";
    if (expSelect.value) { location.hash = `#/compare?experiment=${expSelect.value}`; return; }
    try {
      const ids = parseIntList(jobsInput.value);
      if (!ids.length) throw new Error("choose an experiment or give job ids");
      location.hash = `#/compare?jobs=${ids.join(",")}`;
    } catch (e2) { err.textContent = e2.message; jobsInput.setAttribute("aria-invalid", "true"); jobsInput.focus(); }
  } },
  h("div", { class: "field" }, h("label", { for: "cmp-experiment" }, "Experiment"), expSelect),
  h("div", { class: "field" }, h("label", { for: "cmp-jobs" }, "or job ids"), jobsInput, err),
  h("button", { type: "submit", class: "primary" }, "Compare"));

  const body = h("div", { id: "compare-body" });
  fill(root, h("h1", {}, "Compare"), picker, body);

  const expId = query.get("experiment");
  let ids = [];
  try { ids = parseIntList(query.get("jobs") || ""); } catch { ids = []; }
  if (!expId && !ids.length) {
    fill(body, h("p", { class: "empty" }, "Pick an experiment, or tick jobs on the Jobs page and press “Compare selected”."));
    return () => purgeAll(root);
  }
  fill(body, h("p", { class: "hint", "aria-live": "polite" }, "Loading the comparison…"));
  let cmp;
  try {
    cmp = expId ? await api.comparison(expId) : await api.compare(ids);
  } catch (e) {
    fill(body, h("p", { role: "alert", class: "diverged" }, `Could not compare: ${e.message}`));
    return () => purgeAll(root);
  }
  renderComparison(body, cmp, { asked: expId ? null : ids, experiment: experiments.find((e) => String(e.id) === String(expId)) });
  return () => purgeAll(root);
}

function renderComparison(body, cmp, { asked, experiment }) {
  const tuners = cmp.tuners || [];
  const intro = h("p", { id: "compare-summary" },
    experiment ? `Experiment #${experiment.id} ${experiment.name || ""}: ` : "",
    `${cmp.job_ids.length} succeeded job(s)` + (asked ? ` of ${asked.length} asked` : ""),
    tuners.length ? ` · tuners: ${tuners.join(", ")}` : "",
    ". Values are mean ± standard deviation over seeds (n = seeds); ★ marks the best mean; lower is better everywhere.");
  if (!cmp.job_ids.length || !cmp.groups?.length) {
    fill(body, intro, h("p", { class: "empty" }, "Nothing to compare yet: only succeeded jobs count."));
    return;
  }
  const winds = [...new Set(cmp.groups.map((g) => g.wind))].sort();
  const scenarios = [...new Set(cmp.groups.map((g) => g.scenario))];
  const stepScenarios = scenarios.filter((s) => s === "step");
  const trackScenarios = scenarios.filter((s) => s !== "step");

  const sections = [];
  sections.push(costTable(cmp));
  for (const wind of winds) {
    sections.push(h("h2", {}, windLabel(wind) === "no wind" ? "Without wind" : "With wind"));
    if (stepScenarios.length) sections.push(metricTable(cmp, { scenarios: stepScenarios, metrics: TABLE3, wind, title: `Step response (cf. Table 3), ${windLabel(wind)}` }));
    if (trackScenarios.length) sections.push(metricTable(cmp, { scenarios: trackScenarios, metrics: TABLE4, wind, title: `Trajectory tracking (cf. Table 4), ${windLabel(wind)}` }));
  }

  const convLog = h("input", { type: "checkbox", id: "cmp-conv-log", checked: true });
  const convPlot = h("div", { class: "plot", id: "compare-convergence", role: "img", "aria-label": "Convergence overlaid per tuner with a min–max band over seeds" });
  convLog.addEventListener("change", () => relayout(convPlot, { "yaxis.type": convLog.checked ? "log" : "linear" }));
  sections.push(h("section", { class: "card", "aria-labelledby": "h-cmp-conv" },
    h("div", { class: "row spread" }, h("h2", { id: "h-cmp-conv" }, "Convergence over seeds"),
      h("div", { class: "field inline" }, convLog, h("label", { for: "cmp-conv-log" }, "log scale"))),
    h("p", { class: "hint" }, "Line: median best cost over seeds; band: min to max over seeds."), convPlot));

  const boxScenario = h("select", { id: "box-scenario" }, cmp.groups.filter((g, i, all) => all.findIndex((x) => x.scenario === g.scenario && x.wind === g.wind) === i)
    .map((g) => h("option", { value: `${g.scenario}|${g.wind}` }, `${g.scenario} · ${windLabel(g.wind)}`)));
  const boxGrid = h("div", { class: "grid-3", id: "box-plots" });
  boxScenario.addEventListener("change", () => drawBoxes(cmp, boxGrid, boxScenario.value));
  sections.push(h("section", { class: "card", "aria-labelledby": "h-box" },
    h("div", { class: "row spread" }, h("h2", { id: "h-box" }, "Spread over seeds (box plots)"),
      h("div", { class: "field inline" }, h("label", { for: "box-scenario" }, "Flight"), boxScenario)),
    boxGrid));

  const stepPlot = h("div", { class: "plot tall", id: "compare-steps", role: "img", "aria-label": "Step responses overlaid" });
  const stepNote = h("p", { class: "hint" });
  sections.push(h("section", { class: "card", "aria-labelledby": "h-steps" }, h("h2", { id: "h-steps" }, "Step responses overlaid (no wind)"), stepNote, stepPlot));

  fill(body, intro, sections);
  drawConvergence(cmp, convPlot, convLog.checked);
  drawBoxes(cmp, boxGrid, boxScenario.value);
  drawSteps(cmp, stepPlot, stepNote).catch((e) => toast(`Could not draw the step responses: ${e.message}`, { error: true }));
}

function cellText(s) {
  if (!s || s.mean === null || s.mean === undefined) return "—";
  return s.std === null || s.std === undefined || s.n < 2 ? `${num(s.mean)}` : `${num(s.mean)} ± ${num(s.std)}`;
}

function costTable(cmp) {
  const tuners = cmp.tuners;
  const best = Math.min(...tuners.map((t) => cmp.cost?.[t]?.mean ?? Infinity));
  return h("section", { class: "card", "aria-labelledby": "h-cost" }, h("h2", { id: "h-cost" }, "Final tuning cost J (eq. 6)"),
    h("div", { class: "table-wrap" }, h("table", { id: "cost-table" },
      h("thead", {}, h("tr", {}, ["tuner", "n", "mean ± std", "best", "median", "worst"].map((c, i) => h("th", { scope: "col", class: i ? "num" : "" }, c)))),
      h("tbody", {}, tuners.map((t) => {
        const s = cmp.cost?.[t] || {};
        const isBest = tuners.length > 1 && s.mean === best;
        return h("tr", { dataset: { tuner: t } }, h("th", { scope: "row" }, t), h("td", { class: "num" }, s.n ?? "—"),
          h("td", { class: `num${isBest ? " best" : ""}`, dataset: { metric: "cost", mean: s.mean ?? "" } }, cellText(s), isBest ? h("span", { class: "sr-only" }, " (best)") : ""),
          h("td", { class: "num" }, num(s.best)), h("td", { class: "num" }, num(s.median)), h("td", { class: "num" }, num(s.worst)));
      })))));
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
  return h("section", { class: "card" }, h("div", { class: "table-wrap" }, h("table", { class: "compare-table", dataset: { wind: String(wind), kind: metrics === TABLE3 ? "step" : "tracking" } },
    h("caption", {}, title), h("thead", {}, head), h("tbody", {}, rows))),
  h("p", { class: "hint" }, "Paper rows: the values the paper reports (no wind). * p < 0.05."));
}

function drawConvergence(cmp, el, log) {
  const traces = [];
  (cmp.tuners || []).forEach((tuner, i) => {
    const curves = (cmp.convergence?.[tuner] || []).map((c) => c.best_cost).filter((c) => c && c.length);
    if (!curves.length) return;
    const len = Math.max(...curves.map((c) => c.length));
    const x = [];
    const lo = [];
    const hi = [];
    const mid = [];
    for (let k = 0; k < len; k++) {
      const vals = curves.map((c) => c[k]).filter((v) => v !== undefined && v !== null).sort((a, b) => a - b);
      x.push(k + 1);
      lo.push(vals[0]);
      hi.push(vals[vals.length - 1]);
      const n = vals.length;
      mid.push(n % 2 ? vals[(n - 1) / 2] : (vals[n / 2 - 1] + vals[n / 2]) / 2); // median: a diverged seed's 1e6 penalty would swamp a mean
    }
    const st = styleOf(i);
    traces.push({ x, y: lo, mode: "lines", line: { width: 0 }, hoverinfo: "skip", showlegend: false, legendgroup: tuner });
    traces.push({ x, y: hi, mode: "lines", line: { width: 0 }, fill: "tonexty", fillcolor: `${st.color}33`, name: `${tuner} min–max`, legendgroup: tuner, hoverinfo: "skip" });
    traces.push({ x, y: mid, mode: "lines", name: `${tuner} median of ${curves.length} seed(s)`, line: { color: st.color, dash: st.dash, width: 2.5 }, legendgroup: tuner });
  });
  draw(el, traces, { title: { text: "Best cost per iteration" }, xaxis: { title: { text: "iteration" } }, yaxis: logAxis(log, "best cost J") });
}

function drawBoxes(cmp, grid, key) {
  const [scenario, windText] = key.split("|");
  const wind = windText === "true";
  const groups = cmp.groups.filter((g) => g.scenario === scenario && g.wind === wind);
  const metrics = scenario === "step" ? TABLE3 : TABLE4;
  purgeAll(grid);
  fill(grid);
  // Lay every cell out first: a plot drawn into a lone grid cell would take the whole row's width.
  const cells = metrics.map((m) => h("div", { class: "plot short", role: "img", "aria-label": `${metricLabel(m)} over seeds, ${scenario}, ${windLabel(wind)}`, dataset: { metric: m } }));
  grid.append(...cells);
  metrics.forEach((m, k) => {
    const el = cells[k];
    const traces = groups.map((g, i) => ({
      type: "box", name: g.tuner, y: (g.metrics?.[m]?.values || []).map((v) => v.value),
      text: (g.metrics?.[m]?.values || []).map((v) => `job ${v.job_id}, seed ${v.seed}`),
      boxpoints: "all", jitter: 0.4, pointpos: 0, marker: { color: COLORS[i % COLORS.length], symbol: styleOf(i).symbol }, line: { color: COLORS[i % COLORS.length] },
    }));
    draw(el, traces, { title: { text: metricLabel(m), font: { size: 13 } }, showlegend: false, height: 260,
      margin: { l: 50, r: 10, t: 36, b: 40 }, yaxis: { zeroline: false } });
  });
}

async function drawSteps(cmp, el, note) {
  const groups = cmp.groups.filter((g) => g.scenario === "step" && g.wind === false);
  if (!groups.length) { note.textContent = "No step evaluations in these jobs."; el.hidden = true; return; }
  const jobs = groups.flatMap((g) => g.job_ids.map((id, k) => ({ id, tuner: g.tuner, seed: g.seeds?.[k] })));
  const shown = jobs.slice(0, STEP_JOBS_MAX);
  note.textContent = jobs.length > shown.length ? `The first ${shown.length} of ${jobs.length} jobs.` : `${shown.length} job(s); dashes and colours per tuner.`;
  const trajs = await Promise.all(shown.map((j) => api.trajectory(j.id, "step", false).catch(() => null)));
  const tunerIndex = Object.fromEntries((cmp.tuners || []).map((t, i) => [t, i]));
  const traces = [];
  const refDone = [false, false, false];
  shown.forEach((j, n) => {
    const traj = trajs[n];
    if (!traj) return;
    const st = styleOf(tunerIndex[j.tuner] ?? n);
    for (let k = 0; k < 3; k++) {
      const axis = k === 0 ? "" : String(k + 1);
      if (!refDone[k]) {
        traces.push({ x: traj.t, y: column(traj.reference, k), mode: "lines", name: "reference", xaxis: `x${axis}`, yaxis: `y${axis}`,
          line: { color: "#111", dash: "dot", width: 1 }, legendgroup: "ref", showlegend: k === 0 });
        refDone[k] = true;
      }
      traces.push({ x: traj.t, y: column(traj.position, k), mode: "lines", name: `${j.tuner} · job ${j.id}${j.seed !== undefined ? ` (seed ${j.seed})` : ""}`,
        xaxis: `x${axis}`, yaxis: `y${axis}`, legendgroup: `job${j.id}`, showlegend: k === 0, line: { color: st.color, dash: DASHES[(tunerIndex[j.tuner] ?? n) % DASHES.length], width: 1.5 } });
    }
  });
  await draw(el, traces, { grid: { rows: 3, columns: 1, pattern: "independent" }, yaxis: { title: { text: "x (m)" } }, yaxis2: { title: { text: "y (m)" } },
    yaxis3: { title: { text: "z (m)" } }, xaxis3: { title: { text: "t (s)" } }, legend: { orientation: "h", y: -0.12 }, height: 620 });
}

/**
 * Compare page panels drawn with plotly: anytime performance (convergence by evaluations with an
 * inter-quartile band, fixed-target ECDFs, expected running time), box plots of each metric over
 * seeds, and the step responses overlaid.
 */

import { api } from "../../api.js";
import { fill, h, labelCells, toast } from "../../dom.js";
import { metricLabel, metricParts, metricUnit, num, windLabel } from "../../format.js";
import { colourOf, column, DASHES, draw, ink, logAxis, purgeAll, relayout, styleOf } from "../../plots.js";
import { TABLE3, TABLE4 } from "./tables.js";

const STEP_JOBS_MAX = 16; // step responses drawn at most (each is a trajectory download)

/** Anytime performance per problem (the API's `anytime`, COCO / IOHprofiler style): the best J so far
 * by evaluations (median and inter-quartile band over seeds per set-up), the fixed-target ECDF over
 * the targets J_best·(1 + 10⁻ᵏ), k = 1…4, and the expected running time to each target. */
export function convergencePanel(ctx) {
  const { cmp } = ctx;
  const problems = (cmp.anytime || []).filter((a) => Object.keys(a.setups || {}).length);
  const choose = h("select", { id: "anytime-problem" }, problems.map((a, i) => h("option", { value: String(i) }, a.problem)));
  const convLog = h("input", { type: "checkbox", id: "cmp-conv-log", checked: true });
  const convPlot = h("div", { class: "plot", id: "compare-convergence", role: "img", "aria-label": "Best cost by evaluations: median and inter-quartile band over seeds per set-up" });
  const ecdfPlot = h("div", { class: "plot", id: "compare-ecdf", role: "img", "aria-label": "Fixed-target ECDF: fraction of (run, target) pairs reached by evaluations" });
  const ert = h("div", { class: "table-wrap", id: "ert-box" });
  convLog.addEventListener("change", () => relayout(convPlot, { "yaxis.type": convLog.checked ? "log" : "linear" }));
  const render = () => {
    const a = problems[Number(choose.value)];
    if (!a) return null;
    fill(ert, ertTable(a));
    return Promise.all([drawConvergence(a, convPlot, convLog.checked), drawEcdf(a, ecdfPlot)]);
  };
  choose.addEventListener("change", render);
  return {
    el: h("section", { class: "card", "aria-labelledby": "h-cmp-conv" },
      h("div", { class: "row spread" }, h("h2", { id: "h-cmp-conv" }, "Anytime performance"),
        h("div", { class: "row" }, h("div", { class: "field inline" }, h("label", { for: "anytime-problem" }, "Problem"), choose),
          h("div", { class: "field inline" }, convLog, h("label", { for: "cmp-conv-log" }, "log scale")))),
      problems.length ? [
        h("p", { class: "hint" }, "Line: median over seeds of the best J so far; band: 25th to 75th percentile. x: objective evaluations, so that set-ups of different populations line up."),
        convPlot,
        h("h3", {}, "Fixed-target ECDF and expected running time"),
        h("p", { class: "hint" }, "Targets J_best·(1 + 10⁻ᵏ), k = 1…4, J_best the best final J any run here found on this problem. ECDF: the fraction of (run, target) pairs reached within that many evaluations. ERT: evaluations spent by all runs (an unsuccessful one its whole budget) over the successful runs."),
        ecdfPlot, ert] : h("p", { class: "empty" }, "No convergence curves stored for these jobs.")),
    draw: render,
  };
}

function ertTable(a) {
  const names = Object.keys(a.setups);
  return labelCells(h("table", { id: "ert-table" },
    h("caption", {}, `Expected running time (evaluations) to each target on ${a.problem}; J_best = ${num(a.j_best)}`),
    h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "set-up"), h("th", { scope: "col", class: "num" }, "runs"),
      a.targets.map((t, k) => h("th", { scope: "col", class: "num" }, `J ≤ ${num(t, 6)} (k = ${a.target_exponents[k]})`)))),
    h("tbody", {}, names.map((n) => {
      const s = a.setups[n];
      return h("tr", { dataset: { tuner: n } }, h("th", { scope: "row" }, n), h("td", { class: "num" }, s.runs),
        s.ert.map((e, k) => h("td", { class: "num", dataset: { ert: e ?? "" } }, e == null ? `— (0/${s.runs})` : `${num(e)} (${s.successes[k]}/${s.runs})`)));
    }))));
}

function drawEcdf(a, el) {
  const traces = Object.entries(a.setups).map(([n, s], i) => {
    const st = styleOf(i, n);
    return { x: s.ecdf.evaluations, y: s.ecdf.fraction, mode: "lines", line: { shape: "hv", color: st.color, dash: st.dash, width: 2.5 }, name: n };
  });
  return draw(el, traces, { xaxis: { title: { text: "evaluations" }, type: "log" }, yaxis: { title: { text: "fraction of (run, target) pairs" }, range: [0, 1.02] } });
}

function drawConvergence(a, el, log) {
  const traces = [];
  Object.entries(a.setups).forEach(([tuner, s], i) => {
    const st = styleOf(i, tuner);
    traces.push({ x: s.evaluations, y: s.q25, mode: "lines", line: { width: 0 }, hoverinfo: "skip", showlegend: false, legendgroup: tuner });
    traces.push({ x: s.evaluations, y: s.q75, mode: "lines", line: { width: 0 }, fill: "tonexty", fillcolor: `${st.color}33`, name: `${tuner} IQR`, legendgroup: tuner, hoverinfo: "skip" });
    traces.push({ x: s.evaluations, y: s.median, mode: "lines", name: `${tuner} median of ${s.runs} seed(s)`, line: { color: st.color, dash: st.dash, width: 2.5 }, legendgroup: tuner });
  });
  return draw(el, traces, { xaxis: { title: { text: "evaluations" } }, yaxis: logAxis(log, "best cost J (eq. 6)") });
}

export function boxesPanel(ctx) {
  const { cmp } = ctx;
  const boxScenario = h("select", { id: "box-scenario" }, cmp.groups.filter((g, i, all) => all.findIndex((x) => x.scenario === g.scenario && x.wind === g.wind) === i)
    .map((g) => h("option", { value: `${g.scenario}|${g.wind}` }, `${g.scenario} · ${windLabel(g.wind)}`)));
  const boxGrid = h("div", { class: "grid-3", id: "box-plots" });
  boxScenario.addEventListener("change", () => drawBoxes(cmp, boxGrid, boxScenario.value));
  return {
    el: h("section", { class: "card", "aria-labelledby": "h-box" },
      h("div", { class: "row spread" }, h("h2", { id: "h-box" }, "Spread over seeds (box plots)"),
        h("div", { class: "field inline" }, h("label", { for: "box-scenario" }, "Flight"), boxScenario)),
      boxGrid),
    draw: () => drawBoxes(cmp, boxGrid, boxScenario.value),
  };
}

export function stepsPanel(ctx) {
  const { cmp } = ctx;
  const stepPlot = h("div", { class: "plot tall", id: "compare-steps", role: "img", "aria-label": "Step responses overlaid" });
  const stepNote = h("p", { class: "hint" });
  return {
    el: h("section", { class: "card", "aria-labelledby": "h-steps" }, h("h2", { id: "h-steps" }, "Step responses overlaid (no wind)"), stepNote, stepPlot),
    draw: () => { drawSteps(cmp, stepPlot, stepNote).catch((e) => toast(`Could not draw the step responses: ${e.message}`, { error: true })); },
  };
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
      boxpoints: "all", jitter: 0.4, pointpos: 0, marker: { color: colourOf(g.tuner, i), symbol: styleOf(i).symbol }, line: { color: colourOf(g.tuner, i) },
    }));
    draw(el, traces, { title: { text: metricParts(m)[0], font: { size: 13 } }, showlegend: false, height: 260,
      margin: { l: 56, r: 10, t: 36, b: 40 }, yaxis: { zeroline: false, title: { text: metricUnit(m) || "value" } } });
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
    const st = styleOf(tunerIndex[j.tuner] ?? n, j.tuner);
    for (let k = 0; k < 3; k++) {
      const axis = k === 0 ? "" : String(k + 1);
      if (!refDone[k]) {
        traces.push({ x: traj.t, y: column(traj.reference, k), mode: "lines", name: "reference", xaxis: `x${axis}`, yaxis: `y${axis}`,
          line: { color: ink(), dash: "dot", width: 1 }, legendgroup: "ref", showlegend: k === 0 });
        refDone[k] = true;
      }
      traces.push({ x: traj.t, y: column(traj.position, k), mode: "lines", name: `${j.tuner} · job ${j.id}${j.seed !== undefined ? ` (seed ${j.seed})` : ""}`,
        xaxis: `x${axis}`, yaxis: `y${axis}`, legendgroup: `job${j.id}`, showlegend: k === 0, line: { color: st.color, dash: DASHES[(tunerIndex[j.tuner] ?? n) % DASHES.length], width: 1.5 } });
    }
  });
  await draw(el, traces, { grid: { rows: 3, columns: 1, pattern: "independent" }, yaxis: { title: { text: "x (m)" } }, yaxis2: { title: { text: "y (m)" } },
    yaxis3: { title: { text: "z (m)" } }, xaxis3: { title: { text: "t (s)" } }, height: 620 });
}

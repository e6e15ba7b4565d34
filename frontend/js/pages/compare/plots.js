/**
 * Compare page panels drawn with plotly: convergence overlaid per tuner with a min–max band over
 * seeds, box plots of each metric over seeds, and the step responses overlaid.
 */

import { api } from "../../api.js";
import { fill, h, toast } from "../../dom.js";
import { metricLabel, metricParts, metricUnit, windLabel } from "../../format.js";
import { colourOf, column, DASHES, draw, ink, logAxis, purgeAll, relayout, styleOf } from "../../plots.js";
import { TABLE3, TABLE4 } from "./tables.js";

const STEP_JOBS_MAX = 16; // step responses drawn at most (each is a trajectory download)

export function convergencePanel(ctx) {
  const { cmp } = ctx;
  const convLog = h("input", { type: "checkbox", id: "cmp-conv-log", checked: true });
  const convPlot = h("div", { class: "plot", id: "compare-convergence", role: "img", "aria-label": "Convergence overlaid per tuner with a min–max band over seeds" });
  convLog.addEventListener("change", () => relayout(convPlot, { "yaxis.type": convLog.checked ? "log" : "linear" }));
  return {
    el: h("section", { class: "card", "aria-labelledby": "h-cmp-conv" },
      h("div", { class: "row spread" }, h("h2", { id: "h-cmp-conv" }, "Convergence over seeds"),
        h("div", { class: "field inline" }, convLog, h("label", { for: "cmp-conv-log" }, "log scale"))),
      h("p", { class: "hint" }, "Line: median best cost over seeds; band: min to max over seeds."), convPlot),
    draw: () => drawConvergence(cmp, convPlot, convLog.checked),
  };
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
    const st = styleOf(i, tuner);
    traces.push({ x, y: lo, mode: "lines", line: { width: 0 }, hoverinfo: "skip", showlegend: false, legendgroup: tuner });
    traces.push({ x, y: hi, mode: "lines", line: { width: 0 }, fill: "tonexty", fillcolor: `${st.color}33`, name: `${tuner} min–max`, legendgroup: tuner, hoverinfo: "skip" });
    traces.push({ x, y: mid, mode: "lines", name: `${tuner} median of ${curves.length} seed(s)`, line: { color: st.color, dash: st.dash, width: 2.5 }, legendgroup: tuner });
  });
  draw(el, traces, { xaxis: { title: { text: "iteration" } }, yaxis: logAxis(log, "best cost J (eq. 6)") });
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

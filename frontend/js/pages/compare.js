/**
 * Compare: jobs or an experiment side by side, as panels (frontend/js/panels.js) in collapsible
 * sections (COMPARE_SECTIONS): the set-ups, the final cost and its statistics open by default (the
 * page stays a few screens tall at 390 px and at 1400 px); the paper-style metric tables
 * (pages/compare/tables.js), anytime performance, box plots and step responses
 * (pages/compare/plots.js), the gains and configurations, the stability margins and the downloads
 * closed.
 *
 * Adding a panel: export `<name>Panel(ctx) → {el, draw?}` from a module under pages/compare/ and
 * put it in a section of COMPARE_SECTIONS. `ctx` holds `cmp` (the /api/compare answer), `asked` (the job ids asked
 * for, or null for an experiment) and `experiment`. `draw()` runs once the panels are in the page
 * (plotly needs the element laid out).
 */

import { api } from "../api.js";
import { fill, h, toast } from "../dom.js";
import { parseIntList } from "../format.js";
import { mountPanels } from "../panels.js";
import { purgeAll } from "../plots.js";
import { configDiffPanel, gainsAnalysisPanel } from "./compare/runs.js";
import { exportPanel } from "./compare/exports.js";
import { boxesPanel, convergencePanel, stepsPanel } from "./compare/plots.js";
import { analysisPanel } from "./compare/analysis.js";
import { costPanel, metricTablesPanel } from "./compare/tables.js";
import { setupsPanel } from "./compare/setups.js";
import { statsPanel } from "./compare/stats.js";
import { transferPanel } from "./compare/transfer.js";

export const COMPARE_SECTIONS = [
  { id: "setups", title: "Set-ups compared", open: true, panels: [setupsPanel] },
  { id: "statistics", title: "Final cost J and statistics", open: true, panels: [costPanel, statsPanel] },
  { id: "tables", title: "Metric tables (cf. the paper's Tables 3 and 4)", open: false, panels: [metricTablesPanel] },
  { id: "anytime", title: "Anytime performance: convergence, ECDF, expected running time", open: false, panels: [convergencePanel] },
  { id: "spread", title: "Spread over seeds and step responses", open: false, panels: [boxesPanel, stepsPanel] },
  { id: "gains", title: "Which gains matter, and the runs' configurations", open: false, panels: [gainsAnalysisPanel, configDiffPanel] },
  { id: "margins", title: "Stability margins, robustness and transfer to RotorPy", open: false, panels: [analysisPanel, transferPanel] },
  { id: "downloads", title: "Downloads: the data as CSV, the comparison as JSON", open: false, panels: [exportPanel] },
];
export const COMPARE_PANELS = COMPARE_SECTIONS.flatMap((s) => s.panels);

/** The panels' elements grouped in `<details>` sections; a plot drawn while its section was closed
 * is resized when the section opens (plotly measured an empty box). */
function sections(page) {
  let k = 0;
  return COMPARE_SECTIONS.map((sec) => {
    const els = page.panels.slice(k, k + sec.panels.length).flatMap((p) => (Array.isArray(p.el) ? p.el : [p.el])).filter(Boolean);
    k += sec.panels.length;
    const box = h("details", { class: "compare-section", id: `sec-${sec.id}`, open: sec.open || undefined },
      h("summary", {}, h("span", { class: "section-title" }, sec.title)), els);
    box.addEventListener("toggle", () => {
      if (!box.open || !window.Plotly) return;
      for (const el of box.querySelectorAll(".plotted")) window.Plotly.Plots.resize(el);
    });
    return box;
  });
}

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
    if (e.unreachable) throw e; // the router shows "unreachable" and loads the page again when it is back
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
    tuners.length ? ` in ${tuners.length} set-up(s)` : "",
    cmp.duplicates?.length ? `, ${cmp.duplicates.length} repeated run(s) counted once` : "",
    ". Values are over seeds; lower is better everywhere.");
  if (!cmp.job_ids.length || !cmp.groups?.length) {
    fill(body, intro, h("p", { class: "empty" }, "Nothing to compare yet: only succeeded jobs count."));
    return;
  }
  const page = mountPanels(COMPARE_PANELS, { cmp, asked, experiment });
  fill(body, intro, sections(page));
  page.emit("draw").catch((err) => toast(`Could not draw part of the comparison: ${err.message}`, { error: true }));
}

/**
 * New job / new experiment: one form for a single tuning run or a batch (algorithms × seeds ×
 * scenarios), built from panels (frontend/js/panels.js), one per fieldset. Defaults, bounds
 * (Table 2), limits and the paper preset come from /api/meta. The browser checks what meta
 * documents; the server has the last word, and each 422 message is shown beside the field its
 * `loc` names (pages/new/errors.js).
 *
 * Adding a panel: write `pages/new/<name>.js` exporting `<name>Panel(ctx) → {el, ...hooks}` and put
 * it in FORM_PANELS (`wide: true` places it under the grid of fieldsets). `ctx` holds `m`
 * (/api/meta), `d` (its defaults), `limits`, `cfg` (the job copied with ?from=, or null), `from`,
 * `algorithms`, `fields` and `kit` (fields.js: builders that register inputs for error placement),
 * and, set by the run panel, `mode()`, `selectedAlgorithm()`, `chosenAlgorithms()`,
 * `chosenScenarios()`, and `collect()` (the request body as the form stands). Hooks:
 * - `sync(mode)`: after any input (show/hide, hints);
 * - `preset(p)`: apply the paper preset `p`;
 * - `read(errors, mode)` (called directly, synchronously): this panel's part of the request body;
 *   problems go to `errors` as {field, msg}.
 */

import { api, fieldErrors, meta } from "../api.js";
import { fill, h, toast } from "../dom.js";
import { onEvent } from "../events.js";
import { mountPanels } from "../panels.js";
import { boundsPanel } from "./new/bounds.js";
import { budgetPanel } from "./new/budget.js";
import { errorPlacer } from "./new/errors.js";
import { estimatePanel } from "./new/estimate.js";
import { fieldKit } from "./new/fields.js";
import { hyperPanel } from "./new/hyper.js";
import { objectivePanel } from "./new/objective.js";
import { runPanel } from "./new/run.js";

export const FORM_PANELS = [runPanel, budgetPanel, objectivePanel, hyperPanel, boundsPanel, estimatePanel];

export async function mount(root, _params, query) {
  const m = await meta();
  const fromId = query.get("from");
  const from = fromId ? await api.job(fromId).catch((err) => { if (err.status === 404) return null; throw err; }) : null;
  const fields = new Map(); // error key → {input, error, group?, reveal?}
  const ctx = {
    m, d: m.defaults, limits: m.limits || {}, from, cfg: from ? from.config || from : null,
    algorithms: Object.keys(m.algorithms), fields, kit: fieldKit(fields),
  };
  ctx.collect = () => collect();
  const page = mountPanels(FORM_PANELS, ctx);
  const { limits } = ctx;

  const formErrors = h("div", { class: "form-errors", id: "form-errors", role: "alert", tabindex: "-1" });
  const showErrors = errorPlacer(ctx, formErrors);
  const submit = h("button", { type: "submit", class: "primary", id: "submit" }, "Submit job");
  const presetButton = h("button", { type: "button", id: "preset-paper", onclick: applyPaperPreset }, "Reproduce the paper (preset)");
  const resetButton = h("button", { type: "button", id: "reset-form", onclick: () => {
    if (location.hash === "#/new") mount(root, {}, new URLSearchParams()); else location.hash = "#/new";
  } }, "Reset to defaults");

  const form = h("form", { id: "new-job-form", novalidate: true, onsubmit: onSubmit },
    formErrors,
    h("div", { class: "form-grid" }, page.panels.filter((p) => !p.wide).map((p) => p.el)),
    page.panels.filter((p) => p.wide).map((p) => p.el),
    h("div", { class: "form-actions row" }, submit, presetButton, resetButton,
      h("span", { class: "hint" }, "Enter in any field submits.")));

  const missing = fromId && !from
    ? h("p", { class: "form-errors", role: "alert", id: "from-missing" }, `No job ${fromId} to copy from (it may have been deleted): the form shows the defaults.`)
    : null;
  fill(root, h("h1", {}, from ? `New job (from job #${from.id})` : "New job or experiment"), missing,
    h("p", { class: "hint" }, "Defaults follow the paper's Table 2 and the design notes. A single job tunes one algorithm with one seed; an experiment queues algorithms × seeds × tuning scenarios."),
    form);

  // ---- behaviour --------------------------------------------------------------------------------
  function sync() {
    const mo = ctx.mode();
    for (const el of form.querySelectorAll("[data-only]")) el.hidden = el.dataset.only !== mo;
    submit.textContent = mo === "job" ? "Submit job" : "Submit experiment";
    for (const p of page.panels) p.sync?.(mo);
  }
  form.addEventListener("input", sync);
  form.addEventListener("change", sync);
  form.addEventListener("input", (event) => showErrors.clearField(event.target)); // an edited field's message is stale
  sync();
  // "The service is unreachable" is stale once it answers again: drop it when the stream is live
  let unreachable = false;
  const offState = onEvent("state", (st) => { if (st === "live" && unreachable) { unreachable = false; showErrors([]); } });

  function applyPaperPreset() {
    const p = m.presets.paper; // quadtune.jobs.config.PAPER_PRESET
    for (const panel of page.panels) panel.preset?.(p);
    form.dataset.preset = "paper";
    sync();
    showErrors([]);
    const n = p.algorithms.length * p.seeds.length * p.scenarios.length;
    toast(`Paper preset: ${p.algorithms.join(", ")} × ${p.seeds.length} seeds × ${p.scenarios.join(", ")} (each tuned separately), `
      + `${p.population} × ${p.iterations}: ${n} jobs. The estimated time is under the form; submit to queue it.`, { ms: 9000 });
    submit.focus();
  }

  /** The request body, or the client-side errors found building it (in the order of the form). */
  function collect() {
    const errors = [];
    const mo = ctx.mode();
    const body = Object.assign({}, ...page.panels.map((p) => p.read?.(errors, mo) ?? {}));
    if (mo === "experiment") {
      body.preset = form.dataset.preset || null;
      const nJobs = body.algorithms.length * body.seeds.length * body.scenarios.length;
      if (limits.batch_jobs_max && nJobs > limits.batch_jobs_max) errors.push({ field: "seeds", msg: `${nJobs} jobs exceed the batch limit of ${limits.batch_jobs_max}` });
    }
    return { body, errors };
  }

  async function onSubmit(event) {
    event.preventDefault();
    const { body, errors } = collect();
    showErrors(errors);
    unreachable = false;
    if (errors.length) return;
    submit.disabled = true;
    try {
      if (ctx.mode() === "job") {
        const job = await api.createJob(body);
        toast(`Job ${job.id} queued`);
        location.hash = `#/jobs?highlight=${job.id}`;
      } else {
        const exp = await api.createExperiment(body);
        toast(`Experiment ${exp.id} queued: ${exp.job_ids?.length ?? "?"} jobs`);
        location.hash = `#/jobs?experiment=${exp.id}`;
      }
    } catch (err) {
      const fe = fieldErrors(err);
      if (fe.length) showErrors(fe);
      else if (err.unreachable) {
        unreachable = true;
        showErrors([{ field: "", path: [], msg: `${err.message}. The form keeps what you entered: submit again once the header shows ● live.` }],
          "The service is unreachable:");
      }
      else if (err.status === 401) showErrors([{ field: "", path: [], msg: `${err.message}: set it under “API token” at the top right` }]);
      else showErrors([{ field: "", path: [], msg: err.message }]);
    } finally {
      submit.disabled = false;
    }
  }
  return () => { offState(); page.destroy(); };
}

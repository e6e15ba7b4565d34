/**
 * Job page panel: the best gains flown in RotorPy beside quadtune's own prediction (docs/engine.md
 * "Cross-checking in RotorPy"). A form starts a cross-check (POST /api/jobs/{id}/crosscheck, field
 * errors shown beside the form); `crosscheck` events push its status live; each finished one is a
 * row of survived / exit / metrics for RotorPy and for quadtune.
 */

import { api, fieldErrors } from "../../api.js";
import { fill, h, labelCells } from "../../dom.js";
import { num } from "../../format.js";
import { onEvent } from "../../events.js";

const scenarioName = (s) => (typeof s === "string" ? s : s.type);

export function crosscheckPanel(ctx) {
  const el = h("section", { class: "card", id: "crosscheck", "aria-labelledby": "h-xc" });
  const form = ctx.meta.crosscheck; // the API's own defaults and limits (CrosscheckCreate)
  const d = form.defaults;
  const mode = h("select", { id: "xc-mode", "aria-label": "mode" }, form.modes.map((m) => h("option", { value: m }, m)));
  mode.value = d.mode;
  const scenario = h("select", { id: "xc-scenario", "aria-label": "scenario" },
    ctx.meta.scenarios.map((s) => h("option", { value: s }, s)));
  scenario.value = d.scenario;
  const duration = h("input", { type: "number", id: "xc-duration", min: 0.05, max: form.duration_max, step: "any",
    placeholder: "scenario's", "aria-label": "duration (s)" });
  const start = h("button", { type: "submit", id: "xc-start" }, "Fly in RotorPy");
  const message = h("p", { id: "xc-message", role: "status", "aria-live": "polite" });
  const body = h("tbody", {});
  const table = h("table", { id: "xc-table" },
    h("caption", {}, "Each cross-check: RotorPy's flight, then quadtune's prediction of it"),
    h("thead", {}, h("tr", {}, ["#", "mode", "scenario", "simulator", "survived", "exit", "t exit (s)", "RMSE", "ITAE",
      "saturated", "RMSE ratio"].map((c, i) => h("th", { scope: "col", class: i > 5 ? "num" : null }, c)))),
    body);
  const formEl = h("form", { class: "row", novalidate: true, onsubmit: submit },
    h("label", {}, "mode ", mode), h("label", {}, "scenario ", scenario), h("label", {}, "duration (s) ", duration), start);
  let checks = [];

  async function submit(event) {
    event.preventDefault();
    message.textContent = "";
    message.classList.remove("error");
    const req = { mode: mode.value, scenario: scenario.value };
    if (duration.value !== "") req.duration = Number(duration.value);
    try {
      const check = await api.startCrosscheck(ctx.id, req);
      upsert(check);
      message.textContent = `Cross-check #${check.id} queued.`;
    } catch (err) {
      const fields = fieldErrors(err);
      message.textContent = fields.length ? fields.map((f) => `${f.field}: ${f.msg}`).join("; ") : err.message;
      message.classList.add("error");
    }
  }

  function upsert(check) {
    const i = checks.findIndex((c) => c.id === check.id);
    if (i >= 0) checks[i] = check; else checks.push(check);
    renderRows();
  }

  function flightRow(c, name, f, first) {
    const ratio = first && c.summary.rmse_ratio !== null ? num(c.summary.rmse_ratio) : "";
    return h("tr", { dataset: { id: String(c.id), sim: name, survived: String(f.survived), exit: f.exit_reason } },
      h("td", {}, first ? `#${c.id}` : ""), h("td", {}, first ? c.config.mode : ""),
      h("td", {}, first ? scenarioName(c.config.scenario) : ""), h("th", { scope: "row" }, name),
      h("td", { class: f.survived ? null : "diverged" }, f.survived ? "yes" : "no"), h("td", {}, f.exit_reason),
      h("td", { class: "num" }, num(f.exit_time_s)), h("td", { class: "num" }, num(f.rmse)), h("td", { class: "num" }, num(f.itae)),
      h("td", { class: "num" }, f.saturated_fraction === null ? "–" : `${(100 * f.saturated_fraction).toFixed(1)} %`),
      h("td", { class: "num" }, ratio));
  }

  function renderRows() {
    fill(body, checks.flatMap((c) => {
      if (c.status !== "succeeded") {
        return [h("tr", { dataset: { id: String(c.id), status: c.status } }, h("td", {}, `#${c.id}`), h("td", {}, c.config.mode),
          h("td", {}, scenarioName(c.config.scenario)),
          h("td", { colspan: 8, class: c.status === "failed" ? "diverged" : null }, c.status === "failed" ? `failed: ${c.error}` : c.status))];
      }
      return [flightRow(c, "rotorpy", c.summary.rotorpy, true), flightRow(c, "quadtune", c.summary.quadtune, false)];
    }));
  }

  async function render() {
    const title = h("h2", { id: "h-xc" }, "Cross-check in RotorPy");
    if (ctx.job.status !== "succeeded") {
      fill(el, title, h("p", { class: "empty" }, "The best gains can be flown in RotorPy once the job has succeeded."));
      return;
    }
    if (form.unavailable) {
      fill(el, title, h("p", { class: "empty", id: "xc-unavailable" }, form.unavailable));
      return;
    }
    fill(el, title,
      h("p", { class: "hint" }, "The same PID flown in RotorPy's rigid body: ideal = the paper's instant, unbounded rotors and linear drag; full = 30-ms motors, speed limits and rotor drag."),
      formEl, message, h("div", { class: "table-wrap" }, labelCells(table)));
    const doc = ctx.analysis ?? await api.analysis(ctx.id);
    checks = doc.crosschecks ?? [];
    renderRows();
  }

  const off = onEvent("crosscheck", (d) => { if (d.job_id === ctx.id && ctx.job.status === "succeeded") upsert(d.analysis); });
  const safe = () => render().catch((err) => fill(el, h("p", { role: "alert" }, `Could not load the cross-checks: ${err.message}`)));
  return { el, results: safe, reconnected: safe, destroy: off };
}

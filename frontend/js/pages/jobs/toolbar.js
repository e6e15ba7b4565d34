/**
 * Jobs page panel: the title and the page's buttons: compare the selection or the filtered
 * experiment, cancel or delete the selected jobs at once, export the filtered list (CSV, JSON).
 */

import { api } from "../../api.js";
import { download, h, toast } from "../../dom.js";
import { ACTIVE, scenarioNames, toCsv } from "../../format.js";

const EXPORT_COLUMNS = ["id", "status", "algorithm", "scenario", "scenarios", "scenario_specs", "seed", "population", "iterations", "wind_seeds",
  "alpha", "best_cost", "iteration", "evaluations", "elapsed_s", "experiment_id", "label", "tags", "notes", "created_at", "finished_at", "code_version"];

export function toolbarPanel(ctx) {
  let visible = [];
  const compareExperiment = h("a", { class: "button", id: "compare-experiment", hidden: true }, "Compare this experiment");
  const compareButton = h("button", { type: "button", class: "primary", disabled: true, onclick: () => {
    location.hash = `#/compare?jobs=${[...ctx.selected].sort((a, b) => a - b).join(",")}`;
  } }, "Compare selected");
  const chosen = () => [...ctx.selected].map((id) => ctx.jobs.get(id)).filter(Boolean);

  async function bulk(kind, jobs, call) {
    const results = await Promise.allSettled(jobs.map((j) => call(j.id)));
    const failed = results.map((r, i) => [r, jobs[i]]).filter(([r]) => r.status === "rejected");
    results.forEach((r, i) => { if (r.status === "fulfilled") ctx.afterAction(jobs[i].id, kind, r.value); });
    if (failed.length) toast(`Could not ${kind} ${failed.map(([, j]) => `#${j.id}`).join(", ")}: ${failed[0][0].reason.message}`, { error: true });
    else toast(`${jobs.length} job(s): ${kind === "cancel" ? "cancelled" : "deleted"}`);
  }
  const cancelButton = h("button", { type: "button", id: "bulk-cancel", disabled: true, onclick: () => {
    const jobs = chosen().filter((j) => ACTIVE.has(j.status));
    if (jobs.length) bulk("cancel", jobs, api.cancel);
  } }, "Cancel selected");
  const deleteButton = h("button", { type: "button", id: "bulk-delete", class: "danger", disabled: true, onclick: () => {
    const jobs = chosen().filter((j) => !ACTIVE.has(j.status));
    if (!jobs.length || !window.confirm(`Delete ${jobs.length} job(s) and all their results?`)) return;
    bulk("delete", jobs, async (id) => { await api.remove(id); return null; });
  } }, "Delete selected");

  const stamp = () => new Date().toISOString().slice(0, 19).replace(/[:T]/g, "-");
  const exportCsv = h("button", { type: "button", id: "export-jobs-csv", onclick: () => {
    // scenarios: the names ("step+circle"), scenario_specs: the specs as JSON (never "[object Object]")
    const rows = visible.map((j) => ({ ...j, scenarios: scenarioNames(j).join("+"), scenario_specs: JSON.stringify(j.scenarios ?? []) }));
    download(`jobs-${stamp()}.csv`, toCsv(EXPORT_COLUMNS, rows), "text/csv");
  } }, "Export CSV");
  const exportJson = h("button", { type: "button", id: "export-jobs-json", onclick: () => {
    download(`jobs-${stamp()}.json`, JSON.stringify(visible, null, 2), "application/json");
  } }, "Export JSON");

  return {
    el: [h("div", { class: "row spread" }, h("h1", {}, "Jobs"),
      h("div", { class: "row" }, compareButton, compareExperiment, h("a", { class: "button", href: "#/new" }, "New job"))),
    h("div", { class: "row spread", id: "jobs-actions" },
      h("div", { class: "row", role: "group", "aria-label": "Selected jobs" }, cancelButton, deleteButton),
      h("div", { class: "row", role: "group", "aria-label": "Export the jobs shown" }, exportCsv, exportJson))],
    render(shown) {
      visible = shown;
      compareExperiment.hidden = !ctx.state.experiment;
      compareExperiment.setAttribute("href", `#/compare?experiment=${ctx.state.experiment}`);
      this.selection();
    },
    selection() {
      const jobs = chosen();
      const n = jobs.length;
      compareButton.disabled = n < 1;
      compareButton.textContent = n ? `Compare selected (${n})` : "Compare selected";
      const active = jobs.filter((j) => ACTIVE.has(j.status)).length;
      cancelButton.disabled = !active;
      cancelButton.textContent = active ? `Cancel selected (${active})` : "Cancel selected";
      deleteButton.disabled = n - active < 1;
      deleteButton.textContent = n - active ? `Delete selected (${n - active})` : "Delete selected";
    },
  };
}

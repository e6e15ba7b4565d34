/**
 * Experiments: every batch with its jobs' states; rename it, keep notes on it, open its jobs or
 * its comparison, delete it with its jobs. One card per experiment (panel `experimentCard`), so
 * the page fits a phone as well as a desktop.
 *
 * Adding a panel: write `<name>Panel(ctx) → {el, ...hooks}` and put it in EXPERIMENTS_PANELS;
 * `ctx` holds `experiments` (as /api/experiments lists them) and `emit`. Hook: `deleted(id)`.
 */

import { api } from "../api.js";
import { fill, h, toast } from "../dom.js";
import { dateTime, STATUSES } from "../format.js";
import { mountPanels } from "../panels.js";
import { statusBadge } from "../jobui.js";

function experimentCard(ctx, exp) {
  const nameInput = h("input", { type: "text", id: `exp-name-${exp.id}`, value: exp.name || "", maxlength: 200, required: true,
    "aria-label": `Name of experiment ${exp.id}` });
  const notes = h("textarea", { id: `exp-notes-${exp.id}`, rows: 2, maxlength: 10000, "aria-label": `Notes on experiment ${exp.id}` }, exp.notes || "");
  const error = h("span", { class: "field-error", role: "alert" });
  const title = h("h2", { id: `h-exp-${exp.id}` }, `#${exp.id} ${exp.name || ""}`);
  const save = async (body, what) => {
    error.textContent = "";
    try {
      const updated = await api.updateExperiment(exp.id, body);
      Object.assign(exp, updated);
      fill(title, `#${exp.id} ${exp.name || ""}`);
      toast(`Experiment ${exp.id}: ${what} saved`);
    } catch (err) {
      error.textContent = err.message;
    }
  };
  const counts = STATUSES.filter((s) => exp.status_counts?.[s]).map((s) => h("span", { class: "row" }, statusBadge(s), `× ${exp.status_counts[s]}`));
  const n = exp.job_ids?.length ?? 0;
  const card = h("section", { class: "card experiment", dataset: { experimentId: exp.id }, "aria-labelledby": `h-exp-${exp.id}` },
    h("div", { class: "row spread" }, title, h("span", { class: "hint" }, `created ${dateTime(exp.created_at)}${exp.preset ? ` · preset ${exp.preset}` : ""}`)),
    h("p", { class: "row" }, `${n} job(s)`, counts),
    h("form", { class: "row", onsubmit: (e) => { e.preventDefault(); save({ name: nameInput.value.trim() }, "name"); } },
      h("label", { for: nameInput.id }, "Name"), nameInput, h("button", { type: "submit", dataset: { action: "rename" } }, "Rename")),
    h("form", { class: "stack", onsubmit: (e) => { e.preventDefault(); save({ notes: notes.value }, "notes"); } },
      h("label", { for: notes.id }, "Notes"), notes, h("button", { type: "submit", dataset: { action: "save-notes" } }, "Save notes")),
    error,
    h("div", { class: "row" },
      h("a", { class: "button", href: `#/jobs?experiment=${exp.id}` }, "Its jobs"),
      h("a", { class: "button primary", href: `#/compare?experiment=${exp.id}` }, "Open its comparison"),
      h("button", { type: "button", class: "danger", dataset: { action: "delete" }, onclick: async () => {
        if (!window.confirm(`Delete experiment ${exp.id} “${exp.name}” and its ${n} job(s) with all their results?`)) return;
        try {
          await api.removeExperiment(exp.id);
          toast(`Experiment ${exp.id} deleted with its ${n} job(s)`);
          ctx.emit("deleted", exp.id);
        } catch (err) {
          error.textContent = err.status === 409 ? `${err.message}: cancel them first (Jobs page, “Cancel selected”).` : err.message;
        }
      } }, "Delete with its jobs")));
  return card;
}

function listPanel(ctx) {
  const list = h("div", { id: "experiments-list" });
  const render = () => fill(list, ctx.experiments.length ? ctx.experiments.map((e) => experimentCard(ctx, e))
    : h("p", { class: "empty" }, "No experiments yet. Queue one from New job → Experiment (batch)."));
  render();
  return {
    el: list,
    deleted(id) {
      ctx.experiments = ctx.experiments.filter((e) => e.id !== id);
      render();
    },
  };
}

export const EXPERIMENTS_PANELS = [listPanel];

export async function mount(root) {
  const ctx = { experiments: await api.experiments() };
  const page = mountPanels(EXPERIMENTS_PANELS, ctx);
  fill(root, h("div", { class: "row spread" }, h("h1", {}, "Experiments"), h("a", { class: "button", href: "#/new" }, "New experiment")), page.els);
  return () => page.destroy();
}

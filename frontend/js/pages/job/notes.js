/** Job page panel: label, tags and notes, editable at any time (PATCH /api/jobs/{id}). */

import { api } from "../../api.js";
import { h, toast } from "../../dom.js";
import { parseTags } from "../../format.js";

export function notesPanel(ctx) {
  const label = h("input", { id: "job-label", type: "text", maxlength: 200, autocomplete: "off" });
  const tags = h("input", { id: "job-tags", type: "text", autocomplete: "off", placeholder: "e.g. baseline, windy", "aria-describedby": "job-tags-hint" });
  const notes = h("textarea", { id: "job-notes", rows: 3, maxlength: 10000 });
  const error = h("span", { class: "field-error", id: "job-notes-error", role: "alert" });
  const save = h("button", { type: "submit", id: "save-notes", class: "primary" }, "Save");
  const form = h("form", { class: "card notes-form", id: "job-notes-form", "aria-labelledby": "h-notes", onsubmit: async (e) => {
    e.preventDefault();
    error.textContent = "";
    save.disabled = true;
    try {
      const job = await api.annotate(ctx.id, { label: label.value.trim(), tags: parseTags(tags.value), notes: notes.value });
      dirty = false;
      ctx.applyJob(job);
      toast(`Job ${ctx.id}: label, tags and notes saved`);
    } catch (err) {
      error.textContent = err.message;
    } finally {
      save.disabled = false;
    }
  } },
  h("h2", { id: "h-notes" }, "Label, tags and notes"),
  h("div", { class: "form-grid" },
    h("div", { class: "field" }, h("label", { for: "job-label" }, "Label"), label),
    h("div", { class: "field" }, h("label", { for: "job-tags" }, "Tags"), tags,
      h("p", { class: "hint", id: "job-tags-hint" }, "Comma-separated; searchable on the Jobs page."))),
  h("div", { class: "field" }, h("label", { for: "job-notes" }, "Notes"), notes),
  h("div", { class: "row" }, save, error));

  let dirty = false;
  form.addEventListener("input", () => { dirty = true; });
  const show = (job) => {
    label.value = job.label || "";
    tags.value = (job.tags || []).join(", ");
    notes.value = job.notes || "";
    dirty = false;
  };
  return {
    el: form,
    job(job) {
      if (!dirty) show(job); // a pushed update must not overwrite what the user is typing
    },
  };
}

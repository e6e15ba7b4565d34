/** Pieces of a job shown on more than one page: status badge, progress, actions. */

import { api } from "./api.js";
import { h, toast } from "./dom.js";
import { ACTIVE, duration, RETRYABLE, statusSymbol, wallSeconds } from "./format.js";

export function statusBadge(status) {
  return h("span", { class: "status", dataset: { status } },
    h("span", { "aria-hidden": "true" }, statusSymbol(status)), status);
}

/** The progress of a job as {value, max, text, time}, from a job object or a progress event. */
export function progressOf(job) {
  const max = job.iterations || 1;
  const value = Math.min(job.iteration ?? 0, max);
  const pct = Math.round((100 * value) / max);
  let time = `${duration(wallSeconds(job))} elapsed`;
  if (job.status === "running" || (job.status === undefined && value < max)) {
    time += job.eta_s !== null && job.eta_s !== undefined ? ` · ${duration(job.eta_s)} left` : " · estimating…";
  }
  if (job.status === "queued") time = "waiting for a worker";
  return { value, max, pct, text: `${value} / ${max}`, time };
}

/** A <progress> with its numbers beside it, labelled for screen readers. */
export function progressBar(job) {
  const p = progressOf(job);
  const bar = h("progress", { max: p.max, value: p.value, "aria-label": `job ${job.id} progress`, dataset: { jobId: job.id } });
  bar.setAttribute("value", String(p.value));
  return h("span", { class: "progress-wrap" }, bar, h("span", { class: "progress-text" }, `${p.text} (${p.pct} %)`));
}

/** Put new numbers into an existing progressBar() without rebuilding it (keeps focus, no flicker). */
export function updateProgressBar(wrap, job) {
  const p = progressOf(job);
  const bar = wrap.querySelector("progress");
  bar.max = p.max;
  bar.setAttribute("value", String(p.value));
  wrap.querySelector(".progress-text").textContent = `${p.text} (${p.pct} %)`;
}

/**
 * Cancel / retry / delete buttons for what the job's status allows. `onChange(kind, result)` runs
 * after the server agreed (the SSE stream also reports it to every other page).
 */
export function actionButtons(job, onChange = () => {}, { small = true } = {}) {
  const cls = small ? "small" : "";
  const buttons = [];
  const run = async (kind, fn) => {
    try {
      const result = await fn();
      onChange(kind, result);
    } catch (err) {
      toast(`Could not ${kind} job ${job.id}: ${err.message}`, { error: true });
    }
  };
  if (ACTIVE.has(job.status)) {
    buttons.push(h("button", { type: "button", class: cls, "aria-label": `Cancel job ${job.id}`, dataset: { action: "cancel" },
      onclick: () => run("cancel", async () => { const r = await api.cancel(job.id); toast(`Job ${job.id} cancelled`); return r; }) },
    "Cancel"));
  }
  if (RETRYABLE.has(job.status)) {
    buttons.push(h("button", { type: "button", class: cls, "aria-label": `Retry job ${job.id}`, dataset: { action: "retry" },
      onclick: () => run("retry", async () => { const r = await api.retry(job.id); toast(`Job ${job.id} retried as job ${r.id}`); return r; }) },
    "Retry"));
  }
  if (!ACTIVE.has(job.status)) {
    buttons.push(h("button", { type: "button", class: `${cls} danger`, "aria-label": `Delete job ${job.id}`, dataset: { action: "delete" },
      onclick: () => {
        if (!window.confirm(`Delete job ${job.id} and all its results?`)) return;
        run("delete", async () => { await api.remove(job.id); toast(`Job ${job.id} deleted`); return null; });
      } },
    "Delete"));
  }
  return h("span", { class: "row" }, buttons);
}

export function budgetText(job) {
  return `${job.population} × ${job.iterations}`;
}

/** Job page panel: title, status badge, live progress, the actions and the error of a failed run. */

import { fill, h } from "../../dom.js";
import { duration, num, scenariosText, wallSeconds } from "../../format.js";
import { actionButtons, progressBar, statusBadge, updateProgressBar } from "../../jobui.js";

export function headerPanel(ctx) {
  const title = h("h1", {});
  const statusEl = h("span", { id: "job-status" });
  const progressEl = h("div", { class: "row", id: "job-progress" });
  const actionsEl = h("div", { class: "row" });
  const errorEl = h("div", { role: "alert" });
  let bar = null;
  let timeEl = null;
  let bestEl = null;

  function timeText(job) {
    if (job.status === "queued") return "waiting for a worker";
    const eta = job.status === "running" ? ` · ${job.eta_s == null ? "estimating…" : `${duration(job.eta_s)} left`}` : "";
    return `${duration(wallSeconds(job))} elapsed${eta}`;
  }

  function render(job) {
    document.title = `Job #${job.id} · quadtune`;
    fill(title, `Job #${job.id} · ${job.algorithm} · ${(job.scenarios || []).length > 1 ? "robust: " : ""}${scenariosText(job)} · seed ${job.seed}`);
    fill(statusEl, statusBadge(job.status));
    bar = progressBar(job);
    timeEl = h("span", { id: "job-time" }, timeText(job));
    bestEl = h("strong", { id: "job-best" }, num(job.best_cost));
    // RK4 steps the finished run integrated (exact early abandoning makes it fewer than a full flight each)
    const steps = job.steps_simulated == null ? null
      : h("span", { id: "job-steps", title: "RK4 steps integrated over the run; flights the optimizer would certainly reject are stopped early (docs/engine.md)" },
        `${job.steps_simulated.toLocaleString("en-US")} RK4 steps`);
    fill(progressEl, bar, timeEl, h("span", {}, "best J = ", bestEl), steps);
    fill(actionsEl, actionButtons(job, (kind, result) => {
      if (kind === "delete") location.hash = "#/jobs";
      else if (kind === "retry" && result?.id) location.hash = `#/jobs/${result.id}`;
      else if (result) ctx.applyJob(result);
    }, { small: false }), h("a", { class: "button", href: `#/new?from=${job.id}` }, "Edit & resubmit"));
    fill(errorEl, job.error ? h("div", { class: "card form-errors" }, h("strong", {}, "Error: "), h("pre", { class: "config" }, job.error)) : null);
  }

  return {
    el: [h("div", { class: "row spread" }, title, statusEl), h("div", { class: "row spread card" }, progressEl, actionsEl), errorEl],
    job: render,
    progress() {
      const job = ctx.job;
      fill(statusEl, statusBadge(job.status));
      if (bar) updateProgressBar(bar, job);
      timeEl.textContent = timeText(job);
      bestEl.textContent = num(job.best_cost);
    },
  };
}

/** Job page panel: the run's configuration, in words and as the full JSON. */

import { fill, h } from "../../dom.js";
import { dateTime, scenariosText } from "../../format.js";

/** "12 000 evaluations so far" while it runs, the final count once it has ended. */
function evaluationsText(job) {
  if (job.status === "queued") return "not started";
  const n = job.evaluations ?? 0;
  if (job.status === "running") return n ? `${n.toLocaleString()} evaluations so far` : "first iteration running";
  return `${n.toLocaleString()} evaluations`;
}

export function configPanel(ctx) {
  const el = h("section", { class: "card", "aria-labelledby": "h-config" });
  const evals = h("span", { id: "job-evaluations" });
  return {
    el,
    progress() { evals.textContent = evaluationsText(ctx.job); },
    job(job) {
      evals.textContent = evaluationsText(job);
      const hyper = Object.entries(job.hyper || {}).map(([k, v]) => `${k} = ${v}`).join(", ") || "none";
      const rows = [
        ["Algorithm", job.algorithm],
        ["Tuning scenario(s)", (job.scenarios || []).length > 1 ? `${scenariosText(job)} (robust: tuned on the mean cost over them)` : scenariosText(job)],
        ["Population × iterations", [`${job.population} × ${job.iterations} (`, evals, ")"]],
        ["Seed", job.seed], ["Wind seeds", job.wind_seeds?.length ? job.wind_seeds.join(", ") : "none (no wind)"],
        ["α (eq. 6)", job.alpha], ["Duration override", job.duration ?? "none"], ["Hyper-parameters", hyper],
        ["Experiment", job.experiment_id ? h("a", { href: `#/compare?experiment=${job.experiment_id}` }, `#${job.experiment_id} (compare)`) : "none"],
        ["Label", job.label || "—"], ["Created", dateTime(job.created_at)], ["Started", dateTime(job.started_at)],
        ["Finished", dateTime(job.finished_at)], ["Attempts", job.attempts ?? "—"], ["Code version", h("code", {}, job.code_version || "—")],
      ];
      fill(el, h("h2", { id: "h-config" }, "Configuration"),
        h("dl", { class: "config" }, rows.map(([k, v]) => [h("dt", {}, k), h("dd", {}, v)])),
        h("details", {}, h("summary", {}, "Full configuration (JSON)"), h("pre", { class: "config" }, JSON.stringify(job.config ?? job, null, 2))));
    },
  };
}

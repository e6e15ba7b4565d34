/** Job page panel: the run's configuration, in words and as the full JSON. */

import { fill, h } from "../../dom.js";
import { dateTime } from "../../format.js";

export function configPanel() {
  const el = h("section", { class: "card", "aria-labelledby": "h-config" });
  return {
    el,
    job(job) {
      const hyper = Object.entries(job.hyper || {}).map(([k, v]) => `${k} = ${v}`).join(", ") || "none";
      const rows = [
        ["Algorithm", job.algorithm], ["Tuning scenario(s)", (job.scenarios || []).map((s) => JSON.stringify(s)).join("; ") || job.scenario],
        ["Population × iterations", `${job.population} × ${job.iterations} (${job.evaluations ?? 0} evaluations so far)`],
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

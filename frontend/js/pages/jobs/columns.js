/**
 * Jobs page: the columns a user can add to the table (the column chooser), any field of a job's
 * configuration or result the job object carries: hyper-parameters (`hyper.<name>` of every
 * algorithm in /api/meta), α, duration, wind seeds, evaluations, RK4 steps, tuning-loop time,
 * experiment, engine and code version. The choice lives in the URL (`cols=hyper.gamma,alpha`), so
 * a view with its columns can be shared. Per-flight metrics (RMSE, …) are not in the job object and
 * so not offered here: the job page and the compare page show them.
 */

import { num } from "../../format.js";

const FIXED = [
  { key: "alpha", label: "α (eq. 6)", num: true, value: (j) => j.alpha },
  { key: "duration", label: "Duration (s)", num: true, value: (j) => j.duration },
  { key: "wind_seeds", label: "Wind seeds", value: (j) => (j.wind_seeds || []).join(" ") },
  { key: "evaluations", label: "Evaluations", num: true, value: (j) => j.evaluations },
  { key: "steps_simulated", label: "RK4 steps", num: true, value: (j) => j.steps_simulated },
  { key: "tuning_s", label: "Tuning loop (s)", num: true, value: (j) => j.tuning_s },
  { key: "experiment_id", label: "Experiment", num: true, value: (j) => j.experiment_id },
  { key: "engine_version", label: "Engine", num: true, value: (j) => j.engine_version },
  { key: "code_version", label: "Code version", value: (j) => j.code_version },
];

/** Every column that can be chosen, given /api/meta (null: the fixed ones only). */
export function optionalColumns(metaInfo) {
  const hyper = new Set();
  for (const a of Object.values(metaInfo?.algorithms || {})) for (const k of Object.keys(a.defaults || {})) hyper.add(k);
  return [...FIXED, ...[...hyper].sort().map((k) => ({ key: `hyper.${k}`, label: `hyper ${k}`, num: true, value: (j) => j.hyper?.[k] }))];
}

/** The chosen columns, in the order of `state.cols` ("a,b"), unknown keys dropped. */
export function chosenColumns(state, metaInfo) {
  const all = optionalColumns(metaInfo);
  return (state.cols || "").split(",").map((k) => all.find((c) => c.key === k)).filter(Boolean);
}

/** A cell's text: numbers through format.num, empty values as "—". */
export function cellText(col, job) {
  const v = col.value(job);
  if (v === null || v === undefined || v === "") return "—";
  return col.num && typeof v === "number" ? num(v) : String(v);
}

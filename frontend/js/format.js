/** Number, time and status formatting shared by the pages. */

/**
 * Job statuses. Which statuses exist, their order and which are finished, active or retryable are
 * the server's (quadtune.store.status.JobStatus through /api/meta `job_statuses`): `useStatuses`
 * fills these in place before the router mounts a page, so importers always see the server's list.
 * The dashboard keeps only the presentation: a symbol per status name.
 */
export const STATUSES = [];
export const FINISHED = new Set();
export const ACTIVE = new Set();
export const RETRYABLE = new Set();

const STATUS_SYMBOLS = { queued: "○", running: "◐", succeeded: "✓", failed: "✗", cancelled: "⊘" };
/** Shown for a status the server has and this dashboard has no symbol for (a newer server). */
export const UNKNOWN_STATUS_SYMBOL = "?";

/** Take the status list and groups from /api/meta's `job_statuses`; warn about any without a symbol. */
export function useStatuses(statuses) {
  STATUSES.splice(0, STATUSES.length, ...statuses.all);
  for (const [set, names] of [[FINISHED, statuses.finished], [ACTIVE, statuses.active], [RETRYABLE, statuses.retryable]]) {
    set.clear();
    for (const name of names) set.add(name);
  }
  const unknown = STATUSES.filter((s) => !(s in STATUS_SYMBOLS));
  if (unknown.length) console.warn(`quadtune dashboard: no symbol for job status(es) ${unknown.join(", ")}; showing "${UNKNOWN_STATUS_SYMBOL}"`);
}

export function statusSymbol(status) {
  return STATUS_SYMBOLS[status] ?? UNKNOWN_STATUS_SYMBOL;
}

/** A number with `digits` significant digits; "—" for null/undefined/NaN. */
export function num(value, digits = 4) {
  if (value === null || value === undefined || Number.isNaN(value)) return "—";
  if (typeof value !== "number") return String(value);
  if (value === 0) return "0";
  const abs = Math.abs(value);
  if (abs >= 1e6 || abs < 1e-4) return value.toExponential(digits - 1);
  return Number(value.toPrecision(digits)).toString();
}

/** A gain (or a bound) with a fixed 4 decimals: the gains table reads like the paper's. */
export function gain(value) {
  return value === null || value === undefined ? "—" : value.toFixed(4);
}

/** Seconds as "1 h 02 min", "3 min 05 s" or "12.3 s". */
export function duration(seconds) {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return "—";
  const s = Math.max(0, seconds);
  if (s < 60) return `${s.toFixed(s < 10 ? 1 : 0)} s`;
  const m = Math.floor(s / 60);
  if (m < 60) return `${m} min ${String(Math.round(s - m * 60)).padStart(2, "0")} s`;
  const hh = Math.floor(m / 60);
  return `${hh} h ${String(m - hh * 60).padStart(2, "0")} min`;
}

/**
 * A job's wall time in seconds: from its start to its end, to now while it runs (the server's
 * `elapsed_s`, quadtune.store.serialize.wall_s, counted on here between updates). `tuning_s` is the
 * tuning loop's share.
 */
export function wallSeconds(job, now = Date.now()) {
  if (job.status === "running" && job.started_at) return Math.max(0, (now - Date.parse(job.started_at)) / 1000);
  return job.elapsed_s || job.tuning_s || 0;
}

export function dateTime(iso) {
  if (!iso) return "—";
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString();
}

export function windLabel(wind) {
  return wind ? "with wind" : "no wind";
}

export function scenarioName(spec) {
  if (!spec) return "—";
  return typeof spec === "string" ? spec : spec.type || JSON.stringify(spec);
}

/**
 * The tuning scenario(s) of a job by name: a robust job (several scenarios, tuned on their mean
 * cost) lists all of them, not just the first.
 */
export function scenarioNames(job) {
  const list = job.scenarios && job.scenarios.length ? job.scenarios : [job.scenario];
  return list.map(scenarioName);
}
export function scenariosText(job) {
  return scenarioNames(job).join(" + ");
}

/**
 * Names and units of the evaluation metrics (the flat names of quadtune.metrics). e is the 3-D
 * position error in metres, so RMSE and MAE are in m, IAE = ∫|e| dt in m·s, ITAE = ∫t|e| dt in
 * m·s²; control effort ∫(U_z − mg)² + U_φ² + U_θ² + U_ψ² dt adds a force term (N²·s) and torque
 * terms ((N·m)²·s), labelled by its force part.
 */
const METRICS = {
  rmse: ["RMSE", "m"], mae: ["MAE", "m"], iae: ["IAE", "m·s"], itae: ["ITAE", "m·s²"], control_effort: ["Control effort", "N²·s"],
};
const STEP_METRICS = {
  overshoot_pct: ["Overshoot", "%"], settling_time_s: ["Settling (2 %)", "s"], settling_time_5pct_s: ["Settling (5 %)", "s"],
  rise_time_s: ["Rise", "s"], steady_state_error: ["SS error", "m"],
};
const STEP_RE = /^(overshoot_pct|settling_time_5pct_s|settling_time_s|rise_time_s|steady_state_error)_(x|y|z)$/;

/** [name, unit] of a metric ("settling_time_s_x" → ["Settling (2 %) x", "s"]); unit "" if unknown. */
export function metricParts(name) {
  if (METRICS[name]) return METRICS[name];
  const m = name.match(STEP_RE);
  if (!m) return [name, ""];
  const [base, unit] = STEP_METRICS[m[1]];
  return [`${base} ${m[2]}`, unit];
}
export function metricUnit(name) {
  return metricParts(name)[1];
}
/** A metric's header: its name with the unit, "RMSE (m)". */
export function metricLabel(name) {
  const [label, unit] = metricParts(name);
  return unit ? `${label} (${unit})` : label;
}

/** Parse "0-4, 7, 9" into [0,1,2,3,4,7,9]; throws Error with a user-facing message. */
export function parseIntList(text) {
  const out = [];
  const trimmed = String(text || "").trim();
  if (!trimmed) return out;
  for (const part of trimmed.split(/[\s,]+/).filter(Boolean)) {
    const range = part.match(/^(\d+)\s*[-–]\s*(\d+)$/);
    if (range) {
      const a = Number(range[1]);
      const b = Number(range[2]);
      if (b < a) throw new Error(`range ${part} runs backwards`);
      if (b - a > 10000) throw new Error(`range ${part} is too long`);
      for (let i = a; i <= b; i++) out.push(i);
    } else if (/^\d+$/.test(part)) {
      out.push(Number(part));
    } else {
      throw new Error(`"${part}" is not a whole number or a range like 0-9`);
    }
  }
  return [...new Set(out)];
}

/** "a, b ,c" → ["a", "b", "c"] (tags are typed as a comma list). */
export function parseTags(text) {
  return String(text || "").split(",").map((t) => t.trim()).filter(Boolean);
}

function csvCell(v) {
  if (v === null || v === undefined) return "";
  const s = Array.isArray(v) ? v.map((x) => (x && typeof x === "object" ? JSON.stringify(x) : x)).join(" ")
    : typeof v === "object" ? JSON.stringify(v) : String(v);
  return /[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

/** Rows of objects → CSV text (RFC 4180 quoting), columns in `columns` order. */
export function toCsv(columns, rows) {
  return `${[columns.join(","), ...rows.map((r) => columns.map((c) => csvCell(r[c])).join(","))].join("\n")}\n`;
}

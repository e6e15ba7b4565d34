/** The REST API of docs/api.md, one function per endpoint, errors as ApiError. */

const TOKEN_KEY = "quadtune.apiToken";

export function getToken() {
  try { return localStorage.getItem(TOKEN_KEY) || ""; } catch { return ""; }
}
export function setToken(token) {
  try {
    if (token) localStorage.setItem(TOKEN_KEY, token); else localStorage.removeItem(TOKEN_KEY);
  } catch { /* storage disabled: the token lasts for this page only */ }
}

/** An HTTP error with FastAPI's `detail` kept as it came (a string or a list of field errors). */
export class ApiError extends Error {
  constructor(status, detail) {
    super(describe(status, detail));
    this.status = status;
    this.detail = detail;
  }
}

/** No answer at all (server stopped, restarting, network down): status 0, `unreachable` true. */
export const UNREACHABLE = "The service is unreachable (no answer from the server)";
export class Unreachable extends ApiError {
  constructor(cause) {
    super(0, UNREACHABLE);
    this.unreachable = true;
    this.cause = cause;
  }
}

function describe(status, detail) {
  if (typeof detail === "string") return detail;
  if (Array.isArray(detail)) return detail.map((d) => `${(d.loc || []).filter((x) => x !== "body").join(".")}: ${d.msg}`).join("; ");
  return `HTTP ${status}`;
}

/**
 * Field errors of a 422: [{path: ["lower", 3], field: "lower.3", msg}], with the "body" prefix
 * dropped so the form can put each message beside its field.
 */
export function fieldErrors(error) {
  if (!(error instanceof ApiError) || !Array.isArray(error.detail)) return [];
  return error.detail.map((d) => {
    const path = (d.loc || []).filter((x, i) => !(i === 0 && (x === "body" || x === "query")));
    return { path, field: path.join("."), msg: d.msg || String(d) };
  });
}

async function request(path, { method = "GET", body, query } = {}) {
  const headers = { Accept: "application/json" };
  const init = { method, headers };
  if (body !== undefined) {
    headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  const token = getToken();
  if (token && method !== "GET") headers.Authorization = `Bearer ${token}`;
  let url = path;
  if (query) {
    const q = new URLSearchParams();
    for (const [k, v] of Object.entries(query)) if (v !== undefined && v !== null && v !== "") q.set(k, v);
    const s = q.toString();
    if (s) url += `?${s}`;
  }
  let response;
  try {
    response = await fetch(url, init);
  } catch (err) {
    throw new Unreachable(err); // fetch rejects only when no HTTP answer came back
  }
  if (response.status === 204) return null;
  let text;
  try { text = await response.text(); } catch (err) { throw new Unreachable(err); }
  let data = null;
  if (text) {
    try { data = JSON.parse(text); } catch { data = text; }
  }
  if (!response.ok) throw new ApiError(response.status, data && typeof data === "object" && "detail" in data ? data.detail : data);
  return data;
}

export const api = {
  info: () => request("/api/info"),
  meta: () => request("/api/meta"),
  estimate: () => request("/api/estimate"),
  jobs: (query) => request("/api/jobs", { query }),
  job: (id) => request(`/api/jobs/${id}`),
  createJob: (body) => request("/api/jobs", { method: "POST", body }),
  cancel: (id) => request(`/api/jobs/${id}/cancel`, { method: "POST" }),
  retry: (id) => request(`/api/jobs/${id}/retry`, { method: "POST" }),
  remove: (id) => request(`/api/jobs/${id}`, { method: "DELETE" }),
  annotate: (id, body) => request(`/api/jobs/${id}`, { method: "PATCH", body }),
  convergence: (id) => request(`/api/jobs/${id}/convergence`),
  evaluations: (id) => request(`/api/jobs/${id}/evaluations`),
  trajectory: (id, scenario, wind) => request(`/api/jobs/${id}/trajectory`, { query: { scenario, wind: wind ? "true" : "false" } }),
  analysis: (id) => request(`/api/jobs/${id}/analysis`),
  startRobustness: (id, body) => request(`/api/jobs/${id}/robustness`, { method: "POST", body }),
  robustnessStudy: (id, studyId) => request(`/api/jobs/${id}/robustness/${studyId}`),
  startCrosscheck: (id, body) => request(`/api/jobs/${id}/crosscheck`, { method: "POST", body }),
  experiments: () => request("/api/experiments"),
  experiment: (id) => request(`/api/experiments/${id}`),
  createExperiment: (body) => request("/api/experiments", { method: "POST", body }),
  updateExperiment: (id, body) => request(`/api/experiments/${id}`, { method: "PATCH", body }),
  removeExperiment: (id) => request(`/api/experiments/${id}`, { method: "DELETE" }),
  comparison: (experimentId) => request(`/api/experiments/${experimentId}/comparison`),
  compare: (jobIds) => request("/api/compare", { query: { jobs: jobIds.join(",") } }),
  compareTransfer: (jobIds) => request("/api/compare/transfer", { query: { jobs: jobIds.join(",") } }),
};

/** Cached /api/meta and /api/info: both are fixed for the life of a server process. */
let metaPromise = null;
let infoPromise = null;
export function meta() {
  metaPromise ??= api.meta().catch((e) => { metaPromise = null; throw e; });
  return metaPromise;
}
export function info() {
  infoPromise ??= api.info().catch((e) => { infoPromise = null; throw e; });
  return infoPromise;
}

export function viewerUrl(jobIds, scenario, wind) {
  const ids = Array.isArray(jobIds) ? jobIds.join(",") : jobIds;
  return `/viewer?jobs=${encodeURIComponent(ids)}&scenario=${encodeURIComponent(scenario)}&wind=${wind ? 1 : 0}`;
}

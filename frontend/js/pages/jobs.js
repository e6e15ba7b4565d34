/**
 * Jobs: every job with its live progress, as a list of panels (frontend/js/panels.js): toolbar
 * (compare, bulk cancel/delete, export), filters, table. Filters and sort order are kept in the URL. The list is loaded once; after that the SSE stream keeps it current (new jobs,
 * status changes, per-iteration progress, deletions) with no reload. Filters and sorting run in the
 * browser over the loaded jobs, so a pushed update lands in place.
 *
 * Adding a panel: write `pages/jobs/<name>.js` exporting `<name>Panel(ctx) → {el, ...hooks}` and put
 * it in JOBS_PANELS. `ctx` holds `jobs` (Map id → job), `selected` (Set of ids), `state` (filters and
 * sort), `total`, `metaInfo`, `experiments`, `highlight`, `refresh()`, `loadMore()`,
 * `afterAction(id, kind, result)` and `emit`. Hooks the page calls:
 * - `render(visible)`: the filtered, sorted jobs, after every change;
 * - `selection()`: the set of ticked jobs changed;
 * - `changed(job)`: a job object changed (pushed or answered); `progress(job)`: its live numbers;
 * - `deleted(id)`: a job is gone; `mounted()`: once, after the first render.
 */

import { api, meta } from "../api.js";
import { fill, toast } from "../dom.js";
import { liveState, onEvent } from "../events.js";
import { mountPanels } from "../panels.js";
import { filtersPanel, matches } from "./jobs/filters.js";
import { comparator, tablePanel } from "./jobs/table.js";
import { toolbarPanel } from "./jobs/toolbar.js";

export const JOBS_PANELS = [toolbarPanel, filtersPanel, tablePanel];

const PAGE = 500;
const DEFAULTS = { status: "", algorithm: "", scenario: "", experiment: "", text: "", sort: "id", dir: "desc" };
const PARAM = { text: "q" }; // URL parameter names that differ from the state's
// Filters and sort live in the URL (a view can be shared or bookmarked); without any in the URL,
// the last ones of this session apply.
const state = { ...DEFAULTS };

function readQuery(query) {
  const keys = Object.keys(DEFAULTS);
  if (!keys.some((k) => query.has(PARAM[k] || k))) return;
  for (const k of keys) state[k] = query.get(PARAM[k] || k) ?? DEFAULTS[k];
  state.text = state.text.trim().toLowerCase();
  if (!["asc", "desc"].includes(state.dir)) state.dir = DEFAULTS.dir;
}

function hashOf(highlight) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(state)) if (v !== DEFAULTS[k]) q.set(PARAM[k] || k, v);
  if (highlight) q.set("highlight", highlight);
  const s = q.toString();
  return `#/jobs${s ? `?${s}` : ""}`;
}

export async function mount(root, _params, query) {
  readQuery(query);
  // Subscribe before loading, so nothing pushed while the list loads is lost; replay it afterwards.
  let ready = false;
  const pending = [];
  const handlers = {};
  const offs = ["job", "progress", "deleted"].map((type) => onEvent(type, (data) => {
    if (ready) handlers[type](data); else pending.push([type, data]);
  }));
  let lastState = liveState();

  let metaInfo;
  let first;
  let experiments;
  try {
    [metaInfo, first, experiments] = await Promise.all([
      meta().catch(() => null),
      api.jobs({ limit: PAGE }),
      api.experiments().catch(() => []),
    ]);
  } catch (err) {
    offs.forEach((off) => off());
    throw err;
  }

  const ctx = {
    jobs: new Map(first.items.map((j) => [j.id, j])),
    selected: new Set(),
    state,
    total: first.total,
    metaInfo,
    firstPage: first.items,
    experiments,
    highlight: Number(query.get("highlight")) || null,
    refresh,
    loadMore,
    afterAction,
  };
  const page = mountPanels(JOBS_PANELS, ctx);
  fill(root, page.els);

  function refresh() {
    const visible = [...ctx.jobs.values()].filter((j) => matches(state, j)).sort(comparator(state));
    page.emit("render", visible);
    const hash = hashOf(ctx.highlight);
    if (location.hash !== hash) history.replaceState(null, "", hash); // no hashchange: the page stays
  }

  async function loadMore() {
    try {
      const older = await api.jobs({ limit: PAGE, offset: ctx.jobs.size });
      ctx.total = older.total;
      for (const j of older.items) if (!ctx.jobs.has(j.id)) ctx.jobs.set(j.id, j);
      refresh();
    } catch (err) {
      toast(`Could not load more jobs: ${err.message}`, { error: true });
    }
  }

  /** Apply what the server answered at once; the pushed event that follows changes nothing more. */
  function afterAction(id, kind, result) {
    if (kind === "delete") onDeleted({ job_id: id });
    else if (result && result.id) upsert(result);
  }

  function upsert(job) {
    const known = ctx.jobs.get(job.id);
    ctx.jobs.set(job.id, { ...known, ...job });
    page.emit("changed", ctx.jobs.get(job.id));
    if (!known) ctx.total += 1;
    refresh();
  }

  function onProgress(p) {
    const job = ctx.jobs.get(p.job_id);
    if (!job) return;
    Object.assign(job, { iteration: p.iteration, iterations: p.iterations, best_cost: p.best_cost,
      evaluations: p.evaluations, elapsed_s: p.elapsed_s, eta_s: p.eta_s });
    if (job.status === "queued") job.status = "running";
    page.emit("progress", job);
    if (state.sort === "progress" || state.sort === "best_cost") refresh();
  }

  function onDeleted({ job_id: id }) {
    if (!ctx.jobs.has(id)) return;
    ctx.jobs.delete(id);
    ctx.selected.delete(id);
    page.emit("deleted", id);
    ctx.total = Math.max(0, ctx.total - 1);
    page.emit("selection");
    refresh();
  }

  refresh();
  page.emit("mounted");
  Object.assign(handlers, { job: upsert, progress: onProgress, deleted: onDeleted });
  ready = true;
  for (const [type, data] of pending.splice(0)) handlers[type](data);
  // After the stream was down, events may have been missed: refetch once when it comes back.
  offs.push(onEvent("state", (s) => {
    const back = s === "live" && lastState !== "live";
    lastState = s;
    if (!back) return;
    api.jobs({ limit: PAGE }).then((p) => {
      for (const j of p.items) if (!ctx.jobs.has(j.id) || ctx.jobs.get(j.id).status !== j.status) upsert(j);
    }).catch((err) => toast(`Could not refresh the jobs: ${err.message}`, { error: true }));
  }));
  return () => { offs.forEach((off) => off()); page.destroy(); };
}

/**
 * Jobs: every job with its live progress, as a list of panels (frontend/js/panels.js): toolbar
 * (compare, bulk cancel/delete, export), filters, table. Filters and sort order are kept in the URL. The list is loaded once; after that the SSE stream keeps it current (new jobs,
 * status changes, per-iteration progress, deletions) with no reload (pages/jobs/updates.js). Filters
 * and sorting run in the browser over the loaded jobs, so a pushed update lands in place.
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
import { fill } from "../dom.js";
import { bufferedEvents, liveState, onReconnect } from "../events.js";
import { mountPanels } from "../panels.js";
import { filtersPanel, matches } from "./jobs/filters.js";
import { comparator, tablePanel } from "./jobs/table.js";
import { toolbarPanel } from "./jobs/toolbar.js";
import { jobUpdates, PAGE } from "./jobs/updates.js";

export const JOBS_PANELS = [toolbarPanel, filtersPanel, tablePanel];

const DEFAULTS = { status: "", algorithm: "", scenario: "", experiment: "", text: "", filter: "", cols: "", sort: "id", dir: "desc" };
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

/** What the page shows first: /api/meta and the experiments (both optional) and the newest jobs. */
async function loadFirst() {
  const [metaInfo, first, experiments] = await Promise.all([
    meta().catch(() => null),
    api.jobs({ limit: PAGE }),
    api.experiments().catch(() => []),
  ]);
  return { metaInfo, first, experiments };
}

/** The page's shared state (the keys the header lists), its updates wired in as ctx's methods. */
function pageContext({ metaInfo, first, experiments }, query) {
  const ctx = {
    jobs: new Map(first.items.map((j) => [j.id, j])),
    selected: new Set(),
    state,
    total: first.total,
    metaInfo,
    firstPage: first.items,
    experiments,
    highlight: Number(query.get("highlight")) || null,
  };
  const updates = jobUpdates(ctx);
  Object.assign(ctx, { refresh: () => refresh(ctx), loadMore: updates.loadMore, afterAction: updates.afterAction,
    // the table's columns changed: mount the page again from the URL (a hash change), list and all
    remount: () => { location.hash = hashOf(ctx.highlight); } });
  return { ctx, updates };
}

/** Show the filtered, sorted jobs and put the filters into the URL. */
function refresh(ctx) {
  const visible = [...ctx.jobs.values()].filter((j) => matches(state, j)).sort(comparator(state, ctx.metaInfo));
  ctx.emit("render", visible);
  const hash = hashOf(ctx.highlight);
  if (location.hash !== hash) history.replaceState(null, "", hash); // no hashchange: the page stays
}

export async function mount(root, _params, query) {
  readQuery(query);
  // Subscribe before loading, so nothing pushed while the list loads is lost; replayed by start().
  const live = bufferedEvents(["job", "progress", "deleted"]);
  const lastState = liveState();
  let loaded;
  try {
    loaded = await loadFirst();
  } catch (err) {
    live.off();
    throw err;
  }
  const { ctx, updates } = pageContext(loaded, query);
  const page = mountPanels(JOBS_PANELS, ctx);
  fill(root, page.els);
  ctx.refresh();
  page.emit("mounted");
  live.start({ job: updates.upsert, progress: updates.progress, deleted: updates.deleted });
  const offReconnect = onReconnect(lastState, updates.resync);
  return () => { live.off(); offReconnect(); page.destroy(); };
}

/**
 * Jobs: every job with its live progress. The list is loaded once; after that the SSE stream
 * keeps it current (new jobs, status changes, per-iteration progress, deletions) with no reload.
 * Filters and sorting run in the browser over the loaded jobs, so a pushed update lands in place.
 */

import { api, meta } from "../api.js";
import { fill, h, toast } from "../dom.js";
import { liveState, onEvent } from "../events.js";
import { duration, num, scenarioName, STATUSES } from "../format.js";
import { actionButtons, budgetText, progressBar, statusBadge, updateProgressBar } from "../jobui.js";

const PAGE = 500;
// Filters and sort survive navigation within the session.
const state = { status: "", algorithm: "", scenario: "", experiment: "", text: "", sort: "id", dir: "desc" };

const COLUMNS = [
  { key: "id", label: "#", num: true, value: (j) => j.id },
  { key: "status", label: "Status", value: (j) => STATUSES.indexOf(j.status) },
  { key: "algorithm", label: "Algorithm", value: (j) => j.algorithm },
  { key: "scenario", label: "Scenario", value: (j) => j.scenario },
  { key: "seed", label: "Seed", num: true, value: (j) => j.seed },
  { key: "budget", label: "Budget (pop × iter)", num: true, value: (j) => j.population * j.iterations },
  { key: "best_cost", label: "Best cost J", num: true, value: (j) => j.best_cost ?? Infinity },
  { key: "progress", label: "Progress", value: (j) => (j.iteration || 0) / (j.iterations || 1) },
  { key: "elapsed", label: "Elapsed / remaining", value: (j) => j.elapsed_s ?? 0 },
  { key: "created", label: "Created", value: (j) => j.created_at || "", narrowHide: true },
];

export async function mount(root, _params, query) {
  const jobs = new Map();
  const rows = new Map();
  const selected = new Set();
  const highlight = Number(query.get("highlight")) || null;
  if (query.has("experiment")) state.experiment = query.get("experiment");
  let total = 0;
  // Subscribe before loading, so nothing pushed while the list loads is lost; replay it afterwards.
  let ready = false;
  const pending = [];
  const handlers = {};
  const offs = ["job", "progress", "deleted"].map((type) => onEvent(type, (data) => {
    if (ready) handlers[type](data); else pending.push([type, data]);
  }));
  let lastState = liveState();

  let metaInfo;
  let page;
  let experiments;
  try {
    [metaInfo, page, experiments] = await Promise.all([
      meta().catch(() => null),
      api.jobs({ limit: PAGE }),
      api.experiments().catch(() => []),
    ]);
  } catch (err) {
    offs.forEach((off) => off());
    throw err;
  }
  for (const j of page.items) jobs.set(j.id, j);
  total = page.total;

  const tbody = h("tbody");
  const countEl = h("p", { class: "hint", "aria-live": "polite" });
  const moreButton = h("button", { type: "button", id: "load-more", hidden: true, onclick: () => loadMore() }, "Load older jobs");
  const compareExperiment = h("a", { class: "button", id: "compare-experiment", hidden: !state.experiment,
    href: `#/compare?experiment=${state.experiment}` }, "Compare this experiment");
  const compareButton = h("button", { type: "button", class: "primary", disabled: true, onclick: () => {
    location.hash = `#/compare?jobs=${[...selected].sort((a, b) => a - b).join(",")}`;
  } }, "Compare selected");

  const select = (name, label, options) => {
    const el = h("select", { id: `filter-${name}`, name, onchange: () => {
      state[name] = el.value;
      if (name === "experiment") {
        compareExperiment.hidden = !el.value;
        compareExperiment.setAttribute("href", `#/compare?experiment=${el.value}`);
      }
      render();
    } },
      h("option", { value: "" }, "all"), options.map(([v, t]) => h("option", { value: v }, t)));
    el.value = state[name];
    return h("div", { class: "field" }, h("label", { for: `filter-${name}` }, label), el);
  };
  const algorithms = metaInfo ? Object.keys(metaInfo.algorithms) : [...new Set(page.items.map((j) => j.algorithm))];
  const scenarios = metaInfo ? metaInfo.scenarios : [...new Set(page.items.map((j) => j.scenario))];
  const textInput = h("input", { id: "filter-text", type: "search", value: state.text, placeholder: "label or id",
    oninput: () => { state.text = textInput.value.trim().toLowerCase(); render(); } });

  const headRow = h("tr", {},
    h("th", { scope: "col" }, h("span", { class: "sr-only" }, "Select")),
    COLUMNS.map((c) => {
      const th = h("th", { scope: "col", class: [c.num ? "num" : "", c.narrowHide ? "hide-narrow" : ""].join(" "), dataset: { key: c.key } },
        h("button", { type: "button", class: "sort-button", onclick: () => {
          if (state.sort === c.key) state.dir = state.dir === "asc" ? "desc" : "asc";
          else { state.sort = c.key; state.dir = c.num ? "desc" : "asc"; }
          render();
        } }, c.label));
      return th;
    }),
    h("th", { scope: "col" }, "Actions"));

  fill(root,
    h("div", { class: "row spread" }, h("h1", {}, "Jobs"),
      h("div", { class: "row" }, compareButton, compareExperiment, h("a", { class: "button", href: "#/new" }, "New job"))),
    h("section", { class: "card", "aria-label": "Filters" },
      h("div", { class: "filters" },
        select("status", "Status", STATUSES.map((s) => [s, s])),
        select("algorithm", "Algorithm", algorithms.map((a) => [a, a])),
        select("scenario", "Scenario", scenarios.map((s) => [s, s])),
        select("experiment", "Experiment", experiments.map((e) => [String(e.id), `#${e.id} ${e.name || ""}`])),
        h("div", { class: "field" }, h("label", { for: "filter-text" }, "Search"), textInput))),
    countEl,
    h("div", { class: "table-wrap" }, h("table", { id: "jobs-table", class: "cards" }, h("caption", { class: "sr-only" }, "Jobs"),
      h("thead", {}, headRow), tbody)),
    moreButton);

  function rowFor(job) {
    const check = h("input", { type: "checkbox", "aria-label": `Select job ${job.id} for comparison`, checked: selected.has(job.id),
      onchange: () => { if (check.checked) selected.add(job.id); else selected.delete(job.id); updateCompare(); } });
    const tr = h("tr", { dataset: { jobId: job.id, status: job.status }, class: job.id === highlight ? "highlight" : "" });
    fill(tr,
      h("td", {}, check),
      h("td", { class: "num" }, h("a", { href: `#/jobs/${job.id}`, "aria-label": `Open job ${job.id}` }, `#${job.id}`)),
      h("td", { class: "status-cell", "data-label": "Status" }, statusBadge(job.status)),
      h("td", { "data-label": "Algorithm" }, job.algorithm),
      h("td", { title: JSON.stringify(job.scenarios || job.scenario), "data-label": "Scenario" }, scenarioName(job.scenario),
        (job.scenarios || []).length > 1 ? ` +${job.scenarios.length - 1}` : "",
        (job.wind_seeds || []).length ? h("span", { title: `wind seeds ${job.wind_seeds.join(", ")}` }, " · wind") : ""),
      h("td", { class: "num", "data-label": "Seed" }, job.seed),
      h("td", { class: "num", "data-label": "Budget" }, budgetText(job)),
      h("td", { class: "num best-cost", "data-label": "Best J" }, num(job.best_cost)),
      h("td", { class: "progress-cell", "data-label": "Progress" }, progressBar(job)),
      h("td", { class: "time-cell", "data-label": "Time" }, timeText(job)),
      h("td", { class: "hide-narrow" }, job.created_at ? new Date(job.created_at).toLocaleString() : "—"),
      h("td", { class: "actions" }, actionButtons(job, (kind, result) => afterAction(job.id, kind, result))));
    if (job.error) tr.title = job.error;
    return tr;
  }

  function timeText(job) {
    if (job.status === "queued") return "waiting";
    const left = job.status === "running" ? ` / ${job.eta_s === null || job.eta_s === undefined ? "…" : duration(job.eta_s)}` : "";
    return `${duration(job.elapsed_s)}${left}`;
  }

  /** Apply what the server answered at once; the pushed event that follows changes nothing more. */
  function afterAction(id, kind, result) {
    if (kind === "delete") onDeleted({ job_id: id });
    else if (result && result.id) upsert(result);
  }

  function matches(job) {
    if (state.status && job.status !== state.status) return false;
    if (state.algorithm && job.algorithm !== state.algorithm) return false;
    if (state.scenario && job.scenario !== state.scenario) return false;
    if (state.experiment && String(job.experiment_id) !== state.experiment) return false;
    if (state.text && !(`#${job.id} ${job.label || ""}`.toLowerCase().includes(state.text))) return false;
    return true;
  }

  function render() {
    const col = COLUMNS.find((c) => c.key === state.sort) || COLUMNS[0];
    const sign = state.dir === "asc" ? 1 : -1;
    const visible = [...jobs.values()].filter(matches).sort((a, b) => {
      const va = col.value(a);
      const vb = col.value(b);
      return (va < vb ? -1 : va > vb ? 1 : 0) * sign || (b.id - a.id);
    });
    for (const th of headRow.querySelectorAll("th[data-key]")) {
      if (th.dataset.key === state.sort) th.setAttribute("aria-sort", state.dir === "asc" ? "ascending" : "descending");
      else th.removeAttribute("aria-sort");
    }
    // Keep existing row elements (and whatever has focus inside them) and only reorder.
    const wanted = visible.map((j) => { if (!rows.has(j.id)) rows.set(j.id, rowFor(j)); return rows.get(j.id); });
    const current = [...tbody.children];
    if (current.length !== wanted.length || current.some((tr, i) => tr !== wanted[i])) {
      for (const tr of current) if (!wanted.includes(tr)) tr.remove();
      wanted.forEach((tr, i) => { if (tbody.children[i] !== tr) tbody.insertBefore(tr, tbody.children[i] || null); });
    }
    if (!visible.length) tbody.append(h("tr", { class: "empty-row" }, h("td", { colspan: COLUMNS.length + 2, class: "empty" },
      jobs.size ? "No job matches these filters." : "No jobs yet. Submit one from New job.")));
    else for (const tr of tbody.querySelectorAll("tr.empty-row")) tr.remove();
    countEl.textContent = `${visible.length} shown of ${jobs.size} loaded` + (total > jobs.size ? ` (${total} in all)` : "");
    moreButton.hidden = !(total > jobs.size);
  }

  async function loadMore() {
    moreButton.disabled = true;
    try {
      const older = await api.jobs({ limit: PAGE, offset: jobs.size });
      total = older.total;
      for (const j of older.items) if (!jobs.has(j.id)) jobs.set(j.id, j);
      render();
    } catch (err) {
      toast(`Could not load more jobs: ${err.message}`, { error: true });
    } finally {
      moreButton.disabled = false;
    }
  }

  function updateCompare() {
    compareButton.disabled = selected.size < 1;
    compareButton.textContent = selected.size ? `Compare selected (${selected.size})` : "Compare selected";
  }

  function upsert(job) {
    const known = jobs.get(job.id);
    jobs.set(job.id, { ...known, ...job });
    const old = rows.get(job.id);
    if (old) {
      const fresh = rowFor(jobs.get(job.id));
      // keyboard users keep their place: refocus the same control in the rebuilt row
      const focused = old.contains(document.activeElement) ? document.activeElement : null;
      old.replaceWith(fresh);
      rows.set(job.id, fresh);
      if (focused) {
        const same = focused.dataset.action ? fresh.querySelector(`[data-action="${focused.dataset.action}"]`)
          : fresh.querySelector(focused.tagName === "A" ? "a" : "input[type=checkbox]");
        (same || fresh.querySelector("a")).focus();
      }
    }
    if (!known) total += 1;
    render();
  }

  function onProgress(p) {
    const job = jobs.get(p.job_id);
    if (!job) return;
    Object.assign(job, { iteration: p.iteration, iterations: p.iterations, best_cost: p.best_cost,
      evaluations: p.evaluations, elapsed_s: p.elapsed_s, eta_s: p.eta_s });
    if (job.status === "queued") job.status = "running";
    const tr = rows.get(job.id);
    if (!tr) return;
    updateProgressBar(tr.querySelector(".progress-wrap"), job);
    tr.querySelector(".best-cost").textContent = num(job.best_cost);
    tr.querySelector(".time-cell").textContent = timeText(job);
    if (state.sort === "progress" || state.sort === "best_cost") render();
  }

  function onDeleted({ job_id: id }) {
    if (!jobs.has(id)) return;
    jobs.delete(id);
    selected.delete(id);
    rows.get(id)?.remove();
    rows.delete(id);
    total = Math.max(0, total - 1);
    updateCompare();
    render();
  }

  render();
  if (highlight && rows.has(highlight)) rows.get(highlight).scrollIntoView({ block: "nearest" });
  Object.assign(handlers, { job: upsert, progress: onProgress, deleted: onDeleted });
  ready = true;
  for (const [type, data] of pending.splice(0)) handlers[type](data);
  // After the stream was down, events may have been missed: refetch once when it comes back.
  offs.push(onEvent("state", (s) => {
    const back = s === "live" && lastState !== "live";
    lastState = s;
    if (!back) return;
    api.jobs({ limit: PAGE }).then((p) => { for (const j of p.items) if (!jobs.has(j.id) || jobs.get(j.id).status !== j.status) upsert(j); })
      .catch((err) => toast(`Could not refresh the jobs: ${err.message}`, { error: true }));
  }));
  return () => offs.forEach((off) => off());
}

/**
 * Jobs page panel: the filters (status, algorithm, scenario, experiment, free text) over the loaded
 * jobs, and a query in the service's filter language (docs/api.md "Search": `algorithm = "fpa" and
 * best_cost < 1.0 and tags.reviewed = "yes"`), run by the server on Enter: the page then shows the
 * loaded jobs among those it matched (jobs pushed later show once it is run again).
 */

import { api, fieldErrors } from "../../api.js";
import { h } from "../../dom.js";
import { scenarioNames, STATUSES } from "../../format.js";

/** The state keys that filter (the others sort). */
export const FILTER_KEYS = ["status", "algorithm", "scenario", "experiment", "text", "filter"];

/** The ids the server matched for `state.filter` (null: no query run). */
export const serverMatch = { ids: null };

/** What the search box looks in: id, label, tags and notes. */
export function searchText(job) {
  return `#${job.id} ${job.label || ""} ${(job.tags || []).join(" ")} ${job.notes || ""}`.toLowerCase();
}

/** Whether a job passes the filters in `state` (the page's filter and sort state). */
export function matches(state, job) {
  if (state.status && job.status !== state.status) return false;
  if (state.algorithm && job.algorithm !== state.algorithm) return false;
  if (state.scenario && !scenarioNames(job).includes(state.scenario)) return false;
  if (state.experiment && String(job.experiment_id) !== state.experiment) return false;
  if (state.text && !searchText(job).includes(state.text)) return false;
  if (state.filter && serverMatch.ids && !serverMatch.ids.has(job.id)) return false;
  return true;
}

export function filtersPanel(ctx) {
  const { state, metaInfo, firstPage, experiments } = ctx;
  const controls = {};
  const select = (name, label, options) => {
    if (state[name] === "all") state[name] = "";
    // a value from an old link that is not offered any more still shows (not a blank select)
    const known = options.some(([v]) => v === state[name]);
    const extra = state[name] && !known ? [[state[name], `${state[name]} (not known here)`]] : [];
    const el = h("select", { id: `filter-${name}`, name, onchange: () => { state[name] = el.value; ctx.refresh(); sync(); } },
      h("option", { value: "" }, "all"), [...options, ...extra].map(([v, t]) => h("option", { value: v }, t)));
    el.value = state[name];
    controls[name] = el;
    return h("div", { class: "field" }, h("label", { for: `filter-${name}` }, label), el);
  };
  const algorithms = metaInfo ? Object.keys(metaInfo.algorithms) : [...new Set(firstPage.map((j) => j.algorithm))];
  const scenarios = metaInfo ? metaInfo.scenarios : [...new Set(firstPage.map((j) => j.scenario))];
  const textInput = h("input", { id: "filter-text", type: "search", value: state.text, placeholder: "id, label, tag or note",
    oninput: () => { state.text = textInput.value.trim().toLowerCase(); ctx.refresh(); sync(); } });
  controls.text = textInput;
  const queryError = h("span", { class: "field-error", id: "filter-query-error", role: "alert" });
  const queryInput = h("input", { id: "filter-query", type: "search", value: state.filter, class: "query",
    placeholder: 'algorithm = "fpa" and best_cost < 1.0', "aria-describedby": "filter-query-error filter-query-hint",
    onkeydown: (e) => { if (e.key === "Enter") { e.preventDefault(); runQuery(); } },
    onsearch: () => { if (!queryInput.value) runQuery(); } });
  controls.filter = queryInput;
  async function runQuery() {
    const text = queryInput.value.trim();
    queryError.textContent = "";
    queryInput.removeAttribute("aria-invalid");
    if (!text) { state.filter = ""; serverMatch.ids = null; ctx.refresh(); sync(); return; }
    try {
      const found = await api.jobs({ filter: text, limit: 500 });
      state.filter = text;
      serverMatch.ids = new Set(found.items.map((j) => j.id));
      for (const j of found.items) if (!ctx.jobs.has(j.id)) ctx.jobs.set(j.id, j); // older matches too
    } catch (err) {
      queryError.textContent = fieldErrors(err).map((f) => f.msg).join("; ") || err.message;
      queryInput.setAttribute("aria-invalid", "true");
      return;
    }
    ctx.refresh();
    sync();
  }
  // the filters of a past visit apply until cleared: one button clears them all (the sort stays)
  const clear = h("button", { type: "button", id: "clear-filters", onclick: () => {
    for (const k of FILTER_KEYS) { state[k] = ""; if (controls[k]) controls[k].value = ""; }
    serverMatch.ids = null;
    queryError.textContent = "";
    queryInput.removeAttribute("aria-invalid");
    ctx.refresh();
    sync();
    textInput.focus();
  } }, "Clear filters");
  const sync = () => { clear.disabled = FILTER_KEYS.every((k) => !state[k]); };
  return {
    el: h("section", { class: "card", "aria-label": "Filters" },
      h("div", { class: "filters" },
        select("status", "Status", STATUSES.map((s) => [s, s])),
        select("algorithm", "Algorithm", algorithms.map((a) => [a, a])),
        select("scenario", "Scenario", scenarios.map((s) => [s, s])),
        select("experiment", "Experiment", experiments.map((e) => [String(e.id), `#${e.id} ${e.name || ""}`])),
        h("div", { class: "field" }, h("label", { for: "filter-text" }, "Search"), textInput),
        clear),
      h("div", { class: "field query-field" }, h("label", { for: "filter-query" }, "Filter (Enter runs it)"), queryInput,
        h("span", { class: "hint", id: "filter-query-hint" },
          "field op value, joined by and / or: fields such as algorithm, status, seed, best_cost, label, hyper.gamma, tags.reviewed; ",
          "= != < <= > >= like ilike in (…); text in quotes."), queryError)),
    mounted() { sync(); if (state.filter) runQuery(); },
  };
}

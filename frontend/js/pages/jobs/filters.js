/** Jobs page panel: the filters (status, algorithm, scenario, experiment, free text) over the loaded jobs. */

import { h } from "../../dom.js";
import { scenarioNames, STATUSES } from "../../format.js";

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
  return true;
}

export function filtersPanel(ctx) {
  const { state, metaInfo, firstPage, experiments } = ctx;
  const select = (name, label, options) => {
    const el = h("select", { id: `filter-${name}`, name, onchange: () => { state[name] = el.value; ctx.refresh(); } },
      h("option", { value: "" }, "all"), options.map(([v, t]) => h("option", { value: v }, t)));
    el.value = state[name];
    return h("div", { class: "field" }, h("label", { for: `filter-${name}` }, label), el);
  };
  const algorithms = metaInfo ? Object.keys(metaInfo.algorithms) : [...new Set(firstPage.map((j) => j.algorithm))];
  const scenarios = metaInfo ? metaInfo.scenarios : [...new Set(firstPage.map((j) => j.scenario))];
  const textInput = h("input", { id: "filter-text", type: "search", value: state.text, placeholder: "id, label, tag or note",
    oninput: () => { state.text = textInput.value.trim().toLowerCase(); ctx.refresh(); } });
  return {
    el: h("section", { class: "card", "aria-label": "Filters" },
      h("div", { class: "filters" },
        select("status", "Status", STATUSES.map((s) => [s, s])),
        select("algorithm", "Algorithm", algorithms.map((a) => [a, a])),
        select("scenario", "Scenario", scenarios.map((s) => [s, s])),
        select("experiment", "Experiment", experiments.map((e) => [String(e.id), `#${e.id} ${e.name || ""}`])),
        h("div", { class: "field" }, h("label", { for: "filter-text" }, "Search"), textInput))),
  };
}

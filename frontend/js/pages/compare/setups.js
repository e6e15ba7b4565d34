/**
 * Compare page panel: the set-ups compared (the API's `tuner_info`, `problems`, `duplicates` and
 * `not_comparable`; docs/api.md "Comparison"). A set-up is a run's whole configuration except its
 * seed; its name shows only what differs from the other set-ups ("fpa · 16 × 8", "fpa · α 5"). A
 * (set-up, seed) run twice is counted once (the earliest job) and carries a "repeat" badge; pairs on
 * different problems or at different evaluation budgets are listed with the reason they are not
 * compared.
 */

import { h, labelCells } from "../../dom.js";

export function setupsPanel(ctx) {
  const { cmp } = ctx;
  const info = cmp.tuner_info || {};
  const repeats = cmp.duplicates || [];
  const rows = (cmp.tuners || []).map((t) => {
    const i = info[t] || {};
    const d = repeats.filter((x) => x.setup === t);
    return h("tr", { dataset: { tuner: t, problem: i.problem_key || "" } },
      h("th", { scope: "row" }, t, d.length ? h("span", { class: "tag repeat", title: d.map((x) => `seed ${x.seed}: job #${x.kept} counted, #${x.dropped.join(", #")} not`).join("; ") }, "repeat") : null),
      h("td", {}, i.tuning_setup ?? ""), h("td", {}, i.algorithm ?? ""),
      h("td", { class: "num" }, i.population ? `${i.population} × ${i.iterations}` : "—"),
      h("td", { class: "num", dataset: { budget: i.budget ?? "" } }, i.budget || "—"),
      h("td", { class: "num" }, (i.seeds || []).length),
      h("td", { class: "wrap" }, (i.job_ids || []).map((id, k) => [k ? ", " : "", h("a", { href: `#/jobs/${id}` }, `#${id}`)])));
  });
  const table = h("table", { id: "setups-table" },
    h("caption", {}, "Each row is one set-up: the whole configuration except the seed"),
    h("thead", {}, h("tr", {}, ["set-up", "problem", "algorithm", "population × iterations", "evaluations", "seeds", "jobs counted"]
      .map((c, k) => h("th", { scope: "col", class: k >= 3 && k <= 5 ? "num" : "" }, c)))),
    h("tbody", {}, rows));
  const dupList = repeats.length ? h("p", { id: "duplicates", role: "note" }, h("span", { class: "tag repeat" }, "repeat"),
    ` ${repeats.length} (set-up, seed) run more than once, counted once (the earliest job): `,
    repeats.map((d, k) => [k ? "; " : "", `${d.setup} seed ${d.seed}: #${d.kept} counted, #${d.dropped.join(", #")} left out`])) : null;
  const nc = cmp.not_comparable || [];
  const ncList = nc.length ? h("details", { id: "not-comparable" },
    h("summary", {}, `${nc.length} pair(s) not compared`),
    h("ul", {}, nc.map((e) => h("li", { dataset: { pair: `${e.a}|${e.b}` } }, `${e.a} vs ${e.b}: ${e.reason}`)))) : null;
  return {
    // no heading of its own: its section's summary says "Set-ups compared"
    el: h("section", { class: "card", id: "cmp-setups", "aria-label": "Set-ups compared" },
      h("p", { class: "hint" }, "Runs of one set-up differ only in their seed; set-ups are compared on one problem at equal evaluations."),
      h("div", { class: "table-wrap" }, labelCells(table)), dupList, ncList),
  };
}

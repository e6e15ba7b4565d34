/** Job page panel: the metrics of the best gains on each scenario, with and without wind. */

import { viewerUrl } from "../../api.js";
import { fill, h, labelCells } from "../../dom.js";
import { metricLabel, num } from "../../format.js";

export const TABLE_METRICS = [
  "rmse", "mae", "iae", "itae", "control_effort",
  "overshoot_pct_x", "overshoot_pct_y", "overshoot_pct_z", "settling_time_s_x", "settling_time_s_y", "settling_time_s_z",
];

export function evaluationsPanel(ctx) {
  const el = h("section", { class: "card", id: "evaluations", "aria-labelledby": "h-eval" });
  const heading = () => h("h2", { id: "h-eval" }, "Evaluation of the best gains");

  function render(evaluations) {
    if (!evaluations.length) {
      fill(el, heading(),
        h("p", { class: "empty" }, ctx.job.status === "succeeded" ? "No evaluations stored." : "The best gains are flown on the paper's three scenarios, with and without wind, once the job has succeeded."));
      return;
    }
    const table = h("table", { id: "metrics-table" },
      h("caption", {}, "Metrics of the best gains (eq. 13–17; Table 3 figures per axis)"),
      h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "scenario"), h("th", { scope: "col" }, "wind"),
        TABLE_METRICS.map((k) => h("th", { scope: "col", class: "num" }, metricLabel(k))), h("th", { scope: "col" }, "flight"))),
      h("tbody", {}, evaluations.map((r) => h("tr", { dataset: { scenario: r.scenario, wind: String(r.wind) } },
        h("th", { scope: "row" }, r.scenario, r.diverged ? h("span", { class: "diverged" }, " ⚠ diverged") : ""),
        h("td", {}, r.wind ? `wind (seed ${r.wind_seed ?? "?"})` : "no wind"),
        TABLE_METRICS.map((k) => h("td", { class: "num", dataset: { metric: k } }, num(r[k]))),
        h("td", { class: "flight" }, h("div", { class: "row" },
          h("button", { type: "button", class: "small", onclick: () => ctx.emit("showFlight", { scenario: r.scenario, wind: r.wind, scroll: true }) }, "plots"),
          h("a", { href: viewerUrl(ctx.id, r.scenario, r.wind), target: "_blank", rel: "noopener", class: "viewer-link" }, "3-D playback ↗")))))));
    fill(el, heading(), h("div", { class: "table-wrap" }, labelCells(table)));
  }

  render([]);
  return { el, results: render };
}

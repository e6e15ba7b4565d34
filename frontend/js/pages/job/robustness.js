/**
 * Job page panel: Monte Carlo robustness of the best gains (docs/engine.md "Monte Carlo
 * robustness"). A form starts a study (POST /api/jobs/{id}/robustness, field errors shown beside
 * the form); `robustness` events push its status live; the latest finished study is drawn as
 * ECDFs of RMSE and ITAE with its success rate and worst case.
 */

import { api, fieldErrors } from "../../api.js";
import { fill, h, labelCells } from "../../dom.js";
import { num } from "../../format.js";
import { onEvent } from "../../events.js";
import { draw } from "../../plots.js";

/** Empirical CDF of the finite values of `values` (nulls are samples that diverged). */
export function ecdf(values) {
  const v = values.filter((x) => x !== null && Number.isFinite(x)).sort((a, b) => a - b);
  return { x: v, y: v.map((_, i) => (i + 1) / values.length) };
}

export function robustnessPanel(ctx) {
  const el = h("section", { class: "card", id: "robustness", "aria-labelledby": "h-rob" });
  const study = ctx.meta.robustness; // the API's own defaults and limits (RobustnessCreate)
  const d = study.defaults;
  const samples = h("input", { type: "number", id: "rob-samples", min: 1, max: study.samples_max, value: d.samples, "aria-label": "samples" });
  const spread = h("input", { type: "number", id: "rob-spread", min: 0, max: study.spread_max, step: 0.05, value: d.spread, "aria-label": "spread" });
  const scenario = h("select", { id: "rob-scenario", "aria-label": "scenario" },
    ctx.meta.scenarios.map((s) => h("option", { value: s }, s)));
  scenario.value = d.scenario;
  const wind = h("input", { type: "checkbox", id: "rob-wind", checked: d.wind });
  const start = h("button", { type: "submit", id: "rob-start" }, "Run study");
  const message = h("p", { id: "rob-message", role: "status", "aria-live": "polite" });
  const list = h("ul", { id: "rob-studies", class: "studies" });
  const result = h("div", { id: "rob-result" });
  const form = h("form", { class: "row", novalidate: true, onsubmit: submit },
    h("label", {}, "vehicles ", samples), h("label", {}, "spread ± ", spread), h("label", {}, "scenario ", scenario),
    h("label", {}, wind, " wind (own seed each)"), start);
  let studies = [];
  let shown = null;
  let pending = null; // the study the "queued" message is about: the message goes once it has ended

  async function submit(event) {
    event.preventDefault();
    message.textContent = "";
    message.classList.remove("error");
    const body = { samples: Number(samples.value), spread: Number(spread.value), scenario: scenario.value, wind: wind.checked };
    try {
      const study = await api.startRobustness(ctx.id, body);
      pending = study.id;
      message.textContent = `Study #${study.id} queued.`;
      // its events may have come before this answer: keep the newer state they brought
      const known = studies.find((x) => x.id === study.id);
      upsert(known && known.status !== "queued" ? known : study);
    } catch (err) {
      const fields = fieldErrors(err);
      message.textContent = fields.length ? fields.map((f) => `${f.field}: ${f.msg}`).join("; ") : err.message;
      message.classList.add("error");
    }
  }

  function upsert(study) {
    const i = studies.findIndex((s) => s.id === study.id);
    if (i >= 0) studies[i] = study; else studies.push(study);
    if (study.id === pending && study.status !== "queued") {
      message.textContent = study.status === "running" ? `Study #${study.id} running…` : "";
      if (study.status !== "running") pending = null;
    }
    renderList();
    if (study.status === "succeeded") showStudy(study.id);
  }

  function renderList() {
    fill(list, studies.map((s) => h("li", { dataset: { id: String(s.id), status: s.status } },
      `#${s.id} ${s.config.samples} vehicles ±${Math.round(100 * (typeof s.config.spread === "number" ? s.config.spread : 0))} % on ${typeof s.config.scenario === "string" ? s.config.scenario : s.config.scenario.type}`,
      s.config.wind ? ", wind" : ", no wind", ` — ${s.status}`,
      s.status === "succeeded" ? `: success ${(100 * s.summary.success_rate).toFixed(1)} %` : "",
      s.status === "failed" ? h("span", { class: "diverged" }, `: ${s.error}`) : "")));
  }

  async function showStudy(id) {
    if (shown === id) return;
    shown = id;
    const study = await api.robustnessStudy(ctx.id, id);
    const { summary, data } = study;
    const worst = summary.worst;
    const rmse = h("div", { class: "plot", id: "rob-rmse", role: "img", "aria-label": "ECDF of RMSE over the vehicles" });
    const itae = h("div", { class: "plot", id: "rob-itae", role: "img", "aria-label": "ECDF of ITAE over the vehicles" });
    const table = h("table", { id: "rob-quantiles" },
      h("caption", {}, `Study #${id}: ${summary.samples} vehicles, success rate ${(100 * summary.success_rate).toFixed(1)} %`),
      h("thead", {}, h("tr", {}, ["metric", "5 %", "median", "95 %", "worst case"].map((c, i) => h("th", { scope: "col", class: i ? "num" : null }, c)))),
      h("tbody", {}, Object.entries(summary.quantiles).map(([name, q]) => h("tr", { dataset: { metric: name } },
        h("th", { scope: "row" }, name), [q.q05, q.q50, q.q95].map((v) => h("td", { class: "num" }, num(v))),
        h("td", { class: "num" }, worst.diverged ? "diverged" : num(worst.metrics[name]))))));
    const params = Object.entries(worst.params).map(([k, v]) => `${k} = ${num(v)}`).join(", ");
    fill(result, h("p", { id: "rob-success", dataset: { rate: String(summary.success_rate) } },
      `Success rate ${(100 * summary.success_rate).toFixed(1)} % (flights that did not diverge).`),
    h("div", { class: "table-wrap" }, labelCells(table)),
    h("p", { id: "rob-worst" }, `Worst case: vehicle ${worst.index}${worst.diverged ? " (diverged)" : ""}: ${params}`,
      worst.wind_seed === null ? "" : `, wind seed ${worst.wind_seed}`, "."),
    summary.success_rate === 0 ? h("p", { class: "diverged" }, "No vehicle finished the flight: there is nothing to draw.") : "",
    h("div", { class: "row" }, rmse, itae));
    for (const [plot, name] of [[rmse, "rmse"], [itae, "itae"]]) {
      const c = ecdf(data.metrics[name]);
      await draw(plot, [{ x: c.x, y: c.y, mode: "lines", line: { shape: "hv" }, name: `ECDF of ${name}` }],
        { xaxis: { title: { text: name === "rmse" ? "RMSE (m)" : "ITAE (m·s²)" } }, yaxis: { title: { text: "fraction of vehicles" }, range: [0, 1] }, height: 300 });
    }
  }

  async function render() {
    if (ctx.job.status !== "succeeded") {
      fill(el, h("h2", { id: "h-rob" }, "Robustness (Monte Carlo)"),
        h("p", { class: "empty" }, "Perturbed vehicles can be flown once the job has succeeded."));
      return;
    }
    fill(el, h("h2", { id: "h-rob" }, "Robustness (Monte Carlo)"),
      h("p", { class: "hint" }, "Each vehicle multiplies every physical parameter (m, L, inertias, drags) by U(1 − s, 1 + s); the controller keeps the nominal model."),
      form, message, list, result);
    const doc = ctx.analysis ?? await api.analysis(ctx.id);
    studies = doc.robustness;
    renderList();
    const last = [...studies].reverse().find((s) => s.status === "succeeded");
    shown = null;
    if (last) await showStudy(last.id);
  }

  const off = onEvent("robustness", (d) => { if (d.job_id === ctx.id && ctx.job.status === "succeeded") upsert(d.analysis); });
  const safe = () => render().catch((err) => fill(result, h("p", { role: "alert" }, `Could not load the robustness studies: ${err.message}`)));
  return { el, results: safe, reconnected: safe, destroy: off };
}

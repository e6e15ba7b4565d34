/**
 * Compare page panel: the tuners on stability margins at hover and on Monte Carlo robustness
 * (docs/engine.md). Per tuner over its jobs: how many best-gain vectors are stable at hover (and how
 * many only lack a stable yaw, which no nominal scenario excites), the median upper gain margin and
 * phase margin of the x, y and z loops; and, for the tuner's best job (lowest J), its latest
 * finished robustness study (success rate, median and 95 % RMSE) — studies are run from a job's page.
 */

import { api } from "../../api.js";
import { fill, h, labelCells } from "../../dom.js";
import { num } from "../../format.js";

const LOOPS = ["x", "y", "z"];

function median(values) {
  const v = values.filter((x) => x !== null && x !== undefined && Number.isFinite(x)).sort((a, b) => a - b);
  if (v.length < values.length / 2) return Infinity; // most are infinite (no crossover)
  if (!v.length) return null;
  const m = Math.floor(v.length / 2);
  return v.length % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
}

const show = (v) => (v === Infinity ? "∞" : num(v, 3));

export function analysisPanel(ctx) {
  const { cmp } = ctx;
  const el = h("section", { class: "card", id: "cmp-analysis", "aria-labelledby": "h-cmp-analysis" },
    h("h2", { id: "h-cmp-analysis" }, "Stability margins and robustness"), h("p", { class: "hint" }, "Loading the analyses…"));
  const jobsOf = (tuner) => [...new Set(cmp.groups.filter((g) => g.tuner === tuner).flatMap((g) => g.job_ids))];

  async function draw() {
    try {
      const tuners = cmp.tuners;
      const ids = [...new Set(tuners.flatMap(jobsOf))];
      const docs = new Map(await Promise.all(ids.map(async (id) => [id, await api.analysis(id)])));
      const rows = tuners.map((t) => {
        const stabs = jobsOf(t).map((id) => docs.get(id)?.stability).filter(Boolean);
        const stable = stabs.filter((s) => s.stable).length;
        const yawOnly = stabs.filter((s) => !s.stable && s.unstable_axes.length === 1 && s.unstable_axes[0] === "psi").length;
        const best = cmp.cost?.[t]?.best_job?.job_id;
        const study = [...(docs.get(best)?.robustness ?? [])].reverse().find((a) => a.status === "succeeded");
        const q = study?.summary.quantiles.rmse;
        return h("tr", { dataset: { tuner: t } }, h("th", { scope: "row" }, t),
          h("td", { class: "num", dataset: { metric: "stable" } }, stabs.length ? `${stable}/${stabs.length}` : "—"),
          h("td", { class: "num", dataset: { metric: "yaw_only" } }, stabs.length ? `${yawOnly}/${stabs.length}` : "—"),
          LOOPS.map((axis) => h("td", { class: "num", dataset: { metric: `gm_${axis}` } },
            `${show(median(stabs.map((s) => s.margins[axis].gain_margin_upper_db)))} / ${show(median(stabs.map((s) => s.margins[axis].phase_margin_deg)))}`)),
          h("td", {}, best ? h("a", { href: `#/jobs/${best}` }, `#${best}`) : "—"),
          h("td", { class: "num", dataset: { metric: "success" } }, study ? `${(100 * study.summary.success_rate).toFixed(1)} %` : "—"),
          h("td", { class: "num" }, q ? `${num(q.q50)} / ${num(q.q95)}` : study ? "—" : "no study yet"));
      });
      const table = h("table", { id: "cmp-analysis-table" },
        h("caption", {}, "Per tuner: best-gain vectors stable at hover, median loop margins, and the best job's latest Monte Carlo study"),
        h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "tuner"), h("th", { scope: "col", class: "num" }, "stable"),
          h("th", { scope: "col", class: "num" }, "unstable only in yaw"),
          LOOPS.map((a) => h("th", { scope: "col", class: "num" }, `${a}: GM↑ dB / PM °`)),
          h("th", { scope: "col" }, "best job"), h("th", { scope: "col", class: "num" }, "MC success"),
          h("th", { scope: "col", class: "num" }, "MC RMSE median / 95 % (m)"))),
        h("tbody", {}, rows));
      fill(el, h("h2", { id: "h-cmp-analysis" }, "Stability margins and robustness"), h("div", { class: "table-wrap" }, labelCells(table)));
    } catch (err) {
      fill(el, h("h2", { id: "h-cmp-analysis" }, "Stability margins and robustness"), h("p", { role: "alert" }, `Could not load the analyses: ${err.message}`));
    }
  }
  return { el, draw };
}

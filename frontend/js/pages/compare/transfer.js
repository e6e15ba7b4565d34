/**
 * Compare page panel: the transfer table (docs/engine.md "Cross-checking in RotorPy"). Per
 * algorithm × tuning set-up × model over the compared jobs: how many of their best gains survive
 * RotorPy's full model (motors, speed limits, rotor drag) and the RotorPy/quadtune ratios of RMSE and
 * ITAE for the survivors, from each job's stored full-mode cross-check of its set-up's scenario
 * (GET /api/compare/transfer). Jobs without one can be flown from here, one at a time, each as a
 * background cross-check (POST /api/jobs/{id}/crosscheck; `crosscheck` events report them).
 */

import { api } from "../../api.js";
import { fill, h, labelCells } from "../../dom.js";
import { num } from "../../format.js";
import { onEvent } from "../../events.js";

const TITLE = "Transfer to RotorPy";

export function transferPanel(ctx) {
  const { cmp } = ctx;
  const el = h("section", { class: "card", id: "cmp-transfer", "aria-labelledby": "h-cmp-transfer" },
    h("h2", { id: "h-cmp-transfer" }, TITLE), h("p", { class: "hint" }, "Loading the cross-checks…"));
  const message = h("p", { id: "cmp-transfer-message", role: "status", "aria-live": "polite" });
  let waiting = null; // {id, resolve} of the cross-check being flown
  const finished = new Set(); // ids whose end arrived (perhaps before their POST answered)

  async function flyMissing(missing, duration) {
    // subscribed only while flying: the compare page has no destroy hook
    const off = onEvent("crosscheck", (d) => {
      if (!["succeeded", "failed"].includes(d.analysis.status)) return;
      finished.add(d.analysis.id);
      if (waiting && d.analysis.id === waiting.id) waiting.resolve(d.analysis);
    });
    try {
      await flyAll(missing, duration);
    } finally {
      off();
      waiting = null;
    }
  }

  async function flyAll(missing, duration) {
    let n = 0;
    for (const m of missing) {
      message.textContent = `Flying job #${m.job_id} in RotorPy (${++n}/${missing.length})…`;
      const body = { mode: "full", scenario: m.scenario };
      if (duration !== "") body.duration = Number(duration);
      let check;
      try {
        check = await api.startCrosscheck(m.job_id, body);
      } catch (err) {
        message.textContent = `Job #${m.job_id}: ${err.message}`;
        message.classList.add("error");
        return;
      }
      if (!finished.has(check.id)) await new Promise((resolve) => { waiting = { id: check.id, resolve }; });
      waiting = null;
    }
    message.textContent = `Flew ${missing.length} job(s).`;
    await draw();
  }

  async function draw() {
    try {
      const doc = await api.compareTransfer(cmp.job_ids);
      const rows = doc.rows.map((r) => h("tr", { dataset: { algorithm: r.algorithm, setup: r.setup } },
        h("th", { scope: "row" }, r.algorithm), h("td", {}, r.setup), h("td", {}, r.model),
        h("td", { class: "num", dataset: { metric: "survived" } }, `${r.survived}/${r.seeds}`),
        h("td", {}, Object.entries(r.failures).map(([k, v]) => `${k} ${v}`).join(", ") || "—"),
        h("td", { class: "num", dataset: { metric: "rmse_ratio" } }, r.rmse_ratio_median === null ? "—" : `${num(r.rmse_ratio_median, 4)} (${num(r.rmse_ratio_max, 4)})`),
        h("td", { class: "num", dataset: { metric: "itae_ratio" } }, r.itae_ratio_median === null ? "—" : `${num(r.itae_ratio_median, 4)} (${num(r.itae_ratio_max, 4)})`)));
      const table = h("table", { id: "cmp-transfer-table" },
        h("caption", {}, "Per algorithm × tuning set-up × model: best gains that survive RotorPy's full model, and RotorPy/quadtune ratios over the survivors"),
        h("thead", {}, h("tr", {}, ["algorithm", "tuning set-up", "model", "survive", "failures", "RMSE ratio median (max)",
          "ITAE ratio median (max)"].map((c, i) => h("th", { scope: "col", class: i === 3 || i > 4 ? "num" : null }, c)))),
        h("tbody", {}, rows));
      const parts = [h("h2", { id: "h-cmp-transfer" }, TITLE)];
      parts.push(rows.length ? h("div", { class: "table-wrap" }, labelCells(table))
        : h("p", { class: "empty" }, "No compared job has a full-mode cross-check of its tuning scenario yet."));
      if (doc.missing.length) {
        const duration = h("input", { type: "number", id: "cmp-transfer-duration", min: 0.05, max: 60, step: "any",
          placeholder: "scenario's", "aria-label": "duration (s)" });
        const button = h("button", { type: "button", id: "cmp-transfer-fly", onclick: () => {
          button.disabled = true;
          message.classList.remove("error");
          flyMissing(doc.missing, duration.value).finally(() => { button.disabled = false; });
        } }, `Fly the ${doc.missing.length} missing in RotorPy`);
        parts.push(h("form", { class: "row", onsubmit: (e) => e.preventDefault() },
          h("span", {}, `${doc.missing.length} job(s) without one: `, doc.missing.map((m) => h("a", { href: `#/jobs/${m.job_id}` }, `#${m.job_id} `))),
          h("label", {}, "duration (s) ", duration), button));
      }
      parts.push(message);
      fill(el, ...parts);
    } catch (err) {
      fill(el, h("h2", { id: "h-cmp-transfer" }, TITLE), h("p", { role: "alert" }, `Could not load the transfer table: ${err.message}`));
    }
  }
  return { el, draw };
}

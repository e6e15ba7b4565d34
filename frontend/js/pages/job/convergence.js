/** Job page panel: best and mean cost per iteration, extended live from `progress` events. */

import { api } from "../../api.js";
import { h } from "../../dom.js";
import { FINISHED } from "../../format.js";
import { convergenceTraces, draw, extend, logAxis, relayout } from "../../plots.js";

// Live points are drawn at most this often: each Plotly.extendTraces redraws the whole plot (axes,
// tick labels; ~40 ms in headless Chromium), and a fast job sends dozens of progress events a
// second — drawn one by one they kept the page's main thread busy for tens of seconds.
const REDRAW_MS = 250;

export function convergencePanel(ctx) {
  const logToggle = h("input", { type: "checkbox", id: "conv-log", checked: true });
  const plot = h("div", { class: "plot", id: "convergence-plot", role: "img", "aria-label": "Convergence: best and mean cost per iteration" });
  const note = h("p", { class: "hint", "aria-live": "polite" });
  let conv = [];
  let refetching = false;
  let pending = null; // points in `conv` not drawn yet: {x, best, mean}
  let timer = null;

  function flush() {
    timer = null;
    const batch = pending;
    pending = null;
    if (batch) extend(plot, { x: [batch.x, batch.x], y: [batch.best, batch.mean] }, [0, 1]);
  }
  function discardPending() { // a full redraw (load) shows every point itself
    clearTimeout(timer);
    timer = null;
    pending = null;
  }

  const layout = () => ({ xaxis: { title: { text: "iteration" } }, yaxis: logAxis(logToggle.checked, "cost J (eq. 6)") });
  async function load() {
    const rows = await api.convergence(ctx.id);
    discardPending();
    conv = rows;
    note.textContent = conv.length ? "" : "No iteration finished yet.";
    await draw(plot, convergenceTraces(conv), layout());
  }
  logToggle.addEventListener("change", () => relayout(plot, { "yaxis.type": logToggle.checked ? "log" : "linear" }));

  function progress(p) {
    // Once a job has ended, the stored rows are the truth (a cancelled iteration is not kept).
    if (FINISHED.has(ctx.job.status)) return;
    const last = conv.length ? conv[conv.length - 1].iteration + 1 : 0; // completed iterations plotted
    if (p.iteration === last + 1) {
      conv.push({ iteration: p.iteration - 1, best_cost: p.best_cost, mean_cost: p.mean_cost, evaluations: p.evaluations, elapsed_s: p.elapsed_s });
      note.textContent = "";
      if (conv.length === 1) {
        draw(plot, convergenceTraces(conv), layout());
        return;
      }
      pending ??= { x: [], best: [], mean: [] };
      pending.x.push(p.iteration);
      pending.best.push(p.best_cost);
      pending.mean.push(p.mean_cost);
      timer ??= setTimeout(flush, REDRAW_MS);
    } else if (p.iteration > last + 1 && !refetching) {
      // a gap (events missed while the stream was down): the stored rows are the truth
      refetching = true;
      load().finally(() => { refetching = false; });
    }
  }

  return {
    el: h("section", { class: "card", "aria-labelledby": "h-conv" },
      h("div", { class: "row spread" }, h("h2", { id: "h-conv" }, "Convergence"),
        h("div", { class: "field inline" }, logToggle, h("label", { for: "conv-log" }, "log scale"))),
      plot, note),
    load,
    progress,
    finished: () => load().catch(() => {}),
    reconnected: () => load().catch(() => {}),
    destroy: discardPending,
  };
}

/** Job page panel: best and mean cost per iteration, extended live from `progress` events. */

import { api } from "../../api.js";
import { h } from "../../dom.js";
import { FINISHED } from "../../format.js";
import { convergenceTraces, draw, extend, logAxis, relayout } from "../../plots.js";

export function convergencePanel(ctx) {
  const logToggle = h("input", { type: "checkbox", id: "conv-log", checked: true });
  const plot = h("div", { class: "plot", id: "convergence-plot", role: "img", "aria-label": "Convergence: best and mean cost per iteration" });
  const note = h("p", { class: "hint", "aria-live": "polite" });
  let conv = [];
  let refetching = false;

  const layout = () => ({ xaxis: { title: { text: "iteration" } }, yaxis: logAxis(logToggle.checked, "cost J (eq. 6)") });
  async function load() {
    conv = await api.convergence(ctx.id);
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
      if (conv.length === 1) draw(plot, convergenceTraces(conv), layout());
      else extend(plot, { x: [[p.iteration], [p.iteration]], y: [[p.best_cost], [p.mean_cost]] }, [0, 1]);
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
  };
}

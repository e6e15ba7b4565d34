/**
 * Job page panel: stability of the best gains at hover (docs/engine.md "Stability at hover"):
 * the verdict, a pole map of the discrete closed loop (z-plane, unit circle), the dominant modes
 * and the margins of each loop broken at its PID output. Loaded with the results.
 */

import { api } from "../../api.js";
import { fill, h, labelCells } from "../../dom.js";
import { num } from "../../format.js";
import { draw, ink } from "../../plots.js";

const AXES = ["x", "y", "z", "phi", "theta", "psi"];
const MARGIN_COLUMNS = [
  ["gain_margin_upper_db", "GM up (dB)"], ["gain_margin_lower_db", "GM down (dB)"], ["phase_crossover_rad_s", "ω₁₈₀ (rad/s)"],
  ["phase_margin_deg", "PM (°)"], ["gain_crossover_rad_s", "ωc (rad/s)"], ["stability_margin", "min |1+L|"],
];

export function polesTraces(stab) {
  const circle = Array.from({ length: 181 }, (_, i) => (2 * Math.PI * i) / 180);
  const outside = stab.eigenvalues.map(([re, im]) => Math.hypot(re, im) >= 1);
  return [
    { x: circle.map(Math.cos), y: circle.map(Math.sin), mode: "lines", name: "|z| = 1", hoverinfo: "skip",
      line: { color: ink(), width: 1, dash: "dot" } },
    { x: stab.eigenvalues.map((e) => e[0]), y: stab.eigenvalues.map((e) => e[1]), mode: "markers", name: "closed-loop poles",
      text: stab.states, marker: { symbol: "x", size: 9, color: outside.map((o) => (o ? "#be123c" : "#0b5cad")) },
      hovertemplate: "z = %{x:.6f} %{y:+.6f}j<extra></extra>" },
  ];
}

export function stabilityPanel(ctx) {
  const el = h("section", { class: "card", id: "stability", "aria-labelledby": "h-stab" });
  const heading = () => h("h2", { id: "h-stab" }, "Stability at hover");

  async function render() {
    if (ctx.job.status !== "succeeded") {
      fill(el, heading(), h("p", { class: "empty" }, "The closed loop is linearised at hover once the job has succeeded."));
      return;
    }
    const doc = await api.analysis(ctx.id);
    ctx.analysis = doc;
    const stab = doc.stability;
    if (!stab) {
      fill(el, heading(), h("p", { class: "empty" }, "No stability summary stored for this job (it finished before analyses existed)."));
      return;
    }
    const verdict = h("p", { id: "stability-verdict", class: stab.stable ? "ok" : "diverged", dataset: { stable: String(stab.stable) } },
      stab.stable ? "✓ Stable: " : `⚠ Unstable (${stab.unstable_axes.join(", ")}): `,
      `every pole of the discrete closed loop (dt = ${stab.dt} s, the controller's zero-order hold) must lie inside the unit circle; `,
      `largest |z| = ${stab.spectral_radius.toFixed(9)}.`);
    const plot = h("div", { class: "plot", id: "pole-map", role: "img", "aria-label": "Pole map: closed-loop eigenvalues in the z-plane" });
    const modes = h("ul", { class: "modes" }, stab.dominant.map((m) => h("li", {},
      `${m.axis}: |z| = ${Math.hypot(...m.z).toFixed(9)}, ωn = ${num(m.natural_frequency_rad_s)} rad/s, ζ = ${num(m.damping_ratio, 3)}`)));
    const table = h("table", { id: "margins-table" },
      h("caption", {}, "Loop margins: each loop broken at its PID output, the others closed (scaling a loop = scaling that axis's three gains)"),
      h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "loop"), MARGIN_COLUMNS.map(([, label]) => h("th", { scope: "col", class: "num" }, label)))),
      h("tbody", {}, AXES.map((axis) => h("tr", { dataset: { axis } }, h("th", { scope: "row" }, axis),
        MARGIN_COLUMNS.map(([key]) => h("td", { class: "num", dataset: { metric: key } }, marginText(stab.margins[axis], key)))))));
    fill(el, heading(), verdict, plot, h("p", { class: "hint" }, "Slowest modes:"), modes, h("div", { class: "table-wrap" }, labelCells(table)));
    await draw(plot, polesTraces(stab), {
      xaxis: { title: { text: "Re z" }, scaleanchor: "y" }, yaxis: { title: { text: "Im z" } }, height: 360,
    });
  }

  function marginText(m, key) {
    const v = m?.[key];
    if (v === null || v === undefined) return key === "gain_margin_lower_db" || key.endsWith("rad_s") ? "—" : "∞";
    return num(v);
  }

  const safe = () => render().catch((err) => fill(el, heading(), h("p", { role: "alert" }, `Could not load the stability summary: ${err.message}`)));
  return { el, results: safe, reconnected: safe };
}

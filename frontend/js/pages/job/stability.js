/**
 * Job page panel: stability of the best gains at hover (docs/engine.md "Stability at hover"):
 * the verdict, a pole map of the discrete closed loop (in the s-plane by default, s = ln z / dt, where
 * the poles that crowd z = 1 spread out; or the z-plane with its unit circle), the dominant modes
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

/** z = e^{s·dt} → s = ln z / dt (the principal branch): the pole in the continuous-time s-plane,
 * where the slow modes that crowd z = 1 spread out; z = 0 (a pure delay) has no s and is left out. */
export function sOf([re, im], dt) {
  const r = Math.hypot(re, im);
  return r > 1e-12 ? [Math.log(r) / dt, Math.atan2(im, re) / dt] : null;
}

/** The pole map's traces in the `plane` "s" (default) or "z". */
export function polesTraces(stab, plane = "s") {
  const outside = stab.eigenvalues.map(([re, im]) => Math.hypot(re, im) >= 1);
  const colour = (o) => (o ? "#be123c" : "#0b5cad");
  if (plane === "z") {
    const circle = Array.from({ length: 181 }, (_, i) => (2 * Math.PI * i) / 180);
    return [
      { x: circle.map(Math.cos), y: circle.map(Math.sin), mode: "lines", name: "|z| = 1", hoverinfo: "skip",
        line: { color: ink(), width: 1, dash: "dot" } },
      { x: stab.eigenvalues.map((e) => e[0]), y: stab.eigenvalues.map((e) => e[1]), mode: "markers", name: "closed-loop poles",
        text: stab.states, marker: { symbol: "x", size: 9, color: outside.map(colour) },
        hovertemplate: "z = %{x:.6f} %{y:+.6f}j<extra></extra>" },
    ];
  }
  const pts = stab.eigenvalues.map((e, i) => ({ s: sOf(e, stab.dt), o: outside[i], state: stab.states?.[i] })).filter((p) => p.s);
  const ys = pts.map((p) => p.s[1]);
  const span = Math.max(1, ...ys.map(Math.abs));
  return [
    { x: [0, 0], y: [-1.1 * span, 1.1 * span], mode: "lines", name: "Re s = 0 (|z| = 1)", hoverinfo: "skip",
      line: { color: ink(), width: 1, dash: "dot" } },
    { x: pts.map((p) => p.s[0]), y: ys, mode: "markers", name: "closed-loop poles", text: pts.map((p) => p.state),
      marker: { symbol: "x", size: 9, color: pts.map((p) => colour(p.o)) },
      hovertemplate: "s = %{x:.4g} %{y:+.4g}j rad/s<extra></extra>" },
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
    const plot = h("div", { class: "plot", id: "pole-map", role: "img", "aria-label": "Pole map: closed-loop eigenvalues" });
    let plane = "s";
    const planeButton = h("button", { type: "button", id: "pole-plane", "aria-pressed": "false", onclick: () => {
      plane = plane === "s" ? "z" : "s";
      planeButton.setAttribute("aria-pressed", String(plane === "z"));
      drawPoles();
    } }, "z-plane view");
    const planeHint = h("p", { class: "hint", id: "pole-plane-hint" });
    const drawPoles = () => {
      planeHint.textContent = plane === "s"
        ? `s-plane: s = ln(z) / dt, so every pole near z = 1 (slow against dt = ${stab.dt} s) spreads out; stable is left of the dotted line Re s = 0. Drag to zoom.`
        : "z-plane: stable is inside the dotted unit circle; the slow poles crowd z = 1 (drag to zoom).";
      planeButton.textContent = plane === "s" ? "z-plane view" : "s-plane view";
      return draw(plot, polesTraces(stab, plane), plane === "s"
        ? { xaxis: { title: { text: "Re s (1/s)" } }, yaxis: { title: { text: "Im s (rad/s)" } }, height: 360 }
        : { xaxis: { title: { text: "Re z" }, scaleanchor: "y" }, yaxis: { title: { text: "Im z" } }, height: 360 });
    };
    const modes = h("ul", { class: "modes" }, stab.dominant.map((m) => h("li", {},
      `${m.axis}: |z| = ${Math.hypot(...m.z).toFixed(9)}, ωn = ${num(m.natural_frequency_rad_s)} rad/s, ζ = ${num(m.damping_ratio, 3)}`)));
    const table = h("table", { id: "margins-table" },
      h("caption", {}, "Loop margins: each loop broken at its PID output, the others closed (scaling a loop = scaling that axis's three gains)"),
      h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "loop"), MARGIN_COLUMNS.map(([, label]) => h("th", { scope: "col", class: "num" }, label)))),
      h("tbody", {}, AXES.map((axis) => h("tr", { dataset: { axis } }, h("th", { scope: "row" }, axis),
        MARGIN_COLUMNS.map(([key]) => h("td", { class: "num", dataset: { metric: key } }, marginText(stab.margins[axis], key)))))));
    fill(el, heading(), verdict, h("div", { class: "row" }, planeButton), planeHint, plot, h("p", { class: "hint" }, "Slowest modes:"), modes,
      h("div", { class: "table-wrap" }, labelCells(table)));
    await drawPoles();
  }

  function marginText(m, key) {
    const v = m?.[key];
    if (v === null || v === undefined) return key === "gain_margin_lower_db" || key.endsWith("rad_s") ? "—" : "∞";
    return num(v);
  }

  const safe = () => render().catch((err) => fill(el, heading(), h("p", { role: "alert" }, `Could not load the stability summary: ${err.message}`)));
  return { el, results: safe, reconnected: safe };
}

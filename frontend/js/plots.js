/**
 * Thin wrappers over plotly.js (window.Plotly, loaded from /vendor/plotly.min.js). Series differ
 * by dash and marker as well as colour so every plot reads in greyscale.
 */

/** The service's one palette and each algorithm's colour in it (quadtune.defaults.PALETTE and
 * ALGORITHM_COLOURS via /api/meta `palette` and `algorithm_colours`): `usePalette` fills them in
 * place (importers hold the same objects) before the router mounts a page. */
export const COLORS = [];
const ALGORITHM_COLOURS = {};

export function usePalette(colours, algorithmColours = {}) {
  COLORS.splice(0, COLORS.length, ...colours);
  Object.assign(ALGORITHM_COLOURS, algorithmColours);
}

/** The colour of a series named after an algorithm ("pso", "pso@circle", "pso · 16 × 8"): the algorithm's own, as in
 * the reports and quadtune.defaults.algorithm_colour; any other name gets the palette entry at `i`. */
export function colourOf(name, i) {
  return ALGORITHM_COLOURS[String(name ?? "").split(/[@ ·]/)[0].toLowerCase()] ?? COLORS[i % COLORS.length];
}
export const DASHES = ["solid", "dash", "dot", "dashdot", "longdash", "longdashdot"];
export const SYMBOLS = ["circle", "square", "diamond", "triangle-up", "x", "cross", "star", "triangle-down"];

/** Colour, dash and marker of series `i`; given its `name`, an algorithm's series keeps its colour. */
export function styleOf(i, name) {
  const color = name === undefined ? COLORS[i % COLORS.length] : colourOf(name, i);
  return { color, dash: DASHES[i % DASHES.length], symbol: SYMBOLS[i % SYMBOLS.length] };
}

import { isDark, onThemeChange } from "./theme.js";

const CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ["sendDataToCloud"] };
// Below this width the plot toolbar is left out: on a phone it sat over the plot titles (and a tap
// shows it), and pinch-zoom is there instead. Above it, titles sit at the left, the toolbar right.
const NARROW = "(max-width: 720px)";

function configNow() {
  return window.matchMedia?.(NARROW).matches ? { ...CONFIG, displayModeBar: false } : CONFIG;
}

/** A plot title at the top left, out of the toolbar's way. */
function leftTitle(title) {
  if (!title) return title;
  const t = typeof title === "string" ? { text: title } : title;
  return { x: 0, xref: "paper", xanchor: "left", ...t };
}

export function plotlyReady() {
  return typeof window.Plotly !== "undefined";
}

/**
 * Legends sit above the plot area (plotly widens the top margin to fit them) and axis titles get
 * automargin, so a legend never covers an axis title; titles, where a plot has one, are short.
 */
const BASE_LAYOUT = {
  margin: { l: 60, r: 20, t: 36, b: 48 },
  legend: { orientation: "h", x: 0, xanchor: "left", y: 1.02, yanchor: "bottom" },
};

/** Reference lines and markers: near-black on light, near-white on dark. */
export function ink(dark = isDark()) {
  return dark ? "#d0d7de" : "#111111";
}

/** The colours of the current theme as a plotly layout (a template reaches every axis and scene). */
export function themeLayout(dark = isDark()) {
  const fg = dark ? "#e6edf3" : "#1b1f24";
  const grid = dark ? "#30363d" : "#e5e7eb";
  const bg = dark ? "#161b22" : "#ffffff";
  const axis = { gridcolor: grid, zerolinecolor: grid, linecolor: grid, automargin: true, title: { standoff: 8 } };
  const axis3d = { gridcolor: grid, zerolinecolor: grid, linecolor: grid, backgroundcolor: bg };
  return {
    paper_bgcolor: bg, plot_bgcolor: bg,
    font: { family: "system-ui, sans-serif", size: 12, color: fg },
    template: { layout: { xaxis: axis, yaxis: axis, scene: { xaxis: axis3d, yaxis: axis3d, zaxis: axis3d } } },
  };
}

/** Draw (or redraw) a plot into `el`; returns a promise. A missing plotly leaves a note, not an error. */
export function draw(el, traces, layout = {}) {
  if (!plotlyReady()) {
    el.textContent = "plotly.js is not loaded (/vendor/plotly.min.js), so this plot cannot be drawn.";
    return Promise.resolve(null);
  }
  el.classList.add("plotted");
  const full = { ...BASE_LAYOUT, ...themeLayout(), ...layout };
  if (full.title) { // the toolbar stands on the right edge, clear of the title in the top margin
    full.title = leftTitle(full.title);
    full.modebar = { orientation: "v", ...full.modebar };
    full.margin = { ...BASE_LAYOUT.margin, ...full.margin, r: Math.max(full.margin?.r ?? 0, 36) };
  }
  return window.Plotly.react(el, traces, full, configNow());
}

/** Recolour every drawn plot when the theme changes (reference traces swap their ink too). */
onThemeChange((dark) => {
  if (!plotlyReady()) return;
  const from = ink(!dark);
  const to = ink(dark);
  for (const el of document.querySelectorAll(".plotted")) {
    const data = (el.data || []).map((t) => {
      const out = { ...t };
      if (t.line?.color === from) out.line = { ...t.line, color: to };
      if (t.marker?.color === from) out.marker = { ...t.marker, color: to };
      return out;
    });
    window.Plotly.react(el, data, { ...el.layout, ...themeLayout(dark) }, configNow());
  }
});

/** Crossing the narrow width (a rotated phone, a resized window) shows or hides the toolbars. */
window.matchMedia?.(NARROW).addEventListener?.("change", () => {
  if (!plotlyReady()) return;
  for (const el of document.querySelectorAll(".plotted")) window.Plotly.react(el, el.data, el.layout, configNow());
});

export function extend(el, update, indices) {
  if (!plotlyReady() || !el.classList.contains("plotted")) return;
  window.Plotly.extendTraces(el, update, indices);
}

export function relayout(el, update) {
  if (!plotlyReady() || !el.classList.contains("plotted")) return;
  window.Plotly.relayout(el, update);
}

/** Free plots (and their WebGL contexts) when a page goes away. */
export function purgeAll(root) {
  if (!plotlyReady()) return;
  for (const el of root.querySelectorAll(".plotted")) window.Plotly.purge(el);
}

export function logAxis(log, title) {
  return { type: log ? "log" : "linear", title: { text: title }, exponentformat: "power" };
}

/** Columns of an (N, k) array of rows. */
export function column(rows, k) {
  return rows.map((r) => r[k]);
}

/** Convergence plot of one job: best and mean cost per iteration. */
export function convergenceTraces(rows) {
  const x = rows.map((r) => r.iteration + 1);
  return [
    { name: "best cost", x, y: rows.map((r) => r.best_cost), mode: "lines", line: { color: COLORS[0], width: 2.5 } },
    { name: "mean cost of the population", x, y: rows.map((r) => r.mean_cost), mode: "lines",
      line: { color: COLORS[1], dash: "dash", width: 1.5 } },
  ];
}

/** 3-D reference (dashed) against flown path. */
export function trajectory3dTraces(traj, label = "flown") {
  const p = traj.position;
  const r = traj.reference;
  return [
    { type: "scatter3d", mode: "lines", name: "reference", x: column(r, 0), y: column(r, 1), z: column(r, 2),
      line: { color: ink(), width: 4, dash: "dash" } },
    { type: "scatter3d", mode: "lines", name: label, x: column(p, 0), y: column(p, 1), z: column(p, 2),
      line: { color: COLORS[0], width: 5 } },
    // a step's reference is one point: mark where it ends (and where the flight started)
    { type: "scatter3d", mode: "markers", name: "target (end of reference)", x: [r[r.length - 1][0]], y: [r[r.length - 1][1]],
      z: [r[r.length - 1][2]], marker: { symbol: "diamond", size: 6, color: ink() } },
    { type: "scatter3d", mode: "markers", name: "start", x: [p[0][0]], y: [p[0][1]], z: [p[0][2]],
      marker: { symbol: "circle-open", size: 6, color: COLORS[0] } },
  ];
}

export const AXIS_LABELS = ["x", "y", "z"];

/** x, y, z against time in three stacked panels, reference dashed. */
export function axesTraces(traj) {
  const traces = [];
  for (let k = 0; k < 3; k++) {
    const axis = k === 0 ? "" : String(k + 1);
    traces.push({ name: `${AXIS_LABELS[k]} reference`, x: traj.t, y: column(traj.reference, k), mode: "lines",
      xaxis: `x${axis}`, yaxis: `y${axis}`, line: { color: ink(), dash: "dash", width: 1.5 }, legendgroup: "ref",
      showlegend: k === 0 });
    traces.push({ name: `${AXIS_LABELS[k]} flown`, x: traj.t, y: column(traj.position, k), mode: "lines",
      xaxis: `x${axis}`, yaxis: `y${axis}`, line: { color: COLORS[k], width: 2 } });
  }
  return traces;
}

/** Three stacked panels (x, y, z against t); the page's heading names the flight. */
export function axesLayout() {
  return {
    grid: { rows: 3, columns: 1, pattern: "independent", ygap: 0.12 },
    yaxis: { title: { text: "x (m)" } }, yaxis2: { title: { text: "y (m)" } }, yaxis3: { title: { text: "z (m)" } },
    xaxis3: { title: { text: "t (s)" } },
  };
}

/**
 * "data" keeps true proportions, but a step's path is nearly a line and squeezes the scene until
 * its axis titles clip: below a 1:4 ratio of the spans, use a cube instead.
 */
export function aspectFor(traj) {
  const spans = [0, 1, 2].map((k) => {
    const v = [...column(traj.position, k), ...column(traj.reference, k)].filter(Number.isFinite);
    return v.length ? Math.max(...v) - Math.min(...v) : 0;
  });
  return Math.min(...spans) < Math.max(...spans) / 4 ? "cube" : "data";
}

/** Wind force components (eq. 20) against time; held over each step so t has one fewer point. */
export function windTraces(traj) {
  const t = traj.t.slice(0, traj.wind_force.length);
  return ["F_x", "F_y", "F_z"].map((name, k) => ({
    name, x: t, y: column(traj.wind_force, k), mode: "lines", line: { color: COLORS[k], dash: DASHES[k], width: 1.5 },
  }));
}

/**
 * Compare page panel: the statistics of docs/api.md "Comparison" for one measure at a time (the
 * final J, or any metric of any flight): per pair of set-ups compared, the rank-sum p, the smallest
 * p these n allow (with a warning where no p can reach 0.05), Vargha–Delaney A with its magnitude,
 * the median difference and the Hodges–Lehmann interval; for three or more set-ups on one problem,
 * Kruskal–Wallis and Dunn's Holm-corrected pairs; across problems, Friedman's mean ranks with a
 * critical-difference diagram (Demšar 2006).
 */

import { fill, h, labelCells } from "../../dom.js";
import { metricLabel, num, windLabel } from "../../format.js";
import { colourOf, draw, ink } from "../../plots.js";

const COST = "cost";

/** "cost" or "scenario|wind|metric": the measures the API has statistics for. */
function measures(cmp) {
  const keys = new Set();
  for (const p of cmp.pvalues || []) keys.add(`${p.scenario}|${p.wind}|${p.metric}`);
  for (const k of cmp.kruskal || []) if (k.metric !== COST) keys.add(`${k.scenario}|${k.wind}|${k.metric}`);
  return [COST, ...[...keys].sort()];
}

function measureLabel(key) {
  if (key === COST) return "final J (eq. 6)";
  const [scenario, wind, metric] = key.split("|");
  return `${metricLabel(metric)} · ${scenario} · ${windLabel(wind === "true")}`;
}

const pText = (p) => (p == null ? "—" : p < 1e-3 ? p.toExponential(2) : num(p, 3));

function pairRows(cmp, key) {
  const list = key === COST ? (cmp.cost_pvalues || []) : (cmp.pvalues || []).filter((p) => `${p.scenario}|${p.wind}|${p.metric}` === key);
  return list.map((p) => {
    const md = p.median_diff || {};
    const ci = md.low == null ? "—" : `${num(md.hl)} [${num(md.low)}, ${num(md.high)}] at ${(100 * md.confidence).toFixed(1)} %`;
    return h("tr", { dataset: { pair: `${p.a}|${p.b}`, p: p.p ?? "", a: p.a_lower ?? "" } },
      h("th", { scope: "row" }, `${p.a} vs ${p.b}`), h("td", { class: "num" }, `${p.n[0]} / ${p.n[1]}`),
      h("td", { class: "num" }, pText(p.p), p.p != null && p.p < 0.05 ? " *" : ""), h("td", { class: "num" }, pText(p.min_p)),
      h("td", { class: "num" }, p.a_lower == null ? "—" : `${num(p.a_lower, 2)} (${p.magnitude})`),
      h("td", { class: "num" }, num(md.diff)), h("td", { class: "num" }, ci),
      h("td", { class: "wrap warning" }, p.warning || ""));
  });
}

function pairTable(cmp, key) {
  const rows = pairRows(cmp, key);
  if (!rows.length) return h("p", { class: "empty" }, "No two set-ups compared on this measure (same problem and budget needed).");
  return h("div", { class: "table-wrap" }, labelCells(h("table", { id: "stats-pairs" },
    h("caption", {}, `Pairs of set-ups: ${measureLabel(key)} (A = P(first lower); lower is better)`),
    h("thead", {}, h("tr", {}, ["pair", "n", "rank-sum p", "smallest possible p", "A (magnitude)", "median difference", "Hodges–Lehmann [interval]", "warning"]
      .map((c, i) => h("th", { scope: "col", class: i && i < 7 ? "num" : "" }, c)))),
    h("tbody", {}, rows))));
}

function kruskalTable(cmp, key) {
  const list = (cmp.kruskal || []).filter((k) => (key === COST ? k.metric === COST : `${k.scenario}|${k.wind}|${k.metric}` === key));
  if (!list.length) return null;
  const rows = list.flatMap((k) => [
    h("tr", { class: "kruskal", dataset: { problem: k.problem, budget: k.budget } }, h("th", { scope: "row" }, `${k.problem} · ${k.budget} evaluations`),
      h("td", { class: "num" }, `H = ${num(k.h, 4)}, df = ${k.df}`), h("td", { class: "num" }, pText(k.p)), h("td", {}, "Kruskal–Wallis")),
    ...k.dunn.map((d) => h("tr", { class: "dunn", dataset: { pair: `${d.a}|${d.b}`, pHolm: d.p_holm } }, h("th", { scope: "row" }, `${d.a} vs ${d.b}`),
      h("td", { class: "num" }, `z = ${num(d.z, 3)}`), h("td", { class: "num" }, pText(d.p_holm), d.p_holm < 0.05 ? " *" : ""),
      h("td", {}, `Dunn, Holm-adjusted (raw p ${pText(d.p)})`))),
  ]);
  return h("div", { class: "table-wrap" }, labelCells(h("table", { id: "stats-kruskal" },
    h("caption", {}, "Three or more set-ups on one problem: Kruskal–Wallis, then Dunn's pairs with Holm's correction"),
    h("thead", {}, h("tr", {}, ["test", "statistic", "p", "what"].map((c, i) => h("th", { scope: "col", class: i === 1 || i === 2 ? "num" : "" }, c)))),
    h("tbody", {}, rows))));
}

function friedmanBlock(f, i) {
  const plot = h("div", { class: "plot short", id: `cd-diagram-${i}`, role: "img", "aria-label": `Critical-difference diagram: mean ranks of ${f.tuners.join(", ")} over ${f.problems.join(", ")}` });
  const ranks = Object.entries(f.mean_ranks).sort((a, b) => a[1] - b[1]);
  const table = h("div", { class: "table-wrap" }, labelCells(h("table", { class: "stats-friedman", dataset: { budget: f.budget } },
    h("caption", {}, `Friedman over ${f.problems.join(", ")} (${f.budget} evaluations): χ² = ${num(f.chi2, 4)}, df = ${f.df}, p = ${pText(f.p)}; CD = ${num(f.cd, 3)} at α = ${f.alpha}`),
    h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "tuner"), h("th", { scope: "col", class: "num" }, "mean rank"),
      f.problems.map((p) => h("th", { scope: "col", class: "num" }, `median J · ${p}`)))),
    h("tbody", {}, ranks.map(([t, r]) => h("tr", { dataset: { tuner: t, rank: r } }, h("th", { scope: "row" }, t), h("td", { class: "num" }, num(r, 3)),
      f.values.map((row) => h("td", { class: "num" }, num(row[f.tuners.indexOf(t)])))))))));
  const drawIt = () => {
    const traces = ranks.map(([t, r], k) => ({ x: [r], y: [0], mode: "markers+text", text: [t], textposition: k % 2 ? "bottom center" : "top center",
      marker: { size: 10, color: colourOf(t, k) }, name: t, showlegend: false, hovertemplate: `${t}: mean rank %{x:.3f}<extra></extra>` }));
    f.cliques.forEach((c, k) => {
      const xs = c.map((t) => f.mean_ranks[t]);
      traces.push({ x: [Math.min(...xs), Math.max(...xs)], y: [-0.35 - 0.15 * k, -0.35 - 0.15 * k], mode: "lines", line: { color: ink(), width: 4 },
        showlegend: false, hoverinfo: "skip" });
    });
    const best = Math.min(...ranks.map((r) => r[1]));
    traces.push({ x: [best, best + f.cd], y: [0.6, 0.6], mode: "lines+text", text: ["", `CD ${num(f.cd, 3)}`], textposition: "top left",
      line: { color: ink(), width: 2 }, showlegend: false, hoverinfo: "skip" });
    return draw(plot, traces, { height: 220, margin: { l: 20, r: 20, t: 20, b: 40 }, xaxis: { title: { text: "mean rank (1 = best)" }, range: [0.5, f.k + 0.5], dtick: 1 },
      yaxis: { visible: false, range: [-0.4 - 0.15 * f.cliques.length, 0.9] } });
  };
  return { el: [table, plot, h("p", { class: "hint" }, "Bars join tuners whose mean ranks differ by less than the critical difference (Nemenyi): those are not told apart.")], draw: drawIt };
}

export function statsPanel(ctx) {
  const { cmp } = ctx;
  const select = h("select", { id: "stats-measure" }, measures(cmp).map((k) => h("option", { value: k }, measureLabel(k))));
  const body = h("div", { id: "stats-body" });
  const render = () => fill(body, pairTable(cmp, select.value), kruskalTable(cmp, select.value));
  select.addEventListener("change", render);
  render();
  const blocks = (cmp.friedman || []).map(friedmanBlock);
  return {
    el: h("section", { class: "card", id: "cmp-stats", "aria-labelledby": "h-stats" },
      h("div", { class: "row spread" }, h("h2", { id: "h-stats" }, "Statistics"),
        h("div", { class: "field inline" }, h("label", { for: "stats-measure" }, "Measure"), select)),
      body,
      blocks.length ? [h("h3", {}, "Across problems: Friedman test and critical-difference diagram"), blocks.map((b) => b.el)] : null),
    draw: () => Promise.all(blocks.map((b) => b.draw())),
  };
}

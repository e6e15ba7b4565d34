/**
 * Job page panel: one flight of the best gains at a time (tabs per scenario × wind): the 3-D path,
 * x/y/z against time and the wind forces (the paper's Figures 3–9), links to the 3-D playback and
 * its offline export, and the playback embedded on demand.
 */

import { api, viewerUrl } from "../../api.js";
import { fill, h, toast } from "../../dom.js";
import { windLabel } from "../../format.js";
import { aspectFor, axesLayout, axesTraces, draw, trajectory3dTraces, windTraces } from "../../plots.js";

export function flightsPanel(ctx) {
  const el = h("section", { class: "card", id: "flights", "aria-labelledby": "h-flights", hidden: true });
  const tabs = h("div", { class: "tabs", role: "group", "aria-label": "Flight" });
  const flightTitle = h("h3", {});
  const plot3d = h("div", { class: "plot tall", id: "plot-3d", role: "img", "aria-label": "3-D path, reference against flown" });
  const plotAxes = h("div", { class: "plot tall", id: "plot-axes", role: "img", "aria-label": "x, y, z against time" });
  const plotWind = h("div", { class: "plot short", id: "plot-wind", role: "img", "aria-label": "wind forces against time" });
  const windNote = h("p", { class: "hint" });
  const flightLinks = h("p", {});
  const embed = h("details", { id: "viewer-embed" }, h("summary", {}, "3-D playback here (viser, loads on demand)"));
  embed.addEventListener("toggle", () => updateEmbed());
  const trajCache = new Map();
  let current = null;

  function render(evaluations) {
    el.hidden = !evaluations.length;
    if (!evaluations.length) { fill(el); return; }
    fill(tabs, evaluations.map((r) => h("button", { type: "button", "aria-pressed": "false", dataset: { scenario: r.scenario, wind: String(r.wind) },
      onclick: () => select(r.scenario, r.wind) }, `${r.scenario} · ${windLabel(r.wind)}`)));
    const viewerOff = !ctx.info.viser_url;
    fill(el, h("h2", { id: "h-flights" }, "Flights"), tabs, flightTitle, flightLinks,
      h("div", { class: "grid-2" }, plot3d, plotAxes), windNote, plotWind,
      viewerOff ? h("p", { class: "hint" }, "The 3-D viewer is not running on this server (started with --no-viewer), so playback links will say so.") : null,
      embed);
    const first = evaluations[0];
    select(first.scenario, first.wind);
  }

  async function select(scenario, wind) {
    const id = ctx.id;
    current = { scenario, wind };
    for (const b of tabs.querySelectorAll("button")) b.setAttribute("aria-pressed", String(b.dataset.scenario === scenario && b.dataset.wind === String(wind)));
    fill(flightTitle, `${scenario} · ${windLabel(wind)}`);
    const exportUrl = `/api/viewer/export?jobs=${id}&scenario=${encodeURIComponent(scenario)}&wind=${wind ? 1 : 0}&format=html`;
    fill(flightLinks, h("span", { class: "row" },
      h("a", { href: viewerUrl(id, scenario, wind), target: "_blank", rel: "noopener", class: "viewer-link" }, "Open the 3-D playback of this flight ↗"),
      h("a", { href: exportUrl, download: "" }, "download it as an offline page")));
    updateEmbed();
    const key = `${scenario}|${wind}`;
    try {
      if (!trajCache.has(key)) trajCache.set(key, api.trajectory(id, scenario, wind));
      const traj = await trajCache.get(key);
      if (current.scenario !== scenario || current.wind !== wind) return;
      await draw(plot3d, trajectory3dTraces(traj, `flown (job ${id})`), {
        title: { text: `3-D path: ${scenario}, ${windLabel(wind)}${traj.diverged ? " (diverged)" : ""}` },
        scene: { xaxis: { title: { text: "x (m)" } }, yaxis: { title: { text: "y (m)" } }, zaxis: { title: { text: "z (m)" } }, aspectmode: aspectFor(traj) },
        margin: { l: 10, r: 10, t: 40, b: 10 }, legend: { orientation: "h", x: 0, y: 0, yanchor: "top" } });
      await draw(plotAxes, axesTraces(traj), axesLayout());
      if (wind) {
        windNote.textContent = "";
        plotWind.hidden = false;
        await draw(plotWind, windTraces(traj), { xaxis: { title: { text: "t (s)" } }, yaxis: { title: { text: "wind force, eq. 20 (N)" } } });
      } else {
        plotWind.hidden = true;
        windNote.textContent = "No wind on this flight: pick a “with wind” tab for the wind forces.";
      }
    } catch (err) {
      trajCache.delete(key);
      toast(`Could not load the ${scenario} trajectory: ${err.message}`, { error: true });
    }
  }

  function updateEmbed() {
    if (!current) return;
    let frame = embed.querySelector("iframe");
    if (!embed.open) {
      frame?.remove(); // a closed embed must not keep a WebGL client (and a core) busy
      return;
    }
    const src = viewerUrl(ctx.id, current.scenario, current.wind);
    if (!frame) {
      frame = h("iframe", { class: "viewer", title: "3-D playback (viser)", loading: "lazy" });
      embed.append(frame);
    }
    if (frame.getAttribute("src") !== src) frame.setAttribute("src", src);
  }

  return {
    el,
    results: render,
    showFlight({ scenario, wind, scroll = false }) {
      const done = select(scenario, wind);
      if (scroll) el.scrollIntoView({ block: "start" });
      return done;
    },
  };
}

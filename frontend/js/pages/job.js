/**
 * Job: one tuning run. Its configuration, the 18 gains by axis and term, the convergence curve
 * (extended live from `progress` events while it runs), the evaluation of the best gains on each
 * scenario with and without wind (metrics, 3-D path, x/y/z against time, wind forces: the
 * analogues of the paper's Figures 3–9), downloads, and the 3-D playback (linked and embeddable).
 */

import { api, info, viewerUrl } from "../api.js";
import { download, fill, h, toast } from "../dom.js";
import { bufferedEvents } from "../events.js";
import { dateTime, duration, FINISHED, gain, metricLabel, num, scenarioName, windLabel } from "../format.js";
import { actionButtons, progressBar, statusBadge, updateProgressBar } from "../jobui.js";
import {
  axesLayout, axesTraces, convergenceTraces, draw, extend, logAxis, purgeAll, relayout, trajectory3dTraces, windTraces,
} from "../plots.js";

const AXES = ["x", "y", "z", "phi", "theta", "psi"];
const TERMS = ["kp", "ki", "kd"];
const TABLE_METRICS = [
  "rmse", "mae", "iae", "itae", "control_effort",
  "overshoot_pct_x", "overshoot_pct_y", "overshoot_pct_z", "settling_time_s_x", "settling_time_s_y", "settling_time_s_z",
];

export async function mount(root, params) {
  const id = Number(params.id);
  const live = bufferedEvents(["job", "progress"]);
  let job;
  try {
    job = await api.job(id);
  } catch (err) {
    live.off();
    if (err.status === 404) {
      fill(root, h("h1", {}, `Job #${id}`), h("p", { role: "alert" }, `No job ${id} (it may have been deleted). `, h("a", { href: "#/jobs" }, "Back to the jobs.")));
      return null;
    }
    throw err;
  }
  const serverInfo = await info().catch(() => ({}));

  // ---- skeleton ---------------------------------------------------------------------------------
  const title = h("h1", {});
  const statusEl = h("span", { id: "job-status" });
  const progressEl = h("div", { class: "row", id: "job-progress" });
  const actionsEl = h("div", { class: "row" });
  const errorEl = h("div", { role: "alert" });
  const configEl = h("section", { class: "card", "aria-labelledby": "h-config" });
  const gainsEl = h("section", { class: "card", id: "gains", "aria-labelledby": "h-gains" });
  const logToggle = h("input", { type: "checkbox", id: "conv-log", checked: true });
  const convPlot = h("div", { class: "plot", id: "convergence-plot", role: "img", "aria-label": "Convergence: best and mean cost per iteration" });
  const convNote = h("p", { class: "hint", "aria-live": "polite" });
  const evalEl = h("section", { class: "card", id: "evaluations", "aria-labelledby": "h-eval" });
  const flightsEl = h("section", { class: "card", id: "flights", "aria-labelledby": "h-flights" });

  fill(root,
    h("p", {}, h("a", { href: "#/jobs" }, "← Jobs")),
    h("div", { class: "row spread" }, title, statusEl),
    h("div", { class: "row spread card" }, progressEl, actionsEl),
    errorEl,
    configEl,
    gainsEl,
    h("section", { class: "card", "aria-labelledby": "h-conv" },
      h("div", { class: "row spread" }, h("h2", { id: "h-conv" }, "Convergence"),
        h("div", { class: "field inline" }, logToggle, h("label", { for: "conv-log" }, "log scale"))),
      convPlot, convNote),
    evalEl,
    flightsEl);

  // ---- header, progress, actions ------------------------------------------------------------------
  let bar = null;
  function renderHeader() {
    document.title = `Job #${job.id} · quadtune`;
    fill(title, `Job #${job.id} · ${job.algorithm} · ${scenarioName(job.scenario)} · seed ${job.seed}`);
    fill(statusEl, statusBadge(job.status));
    bar = progressBar(job);
    fill(progressEl, bar, h("span", { id: "job-time" }, timeText()), h("span", {}, "best J = ", h("strong", { id: "job-best" }, num(job.best_cost))));
    fill(actionsEl, actionButtons(job, (kind, result) => {
      if (kind === "delete") location.hash = "#/jobs";
      else if (kind === "retry" && result?.id) location.hash = `#/jobs/${result.id}`;
      else if (result) onJob(result);
    }, { small: false }), h("a", { class: "button", href: `#/new?from=${job.id}` }, "Edit & resubmit"));
    fill(errorEl, job.error ? h("div", { class: "card form-errors" }, h("strong", {}, "Error: "), h("pre", { class: "config" }, job.error)) : null);
  }
  function timeText() {
    if (job.status === "queued") return "waiting for a worker";
    const eta = job.status === "running" ? ` · ${job.eta_s == null ? "estimating…" : `${duration(job.eta_s)} left`}` : "";
    return `${duration(job.elapsed_s)} elapsed${eta}`;
  }

  // ---- configuration --------------------------------------------------------------------------------
  function renderConfig() {
    const hyper = Object.entries(job.hyper || {}).map(([k, v]) => `${k} = ${v}`).join(", ") || "none";
    const rows = [
      ["Algorithm", job.algorithm], ["Tuning scenario(s)", (job.scenarios || []).map((s) => JSON.stringify(s)).join("; ") || job.scenario],
      ["Population × iterations", `${job.population} × ${job.iterations} (${job.evaluations ?? 0} evaluations so far)`],
      ["Seed", job.seed], ["Wind seeds", job.wind_seeds?.length ? job.wind_seeds.join(", ") : "none (no wind)"],
      ["α (eq. 6)", job.alpha], ["Duration override", job.duration ?? "none"], ["Hyper-parameters", hyper],
      ["Experiment", job.experiment_id ? h("a", { href: `#/compare?experiment=${job.experiment_id}` }, `#${job.experiment_id} (compare)`) : "none"],
      ["Label", job.label || "—"], ["Created", dateTime(job.created_at)], ["Started", dateTime(job.started_at)],
      ["Finished", dateTime(job.finished_at)], ["Attempts", job.attempts ?? "—"], ["Code version", h("code", {}, job.code_version || "—")],
    ];
    fill(configEl, h("h2", { id: "h-config" }, "Configuration"),
      h("dl", { class: "config" }, rows.map(([k, v]) => [h("dt", {}, k), h("dd", {}, v)])),
      h("details", {}, h("summary", {}, "Full configuration (JSON)"), h("pre", { class: "config" }, JSON.stringify(job.config ?? job, null, 2))));
  }

  // ---- gains ------------------------------------------------------------------------------------------
  let evaluations = [];
  function renderGains() {
    const g = job.gains;
    const table = h("table", { id: "gains-table" },
      h("caption", {}, g ? "Best gains found (search bounds on hover)" : "Gains: shown once the job has succeeded"),
      h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "axis"), TERMS.map((t) => h("th", { scope: "col", class: "num" }, t)))),
      h("tbody", {}, AXES.map((axis, a) => h("tr", { dataset: { axis } }, h("th", { scope: "row" }, axis), TERMS.map((term, t) => {
        const i = 3 * a + t;
        return h("td", { class: "num", dataset: { gain: `${term}_${axis}`, index: i },
          title: `bounds [${job.lower?.[i] ?? "?"}, ${job.upper?.[i] ?? "?"}]` }, g ? gain(g[i]) : "—");
      })))));
    const dl = h("div", { class: "row" },
      h("button", { type: "button", id: "download-gains", disabled: !g, onclick: downloadGains }, "Download gains (JSON)"),
      h("button", { type: "button", id: "download-metrics", disabled: !evaluations.length, onclick: downloadMetrics }, "Download metrics (CSV)"),
      h("a", { class: "button", href: `/api/export/convergence.csv?jobs=${job.id}`, download: `job-${job.id}-convergence.csv` }, "Convergence (CSV)"));
    fill(gainsEl, h("h2", { id: "h-gains" }, "Gains"), h("div", { class: "table-wrap" }, table), dl);
  }
  function downloadGains() {
    const byAxis = Object.fromEntries(AXES.map((axis, a) => [axis, Object.fromEntries(TERMS.map((t, k) => [t, job.gains[3 * a + k]]))]));
    const out = { job_id: job.id, algorithm: job.algorithm, seed: job.seed, scenario: job.scenario, best_cost: job.best_cost,
      code_version: job.code_version, gain_names: AXES.flatMap((axis) => TERMS.map((t) => `${t}_${axis}`)), gains: job.gains, by_axis: byAxis };
    download(`job-${job.id}-gains.json`, JSON.stringify(out, null, 2), "application/json");
  }
  function downloadMetrics() {
    const cols = Object.keys(evaluations[0]);
    const cell = (v) => (v === null || v === undefined ? "" : /[",\n]/.test(String(v)) ? `"${String(v).replace(/"/g, '""')}"` : String(v));
    const lines = [["job_id", ...cols].join(","), ...evaluations.map((r) => [job.id, ...cols.map((c) => cell(r[c]))].join(","))];
    download(`job-${job.id}-metrics.csv`, `${lines.join("\n")}\n`, "text/csv");
  }

  // ---- convergence (live) ---------------------------------------------------------------------------
  let conv = [];
  let refetching = false;
  const convLayout = () => ({ title: { text: "Cost J (eq. 6) per iteration" }, xaxis: { title: { text: "iteration" } },
    yaxis: logAxis(logToggle.checked, "cost J") });
  async function loadConvergence() {
    conv = await api.convergence(id);
    convNote.textContent = conv.length ? "" : "No iteration finished yet.";
    await draw(convPlot, convergenceTraces(conv), convLayout());
  }
  logToggle.addEventListener("change", () => relayout(convPlot, { "yaxis.type": logToggle.checked ? "log" : "linear" }));
  function onProgress(p) {
    // Once a job has ended, the stored rows are the truth (a cancelled iteration is not kept).
    if (p.job_id !== id || FINISHED.has(job.status)) return;
    Object.assign(job, { iteration: p.iteration, iterations: p.iterations, best_cost: p.best_cost, evaluations: p.evaluations,
      elapsed_s: p.elapsed_s, eta_s: p.eta_s });
    if (job.status === "queued") { job.status = "running"; fill(statusEl, statusBadge(job.status)); }
    if (bar) updateProgressBar(bar, job);
    root.querySelector("#job-time").textContent = timeText();
    root.querySelector("#job-best").textContent = num(job.best_cost);
    const last = conv.length ? conv[conv.length - 1].iteration + 1 : 0; // completed iterations plotted
    if (p.iteration === last + 1) {
      conv.push({ iteration: p.iteration - 1, best_cost: p.best_cost, mean_cost: p.mean_cost, evaluations: p.evaluations, elapsed_s: p.elapsed_s });
      convNote.textContent = "";
      if (conv.length === 1) draw(convPlot, convergenceTraces(conv), convLayout());
      else extend(convPlot, { x: [[p.iteration], [p.iteration]], y: [[p.best_cost], [p.mean_cost]] }, [0, 1]);
    } else if (p.iteration > last + 1 && !refetching) {
      // a gap (events missed while the stream was down): the stored rows are the truth
      refetching = true;
      loadConvergence().finally(() => { refetching = false; });
    }
  }

  // ---- evaluations and flights ---------------------------------------------------------------------
  const trajCache = new Map();
  let current = null;
  async function loadResults() {
    evaluations = job.status === "succeeded" ? await api.evaluations(id) : [];
    renderGains();
    renderEvaluations();
    renderFlights();
  }
  function renderEvaluations() {
    if (!evaluations.length) {
      fill(evalEl, h("h2", { id: "h-eval" }, "Evaluation of the best gains"),
        h("p", { class: "empty" }, job.status === "succeeded" ? "No evaluations stored." : "The best gains are flown on the paper's three scenarios, with and without wind, once the job has succeeded."));
      return;
    }
    const table = h("table", { id: "metrics-table" },
      h("caption", {}, "Metrics of the best gains (eq. 13–17; Table 3 figures per axis)"),
      h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "scenario"), h("th", { scope: "col" }, "wind"),
        TABLE_METRICS.map((k) => h("th", { scope: "col", class: "num" }, metricLabel(k))), h("th", { scope: "col" }, "flight"))),
      h("tbody", {}, evaluations.map((r) => h("tr", { dataset: { scenario: r.scenario, wind: String(r.wind) } },
        h("th", { scope: "row" }, r.scenario, r.diverged ? h("span", { class: "diverged" }, " ⚠ diverged") : ""),
        h("td", {}, r.wind ? `wind (seed ${r.wind_seed ?? "?"})` : "no wind"),
        TABLE_METRICS.map((k) => h("td", { class: "num", dataset: { metric: k } }, num(r[k]))),
        h("td", {}, h("div", { class: "row" },
          h("button", { type: "button", class: "small", onclick: () => { select(r.scenario, r.wind); flightsEl.scrollIntoView({ block: "start" }); } }, "plots"),
          h("a", { href: viewerUrl(id, r.scenario, r.wind), target: "_blank", rel: "noopener", class: "viewer-link" }, "3-D playback ↗")))))));
    fill(evalEl, h("h2", { id: "h-eval" }, "Evaluation of the best gains"), h("div", { class: "table-wrap" }, table));
  }

  const tabs = h("div", { class: "tabs", role: "group", "aria-label": "Flight" });
  const flightTitle = h("h3", {});
  const plot3d = h("div", { class: "plot tall", id: "plot-3d", role: "img", "aria-label": "3-D path, reference against flown" });
  const plotAxes = h("div", { class: "plot tall", id: "plot-axes", role: "img", "aria-label": "x, y, z against time" });
  const plotWind = h("div", { class: "plot short", id: "plot-wind", role: "img", "aria-label": "wind forces against time" });
  const windNote = h("p", { class: "hint" });
  const flightLinks = h("p", {});
  const embed = h("details", { id: "viewer-embed" }, h("summary", {}, "3-D playback here (viser, loads on demand)"));
  embed.addEventListener("toggle", () => updateEmbed());

  function renderFlights() {
    flightsEl.hidden = !evaluations.length;
    if (!evaluations.length) { fill(flightsEl); return; }
    fill(tabs, evaluations.map((r) => h("button", { type: "button", "aria-pressed": "false", dataset: { scenario: r.scenario, wind: String(r.wind) },
      onclick: () => select(r.scenario, r.wind) }, `${r.scenario} · ${windLabel(r.wind)}`)));
    const viewerOff = !serverInfo.viser_url;
    fill(flightsEl, h("h2", { id: "h-flights" }, "Flights"), tabs, flightTitle, flightLinks,
      h("div", { class: "grid-2" }, plot3d, plotAxes), windNote, plotWind,
      viewerOff ? h("p", { class: "hint" }, "The 3-D viewer is not running on this server (started with --no-viewer), so playback links will say so.") : null,
      embed);
    const first = evaluations[0];
    select(first.scenario, first.wind);
  }

  async function select(scenario, wind) {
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
        scene: { xaxis: { title: { text: "x (m)" } }, yaxis: { title: { text: "y (m)" } }, zaxis: { title: { text: "z (m)" } }, aspectmode: "data" },
        margin: { l: 0, r: 0, t: 40, b: 0 }, legend: { orientation: "h", y: 0 } });
      await draw(plotAxes, axesTraces(traj), axesLayout(`x, y, z against time: ${scenario}, ${windLabel(wind)}`));
      if (wind) {
        windNote.textContent = "";
        plotWind.hidden = false;
        await draw(plotWind, windTraces(traj), { title: { text: "Wind forces (eq. 20)" }, xaxis: { title: { text: "t (s)" } }, yaxis: { title: { text: "force (N)" } } });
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
    const src = viewerUrl(id, current.scenario, current.wind);
    if (!frame) {
      frame = h("iframe", { class: "viewer", title: "3-D playback (viser)", loading: "lazy" });
      embed.append(frame);
    }
    if (frame.getAttribute("src") !== src) frame.setAttribute("src", src);
  }

  // ---- live job events ----------------------------------------------------------------------------
  function onJob(j) {
    if (j.id !== id) return;
    const was = job.status;
    job = { ...job, ...j };
    renderHeader();
    renderConfig();
    if (j.status !== was && FINISHED.has(j.status)) {
      loadConvergence().catch(() => {});
      loadResults().catch((err) => toast(`Could not load the results: ${err.message}`, { error: true }));
    }
  }

  renderHeader();
  renderConfig();
  renderGains();
  try {
    await Promise.all([loadConvergence(), loadResults()]);
  } catch (err) {
    live.off();
    throw err;
  }
  live.start({ job: onJob, progress: onProgress });
  return () => { live.off(); purgeAll(root); };
}

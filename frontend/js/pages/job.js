/**
 * Job: one tuning run, as a list of panels (frontend/js/panels.js): header (status, progress,
 * actions), configuration, the 18 gains, the convergence curve (extended live while it runs), the
 * evaluation of the best gains on each scenario with and without wind, and the flights (3-D path,
 * x/y/z against time, wind forces: the paper's Figures 3–9, with the 3-D playback linked and
 * embeddable).
 *
 * Adding a panel: write `pages/job/<name>.js` exporting `<name>Panel(ctx) → {el, ...hooks}` and put
 * it in JOB_PANELS where it should appear. `ctx` holds `id`, `job` (kept current), `info`
 * (/api/info), `meta` (/api/meta), `evaluations`, `applyJob(job)` and `emit(hook, ...args)`. Hooks the page calls:
 * - `job(job, previous)`: at mount (previous = null) and whenever the job object changes;
 * - `progress(p)`: a live progress event of a running job (ctx.job already updated);
 * - `load()`: once at mount, awaited with the results (a failure fails the page);
 * - `finished()`: the job has just reached succeeded / failed / cancelled;
 * - `results(evaluations)`: the stored evaluations were loaded (empty until it succeeded);
 * - `showFlight({scenario, wind, scroll})`: a panel asked to show one flight's plots;
 * - `reconnected()`: the live stream is back after an outage (ctx.job refetched; reload what you show).
 */

import { api, info, meta } from "../api.js";
import { fill, h, toast } from "../dom.js";
import { bufferedEvents, liveState, onReconnect } from "../events.js";
import { FINISHED } from "../format.js";
import { mountPanels } from "../panels.js";
import { purgeAll } from "../plots.js";
import { configPanel } from "./job/config.js";
import { convergencePanel } from "./job/convergence.js";
import { crosscheckPanel } from "./job/crosscheck.js";
import { evaluationsPanel } from "./job/evaluations.js";
import { flightsPanel } from "./job/flights.js";
import { gainsPanel } from "./job/gains.js";
import { headerPanel } from "./job/header.js";
import { notesPanel } from "./job/notes.js";
import { robustnessPanel } from "./job/robustness.js";
import { stabilityPanel } from "./job/stability.js";

export const JOB_PANELS = [headerPanel, notesPanel, configPanel, gainsPanel, convergencePanel, evaluationsPanel, stabilityPanel,
  robustnessPanel, crosscheckPanel, flightsPanel];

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
  const ctx = { id, job, info: await info().catch(() => ({})), meta: await meta(), evaluations: [], applyJob: onJob };
  const page = mountPanels(JOB_PANELS, ctx);
  fill(root, h("p", {}, h("a", { href: "#/jobs" }, "← Jobs")), page.els);

  async function loadResults() {
    ctx.evaluations = ctx.job.status === "succeeded" ? await api.evaluations(id) : [];
    await page.emit("results", ctx.evaluations);
  }

  function onJob(j) {
    if (j.id !== id) return;
    const previous = ctx.job;
    ctx.job = { ...previous, ...j };
    page.emit("job", ctx.job, previous);
    if (j.status !== previous.status && FINISHED.has(j.status)) {
      page.emit("finished");
      loadResults().catch((err) => toast(`Could not load the results: ${err.message}`, { error: true }));
    }
  }

  function onProgress(p) {
    // Once a job has ended, the stored rows are the truth (a cancelled iteration is not kept).
    if (p.job_id !== id || FINISHED.has(ctx.job.status)) return;
    Object.assign(ctx.job, { iteration: p.iteration, iterations: p.iterations, best_cost: p.best_cost, evaluations: p.evaluations,
      tuning_s: p.elapsed_s, eta_s: p.eta_s }); // elapsed: wall time (format.wallSeconds)
    if (ctx.job.status === "queued") ctx.job.status = "running";
    page.emit("progress", p);
  }

  await page.emit("job", ctx.job, null);
  try {
    await Promise.all([page.emit("load"), loadResults()]);
  } catch (err) {
    live.off();
    page.destroy();
    throw err;
  }
  live.start({ job: onJob, progress: onProgress });
  // After the stream was down, events may have been missed: refetch the job once it is back.
  const offState = onReconnect(liveState(), () => {
    api.job(id).then((j) => { onJob(j); return page.emit("reconnected"); })
      .catch((err) => toast(`Could not refresh the job: ${err.message}`, { error: true }));
  });
  return () => { live.off(); offState(); page.destroy(); purgeAll(root); };
}

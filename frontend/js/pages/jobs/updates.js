/**
 * Jobs page: how the loaded list changes after the first load, in one place. A job object pushed
 * by the stream or answered by an action is merged in (`upsert`), live numbers update a running
 * job (`progress`), a deletion removes it (`deleted`), older jobs are appended (`loadMore`), and
 * after an outage the newest page is fetched again (`resync`). Each changes `ctx.jobs`,
 * `ctx.total` or `ctx.selected`, tells the panels through `ctx.emit` and calls `ctx.refresh()`.
 */

import { api } from "../../api.js";
import { toast } from "../../dom.js";

export const PAGE = 500; // jobs per request: the first load, each "Load older jobs", a resync

export function jobUpdates(ctx) {
  function upsert(job) {
    const known = ctx.jobs.get(job.id);
    ctx.jobs.set(job.id, { ...known, ...job });
    ctx.emit("changed", ctx.jobs.get(job.id));
    if (!known) ctx.total += 1;
    ctx.refresh();
  }

  function progress(p) {
    const job = ctx.jobs.get(p.job_id);
    if (!job) return;
    Object.assign(job, { iteration: p.iteration, iterations: p.iterations, best_cost: p.best_cost,
      evaluations: p.evaluations, tuning_s: p.elapsed_s, eta_s: p.eta_s }); // elapsed: wall time (format.wallSeconds)
    if (job.status === "queued") job.status = "running";
    ctx.emit("progress", job);
    if (ctx.state.sort === "progress" || ctx.state.sort === "best_cost") ctx.refresh();
  }

  function deleted({ job_id: id }) {
    if (!ctx.jobs.has(id)) return;
    ctx.jobs.delete(id);
    ctx.selected.delete(id);
    ctx.emit("deleted", id);
    ctx.total = Math.max(0, ctx.total - 1);
    ctx.emit("selection");
    ctx.refresh();
  }

  /** Apply what the server answered at once; the pushed event that follows changes nothing more. */
  function afterAction(id, kind, result) {
    if (kind === "delete") deleted({ job_id: id });
    else if (result && result.id) upsert(result);
  }

  async function loadMore() {
    try {
      const older = await api.jobs({ limit: PAGE, offset: ctx.jobs.size });
      ctx.total = older.total;
      for (const j of older.items) if (!ctx.jobs.has(j.id)) ctx.jobs.set(j.id, j);
      ctx.refresh();
    } catch (err) {
      toast(`Could not load more jobs: ${err.message}`, { error: true });
    }
  }

  /** After the stream was down, events may have been missed: merge in the newest page once. */
  function resync() {
    api.jobs({ limit: PAGE }).then((p) => {
      for (const j of p.items) if (!ctx.jobs.has(j.id) || ctx.jobs.get(j.id).status !== j.status) upsert(j);
    }).catch((err) => toast(`Could not refresh the jobs: ${err.message}`, { error: true }));
  }

  return { upsert, progress, deleted, afterAction, loadMore, resync };
}

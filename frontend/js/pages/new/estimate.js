/**
 * New-job form panel "Time estimate": before submitting, about how long the job or the experiment
 * will take here. GET /api/estimate gives the kernel's speed measured on this service's own recent
 * jobs (quadtune.jobs.estimate: flight-seconds per second of tuning loop, and the wall time a job
 * spends beyond its loop); each job's tuning budget in flight-seconds is population × iterations ×
 * scenario durations × wind settings (jobs.config.flight_seconds), an upper bound since diverging
 * flights stop early. The service runs `workers` jobs at a time.
 */

import { api } from "../../api.js";
import { h } from "../../dom.js";
import { duration } from "../../format.js";

/** Flight-seconds of one job's tuning run (quadtune.jobs.config.flight_seconds). */
export function flightSeconds(ctx, { population, iterations, scenarios, duration: dur, wind_seeds: winds }) {
  const per = scenarios.reduce((acc, s) => acc + (dur ?? ctx.m.scenario_durations?.[s] ?? 0), 0);
  return population * iterations * Math.max(1, (winds || []).length) * per;
}

/** The jobs a body would queue, each as its flight-seconds (a job: one; an experiment: each scenario alone). */
export function jobsOf(ctx, body, mode) {
  if (mode === "job") {
    const scenarios = body.scenarios || (body.scenario ? [body.scenario] : []);
    return [flightSeconds(ctx, { ...body, scenarios })];
  }
  const out = [];
  for (const s of body.scenarios || []) {
    const f = flightSeconds(ctx, { ...body, scenarios: [s] });
    for (let i = 0; i < (body.algorithms || []).length * (body.seeds || []).length; i++) out.push(f);
  }
  return out;
}

/** Wall time of `jobs` (flight-seconds each) on `speed.workers` processes: longest first, each to
 * the worker that frees up first. */
export function batchSeconds(jobs, speed) {
  const free = Array(Math.max(1, speed.workers || 1)).fill(0);
  for (const f of [...jobs].sort((a, b) => b - a)) {
    const i = free.indexOf(Math.min(...free));
    free[i] += speed.overhead_s + f / speed.flight_seconds_per_s;
  }
  return Math.max(...free);
}

export function estimatePanel(ctx) {
  const out = h("p", { id: "estimate", class: "hint", "aria-live": "polite" }, "Estimating the time…");
  let speed = null;
  api.estimate().then((s) => { speed = s; update(ctx.mode()); }).catch(() => { out.textContent = "No time estimate: the service did not say how fast it runs."; });

  function update(mode) {
    if (!speed) return;
    const { body } = ctx.collect();
    const jobs = jobsOf(ctx, body, mode);
    if (!jobs.length || jobs.some((f) => !Number.isFinite(f) || f <= 0)) {
      out.textContent = "Time estimate: fill in the budget and the scenarios first.";
      return;
    }
    const where = speed.source === "measured"
      ? `the kernel's speed measured on the last ${speed.measured_jobs} job(s) here`
      : "the benchmark's speed (no job timed here yet)";
    const total = jobs.reduce((a, b) => a + b, 0);
    out.textContent = `Estimated time: about ${duration(batchSeconds(jobs, speed))} for ${jobs.length} job(s) on ${speed.workers} worker(s) `
      + `(${Math.round(total).toLocaleString()} simulated flight-seconds at most, ${where}: `
      + `${Math.round(speed.flight_seconds_per_s).toLocaleString()} flight-seconds per second and ${speed.overhead_s.toFixed(1)} s per job besides).`;
  }
  return { el: out, wide: true, sync: update };
}

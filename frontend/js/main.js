/**
 * The dashboard's entry point: a hash router over four pages, the live-event connection and the
 * API-token dialog. Pages export `mount(root, params, query)` returning an optional cleanup.
 */

import { getToken, info, meta, setToken } from "./api.js";
import { fill, h } from "./dom.js";
import { onEvent, startEvents } from "./events.js";
import { useStatuses } from "./format.js";
import * as comparePage from "./pages/compare.js";
import * as experimentsPage from "./pages/experiments.js";
import * as jobPage from "./pages/job.js";
import * as jobsPage from "./pages/jobs.js";
import * as newPage from "./pages/new.js";
import { usePalette } from "./plots.js";
import { setupThemeToggle } from "./theme.js";

const ROUTES = [
  { pattern: /^\/?$/, page: jobsPage, nav: "jobs" },
  { pattern: /^\/jobs\/?$/, page: jobsPage, nav: "jobs" },
  { pattern: /^\/jobs\/(\d+)\/?$/, page: jobPage, nav: "jobs", keys: ["id"] },
  { pattern: /^\/new\/?$/, page: newPage, nav: "new" },
  { pattern: /^\/compare\/?$/, page: comparePage, nav: "compare" },
  { pattern: /^\/experiments\/?$/, page: experimentsPage, nav: "experiments" },
];

let cleanup = null;
let generation = 0;
let stopWaiting = null; // ends the wait for an unreachable service

const PROBE_MS = 3000;

/**
 * Call `then` once the service answers again: when the live-event stream reconnects, or when a
 * probe of /api/info (every few seconds) gets an HTTP answer, whichever comes first.
 */
function waitForService(then) {
  stopWaiting?.();
  let armed = false;
  const finish = () => { if (!armed) return; stopWaiting?.(); then(); };
  const off = onEvent("state", (s) => { if (s === "live") finish(); });
  const timer = setInterval(() => {
    fetch("/api/info", { headers: { Accept: "application/json" } }).then(finish, () => {});
  }, PROBE_MS);
  armed = true;
  stopWaiting = () => { off(); clearInterval(timer); armed = false; stopWaiting = null; };
}

let metaDone = null;
/** Load /api/meta once and hand its job statuses and palette to the modules that read them. */
function metaApplied() {
  metaDone ??= meta().then((m) => { useStatuses(m.job_statuses); usePalette(m.palette, m.algorithm_colours); })
    .catch((err) => { metaDone = null; throw err; });
  return metaDone;
}

function showUnreachable(main, err) {
  main.dataset.state = "unreachable";
  fill(main, h("h1", {}, "The service is unreachable"),
    h("p", { role: "alert", class: "diverged" }, `${err.message}.`),
    h("p", {}, "This page loads by itself as soon as the service answers again. ",
      h("button", { type: "button", id: "retry-now", onclick: route }, "Retry now")));
  waitForService(route);
}

/** "#/jobs/7?x=1" → {path: "/jobs/7", query: URLSearchParams("x=1")}. */
export function parseHash(hash = location.hash) {
  const raw = hash.replace(/^#/, "");
  const [path, qs = ""] = raw.split("?");
  return { path: path || "/", query: new URLSearchParams(qs) };
}

async function route() {
  const { path, query } = parseHash();
  const main = document.getElementById("main");
  if (cleanup) {
    try { cleanup(); } catch (err) { console.error(err); }
    cleanup = null;
  }
  const mine = ++generation;
  stopWaiting?.();
  delete main.dataset.state;
  fill(main);
  const match = ROUTES.map((r) => ({ r, m: path.match(r.pattern) })).find((x) => x.m);
  for (const a of document.querySelectorAll("nav a[data-route]")) {
    if (match && a.dataset.route === match.r.nav) a.setAttribute("aria-current", "page");
    else a.removeAttribute("aria-current");
  }
  if (!match) {
    fill(main, h("h1", {}, "Not found"), h("p", {}, "No page at ", h("code", {}, location.hash), ". ",
      h("a", { href: "#/jobs" }, "Go to the jobs.")));
    return;
  }
  const params = {};
  (match.r.keys || []).forEach((k, i) => { params[k] = match.m[i + 1]; });
  const isStale = () => mine !== generation;
  try {
    await metaApplied(); // the status list and palette every page reads (cached after the first answer)
    if (isStale()) return;
    const result = await match.r.page.mount(main, params, query, { isStale });
    if (isStale()) { if (typeof result === "function") result(); return; }
    cleanup = typeof result === "function" ? result : null;
  } catch (err) {
    if (isStale()) return;
    if (err.unreachable) { showUnreachable(main, err); return; }
    console.error(err);
    fill(main, h("h1", {}, "Something went wrong"), h("p", { class: "diverged", role: "alert" }, String(err.message || err)));
  }
}

function setupLiveStatus() {
  const el = document.getElementById("live-status");
  const words = { connecting: "○ connecting…", live: "● live", reconnecting: "◌ reconnecting…", closed: "✗ offline" };
  onEvent("state", (s) => {
    el.dataset.state = s;
    el.textContent = words[s] || s;
    el.title = s === "live" ? "Updates are pushed by the server (server-sent events)" : "Live updates are paused";
  });
}

function setupToken() {
  const button = document.getElementById("token-button");
  const dialog = document.getElementById("token-dialog");
  const input = document.getElementById("token-input");
  const label = () => { button.textContent = getToken() ? "API token ✓" : "API token"; };
  label();
  button.addEventListener("click", () => { input.value = getToken(); dialog.showModal(); input.focus(); });
  dialog.addEventListener("close", () => {
    if (dialog.returnValue === "save") setToken(input.value.trim());
    if (dialog.returnValue === "clear") setToken("");
    label();
  });
  info().then((i) => {
    if (i.token_required && !getToken()) button.textContent = "API token needed";
    document.getElementById("version").textContent =
      `quadtune ${i.version || ""} · code ${i.code_version || "?"} · ${i.workers ?? "?"} worker(s) · ${i.database || ""}`;
  }).catch(() => {});
}

window.addEventListener("hashchange", route);
setupThemeToggle(document.getElementById("theme-button"));
setupLiveStatus();
setupToken();
startEvents();
route();

/**
 * Jobs page panel: the table of jobs (one row per job, sortable columns, live progress in place),
 * the count above it and "Load older jobs" below. Rows are kept and reordered, never rebuilt for a
 * re-sort, so focus and selection survive pushed updates.
 */

import { fill, h } from "../../dom.js";
import { duration, num, scenariosText, STATUSES, wallSeconds } from "../../format.js";
import { actionButtons, budgetText, progressBar, statusBadge, updateProgressBar } from "../../jobui.js";
import { cellText, chosenColumns, optionalColumns } from "./columns.js";

export const COLUMNS = [
  { key: "id", label: "#", num: true, value: (j) => j.id },
  { key: "status", label: "Status", value: (j) => STATUSES.indexOf(j.status) },
  { key: "label", label: "Label", value: (j) => (j.label || "").toLowerCase() },
  { key: "algorithm", label: "Algorithm", value: (j) => j.algorithm },
  { key: "scenario", label: "Scenario", value: (j) => scenariosText(j) },
  { key: "seed", label: "Seed", num: true, value: (j) => j.seed },
  { key: "budget", label: "Budget (pop × iter)", num: true, value: (j) => j.population * j.iterations },
  { key: "best_cost", label: "Best cost J", num: true, value: (j) => j.best_cost ?? Infinity },
  { key: "progress", label: "Progress", value: (j) => (j.iteration || 0) / (j.iterations || 1) },
  { key: "elapsed", label: "Elapsed / remaining", value: (j) => wallSeconds(j) },
  { key: "tags", label: "Tags / notes", value: (j) => (j.tags || []).join(",") || "\uffff" },
  { key: "created", label: "Created", value: (j) => j.created_at || "", narrowHide: true },
];

/** Sort comparator for the page's `state.sort` / `state.dir` (ties: newest first). */
export function comparator(state, metaInfo = null) {
  const col = COLUMNS.find((c) => c.key === state.sort) || optionalColumns(metaInfo).find((c) => c.key === state.sort) || COLUMNS[0];
  const sign = state.dir === "asc" ? 1 : -1;
  return (a, b) => {
    const va = col.value(a);
    const vb = col.value(b);
    return (va < vb ? -1 : va > vb ? 1 : 0) * sign || (b.id - a.id);
  };
}

const NOTE_PREVIEW = 60;
let chooserOpen = false; // the column chooser stays open across the remount a choice causes

function tagsAndNotes(job) {
  const tags = (job.tags || []).map((t) => h("span", { class: "tag" }, t));
  const note = job.notes ? h("span", { class: "note", title: job.notes },
    job.notes.length > NOTE_PREVIEW ? `${job.notes.slice(0, NOTE_PREVIEW)}…` : job.notes) : null;
  return tags.length || note ? [tags, note] : "—";
}

function timeText(job) {
  if (job.status === "queued") return "waiting";
  const left = job.status === "running" ? ` / ${job.eta_s === null || job.eta_s === undefined ? "…" : duration(job.eta_s)}` : "";
  return `${duration(wallSeconds(job))}${left}`;
}

export function tablePanel(ctx) {
  const { state, selected } = ctx;
  const extra = chosenColumns(state, ctx.metaInfo); // the column chooser's, from the URL
  const rows = new Map();
  const tbody = h("tbody");
  const countEl = h("p", { class: "hint", "aria-live": "polite" });
  const moreButton = h("button", { type: "button", id: "load-more", hidden: true, onclick: async () => {
    moreButton.disabled = true;
    try { await ctx.loadMore(); } finally { moreButton.disabled = false; }
  } }, "Load older jobs");

  const headRow = h("tr", {},
    h("th", { scope: "col" }, h("span", { class: "sr-only" }, "Select")),
    [...COLUMNS.slice(0, -1), ...extra, COLUMNS.at(-1)].map((c) => h("th", { scope: "col", class: [c.num ? "num" : "", c.narrowHide ? "hide-narrow" : ""].join(" "), dataset: { key: c.key } },
      h("button", { type: "button", class: "sort-button", onclick: () => {
        if (state.sort === c.key) state.dir = state.dir === "asc" ? "desc" : "asc";
        else { state.sort = c.key; state.dir = c.num ? "desc" : "asc"; }
        ctx.refresh();
      } }, c.label))),
    h("th", { scope: "col" }, "Actions"));

  function rowFor(job) {
    const check = h("input", { type: "checkbox", "aria-label": `Select job ${job.id} for comparison`, checked: selected.has(job.id),
      onchange: () => { if (check.checked) selected.add(job.id); else selected.delete(job.id); ctx.emit("selection"); } });
    const tr = h("tr", { dataset: { jobId: job.id, status: job.status }, class: job.id === ctx.highlight ? "highlight" : "" });
    fill(tr,
      h("td", {}, check),
      h("td", { class: "num" }, h("a", { href: `#/jobs/${job.id}`, "aria-label": `Open job ${job.id}` }, `#${job.id}`)),
      h("td", { class: "status-cell", "data-label": "Status" }, statusBadge(job.status)),
      h("td", { class: "label-cell wrap", "data-label": "Label" }, job.label || "—"),
      h("td", { "data-label": "Algorithm" }, job.algorithm),
      h("td", { class: "scenario-cell", title: JSON.stringify(job.scenarios || job.scenario), "data-label": "Scenario" }, scenariosText(job),
        (job.wind_seeds || []).length ? h("span", { title: `wind seeds ${job.wind_seeds.join(", ")}` }, " · wind") : ""),
      h("td", { class: "num", "data-label": "Seed" }, job.seed),
      h("td", { class: "num", "data-label": "Budget" }, budgetText(job)),
      h("td", { class: "num best-cost", "data-label": "Best J" }, num(job.best_cost)),
      h("td", { class: "progress-cell", "data-label": "Progress" }, progressBar(job)),
      h("td", { class: "time-cell", "data-label": "Time" }, timeText(job)),
      h("td", { class: "tags-cell", "data-label": "Tags / notes" }, tagsAndNotes(job)),
      extra.map((c) => h("td", { class: c.num ? "num" : "wrap", "data-label": c.label, dataset: { col: c.key } }, cellText(c, job))),
      h("td", { class: "hide-narrow wrap" }, job.created_at ? new Date(job.created_at).toLocaleString() : "—"),
      h("td", { class: "actions" }, actionButtons(job, (kind, result) => ctx.afterAction(job.id, kind, result))));
    if (job.error) tr.title = job.error;
    return tr;
  }

  function render(visible) {
    for (const th of headRow.querySelectorAll("th[data-key]")) {
      if (th.dataset.key === state.sort) th.setAttribute("aria-sort", state.dir === "asc" ? "ascending" : "descending");
      else th.removeAttribute("aria-sort");
    }
    // Keep existing row elements (and whatever has focus inside them) and only reorder.
    const wanted = visible.map((j) => { if (!rows.has(j.id)) rows.set(j.id, rowFor(j)); return rows.get(j.id); });
    const current = [...tbody.children];
    if (current.length !== wanted.length || current.some((tr, i) => tr !== wanted[i])) {
      for (const tr of current) if (!wanted.includes(tr)) tr.remove();
      wanted.forEach((tr, i) => { if (tbody.children[i] !== tr) tbody.insertBefore(tr, tbody.children[i] || null); });
    }
    if (!visible.length) tbody.append(h("tr", { class: "empty-row" }, h("td", { colspan: COLUMNS.length + extra.length + 2, class: "empty" },
      ctx.jobs.size ? "No job matches these filters." : "No jobs yet. Submit one from New job.")));
    else for (const tr of tbody.querySelectorAll("tr.empty-row")) tr.remove();
    countEl.textContent = `${visible.length} shown of ${ctx.jobs.size} loaded` + (ctx.total > ctx.jobs.size ? ` (${ctx.total} in all)` : "");
    moreButton.hidden = !(ctx.total > ctx.jobs.size);
  }

  /** A job object changed: rebuild its row in place, keyboard focus kept on the same control. */
  function changed(job) {
    const old = rows.get(job.id);
    if (!old) return;
    const fresh = rowFor(job);
    const focused = old.contains(document.activeElement) ? document.activeElement : null;
    old.replaceWith(fresh);
    rows.set(job.id, fresh);
    if (focused) {
      const same = focused.dataset.action ? fresh.querySelector(`[data-action="${focused.dataset.action}"]`)
        : fresh.querySelector(focused.tagName === "A" ? "a" : "input[type=checkbox]");
      (same || fresh.querySelector("a")).focus();
    }
  }

  /** Progress of a running job: only its numbers change (no rebuild, no flicker). */
  function progress(job) {
    const tr = rows.get(job.id);
    if (!tr) return;
    updateProgressBar(tr.querySelector(".progress-wrap"), job);
    tr.querySelector(".best-cost").textContent = num(job.best_cost);
    tr.querySelector(".time-cell").textContent = timeText(job);
  }

  function deleted(id) {
    rows.get(id)?.remove();
    rows.delete(id);
  }

  // the column chooser: any configuration or result field as an extra column, kept in the URL (cols=)
  const chosen = new Set(extra.map((c) => c.key));
  const chooser = h("details", { id: "column-chooser", class: "card", open: chooserOpen, ontoggle: () => { chooserOpen = chooser.open; } }, h("summary", {}, `Columns${extra.length ? ` (+${extra.length})` : ""}`),
    h("fieldset", { class: "choices" }, h("legend", { class: "sr-only" }, "Extra columns"),
      optionalColumns(ctx.metaInfo).map((c) => h("label", {}, h("input", { type: "checkbox", value: c.key, checked: chosen.has(c.key),
        onchange: (e) => {
          if (e.target.checked) chosen.add(c.key); else chosen.delete(c.key);
          state.cols = optionalColumns(ctx.metaInfo).map((x) => x.key).filter((k) => chosen.has(k)).join(",");
          ctx.remount();
        } }), c.label))),
    h("p", { class: "hint" }, "Per-flight metrics (RMSE, settling time, …) are on the job and compare pages."));

  return {
    el: [chooser, countEl, h("div", { class: "table-wrap" }, h("table", { id: "jobs-table", class: extra.length ? "cards chosen-columns" : "cards" }, h("caption", { class: "sr-only" }, "Jobs"),
      h("thead", {}, headRow), tbody)), moreButton],
    render,
    changed,
    progress,
    deleted,
    mounted() {
      if (ctx.highlight && rows.has(ctx.highlight)) rows.get(ctx.highlight).scrollIntoView({ block: "nearest" });
    },
  };
}

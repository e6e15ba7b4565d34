/** A tiny element builder, so pages stay declarative without a framework or a build step. */

/**
 * h("td", {class: "num", dataset: {metric: "rmse"}}, "0.14") → <td class="num" data-metric="rmse">0.14</td>.
 * Attributes starting with "on" become listeners; `false`/`null` attributes are left out;
 * children may be strings, numbers, nodes, arrays or null.
 */
export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) {
    if (value === null || value === undefined || value === false) continue;
    if (key === "class") el.className = value;
    else if (key === "dataset") Object.assign(el.dataset, value);
    else if (key === "style" && typeof value === "object") Object.assign(el.style, value);
    else if (key.startsWith("on") && typeof value === "function") el.addEventListener(key.slice(2), value);
    else if (key === "value" && (tag === "input" || tag === "select" || tag === "textarea")) el.value = value;
    else if (key === "checked" || key === "selected" || key === "disabled" || key === "hidden") el[key] = Boolean(value);
    else el.setAttribute(key, value === true ? "" : String(value));
  }
  append(el, children);
  return el;
}

export function append(el, children) {
  for (const child of children.flat(Infinity)) {
    if (child === null || child === undefined || child === false) continue;
    el.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return el;
}

export function clear(el) {
  while (el.firstChild) el.removeChild(el.firstChild);
  return el;
}

/** Replace an element's children. */
export function fill(el, ...children) {
  clear(el);
  return append(el, children);
}

/** Announce something to the user (and to screen readers through the aria-live region). */
export function toast(message, { error = false, ms = 4500 } = {}) {
  const box = document.getElementById("toasts");
  if (!box) return;
  const t = h("div", { class: error ? "toast error" : "toast" }, message);
  box.append(t);
  setTimeout(() => t.remove(), ms);
}

/** Offer some text as a file download, built in the browser (no round trip). */
export function download(filename, text, type = "text/plain") {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = h("a", { href: url, download: filename, hidden: true });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

/**
 * Give every body cell a `data-label` naming its column (the header's text), so that on narrow
 * screens a `table.cards` shows one card per row with "label: value" lines. Rows with fewer cells
 * than headers (a rowspan cell above) are aligned on the right, where the value columns are.
 */
export function labelCells(table) {
  const heads = [...(table.tHead?.rows[0]?.cells || [])].map((c) => c.textContent.trim());
  for (const tr of table.tBodies[0]?.rows || []) {
    const cells = [...tr.cells];
    const offset = heads.length - cells.length;
    cells.forEach((cell, i) => {
      const label = heads[i + offset];
      if (label && cell.tagName === "TD" && !cell.dataset.label) cell.dataset.label = label;
    });
  }
  table.classList.add("cards");
  return table;
}

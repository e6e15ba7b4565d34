/**
 * Pages are built from panels: a panel is a function `make(ctx) → {el, ...hooks}` that owns one
 * part of a page (its elements, its state, its event handling), so it can be read and changed alone.
 *
 * - `el`: the panel's element (or an array of elements), laid out by the page in list order.
 * - hooks: optional methods the page calls through `emit(name, ...args)` when something happens
 *   (each page documents its hook names, e.g. the job page's `job`, `progress`, `results`).
 *   A hook may return a promise; `emit` resolves when every panel's hook has.
 * - `destroy()`: optional, called when the page goes away.
 *
 * `ctx` is the page's shared state (ids, the loaded objects, `ctx.emit` for panels that must tell
 * the others something, e.g. "show this flight").
 */

export function mountPanels(factories, ctx) {
  const panels = [];
  // async wrapper: a hook that throws becomes a rejected promise, like one that fails later
  const emit = (hook, ...args) => Promise.all(panels.map(async (p) => p[hook]?.(...args)));
  ctx.emit = emit;
  for (const make of factories) panels.push(make(ctx));
  return {
    panels,
    els: panels.map((p) => p.el).filter(Boolean),
    emit,
    destroy() {
      for (const p of panels) {
        try { p.destroy?.(); } catch (err) { console.error(err); }
      }
    },
  };
}

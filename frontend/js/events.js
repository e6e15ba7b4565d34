/**
 * One EventSource on /api/events for the whole app: pages subscribe to `job`, `progress`,
 * `deleted`, `robustness` and `crosscheck` events while they are shown, so live updates arrive pushed (no polling).
 */

const TYPES = ["job", "progress", "deleted", "robustness", "crosscheck"];
const handlers = Object.fromEntries([...TYPES, "state"].map((t) => [t, new Set()]));
let source = null;
let state = "connecting";

function emit(type, data) {
  for (const fn of [...handlers[type]]) {
    try { fn(data); } catch (err) { console.error(`live ${type} handler failed`, err); }
  }
}

function setState(next) {
  state = next;
  emit("state", next);
}

const RETRY_MS = 3000;

export function startEvents() {
  if (source) return;
  const es = new EventSource("/api/events");
  source = es;
  es.onopen = () => setState("live");
  // EventSource reconnects by itself after a network error; after an HTTP error (a proxy's 502
  // while the service restarts) it gives up (CLOSED), so then we open a new one ourselves.
  es.onerror = () => {
    if (es.readyState !== EventSource.CLOSED) { setState("reconnecting"); return; }
    if (source === es) source = null;
    setState("closed");
    setTimeout(startEvents, RETRY_MS);
  };
  for (const type of TYPES) {
    es.addEventListener(type, (event) => {
      let data;
      try { data = JSON.parse(event.data); } catch { return; }
      emit(type, data);
    });
  }
}

/** Subscribe; returns the unsubscribe function (pages call it when they unmount). */
export function onEvent(type, fn) {
  handlers[type].add(fn);
  if (type === "state") fn(state);
  return () => handlers[type].delete(fn);
}

export function liveState() {
  return state;
}

/**
 * Subscribe now, handle later: events that arrive while a page is still loading its data are
 * queued and replayed by `start(handlers)`, so nothing pushed in between is lost.
 */
export function bufferedEvents(types) {
  let handlers = null;
  const pending = [];
  const offs = types.map((type) => onEvent(type, (data) => {
    if (handlers) handlers[type]?.(data); else pending.push([type, data]);
  }));
  return {
    start(h) {
      handlers = h;
      for (const [type, data] of pending.splice(0)) handlers[type]?.(data);
    },
    off() { offs.forEach((off) => off()); },
  };
}

/**
 * Call `fn` whenever the stream is live again after it was down — events may have been missed
 * meanwhile, so a page refetches what it shows. `lastState`: the state when the page loaded its data.
 * Returns the unsubscribe function.
 */
export function onReconnect(lastState, fn) {
  return onEvent("state", (s) => {
    const back = s === "live" && lastState !== "live";
    lastState = s;
    if (back) fn();
  });
}

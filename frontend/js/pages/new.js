/**
 * New job / new experiment: one form for a single tuning run or a batch (algorithms × seeds ×
 * scenarios). Defaults, bounds (Table 2), limits and the paper preset come from /api/meta. The
 * browser checks what meta documents; the server has the last word, and each 422 message is shown
 * beside the field its `loc` names.
 */

import { api, fieldErrors, meta } from "../api.js";
import { fill, h, toast } from "../dom.js";
import { parseIntList } from "../format.js";

const AXES = ["x", "y", "z", "phi", "theta", "psi"];
const TERMS = ["kp", "ki", "kd"];
const SEED_MAX = 2 ** 32 - 1;

export async function mount(root, _params, query) {
  const m = await meta();
  const fromId = query.get("from");
  const from = fromId ? await api.job(fromId).catch(() => null) : null;
  const algorithms = Object.keys(m.algorithms);
  const limits = m.limits || {};
  const fields = new Map(); // error key → {input, error}

  // ---- builders -------------------------------------------------------------------------------
  const errorSpan = (key) => h("span", { class: "field-error", id: `err-${key.replace(/\./g, "-")}`, dataset: { for: key } });
  const register = (key, input, error) => {
    fields.set(key, { input, error });
    const ids = [input.getAttribute("aria-describedby"), error.id].filter(Boolean).join(" ");
    input.setAttribute("aria-describedby", ids);
    return input;
  };
  const numberField = (key, label, { value, min, max, step = "any", hint, required = true } = {}) => {
    const input = h("input", { id: `f-${key}`, name: key, type: "number", inputmode: "decimal", value: value ?? "",
      min, max, step, required });
    const error = errorSpan(key);
    register(key, input, error);
    const hintEl = hint ? h("p", { class: "hint", id: `hint-${key}` }, hint) : null;
    if (hintEl) input.setAttribute("aria-describedby", `${hintEl.id} ${input.getAttribute("aria-describedby")}`);
    return { input, el: h("div", { class: "field", dataset: { field: key } }, h("label", { for: input.id }, label), input, hintEl, error) };
  };
  const textField = (key, label, { value = "", hint, placeholder } = {}) => {
    const input = h("input", { id: `f-${key}`, name: key, type: "text", value, placeholder, autocomplete: "off" });
    const error = errorSpan(key);
    register(key, input, error);
    const hintEl = hint ? h("p", { class: "hint", id: `hint-${key}` }, hint) : null;
    if (hintEl) input.setAttribute("aria-describedby", `${hintEl.id} ${input.getAttribute("aria-describedby")}`);
    return { input, el: h("div", { class: "field", dataset: { field: key } }, h("label", { for: input.id }, label), input, hintEl, error) };
  };
  const checkGroup = (key, legend, names, checked) => {
    const error = errorSpan(key);
    const boxes = names.map((n) => h("input", { type: "checkbox", name: key, value: n, id: `f-${key}-${n}`, checked: checked.includes(n) }));
    const fs = h("fieldset", { class: "field", id: `group-${key}`, "aria-describedby": error.id },
      h("legend", {}, legend),
      h("div", { class: "choices" }, boxes.map((b) => h("label", { for: b.id }, b, b.value))), error);
    fields.set(key, { input: boxes[0], error, group: fs });
    return { boxes, el: fs };
  };

  // ---- the form ---------------------------------------------------------------------------------
  const d = m.defaults;
  const cfg = from ? from.config || from : null;
  const modeJob = h("input", { type: "radio", name: "mode", id: "mode-job", value: "job", checked: true });
  const modeExp = h("input", { type: "radio", name: "mode", id: "mode-experiment", value: "experiment" });
  const name = textField("name", "Experiment name", { placeholder: "e.g. fpa vs pso on the step" });
  const label = textField("label", "Label (optional)", { value: from?.label ? `${from.label} (again)` : "" });

  const algorithm = h("select", { id: "f-algorithm", name: "algorithm" }, algorithms.map((a) => h("option", { value: a }, a)));
  algorithm.value = cfg?.algorithm || d.algorithm;
  const algorithmErr = errorSpan("algorithm");
  register("algorithm", algorithm, algorithmErr);
  const algorithmField = h("div", { class: "field", dataset: { field: "algorithm" } }, h("label", { for: "f-algorithm" }, "Algorithm"), algorithm, algorithmErr);
  const algs = checkGroup("algorithms", "Algorithms (one job each)", algorithms, ["fpa", "pso"].filter((a) => algorithms.includes(a)));

  const fromScenarios = (cfg?.scenarios || []).map((s) => (typeof s === "string" ? s : s.type));
  const scen = checkGroup("scenarios", "Tuning scenario(s)", m.scenarios, fromScenarios.length ? fromScenarios : [d.scenario]);
  fields.set("scenario", fields.get("scenarios"));
  const scenHint = h("p", { class: "hint" });
  scen.el.insertBefore(scenHint, scen.el.lastChild);
  const durationF = numberField("duration", "Duration override (s, optional)", { value: cfg?.duration ?? "", min: 0, required: false,
    hint: "Empty: the scenario's own (step 10 s, circle and lemniscate 30 s)." });

  const population = numberField("population", "Population", { value: cfg?.population ?? d.population, min: limits.population_min, max: limits.population_max, step: 1,
    hint: `${limits.population_min ?? "?"} to ${limits.population_max ?? "?"} candidates per iteration` });
  const iterations = numberField("iterations", "Iterations", { value: cfg?.iterations ?? d.iterations, min: limits.iterations_min, max: limits.iterations_max, step: 1,
    hint: `${limits.iterations_min ?? "?"} to ${limits.iterations_max ?? "?"}` });
  const budgetHint = h("p", { class: "hint", id: "budget-hint", "aria-live": "polite" });

  const seed = numberField("seed", "Seed", { value: cfg?.seed ?? d.seed, min: 0, max: SEED_MAX, step: 1 });
  const seeds = textField("seeds", "Seeds", { value: "0-4", hint: `A list or ranges, e.g. 0-9 or 0, 3, 7 (at most ${limits.seeds_max ?? "?"})` });

  const windOn = h("input", { type: "checkbox", id: "f-wind", name: "wind", checked: Boolean(cfg?.wind_seeds?.length) });
  const windSeeds = textField("wind_seeds", "Wind seeds", { value: cfg?.wind_seeds?.length ? cfg.wind_seeds.join(", ") : "0",
    hint: `The objective averages over these gust realisations (eq. 18–20), at most ${limits.wind_seeds_max ?? "?"}` });
  const alpha = numberField("alpha", "Objective weight α (per metre of overshoot)", { value: cfg?.alpha ?? d.alpha, min: 0,
    hint: "eq. 6: J = Σ ∫ t·|e| dt + α·Σ OS" });

  // hyper-parameters: one group per algorithm, shown for the selected algorithm(s)
  const hyperGroups = {};
  const hyperInputs = {};
  for (const alg of algorithms) {
    const defaults = m.algorithms[alg].defaults || {};
    hyperInputs[alg] = {};
    const items = Object.entries(defaults).map(([k, v]) => {
      const key = `hyper.${alg}.${k}`;
      const start = cfg?.algorithm === alg && cfg.hyper && k in cfg.hyper ? cfg.hyper[k] : v;
      const input = h("input", { id: `f-hyper-${alg}-${k}`, name: key, type: "number", step: "any", value: start, required: true, dataset: { default: v } });
      const error = errorSpan(key);
      register(key, input, error);
      hyperInputs[alg][k] = input;
      return h("div", { class: "field inline" }, h("label", { for: input.id }, k), input, h("span", { class: "hint" }, `default ${v}`), error);
    });
    hyperGroups[alg] = h("fieldset", { class: "hyper-group", dataset: { algorithm: alg } }, h("legend", {}, `${alg} hyper-parameters`),
      items.length ? items : h("p", { class: "hint" }, "none"));
  }

  // bounds: 6 axes × 3 terms, lower and upper (Table 2)
  const lowerInputs = [];
  const upperInputs = [];
  const boundsErr = errorSpan("bounds");
  fields.set("lower", { input: null, error: boundsErr });
  fields.set("upper", { input: null, error: boundsErr });
  const boundsRows = AXES.map((axis, a) => h("tr", {}, h("th", { scope: "row" }, axis), TERMS.map((term, t) => {
    const i = 3 * a + t;
    const mk = (side, list, start) => {
      const input = h("input", { id: `f-${side}-${i}`, name: `${side}.${i}`, type: "number", step: "any", value: start, required: true,
        "aria-label": `${side} bound of ${term} ${axis}` });
      const error = errorSpan(`${side}.${i}`);
      register(`${side}.${i}`, input, error);
      list.push(input);
      return [input, error];
    };
    return h("td", {}, h("div", { class: "row" }, mk("lower", lowerInputs, cfg?.lower?.[i] ?? m.lower_bounds[i]), "–",
      mk("upper", upperInputs, cfg?.upper?.[i] ?? m.upper_bounds[i])));
  })));
  const boundsTable = h("table", { class: "bounds-table" },
    h("caption", {}, "PID gain search space (lower – upper)"),
    h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "axis"), TERMS.map((t) => h("th", { scope: "col" }, t)))),
    h("tbody", {}, boundsRows));
  const resetBounds = h("button", { type: "button", onclick: () => {
    m.lower_bounds.forEach((v, i) => { lowerInputs[i].value = v; });
    m.upper_bounds.forEach((v, i) => { upperInputs[i].value = v; });
  } }, "Reset to Table 2");

  const formErrors = h("div", { class: "form-errors", id: "form-errors", role: "alert", tabindex: "-1" });
  const submit = h("button", { type: "submit", class: "primary", id: "submit" }, "Submit job");
  const presetButton = h("button", { type: "button", id: "preset-paper", onclick: applyPaperPreset }, "Reproduce the paper (preset)");
  const resetButton = h("button", { type: "button", id: "reset-form", onclick: () => {
    if (location.hash === "#/new") mount(root, {}, new URLSearchParams()); else location.hash = "#/new";
  } }, "Reset to defaults");

  const form = h("form", { id: "new-job-form", novalidate: true, onsubmit: onSubmit },
    formErrors,
    h("div", { class: "form-grid" },
      h("fieldset", {}, h("legend", {}, "What to run"),
        h("div", { class: "choices", role: "radiogroup", "aria-label": "Kind" },
          h("label", { for: "mode-job" }, modeJob, "Single job"), h("label", { for: "mode-experiment" }, modeExp, "Experiment (batch)")),
        h("div", { dataset: { only: "job" } }, algorithmField, label.el),
        h("div", { dataset: { only: "experiment" } }, name.el, algs.el),
        scen.el, durationF.el),
      h("fieldset", {}, h("legend", {}, "Budget and seeds"),
        population.el, iterations.el, budgetHint,
        h("div", { dataset: { only: "job" } }, seed.el),
        h("div", { dataset: { only: "experiment" } }, seeds.el)),
      h("fieldset", {}, h("legend", {}, "Objective and wind"),
        alpha.el,
        h("div", { class: "field inline" }, windOn, h("label", { for: "f-wind" }, "Tune under wind")),
        h("div", { id: "wind-seeds-wrap" }, windSeeds.el)),
      h("fieldset", {}, h("legend", {}, "Hyper-parameters"), Object.values(hyperGroups))),
    h("details", { class: "card", id: "bounds-details" }, h("summary", {}, "Search space (Table 2 bounds)"),
      h("div", { class: "table-wrap" }, boundsTable), boundsErr, resetBounds),
    h("div", { class: "form-actions row" }, submit, presetButton, resetButton,
      h("span", { class: "hint" }, "Enter in any field submits.")));

  fill(root, h("h1", {}, from ? `New job (from job #${from.id})` : "New job or experiment"),
    h("p", { class: "hint" }, "Defaults follow the paper's Table 2 and the design notes. A single job tunes one algorithm with one seed; an experiment queues algorithms × seeds × tuning scenarios."),
    form);

  // ---- behaviour --------------------------------------------------------------------------------
  const mode = () => (modeExp.checked ? "experiment" : "job");
  function sync() {
    const mo = mode();
    for (const el of form.querySelectorAll("[data-only]")) el.hidden = el.dataset.only !== mo;
    const shown = mo === "job" ? [algorithm.value] : algs.boxes.filter((b) => b.checked).map((b) => b.value);
    for (const [alg, group] of Object.entries(hyperGroups)) group.hidden = !shown.includes(alg);
    windSeeds.el.parentElement.hidden = !windOn.checked;
    submit.textContent = mo === "job" ? "Submit job" : "Submit experiment";
    scenHint.textContent = mo === "job"
      ? "Several scenarios: one job tuned on their mean cost (robust tuning)."
      : "Each scenario checked is its own tuning set-up (one job per algorithm × seed × scenario).";
    const pop = Number(population.input.value);
    const it = Number(iterations.input.value);
    let text = Number.isFinite(pop * it) ? `${(pop * it).toLocaleString()} simulations per job (at most ${(limits.budget_max ?? Infinity).toLocaleString()})` : "";
    if (mo === "experiment") {
      let n = "?";
      try { n = parseIntList(seeds.input.value).length * algs.boxes.filter((b) => b.checked).length * scen.boxes.filter((b) => b.checked).length; } catch { /* shown on submit */ }
      text += ` · ${n} job(s)`;
    }
    budgetHint.textContent = text;
  }
  form.addEventListener("input", sync);
  form.addEventListener("change", sync);
  sync();

  function applyPaperPreset() {
    const p = (m.presets && m.presets.paper) || { algorithms: ["fpa", "pso"], scenarios: ["step"], population: 200, iterations: 300, seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9] };
    modeExp.checked = true;
    name.input.value = "paper reproduction";
    for (const b of algs.boxes) b.checked = p.algorithms.includes(b.value);
    for (const b of scen.boxes) b.checked = p.scenarios.includes(b.value);
    population.input.value = p.population;
    iterations.input.value = p.iterations;
    seeds.input.value = compactList(p.seeds);
    windOn.checked = false;
    alpha.input.value = d.alpha;
    durationF.input.value = "";
    for (const alg of algorithms) for (const input of Object.values(hyperInputs[alg])) input.value = input.dataset.default;
    resetBounds.click();
    form.dataset.preset = "paper";
    sync();
    showErrors([]);
    toast("Paper preset: FPA and PSO, Table 2 settings, 10 seeds. Submit to queue it.");
    submit.focus();
  }

  // ---- validation ------------------------------------------------------------------------------
  function readNumber(key, input, { integer = false, min = -Infinity, max = Infinity, optional = false }, errors) {
    const raw = input.value.trim();
    if (raw === "") {
      if (!optional) errors.push({ field: key, msg: "required" });
      return null;
    }
    const v = Number(raw);
    if (!Number.isFinite(v)) errors.push({ field: key, msg: "not a number" });
    else if (integer && !Number.isInteger(v)) errors.push({ field: key, msg: "must be a whole number" });
    else if (v < min) errors.push({ field: key, msg: `must be at least ${min}` });
    else if (v > max) errors.push({ field: key, msg: `must be at most ${max}` });
    return v;
  }

  /** The request body, or the client-side errors found building it. */
  function collect() {
    const errors = [];
    const mo = mode();
    const scenarios = scen.boxes.filter((b) => b.checked).map((b) => b.value);
    if (!scenarios.length) errors.push({ field: "scenarios", msg: "choose at least one scenario" });
    const pop = readNumber("population", population.input, { integer: true, min: limits.population_min ?? 1, max: limits.population_max ?? Infinity }, errors);
    const its = readNumber("iterations", iterations.input, { integer: true, min: limits.iterations_min ?? 1, max: limits.iterations_max ?? Infinity }, errors);
    if (pop && its && limits.budget_max && pop * its > limits.budget_max) {
      errors.push({ field: "iterations", msg: `population × iterations = ${(pop * its).toLocaleString()} exceeds ${limits.budget_max.toLocaleString()}` });
    }
    const alphaV = readNumber("alpha", alpha.input, { min: 0 }, errors);
    const durationV = readNumber("duration", durationF.input, { optional: true }, errors);
    if (durationV !== null && durationV <= 0) errors.push({ field: "duration", msg: "must be positive" });
    let wind = [];
    if (windOn.checked) {
      try {
        wind = parseIntList(windSeeds.input.value);
        if (!wind.length) errors.push({ field: "wind_seeds", msg: "give at least one wind seed, or untick wind" });
        if (limits.wind_seeds_max && wind.length > limits.wind_seeds_max) errors.push({ field: "wind_seeds", msg: `at most ${limits.wind_seeds_max} wind seeds` });
      } catch (err) { errors.push({ field: "wind_seeds", msg: err.message }); }
    }
    const lower = lowerInputs.map((input, i) => readNumber(`lower.${i}`, input, {}, errors));
    const upper = upperInputs.map((input, i) => readNumber(`upper.${i}`, input, {}, errors));
    lower.forEach((lo, i) => {
      if (lo !== null && upper[i] !== null && !(lo < upper[i])) errors.push({ field: `upper.${i}`, msg: `upper bound must exceed the lower bound (${lo})` });
    });
    const sameBounds = lower.every((v, i) => v === m.lower_bounds[i]) && upper.every((v, i) => v === m.upper_bounds[i]);
    const hyperOf = (alg) => Object.fromEntries(Object.entries(hyperInputs[alg]).map(([k, input]) => [k, readNumber(`hyper.${alg}.${k}`, input, {}, errors)]));
    let body;
    if (mo === "job") {
      const seedV = readNumber("seed", seed.input, { integer: true, min: 0, max: SEED_MAX }, errors);
      body = {
        algorithm: algorithm.value, scenario: scenarios[0] ?? null, scenarios: scenarios.length > 1 ? scenarios : null,
        population: pop, iterations: its, seed: seedV, wind_seeds: wind, alpha: alphaV, duration: durationV,
        hyper: hyperOf(algorithm.value), lower: sameBounds ? null : lower, upper: sameBounds ? null : upper,
        label: label.input.value.trim() || null,
      };
    } else {
      const chosen = algs.boxes.filter((b) => b.checked).map((b) => b.value);
      if (!chosen.length) errors.push({ field: "algorithms", msg: "choose at least one algorithm" });
      let seedList = [];
      try {
        seedList = parseIntList(seeds.input.value);
        if (!seedList.length) errors.push({ field: "seeds", msg: "give at least one seed" });
        if (limits.seeds_max && seedList.length > limits.seeds_max) errors.push({ field: "seeds", msg: `at most ${limits.seeds_max} seeds` });
      } catch (err) { errors.push({ field: "seeds", msg: err.message }); }
      const nJobs = chosen.length * seedList.length * scenarios.length;
      if (limits.batch_jobs_max && nJobs > limits.batch_jobs_max) errors.push({ field: "seeds", msg: `${nJobs} jobs exceed the batch limit of ${limits.batch_jobs_max}` });
      body = {
        name: name.input.value.trim() || `${chosen.join(" vs ")} · ${scenarios.join(", ")}`,
        preset: form.dataset.preset || null, algorithms: chosen, seeds: seedList, scenarios, population: pop, iterations: its,
        wind_seeds: wind, alpha: alphaV, duration: durationV, hyper: Object.fromEntries(chosen.map((a) => [a, hyperOf(a)])),
        lower: sameBounds ? null : lower, upper: sameBounds ? null : upper,
      };
    }
    return { body, errors };
  }

  function target(path) {
    // The longest known prefix of the error's path: "lower.3", then "lower"; a job's "hyper.gamma"
    // is the selected algorithm's field.
    let parts = path.map(String);
    if (parts[0] === "hyper" && mode() === "job" && parts.length === 2) parts = ["hyper", algorithm.value, parts[1]];
    if (parts[0] === "scenarios" || parts[0] === "scenario") parts = ["scenarios"];
    for (let n = parts.length; n > 0; n--) {
      const f = fields.get(parts.slice(0, n).join("."));
      if (f && !isHidden(f.error)) return f;
    }
    return null;
  }
  const isHidden = (el) => Boolean(el.closest("[hidden]"));

  function showErrors(errors) {
    for (const { input, error, group } of fields.values()) {
      error.textContent = "";
      if (input) input.removeAttribute("aria-invalid");
      if (group) group.removeAttribute("aria-invalid");
    }
    fill(formErrors);
    const unplaced = [];
    let first = null;
    for (const e of errors) {
      const path = e.path || e.field.split(".");
      const f = target(path.length ? path : guessFromMessage(e.msg));
      if (!f) { unplaced.push(e); continue; }
      f.error.textContent = f.error.textContent ? `${f.error.textContent}; ${e.msg}` : e.msg;
      if (f.input) f.input.setAttribute("aria-invalid", "true");
      if (f.group) f.group.setAttribute("aria-invalid", "true");
      if (f.error === boundsErr || /^(lower|upper)/.test(e.field)) form.querySelector("#bounds-details").open = true;
      first ??= f.input;
    }
    if (unplaced.length) {
      fill(formErrors, h("strong", {}, "The request was refused:"),
        h("ul", {}, unplaced.map((e) => h("li", {}, e.field ? `${e.field}: ${e.msg}` : e.msg))));
    }
    if (errors.length) (first || formErrors).focus();
  }

  function guessFromMessage(msg) {
    // Model-level validators have no field in `loc`; place the message by what it talks about.
    if (/iterations/.test(msg) && /population/.test(msg)) return ["iterations"];
    if (/lower|upper|bound/.test(msg)) return ["lower"];
    return [];
  }

  async function onSubmit(event) {
    event.preventDefault();
    const { body, errors } = collect();
    showErrors(errors);
    if (errors.length) return;
    submit.disabled = true;
    try {
      if (mode() === "job") {
        const job = await api.createJob(body);
        toast(`Job ${job.id} queued`);
        location.hash = `#/jobs?highlight=${job.id}`;
      } else {
        const exp = await api.createExperiment(body);
        toast(`Experiment ${exp.id} queued: ${exp.job_ids?.length ?? "?"} jobs`);
        location.hash = `#/jobs?experiment=${exp.id}`;
      }
    } catch (err) {
      const fe = fieldErrors(err);
      if (fe.length) showErrors(fe);
      else if (err.status === 401) showErrors([{ field: "", path: [], msg: `${err.message}: set it under “API token” at the top right` }]);
      else showErrors([{ field: "", path: [], msg: err.message }]);
    } finally {
      submit.disabled = false;
    }
  }
}

/** [0,1,2,3,7] → "0-3, 7". */
function compactList(values) {
  const v = [...values].sort((a, b) => a - b);
  const out = [];
  for (let i = 0; i < v.length; i++) {
    let j = i;
    while (j + 1 < v.length && v[j + 1] === v[j] + 1) j++;
    out.push(j > i ? `${v[i]}-${v[j]}` : String(v[i]));
    i = j;
  }
  return out.join(", ");
}

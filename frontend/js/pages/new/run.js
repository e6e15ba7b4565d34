/**
 * New-job form panel "What to run": single job or experiment, the algorithm(s), label or name,
 * the tuning scenario(s) and the duration override. Sets `ctx.selectedAlgorithm()`,
 * `ctx.chosenAlgorithms()` and `ctx.chosenScenarios()` for the other panels.
 */

import { h } from "../../dom.js";
import { readNumber } from "./fields.js";

export function runPanel(ctx) {
  const { m, d, cfg, from, algorithms, kit, fields } = ctx;
  const modeJob = h("input", { type: "radio", name: "mode", id: "mode-job", value: "job", checked: true });
  const modeExp = h("input", { type: "radio", name: "mode", id: "mode-experiment", value: "experiment" });
  const name = kit.textField("name", "Experiment name", { placeholder: "e.g. fpa vs pso on the step" });
  const label = kit.textField("label", "Label (optional)", { value: from?.label ? `${from.label} (again)` : "" });

  const algorithm = h("select", { id: "f-algorithm", name: "algorithm" }, algorithms.map((a) => h("option", { value: a }, a)));
  algorithm.value = cfg?.algorithm || d.algorithm;
  const algorithmErr = kit.errorSpan("algorithm");
  kit.register("algorithm", algorithm, algorithmErr);
  const algorithmField = h("div", { class: "field", dataset: { field: "algorithm" } }, h("label", { for: "f-algorithm" }, "Algorithm"), algorithm, algorithmErr);
  const algs = kit.checkGroup("algorithms", "Algorithms (one job each)", algorithms, ["fpa", "pso"].filter((a) => algorithms.includes(a)));

  const fromScenarios = (cfg?.scenarios || []).map((s) => (typeof s === "string" ? s : s.type));
  const scen = kit.checkGroup("scenarios", "Tuning scenario(s)", m.scenarios, fromScenarios.length ? fromScenarios : [d.scenario]);
  fields.set("scenario", fields.get("scenarios"));
  const scenHint = h("p", { class: "hint" });
  scen.el.insertBefore(scenHint, scen.el.lastChild);
  const durationF = kit.numberField("duration", "Duration override (s, optional)", { value: cfg?.duration ?? "", min: 0, required: false,
    hint: "Empty: the scenario's own (step 10 s, circle and lemniscate 30 s)." });

  ctx.mode = () => (modeExp.checked ? "experiment" : "job");
  ctx.selectedAlgorithm = () => algorithm.value;
  ctx.chosenAlgorithms = () => (ctx.mode() === "job" ? [algorithm.value] : algs.checked());
  ctx.chosenScenarios = () => scen.checked();

  return {
    el: h("fieldset", {}, h("legend", {}, "What to run"),
      h("div", { class: "choices", role: "radiogroup", "aria-label": "Kind" },
        h("label", { for: "mode-job" }, modeJob, "Single job"), h("label", { for: "mode-experiment" }, modeExp, "Experiment (batch)")),
      h("div", { dataset: { only: "job" } }, algorithmField, label.el),
      h("div", { dataset: { only: "experiment" } }, name.el, algs.el),
      scen.el, durationF.el),
    sync(mode) {
      scenHint.textContent = mode === "job"
        ? "Several scenarios: one job tuned on their mean cost (robust tuning)."
        : "Each scenario checked is its own tuning set-up (one job per algorithm × seed × scenario).";
    },
    preset(p) {
      modeExp.checked = true;
      name.input.value = "paper reproduction";
      for (const b of algs.boxes) b.checked = p.algorithms.includes(b.value);
      for (const b of scen.boxes) b.checked = p.scenarios.includes(b.value);
      durationF.input.value = "";
    },
    read(errors, mode) {
      const scenarios = scen.checked();
      if (!scenarios.length) errors.push({ field: "scenarios", msg: "choose at least one scenario" });
      const duration = readNumber("duration", durationF.input, { optional: true }, errors);
      if (duration !== null && duration <= 0) errors.push({ field: "duration", msg: "must be positive" });
      if (mode === "job") {
        return { algorithm: algorithm.value, scenario: scenarios[0] ?? null, scenarios: scenarios.length > 1 ? scenarios : null,
          duration, label: label.input.value.trim() || null };
      }
      const chosen = algs.checked();
      if (!chosen.length) errors.push({ field: "algorithms", msg: "choose at least one algorithm" });
      return { name: name.input.value.trim() || `${chosen.join(" vs ")} · ${scenarios.join(", ")}`, algorithms: chosen, scenarios, duration };
    },
  };
}

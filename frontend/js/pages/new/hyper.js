/** New-job form panel "Hyper-parameters": one group per algorithm, shown for the chosen algorithm(s). */

import { h } from "../../dom.js";
import { readNumber } from "./fields.js";

export function hyperPanel(ctx) {
  const { m, cfg, algorithms, kit } = ctx;
  const groups = {};
  const inputs = {};
  for (const alg of algorithms) {
    const defaults = m.algorithms[alg].defaults || {};
    const ranges = m.algorithms[alg].ranges || {};
    inputs[alg] = {};
    const items = Object.entries(defaults).map(([k, v]) => {
      const key = `hyper.${alg}.${k}`;
      const start = cfg?.algorithm === alg && cfg.hyper && k in cfg.hyper ? cfg.hyper[k] : v;
      const [lo, hi] = ranges[k] || [-Infinity, Infinity];
      const input = h("input", { id: `f-hyper-${alg}-${k}`, name: key, type: "number", step: "any", value: start, required: true,
        min: Number.isFinite(lo) ? lo : null, max: Number.isFinite(hi) ? hi : null, dataset: { default: v, min: lo, max: hi } });
      const error = kit.errorSpan(key);
      kit.register(key, input, error);
      inputs[alg][k] = input;
      return h("div", { class: "field inline" }, h("label", { for: input.id }, k), input, h("span", { class: "hint" }, ranges[k] ? `default ${v}, ${lo} to ${hi}` : `default ${v}`), error);
    });
    groups[alg] = h("fieldset", { class: "hyper-group", dataset: { algorithm: alg } }, h("legend", {}, `${alg} hyper-parameters`),
      items.length ? items : h("p", { class: "hint" }, "none"));
  }
  // each value within /api/meta's range for it (optim.base.validate_hyper's), the message beside its field
  const hyperOf = (alg, errors) => Object.fromEntries(Object.entries(inputs[alg]).map(([k, input]) => [k,
    readNumber(`hyper.${alg}.${k}`, input, { min: Number(input.dataset.min), max: Number(input.dataset.max) }, errors)]));

  return {
    el: h("fieldset", {}, h("legend", {}, "Hyper-parameters"), Object.values(groups)),
    sync() {
      const shown = ctx.chosenAlgorithms();
      for (const [alg, group] of Object.entries(groups)) group.hidden = !shown.includes(alg);
    },
    preset() {
      for (const alg of algorithms) for (const input of Object.values(inputs[alg])) input.value = input.dataset.default;
    },
    read(errors, mode) {
      const chosen = ctx.chosenAlgorithms();
      return { hyper: mode === "job" ? hyperOf(chosen[0], errors) : Object.fromEntries(chosen.map((a) => [a, hyperOf(a, errors)])) };
    },
  };
}

/** New-job form panel "Search space": the 6 axes × 3 terms lower and upper bounds (Table 2). */

import { h } from "../../dom.js";
import { readNumber } from "./fields.js";

export const AXES = ["x", "y", "z", "phi", "theta", "psi"];
export const TERMS = ["kp", "ki", "kd"];

export function boundsPanel(ctx) {
  const { m, cfg, kit, fields } = ctx;
  // gains are non-negative; the upper end is the API's (rules.GAIN_BOUND_MAX via /api/meta limits)
  const boundMax = ctx.limits.gain_bound_max ?? 1e6;
  const range = { min: 0, max: boundMax };
  const lowerInputs = [];
  const upperInputs = [];
  const details = h("details", { class: "card", id: "bounds-details" });
  const boundsErr = kit.errorSpan("bounds");
  fields.set("lower", { input: null, error: boundsErr, reveal: details });
  fields.set("upper", { input: null, error: boundsErr, reveal: details });
  const rows = AXES.map((axis, a) => h("tr", {}, h("th", { scope: "row" }, axis), TERMS.map((term, t) => {
    const i = 3 * a + t;
    const mk = (side, list, start) => {
      const input = h("input", { id: `f-${side}-${i}`, name: `${side}.${i}`, type: "number", step: "any", value: start, required: true,
        min: 0, max: boundMax,
        "aria-label": `${side} bound of ${term} ${axis}` });
      const error = kit.errorSpan(`${side}.${i}`);
      kit.register(`${side}.${i}`, input, error, { reveal: details });
      list.push(input);
      return [input, error];
    };
    return h("td", {}, h("div", { class: "row" }, mk("lower", lowerInputs, cfg?.lower?.[i] ?? m.lower_bounds[i]), "–",
      mk("upper", upperInputs, cfg?.upper?.[i] ?? m.upper_bounds[i])));
  })));
  const table = h("table", { class: "bounds-table" },
    h("caption", {}, "PID gain search space (lower – upper)"),
    h("thead", {}, h("tr", {}, h("th", { scope: "col" }, "axis"), TERMS.map((t) => h("th", { scope: "col" }, t)))),
    h("tbody", {}, rows));
  const reset = () => {
    m.lower_bounds.forEach((v, i) => { lowerInputs[i].value = v; });
    m.upper_bounds.forEach((v, i) => { upperInputs[i].value = v; });
  };
  const resetButton = h("button", { type: "button", onclick: reset }, "Reset to Table 2");
  details.append(h("summary", {}, "Search space (Table 2 bounds)"), h("div", { class: "table-wrap" }, table), boundsErr, resetButton);

  return {
    el: details,
    wide: true,
    preset: reset,
    read(errors) {
      const lower = lowerInputs.map((input, i) => readNumber(`lower.${i}`, input, range, errors));
      const upper = upperInputs.map((input, i) => readNumber(`upper.${i}`, input, range, errors));
      lower.forEach((lo, i) => {
        if (lo !== null && upper[i] !== null && !(lo < upper[i])) errors.push({ field: `upper.${i}`, msg: `upper bound must exceed the lower bound (${lo})` });
      });
      // Table 2 as it is: send nothing, the server's defaults are the same bounds
      const same = lower.every((v, i) => v === m.lower_bounds[i]) && upper.every((v, i) => v === m.upper_bounds[i]);
      return { lower: same ? null : lower, upper: same ? null : upper };
    },
  };
}

/** New-job form panel "Objective and wind": α of eq. 6 and the wind seeds the objective averages over. */

import { h } from "../../dom.js";
import { parseIntList } from "../../format.js";
import { readNumber } from "./fields.js";

export function objectivePanel(ctx) {
  const { d, cfg, limits, kit } = ctx;
  const windOn = h("input", { type: "checkbox", id: "f-wind", name: "wind", checked: Boolean(cfg?.wind_seeds?.length) });
  const windSeeds = kit.textField("wind_seeds", "Wind seeds", { value: cfg?.wind_seeds?.length ? cfg.wind_seeds.join(", ") : "0",
    hint: `The objective averages over these gust realisations (eq. 18–20), at most ${limits.wind_seeds_max ?? "?"}` });
  const alpha = kit.numberField("alpha", "Objective weight α (per metre of overshoot)", { value: cfg?.alpha ?? d.alpha, min: 0,
    hint: "eq. 6: J = Σ ∫ t·|e| dt + α·Σ OS" });
  const windWrap = h("div", { id: "wind-seeds-wrap" }, windSeeds.el);

  return {
    el: h("fieldset", {}, h("legend", {}, "Objective and wind"),
      alpha.el,
      h("div", { class: "field inline" }, windOn, h("label", { for: "f-wind" }, "Tune under wind")),
      windWrap),
    sync() { windWrap.hidden = !windOn.checked; },
    preset() {
      windOn.checked = false;
      alpha.input.value = d.alpha;
    },
    read(errors) {
      const alphaV = readNumber("alpha", alpha.input, { min: 0 }, errors);
      let wind = [];
      if (windOn.checked) {
        try {
          wind = parseIntList(windSeeds.input.value);
          if (!wind.length) errors.push({ field: "wind_seeds", msg: "give at least one wind seed, or untick wind" });
          if (limits.wind_seeds_max && wind.length > limits.wind_seeds_max) errors.push({ field: "wind_seeds", msg: `at most ${limits.wind_seeds_max} wind seeds` });
        } catch (err) { errors.push({ field: "wind_seeds", msg: err.message }); }
      }
      return { alpha: alphaV, wind_seeds: wind };
    },
  };
}

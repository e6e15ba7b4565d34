/** New-job form panel "Budget and seeds": population, iterations (with the budget hint), seed or seeds. */

import { h } from "../../dom.js";
import { parseIntList } from "../../format.js";
import { compactList, readNumber } from "./fields.js";

export const SEED_MAX = 2 ** 32 - 1;

export function budgetPanel(ctx) {
  const { d, cfg, limits, kit } = ctx;
  const population = kit.numberField("population", "Population", { value: cfg?.population ?? d.population, min: limits.population_min, max: limits.population_max, step: 1,
    hint: `${limits.population_min ?? "?"} to ${limits.population_max ?? "?"} candidates per iteration` });
  const iterations = kit.numberField("iterations", "Iterations", { value: cfg?.iterations ?? d.iterations, min: limits.iterations_min, max: limits.iterations_max, step: 1,
    hint: `${limits.iterations_min ?? "?"} to ${limits.iterations_max ?? "?"}` });
  const budgetHint = h("p", { class: "hint", id: "budget-hint", "aria-live": "polite" });
  const seed = kit.numberField("seed", "Seed", { value: cfg?.seed ?? d.seed, min: 0, max: SEED_MAX, step: 1 });
  const seeds = kit.textField("seeds", "Seeds", { value: "0-4", hint: `A list or ranges, e.g. 0-9 or 0, 3, 7 (at most ${limits.seeds_max ?? "?"})` });

  return {
    el: h("fieldset", {}, h("legend", {}, "Budget and seeds"),
      population.el, iterations.el, budgetHint,
      h("div", { dataset: { only: "job" } }, seed.el),
      h("div", { dataset: { only: "experiment" } }, seeds.el)),
    sync(mode) {
      const pop = Number(population.input.value);
      const it = Number(iterations.input.value);
      const valid = Number.isInteger(pop) && Number.isInteger(it) && pop > 0 && it > 0;
      let text = valid ? `${(pop * it).toLocaleString()} simulations per job (at most ${(limits.budget_max ?? Infinity).toLocaleString()})`
        : "Population and iterations are positive whole numbers.";
      if (mode === "experiment") {
        let n = "?";
        try { n = parseIntList(seeds.input.value).length * ctx.chosenAlgorithms().length * ctx.chosenScenarios().length; } catch { /* shown on submit */ }
        text += ` · ${n} job(s)`;
      }
      budgetHint.textContent = text;
    },
    preset(p) {
      population.input.value = p.population;
      iterations.input.value = p.iterations;
      seeds.input.value = compactList(p.seeds);
    },
    read(errors, mode) {
      const pop = readNumber("population", population.input, { integer: true, min: limits.population_min ?? 1, max: limits.population_max ?? Infinity }, errors);
      const its = readNumber("iterations", iterations.input, { integer: true, min: limits.iterations_min ?? 1, max: limits.iterations_max ?? Infinity }, errors);
      if (pop && its && limits.budget_max && pop * its > limits.budget_max) {
        errors.push({ field: "iterations", msg: `population × iterations = ${(pop * its).toLocaleString()} exceeds ${limits.budget_max.toLocaleString()}` });
      }
      if (mode === "job") {
        return { population: pop, iterations: its, seed: readNumber("seed", seed.input, { integer: true, min: 0, max: SEED_MAX }, errors) };
      }
      let seedList = [];
      try {
        seedList = parseIntList(seeds.input.value);
        if (!seedList.length) errors.push({ field: "seeds", msg: "give at least one seed" });
        if (limits.seeds_max && seedList.length > limits.seeds_max) errors.push({ field: "seeds", msg: `at most ${limits.seeds_max} seeds` });
      } catch (err) { errors.push({ field: "seeds", msg: err.message }); }
      return { population: pop, iterations: its, seeds: seedList };
    },
  };
}

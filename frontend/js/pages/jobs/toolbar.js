/** Jobs page panel: the title and the page's buttons (compare the selection or the filtered experiment). */

import { h } from "../../dom.js";

export function toolbarPanel(ctx) {
  const compareExperiment = h("a", { class: "button", id: "compare-experiment", hidden: true }, "Compare this experiment");
  const compareButton = h("button", { type: "button", class: "primary", disabled: true, onclick: () => {
    location.hash = `#/compare?jobs=${[...ctx.selected].sort((a, b) => a - b).join(",")}`;
  } }, "Compare selected");
  return {
    el: h("div", { class: "row spread" }, h("h1", {}, "Jobs"),
      h("div", { class: "row" }, compareButton, compareExperiment, h("a", { class: "button", href: "#/new" }, "New job"))),
    render() {
      compareExperiment.hidden = !ctx.state.experiment;
      compareExperiment.setAttribute("href", `#/compare?experiment=${ctx.state.experiment}`);
    },
    selection() {
      const n = ctx.selected.size;
      compareButton.disabled = n < 1;
      compareButton.textContent = n ? `Compare selected (${n})` : "Compare selected";
    },
  };
}

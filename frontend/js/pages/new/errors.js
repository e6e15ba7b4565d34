/**
 * New-job form: each error beside the field it is about. Errors come from the browser's own checks
 * ({field, msg}) or from a 422's `loc` ({field, path, msg}); one that names no known field is listed
 * at the top of the form under `heading`.
 */

import { fill, h } from "../../dom.js";

const isHidden = (el) => Boolean(el.closest("[hidden]"));

/** Model-level validators have no field in `loc`: place the message by what it talks about. */
function guessFromMessage(msg) {
  if (/iterations/.test(msg) && /population/.test(msg)) return ["iterations"];
  if (/lower|upper|bound/.test(msg)) return ["lower"];
  return [];
}

/**
 * `showErrors(errors, heading)` for a form whose inputs are registered in `ctx.fields` (error key →
 * {input, error, group?, reveal?}); `formErrors` is the box at the top.
 */
export function errorPlacer(ctx, formErrors) {
  const { fields } = ctx;

  /** The longest known prefix of the error's path ("lower.3", then "lower"); a job's
   * "hyper.gamma" is the selected algorithm's field. */
  function target(path) {
    let parts = path.map(String);
    if (parts[0] === "hyper" && ctx.mode() === "job" && parts.length === 2) parts = ["hyper", ctx.selectedAlgorithm(), parts[1]];
    if (parts[0] === "scenarios" || parts[0] === "scenario") parts = ["scenarios"];
    for (let n = parts.length; n > 0; n--) {
      const f = fields.get(parts.slice(0, n).join("."));
      if (f && !isHidden(f.error)) return f;
    }
    return null;
  }

  function showErrors(errors, heading = "The request was refused:") {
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
      if (f.reveal) f.reveal.open = true;
      first ??= f.input;
    }
    if (unplaced.length) {
      fill(formErrors, h("strong", {}, heading),
        h("ul", {}, unplaced.map((e) => h("li", {}, e.field ? `${e.field}: ${e.msg}` : e.msg))));
    }
    if (errors.length) (first || formErrors).focus();
  }

  /** The user edited `input`: its message (and its group's) no longer applies. */
  showErrors.clearField = (input) => {
    for (const f of fields.values()) {
      if (f.input !== input && !(f.group && f.group.contains(input))) continue;
      f.error.textContent = "";
      f.input?.removeAttribute("aria-invalid");
      f.group?.removeAttribute("aria-invalid");
    }
  };
  return showErrors;
}

/**
 * Field builders of the new-job form. Every input is registered in `fields` (error key → {input,
 * error, group?, reveal?}) so a message, from the browser's checks or a server 422, lands beside
 * the field its key names.
 */

import { h } from "../../dom.js";

export function fieldKit(fields) {
  const errorSpan = (key) => h("span", { class: "field-error", id: `err-${key.replace(/\./g, "-")}`, dataset: { for: key } });
  const register = (key, input, error, extra = {}) => {
    fields.set(key, { input, error, ...extra });
    if (input) {
      const ids = [input.getAttribute("aria-describedby"), error.id].filter(Boolean).join(" ");
      input.setAttribute("aria-describedby", ids);
    }
    return input;
  };
  const withHint = (key, input, hint) => {
    const hintEl = hint ? h("p", { class: "hint", id: `hint-${key}` }, hint) : null;
    if (hintEl) input.setAttribute("aria-describedby", `${hintEl.id} ${input.getAttribute("aria-describedby")}`);
    return hintEl;
  };
  const numberField = (key, label, { value, min, max, step = "any", hint, required = true } = {}) => {
    const input = h("input", { id: `f-${key}`, name: key, type: "number", inputmode: "decimal", value: value ?? "",
      min, max, step, required });
    const error = errorSpan(key);
    register(key, input, error);
    const hintEl = withHint(key, input, hint);
    return { input, el: h("div", { class: "field", dataset: { field: key } }, h("label", { for: input.id }, label), input, hintEl, error) };
  };
  const textField = (key, label, { value = "", hint, placeholder } = {}) => {
    const input = h("input", { id: `f-${key}`, name: key, type: "text", value, placeholder, autocomplete: "off" });
    const error = errorSpan(key);
    register(key, input, error);
    const hintEl = withHint(key, input, hint);
    return { input, el: h("div", { class: "field", dataset: { field: key } }, h("label", { for: input.id }, label), input, hintEl, error) };
  };
  const checkGroup = (key, legend, names, checked) => {
    const error = errorSpan(key);
    const boxes = names.map((n) => h("input", { type: "checkbox", name: key, value: n, id: `f-${key}-${n}`, checked: checked.includes(n) }));
    const fs = h("fieldset", { class: "field", id: `group-${key}`, "aria-describedby": error.id },
      h("legend", {}, legend),
      h("div", { class: "choices" }, boxes.map((b) => h("label", { for: b.id }, b, b.value))), error);
    fields.set(key, { input: boxes[0], error, group: fs });
    return { boxes, el: fs, checked: () => boxes.filter((b) => b.checked).map((b) => b.value) };
  };
  return { errorSpan, register, numberField, textField, checkGroup };
}

/** A number read from an input, with its problem pushed to `errors` ({field, msg}); null when empty. */
export function readNumber(key, input, { integer = false, min = -Infinity, max = Infinity, optional = false }, errors) {
  const raw = input.value.trim();
  if (raw === "") {
    if (!optional) errors.push({ field: key, msg: "required" });
    return null;
  }
  const v = Number(raw);
  if (!Number.isFinite(v)) errors.push({ field: key, msg: "not a number" });
  else if (integer && !Number.isInteger(v)) errors.push({ field: key, msg: "must be a whole number" });
  else if (v < min) errors.push({ field: key, msg: `must be at least ${min.toLocaleString("en")}` });
  else if (v > max) errors.push({ field: key, msg: `must be at most ${max.toLocaleString("en")}` });
  return v;
}

/** [0,1,2,3,7] → "0-3, 7". */
export function compactList(values) {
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

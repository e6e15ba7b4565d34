/**
 * Light or dark: by default the page follows the system's `prefers-color-scheme`; the toggle in
 * the top bar cycles auto → dark → light and remembers the choice in local storage. The CSS reads
 * `<html data-theme>`; plots.js redraws its figures in the matching colours on every change.
 */

const KEY = "quadtune.theme";
const CHOICES = ["auto", "dark", "light"];
const listeners = new Set();
const media = typeof matchMedia === "function" ? matchMedia("(prefers-color-scheme: dark)") : null;

export function themeChoice() {
  try { return CHOICES.includes(localStorage.getItem(KEY)) ? localStorage.getItem(KEY) : "auto"; } catch { return "auto"; }
}

export function isDark() {
  const choice = themeChoice();
  return choice === "dark" || (choice === "auto" && Boolean(media?.matches));
}

function apply() {
  const choice = themeChoice();
  if (choice === "auto") delete document.documentElement.dataset.theme;
  else document.documentElement.dataset.theme = choice;
  for (const fn of listeners) {
    try { fn(isDark()); } catch (err) { console.error(err); }
  }
}

export function setTheme(choice) {
  try {
    if (choice === "auto") localStorage.removeItem(KEY); else localStorage.setItem(KEY, choice);
  } catch { /* storage disabled: the choice lasts for this page only */ }
  apply();
}

/** Call `fn(dark)` whenever the effective theme changes (toggle or system setting). */
export function onThemeChange(fn) {
  listeners.add(fn);
  return () => listeners.delete(fn);
}

/** Wire the top bar's theme button: its label names the current choice. */
export function setupThemeToggle(button) {
  const label = () => {
    const choice = themeChoice();
    button.textContent = { auto: "◐ theme: auto", dark: "● theme: dark", light: "○ theme: light" }[choice];
    button.setAttribute("aria-label", `Colour theme: ${choice} (press to change)`);
  };
  button.addEventListener("click", () => {
    setTheme(CHOICES[(CHOICES.indexOf(themeChoice()) + 1) % CHOICES.length]);
    label();
  });
  media?.addEventListener?.("change", apply);
  apply();
  label();
}

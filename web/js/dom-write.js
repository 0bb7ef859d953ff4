// @ts-check
// Writes to the page that leave an element alone when it already shows the value. Setting
// the same text again still replaces the text node, and every replaced node makes the browser
// redo style and layout on the next frame; the dashboard rewrites its settings view on each
// input event of a drag, so unchanged writes would cost a layout per frame.

/**
 * Sets an element's text unless it already is `text`.
 * @param {Element | null} el
 * @param {string} text
 */
export function setText(el, text) {
  if (el && el.textContent !== text) el.textContent = text;
}

/**
 * Sets a DOM property (an input's value, a select's value, …) unless it already has `value`.
 * @template {Element} E
 * @template {keyof E} K
 * @param {E | null} el
 * @param {K} name
 * @param {E[K]} value
 */
export function setProp(el, name, value) {
  if (el && el[name] !== value) el[name] = value;
}

/**
 * Sets an attribute unless it already has `value` (compared as written, not resolved).
 * @param {Element | null} el
 * @param {string} name
 * @param {string} value
 */
export function setAttr(el, name, value) {
  if (el && el.getAttribute(name) !== value) el.setAttribute(name, value);
}

// @ts-check
// The panels a run's model has (`hello.panels.models`, derived by the server from the model
// variant), the mark on the panels it has not, and a log-axis range that any data is safe on.

/**
 * Marks a panel as not in the shown run's model: the plot is hidden (CSS `.panel.absent`) and a
 * note says why; unmarked again when `absent` is false.
 * @param {HTMLElement} el the panel
 * @param {boolean} absent
 * @param {string} text the note, e.g. "Eccentricity: not in this model (traditional-2dof: …)"
 */
export function markAbsent(el, absent, text) {
  el.classList.toggle('absent', absent);
  el.dataset.absent = String(absent);
  let note = el.querySelector(':scope > .absent-note');
  if (absent) {
    if (!note) {
      note = document.createElement('p');
      note.className = 'absent-note hint';
      note.setAttribute('data-testid', 'absent-note');
      el.prepend(note);
    }
    note.textContent = text;
  } else {
    note?.remove();
  }
}

/** Most decades a log y axis spans; data further below its maximum is off the plot. */
export const MAX_LOG_DECADES = 24;
/** Smallest and largest power of ten a log axis reaches (10^±300 is a normal double). */
const EXP_LIMIT = 300;

/**
 * Range [min, max] of a log axis on whole decades around the data, safe for any data: none,
 * zero, negative, constant, denormal or spanning hundreds of decades. Constant data gets a
 * decade either side; a span wider than MAX_LOG_DECADES keeps the top MAX_LOG_DECADES.
 * @param {number | null | undefined} dataMin smallest value shown (uPlot's, nulls skipped)
 * @param {number | null | undefined} dataMax largest value shown
 * @returns {[number, number]}
 */
export function logAxisRange(dataMin, dataMax) {
  const ok = (/** @type {number | null | undefined} */ v) => typeof v === 'number' && Number.isFinite(v) && v > 0;
  if (!ok(dataMin) && !ok(dataMax)) return [1e-3, 1];
  let lo = /** @type {number} */ (ok(dataMin) ? dataMin : dataMax);
  let hi = /** @type {number} */ (ok(dataMax) ? dataMax : dataMin);
  if (hi < lo) [lo, hi] = [hi, lo];
  const clamp = (/** @type {number} */ e) => Math.min(EXP_LIMIT, Math.max(-EXP_LIMIT, e));
  let top = clamp(Math.ceil(Math.log10(hi)));
  let bottom = clamp(Math.floor(Math.log10(lo)));
  if (top <= bottom) {
    top = Math.min(EXP_LIMIT, bottom + 1);
    bottom = top - 2;
  }
  bottom = Math.max(bottom, top - MAX_LOG_DECADES);
  return [Number(`1e${bottom}`), Number(`1e${top}`)];
}

/**
 * Which panels (or curves) of a group the shown run's model has, by id; the others are hidden
 * with a note (panel-group-base.js marks them). Shared by the time, spectrum and
 * transmissibility panels.
 */
export class PanelPresence {
  constructor() {
    /** @type {string[] | null} ids the shown run's model has (null: all) */
    this.present = null;
    /** Why the others are not in this model. */
    this.because = '';
  }

  /**
   * @param {string[] | null} present ids from `hello.panels.models[model]`, null: all
   * @param {string} because why the others are not in this model
   */
  set(present, because) {
    this.present = present;
    this.because = because;
  }

  /** @param {string} id */
  has(id) {
    return !Array.isArray(this.present) || this.present.includes(id);
  }
}

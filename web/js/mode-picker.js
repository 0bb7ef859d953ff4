// @ts-check
// Picking a natural mode to watch it move: a click (or Enter) on a row of the modes table, or
// a click on a mode's marker in a spectrum or response (its label above the plot, or its
// dashed line), shows that mode moving in the schematic; "Show the run" goes back.

import { modeLabelsOf, LABEL_STRIP_PX } from './mode-markers.js';
import { MODE_AMPLITUDE_M, equilibriumEccentricityM } from './mode-animation.js';
import { formatValue } from './format.js';
/** @typedef {import('../vendor/uPlot.esm.js')} uPlot */
/** @typedef {import('./schematic.js').Schematic} Schematic */
/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */
/** @typedef {import('./mode-animation.js').ModeSetup} ModeSetup */
/** @typedef {import('./mode-markers.js').PlacedLabel} PlacedLabel */

/** How far from a marker's dashed line a click still picks it (CSS px). */
export const LINE_PICK_PX = 5;
/** Height of one row of marker labels (CSS px), as mode-markers.js draws them. */
const LABEL_ROW_PX = 12;

/**
 * The mode whose marker is at (x, y) of a plot's canvas (CSS px), or null: a label in the strip
 * above the plotting area, or a dashed line within LINE_PICK_PX inside the plotting area.
 * @param {{placed: PlacedLabel[], lines?: {mode: string, x: number}[]}} drawn what the plot drew (modeLabelsOf)
 * @param {number} x
 * @param {number} y
 * @param {{left: number, top: number, width: number, height: number}} area the plotting area (CSS px)
 * @returns {string | null}
 */
export function markerAt(drawn, x, y, area) {
  const stripTop = area.top - LABEL_STRIP_PX;
  if (y >= stripTop && y < area.top) {
    for (const p of drawn.placed) {
      const y0 = stripTop + 1 + LABEL_ROW_PX * p.row;
      if (p.mode !== undefined && x >= p.x0 - 2 && x <= p.x1 + 2 && y >= y0 - 1 && y <= y0 + LABEL_ROW_PX + 1) return p.mode;
    }
    return null;
  }
  if (y < area.top || y > area.top + area.height || x < area.left || x > area.left + area.width) return null;
  let best = null;
  let bestD = LINE_PICK_PX;
  for (const l of drawn.lines ?? []) {
    const d = Math.abs(l.x - x);
    if (d <= bestD) {
      best = l.mode;
      bestD = d;
    }
  }
  return best;
}

/**
 * The animation setup of mode `name` of a run, or null when the run has no such mode.
 * @param {RunBuffer} run
 * @param {string} name
 * @param {number} defaultGapM the air gap when the spec does not give one (m)
 * @returns {ModeSetup | null}
 */
export function modeSetupOf(run, name, defaultGapM) {
  const mode = run.modes.find((m) => m.name === name);
  if (!mode || !mode.shape || !mode.dofs) return null;
  const motor = run.spec?.motor;
  const gap = motor !== null && typeof motor === 'object' && typeof motor.air_gap_m === 'number' ? motor.air_gap_m : defaultGapM;
  const e0 = typeof run.spec?.eccentricity_mm === 'number' ? run.spec.eccentricity_mm * 1e-3 : 0;
  return {
    mode,
    stiffnesses: run.accepted.stiffnesses ?? null,
    e0M: e0,
    umpFollowsE: run.spec?.model === 'hdd-as',
    gapM: gap,
  };
}

export class ModePicker {
  /**
   * @param {Schematic} schematic
   * @param {{
   *   table: HTMLTableElement,
   *   grids: HTMLElement[],
   *   plots: () => uPlot[],
   *   box: HTMLElement,
   *   text: HTMLElement,
   *   stop: HTMLButtonElement,
   *   run: () => RunBuffer | null,
   *   defaultGapM: number,
   *   runOnly: HTMLElement[],
   * }} parts the modes table, the plot grids with mode markers and their plots, the status box,
   *   the run whose modes are picked, what describes the run's playback only (hidden for a mode)
   */
  constructor(schematic, parts) {
    this.schematic = schematic;
    this.parts = parts;
    /** @type {string | null} the mode shown moving */
    this.shown = null;
    parts.table.addEventListener('click', (ev) => {
      const tr = ev.target instanceof Element ? ev.target.closest('tr[data-mode]') : null;
      if (tr instanceof HTMLElement && tr.dataset.mode) this.pick(tr.dataset.mode);
    });
    parts.table.addEventListener('keydown', (ev) => {
      const tr = ev.target instanceof Element ? ev.target.closest('tr[data-mode]') : null;
      if (!(tr instanceof HTMLElement) || !tr.dataset.mode || (ev.key !== 'Enter' && ev.key !== ' ')) return;
      ev.preventDefault();
      this.pick(tr.dataset.mode);
    });
    for (const grid of parts.grids) grid.addEventListener('click', (ev) => this.onPlotClick(ev));
    parts.stop.addEventListener('click', () => this.pick(null));
    schematic.onMode = () => this.render();
    this.render();
  }

  /**
   * A click on a plot: the mode of the marker under it, if any.
   * @param {MouseEvent} ev
   */
  onPlotClick(ev) {
    if (!(ev.target instanceof Node)) return;
    for (const plot of this.parts.plots()) {
      if (!plot.root.contains(ev.target)) continue;
      const rect = plot.ctx.canvas.getBoundingClientRect();
      const px = devicePixelRatio || 1;
      const b = plot.bbox;
      const area = { left: b.left / px, top: b.top / px, width: b.width / px, height: b.height / px };
      const name = markerAt(modeLabelsOf(plot), ev.clientX - rect.left, ev.clientY - rect.top, area);
      if (name) this.pick(name);
      return;
    }
  }

  /**
   * Shows mode `name` moving (null: the run again).
   * @param {string | null} name
   * @param {boolean} [fresh] newly asked for (false: the same mode of a newer run)
   */
  pick(name, fresh = true) {
    const run = this.parts.run();
    const setup = name !== null && run ? modeSetupOf(run, name, this.parts.defaultGapM) : null;
    this.shown = setup ? setup.mode.name : null;
    this.schematic.showMode(setup, fresh);
  }

  /** A new run is shown: the mode shown follows it (its new frequency and shape), or stops. */
  refresh() {
    if (this.shown !== null) this.pick(this.shown, false);
    this.decorateRows();
  }

  /** Makes the modes table's rows pickable by keyboard and says which one is shown. */
  decorateRows() {
    for (const tr of this.parts.table.querySelectorAll('tbody tr[data-mode]')) {
      if (!(tr instanceof HTMLElement)) continue;
      tr.tabIndex = 0;
      tr.classList.add('pickable');
      tr.title = 'Show this mode moving in the schematic';
      tr.setAttribute('aria-pressed', String(tr.dataset.mode === this.shown));
    }
  }

  /** The status line under the schematic. */
  render() {
    const setup = this.schematic.mode;
    const { box, text } = this.parts;
    box.hidden = setup === null;
    for (const el of this.parts.runOnly) el.hidden = setup !== null;
    this.decorateRows();
    if (!setup) return;
    const f = setup.mode.natural_frequency_hz ?? NaN;
    const slow = this.schematic.modeSlowdown;
    const k = setup.stiffnesses;
    const eq = equilibriumEccentricityM(setup);
    const pull = setup.umpFollowsE
      ? `the UMP follows e (F ≈ k_ump·e, k_ump = ${formatValue(k?.ump_n_per_m ?? NaN)} N/m about e_eq = ${(eq * 1e3).toFixed(3)} mm)`
      : 'the UMP stays at its value at the fixed e₀ (this model leaves the pull’s dependence on e out)';
    text.textContent =
      `Mode “${setup.mode.name}”, undamped f_n = ${f.toFixed(2)} Hz: its shape, moving ${formatValue(slow)}× slower than real time ` +
      `(the slow-motion setting). Amplitude exaggerated: largest motion ${(MODE_AMPLITUDE_M * 1e3).toFixed(1)} mm, ` +
      `every motion drawn ×${formatValue(this.schematic.motionGain)} (one scale for body, stator and rotor); the air gap beside it is to scale; ${pull}.`;
  }
}

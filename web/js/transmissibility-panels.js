// @ts-check
// Transmissibility of the linearised model (frequency response magnitude in dB) from the road
// and from the UMP pair to the vertical outputs, with the natural frequencies marked: one group
// per input (`hello.panels.transmissibility.inputs`), one plot per output in it, each on its own
// dB axis (dB re 1 output unit per input unit), with run A dashed on it. One curve of a run per
// plot keeps every curve apart from A at ≥ 3:1 contrast (palette.js) and every axis in one unit.

import uPlot from '../vendor/uPlot.esm.js';
import { formatValue } from './format.js';
import { plotColors, PINNED_DASH } from './palette.js';
import { FrequencyPanels } from './frequency-panels.js';
import { roundAxis } from './plot-ticks.js';

/** @typedef {import('./protocol.js').TransmissibilityInput} Input */
/** @typedef {import('./protocol.js').TransmissibilityOutput} Output */
/** @typedef {import('./protocol.js').SignalInfo} SignalInfo */
/**
 * Columns per input id, then per output signal; gaps where the response is −∞ dB.
 * @typedef {{x: number[], cols: Record<string, Record<string, (number | null)[]>>}} PreparedTransmissibility
 */
/** @typedef {{panel: {id: string, title: string}, input: Input, output: Output, el: HTMLElement, plot: uPlot}} Item */

const PLOT_HEIGHT = 190;

/**
 * A result's transmissibility as plot columns; −∞ dB (an identically zero response) as gaps.
 * Every input and output the result holds is kept, whatever the panels draw.
 * @param {import('./protocol.js').Transmissibility | undefined} t
 * @returns {PreparedTransmissibility | null}
 */
export function prepareTransmissibility(t) {
  if (!t || !Array.isArray(t.frequency_hz)) return null;
  /** @param {unknown} values */
  const clean = (values) => (Array.isArray(values) ? values : []).map((v) => (typeof v === 'number' && Number.isFinite(v) ? v : null));
  /** @type {PreparedTransmissibility['cols']} */
  const cols = {};
  for (const [input, outputs] of Object.entries(t)) {
    if (input === 'frequency_hz' || outputs === null || typeof outputs !== 'object') continue;
    cols[input] = Object.fromEntries(Object.entries(outputs).map(([signal, values]) => [signal, clean(values)]));
  }
  return { x: t.frequency_hz, cols };
}

/**
 * The responses; which outputs the shown run's model has goes by their signal
 * (`hello.panels.models[model].transmissibility_outputs`), the plots of the others are hidden
 * with a note.
 * @extends {FrequencyPanels<Item>}
 */
export class TransmissibilityPanels extends FrequencyPanels {
  /**
   * @param {HTMLElement} grid
   * @param {SignalInfo[]} signals `hello.signals`: the outputs' labels and units
   * @param {{inputs: Input[], outputs: Output[]}} layout `hello.panels.transmissibility`
   */
  constructor(grid, signals, layout) {
    super(grid, 'transmissibility', PLOT_HEIGHT);
    this.meta = new Map(signals.map((s) => [s.name, s]));
    this.inputs = layout.inputs;
    this.outputs = layout.outputs;
    this.build(false);
  }

  /**
   * A group per input, a plot per output in it.
   * @override
   */
  buildItems() {
    /** @type {Item[]} */
    const items = [];
    for (const input of this.inputs) {
      const group = document.createElement('section');
      group.className = 'panel-group';
      group.id = `transmissibility-${input.id}`;
      group.dataset.testid = `transmissibility-${input.id}`;
      const head = document.createElement('h3');
      head.className = 'group-title';
      head.textContent = `${input.title} — linearised model`;
      const plots = document.createElement('div');
      plots.className = 'panel-grid group-plots';
      group.append(head, plots);
      this.grid.appendChild(group);
      for (const output of this.outputs) items.push(this.buildPanel(plots, input, output));
    }
    return items;
  }

  /**
   * An output's plot is absent when the shown run's model has not its signal.
   * @override
   * @param {Item} item
   */
  absent(item) {
    return !this.presence.has(item.output.signal);
  }

  /**
   * The signal's human label ("Suspension deflection"), from `hello.signals`.
   * @param {Output} output
   */
  outputLabel(output) {
    return this.meta.get(output.signal)?.label ?? output.label;
  }

  /**
   * "dB re 1 m/m": the reference of an output's response to an input.
   * @param {Input} input
   * @param {Output} output
   */
  reference(input, output) {
    const unit = this.meta.get(output.signal)?.unit ?? '1';
    return `dB re 1 ${unit}/${input.per_unit}`;
  }

  /**
   * @param {HTMLElement} parent
   * @param {Input} input
   * @param {Output} output
   * @returns {Item}
   */
  buildPanel(parent, input, output) {
    const id = `${input.id}-${output.signal}`;
    const title = this.outputLabel(output);
    const el = document.createElement('div');
    el.className = 'panel';
    el.id = `transmissibility-${id}`;
    el.dataset.testid = `transmissibility-${id}`;
    el.setAttribute('role', 'group');
    el.setAttribute('aria-label', `${input.title}: ${title}`);
    parent.appendChild(el);
    const ref = this.reference(input, output);
    /** @type {(u: uPlot, v: number | null) => string} */
    const dbFmt = (u, v) => (v == null ? '—' : `${v.toFixed(1)} dB`);
    const colors = plotColors(1);
    /** @type {uPlot.Series[]} */
    const series = [
      { label: 'f (Hz)', value: (u, v) => (v == null ? '—' : formatValue(v)) },
      { label: `${this.outputLabel(output)}${this.withPinned ? ', this run' : ''} (${ref})`, stroke: colors.current[0], width: 1.5, value: dbFmt, points: { show: false } },
    ];
    if (this.withPinned) {
      series.push({ label: `${this.outputLabel(output)}, run A (${ref})`, stroke: colors.pinned, dash: PINNED_DASH, width: 1.5, value: dbFmt, points: { show: false } });
    }
    const opts = this.frequencyPlotOptions(el, {
      title,
      height: PLOT_HEIGHT,
      series,
      yScale: { auto: true },
      yAxis: { label: ref, labelSize: 16, size: 52, ...roundAxis(false) },
    });
    const plot = new uPlot(opts, [[], ...series.slice(1).map(() => [])], el);
    this.lockable(id, plot);
    plot.ctx.canvas.setAttribute('role', 'img');
    plot.ctx.canvas.setAttribute('aria-label', `${title}: no run yet.`);
    return { panel: { id, title }, input, output, el, plot };
  }

  /**
   * @param {PreparedTransmissibility | null} current prepared transmissibility of the current run
   * @param {PreparedTransmissibility | null} pinned the same for the pinned run
   * @param {boolean} [onlyInView] redraw only the plots on screen (during a gesture)
   */
  update(current, pinned, onlyInView = false) {
    if (!current) return;
    const n = current.x.length;
    const empty = () => /** @type {null[]} */ (new Array(n).fill(null));
    // Both runs use the same fixed frequency axis, so A's values line up point for point.
    const same = !!pinned && pinned.x.length === n && pinned.x[0] === current.x[0] && pinned.x[n - 1] === current.x[n - 1];
    for (const { panel, input, output, plot, el } of this.items) {
      if (!this.drawsNow(el, onlyInView)) continue;
      const b = current.cols[input.id]?.[output.signal] ?? empty();
      /** @type {[number[], ...(number | null)[][]]} */
      const data = [current.x, b];
      const a = same && pinned ? (pinned.cols[input.id]?.[output.signal] ?? empty()) : empty();
      if (this.withPinned) data.push(a);
      plot.setData(data);
      const summary = this.presence.has(output.signal)
        ? `${input.title}: ${panel.title}, frequency response of the linearised model (${this.reference(input, output)}). ` +
          `This run: ${peakText(current.x, b)}${this.withPinned ? `; run A: ${peakText(current.x, a)}` : ''}. ` +
          'An RMS is not defined for a frequency response.'
        : `${panel.title}: not in this model.`;
      plot.ctx.canvas.setAttribute('aria-label', summary);
    }
  }

  /**
   * @override
   * @param {Item} item
   * @returns {import('./state.js').PlotDescription}
   */
  describeItem(item) {
    return { ...super.describeItem(item), id: `transmissibility-${item.panel.id}` };
  }
}

/**
 * "peak 12.3 dB at 1.07 Hz" of a response.
 * @param {number[]} x
 * @param {(number | null)[]} y
 */
function peakText(x, y) {
  let k = -1;
  for (let i = 0; i < y.length; i++) {
    const v = y[i];
    if (v != null && (k < 0 || v > /** @type {number} */ (y[k]))) k = i;
  }
  return k < 0 ? 'no response' : `peak ${/** @type {number} */ (y[k]).toFixed(1)} dB at ${formatValue(x[k])} Hz`;
}

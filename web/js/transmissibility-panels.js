// @ts-check
// Transmissibility of the linearised model (frequency response magnitude in dB) from the road
// and from the UMP pair to the four vertical outputs, with the natural frequencies marked.

import uPlot from '../vendor/uPlot.esm.js';
import { formatValue } from './format.js';
import { SERIES_COLORS, PINNED_DASH } from './palette.js';
import { followGridWidth } from './panel-size.js';
import { ModeMarkedPanels } from './mode-markers.js';
import { countFinite } from './time-panels.js';

/** @typedef {import('./protocol.js').TransmissibilityInput} Input */
/** @typedef {import('./protocol.js').TransmissibilityOutput} Output */
/** @typedef {import('./protocol.js').SignalInfo} SignalInfo */
/**
 * Columns per input id, then per output signal; gaps where the response is −∞ dB.
 * @typedef {{x: number[], cols: Record<string, Record<string, (number | null)[]>>}} PreparedTransmissibility
 */
/** @typedef {{panel: Input, el: HTMLElement, plot: uPlot}} Item */

const PLOT_HEIGHT = 260;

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

export class TransmissibilityPanels extends ModeMarkedPanels {
  /**
   * @param {HTMLElement} grid
   * @param {SignalInfo[]} signals `hello.signals`: the outputs' units
   * @param {{inputs: Input[], outputs: Output[]}} layout `hello.panels.transmissibility`: one panel per input
   */
  constructor(grid, signals, layout) {
    super(grid);
    this.meta = new Map(signals.map((s) => [s.name, s]));
    this.inputs = layout.inputs;
    this.outputs = layout.outputs;
    /** @type {Item[]} */
    this.items = [];
    this.resize = followGridWidth(grid, () => this.items, PLOT_HEIGHT);
    this.build(false);
  }

  /** @param {boolean} withPinned */
  build(withPinned) {
    this.withPinned = withPinned;
    this.markersKey = null;
    for (const it of this.items) it.plot.destroy();
    this.grid.replaceChildren();
    this.items = this.inputs.map((p) => this.buildPanel(p));
    this.showPresentOutputs();
    this.resize();
  }

  /**
   * Which outputs the shown run's model has; the others' curves are hidden and their legend
   * entries say "not in this model".
   * @param {string[] | null} present output signals (`hello.panels.models[model].transmissibility_outputs`), null: all
   * @param {string} because why the others are not in this model
   */
  setPresent(present, because) {
    this.presence.set(present, because);
    this.showPresentOutputs();
  }

  showPresentOutputs() {
    const n = this.outputs.length;
    for (const { plot } of this.items) {
      this.outputs.forEach((o, i) => {
        const show = this.presence.has(o.signal);
        for (const idx of this.withPinned ? [1 + i, 1 + n + i] : [1 + i]) {
          if (plot.series[idx] && plot.series[idx].show !== show) plot.setSeries(idx, { show });
        }
        const legend = plot.root.querySelectorAll('.u-legend .u-series')[1 + i];
        const label = legend?.querySelector('.u-label');
        if (label) label.textContent = show ? o.label : `${o.label} (not in this model)`;
      });
    }
  }

  /**
   * @param {Input} panel
   * @returns {Item}
   */
  buildPanel(panel) {
    const el = document.createElement('div');
    el.className = 'panel';
    el.id = `transmissibility-${panel.id}`;
    el.dataset.testid = `transmissibility-${panel.id}`;
    this.grid.appendChild(el);
    /** @type {(u: uPlot, v: number | null) => string} */
    const dbFmt = (u, v) => (v == null ? '—' : `${v.toFixed(1)} dB`);
    /** @type {uPlot.Series[]} */
    const series = [{ label: 'f (Hz)', value: (u, v) => (v == null ? '—' : formatValue(v)) }];
    const color = (/** @type {number} */ i) => SERIES_COLORS[i % SERIES_COLORS.length];
    this.outputs.forEach((o, i) => {
      const unit = this.meta.get(o.signal)?.unit ?? '1';
      series.push({ label: `${o.label} (${unit}/${panel.per_unit})`, stroke: color(i), width: 1.5, value: dbFmt, points: { show: false } });
    });
    if (this.withPinned) {
      // A keeps each output's colour, dashed, so that four pairs stay tellable apart.
      this.outputs.forEach((o, i) => {
        series.push({ label: `A ${o.label}`, stroke: color(i), dash: PINNED_DASH, width: 1, alpha: 0.8, value: dbFmt, points: { show: false } });
      });
    }
    const opts = this.frequencyPlotOptions(el, {
      title: `${panel.title} — linearised model`,
      height: PLOT_HEIGHT,
      series,
      yScale: { auto: true },
      yAxis: { label: `dB re 1 (output unit)/${panel.per_unit} of input`, labelSize: 16, size: 52, values: (u, splits) => splits.map((v) => (v == null ? null : String(Math.round(v)))) },
    });
    const plot = new uPlot(opts, [[], ...series.slice(1).map(() => [])], el);
    return { panel, el, plot };
  }

  /**
   * @param {PreparedTransmissibility | null} current prepared transmissibility of the current run
   * @param {PreparedTransmissibility | null} pinned the same for the pinned run
   */
  update(current, pinned) {
    if (!current) return;
    const n = current.x.length;
    const empty = () => /** @type {null[]} */ (new Array(n).fill(null));
    for (const { panel, plot } of this.items) {
      /** @type {[number[], ...(number | null)[][]]} */
      const data = [current.x, ...this.outputs.map((o) => current.cols[panel.id]?.[o.signal] ?? empty())];
      if (this.withPinned) {
        // Both runs use the same fixed frequency axis, so A's values line up point for point.
        const same = pinned && pinned.x.length === n && pinned.x[0] === current.x[0] && pinned.x[n - 1] === current.x[n - 1];
        for (const o of this.outputs) data.push(same ? (pinned.cols[panel.id]?.[o.signal] ?? empty()) : empty());
      }
      plot.setData(data);
    }
  }

  /** @returns {import('./state.js').PlotDescription[]} */
  describe() {
    return this.items.map(({ panel, plot }) => ({
      id: `transmissibility-${panel.id}`,
      absent: false,
      shown: plot.series.slice(1).map((s) => s.show !== false),
      kind: 'transmissibility',
      title: panel.title,
      series: plot.series.map((s) => String(s.label ?? '')),
      lengths: plot.data.map((d) => d.length),
      finite: plot.data.slice(1).map(countFinite),
    }));
  }

  plots() {
    return this.items.map((it) => it.plot);
  }
}


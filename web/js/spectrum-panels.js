// @ts-check
// Amplitude spectra on log–log axes, with the model's natural frequencies marked. A plot's data
// are in its signal's display unit (units.js): the amplitude spectrum of a signal shown in mm
// is in mm, as its axis, tooltips and exports say.

import uPlot from '../vendor/uPlot.esm.js';
import { formatValue, seriesLabel, rmsFrom, describeRms } from './format.js';
import { displayUnit, scaleColumn } from './units.js';
import { plotColors, drawnCurves, PINNED_DASH } from './palette.js';
import { FrequencyPanels, emptyData } from './frequency-panels.js';
import { logAxisRange } from './model-panels.js';
import { roundAxis } from './plot-ticks.js';

/** @typedef {import('./protocol.js').PanelGroup} PanelGroup */
/** @typedef {import('./protocol.js').SignalInfo} SignalInfo */
/** @typedef {{x: number[], cols: Record<string, (number | null)[]>}} PreparedSpectra */
/** @typedef {{panel: PanelGroup, el: HTMLElement, plot: uPlot}} Item */
/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */

const PLOT_HEIGHT = 215;

/**
 * Positive-frequency part of a result's spectra, zero amplitudes as gaps (log axes).
 * @param {import('./protocol.js').Spectra | undefined} spectra
 * @returns {PreparedSpectra | null}
 */
export function prepareSpectra(spectra) {
  if (!spectra || !Array.isArray(spectra.frequency_hz)) return null;
  const f = spectra.frequency_hz;
  let first = 0;
  while (first < f.length && !(f[first] > 0)) first++;
  const x = f.slice(first);
  /** @type {Record<string, (number | null)[]>} */
  const cols = {};
  for (const [name, values] of Object.entries(spectra.signals ?? {})) {
    cols[name] = values.slice(first).map((v) => (v > 0 && Number.isFinite(v) ? v : null));
  }
  return { x, cols };
}

/**
 * The spectra; a panel the shown run's model has not (`hello.panels.models[model].spectra`) is
 * hidden with a note and drawn empty.
 * @extends {FrequencyPanels<Item>}
 */
export class SpectrumPanels extends FrequencyPanels {
  /**
   * @param {HTMLElement} grid
   * @param {SignalInfo[]} signals `hello.signals`
   * @param {PanelGroup[]} groups `hello.panels.spectra`: the panels in page order
   */
  constructor(grid, signals, groups) {
    super(grid, 'spectrum', PLOT_HEIGHT);
    this.meta = new Map(signals.map((s) => [s.name, s]));
    this.panels = groups
      .map((p) => ({ ...p, signals: p.signals.filter((s) => this.meta.has(s)) }))
      .filter((p) => p.signals.length > 0);
    this.build(false);
  }

  /** @override */
  buildItems() {
    return this.panels.map((p) => this.buildPanel(p));
  }

  /**
   * @param {PanelGroup} panel
   * @returns {Item}
   */
  buildPanel(panel) {
    const el = document.createElement('div');
    el.className = 'panel';
    el.id = `spectrum-${panel.id}`;
    el.dataset.testid = `spectrum-${panel.id}`;
    el.setAttribute('role', 'group');
    el.setAttribute('aria-label', `${panel.title} — amplitude spectrum`);
    this.grid.appendChild(el);
    const disp = displayUnit(panel.signals[0]);
    /** @type {(u: uPlot, v: number | null) => string} */
    const valueFmt = (u, v) => (v == null ? '—' : formatValue(v));
    const colors = plotColors(panel.signals.length);
    const drawn = drawnCurves(panel.signals.length, this.withPinned);
    const label = (/** @type {string} */ name, /** @type {string} */ run) => {
      const info = this.meta.get(name);
      return seriesLabel({ ...info, label: `${info?.label ?? name} amplitude` }, name, run);
    };
    /** @type {uPlot.Series[]} */
    const series = [{ label: 'f (Hz)', value: (u, v) => (v == null ? '—' : formatValue(v)) }];
    panel.signals.forEach((name, i) => {
      series.push({
        label: label(name, this.withPinned ? 'this run' : ''),
        stroke: colors.current[i],
        // 1 px: rasterised as a hairline at a device pixel ratio of 1 (see time-panels.js).
        width: 1,
        value: valueFmt,
        points: { show: false },
        show: drawn.current[i],
      });
    });
    if (this.withPinned) {
      panel.signals.forEach((name, i) => {
        series.push({
          label: label(name, 'run A'),
          stroke: colors.pinned,
          dash: PINNED_DASH,
          width: 1,
          value: valueFmt,
          points: { show: false },
          show: drawn.pinned[i],
        });
      });
    }
    const opts = this.frequencyPlotOptions(el, {
      title: `${panel.title} — amplitude spectrum`,
      height: PLOT_HEIGHT,
      series,
      // Whole decades around the data: uPlot's own log range cannot take zero, constant or
      // denormal data (a 2-DOF eccentricity spectrum of 1e-18 froze the page). A locked axis
      // keeps its range across runs.
      yScale: { distr: 3, log: 10, range: (u, min, max) => this.lockedY.get(panel.id) ?? logAxisRange(min, max) },
      yAxis: {
        label: `amplitude (${disp.unit})`,
        labelSize: 16,
        size: 62,
        ...roundAxis(false),
        // Spectra span many decades: grid lines at decades only keep the plot readable.
        grid: { filter: decadesOnly, stroke: 'rgba(0,0,0,0.09)', width: 1 },
        ticks: { filter: decadesOnly },
      },
    });
    const plot = new uPlot(opts, [[], ...series.slice(1).map(() => [])], el);
    plot.ctx.canvas.setAttribute('role', 'img');
    plot.ctx.canvas.setAttribute('aria-label', `${panel.title} — amplitude spectrum: no run yet.`);
    return { panel, el, plot };
  }

  /**
   * @param {PreparedSpectra | null} current prepared spectra of the current run
   * @param {PreparedSpectra | null} pinned prepared spectra of the pinned run
   * @param {{current?: RunBuffer | null, pinned?: RunBuffer | null}} [runs] the runs themselves,
   *   for the RMS in each plot's text alternative
   * @param {boolean} [onlyInView] redraw only the plots on screen (during a gesture)
   */
  update(current, pinned, runs = {}, onlyInView = false) {
    if (!current) return;
    const empty = () => /** @type {null[]} */ (new Array(current.x.length).fill(null));
    for (const item of this.items) {
      const { panel, plot, el } = item;
      if (!this.drawsNow(el, onlyInView)) continue;
      if (this.absent(item)) {
        plot.setData(emptyData(plot));
        plot.ctx.canvas.setAttribute('aria-label', `${panel.title} — amplitude spectrum: not in this model.`);
        continue;
      }
      /** @type {[number[], ...(number | null)[][]]} */
      const data = [current.x];
      /** @param {string} name @param {(number | null)[]} col SI amplitudes */
      const shown = (name, col) => /** @type {(number | null)[]} */ (scaleColumn(col, displayUnit(name).factor));
      for (const name of panel.signals) data.push(shown(name, current.cols[name] ?? empty()));
      if (this.withPinned) {
        for (const name of panel.signals) data.push(shown(name, pinned ? alignSpectrum(pinned, name, current.x) : empty()));
      }
      plot.setData(data);
      plot.ctx.canvas.setAttribute('aria-label', this.summary(panel, current, pinned, runs));
    }
  }

  /**
   * What a spectrum plot shows, in words: the signal, the time-domain RMS of the part the
   * spectrum is computed over, the highest peak.
   * @param {PanelGroup} panel
   * @param {PreparedSpectra} current
   * @param {PreparedSpectra | null} pinned
   * @param {{current?: RunBuffer | null, pinned?: RunBuffer | null}} runs
   */
  summary(panel, current, pinned, runs) {
    const name = panel.signals[0];
    const disp = displayUnit(name);
    const unit = disp.unit && disp.unit !== '–' ? ` ${disp.unit}` : '';
    const rmsOf = (/** @type {RunBuffer | null | undefined} */ run) => {
      if (!run) return 'RMS not available';
      const t = run.spec?.transient_s;
      const from = typeof t === 'number' && t > 0 ? Math.round(t * run.sampleRateHz) : 0;
      return describeRms(rmsFrom(run.column(name), from), disp);
    };
    const peak = (/** @type {PreparedSpectra} */ s) => {
      const y = s.cols[name] ?? [];
      let k = -1;
      for (let i = 0; i < y.length; i++) if (y[i] != null && (k < 0 || /** @type {number} */ (y[i]) > /** @type {number} */ (y[k]))) k = i;
      return k < 0 ? 'no peak' : `highest peak ${formatValue(/** @type {number} */ (y[k]) * disp.factor)}${unit} at ${formatValue(s.x[k])} Hz`;
    };
    const span = current.x.length ? `, ${formatValue(current.x[0])} to ${formatValue(current.x[current.x.length - 1])} Hz` : '';
    let text = `${panel.title} — amplitude spectrum after the start-up transient${span}. This run: ${rmsOf(runs.current)} in time, ${peak(current)}.`;
    if (this.withPinned && pinned) text += ` Run A: ${rmsOf(runs.pinned)}, ${peak(pinned)}.`;
    return text;
  }

}

/**
 * @param {uPlot} u
 * @param {number[]} splits
 * @returns {(number | null)[]}
 */
function decadesOnly(u, splits) {
  return splits.map((v) => (v > 0 && Math.abs(Math.log10(v) - Math.round(Math.log10(v))) < 1e-9 ? v : null));
}

/**
 * The pinned spectrum on the current frequency grid (linear interpolation when grids differ).
 * @param {PreparedSpectra} pinned
 * @param {string} name
 * @param {number[]} x
 * @returns {(number | null)[]}
 */
function alignSpectrum(pinned, name, x) {
  const y = pinned.cols[name];
  if (!y) return new Array(x.length).fill(null);
  const px = pinned.x;
  if (px.length === x.length && px[0] === x[0] && px[px.length - 1] === x[x.length - 1]) return y;
  /** @type {(number | null)[]} */
  const out = new Array(x.length).fill(null);
  let j = 0;
  for (let i = 0; i < x.length; i++) {
    while (j + 1 < px.length && px[j + 1] < x[i]) j++;
    if (j + 1 >= px.length || x[i] < px[0]) continue;
    const a = y[j];
    const b = y[j + 1];
    if (a == null || b == null) continue;
    const f = (x[i] - px[j]) / (px[j + 1] - px[j]);
    out[i] = a * (1 - f) + b * f;
  }
  return out;
}

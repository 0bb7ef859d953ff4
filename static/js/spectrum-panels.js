// Amplitude spectra on log–log axes, with the model's natural frequencies marked.

import uPlot from '../vendor/uPlot.esm.js';
import { displayUnit, formatValue, formatLogTick } from './format.js';
import { SERIES_COLORS, PINNED_COLOR, PINNED_DASH } from './palette.js';
import { followGridWidth } from './panel-size.js';
import { ModeMarkedPanels } from './mode-markers.js';

export const SPECTRUM_PANELS = [
  { signal: 'sprung_accel_mps2', title: 'Body acceleration' },
  { signal: 'suspension_deflection_m', title: 'Suspension deflection' },
  { signal: 'tire_dynamic_load_n', title: 'Tyre dynamic load' },
  { signal: 'eccentricity_m', title: 'Eccentricity' },
  { signal: 'ump_fy_n', title: 'Vertical UMP' },
  { signal: 'driving_force_n', title: 'Driving force' },
  { signal: 'load_torque_nm', title: 'Load torque' },
  { signal: 'current_a_a', title: 'Phase-a current' },
];

const PLOT_HEIGHT = 215;

/** Positive-frequency part of a result's spectra, zero amplitudes as gaps (log axes). */
export function prepareSpectra(spectra) {
  if (!spectra || !Array.isArray(spectra.frequency_hz)) return null;
  const f = spectra.frequency_hz;
  let first = 0;
  while (first < f.length && !(f[first] > 0)) first++;
  const x = f.slice(first);
  const cols = {};
  for (const [name, values] of Object.entries(spectra.signals ?? {})) {
    cols[name] = values.slice(first).map((v) => (v > 0 && Number.isFinite(v) ? v : null));
  }
  return { x, cols };
}

export class SpectrumPanels extends ModeMarkedPanels {
  constructor(grid, signals) {
    super(grid);
    this.meta = new Map(signals.map((s) => [s.name, s]));
    this.panels = SPECTRUM_PANELS.filter((p) => this.meta.has(p.signal));
    this.withPinned = false;
    this.resize = followGridWidth(grid, () => this.items, PLOT_HEIGHT);
    this.build(false);
  }

  build(withPinned) {
    this.withPinned = withPinned;
    this.markersKey = null;
    for (const it of this.items) it.plot.destroy();
    this.grid.replaceChildren();
    this.items = this.panels.map((p) => this.buildPanel(p));
    this.resize();
  }

  buildPanel(panel) {
    const el = document.createElement('div');
    el.className = 'panel';
    el.id = `spectrum-${panel.signal}`;
    el.dataset.testid = `spectrum-${panel.signal}`;
    this.grid.appendChild(el);
    const disp = displayUnit(this.meta.get(panel.signal).unit);
    const valueFmt = (u, v) => (v == null ? '—' : formatValue(v * disp.factor));
    const series = [
      { label: 'f (Hz)', value: (u, v) => (v == null ? '—' : formatValue(v)) },
      // 1 px: rasterised as a hairline at a device pixel ratio of 1 (see time-panels.js).
      { label: this.withPinned ? 'this run' : 'amplitude', stroke: SERIES_COLORS[0], width: 1, value: valueFmt, points: { show: false } },
    ];
    if (this.withPinned) {
      series.push({ label: 'A', stroke: PINNED_COLOR, dash: PINNED_DASH, width: 1, value: valueFmt, points: { show: false } });
    }
    const opts = this.frequencyPlotOptions(el, {
      title: `${panel.title} — amplitude spectrum`,
      height: PLOT_HEIGHT,
      series,
      yScale: { distr: 3, log: 10 },
      yAxis: {
        label: `amplitude (${disp.unit})`,
        labelSize: 16,
        size: 62,
        values: (u, splits) => splits.map(logTick(disp.factor)),
        // Spectra span many decades: grid lines at decades only keep the plot readable.
        grid: { filter: decadesOnly, stroke: 'rgba(0,0,0,0.09)', width: 1 },
        ticks: { filter: decadesOnly },
      },
    });
    const plot = new uPlot(opts, [[], ...series.slice(1).map(() => [])], el);
    return { panel, el, plot };
  }

  /**
   * @param {{x:number[], cols:Object}|null} current prepared spectra of the current run
   * @param {{x:number[], cols:Object}|null} pinned prepared spectra of the pinned run
   */
  update(current, pinned) {
    if (!current) return;
    for (const { panel, plot } of this.items) {
      const y = current.cols[panel.signal] ?? new Array(current.x.length).fill(null);
      const data = [current.x, y];
      if (this.withPinned) data.push(pinned ? alignSpectrum(pinned, panel.signal, current.x) : new Array(current.x.length).fill(null));
      plot.setData(data);
    }
  }

  describe() {
    return this.items.map(({ panel, plot }) => ({
      id: panel.signal,
      kind: 'spectrum',
      series: plot.series.map((s) => s.label),
      lengths: plot.data.map((d) => d.length),
      finite: plot.data.slice(1).map((d) => d.filter((v) => v != null && Number.isFinite(v)).length),
    }));
  }

  plots() {
    return this.items.map((it) => it.plot);
  }
}

function decadesOnly(u, splits) {
  return splits.map((v) => (v > 0 && Math.abs(Math.log10(v) - Math.round(Math.log10(v))) < 1e-9 ? v : null));
}

function logTick(factor) {
  return (v) => (v == null ? null : formatLogTick(v * factor));
}

/** The pinned spectrum on the current frequency grid (linear interpolation when grids differ). */
function alignSpectrum(pinned, name, x) {
  const y = pinned.cols[name];
  if (!y) return new Array(x.length).fill(null);
  const px = pinned.x;
  if (px.length === x.length && px[0] === x[0] && px[px.length - 1] === x[x.length - 1]) return y;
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

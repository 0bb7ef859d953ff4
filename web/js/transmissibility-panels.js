// Transmissibility of the linearised model (frequency response magnitude in dB) from the road
// and from the UMP pair to the four vertical outputs, with the natural frequencies marked.

import uPlot from '../vendor/uPlot.esm.js';
import { formatValue } from './format.js';
import { SERIES_COLORS, PINNED_DASH } from './palette.js';
import { followGridWidth } from './panel-size.js';
import { ModeMarkedPanels } from './mode-markers.js';

/** Outputs drawn in each panel: result key, short name and the output's own unit. */
export const TRANSMISSIBILITY_OUTPUTS = [
  { signal: 'suspension_deflection_m', name: 'deflection', unit: 'm' },
  { signal: 'tire_dynamic_load_n', name: 'tyre load', unit: 'N' },
  { signal: 'sprung_accel_mps2', name: 'body accel.', unit: 'm/s²' },
  { signal: 'eccentricity_m', name: 'eccentricity', unit: 'm' },
];

export const TRANSMISSIBILITY_PANELS = [
  { input: 'road', title: 'Road → outputs', per: 'm', yLabel: 'dB re 1 (output unit)/m of road' },
  { input: 'ump', title: 'UMP pair → outputs', per: 'N', yLabel: 'dB re 1 (output unit)/N of UMP' },
];

const PLOT_HEIGHT = 260;

/** A result's transmissibility as plot columns; −∞ dB (an identically zero response) as gaps. */
export function prepareTransmissibility(t) {
  if (!t || !Array.isArray(t.frequency_hz)) return null;
  const clean = (values) => (values ?? []).map((v) => (typeof v === 'number' && Number.isFinite(v) ? v : null));
  const cols = {};
  for (const p of TRANSMISSIBILITY_PANELS) {
    cols[p.input] = Object.fromEntries(TRANSMISSIBILITY_OUTPUTS.map((o) => [o.signal, clean(t[p.input]?.[o.signal])]));
  }
  return { x: t.frequency_hz, cols };
}

export class TransmissibilityPanels extends ModeMarkedPanels {
  constructor(grid) {
    super(grid);
    this.withPinned = false;
    this.resize = followGridWidth(grid, () => this.items, PLOT_HEIGHT);
    this.build(false);
  }

  build(withPinned) {
    this.withPinned = withPinned;
    this.markersKey = null;
    for (const it of this.items) it.plot.destroy();
    this.grid.replaceChildren();
    this.items = TRANSMISSIBILITY_PANELS.map((p) => this.buildPanel(p));
    this.resize();
  }

  buildPanel(panel) {
    const el = document.createElement('div');
    el.className = 'panel';
    el.id = `transmissibility-${panel.input}`;
    el.dataset.testid = `transmissibility-${panel.input}`;
    this.grid.appendChild(el);
    const dbFmt = (u, v) => (v == null ? '—' : `${v.toFixed(1)} dB`);
    const series = [{ label: 'f (Hz)', value: (u, v) => (v == null ? '—' : formatValue(v)) }];
    TRANSMISSIBILITY_OUTPUTS.forEach((o, i) => {
      series.push({ label: `${o.name} (${o.unit}/${panel.per})`, stroke: SERIES_COLORS[i], width: 1.5, value: dbFmt, points: { show: false } });
    });
    if (this.withPinned) {
      // A keeps each output's colour, dashed, so that four pairs stay tellable apart.
      TRANSMISSIBILITY_OUTPUTS.forEach((o, i) => {
        series.push({ label: `A ${o.name}`, stroke: SERIES_COLORS[i], dash: PINNED_DASH, width: 1, alpha: 0.8, value: dbFmt, points: { show: false } });
      });
    }
    const opts = this.frequencyPlotOptions(el, {
      title: `${panel.title} — linearised model`,
      height: PLOT_HEIGHT,
      series,
      yScale: { auto: true },
      yAxis: { label: panel.yLabel, labelSize: 16, size: 52, values: (u, splits) => splits.map((v) => (v == null ? null : String(Math.round(v)))) },
    });
    const plot = new uPlot(opts, [[], ...series.slice(1).map(() => [])], el);
    return { panel, el, plot };
  }

  /**
   * @param {{x:number[], cols:Object}|null} current prepared transmissibility of the current run
   * @param {{x:number[], cols:Object}|null} pinned the same for the pinned run
   */
  update(current, pinned) {
    if (!current) return;
    const n = current.x.length;
    const empty = () => new Array(n).fill(null);
    for (const { panel, plot } of this.items) {
      const data = [current.x, ...TRANSMISSIBILITY_OUTPUTS.map((o) => current.cols[panel.input]?.[o.signal] ?? empty())];
      if (this.withPinned) {
        // Both runs use the same fixed frequency axis, so A's values line up point for point.
        const same = pinned && pinned.x.length === n && pinned.x[0] === current.x[0] && pinned.x[n - 1] === current.x[n - 1];
        for (const o of TRANSMISSIBILITY_OUTPUTS) data.push(same ? pinned.cols[panel.input]?.[o.signal] ?? empty() : empty());
      }
      plot.setData(data);
    }
  }

  describe() {
    return this.items.map(({ panel, plot }) => ({
      id: `transmissibility-${panel.input}`,
      kind: 'transmissibility',
      series: plot.series.map((s) => s.label),
      lengths: plot.data.map((d) => d.length),
      finite: plot.data.slice(1).map((d) => d.filter((v) => v != null && Number.isFinite(v)).length),
    }));
  }

  plots() {
    return this.items.map((it) => it.plot);
  }
}


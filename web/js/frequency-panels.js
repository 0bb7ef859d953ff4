// @ts-check
// The panel groups on a log frequency axis (spectra, transmissibility) over the shared panel
// group base: the current and pinned runs' natural frequencies as markers (redrawn only when
// they change), the plot options such a panel starts from, the group dimmed while a new run
// computes, and emptied when it shows another model's run.

import { modeMarkersPlugin, modeFrequency, modeLabelsOf, LABEL_STRIP_PX } from './mode-markers.js';
import { PanelGroupBase } from './panel-group-base.js';
import { roundAxis } from './plot-ticks.js';

/** @typedef {import('../vendor/uPlot.esm.js')} uPlot */
/** @typedef {import('./protocol.js').Mode} Mode */
/** @typedef {import('./panel-group-base.js').PanelItem} PanelItem */

/**
 * x range of a log frequency axis: the data's own span. uPlot would round a log range out to whole
 * decades, which stretches a spectrum ending at 500 Hz (or a response ending at 200 Hz) to 1 kHz.
 * @param {uPlot} u
 * @param {number} min
 * @param {number} max
 * @returns {uPlot.Range.MinMax}
 */
export function dataRange(u, min, max) {
  return min > 0 && max > min ? [min, max] : [0.1, 1000];
}

/**
 * @template {PanelItem} Item
 * @extends {PanelGroupBase<Item>}
 */
export class FrequencyPanels extends PanelGroupBase {
  /**
   * @param {HTMLElement} grid
   * @param {'spectrum' | 'transmissibility'} kind
   * @param {number} plotHeight
   */
  constructor(grid, kind, plotHeight) {
    super(grid, kind, plotHeight);
    /** @type {Mode[]} */
    this.modes = [];
    /** @type {Mode[]} */
    this.pinnedModes = [];
    /** @type {string | null} */
    this.markersKey = null;
  }

  /**
   * @override
   * @param {boolean} withPinned
   */
  build(withPinned) {
    this.markersKey = null;
    super.build(withPinned);
  }

  /** Empties every plot: what they showed belongs to another model than the run now shown. */
  clear() {
    for (const { plot } of this.items) plot.setData(emptyData(plot));
  }

  /** The uPlot plugin that draws this group's markers. */
  markersPlugin() {
    return modeMarkersPlugin(() => ({ modes: this.modes, pinnedModes: this.withPinned ? this.pinnedModes : [] }));
  }

  /**
   * uPlot options of a panel on a log frequency axis with the mode markers; each group brings
   * its own title, height, series and y scale and axis.
   * @param {HTMLElement} el
   * @param {{title: string, height: number, series: uPlot.Series[], yScale: uPlot.Scale, yAxis: uPlot.Axis}} parts
   * @returns {uPlot.Options}
   */
  frequencyPlotOptions(el, { title, height, series, yScale, yAxis }) {
    return {
      title,
      width: Math.max(200, el.clientWidth || 300),
      height,
      pxAlign: false,
      padding: [LABEL_STRIP_PX + 4, 20, 0, 0],
      cursor: { drag: { x: true, y: false, setScale: true } },
      scales: { x: { time: false, distr: 3, log: 10, range: dataRange }, y: yScale },
      axes: [
        { label: 'frequency (Hz)', labelSize: 16, size: 34, ...roundAxis(true) },
        yAxis,
      ],
      legend: { live: true },
      series,
      plugins: [this.markersPlugin()],
    };
  }

  /**
   * @param {Mode[] | null | undefined} modes
   * @param {Mode[] | null | undefined} pinnedModes
   */
  setModes(modes, pinnedModes) {
    const key = JSON.stringify([markerKey(modes), markerKey(pinnedModes)]);
    this.modes = modes ?? [];
    this.pinnedModes = pinnedModes ?? [];
    // Runs sent while dragging usually keep the natural frequencies: skip redrawing then.
    if (key === this.markersKey) return;
    this.markersKey = key;
    for (const { plot } of this.items) plot.redraw(false, false);
  }

  /**
   * Marks the shown curves as belonging to an earlier run while a new one computes.
   * @param {boolean} stale
   */
  setStale(stale) {
    this.grid.classList.toggle('stale', stale);
  }

  /**
   * @override
   * @param {Item} item
   * @returns {import('./state.js').PlotDescription}
   */
  describeItem(item) {
    const { plot } = item;
    return { ...super.describeItem(item), modeLabels: modeLabelsOf(plot).placed, modeLabelsLeftOut: modeLabelsOf(plot).leftOut };
  }
}

/**
 * Data of no points for every series of `plot`.
 * @param {uPlot} plot
 * @returns {uPlot.AlignedData}
 */
export function emptyData(plot) {
  return /** @type {uPlot.AlignedData} */ (/** @type {unknown} */ (plot.series.map(() => [])));
}

/** @param {Mode[] | null | undefined} modes */
function markerKey(modes) {
  return (modes ?? []).map((m) => [m.name, modeFrequency(m)]);
}

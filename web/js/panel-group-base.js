// @ts-check
// The base of the page's three panel groups (time histories, spectra, transmissibility): a grid
// of uPlot panels, rebuilt with or without a pinned run A; the panels the shown run's model
// has (the others hidden with a note); y-axes that can be locked; which panels are on screen
// (during a gesture only those are redrawn, the others are `behind` until they are); and what
// the test hook reads of each plot. Each group brings its own panels (`buildItems`) and data.

import { PanelPresence, markAbsent } from './model-panels.js';
import { InView } from './in-view.js';
import { followGridWidth } from './panel-size.js';

/** @typedef {import('../vendor/uPlot.esm.js')} uPlot */
/** @typedef {import('./state.js').PlotDescription} PlotDescription */

/**
 * One panel of a group: what it shows (`panel`, named by the server), its element, its plot.
 * @typedef {{panel: {id: string, title: string}, el: HTMLElement, plot: uPlot}} PanelItem
 */

/**
 * @template {PanelItem} Item
 */
export class PanelGroupBase {
  /**
   * @param {HTMLElement} grid the container of the panels
   * @param {PlotDescription['kind']} kind what the test hook calls the group's plots
   * @param {number} plotHeight each plot's height (px); the widths follow the grid
   */
  constructor(grid, kind, plotHeight) {
    this.grid = grid;
    this.kind = kind;
    /** @type {Item[]} */
    this.items = [];
    /** Whether the panels draw a pinned run A too. */
    this.withPinned = false;
    /** Which panels the shown run's model has. */
    this.presence = new PanelPresence();
    /** @type {Map<string, [number, number]>} locked y ranges per panel id; empty when the axes are free */
    this.lockedY = new Map();
    this.yLocked = false;
    /** Which panels are on screen; `behind` holds those left out of the last update. */
    this.inView = new InView();
    /** @type {Set<Element>} */
    this.behind = new Set();
    this.resize = followGridWidth(grid, () => this.items, plotHeight);
  }

  /**
   * The group's panels, built into the (emptied) grid with `this.withPinned` as it is now.
   * @abstract
   * @returns {Item[]}
   */
  buildItems() {
    throw new Error('a panel group builds its own panels');
  }

  /** @param {boolean} withPinned whether the panels draw a pinned run A too */
  build(withPinned) {
    this.withPinned = withPinned;
    const old = this.items;
    for (const it of old) {
      this.inView.forget(it.el);
      it.plot.destroy();
    }
    this.behind.clear();
    this.grid.replaceChildren();
    this.items = this.buildItems();
    for (const it of this.items) this.inView.watch(it.el);
    this.markAbsentPanels();
    this.resize();
  }

  /**
   * Which panels the shown run's model has; the others are hidden with a note.
   * @param {string[] | null} present ids from `hello.panels.models[model]`, null: all
   * @param {string} because why the others are not in this model
   */
  setPresent(present, because) {
    this.presence.set(present, because);
    this.markAbsentPanels();
  }

  /**
   * Whether a panel is not in the shown run's model (by its panel id; a group whose presence
   * goes by another id says so).
   * @param {Item} item
   */
  absent(item) {
    return !this.presence.has(item.panel.id);
  }

  /** Hides the panels the shown run's model has not, each with a note; shows the others. */
  markAbsentPanels() {
    for (const it of this.items) {
      markAbsent(it.el, this.absent(it), `${it.panel.title}: not in this model (${this.presence.because})`);
    }
  }

  /**
   * Whether an update should draw this plot now: always, or with `onlyInView` (a gesture) only
   * when it is on screen; a plot left out is `behind` until it is drawn.
   * @param {HTMLElement} el
   * @param {boolean} onlyInView
   */
  drawsNow(el, onlyInView) {
    if (onlyInView && !this.inView.has(el)) {
      this.behind.add(el);
      return false;
    }
    this.behind.delete(el);
    return true;
  }

  /** Whether a plot left out of the last update is on screen now. */
  behindInView() {
    for (const el of this.behind) if (this.inView.has(el)) return true;
    return false;
  }

  /** Whether any plot was left out of the last update. */
  anyBehind() {
    return this.behind.size > 0;
  }

  /**
   * Makes a plot's y-axis follow the lock: a locked axis keeps its range across runs; a free
   * one ranges on the data as uPlot does.
   * @param {string} id the panel's id
   * @param {uPlot} plot
   */
  lockable(id, plot) {
    const auto = plot.scales.y.range;
    if (typeof auto === 'function') plot.scales.y.range = (u, min, max, key) => this.lockedY.get(id) ?? auto(u, min, max, key);
  }

  /**
   * Locks every plot's y-axis at its current range (true), or frees them (false).
   * @param {boolean} locked
   */
  setYLock(locked) {
    this.yLocked = locked;
    this.lockedY.clear();
    for (const it of this.items) {
      const { min, max } = it.plot.scales.y;
      if (locked && typeof min === 'number' && typeof max === 'number' && max > min) this.lockedY.set(it.panel.id, [min, max]);
      // Re-range now: a freed axis fits the data again.
      if (!locked && it.plot.data[0].length > 0) it.plot.setData(it.plot.data);
    }
  }

  /**
   * What the test hook reads of one plot; a group adds what it has more.
   * @param {Item} item
   * @returns {PlotDescription}
   */
  describeItem(item) {
    const { panel, plot } = item;
    return {
      id: panel.id,
      absent: this.absent(item),
      shown: plot.series.slice(1).map((s) => s.show !== false),
      kind: this.kind,
      title: panel.title,
      series: plot.series.map((s) => String(s.label ?? '')),
      lengths: plot.data.map((d) => d.length),
      finite: plot.data.slice(1).map(countFinite),
      aria: plot.ctx.canvas.getAttribute('aria-label') ?? '',
      colors: plot.series.slice(1).map((s, i) => String(typeof s.stroke === 'function' ? s.stroke(plot, i + 1) : (s.stroke ?? ''))),
      yRange: [plot.scales.y.min ?? NaN, plot.scales.y.max ?? NaN],
    };
  }

  /**
   * Each plot as the test hook reads it (data lengths per series, labels, colours, ranges).
   * @returns {PlotDescription[]}
   */
  describe() {
    return this.items.map((it) => this.describeItem(it));
  }

  plots() {
    return this.items.map((it) => it.plot);
  }
}

/**
 * How many values of a plot series are finite numbers (gaps and NaN left out).
 * @param {ArrayLike<number | null | undefined>} d
 */
export function countFinite(d) {
  let c = 0;
  for (let i = 0; i < d.length; i++) if (d[i] != null && Number.isFinite(d[i])) c++;
  return c;
}

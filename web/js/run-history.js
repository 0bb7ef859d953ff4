// @ts-check
// The runs of this browser tab: the last committed runs (a slider's drag counts once, at its
// end), newest first, each named by what differs from the defaults; the same settings run again
// move to the top instead of appearing twice. Pure: the panel (history-panel.js) draws them.

/** How many runs the history keeps. */
export const HISTORY_SIZE = 8;

/**
 * @template R
 * @typedef {{key: string, name: string, run: R}} HistoryEntry
 */

/**
 * A run's name: its share pairs without the version, as "name = value" joined by ", ", or
 * "defaults".
 * @param {string} query the run's share query (`v=2&damping_ns_per_m=3600`)
 */
export function runName(query) {
  const pairs = [...new URLSearchParams(query)].filter(([k]) => k !== 'v');
  return pairs.length ? pairs.map(([k, v]) => `${k} = ${v}`).join(', ') : 'defaults';
}

/** @template R */
export class RunHistory {
  /** @param {number} [size] */
  constructor(size = HISTORY_SIZE) {
    this.size = size;
    /** @type {HistoryEntry<R>[]} */
    this.entries = [];
  }

  /**
   * Adds a run (or moves the entry of the same settings to the top, with this run).
   * @param {string} query the run's share query: its key and its name
   * @param {R} run
   */
  add(query, run) {
    this.entries = [{ key: query, name: runName(query), run }, ...this.entries.filter((e) => e.key !== query)].slice(0, this.size);
  }

  /** @param {string} key */
  get(key) {
    return this.entries.find((e) => e.key === key) ?? null;
  }
}

/**
 * The colours and dashes of overlaid runs: the page's three curve colours that stay ≥ 3:1 apart
 * (palette.js: black, darkened Okabe–Ito blue, Okabe–Ito orange), then the same with dashes, so
 * the legend and the line style tell every run apart.
 * @param {number} i the run's place in the overlay
 * @returns {{stroke: string, dash: number[] | undefined}}
 */
export function overlayStyle(i) {
  const colors = ['#000000', '#005f95', '#e69f00'];
  const dashes = [undefined, [6, 3], [2, 2]];
  return { stroke: colors[i % 3], dash: dashes[Math.floor(i / 3) % 3] };
}

// @ts-check
// The Campbell diagram: per signal (e, the vertical UMP, F_x, T_L) a spectrogram of frequency
// (0 to the figure's maximum) × speed, colour = the ASD in dB (mean over the seeds, top 60 dB of
// the panel coloured), with the rotor orders (1×, p×, 6p×, the slot order: solid) and the
// linearised model's natural frequencies (dashed) drawn over it. With several seeds a choice
// colours the spread instead: the largest or the smallest seed's ASD, or the width of the
// min–max band (largest over smallest, in dB).

import { FigureBase, studyDisplayUnit } from './figure-base.js';
import { Heatmap } from './heatmap.js';
import { spread } from './spread.js';
import { modeColor } from '../palette.js';

/** Colours of the order lines over the viridis map (dark enough on its light end, with a white halo). */
const ORDER_COLORS = ['#ffffff', '#e69f00', '#cc79a7', '#d55e00'];
/** The span of ASD coloured per panel (dB), as the command line's figure. */
const TOP_DB = 60;

/**
 * The 12× order is not among the plan's orders (1×, p×, 6p×, slot); the driving force and the
 * load torque show it in the runs (measured: 64, 91 and 118 Hz at 321, 457 and 593 rpm). It
 * is drawn on a panel when the data has it: at at least half of the speeds, the bin at 12
 * times the 1× frequency stands ORDER_SEEN_DB above the median of its column.
 */
const EXTRA_ORDER = 12;
const ORDER_SEEN_DB = 10;

/** What the colour can show, per bin, over the seeds that finished. */
const STATISTICS = /** @type {const} */ ([
  ['mean', 'mean of the seeds'],
  ['max', 'largest of the seeds'],
  ['min', 'smallest of the seeds'],
  ['band', 'band width: largest / smallest (dB)'],
]);
/** @typedef {typeof STATISTICS[number][0]} Statistic */

export class CampbellFigure extends FigureBase {
  /**
   * @param {HTMLElement} root
   * @param {any} plan
   * @param {any} context
   */
  constructor(root, plan, context) {
    super(root, plan, context);
    /** @type {number[]} */
    this.speeds = plan.speeds_rpm ?? plan.params?.speeds_rpm ?? [];
    /** @type {number[]} */
    const f = plan.frequency_hz ?? [];
    const maxHz = Number(plan.params?.figure_max_hz ?? 200);
    /** the bins drawn: 0 to the figure's maximum */
    this.bins = f.map((v, i) => [v, i]).filter(([v]) => v <= maxHz).map(([, i]) => i);
    this.freqs = this.bins.map((i) => f[i]);
    this.nSeeds = this.seeds().length;
    /** @type {{name: string, label: string, unit: string}[]} */
    this.signals = plan.signals ?? [];
    /** @type {Statistic} */
    this.statistic = 'mean';
    if (this.nSeeds > 1) {
      const label = document.createElement('label');
      label.className = 'hint';
      label.textContent = `Colour over the ${this.nSeeds} seeds: `;
      this.picker = document.createElement('select');
      this.picker.dataset.testid = 'campbell-statistic';
      for (const [value, text] of STATISTICS) this.picker.append(new Option(text, value));
      this.picker.addEventListener('change', () => this.setStatistic(/** @type {Statistic} */ (this.picker?.value ?? 'mean')));
      label.appendChild(this.picker);
      root.appendChild(label);
    }
    const host = document.createElement('div');
    host.className = 'study-grid';
    root.appendChild(host);
    this.maps = this.signals.map(
      (s) =>
        new Heatmap(host, {
          id: `campbell-${s.name}`,
          title: `${s.label}: ASD over speed`,
          xLabel: 'Motor speed (rpm)',
          yLabel: 'Frequency (Hz)',
          valueLabel: this.valueLabel(s, 'mean'),
          xs: this.speeds,
          ys: this.freqs,
          height: 280,
          topSpan: TOP_DB,
          valueUnit: 'dB',
          roundTicks: true,
        }),
    );
    this.parts.push(...this.maps);
    this.schedule();
  }

  /**
   * @param {{unit: string}} s the signal
   * @param {Statistic} statistic
   */
  valueLabel(s, statistic) {
    if (statistic === 'band') return `largest / smallest of ${this.nSeeds} seeds (dB)`;
    const of = this.nSeeds > 1 ? `, ${STATISTICS.find(([v]) => v === statistic)?.[1]}${statistic === 'mean' ? ` (${this.nSeeds})` : ''}` : '';
    return `ASD in dB re 1 ${studyDisplayUnit(s.unit).unit}${of}, top ${TOP_DB} dB`;
  }

  /** @param {Statistic} statistic */
  setStatistic(statistic) {
    this.statistic = statistic;
    if (this.picker) this.picker.value = statistic;
    this.signals.forEach((s, n) => this.maps[n].setValueLabel(this.valueLabel(s, statistic)));
    // Every column is drawn again, and the colour scale follows the new values.
    for (const m of this.maps) m.values = m.values.map((col) => col.map(() => null));
    this.draw();
  }

  /** The order and mode lines over speed. */
  lines() {
    /** @type {Map<string, {label: string, color: string, points: [number, number][], dashed: boolean}>} */
    const lines = new Map();
    /**
     * @param {any[][] | undefined} perSpeed
     * @param {(name: string, k: number) => string} color
     * @param {string} suffix
     * @param {boolean} dashed
     */
    const add = (perSpeed, color, suffix, dashed) => {
      (perSpeed ?? []).forEach((list, i) => {
        (list ?? []).forEach((o, k) => {
          if (typeof o?.frequency_hz !== 'number') return;
          const key = `${suffix}:${o.name}`;
          if (!lines.has(key)) lines.set(key, { label: `${o.name}${suffix}`, color: color(o.name, k), points: [], dashed });
          lines.get(key)?.points.push([this.speeds[i], o.frequency_hz]);
        });
      });
    };
    add(this.plan.rotor_orders_hz, (_, k) => ORDER_COLORS[k % ORDER_COLORS.length], '', false);
    add(this.plan.natural_frequencies_hz, (name) => modeColor(name), ' mode', true);
    return [...lines.values()];
  }

  /**
   * The line of order k over speed (Hz): k times the plan's 1× frequency.
   * @param {number} k
   * @returns {[number, number][]}
   */
  orderPoints(k) {
    /** @type {[number, number][]} */
    const pts = [];
    (this.plan.rotor_orders_hz ?? []).forEach((/** @type {any[]} */ list, /** @type {number} */ i) => {
      const one = (list ?? []).find((o) => o?.name === '1×');
      if (typeof one?.frequency_hz === 'number') pts.push([this.speeds[i], k * one.frequency_hz]);
    });
    return pts;
  }

  /**
   * Whether order k stands out of a map's columns (see EXTRA_ORDER), in the mean's colours.
   * @param {Heatmap} map
   * @param {number} k
   */
  orderSeen(map, k) {
    if (this.statistic !== 'mean') return false;
    let seen = 0;
    let columns = 0;
    this.orderPoints(k).forEach(([, f], i) => {
      const col = map.values[i] ?? [];
      const finite = /** @type {number[]} */ (col.filter((v) => typeof v === 'number' && Number.isFinite(v)));
      if (finite.length < 5 || f > this.freqs[this.freqs.length - 1]) return;
      columns++;
      const sorted = [...finite].sort((a, b) => a - b);
      const median = sorted[Math.floor(sorted.length / 2)];
      let bin = 0;
      this.freqs.forEach((v, b) => Math.abs(v - f) < Math.abs(this.freqs[bin] - f) && (bin = b));
      const near = [col[bin - 1], col[bin], col[bin + 1]].filter((v) => typeof v === 'number');
      if (near.length && Math.max(.../** @type {number[]} */ (near)) - median >= ORDER_SEEN_DB) seen++;
    });
    return columns >= 2 && seen >= columns / 2;
  }

  /** @override */
  draw() {
    const lines = this.lines();
    this.signals.forEach((s, n) => {
      const map = this.maps[n];
      // dB re 1 of the display unit (re 1 mm/√Hz: 60 dB above re 1 m/√Hz).
      const offset = 20 * Math.log10(studyDisplayUnit(s.unit).factor);
      this.speeds.forEach((_, i) => {
        /** @type {(number | null)[][]} */
        const seeds = [];
        for (let k = 0; k < this.nSeeds; k++) {
          const asd = this.cells.get(i * this.nSeeds + k)?.asd?.[n];
          if (Array.isArray(asd)) seeds.push(this.bins.map((b) => asd[b]));
        }
        if (seeds.length === 0) return;
        const sp = spread(seeds, this.bins.length);
        /** @param {number | null} v */
        const db = (v) => (v !== null && v > 0 ? 20 * Math.log10(v) + offset : null);
        /** @type {(number | null)[]} */
        let column;
        if (this.statistic === 'band') {
          column = sp.hi.map((hi, b) => {
            const h = db(hi);
            const l = db(sp.lo[b]);
            return h !== null && l !== null ? h - l : null;
          });
        } else column = (this.statistic === 'max' ? sp.hi : this.statistic === 'min' ? sp.lo : sp.mean).map(db);
        map.setColumn(i, column);
      });
      const extra = this.orderSeen(map, EXTRA_ORDER) ? [{ label: `${EXTRA_ORDER}× (in the runs)`, color: '#56b4e9', points: this.orderPoints(EXTRA_ORDER), dashed: false }] : [];
      const stopped = [...this.cells.entries()].filter(([, c]) => c.error).map(([index]) => ({ xi: Math.floor(index / this.nSeeds), yi: 0, text: '✕' }));
      map.setOverlay([...lines, ...extra], stopped);
      map.draw();
    });
  }

  /**
   * @override
   * @param {import('./y-axis-fix.js').YMode} mode
   * @param {[number, number] | null} [typed]
   */
  setYMode(mode, typed = null) {
    this.yFix.set(mode, typed);
    for (const m of this.maps) m.setFixedDomain(mode === 'lock' ? m.domain : mode === 'typed' ? typed : null);
    this.draw();
  }

  /** @override */
  table() {
    /** @type {unknown[][]} */
    const rows = [];
    const f = this.plan.frequency_hz ?? [];
    for (const c of this.ordered()) {
      if (c.error) {
        rows.push(['', '', c.speed_rpm, c.seed, '', '', c.error.kind]);
        continue;
      }
      this.signals.forEach((s, n) => {
        (c.asd?.[n] ?? []).forEach((/** @type {number} */ v, /** @type {number} */ k) => rows.push([s.name, s.unit, c.speed_rpm, c.seed, f[k], v, '']));
      });
    }
    return { columns: ['signal', 'unit', 'speed_rpm', 'seed', 'frequency_hz', 'asd', 'stopped'], rows };
  }

  /** @override */
  describe() {
    return { heatmaps: this.maps.map((m) => m.describe()), statistic: this.statistic };
  }
}

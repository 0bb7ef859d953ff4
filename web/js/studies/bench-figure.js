// @ts-check
// The bench validation (paper Figs. 9–10): the unsprung (rotor) acceleration ASD over the band
// (1–70 Hz) in dB, with its peaks (found by the server's prominence rule) labelled with their
// frequency and the linearised model's natural frequencies marked; and the phase current
// against time. With several seeds the ASD is the mean over the seeds with its min–max band,
// the peaks those of the first seed until the server's peaks of the mean come with `done`, the
// current the first seed's.

import { FigureBase, familyColors } from './figure-base.js';
import { StudyPlot } from './study-plot.js';
import { spread } from './spread.js';
import { modeColor } from '../palette.js';

/** @param {unknown} v amplitude → dB */
function db(v) {
  return typeof v === 'number' && v > 0 && Number.isFinite(v) ? 20 * Math.log10(v) : null;
}

export class BenchFigure extends FigureBase {
  /**
   * @param {HTMLElement} root
   * @param {any} plan
   * @param {any} context
   */
  constructor(root, plan, context) {
    super(root, plan, context);
    this.nSeeds = this.seeds().length;
    const many = this.nSeeds > 1;
    const [c0, c1] = familyColors(2);
    const host = document.createElement('div');
    host.className = 'study-grid';
    root.appendChild(host);
    /** @type {number[]} */
    this.band = Array.isArray(plan.band_hz) ? plan.band_hz : [1, 70];
    /** @type {import('./study-plot.js').CurveSpec[]} */
    const asdCurves = [{ label: `Rotor acceleration ASD${many ? `, mean of ${this.nSeeds} seeds` : ''} (dB re 1 m/s²/√Hz)`, color: c0 }];
    if (many) asdCurves.push({ label: 'max over seeds (dB)', color: c0, width: 0.4, legend: false }, { label: 'min over seeds (dB)', color: c0, width: 0.4, legend: false });
    this.asd = new StudyPlot(
      host,
      {
        id: 'bench-asd',
        title: `Unsprung acceleration ASD, ${this.band[0]}–${this.band[1]} Hz, dB re 1 m/s²/√Hz (Fig. 9)`,
        xLabel: 'Frequency (Hz)',
        yLabel: 'ASD (dB)',
        curves: asdCurves,
        bands: many ? [[1, 2]] : [],
        bandNote: many ? `Shaded: from the smallest to the largest of the ${this.nSeeds} seeds.` : undefined,
        height: 260,
        logX: true,
      },
      this.yFix,
    );
    this.current = new StudyPlot(
      host,
      { id: 'bench-current', title: 'Phase current, first 0.5 s of the index window (Fig. 10)', xLabel: 'Time (s)', yLabel: 'Phase current i_a (A)', curves: [{ label: `Phase current i_a (A)${many ? ', first seed' : ''}`, color: c1 }], height: 260 },
      this.yFix,
    );
    this.parts.push(this.asd, this.current);
    /** @type {number[]} the frequencies of the peaks labelled (Hz) */
    this.shownPeaks = [];
    this.schedule();
  }

  /** The first cell that has numbers (lowest seed index). */
  first() {
    for (let k = 0; k < this.nSeeds; k++) {
      const c = this.cells.get(k);
      if (c && Array.isArray(c.frequency_hz)) return c;
    }
    return null;
  }

  /** @override */
  draw() {
    const first = this.first();
    const x = first ? first.frequency_hz : [];
    /** @type {(number | null)[][]} */
    const seeds = [];
    for (let k = 0; k < this.nSeeds; k++) {
      const c = this.cells.get(k);
      if (c && Array.isArray(c.accel_asd_mps2_per_sqrt_hz)) seeds.push(c.accel_asd_mps2_per_sqrt_hz);
    }
    const s = spread(seeds, x.length);
    const ys = [s.mean.map(db)];
    if (this.nSeeds > 1) ys.push(s.hi.map(db), s.lo.map(db));
    /** @type {{x: number, value: number, prominence: number}[]} the server's peaks, value in dB */
    const peaks = this.nSeeds > 1 && Array.isArray(this.summary?.peaks_of_mean) ? this.summary.peaks_of_mean : (first?.peaks ?? []);
    this.shownPeaks = peaks.map((p) => p.x);
    const labels = peaks.map((p) => ({ x: p.x, y: p.value, text: `${p.x.toPrecision(3)} Hz` , color: '#1d2330' }));
    this.asd.setData(x, ys, `${seeds.length} of ${this.nSeeds} runs; peaks at ${peaks.map((p) => `${p.x.toPrecision(3)} Hz`).join(', ') || 'none yet'}.`);
    const modes = this.plan.modes ?? [];
    this.asd.setOverlay(
      {
        x: modes
          .filter((/** @type {any} */ m) => typeof m.natural_frequency_hz === 'number')
          .map((/** @type {any} */ m) => ({ value: m.natural_frequency_hz, label: `${m.name} ${m.natural_frequency_hz.toPrecision(3)} Hz`, color: modeColor(m.name) })),
      },
      labels,
    );
    const t = first?.time_s ?? [];
    const i = first?.current_a_a ?? [];
    this.current.setData(t, [i], first ? `${t.length} samples of the first seed's run.` : 'no run yet.');
  }

  /** @override */
  table() {
    /** @type {unknown[][]} */
    const rows = [];
    for (const c of this.ordered()) {
      if (c.error) {
        rows.push([c.seed, 'stopped', '', '', '', c.error.kind]);
        continue;
      }
      const peakAt = new Map((c.peaks ?? []).map((/** @type {any} */ p) => [p.x, p.prominence]));
      (c.frequency_hz ?? []).forEach((/** @type {number} */ f, /** @type {number} */ k) => rows.push([c.seed, 'asd', f, c.accel_asd_mps2_per_sqrt_hz?.[k] ?? null, peakAt.get(f) ?? '', '']));
      (c.time_s ?? []).forEach((/** @type {number} */ t, /** @type {number} */ k) => rows.push([c.seed, 'current', t, c.current_a_a?.[k] ?? null, '', '']));
    }
    return { columns: ['seed', 'series', 'x', 'value', 'peak_prominence_db', 'stopped'], rows };
  }

  /** @override */
  describe() {
    return { plots: [this.asd.describe(), this.current.describe()], peaks: this.shownPeaks };
  }
}

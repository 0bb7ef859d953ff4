// @ts-check
// Transmissibility (paper Figs. 15–16): per response, the magnitude in dB and the phase against
// frequency (log axis), one colour per damping: the linearised model's FRF (solid, from the
// plan) and the run's own estimate (dashed, H1 or the spectrum ratio, from each cell) overlaid,
// and the estimate's coherence; the natural frequencies of the linearised model marked. With
// several seeds the estimate is the mean over the seeds with its min–max band.

import uPlot from '../../vendor/uPlot.esm.js';
import { FigureBase, familyColors } from './figure-base.js';
import { StudyPlot } from './study-plot.js';
import { spread } from './spread.js';
import { modeColor } from '../palette.js';

/** @param {number | null | undefined} v magnitude → dB */
function db(v) {
  return typeof v === 'number' && v > 0 && Number.isFinite(v) ? 20 * Math.log10(v) : null;
}
/**
 * One response of a cell or of the linear FRF: `responses` is a list of `{name, …}` (or a map
 * by name).
 * @param {any} responses
 * @param {string} name
 * @returns {any}
 */
export function responseOf(responses, name) {
  if (Array.isArray(responses)) return responses.find((r) => r?.name === name) ?? null;
  return responses?.[name] ?? null;
}

/** @param {number | null | undefined} v rad → deg */
function deg(v) {
  return typeof v === 'number' && Number.isFinite(v) ? (v * 180) / Math.PI : null;
}

/** The coherence under which a run's phase is not drawn (its phase is noise there). */
export const PHASE_COHERENCE_MIN = 0.5;

/**
 * A phase in degrees unwrapped along frequency: each jump of more than 180° between two
 * neighbours is taken out by whole turns (a gap, null, restarts nothing: the next value is
 * unwrapped against the last one drawn).
 * @param {(number | null)[]} phase
 * @returns {(number | null)[]}
 */
export function unwrapDeg(phase) {
  /** @type {number | null} */
  let last = null;
  return phase.map((v) => {
    if (v === null) return null;
    const u = last === null ? v : v - 360 * Math.round((v - last) / 360);
    last = u;
    return u;
  });
}

/**
 * A run's phase where its coherence is at least PHASE_COHERENCE_MIN, unwrapped stretch by
 * stretch, each stretch moved by whole turns to lie nearest the linearised model's (unwrapped)
 * phase at its first frequency.
 * @param {number[]} f the run's frequencies
 * @param {(number | null)[]} phase deg
 * @param {(number | null)[]} coherence
 * @param {number[]} lf the model's frequencies
 * @param {(number | null)[]} lphase the model's unwrapped phase (deg)
 */
export function shownPhase(f, phase, coherence, lf, lphase) {
  /** @type {(number | null)[]} */
  const out = phase.map((v, i) => (v !== null && (coherence[i] ?? 0) >= PHASE_COHERENCE_MIN ? v : null));
  let i = 0;
  while (i < out.length) {
    if (out[i] === null) {
      i++;
      continue;
    }
    let j = i;
    while (j < out.length && out[j] !== null) j++;
    const stretch = unwrapDeg(out.slice(i, j));
    const ref = interpolate(lf, lphase, f[i]);
    const shift = ref === null ? 0 : 360 * Math.round((ref - /** @type {number} */ (stretch[0])) / 360);
    for (let k = i; k < j; k++) out[k] = /** @type {number} */ (stretch[k - i]) + shift;
    i = j;
  }
  return out;
}

/**
 * @param {number[]} xs increasing
 * @param {(number | null)[]} ys
 * @param {number} x
 */
function interpolate(xs, ys, x) {
  let k = 0;
  while (k < xs.length - 1 && xs[k + 1] < x) k++;
  const a = ys[k];
  const b = ys[Math.min(k + 1, xs.length - 1)];
  if (a === null || b === null) return a ?? b ?? null;
  const span = xs[Math.min(k + 1, xs.length - 1)] - xs[k];
  return span > 0 ? a + ((b - a) * (x - xs[k])) / span : a;
}

export class TransmissibilityFigure extends FigureBase {
  /**
   * @param {HTMLElement} root
   * @param {any} plan
   * @param {any} context
   */
  constructor(root, plan, context) {
    super(root, plan, context);
    /** @type {number[]} */
    this.dampings = (plan.linear ?? []).map((/** @type {any} */ l) => l.damping_ns_per_m);
    this.nSeeds = this.seeds().length;
    /** @type {{name: string, label: string, unit: string}[]} */
    this.responses = plan.responses ?? [];
    const input = String(plan.params?.input ?? 'road');
    const inputName = input === 'ump' ? 'UMP pair' : 'road elevation';
    this.estimator = String(plan.params?.estimator ?? 'h1') === 'h1' ? 'H1' : 'spectrum ratio';
    const colors = familyColors(this.dampings.length);
    const many = this.nSeeds > 1;
    /** @type {{mag: StudyPlot, phase: StudyPlot, coh: StudyPlot}[]} */
    this.plots = [];
    for (const r of this.responses) {
      const group = document.createElement('section');
      group.className = 'study-grid';
      group.dataset.testid = `transmissibility-${r.name}`;
      const h = document.createElement('h3');
      h.textContent = `Input ${inputName} → output ${r.label.toLowerCase()}`;
      root.append(h, group);
      /**
       * @param {'mag' | 'phase' | 'coh'} what
       * @returns {import('./study-plot.js').CurveSpec[]}
       */
      const curves = (what) => {
        /** @type {import('./study-plot.js').CurveSpec[]} */
        const out = [];
        this.dampings.forEach((c, i) => {
          if (what !== 'coh') out.push({ label: `linearised FRF, c = ${c} N·s/m`, color: colors[i] });
          out.push({ label: `run ${this.estimator}${many ? ` (mean of ${this.nSeeds} seeds)` : ''}, c = ${c} N·s/m`, color: colors[i], dash: [5, 3], width: 1.2 });
        });
        if (many && what !== 'phase') {
          this.dampings.forEach((c, i) => {
            out.push({ label: `run ${this.estimator}, c = ${c}: max over seeds`, color: colors[i], width: 0.4, legend: false });
            out.push({ label: `run ${this.estimator}, c = ${c}: min over seeds`, color: colors[i], width: 0.4, legend: false });
          });
        }
        return out;
      };
      /** @param {'mag' | 'phase' | 'coh'} what */
      const bands = (what) => {
        if (!many || what === 'phase') return [];
        const base = what === 'coh' ? this.dampings.length : 2 * this.dampings.length;
        return this.dampings.map((_, i) => /** @type {[number, number]} */ ([base + 2 * i, base + 2 * i + 1]));
      };
      // The server's unit says per what: "m per m of road".
      const unit = r.unit;
      const note = many ? `Shaded: from the smallest to the largest of the ${this.nSeeds} seeds' estimates.` : undefined;
      const io = `${inputName} → ${r.label.toLowerCase()}`;
      const mag = new StudyPlot(group, { id: `tr-${r.name}-mag`, title: `|H|, ${io}: dB re 1 ${unit}`, xLabel: 'Frequency (Hz)', yLabel: `|H| (dB re 1 ${unit})`.length <= 30 ? `|H| (dB re 1 ${unit})` : '|H| (dB)', curves: curves('mag'), bands: bands('mag'), bandNote: note, logX: true }, this.yFix);
      const phase = new StudyPlot(group, { id: `tr-${r.name}-phase`, title: `Phase, ${io}`, xLabel: 'Frequency (Hz)', yLabel: 'Phase (°)', curves: curves('phase'), logX: true, bandNote: `The model's phase unwrapped; the run's only where γ² ≥ ${PHASE_COHERENCE_MIN}, unwrapped and moved by whole turns next to the model's.` }, this.yFix);
      const coh = new StudyPlot(group, { id: `tr-${r.name}-coh`, title: `Coherence γ² of the run's estimate, ${io}`, xLabel: 'Frequency (Hz)', yLabel: 'γ² (1)', curves: curves('coh'), bands: bands('coh'), bandNote: note, logX: true, height: 180 }, this.yFix);
      this.plots.push({ mag, phase, coh });
      this.parts.push(mag, phase, coh);
    }
    this.schedule();
  }

  /**
   * The run estimate of response `name` at damping j over the seeds: x and per-seed columns.
   * @param {string} name @param {number} j @param {'magnitude' | 'phase_rad' | 'coherence'} what
   */
  estimate(name, j, what) {
    /** @type {number[]} */
    let x = [];
    /** @type {(number | null)[][]} */
    const seeds = [];
    for (let k = 0; k < this.nSeeds; k++) {
      const c = this.cells.get(j * this.nSeeds + k);
      if (!c || !Array.isArray(c.frequency_hz)) continue;
      x = c.frequency_hz;
      seeds.push((responseOf(c.responses, name)?.[what] ?? []).map((/** @type {unknown} */ v) => (typeof v === 'number' ? v : null)));
    }
    return { x, seeds };
  }

  /** @override */
  draw() {
    const modes = this.plan.linear?.[0]?.modes ?? [];
    const guides = modes
      .filter((/** @type {any} */ m) => typeof m.natural_frequency_hz === 'number')
      .map((/** @type {any} */ m) => ({ value: m.natural_frequency_hz, label: `${m.name} ${m.natural_frequency_hz.toPrecision(3)} Hz`, color: modeColor(m.name) }));
    const many = this.nSeeds > 1;
    this.responses.forEach((r, n) => {
      const p = this.plots[n];
      for (const what of /** @type {const} */ (['mag', 'phase', 'coh'])) {
        /** @type {uPlot.AlignedData[]} */
        const tables = [];
        /** @type {uPlot.AlignedData[]} */
        const bandTables = [];
        let cellsShown = 0;
        this.dampings.forEach((_, j) => {
          const lin = this.plan.linear[j];
          const lx = lin.frequency_hz;
          const lr = responseOf(lin.responses, r.name);
          const linPhase = unwrapDeg((lr?.phase_rad ?? []).map(deg));
          if (what !== 'coh') tables.push([lx, what === 'mag' ? (lr?.magnitude ?? []).map(db) : linPhase]);
          const est = this.estimate(r.name, j, what === 'mag' ? 'magnitude' : what === 'phase' ? 'phase_rad' : 'coherence');
          cellsShown += est.seeds.length;
          const s = spread(est.seeds, est.x.length);
          const conv = what === 'mag' ? db : what === 'phase' ? deg : (/** @type {number | null} */ v) => v;
          if (what === 'phase') {
            const coh = spread(this.estimate(r.name, j, 'coherence').seeds, est.x.length).mean;
            tables.push([est.x, shownPhase(est.x, s.mean.map(conv), coh, lx, linPhase)]);
          } else tables.push([est.x, s.mean.map(conv)]);
          if (many && what !== 'phase') bandTables.push([est.x, s.hi.map(conv)], [est.x, s.lo.map(conv)]);
        });
        const joined = uPlot.join([...tables, ...bandTables].map((t) => (t[0].length ? t : [[NaN], [null]])));
        const x = /** @type {number[]} */ (joined[0]);
        const ys = /** @type {(number | null)[][]} */ (joined.slice(1));
        // A table without points was given one NaN x: drop that row.
        const keep = x.map((v) => Number.isFinite(v));
        const plot = what === 'mag' ? p.mag : what === 'phase' ? p.phase : p.coh;
        plot.setData(
          x.filter((_, i) => keep[i]),
          ys.map((col) => col.filter((_, i) => keep[i])),
          `${this.dampings.length} dampings, linearised FRF${what === 'coh' ? ' not shown' : ''}; run estimates from ${cellsShown} of ${this.dampings.length * this.nSeeds} runs.`,
        );
        plot.setOverlay({ x: guides, y: what === 'coh' ? [{ value: 1, label: 'γ² = 1', color: '#5d6573' }] : [] });
      }
    });
  }

  /** @override */
  table() {
    /** @type {unknown[][]} */
    const rows = [];
    this.dampings.forEach((c, j) => {
      const lin = this.plan.linear[j];
      for (const r of this.responses) {
        const lr = responseOf(lin.responses, r.name) ?? {};
        lin.frequency_hz.forEach((/** @type {number} */ f, /** @type {number} */ i) => rows.push(['linear', c, '', r.name, f, lr.magnitude?.[i] ?? null, lr.phase_rad?.[i] ?? null, '', '']));
      }
    });
    for (const cell of this.ordered()) {
      for (const r of this.responses) {
        const rr = responseOf(cell.responses, r.name);
        if (!rr || !Array.isArray(cell.frequency_hz)) continue;
        cell.frequency_hz.forEach((/** @type {number} */ f, /** @type {number} */ i) => rows.push(['run', cell.damping_ns_per_m, cell.seed, r.name, f, rr.magnitude?.[i] ?? null, rr.phase_rad?.[i] ?? null, rr.coherence?.[i] ?? null, '']));
      }
      if (cell.error) rows.push(['run', cell.damping_ns_per_m, cell.seed, '', '', '', '', '', cell.error.kind]);
    }
    return { columns: ['source', 'damping_ns_per_m', 'seed', 'response', 'frequency_hz', 'magnitude', 'phase_rad', 'coherence', 'stopped'], rows };
  }

  /** @override: magnitude, phase and coherence of a response side by side */
  exportLayout() {
    return { parts: this.plots.flatMap((p) => [p.mag, p.phase, p.coh]), columns: 3 };
  }

  /** @override */
  describe() {
    return { plots: this.plots.flatMap((p) => [p.mag.describe(), p.phase.describe(), p.coh.describe()]) };
  }
}

// @ts-check
// Phase and the run's own transmissibility, each reading named: the linearised model's
// frequency response (magnitude and phase) beside the run's H1 estimate S_uy/S_uu with its
// coherence (`GET api/frf`, docs/model.md §11), for one input and output. Fetched when the
// section is opened, once per run's settings.

import uPlot from '../vendor/uPlot.esm.js';
import { formatValue } from './format.js';
import { roundAxis } from './plot-ticks.js';
/** @typedef {import('./protocol.js').SignalInfo} SignalInfo */
/** @typedef {import('./protocol.js').TransmissibilityInput} TransmissibilityInput */
/** @typedef {import('./protocol.js').TransmissibilityOutput} TransmissibilityOutput */

/**
 * `GET api/frf`'s answer.
 * @typedef {object} FrfReport
 * @property {string} query
 * @property {string} model
 * @property {{frequency_hz: number[]} & Record<string, any>} linear per input: per signal {db, phase_deg}
 * @property {{segment_s: number, segments: number} & Record<string, any>} measured per input: per signal {frequency_hz, db, phase_deg, coherence}
 */

const LINEAR_COLOR = '#004488';
const H1_COLOR = '#e69f00';
const HEIGHT = 170;

/** The names of the two readings, as the legends and the text say them. */
export const READINGS = {
  linear: 'linearised model: FRF H(f)',
  /** @param {number} segments @param {number} segmentS */
  h1: (segments, segmentS) => `this run: H1 = S_uy/S_uu (Welch, ${segments} × ${segmentS} s)`,
};

export class FrfPanel {
  /**
   * @param {{details: HTMLDetailsElement, input: HTMLSelectElement, output: HTMLSelectElement, plots: HTMLElement, status: HTMLElement}} parts
   * @param {{inputs: TransmissibilityInput[], outputs: TransmissibilityOutput[]}} layout `hello.panels.transmissibility`
   * @param {SignalInfo[]} signals
   * @param {() => string | null} query the shown run's share query
   */
  constructor(parts, layout, signals, query) {
    this.parts = parts;
    this.layout = layout;
    this.meta = new Map(signals.map((s) => [s.name, s]));
    this.query = query;
    /** @type {Map<string, Promise<FrfReport>>} */
    this.cache = new Map();
    /** @type {uPlot[]} */
    this.charts = [];
    /** @type {string | null} the query whose curves are drawn */
    this.drawn = null;
    for (const i of layout.inputs) parts.input.append(new Option(i.title, i.id));
    for (const o of layout.outputs) parts.output.append(new Option(this.meta.get(o.signal)?.label ?? o.label, o.signal));
    parts.output.value = 'eccentricity_m';
    if (!parts.output.value) parts.output.selectedIndex = 0;
    parts.details.addEventListener('toggle', () => this.refresh());
    parts.input.addEventListener('change', () => this.refresh(true));
    parts.output.addEventListener('change', () => this.refresh(true));
  }

  /**
   * Draws the shown run's curves if the section is open (fetching them once per settings).
   * @param {boolean} [force] redraw even when the same run is drawn (another input or output)
   */
  async refresh(force = false) {
    const q = this.query();
    if (!this.parts.details.open || q === null) return;
    if (!force && this.drawn === q) return;
    let p = this.cache.get(q);
    if (!p) {
      this.parts.status.textContent = 'Computing this run’s H1 (a run on the server)…';
      p = fetch(`api/frf?${q}`).then(async (r) => {
        const body = await r.json();
        if (!r.ok) throw new Error(body?.error?.message ?? `HTTP ${r.status}`);
        return /** @type {FrfReport} */ (body);
      });
      this.cache.set(q, p);
      if (this.cache.size > 8) this.cache.delete(this.cache.keys().next().value ?? '');
    }
    try {
      const report = await p;
      if (this.query() !== q) return;
      this.draw(report);
      this.drawn = q;
    } catch (e) {
      this.cache.delete(q);
      this.parts.status.textContent = `Could not compute it: ${e instanceof Error ? e.message : String(e)}`;
    }
  }

  /** @param {FrfReport} r */
  draw(r) {
    const { input, output, plots, status } = this.parts;
    const inp = this.layout.inputs.find((i) => i.id === input.value) ?? this.layout.inputs[0];
    const sig = output.value;
    const lin = r.linear[inp.id]?.[sig];
    const mea = r.measured[inp.id]?.[sig];
    for (const c of this.charts) c.destroy();
    this.charts = [];
    plots.replaceChildren();
    if (!lin || !mea) {
      status.textContent = 'No such curve.';
      return;
    }
    const unit = this.meta.get(sig)?.unit ?? '';
    const h1 = READINGS.h1(r.measured.segments, r.measured.segment_s);
    /** @param {number[]} x @param {(number | null)[]} y */
    const table = (x, y) => /** @type {uPlot.AlignedData} */ ([x, y]);
    const both = (/** @type {(number | null)[]} */ a, /** @type {(number | null)[]} */ b) =>
      uPlot.join([table(r.linear.frequency_hz, a), table(mea.frequency_hz, b)]);
    const chart = (/** @type {string} */ id, /** @type {string} */ title, /** @type {string} */ yLabel, /** @type {uPlot.AlignedData} */ data, /** @type {string[]} */ labels, /** @type {uPlot.Scale} */ yScale) => {
      const el = document.createElement('div');
      el.className = 'panel';
      el.id = `frf-${id}`;
      el.dataset.testid = `frf-${id}`;
      plots.append(el);
      const colors = labels.length === 2 ? [LINEAR_COLOR, H1_COLOR] : [H1_COLOR];
      /** @type {uPlot.Options} */
      const opts = {
        title,
        width: Math.max(260, Math.floor((plots.clientWidth || 900) / 3) - 12),
        height: HEIGHT,
        scales: { x: { time: false, distr: 3, log: 10, range: () => [0.1, 200] }, y: yScale },
        axes: [
          { label: 'frequency (Hz)', labelSize: 16, size: 34, ...roundAxis(true) },
          { label: yLabel, labelSize: 16, size: 54, ...(id === 'phase' ? { splits: () => [-180, -90, 0, 90, 180] } : roundAxis(false)) },
        ],
        legend: { live: true },
        series: [
          { label: 'f (Hz)' },
          ...labels.map((label, i) => ({
            label,
            stroke: colors[i],
            width: i === 0 && labels.length === 2 ? 1.5 : 1,
            points: { show: false },
            spanGaps: false,
            value: (/** @type {uPlot} */ u, /** @type {number | null} */ v) => (v == null ? '—' : formatValue(v)),
          })),
        ],
      };
      const u = new uPlot(opts, data, el);
      u.ctx.canvas.setAttribute('role', 'img');
      u.ctx.canvas.setAttribute('aria-label', `${title}: ${labels.join(' and ')}`);
      this.charts.push(u);
    };
    const per = inp.per_unit;
    chart('magnitude', `|H|, ${inp.title}`, `dB re 1 ${unit}/${per}`, both(lin.db, mea.db), [READINGS.linear, h1], {});
    chart('phase', `phase of H, ${inp.title}`, 'phase (°)', both(lin.phase_deg, mea.phase_deg), [READINGS.linear, h1], { range: [-180, 180] });
    chart('coherence', `coherence γ² of the H1 estimate`, 'γ² (–)', table(mea.frequency_hz, mea.coherence), [h1], { range: [0, 1] });
    status.textContent =
      `Two readings of the ${inp.id === 'road' ? 'road' : 'UMP'} → ${this.meta.get(sig)?.label ?? sig} transmissibility at ${r.query}: ` +
      `the ${READINGS.linear} (blue) and ${h1} (orange), trustworthy where γ² is near 1.` +
      (inp.id === 'ump' && r.model === 'hdd-as'
        ? ' In HDD-AS the UMP is no outside input but a function of e, which the road drives, so the run’s “UMP → e” estimate returns the UMP law itself (≈ 1/k_ump) with γ² ≈ 1 (docs/model.md §11).'
        : '');
  }

  /** What is drawn (for tests). */
  describe() {
    return this.charts.map((c) => ({
      id: c.root.parentElement?.id ?? '',
      series: c.series.slice(1).map((s) => String(s.label ?? '')),
      points: c.data.slice(1).map((d) => Array.from(/** @type {ArrayLike<number | null>} */ (d)).filter((v) => v != null).length),
    }));
  }
}

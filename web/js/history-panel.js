// @ts-check
// The run history of this tab and its overlay: tick any of the last runs to draw them in one
// plot (a spectrum or a time history of one signal), each curve named in the legend by what
// differs from the defaults. A/B pinning stays the quick case for two runs.

import uPlot from '../vendor/uPlot.esm.js';
import { RunHistory, overlayStyle } from './run-history.js';
import { formatValue, seriesLabel } from './format.js';
import { displayUnit } from './units.js';
import { logAxisRange } from './model-panels.js';
import { roundAxis } from './plot-ticks.js';
/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */
/** @typedef {import('./protocol.js').SignalInfo} SignalInfo */

const PLOT_HEIGHT = 260;

export class HistoryPanel {
  /**
   * @param {{list: HTMLElement, kind: HTMLSelectElement, signal: HTMLSelectElement, plot: HTMLElement, status: HTMLElement}} parts
   * @param {SignalInfo[]} signals `hello.signals`
   * @param {string[]} spectrumSignals the signals that have spectra
   */
  constructor(parts, signals, spectrumSignals) {
    this.parts = parts;
    this.meta = new Map(signals.map((s) => [s.name, s]));
    this.spectrumSignals = spectrumSignals;
    this.timeSignals = signals.map((s) => s.name).filter((n) => n !== 'time_s');
    /** @type {RunHistory<RunBuffer>} */
    this.history = new RunHistory();
    /** @type {Set<string>} the keys ticked for the overlay */
    this.ticked = new Set();
    /** @type {uPlot | null} */
    this.plot = null;
    parts.kind.addEventListener('change', () => {
      this.fillSignals();
      this.draw();
    });
    parts.signal.addEventListener('change', () => this.draw());
    this.fillSignals();
    this.renderList();
  }

  fillSignals() {
    const { kind, signal } = this.parts;
    const names = kind.value === 'time' ? this.timeSignals : this.spectrumSignals;
    const keep = signal.value;
    signal.replaceChildren(
      ...names.map((n) => {
        const o = document.createElement('option');
        o.value = n;
        o.textContent = this.meta.get(n)?.label ?? n;
        return o;
      }),
    );
    signal.value = names.includes(keep) ? keep : names[0] ?? '';
  }

  /**
   * A committed run's result: it joins the history (at the top).
   * @param {RunBuffer} run
   */
  add(run) {
    if (!run.result) return;
    const had = this.history.entries.length;
    this.history.add(run.query || 'v=1', run);
    // The first runs are overlaid as they come (up to three), so the overlay is never empty.
    if (had < 3 && this.ticked.size < 3) this.ticked.add(run.query || 'v=1');
    const keys = new Set(this.history.entries.map((e) => e.key));
    for (const k of [...this.ticked]) if (!keys.has(k)) this.ticked.delete(k);
    this.renderList();
    this.draw();
  }

  renderList() {
    const { list } = this.parts;
    list.replaceChildren(
      ...this.history.entries.map((e, i) => {
        const li = document.createElement('li');
        li.dataset.key = e.key;
        const label = document.createElement('label');
        const box = document.createElement('input');
        box.type = 'checkbox';
        box.checked = this.ticked.has(e.key);
        box.dataset.testid = `history-${i}`;
        box.addEventListener('change', () => {
          if (box.checked) this.ticked.add(e.key);
          else this.ticked.delete(e.key);
          this.draw();
        });
        const name = document.createElement('span');
        name.textContent = e.name;
        label.append(box, ' ', name);
        const open = document.createElement('a');
        open.href = `?${e.key}`;
        open.textContent = 'open';
        open.className = 'hint';
        open.title = 'Open this run’s link';
        li.append(label, ' ', open);
        return li;
      }),
    );
  }

  /** The overlaid runs, in history order (newest first). */
  overlaid() {
    return this.history.entries.filter((e) => this.ticked.has(e.key));
  }

  draw() {
    const { kind, signal, plot: root, status } = this.parts;
    const name = signal.value;
    const runs = this.overlaid();
    this.plot?.destroy();
    this.plot = null;
    if (!name || runs.length === 0) {
      status.textContent = this.history.entries.length ? 'Tick runs above to overlay them.' : 'The runs of this tab will be listed here.';
      return;
    }
    const info = this.meta.get(name);
    const disp = displayUnit(name);
    const spectrum = kind.value !== 'time';
    /** @type {uPlot.AlignedData[]} */
    const tables = [];
    for (const e of runs) {
      const r = e.run;
      if (spectrum) {
        const sp = r.spectra;
        const ys = sp?.cols[name];
        tables.push(/** @type {uPlot.AlignedData} */ ([sp?.x ?? [], (ys ?? []).map((v) => (v == null ? null : v * disp.factor))]));
      } else {
        const t = r.column('time_s') ?? new Float64Array(0);
        const y = r.column(name) ?? new Float64Array(0);
        tables.push(/** @type {uPlot.AlignedData} */ ([Array.from(t), Array.from(y, (v) => v * disp.factor)]));
      }
    }
    const data = uPlot.join(tables);
    /** @type {uPlot.Series[]} */
    const series = [{ label: spectrum ? 'f (Hz)' : 't (s)' }];
    runs.forEach((e, i) => {
      const st = overlayStyle(i);
      series.push({
        label: `${e.name}`,
        stroke: st.stroke,
        ...(st.dash ? { dash: st.dash } : {}),
        width: 1,
        points: { show: false },
        value: (u, v) => (v == null ? '—' : formatValue(v)),
      });
    });
    const yLabel = seriesLabel(spectrum ? { ...info, label: `${info?.label ?? name} amplitude` } : info, name);
    /** @type {uPlot.Options} */
    const opts = {
      title: `${yLabel} — ${runs.length} run${runs.length === 1 ? '' : 's'} of this tab`,
      width: Math.max(280, root.clientWidth || 600),
      height: PLOT_HEIGHT,
      scales: spectrum
        ? { x: { time: false, distr: 3, log: 10 }, y: { distr: 3, log: 10, range: (u, min, max) => logAxisRange(min, max) } }
        : { x: { time: false } },
      axes: [{ label: spectrum ? 'frequency (Hz)' : 'time (s)', labelSize: 16, size: 34, ...roundAxis(true) }, { label: yLabel, labelSize: 16, size: 62, ...roundAxis(false) }],
      legend: { live: true },
      series,
    };
    this.plot = new uPlot(opts, data, root);
    this.plot.ctx.canvas.setAttribute('role', 'img');
    this.plot.ctx.canvas.setAttribute('aria-label', `${opts.title}: ${runs.map((e) => e.name).join('; ')}`);
    status.textContent = `Overlaid: ${runs.map((e, i) => `${i + 1}. ${e.name}`).join(' · ')}`;
  }

  /** What the overlay draws (for tests): its series' labels and how many points each has. */
  describe() {
    const p = this.plot;
    return {
      history: this.history.entries.map((e) => e.name),
      series: p
        ? p.series.slice(1).map((s, i) => {
            const ys = /** @type {number[]} */ (Array.from(/** @type {ArrayLike<number | null>} */ (p.data[i + 1])).filter((v) => v != null));
            return { label: String(s.label ?? ''), points: ys.length, rms: Math.sqrt(ys.reduce((a, v) => a + v * v, 0) / Math.max(1, ys.length)) };
          })
        : [],
    };
  }
}

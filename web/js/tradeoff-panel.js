// @ts-check
// Trade-off curves beside the sliders: for the slider last moved, the three vertical indices
// (suspension deflection, body acceleration, tyre load) against that parameter over its range,
// at the current other settings, with a marker at the slider's value. A quick sweep of ordinary
// runs over a websocket of its own (one after another, so the page's own runs keep their place;
// a run that stops at rotor–stator contact is a message there, not a failed request), cached in
// the page per parameter and other settings.

import uPlot from '../vendor/uPlot.esm.js';
import { formatValue } from './format.js';
import { closeText, socketUrl } from './connection.js';
import { displayUnit, unitSuffix } from './units.js';
import { SWEEP_DELAY_MS, SWEEP_POINTS, TRADEOFF_INDICES, pointQuery, sweepKey, sweepValues } from './tradeoff-sweep.js';
/** @typedef {import('./protocol.js').FieldInfo} FieldInfo */

/**
 * @typedef {object} SweepPoint
 * @property {number} value the parameter's value
 * @property {Record<string, number> | null} indices the run's indices, null when it failed
 * @property {string} [error] why it failed (rotor–stator contact, …)
 */

export class TradeoffPanel {
  /**
   * @param {{root: HTMLElement, title: HTMLElement, status: HTMLElement, controls: HTMLElement}} parts
   * @param {FieldInfo[]} sliders the slider fields
   * @param {() => {query: string, values: Map<string, unknown>} | null} current the run shown and the settings
   * @param {(query: string) => unknown} specOf a run's share query as the spec JSON a run message carries
   */
  constructor(parts, sliders, current, specOf) {
    this.parts = parts;
    this.specOf = specOf;
    this.sliders = new Map(sliders.map((f) => [f.name, f]));
    this.current = current;
    /** @type {Map<string, Promise<SweepPoint[]>>} */
    this.cache = new Map();
    /** @type {string | null} the slider last moved */
    this.field = null;
    /** @type {uPlot[]} */
    this.charts = [];
    /** @type {{key: string, points: SweepPoint[], value: number} | null} */
    this.shown = null;
    /** @type {ReturnType<typeof setTimeout> | undefined} */
    this.timer = undefined;
    /** @type {AbortController | null} */
    this.abort = null;
    // The slider itself (dragged, stepped with keys, focused), not its number box.
    const pick = (/** @type {Event} */ ev) => {
      const t = ev.target;
      if (!(t instanceof HTMLInputElement) || t.type !== 'range') return;
      const name = t.id.replace(/^slider-/, '');
      if (this.sliders.has(name)) {
        this.field = name;
        this.schedule();
      }
    };
    parts.controls.addEventListener('input', pick);
    parts.controls.addEventListener('focusin', pick);
    parts.controls.addEventListener('pointerdown', pick);
  }

  /** The settings or the shown run changed: sweep again after a pause (or move the marker). */
  schedule() {
    clearTimeout(this.timer);
    this.timer = setTimeout(() => void this.update(), SWEEP_DELAY_MS);
  }

  async update() {
    const cur = this.current();
    const name = this.field;
    if (!cur || !name) return;
    const f = this.sliders.get(name);
    if (!f) return;
    const key = sweepKey(cur.query, name);
    const v = cur.values.get(name) ?? f.default;
    const value = typeof v === 'number' ? v : Number(v);
    let p = this.cache.get(key);
    if (!p) {
      this.abort?.abort();
      const abort = new AbortController();
      this.abort = abort;
      p = this.sweep(cur.query, f, abort.signal);
      this.cache.set(key, p);
      if (this.cache.size > 12) this.cache.delete(this.cache.keys().next().value ?? '');
    }
    try {
      const points = await p;
      if (this.field !== name) return;
      this.shown = { key, points, value };
      this.draw(f, points, value);
    } catch (e) {
      this.cache.delete(key);
      if (!(e instanceof DOMException && e.name === 'AbortError')) this.parts.status.textContent = `Sweep failed: ${e instanceof Error ? e.message : String(e)}`;
    }
  }

  /**
   * Runs the sweep one point after another.
   * @param {string} base
   * @param {FieldInfo} f
   * @param {AbortSignal} signal
   * @returns {Promise<SweepPoint[]>}
   */
  async sweep(base, f, signal) {
    const values = sweepValues(f.min ?? 0, f.max ?? 1, SWEEP_POINTS, f.type === 'integer');
    const ws = new WebSocket(socketUrl(location));
    ws.binaryType = 'arraybuffer';
    /** @type {((m: any) => void) | null} */
    let waiting = null;
    /** @type {(e: Error) => void} */
    let fail = () => {};
    const closed = new Promise((_, reject) => (fail = reject));
    closed.catch(() => {});
    ws.onmessage = (ev) => {
      if (typeof ev.data !== 'string') return; // the runs' samples: not needed here
      const m = JSON.parse(ev.data);
      if (m.type === 'hello' || m.type === 'result' || m.type === 'error') waiting?.(m);
    };
    ws.onerror = () => fail(new Error('the sweep’s socket failed'));
    ws.onclose = (ev) => fail(new Error(`the sweep’s socket closed (${closeText(ev)})`));
    const abort = () => ws.close();
    signal.addEventListener('abort', abort);
    const next = () => Promise.race([new Promise((resolve) => (waiting = resolve)), closed]);
    try {
      await next(); // hello
      /** @type {SweepPoint[]} */
      const points = [];
      for (const [i, value] of values.entries()) {
        if (signal.aborted) throw new DOMException('sweep superseded', 'AbortError');
        this.parts.status.textContent = `Sweeping ${f.label ?? f.name}: run ${i + 1} of ${values.length}…`;
        ws.send(JSON.stringify({ type: 'run', id: i + 1, spec: this.specOf(pointQuery(base, f.name, value)) }));
        const m = /** @type {any} */ (await next());
        if (m.type === 'result') points.push({ value, indices: m.indices });
        else points.push({ value, indices: null, error: String(m.kind ?? 'error') });
      }
      return points;
    } catch (e) {
      if (signal.aborted) throw new DOMException('sweep superseded', 'AbortError');
      throw e;
    } finally {
      signal.removeEventListener('abort', abort);
      ws.onclose = null;
      ws.close();
    }
  }

  /**
   * @param {FieldInfo} f
   * @param {SweepPoint[]} points
   * @param {number} value the slider's value
   */
  draw(f, points, value) {
    const { root, title, status } = this.parts;
    for (const c of this.charts) c.destroy();
    this.charts = [];
    root.replaceChildren();
    const unit = f.unit ? ` (${f.unit})` : '';
    title.textContent = `Against ${f.label ?? f.name}${unit}, the other settings as they are`;
    const xs = points.map((p) => p.value);
    for (const ix of TRADEOFF_INDICES) {
      const disp = displayUnit(ix.key);
      const el = document.createElement('div');
      el.className = 'tradeoff-plot';
      el.id = `tradeoff-${ix.key}`;
      el.dataset.testid = `tradeoff-${ix.key}`;
      root.append(el);
      const ys = points.map((p) => (p.indices ? p.indices[ix.key] * disp.factor : null));
      /** @type {uPlot.Plugin} */
      const marker = {
        hooks: {
          draw: [
            (u) => {
              const x = u.valToPos(value, 'x', true);
              const ctx = u.ctx;
              ctx.save();
              ctx.strokeStyle = '#d55e00';
              ctx.lineWidth = 2 * (devicePixelRatio || 1);
              ctx.beginPath();
              ctx.moveTo(x, u.bbox.top);
              ctx.lineTo(x, u.bbox.top + u.bbox.height);
              ctx.stroke();
              ctx.restore();
            },
          ],
        },
      };
      /** @type {uPlot.Options} */
      const opts = {
        title: `${ix.label}${unitSuffix(disp)}`,
        width: Math.max(200, root.clientWidth || 260),
        height: 110,
        scales: { x: { time: false, range: () => [f.min ?? 0, f.max ?? 1] } },
        axes: [{ size: 26 }, { size: 46, values: (u, s) => s.map((v) => (v == null ? '' : formatValue(v, 3))) }],
        legend: { show: false },
        cursor: { show: false },
        // The labels head the plot's CSV and SVG legend (the plot itself shows no legend).
        series: [
          { label: `${f.label ?? f.name}${unit}` },
          { label: `${ix.label}${unitSuffix(disp)}`, stroke: '#004488', width: 1.5, points: { show: true, size: 5 }, spanGaps: false },
        ],
        plugins: [marker],
      };
      const u = new uPlot(opts, /** @type {uPlot.AlignedData} */ ([xs, ys]), el);
      u.ctx.canvas.setAttribute('role', 'img');
      u.ctx.canvas.setAttribute(
        'aria-label',
        `${ix.label} against ${f.label ?? f.name}: ${points.map((p, i) => `${p.value}: ${ys[i] == null ? p.error : formatValue(/** @type {number} */ (ys[i]), 3)}`).join(', ')}`,
      );
      this.charts.push(u);
    }
    const failed = points.filter((p) => !p.indices);
    status.textContent =
      `${points.length} runs over ${f.min}–${f.max}${unit}; the orange line is the slider (${formatValue(value)}).` +
      (failed.length ? ` No index where the run stopped (${failed.map((p) => `${p.value}: ${p.error}`).join(', ')}).` : '');
  }

  /** What is drawn (for tests). */
  describe() {
    return this.shown
      ? { field: this.field, value: this.shown.value, points: this.shown.points.map((p) => ({ value: p.value, indices: p.indices })), charts: this.charts.length }
      : null;
  }
}

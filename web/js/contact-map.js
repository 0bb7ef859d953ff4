// @ts-check
// The contact map: a small grid of motor speed (rows, rpm) × ISO 8608 road class (columns)
// saying where the rotor touches the stator at the current other settings, from the server's
// `GET /api/contact-map` (a quick sweep, cached on the server by the settings without speed and
// road class). It is fetched again, debounced, when a setting other than those two changes;
// moving the speed or the class only moves the highlighted cell. A map that could not be
// fetched (the server unreachable or busy, a 5xx) is asked for again: after a growing pause
// while the settings stay, and at once when the socket reconnects (`retry`).

import { setText, setAttr } from './dom-write.js';

/** The fields the map varies itself; a change of one of them needs no new map. */
export const MAP_AXES = ['speed_rpm', 'road_class'];

/** Wait after the last settings change before asking for a new map (ms). */
const DEBOUNCE_MS = 400;

/** Pauses before the tries after a failed fetch (ms); the last one repeats. */
export const RETRY_DELAYS_MS = [1000, 2000, 4000, 8000, 15000];

/**
 * @typedef {object} ContactCell
 * @property {number} speed_rpm
 * @property {string} road_class
 * @property {number | null} contact_time_s
 * @property {string | null} [error]
 */

/**
 * @typedef {object} ContactMapData
 * @property {number[]} speeds_rpm
 * @property {string[]} road_classes
 * @property {ContactCell[]} cells
 * @property {number} duration_s
 * @property {number} runs
 * @property {number} wall_time_s
 * @property {boolean} cached
 */

/**
 * The row of `speeds` nearest to `speed` (rpm).
 * @param {number[]} speeds
 * @param {number} speed
 */
export function nearestIndex(speeds, speed) {
  let best = 0;
  for (let i = 1; i < speeds.length; i++) if (Math.abs(speeds[i] - speed) < Math.abs(speeds[best] - speed)) best = i;
  return best;
}

/**
 * The map's summary in words, for its aria-label.
 * @param {ContactMapData} map
 * @param {number} speed current speed (rpm)
 * @param {string} roadClass current class
 */
export function describeMap(map, speed, roadClass) {
  const touching = map.cells.filter((c) => c.contact_time_s !== null);
  const byClass = map.road_classes
    .map((k) => {
      const rows = touching.filter((c) => c.road_class === k).map((c) => c.speed_rpm);
      return rows.length ? `${k} at ${rows.join(', ')} rpm` : null;
    })
    .filter((x) => x !== null);
  const row = map.speeds_rpm[nearestIndex(map.speeds_rpm, speed)];
  const here = map.cells.find((c) => c.speed_rpm === row && c.road_class === roadClass);
  const hereText = here
    ? here.contact_time_s !== null
      ? `touches at t = ${here.contact_time_s.toFixed(3)} s`
      : 'no contact'
    : 'not in the map';
  return (
    `Contact map, motor speed in rpm by ISO 8608 road class, each run ${map.duration_s} s: the rotor touches the stator in ` +
    `${touching.length} of ${map.cells.length} combinations` +
    (byClass.length ? ` (${byClass.join('; ')})` : '') +
    `. Current cell, ${row} rpm and class ${roadClass}: ${hereText}.`
  );
}

export class ContactMap {
  /**
   * @param {HTMLElement} root where the grid goes
   * @param {HTMLElement} status where the map says what it shows or that it is updating
   * @param {{debounceMs?: number, fetchImpl?: typeof fetch, retryDelaysMs?: number[]}} [options]
   */
  constructor(root, status, { debounceMs = DEBOUNCE_MS, fetchImpl = (...a) => fetch(...a), retryDelaysMs = RETRY_DELAYS_MS } = {}) {
    this.root = root;
    this.status = status;
    this.debounceMs = debounceMs;
    this.fetchImpl = fetchImpl;
    /** The query of the map asked for last. @type {string | null} */
    this.query = null;
    /** @type {ContactMapData | null} */
    this.map = null;
    /** The query the shown map belongs to. @type {string | null} */
    this.shownQuery = null;
    /** @type {ReturnType<typeof setTimeout> | undefined} */
    this.timer = undefined;
    /** @type {AbortController | null} */
    this.inFlight = null;
    this.speed = NaN;
    this.roadClass = '';
    this.retryDelaysMs = retryDelaysMs;
    /** Failed tries in a row for the current query (0: none failed). */
    this.failures = 0;
    /** Maps received (for tests). */
    this.fetches = 0;
  }

  /**
   * Shows the map for `query` (a run query without speed and road class) with the cell of
   * `speed` and `roadClass` highlighted; asks the server for it after a pause when the query
   * is new.
   * @param {string} query
   * @param {number} speed
   * @param {string} roadClass
   */
  show(query, speed, roadClass) {
    this.speed = speed;
    this.roadClass = roadClass;
    if (query !== this.query) {
      this.query = query;
      this.failures = 0;
      clearTimeout(this.timer);
      this.inFlight?.abort();
      this.root.classList.add('stale');
      setText(this.status, this.map ? 'Updating for the new settings…' : 'Computing which roads and speeds touch…');
      // Also the first map waits: settings the server refuses are told by the run's refusal
      // (see `refused`) within milliseconds, and then no map is asked for.
      this.timer = setTimeout(() => this.load(query), this.debounceMs);
    }
    this.highlight();
  }

  /** The server refused the run of the current settings: no map for them. */
  refused() {
    this.failures = 0;
    clearTimeout(this.timer);
    this.inFlight?.abort();
    this.root.classList.add('stale');
    setText(this.status, 'No contact map: the server refused these settings (see the message above).');
  }

  /**
   * The socket is connected again: a map that failed to load is asked for at once.
   */
  retry() {
    if (this.failures === 0 || this.query === null || this.inFlight) return;
    clearTimeout(this.timer);
    this.load(this.query);
  }

  /**
   * A try for `query` failed for a reason that may pass: says so and plans the next try.
   * @param {string} query
   * @param {string} why
   */
  failed(query, why) {
    const delay = this.retryDelaysMs[Math.min(this.failures, this.retryDelaysMs.length - 1)];
    this.failures += 1;
    this.root.classList.add('stale');
    setText(this.status, `The contact map could not be loaded (${why}); trying again in ${Math.round(delay / 1000)} s.`);
    clearTimeout(this.timer);
    this.timer = setTimeout(() => {
      if (query === this.query) this.load(query);
    }, delay);
  }

  /** @param {string} query */
  async load(query) {
    const ctrl = new AbortController();
    this.inFlight = ctrl;
    try {
      const res = await this.fetchImpl(`api/contact-map?${query}`, { signal: ctrl.signal });
      const body = await res.json().catch(() => null);
      if (ctrl.signal.aborted || query !== this.query) return;
      if (res.ok && body === null) return this.failed(query, 'the answer was not JSON');
      if (!res.ok) {
        const e = body?.error ?? {};
        const why = `${e.field ? e.field + ': ' : ''}${e.message ?? res.status}`;
        // A 5xx (the server busy, a deadline) may pass; a 4xx is about these settings.
        if (res.status >= 500) return this.failed(query, why);
        setText(this.status, `No contact map for these settings: ${why}.`);
        this.root.classList.add('stale');
        return;
      }
      this.failures = 0;
      this.map = /** @type {ContactMapData} */ (body);
      this.shownQuery = query;
      this.fetches += 1;
      this.render();
    } catch (err) {
      if (ctrl.signal.aborted || query !== this.query) return;
      this.failed(query, err instanceof Error ? err.message : String(err));
    } finally {
      if (this.inFlight === ctrl) this.inFlight = null;
    }
  }

  render() {
    const map = this.map;
    if (!map) return;
    const table = document.createElement('table');
    table.className = 'contact-map';
    table.dataset.testid = 'contact-map-grid';
    const caption = document.createElement('caption');
    caption.textContent = 'road class (ISO 8608) →';
    table.append(caption);
    const head = document.createElement('tr');
    const corner = document.createElement('th');
    corner.textContent = 'rpm';
    corner.scope = 'col';
    head.append(corner);
    for (const k of map.road_classes) {
      const th = document.createElement('th');
      th.scope = 'col';
      th.textContent = k;
      th.dataset.class = k;
      head.append(th);
    }
    const thead = document.createElement('thead');
    thead.append(head);
    const body = document.createElement('tbody');
    for (const n of map.speeds_rpm) {
      const tr = document.createElement('tr');
      const th = document.createElement('th');
      th.scope = 'row';
      th.textContent = String(n);
      th.dataset.speed = String(n);
      tr.append(th);
      for (const k of map.road_classes) {
        const c = map.cells.find((x) => x.speed_rpm === n && x.road_class === k);
        const td = document.createElement('td');
        td.dataset.speed = String(n);
        td.dataset.class = k;
        const t = c?.contact_time_s ?? null;
        td.dataset.contact = String(t !== null);
        td.className = t !== null ? 'touch' : c?.error ? 'failed' : 'clear';
        // A mark, not only a colour: ✕ touches, · runs clear.
        td.textContent = t !== null ? '✕' : c?.error ? '!' : '·';
        td.title =
          t !== null
            ? `${n} rpm, class ${k}: the rotor touches the stator at t = ${t.toFixed(3)} s`
            : c?.error
              ? `${n} rpm, class ${k}: ${c.error}`
              : `${n} rpm, class ${k}: no contact in ${map.duration_s} s`;
        tr.append(td);
      }
      body.append(tr);
    }
    table.append(thead, body);
    this.root.replaceChildren(table);
    this.root.classList.remove('stale');
    setText(
      this.status,
      `✕ touches, · runs clear, in the first ${map.duration_s} s of each run at the other settings as set (${map.runs} runs, ` +
        `${map.cached ? 'cached' : `${map.wall_time_s.toFixed(1)} s`}). The framed cell is the nearest to this run.`,
    );
    this.highlight();
  }

  /** Frames the cell of the current speed (nearest row) and class, and updates the aria-label. */
  highlight() {
    const map = this.map;
    if (!map) return;
    const row = String(map.speeds_rpm[nearestIndex(map.speeds_rpm, this.speed)]);
    for (const td of this.root.querySelectorAll('td, th[data-speed], th[data-class]')) {
      const el = /** @type {HTMLElement} */ (td);
      const isRow = el.dataset.speed === row;
      const isCol = el.dataset.class === this.roadClass;
      const current = el.tagName === 'TD' ? isRow && isCol : el.dataset.speed !== undefined ? isRow : isCol;
      el.classList.toggle('current', current);
      if (el.tagName === 'TD') {
        if (current) el.setAttribute('aria-current', 'true');
        else el.removeAttribute('aria-current');
      }
    }
    setAttr(this.root, 'aria-label', describeMap(map, this.speed, this.roadClass));
  }

  /** What the map shows, for tests. */
  describe() {
    return {
      query: this.shownQuery,
      pending: this.query !== this.shownQuery,
      fetches: this.fetches,
      failures: this.failures,
      label: this.root.getAttribute('aria-label'),
      map: this.map,
    };
  }
}

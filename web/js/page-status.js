// @ts-check
// What the page says about its runs beside the plots: the connection pill, the message box
// (the link's notes, a bad input, the server's refusal or failure), the progress bar, the
// outcome and modes tables, and the marks on what belongs to an older run.

import { closeText } from './connection.js';
import { allowedSuffix } from './share-link.js';
import { modeMotionText, outcomeRow } from './format.js';
import { modeClass } from './palette.js';
import { setText } from './dom-write.js';
import { state } from './state.js';
import { $, $as, parts, schema, view } from './page-parts.js';

/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */
/** @typedef {import('./protocol.js').Mode} Mode */

/**
 * Shows the socket's state on the connection pill, and says on the plots what an older run shows.
 * @param {import('./connection.js').Status} s
 * @param {import('./connection.js').Close | null} close
 */
export function showConnection(s, close) {
  const el = $('connection');
  // Why the socket closed (the server's close reason, e.g. "server shutting down") stays on
  // the pill until it is open again.
  const why = closeText(close);
  el.textContent =
    s === 'open'
      ? 'connected'
      : s === 'closed'
        ? `disconnected (${why}) — retrying`
        : close
          ? `reconnecting… (${why})`
          : 'connecting…';
  el.title = close ? `the socket closed: ${why}${close.code ? ` (code ${close.code})` : ''}` : '';
  el.dataset.state = s;
  state.connStatus = s;
  // A run cut off by the socket is drawn as far as it came, not over the run before.
  state.dirty = true;
  if (state.view) renderTruth();
}

/** Shows the link's notes, a bad input and the server's refusal or failure in the message box. */
export function showMessages() {
  const el = $('message');
  /** @type {{field: string, text: string}[]} */
  const lines = [...state.linkNotes];
  /** @param {{field?: string, message: string, allowed?: string}} e */
  const describe = (e) => `${e.field}: ${e.message}${allowedSuffix({ message: e.message, allowed: e.allowed })}`;
  if (state.inputError) lines.push({ field: state.inputError.field, text: `Not applied — ${describe(state.inputError)}.` });
  if (state.serverError) {
    const e = state.serverError;
    lines.push({
      field: e.field ?? '',
      text: e.kind === 'spec' ? `The server refused the run — ${describe(e)}.` : `The run failed (${e.kind}): ${e.message}`,
    });
  }
  // Called on every input event of a drag: rebuild the box only when its lines change.
  const key = JSON.stringify(lines);
  if (key === state.messagesKey) return;
  state.messagesKey = key;
  el.hidden = lines.length === 0;
  el.replaceChildren(
    ...lines.map((l) => {
      const p = document.createElement('p');
      p.textContent = l.text;
      if (l.field) p.dataset.field = l.field;
      return p;
    }),
  );
  el.dataset.fields = lines.map((l) => l.field).join(' ');
}

/** @param {RunBuffer} run */
export function runInfo(run) {
  const o = run.result?.outcome;
  const body = $as('outcome', HTMLElement).querySelector('tbody');
  const described = new Map((state.hello?.outcome ?? []).map((i) => [i.name, i]));
  body?.replaceChildren(
    ...Object.entries(o && typeof o === 'object' ? o : {}).map(([k, v]) => {
      const tr = document.createElement('tr');
      tr.dataset.key = k;
      const row = outcomeRow(k, v, described.get(k));
      const name = document.createElement('td');
      name.textContent = row.label;
      name.title = k;
      const unit = document.createElement('td');
      unit.textContent = row.unit;
      const value = document.createElement('td');
      value.className = 'mono value';
      value.textContent = row.text;
      if (typeof v === 'number') value.title = String(v);
      tr.append(name, unit, value);
      return tr;
    }),
  );
  return `${run.totalSamples} samples at ${run.sampleRateHz} Hz · computed in ${Number(run.result?.wall_time_s ?? 0).toFixed(3)} s`;
}

/** @param {Mode[]} modes */
export function renderModes(modes) {
  const key = JSON.stringify(modes ?? []);
  if (key === state.modesKey) return;
  state.modesKey = key;
  const body = $as('modes', HTMLTableElement).tBodies[0];
  body?.replaceChildren(
    ...(modes ?? []).map((m) => {
      const tr = document.createElement('tr');
      tr.dataset.mode = m.name;
      const fmt = (/** @type {number | undefined} */ v, /** @type {number} */ d) => (typeof v === 'number' ? v.toFixed(d) : '—');
      const swatch = document.createElement('span');
      swatch.className = `swatch ${modeClass(m.name)}`;
      const cells = [0, 1, 2, 3].map(() => document.createElement('td'));
      cells[0].append(swatch, m.name);
      cells[1].textContent = fmt(m.natural_frequency_hz, 2);
      cells[2].textContent = modeMotionText(m);
      cells[2].dataset.kind = m.kind ?? 'underdamped';
      cells[3].textContent = fmt(m.damping_ratio, 3);
      for (const c of cells.slice(1)) c.className = 'mono';
      tr.append(...cells);
      return tr;
    }),
  );
  parts.teaching?.onModesTable();
}

/**
 * The settings of a run in words: its share pairs ("road_class=H, speed_rpm=1000"), or "the
 * defaults".
 * @param {RunBuffer} run
 */
function settingsText(run) {
  const spec = schema();
  const pairs = spec.query(spec.valuesOfSpec(run.spec));
  return pairs ? decodeURIComponent(pairs).replaceAll('&', ', ') : 'the defaults';
}

/**
 * Says on every index, plot and spectrum that belongs to an older run when the latest run
 * failed or was refused, or the socket is down: those are dimmed and labelled with the
 * settings they came from. The time panels show the failed run itself up to its failure.
 */
export function renderTruth() {
  const done = state.lastDone;
  const err = state.serverError;
  // Down until the socket is open again: while it reconnects ('connecting') it is still down.
  const down = state.connStatus !== 'open';
  const reason = down
    ? 'Disconnected from the server'
    : err
      ? err.kind === 'spec'
        ? 'The last run was refused'
        : `The last run failed (${err.kind}${typeof err.time_s === 'number' ? ` at t = ${err.time_s.toFixed(3)} s` : ''})`
      : null;
  const old = reason && done ? `${reason}: shown here is the run at ${settingsText(done.run)}.` : null;
  outdated($('indices'), 'outdated-indices', old);
  outdated($('spectrum-panels'), 'outdated-spectra', old);
  outdated($('transmissibility-panels'), 'outdated-transmissibility', old);
  // The time panels show state.current: the failed run itself (up to its failure), or, when a
  // run was refused or the socket is down, the run before.
  const cur = state.current;
  const failedHere = !down && err && err.kind !== 'spec' && cur?.id === err.id;
  const timeText = !reason || !cur
    ? null
    : failedHere
      ? `${reason}: the curves of the run at ${settingsText(cur)} stop there.`
      : `${reason}: shown here is the run at ${settingsText(cur)}${cur.result === null ? ' (incomplete)' : ''}.`;
  outdated($('time-panels'), 'outdated-time', timeText);
}

/**
 * Dims `el` and puts a label before it saying why, or removes both when `text` is null.
 * @param {HTMLElement} el
 * @param {string} testid
 * @param {string | null} text
 */
function outdated(el, testid, text) {
  let label = /** @type {HTMLElement | null} */ (document.querySelector(`[data-testid="${testid}"]`));
  if (!label) {
    label = document.createElement('p');
    label.className = 'outdated-label';
    label.dataset.testid = testid;
    label.setAttribute('role', 'status');
    el.before(label);
  }
  label.hidden = text === null;
  setText(label, text ?? '');
  el.classList.toggle('outdated', text !== null);
}

/**
 * Dims what still shows the previous run (spectra, indices) while a new one computes.
 * @param {boolean} stale
 */
export function setStale(stale) {
  const v = view();
  v.spectra.setStale(stale);
  v.transmissibility.setStale(stale);
  $('indices').classList.toggle('stale', stale);
}

/**
 * @param {number | null} fraction null after an error
 * @param {string | null} text null to keep the text
 */
export function setProgress(fraction, text) {
  const bar = $('progress-bar');
  // Every chunk and progress message lands here: write only what changes, so that each one
  // does not invalidate the page's style and layout.
  const scale = fraction === null ? 'scaleX(0)' : `scaleX(${Math.max(0, Math.min(1, fraction)).toFixed(3)})`;
  const s = fraction === null ? 'error' : fraction >= 1 ? 'done' : 'running';
  if (bar.style.transform !== scale) bar.style.transform = scale;
  if (bar.dataset.state !== s) bar.dataset.state = s;
  if (text !== null) setText($('progress-text'), text);
}

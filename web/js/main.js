// The dashboard: settings ↔ URL ↔ runs on the server ↔ plots, table and schematic.
//
// The settings are a map from RunSpec field name to value. The URL query always holds the
// fields that differ from the defaults (the share link); a committed change pushes a history
// entry, so back/forward walk through earlier settings and re-run them.

import { Connection, socketUrl } from './connection.js';
import { SpecSchema, sameValue } from './run-spec.js';
import { RunBuffer } from './run-buffer.js';
import { Controls } from './controls.js';
import { TimePanels } from './time-panels.js';
import { SpectrumPanels, prepareSpectra } from './spectrum-panels.js';
import { TransmissibilityPanels, prepareTransmissibility } from './transmissibility-panels.js';
import { IndexTable } from './index-table.js';
import { Schematic } from './schematic.js';
import { Throttle } from './throttle.js';
import { rawNumberMembers, formatValue } from './format.js';
import { modeClass } from './palette.js';
import { RerunButtons } from './rerun-buttons.js';
import { setText, setProp, setAttr } from './dom-write.js';

/** Shortest gap between two runs sent while a slider is dragged (ms). */
const DRAG_INTERVAL_MS = 120;
/**
 * Shortest gap between two redraws of the time panels while a run streams in (ms). The gap
 * also grows with what a redraw costs (STREAM_REDRAW_DUTY): chunks and the result are handled
 * on the thread that draws, and redrawing nine growing plots on every display frame kept it
 * so busy that a run the server computes in 40 ms was plotted in full only ~450 ms later.
 */
const STREAM_REDRAW_INTERVAL_MS = 60;
/** Largest share of the main thread that streaming redraws may take (their script part). */
const STREAM_REDRAW_DUTY = 0.15;

const $ = (id) => document.getElementById(id);

const app = {
  schema: null,
  signals: [],
  presets: [],
  values: new Map(),
  conn: null,
  nextId: 1,
  pendingId: null,
  current: null,
  lastDone: null,
  previousDone: null,
  pinned: null,
  /** @type {RerunButtons|null} */
  rerun: null,
  urlErrors: [],
  /** What the message box shows, as text: it is rebuilt only when this changes. */
  messagesKey: null,
  inputError: null,
  serverError: null,
  gestureOpen: false,
  dirty: false,
  lastRedrawMs: -Infinity,
  /** Script time of the last time-panel redraw (ms), smoothed; sets the streaming redraw gap. */
  redrawCostMs: 0,
  /** Id of the run whose samples the time panels last showed: a new run's first chunk is drawn at once. */
  drawnRunId: null,
  timePanels: null,
  spectra: null,
  transmissibility: null,
  table: null,
  schematic: null,
  controls: null,
  throttle: null,
  /** Ids of runs sent as committed settings (not intermediate drag runs). */
  committedIds: new Set(),
  /** The last completed committed run, the reference of the "change" column. */
  baseline: null,
};

/** Test and bench hook: read-only views of the page state. */
const hook = {
  ready: false,
  runsCompleted: 0,
  lastResultId: null,
  get busy() {
    return app.pendingId !== null && app.current?.id === app.pendingId ? app.current.result === null : app.pendingId !== null;
  },
  get pendingId() {
    return app.pendingId;
  },
  runLog: new Map(),
  stats: { redraws: 0, redrawMsTotal: 0, redrawMsMax: 0 },
  describePlots: () => [
    ...(app.timePanels?.describe() ?? []),
    ...(app.spectra?.describe() ?? []),
    ...(app.transmissibility?.describe() ?? []),
  ],
  plots: () => ({
    time: app.timePanels?.plots() ?? [],
    spectra: app.spectra?.plots() ?? [],
    transmissibility: app.transmissibility?.plots() ?? [],
  }),
  query: () => app.schema?.query(app.values) ?? '',
  lastResult: () => app.lastDone?.run.result ?? null,
  lastRawIndices: () => app.lastDone?.raw ?? null,
  lastSpec: () => app.lastDone?.run.spec ?? null,
  lastQuery: () => app.lastDone?.run.query ?? null,
};
window.__hddas = hook;

function logRun(id, key) {
  const e = hook.runLog.get(id);
  if (e && e[key] === undefined) e[key] = performance.now();
}

// ---------------------------------------------------------------- connection

function start() {
  app.conn = new Connection(socketUrl(location), {
    onHello,
    onMessage,
    onChunk,
    onStatus: (s) => {
      const el = $('connection');
      el.textContent = { connecting: 'connecting…', open: 'connected', closed: 'disconnected — retrying' }[s] ?? s;
      el.dataset.state = s;
    },
  });
  window.addEventListener('popstate', () => {
    if (!app.schema) return;
    loadFromLocation();
    sendRun();
  });
}

function onHello(msg) {
  if (app.schema) {
    // A reconnect: the server is the same program, so keep the page and re-run.
    sendRun();
    return;
  }
  app.schema = new SpecSchema(msg.schema);
  app.signals = msg.signals ?? [];
  app.presets = msg.presets ?? [];
  buildPage();
  app.rerun = new RerunButtons(msg.rerun, $);
  loadFromLocation();
  hook.ready = true;
  sendRun();
}

function buildPage() {
  const schema = app.schema;
  app.controls = new Controls($('controls'), schema, onControl, (error) => {
    app.inputError = error;
    showMessages();
  });
  app.timePanels = new TimePanels($('time-panels'), app.signals);
  app.spectra = new SpectrumPanels($('spectrum-panels'), app.signals);
  app.transmissibility = new TransmissibilityPanels($('transmissibility-panels'));
  app.table = new IndexTable($('indices'));
  app.schematic = new Schematic($('schematic'), {
    rollingRadiusM: schema.defaultOf('vehicle.rolling_radius_m') ?? 0.27,
    airGapM: schema.defaultOf('motor.air_gap_m') ?? 0.002,
  });
  app.schematic.onScale = (motion, ecc) => {
    $('anim-scale').textContent =
      `Drawing: wheel to scale; vertical motions ×${formatValue(motion)}; ` +
      `stator offset ×${formatValue(ecc)} against the drawn air gap (the stator would touch the magnets at e = g).`;
  };
  app.schematic.onTime = (t, avail, total) => setText($('anim-time'), `t = ${t.toFixed(2)} s / ${total.toFixed(1)} s`);
  app.throttle = new Throttle(DRAG_INTERVAL_MS, () => {
    commitUrl(false);
    sendRun(false);
  });

  const presetSel = $('preset');
  for (const p of app.presets) {
    const opt = document.createElement('option');
    opt.value = p.name;
    opt.textContent = p.name;
    opt.title = p.description;
    presetSel.appendChild(opt);
  }
  presetSel.addEventListener('change', () => {
    const p = app.presets.find((x) => x.name === presetSel.value);
    if (!p) return;
    const { values, errors } = schema.parseQuery(p.query ?? '');
    app.values = values;
    app.urlErrors = errors;
    commitUrl(true);
    app.controls.setValues(app.values);
    refreshSettingsView();
    sendRun();
  });

  $('pin').addEventListener('click', pin);
  $('unpin').addEventListener('click', unpin);
  $('copy-link').addEventListener('click', copyLink);
  $('anim-play').addEventListener('click', () => {
    const playing = !app.schematic.playing;
    app.schematic.setPlaying(playing);
    $('anim-play').textContent = playing ? 'Pause' : 'Play';
  });
  $('anim-speed').addEventListener('change', (e) => app.schematic.setSpeed(Number(e.target.value)));
  app.schematic.setSpeed(Number($('anim-speed').value));
  requestAnimationFrame(redrawLoop);
}

// ---------------------------------------------------------------- settings and URL

function loadFromLocation() {
  const { values, errors } = app.schema.parseQuery(location.search);
  app.values = values;
  app.urlErrors = errors;
  app.inputError = null;
  app.serverError = null;
  app.gestureOpen = false;
  app.controls.setValues(app.values);
  refreshSettingsView();
  showMessages();
}

function onControl(name, value, phase) {
  setValue(name, value);
  app.urlErrors = [];
  app.serverError = null;
  if (phase === 'drag') {
    app.controls.echo(name, value, app.values);
    // One history entry per gesture; later positions update it at the pace of the runs
    // (browsers throttle pages that rewrite history on every input event).
    if (!app.gestureOpen) commitUrl(true);
    app.gestureOpen = true;
    refreshSettingsView();
    showMessages();
    app.throttle.push();
  } else {
    commitUrl(!app.gestureOpen);
    app.gestureOpen = false;
    app.controls.setValues(app.values);
    refreshSettingsView();
    showMessages();
    app.throttle.cancel();
    // The release of a drag often repeats the value already sent; re-run only what is new.
    const q = app.schema.query(app.values);
    const sameRun = app.lastSentQuery === q && (app.pendingId === app.lastSentId || app.lastDone?.run.id === app.lastSentId);
    if (!sameRun) sendRun();
    else {
      // The drag's last run already has these settings: it becomes the committed one.
      app.committedIds.add(app.lastSentId);
      if (app.lastDone?.run.id === app.lastSentId) app.baseline = app.lastDone;
    }
  }
}

function setValue(name, value) {
  if (sameValue(value, app.schema.defaultOf(name))) app.values.delete(name);
  else app.values.set(name, value);
}

/** Puts the settings in the URL: a new history entry, or an update of the current one. */
function commitUrl(push) {
  // The page builds the query the way the server does (fields that differ from the defaults),
  // so the server's `query` and this one name the same run; compare them as runs, not text.
  const q = app.schema.query(app.values);
  const url = q ? `?${q}` : location.pathname;
  const shown = app.schema.parseQuery(location.search);
  if (shown.errors.length === 0 && app.schema.query(shown.values) === q) return;
  if (push) history.pushState({ q }, '', url);
  else history.replaceState({ q }, '', url);
}

function shareUrl() {
  const q = app.schema.query(app.values);
  return `${location.origin}${location.pathname}${q ? '?' + q : ''}`;
}

function refreshSettingsView() {
  const q = app.schema.query(app.values);
  setProp($('share-url'), 'value', shareUrl());
  setAttr($('csv-link'), 'href', `api/run.csv${q ? '?' + q : ''}`);
  setAttr($('json-link'), 'href', `api/run${q ? '?' + q : ''}`);
  app.rerun?.update(q, app.pinned ? app.pinned.query ?? '' : null);
  const preset = app.presets.find((p) => app.schema.query(app.schema.parseQuery(p.query ?? '').values) === q);
  setProp($('preset'), 'value', preset ? preset.name : '');
  setText($('preset-description'), preset ? preset.description : '');
  const shown = new Set(['damping_ns_per_m', 'speed_rpm', 'eccentricity_mm', 'road_class', 'seed', 'duration_s', 'model']);
  const extra = [...app.values].filter(([k]) => !shown.has(k));
  setText(
    $('extra-fields'),
    extra.length
      ? 'Also set by the link: ' + extra.map(([k, v]) => `${k} = ${v}${app.schema.field(k)?.unit ? ' ' + app.schema.field(k).unit : ''}`).join(', ')
      : '',
  );
}

async function copyLink() {
  const url = shareUrl();
  const box = $('share-url');
  box.value = url;
  let ok = false;
  try {
    await navigator.clipboard.writeText(url);
    ok = true;
  } catch {
    box.select();
    ok = document.execCommand?.('copy') ?? false;
  }
  $('copy-feedback').textContent = ok ? 'Link copied.' : 'Select the link above and copy it.';
  hook.copiedLink = url;
}

// ---------------------------------------------------------------- messages

function showMessages() {
  const el = $('message');
  const lines = [];
  const describe = (e) => `${e.field}: ${e.message}${e.allowed ? ` (allowed: ${e.allowed})` : ''}`;
  if (app.urlErrors.length) {
    for (const e of app.urlErrors) {
      const def = app.schema.defaultOf(e.field);
      lines.push({
        field: e.field,
        text: `The link sets ${e.field} = “${e.value}”, which cannot be used: ${e.message} (allowed: ${e.allowed}).` +
          (def !== undefined ? ` Running with the default ${def}${app.schema.field(e.field)?.unit ? ' ' + app.schema.field(e.field).unit : ''} instead.` : ''),
      });
    }
  }
  if (app.inputError) lines.push({ field: app.inputError.field, text: `Not applied — ${describe(app.inputError)}.` });
  if (app.serverError) {
    const e = app.serverError;
    lines.push({
      field: e.field ?? '',
      text: e.kind === 'spec' ? `The server refused the run — ${describe(e)}.` : `The run failed (${e.kind}): ${e.message}`,
    });
  }
  // Called on every input event of a drag: rebuild the box only when its lines change.
  const key = JSON.stringify(lines);
  if (key === app.messagesKey) return;
  app.messagesKey = key;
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

// ---------------------------------------------------------------- runs

/**
 * @param {boolean} committed false for the intermediate runs of a drag: they are compared
 *   with the last committed run but do not become the baseline themselves.
 */
function sendRun(committed = true) {
  if (!app.conn?.ready) return;
  const id = app.nextId++;
  const spec = app.schema.toSpecJson(app.values);
  app.pendingId = id;
  app.lastSentId = id;
  app.lastSentQuery = app.schema.query(app.values);
  app.committedIds.add(id);
  if (!committed) app.committedIds.delete(id);
  hook.runLog.set(id, { sentAt: performance.now(), query: app.lastSentQuery, committed });
  if (hook.runLog.size > 200) hook.runLog.delete(hook.runLog.keys().next().value);
  app.conn.send({ type: 'run', id, spec });
  setProgress(0, 'queued');
  setStale(true);
}

function onMessage(msg, text) {
  if (msg.id !== undefined && msg.id !== app.pendingId) return; // superseded run
  switch (msg.type) {
    case 'accepted': {
      logRun(msg.id, 'acceptedAt');
      const run = new RunBuffer(msg, app.signals.map((s) => s.name));
      app.current = run;
      app.schematic.setRun(run);
      app.spectra.setModes(run.modes, app.pinned?.modes);
      app.transmissibility.setModes(run.modes, app.pinned?.modes);
      renderModes(run.modes);
      setProgress(0, 'running');
      app.dirty = true;
      break;
    }
    case 'progress':
      if (app.current?.id === msg.id && app.current.result === null) {
        setProgress(msg.fraction, `t = ${Number(msg.sim_time_s ?? 0).toFixed(2)} s`);
      }
      break;
    case 'result':
      onResult(msg, text);
      break;
    case 'error':
      logRun(msg.id, 'errorAt');
      app.serverError = msg;
      app.pendingId = null;
      setProgress(null, 'error');
      setStale(false);
      showMessages();
      break;
    default:
      break; // "cancelled" and anything newer need nothing here
  }
}

function onChunk(chunk) {
  if (chunk.id !== app.pendingId || app.current?.id !== chunk.id) return;
  logRun(chunk.id, 'firstChunkAt');
  const entry = hook.runLog.get(chunk.id);
  if (entry) entry.lastChunkAt = performance.now();
  app.current.append(chunk);
  if (app.current.result === null) setProgress(app.current.fraction, null);
  app.dirty = true;
}

function onResult(msg, text) {
  const run = app.current;
  if (!run || run.id !== msg.id) return;
  logRun(msg.id, 'resultAt');
  run.result = msg;
  run.doneAtMs = performance.now();
  run.rawIndices = rawNumberMembers(text, 'indices');
  run.spectra = prepareSpectra(msg.spectra);
  run.transmissibility = prepareTransmissibility(msg.transmissibility);
  if (msg.modes) run.modes = msg.modes;
  // "Change" is against the last committed run before this one: while a slider is dragged
  // every intermediate run compares with where the drag started.
  app.previousDone = app.baseline;
  app.lastDone = { run, values: msg.indices, raw: run.rawIndices };
  if (app.committedIds.has(msg.id)) app.baseline = app.lastDone;
  app.committedIds.delete(msg.id);
  app.pendingId = null;
  app.serverError = null;
  showMessages();
  app.table.render(app.lastDone, app.previousDone, app.pinned ? pinnedEntry() : null);
  app.spectra.setModes(run.modes, app.pinned?.modes);
  app.spectra.update(run.spectra, app.pinned?.spectra ?? null);
  app.transmissibility.setModes(run.modes, app.pinned?.modes);
  app.transmissibility.update(run.transmissibility, app.pinned?.transmissibility ?? null);
  setStale(false);
  renderModes(run.modes);
  app.schematic.refreshGains();
  setProgress(1, `done in ${Number(msg.wall_time_s ?? 0).toFixed(2)} s`);
  $('run-info').textContent = runInfo(run);
  app.dirty = true;
  hook.runsCompleted += 1;
  hook.lastResultId = msg.id;
}

function runInfo(run) {
  const o = run.result?.outcome;
  const body = $('outcome').querySelector('tbody');
  body.replaceChildren(
    ...Object.entries(o && typeof o === 'object' ? o : {}).map(([k, v]) => {
      const tr = document.createElement('tr');
      const name = document.createElement('td');
      name.textContent = k;
      const value = document.createElement('td');
      value.className = 'mono value';
      value.textContent = typeof v === 'number' ? formatValue(v, 6) : JSON.stringify(v);
      if (typeof v === 'number') value.title = String(v);
      tr.append(name, value);
      return tr;
    }),
  );
  return `${run.totalSamples} samples at ${run.sampleRateHz} Hz · computed in ${Number(run.result?.wall_time_s ?? 0).toFixed(3)} s`;
}

function renderModes(modes) {
  const key = JSON.stringify(modes ?? []);
  if (key === app.modesKey) return;
  app.modesKey = key;
  const body = $('modes').querySelector('tbody');
  body.replaceChildren(
    ...(modes ?? []).map((m) => {
      const tr = document.createElement('tr');
      tr.dataset.mode = m.name;
      const fmt = (v, d) => (typeof v === 'number' ? v.toFixed(d) : '—');
      tr.innerHTML = `<td><span class="swatch ${modeClass(m.name)}"></span></td><td class="mono"></td><td class="mono"></td><td class="mono"></td>`;
      tr.children[0].append(m.name);
      tr.children[1].textContent = fmt(m.natural_frequency_hz, 2);
      tr.children[2].textContent = fmt(m.damped_frequency_hz, 2);
      tr.children[3].textContent = fmt(m.damping_ratio, 3);
      return tr;
    }),
  );
}

/** Dims what still shows the previous run (spectra, indices) while a new one computes. */
function setStale(stale) {
  app.spectra.setStale(stale);
  app.transmissibility.setStale(stale);
  $('indices').classList.toggle('stale', stale);
}

function setProgress(fraction, text) {
  const bar = $('progress-bar');
  // Every chunk and progress message lands here: write only what changes, so that each one
  // does not invalidate the page's style and layout.
  const scale = fraction === null ? 'scaleX(0)' : `scaleX(${Math.max(0, Math.min(1, fraction)).toFixed(3)})`;
  const state = fraction === null ? 'error' : fraction >= 1 ? 'done' : 'running';
  if (bar.style.transform !== scale) bar.style.transform = scale;
  if (bar.dataset.state !== state) bar.dataset.state = state;
  if (text !== null) setText($('progress-text'), text);
}

// ---------------------------------------------------------------- compare

function pinnedEntry() {
  const r = app.pinned;
  return r ? { values: r.result.indices, raw: r.rawIndices } : null;
}

function pin() {
  const done = app.lastDone?.run;
  if (!done) return;
  app.pinned = done;
  app.timePanels.build(true);
  app.spectra.build(true);
  app.spectra.setModes(app.current?.modes, app.pinned.modes);
  app.spectra.update(app.current?.spectra ?? done.spectra, app.pinned.spectra);
  app.transmissibility.build(true);
  app.transmissibility.setModes(app.current?.modes, app.pinned.modes);
  app.transmissibility.update(app.current?.transmissibility ?? done.transmissibility, app.pinned.transmissibility);
  app.table.render(app.lastDone, app.previousDone, pinnedEntry());
  $('unpin').disabled = false;
  refreshSettingsView();
  $('pinned-info').textContent = `A: ${done.query ? done.query.replaceAll('&', ', ') : 'defaults'}. Change the settings to compare; A is grey and dashed.`;
  app.dirty = true;
}

function unpin() {
  app.pinned = null;
  app.timePanels.build(false);
  app.spectra.build(false);
  app.spectra.setModes(app.current?.modes, null);
  if (app.lastDone) app.spectra.update(app.lastDone.run.spectra, null);
  app.transmissibility.build(false);
  app.transmissibility.setModes(app.current?.modes, null);
  if (app.lastDone) app.transmissibility.update(app.lastDone.run.transmissibility, null);
  app.table.render(app.lastDone, app.previousDone, null);
  $('unpin').disabled = true;
  refreshSettingsView();
  $('pinned-info').textContent = 'No run pinned.';
  app.dirty = true;
}

// ---------------------------------------------------------------- drawing

function redrawLoop(nowMs) {
  const run = app.current;
  if (app.dirty && run && redrawDue(run, nowMs)) {
    app.lastRedrawMs = nowMs;
    app.dirty = false;
    if (run.received > 0) app.drawnRunId = run.id;
    const t0 = performance.now();
    app.timePanels.update(run, app.pinned);
    // uPlot draws in a microtask queued by setData; this one runs after those.
    queueMicrotask(() => {
      const dt = performance.now() - t0;
      app.redrawCostMs = app.redrawCostMs > 0 ? 0.7 * app.redrawCostMs + 0.3 * dt : dt;
      hook.stats.redraws += 1;
      hook.stats.redrawMsTotal += dt;
      hook.stats.redrawMsMax = Math.max(hook.stats.redrawMsMax, dt);
    });
    if (run.received > 0) logRun(run.id, 'firstPlottedAt');
    if (run.result) logRun(run.id, 'fullPlottedAt');
  }
  requestAnimationFrame(redrawLoop);
}

/**
 * A finished run, and the first data of a new one, are drawn on the next frame; while a run
 * streams in, redraws are spaced so that they leave the thread free for the socket. While a
 * slider is dragged the runs follow each other quickly and each one's result is drawn, so
 * their first chunks wait for the spacing too rather than blanking the last full plot.
 */
function redrawDue(run, nowMs) {
  if (run.result !== null) return true;
  if (run.id !== app.drawnRunId && !app.gestureOpen) return true;
  const gap = Math.max(STREAM_REDRAW_INTERVAL_MS, app.redrawCostMs / STREAM_REDRAW_DUTY);
  return nowMs - app.lastRedrawMs >= gap;
}

start();

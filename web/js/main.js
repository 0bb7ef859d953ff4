// @ts-check
// The dashboard: settings ↔ URL ↔ runs on the server ↔ plots, table and schematic.
//
// Everything the page shows about the model comes from the server's hello message: the run
// spec's fields (controls, labels, units, ranges, choices), the signals and how they group
// into panels, the indices. The settings are a map from RunSpec field name to value; the URL
// always holds the share link of what is shown (version, the fields that differ from the
// defaults, and the pinned run A, see share-link.js). A committed change pushes a history
// entry, so back/forward walk through earlier settings and re-run them.

import { Connection, closeText, socketUrl } from './connection.js';
import { SpecSchema, sameValue } from './run-spec.js';
import { parseLink, linkQuery, runQuery, describeLink, sameRuns, allowedSuffix, shownPreset } from './share-link.js';
import { RunBuffer } from './run-buffer.js';
import { Controls } from './controls.js';
import { TimePanels } from './time-panels.js';
import { SpectrumPanels, prepareSpectra } from './spectrum-panels.js';
import { TransmissibilityPanels, prepareTransmissibility } from './transmissibility-panels.js';
import { IndexTable } from './index-table.js';
import { Schematic } from './schematic.js';
import { Throttle } from './throttle.js';
import { rawNumberMembers, formatValue, modeMotionText, outcomeRow } from './format.js';
import { modeClass } from './palette.js';
import { RerunButtons } from './rerun-buttons.js';
import { ContactMap, MAP_AXES } from './contact-map.js';
import { setText, setProp, setAttr } from './dom-write.js';
import { state } from './state.js';
import { setDisplayUnits } from './units.js';
import { mountStudies } from './studies/studies-page.js';
import { buildTeaching, openLessonAt, settingsOf, pageSuffix, lessonNotes } from './teaching.js';

/** @typedef {import('./state.js').View} View */
/** @typedef {import('./state.js').DoneRun} DoneRun */
/** @typedef {import('./run-spec.js').Values} Values */
/** @typedef {import('./protocol.js').SpecValue} SpecValue */
/** @typedef {import('./protocol.js').Hello} Hello */
/** @typedef {import('./protocol.js').RunMessage} RunMessage */
/** @typedef {import('./protocol.js').Result} Result */
/** @typedef {import('./protocol.js').Mode} Mode */
/** @typedef {import('./chunk-frame.js').Chunk} Chunk */

/** Shortest gap between two runs sent while a slider is dragged (ms). */
const DRAG_INTERVAL_MS = 120;
/** Shortest gap between two updates of a gesture's history entry (ms); its end writes the last. */
const DRAG_URL_INTERVAL_MS = 1000;
/** Longest wait of a history write for the run it belongs to be drawn (ms). */
const URL_WRITE_WAIT_MS = 1000;
/**
 * Shortest gap between two redraws of the spectra and responses during a gesture (ms). Their
 * sixteen plots cost more to draw than the nine time panels; during a drag they follow at this
 * pace (the time panels at every run), the gesture's last run is drawn in full.
 */
const GESTURE_FREQUENCY_INTERVAL_MS = 400;
/**
 * Shortest gap between two redraws of the time panels while a run streams in (ms). The gap
 * also grows with what a redraw costs (STREAM_REDRAW_DUTY): chunks and the result are handled
 * on the thread that draws, and redrawing nine growing plots on every display frame kept it
 * so busy that a run the server computes in 40 ms was plotted in full only ~450 ms later.
 */
const STREAM_REDRAW_INTERVAL_MS = 60;
/** A run streams in over the run before only once it has taken this long (ms); see redrawDue. */
const STREAM_SHOW_AFTER_MS = 250;
/** Largest share of the main thread that streaming redraws may take (their script part). */
const STREAM_REDRAW_DUTY = 0.15;
/**
 * Longest wait for the clipboard (ms). Browsers may leave `clipboard.writeText` pending for
 * long (a permission prompt, a headless browser): the link is shown and selected meanwhile,
 * and the page says how to copy it by hand once this has passed.
 */
const CLIPBOARD_TIMEOUT_MS = 1500;

/**
 * The element with this id, checked to be of the given type.
 * @template {Element} T
 * @param {string} id
 * @param {{new (...args: any[]): T}} type
 * @returns {T}
 */
function $as(id, type) {
  const el = document.getElementById(id);
  if (!(el instanceof type)) throw new Error(`#${id} is missing or not a ${type.name}`);
  return el;
}

/** @param {string} id */
const $ = (id) => $as(id, HTMLElement);

/** The speed × road class contact map next to the controls (built with the page). @type {ContactMap | null} */
let contactMap = null;
/** The teaching layer (teaching.js), built with the page. @type {import('./teaching.js').Teaching | null} */
let teaching = null;

// --- studies view ---
/** The tab bar and the Studies view (built with the page). @type {ReturnType<typeof mountStudies> | null} */
let studies = null;
/** The Run view's run waits while the Studies view is shown (it runs when the Run tab is picked). */
let runDeferred = false;
/** The Studies view is shown. */
const studiesActive = () => studies?.active() ?? false;

/** @returns {View} */
function view() {
  if (!state.view) throw new Error('the page is not built yet (no hello from the server)');
  return state.view;
}

/** @returns {SpecSchema} */
function schema() {
  if (!state.schema) throw new Error('no schema yet (no hello from the server)');
  return state.schema;
}

/**
 * Test and bench hook (`window.__hddas`): the page's counters (`state.counters`, kept for the
 * hook only) and read-only views of the rest of the state.
 */
const hook = {
  get ready() {
    return state.counters.ready;
  },
  get runsCompleted() {
    return state.counters.runsCompleted;
  },
  get lastResultId() {
    return state.counters.lastResultId;
  },
  get copiedLink() {
    return state.counters.copiedLink;
  },
  get runLog() {
    return state.counters.runLog;
  },
  get stats() {
    return state.counters.stats;
  },
  /**
   * A run is in flight, a link's run A is still to be pinned, the plots have not drawn the
   * latest data yet (the time panels redraw on the next animation frame, the spectra and
   * responses on the frames after), or the URL is still to be written.
   */
  get busy() {
    return state.pendingId !== null || state.restoring !== null || state.dirty || state.frequencyPending !== null || state.urlPending !== null;
  },
  get pendingId() {
    return state.pendingId;
  },
  /** A slider gesture (a drag, or a run of key presses) is open: its history entry is not final. */
  get gestureOpen() {
    return state.gestureOpen;
  },
  get lastSentId() {
    return state.lastSentId;
  },
  /** The server's refusal or failure of the last run, null after a success. */
  serverError: () => state.serverError,
  /** @returns {import('./state.js').PlotDescription[]} */
  describePlots: () =>
    state.view
      ? [...state.view.timePanels.describe(), ...state.view.spectra.describe(), ...state.view.transmissibility.describe()]
      : [],
  plots: () => ({
    time: state.view?.timePanels.plots() ?? [],
    spectra: state.view?.spectra.plots() ?? [],
    transmissibility: state.view?.transmissibility.plots() ?? [],
  }),
  /** The share link's query (without `?`). */
  query: () => (state.schema ? linkQuery(state.schema, state.values, pinnedValues()) + pageSuffix() : ''),
  hello: () => state.hello,
  lastResult: () => state.lastDone?.run.result ?? null,
  lastRawIndices: () => state.lastDone?.raw ?? null,
  lastSpec: () => state.lastDone?.run.spec ?? null,
  lastQuery: () => state.lastDone?.run.query ?? null,
  pinnedSpec: () => state.pinned?.spec ?? null,
  contactMap: () => contactMap?.describe() ?? null,
  /** The Studies view: its study, run status, cells, timing and figure. */
  studies: () => studies?.describe() ?? null,
};
Object.assign(window, { __hddas: hook });

/**
 * @param {number} id
 * @param {string} key
 */
function logRun(id, key) {
  const e = state.counters.runLog.get(id);
  if (e && e[key] === undefined) e[key] = performance.now();
}

// ---------------------------------------------------------------- connection

function start() {
  state.conn = new Connection(socketUrl(location), {
    onHello,
    onMessage,
    onChunk,
    onStatus: (s, close) => {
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
    },
  });
  window.addEventListener('popstate', () => {
    if (!state.view) return;
    // The entry walked to is what the page shows now, not a write still waiting.
    state.urlPending = null;
    loadFromLocation();
    startRuns();
  });
}

/** @param {Hello} msg */
function onHello(msg) {
  if (state.view) {
    // A reconnect: the server is the same program, so keep the page and re-run.
    startRuns();
    contactMap?.retry();
    return;
  }
  state.hello = msg;
  // The display units (mm for metres) of every signal, index and outcome member, as the
  // server's signal table defines them: every panel, table and export reads them (units.js).
  setDisplayUnits(msg);
  state.schema = new SpecSchema(msg.schema);
  state.view = buildPage(msg, state.schema);
  teaching = buildTeaching(hook, state.view, state.schema, {
    open: openPageLink,
    rewriteUrl: () => commitUrl(false),
    linkQuery: () => linkQuery(schema(), state.values, pinnedValues()),
  });
  loadFromLocation();
  state.counters.ready = true;
  startRuns();
}

/**
 * Builds the controls, panels and table from the hello message.
 * @param {Hello} hello
 * @param {SpecSchema} spec
 * @returns {View}
 */
function buildPage(hello, spec) {
  const signals = hello.signals ?? [];
  const panels = hello.panels ?? { time: [], spectra: [], transmissibility: { inputs: [], outputs: [] } };
  const none = new Map();
  const schematic = new Schematic($('schematic'), {
    rollingRadiusM: spec.numberOf(none, 'vehicle.rolling_radius_m', 0.27),
    airGapM: spec.numberOf(none, 'motor.air_gap_m', 0.002),
  });
  schematic.onScale = (motion, ecc) => {
    setText(
      $('anim-scale'),
      `Drawing: wheel to scale; vertical motions ×${formatValue(motion)}; ` +
        `stator offset ×${formatValue(ecc)} against the drawn air gap (the stator would touch the magnets at e = g).`,
    );
  };
  schematic.onTime = (t, avail, total) => setText($('anim-time'), `t = ${t.toFixed(2)} s / ${total.toFixed(1)} s`);
  /** @type {View} */
  const v = {
    controls: new Controls(
      $('controls'),
      spec,
      onControl,
      (error) => {
        state.inputError = error;
        showMessages();
      },
      $('advanced'),
    ),
    timePanels: new TimePanels($('time-panels'), signals, panels.time ?? []),
    spectra: new SpectrumPanels($('spectrum-panels'), signals, panels.spectra ?? []),
    transmissibility: new TransmissibilityPanels($('transmissibility-panels'), signals, panels.transmissibility ?? { inputs: [], outputs: [] }),
    table: new IndexTable($as('indices', HTMLTableElement), hello.indices ?? []),
    schematic,
    throttle: new Throttle(DRAG_INTERVAL_MS, sendDragRun),
    rerun: new RerunButtons(hello.rerun, {
      link: $as('rrd-link', HTMLAnchorElement),
      send: $as('rerun-send', HTMLButtonElement),
      feedback: $('rerun-feedback'),
    }),
  };

  const presetSel = $as('preset', HTMLSelectElement);
  for (const p of hello.presets ?? []) {
    const opt = document.createElement('option');
    opt.value = p.name;
    opt.textContent = p.name;
    opt.title = p.description;
    presetSel.appendChild(opt);
  }
  presetSel.addEventListener('change', () => {
    const p = (hello.presets ?? []).find((x) => x.name === presetSel.value);
    if (!p) return;
    const link = parseLink(spec, p.query ?? '');
    state.pickedPreset = p.name;
    state.values = link.values;
    state.linkNotes = describeLink(spec, link);
    state.restoring = null;
    commitUrl(true);
    v.controls.setValues(state.values);
    refreshSettingsView();
    showMessages();
    sendRun();
  });

  $('pin').addEventListener('click', pin);
  $('unpin').addEventListener('click', unpin);
  $('copy-link').addEventListener('click', copyLink);
  const yLock = $as('y-lock', HTMLInputElement);
  yLock.addEventListener('change', () => {
    v.timePanels.setYLock(yLock.checked);
    v.spectra.setYLock(yLock.checked);
    v.transmissibility.setYLock(yLock.checked);
  });
  const play = $('anim-play');
  play.textContent = schematic.playing ? 'Pause' : 'Play';
  schematic.onPlaying = (playing) => (play.textContent = playing ? 'Pause' : 'Play');
  play.addEventListener('click', () => schematic.setPlaying(!schematic.playing));
  const speed = $as('anim-speed', HTMLSelectElement);
  speed.addEventListener('change', () => schematic.setSpeed(Number(speed.value)));
  schematic.setSpeed(Number(speed.value));
  contactMap = new ContactMap($('contact-map'), $('contact-map-status'));
  // --- studies view ---
  studies = mountStudies({
    indices: hello.indices ?? [],
    baseQuery: () => runQuery(spec, state.values),
    baseSummary: () => {
      const pairs = spec.query(state.values);
      return pairs ? decodeURIComponent(pairs).replaceAll('&', ', ') : `the defaults of run-spec version ${spec.version}`;
    },
    runLink: () => `?${linkQuery(spec, state.values, pinnedValues())}`,
    setBase: (specQuery) => {
      const link = parseLink(spec, `?${specQuery}`);
      state.values = link.values;
      state.linkNotes = describeLink(spec, link);
      v.controls.setValues(state.values);
      refreshSettingsView();
      showMessages();
      runDeferred = true;
    },
    onRunViewShown: () => {
      refreshSettingsView();
      if (runDeferred) startRuns();
    },
  });
  requestAnimationFrame(redrawLoop);
  return v;
}

// ---------------------------------------------------------------- settings and URL

/** Reads the settings (and the pinned run A) from the URL. */
function loadFromLocation() {
  // --- studies view --- (a `view=studies` link is the Studies view's; the Run view keeps its settings)
  if (studies?.fromLocation()) return;
  const spec = schema();
  const link = parseLink(spec, openLessonAt(location.search));
  state.values = link.values;
  state.linkNotes = [...describeLink(spec, link), ...lessonNotes()];
  state.inputError = null;
  state.serverError = null;
  state.gestureOpen = false;
  state.gestureEntry = false;
  if (link.pinned === null) {
    state.restoring = null;
    if (state.pinned) unpin();
  } else if (!state.pinned || spec.query(spec.valuesOfSpec(state.pinned.spec)) !== spec.query(link.pinned)) {
    // A is run first and pinned when its result comes; B runs after it.
    state.restoring = { values: link.pinned, runId: null };
  } else {
    state.restoring = null;
  }
  view().controls.setValues(state.values);
  // A link the page can read whole is rewritten in the page's own form (version first); a link
  // with a problem stays as it was opened, next to the message that names the problem.
  const clean = !link.versionError && link.errors.length === 0 && link.pinnedErrors.length === 0;
  if (clean) {
    const q = `?${linkQuery(spec, link.values, link.pinned)}${pageSuffix()}`;
    if (location.search !== q) history.replaceState({ q }, '', q);
  }
  refreshSettingsView();
  showMessages();
  teaching?.onLocation();
}

/**
 * @param {string} name
 * @param {SpecValue} value
 * @param {'drag' | 'commit'} phase
 */
function onControl(name, value, phase) {
  const v = view();
  setValue(name, value);
  state.linkNotes = [];
  state.serverError = null;
  if (phase === 'drag') {
    v.controls.echo(name, value, state.values);
    state.gestureOpen = true;
    // The run first: writing history costs Chromium ~15 ms (more with a long history).
    v.throttle.push();
    // One history entry per gesture, pushed at its first position that changes the link;
    // later positions update it at most once a second (sendDragRun), the release last.
    if (!state.gestureEntry && location.search !== `?${linkQuery(schema(), state.values, pinnedValues())}${pageSuffix()}`) {
      state.gestureEntry = true;
      state.gestureUrlAt = performance.now();
      commitUrlSoon(true);
    }
    refreshSettingsView();
    showMessages();
  } else {
    const inGesture = state.gestureOpen;
    const entry = state.gestureEntry;
    state.gestureOpen = false;
    state.gestureEntry = false;
    state.dragWaiting = false;
    v.throttle.cancel();
    // The release of a drag often repeats the value already sent; re-run only what is new.
    const q = schema().query(state.values);
    const lastId = state.lastSentId;
    const sameRun =
      lastId !== null && state.lastSentQuery === q && (state.pendingId === lastId || state.lastDone?.run.id === lastId);
    if (!sameRun) sendRun();
    else if (lastId !== null) {
      // The drag's last run already has these settings: it becomes the committed one.
      state.committedIds.add(lastId);
      if (state.lastDone?.run.id === lastId) state.baseline = state.lastDone;
    }
    commitUrlSoon(!inGesture || !entry);
    v.controls.setValues(state.values);
    refreshSettingsView();
    showMessages();
  }
}

/**
 * @param {string} name
 * @param {SpecValue} value
 */
function setValue(name, value) {
  if (sameValue(value, schema().defaultOf(name))) state.values.delete(name);
  else state.values.set(name, value);
}

/** The settings of the pinned run A (or of the A a link asks for), null when none. */
function pinnedValues() {
  if (state.restoring) return state.restoring.values;
  return state.pinned && state.schema ? state.schema.valuesOfSpec(state.pinned.spec) : null;
}

/**
 * Puts the share link in the URL: a new history entry, or an update of the current one.
 * @param {boolean} push
 * @returns {boolean} whether a new entry was pushed
 */
function commitUrl(push) {
  // A write still waiting is folded into this one (a push stays a push).
  if (state.urlPending) push = push || state.urlPending.push;
  state.urlPending = null;
  const spec = schema();
  const q = `?${linkQuery(spec, state.values, pinnedValues())}${pageSuffix()}`;
  if (location.search === q || studiesActive()) return false;
  // The same runs written differently (an old form of the link) are replaced, not pushed.
  const shown = parseLink(spec, settingsOf(location.search));
  const showsSame =
    !shown.versionError && shown.errors.length === 0 && sameRuns(spec, shown, { ...shown, values: state.values, pinned: pinnedValues() });
  if (push && !showsSame) {
    history.pushState({ q }, '', q);
    return true;
  }
  history.replaceState({ q }, '', q);
  return false;
}

/**
 * Puts the share link in the URL once the run it starts has been drawn (or within
 * URL_WRITE_WAIT_MS): Chromium takes 10–30 ms for a history write, which in the input handler
 * delayed the run's first messages by as much. Later calls fold into the waiting write.
 * @param {boolean} push a new history entry (else an update of the current one)
 */
function commitUrlSoon(push) {
  state.urlPending = { push: push || (state.urlPending?.push ?? false) };
  clearTimeout(urlTimer);
  // Nothing to run or draw (a release that repeats the last run, a lost socket): write now.
  if (state.pendingId === null && state.frequencyPending === null && !state.dirty) flushUrl();
  else urlTimer = setTimeout(flushUrl, URL_WRITE_WAIT_MS);
}

/** @type {ReturnType<typeof setTimeout> | undefined} */
let urlTimer;

/** Writes the waiting share link, if any. */
function flushUrl() {
  clearTimeout(urlTimer);
  if (state.urlPending) commitUrl(state.urlPending.push);
}

function shareUrl() {
  return `${location.origin}${location.pathname}?${linkQuery(schema(), state.values, pinnedValues())}${pageSuffix()}`;
}

function refreshSettingsView() {
  const spec = schema();
  const v = view();
  teaching?.onSettings();
  const q = runQuery(spec, state.values);
  setProp($as('share-url', HTMLInputElement), 'value', shareUrl());
  setAttr($('csv-link'), 'href', `api/run.csv?${q}`);
  setAttr($('json-link'), 'href', `api/run?${q}`);
  const pinned = pinnedValues();
  v.rerun.update(spec.version, spec.query(state.values), pinned ? spec.query(pinned) : null);
  const others = new Map([...state.values].filter(([k]) => !MAP_AXES.includes(k)));
  studies?.refreshBase();
  if (!studiesActive()) contactMap?.show(runQuery(spec, others), spec.numberOf(state.values, 'speed_rpm', NaN), String(spec.valueOf(state.values, 'road_class') ?? ''));
  const pairs = spec.query(state.values);
  const presets = presetPairs(spec);
  const chosen = shownPreset(presets, pairs, state.pickedPreset);
  const preset = chosen ? presets.find((p) => p.name === chosen.name) : undefined;
  setProp($as('preset', HTMLSelectElement), 'value', preset ? preset.name : '');
  setText(
    $('preset-description'),
    preset ? preset.description + (chosen?.same.length ? ` (the same settings as ${chosen.same.join(', ')})` : '') : '',
  );
  const shown = new Set(v.controls.names());
  const extra = [...state.values].filter(([k]) => !shown.has(k));
  setText(
    $('extra-fields'),
    extra.length
      ? 'Also set by the link: ' + extra.map(([k, value]) => `${spec.field(k)?.label ?? k} = ${value}${unitSuffix(k)}`).join(', ')
      : '',
  );
}

/** @type {(import('./protocol.js').Preset & {pairs: string})[] | null} the presets with their share pairs, read once */
let presetsRead = null;

/**
 * The presets with their share pairs (refreshSettingsView runs on every input event of a drag).
 * @param {SpecSchema} spec
 */
function presetPairs(spec) {
  presetsRead ??= (state.hello?.presets ?? []).map((p) => ({ ...p, pairs: spec.query(parseLink(spec, p.query ?? '').values) }));
  return presetsRead;
}

/** @param {string} field */
function unitSuffix(field) {
  const unit = state.schema?.field(field)?.unit;
  return unit ? ' ' + unit : '';
}

/**
 * Shows the share link, selected, and copies it. The link is in the box and in the hook at
 * once; the clipboard may take long or never answer, so its wait is bounded and the page says
 * how it went either way.
 */
async function copyLink() {
  const url = shareUrl();
  const box = $as('share-url', HTMLInputElement);
  const feedback = $('copy-feedback');
  box.value = url;
  state.counters.copiedLink = url;
  feedback.textContent = 'Copying…';
  const ok = await copyText(url, box);
  // A later click may have made another link meanwhile: report only on the latest one.
  if (state.counters.copiedLink === url) feedback.textContent = ok ? 'Link copied.' : 'Select the link above and copy it.';
}

/**
 * @param {string} text
 * @param {HTMLInputElement} box holds the text, selected when the clipboard API fails
 * @returns {Promise<boolean>} whether the text is on the clipboard
 */
async function copyText(text, box) {
  /** @type {ReturnType<typeof setTimeout> | undefined} */
  let timer;
  try {
    const timeout = new Promise((_, reject) => {
      timer = setTimeout(() => reject(new Error('clipboard timed out')), CLIPBOARD_TIMEOUT_MS);
    });
    await Promise.race([navigator.clipboard.writeText(text), timeout]);
    return true;
  } catch {
    box.select();
    try {
      return document.execCommand('copy');
    } catch {
      return false;
    }
  } finally {
    clearTimeout(timer);
  }
}

// ---------------------------------------------------------------- messages

function showMessages() {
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

// ---------------------------------------------------------------- runs

/**
 * A run of a gesture in progress (a drag, or keys held on a slider). While the gesture's
 * previous run is still computing it waits for it, then runs the settings as they are then: a
 * run superseded before its result would never be drawn, so a server slower than the drag
 * would leave the panels on the run before the gesture until its end.
 */
function sendDragRun() {
  const pending = state.pendingId;
  if (pending !== null && state.gestureOpen && !state.committedIds.has(pending) && state.restoring === null) {
    state.dragWaiting = true;
  } else {
    state.dragWaiting = false;
    sendRun({ committed: false });
  }
  // The gesture's history entry follows (the first run of a gesture is sent before it exists),
  // at most once a second: Chromium takes ~15–30 ms per history write.
  const now = performance.now();
  if (state.gestureEntry && now - state.gestureUrlAt >= DRAG_URL_INTERVAL_MS) {
    state.gestureUrlAt = now;
    commitUrlSoon(false);
  }
}

/** After a run ends (result or error): the gesture's next run, if one is waiting for it. */
function sendWaitingDragRun() {
  if (!state.dragWaiting) return;
  state.dragWaiting = false;
  if (state.gestureOpen) sendRun({ committed: false });
}

/** Runs what the URL asks for: the link's run A first when it pins one, else run B. */
function startRuns() {
  // --- studies view ---
  runDeferred = studiesActive();
  if (runDeferred) return;
  if (state.restoring) sendRun({ restore: true });
  else sendRun();
}

/**
 * Sends a run: B (the settings), or the pinned run A of a link being restored.
 * @param {{committed?: boolean, restore?: boolean}} [options] `committed` false for the
 *   intermediate runs of a drag: they are compared with the last committed run but do not
 *   become the baseline themselves.
 */
function sendRun({ committed = true, restore = false } = {}) {
  const conn = state.conn;
  const spec = schema();
  if (!conn?.ready) return;
  // Settings changed while a link's A was running: the new run supersedes A, so A stays unpinned.
  if (!restore) state.restoring = null;
  const values = restore && state.restoring ? state.restoring.values : state.values;
  const id = state.nextId++;
  if (restore && state.restoring) state.restoring.runId = id;
  state.pendingId = id;
  state.lastSentId = id;
  state.lastSentQuery = spec.query(values);
  if (committed) state.committedIds.add(id);
  state.counters.runLog.set(id, { sentAt: performance.now(), query: state.lastSentQuery, committed, restore });
  if (state.counters.runLog.size > 200) {
    const oldest = state.counters.runLog.keys().next().value;
    if (oldest !== undefined) state.counters.runLog.delete(oldest);
  }
  conn.send({ type: 'run', id, spec: spec.toSpecJson(values) });
  setProgress(0, restore ? 'queued (run A of the link)' : 'queued');
  // The runs of a gesture follow each other too fast to dim and undim the plots for each.
  if (committed) setStale(true);
}

/**
 * @param {RunMessage} msg
 * @param {string} text
 */
function onMessage(msg, text) {
  if (msg.id !== undefined && msg.id !== state.pendingId) return; // superseded run
  const v = view();
  switch (msg.type) {
    case 'accepted': {
      logRun(msg.id, 'acceptedAt');
      const run = new RunBuffer(msg, (state.hello?.signals ?? []).map((s) => s.name));
      state.current = run;
      v.timePanels.setEvent(null);
      applyModel(String(msg.spec?.model ?? ''));
      // Like the plots, the schematic keeps playing the last complete run until this one is done.
      if (!state.lastDone) v.schematic.setRun(run);
      // The markers stay with the spectra they mark (drawFrequencyPanels), unless the spectra
      // were just emptied for another model.
      if (!state.lastDone || state.lastDone.run.spec?.model !== run.spec?.model) {
        v.spectra.setModes(run.modes, state.pinned?.modes);
        v.transmissibility.setModes(run.modes, state.pinned?.modes);
      }
      renderModes(run.modes);
      setProgress(0, 'running');
      state.dirty = true;
      break;
    }
    case 'queued':
      setProgress(0, `queued (place ${msg.position})`);
      break;
    case 'progress':
      if (state.current?.id === msg.id && state.current.result === null) {
        setProgress(msg.fraction, `t = ${Number(msg.sim_time_s ?? 0).toFixed(2)} s`);
      }
      break;
    case 'result':
      onResult(msg, text);
      break;
    case 'error':
      if (typeof msg.id === 'number') logRun(msg.id, 'errorAt');
      state.pendingId = null;
      setProgress(null, 'error');
      setStale(false);
      if (state.restoring && state.restoring.runId === msg.id) {
        // The link's run A cannot run: say so and show B alone.
        state.restoring = null;
        state.linkNotes = [
          ...state.linkNotes,
          { field: 'pinned', text: `The link’s pinned run A could not run (${msg.kind}): ${msg.message}. Showing this run alone.` },
        ];
        showMessages();
        refreshSettingsView();
        sendRun();
        break;
      }
      state.serverError = msg;
      if (msg.kind === 'spec') contactMap?.refused();
      if (typeof msg.time_s === 'number' && state.current?.id === msg.id) {
        // The run stopped here: its curves end at this instant, marked on every time panel.
        v.timePanels.setEvent({ timeS: msg.time_s, label: `${msg.kind === 'rotor-stator-contact' ? 'contact' : msg.kind} t = ${msg.time_s.toFixed(3)} s` });
      }
      showMessages();
      renderTruth();
      sendWaitingDragRun();
      flushUrl();
      break;
    default:
      break; // "cancelled" and anything newer need nothing here
  }
}

/** @param {Chunk} chunk */
function onChunk(chunk) {
  const run = state.current;
  if (chunk.id !== state.pendingId || run?.id !== chunk.id) return;
  logRun(chunk.id, 'firstChunkAt');
  const entry = state.counters.runLog.get(chunk.id);
  if (entry) entry.lastChunkAt = performance.now();
  run.append(chunk);
  if (run.result === null) setProgress(run.fraction, null);
  state.dirty = true;
}

/**
 * @param {Result} msg
 * @param {string} text the message as it came, for the indices' exact number texts
 */
function onResult(msg, text) {
  const run = state.current;
  if (!run || run.id !== msg.id) return;
  const v = view();
  logRun(msg.id, 'resultAt');
  run.result = msg;
  run.doneAtMs = performance.now();
  run.rawIndices = rawNumberMembers(text, 'indices');
  run.spectra = prepareSpectra(msg.spectra);
  run.transmissibility = prepareTransmissibility(msg.transmissibility);
  if (msg.modes) run.modes = msg.modes;
  // "Change" is against the last committed run before this one: while a slider is dragged
  // every intermediate run compares with where the drag started.
  state.previousDone = state.baseline;
  state.lastDone = { run, values: msg.indices, raw: run.rawIndices };
  if (state.committedIds.has(msg.id)) state.baseline = state.lastDone;
  state.committedIds.delete(msg.id);
  state.pendingId = null;
  state.serverError = null;
  showMessages();
  renderTruth();
  v.table.render(state.lastDone, state.previousDone, pinnedEntry());
  $('indices').classList.remove('stale');
  // The spectra and responses are drawn on the frames after the time panels, one group per
  // frame (redrawLoop): drawn in this task with the time panels, their sixteen plots made one
  // long task per run that cost several display frames in a row while a slider is dragged.
  state.frequencyPending = 'spectra';
  renderModes(run.modes);
  v.schematic.setRun(run);
  teaching?.onResult(run);
  setProgress(1, `done in ${Number(msg.wall_time_s ?? 0).toFixed(2)} s`);
  $('run-info').textContent = runInfo(run);
  state.dirty = true;
  state.counters.runsCompleted += 1;
  state.counters.lastResultId = msg.id;
  if (state.restoring && state.restoring.runId === msg.id) {
    // The link's run A is done: pin it, then run B.
    state.restoring = null;
    pin();
    sendRun();
  }
  sendWaitingDragRun();
}

/** @param {RunBuffer} run */
function runInfo(run) {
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
function renderModes(modes) {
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
  teaching?.onModesTable();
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
function renderTruth() {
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
function setStale(stale) {
  const v = view();
  v.spectra.setStale(stale);
  v.transmissibility.setStale(stale);
  $('indices').classList.toggle('stale', stale);
}

/**
 * @param {number | null} fraction null after an error
 * @param {string | null} text null to keep the text
 */
function setProgress(fraction, text) {
  const bar = $('progress-bar');
  // Every chunk and progress message lands here: write only what changes, so that each one
  // does not invalidate the page's style and layout.
  const scale = fraction === null ? 'scaleX(0)' : `scaleX(${Math.max(0, Math.min(1, fraction)).toFixed(3)})`;
  const s = fraction === null ? 'error' : fraction >= 1 ? 'done' : 'running';
  if (bar.style.transform !== scale) bar.style.transform = scale;
  if (bar.dataset.state !== s) bar.dataset.state = s;
  if (text !== null) setText($('progress-text'), text);
}

// ---------------------------------------------------------------- compare

/**
 * Shows the panels of `model` only (`hello.panels.models`), and empties the spectra and
 * responses when they belong to a run of another model.
 * @param {string} model
 */
function applyModel(model) {
  const v = view();
  const m = state.hello?.panels.models?.[model];
  const because = m ? `${model}: ${m.absent_because}` : model;
  v.timePanels.setPresent(m?.time ?? null, because);
  v.spectra.setPresent(m?.spectra ?? null, because);
  v.transmissibility.setPresent(m?.transmissibility_outputs ?? null, because);
  if (state.shownModel !== null && state.shownModel !== model) {
    v.spectra.clear();
    v.transmissibility.clear();
  }
  state.shownModel = model;
}

/** @returns {import('./index-table.js').IndexValues | null} */
function pinnedEntry() {
  const r = state.pinned;
  return r?.result ? { values: r.result.indices, raw: r.rawIndices ?? {} } : null;
}

function pin() {
  const done = state.lastDone?.run;
  if (!done) return;
  const v = view();
  const spec = schema();
  state.pinned = done;
  v.timePanels.build(true);
  v.spectra.build(true);
  v.spectra.setModes(state.current?.modes, done.modes);
  v.spectra.update(state.current?.spectra ?? done.spectra, done.spectra, { current: state.current?.spectra ? state.current : done, pinned: done });
  v.transmissibility.build(true);
  v.transmissibility.setModes(state.current?.modes, done.modes);
  v.transmissibility.update(state.current?.transmissibility ?? done.transmissibility, done.transmissibility);
  v.table.render(state.lastDone, state.previousDone, pinnedEntry());
  $as('unpin', HTMLButtonElement).disabled = false;
  commitUrl(false);
  refreshSettingsView();
  const pairs = spec.query(spec.valuesOfSpec(done.spec));
  $('pinned-info').textContent = `A: ${pairs ? decodeURIComponent(pairs).replaceAll('&', ', ') : 'defaults'}. Change the settings to compare; A is grey and dashed.`;
  state.dirty = true;
}

function unpin() {
  const v = view();
  state.pinned = null;
  v.timePanels.build(false);
  v.spectra.build(false);
  v.spectra.setModes(state.current?.modes, null);
  if (state.lastDone) v.spectra.update(state.lastDone.run.spectra, null, { current: state.lastDone.run });
  v.transmissibility.build(false);
  v.transmissibility.setModes(state.current?.modes, null);
  if (state.lastDone) v.transmissibility.update(state.lastDone.run.transmissibility, null);
  v.table.render(state.lastDone, state.previousDone, null);
  $as('unpin', HTMLButtonElement).disabled = true;
  commitUrl(false);
  refreshSettingsView();
  $('pinned-info').textContent = 'No run pinned.';
  state.dirty = true;
}

// ---------------------------------------------------------------- drawing

/** @param {number} nowMs */
function redrawLoop(nowMs) {
  const run = state.current;
  const v = state.view;
  if (v && run && !supersededRun(run)) catchUp(v);
  if (v && state.dirty && run && supersededRun(run)) {
    // A run replaced by a newer one before its result: the panels keep what they show.
    state.dirty = false;
  } else if (v && state.dirty && run && redrawDue(run, nowMs)) {
    drawTimePanels(v, run, nowMs);
  } else if (v && state.frequencyPending !== null && (!state.gestureOpen || nowMs - state.frequencyDrawnMs >= GESTURE_FREQUENCY_INTERVAL_MS)) {
    drawFrequencyPanels(v, nowMs);
  }
  requestAnimationFrame(redrawLoop);
}

/**
 * Plots left out during a gesture (off screen) are drawn once it ends, or when they come into
 * view.
 * @param {View} v
 */
function catchUp(v) {
  const time = state.gestureOpen ? v.timePanels.behindInView() : v.timePanels.anyBehind();
  if (time) state.dirty = true;
  const freq = state.gestureOpen
    ? v.spectra.behindInView() || v.transmissibility.behindInView()
    : v.spectra.anyBehind() || v.transmissibility.anyBehind();
  if (freq && state.frequencyPending === null && state.lastDone) state.frequencyPending = 'spectra';
}

/**
 * The spectra (then, on the next frame, the responses) of the last completed run.
 * @param {View} v
 * @param {number} nowMs the animation frame's time
 */
function drawFrequencyPanels(v, nowMs) {
  const done = state.lastDone?.run;
  const pinned = state.pinned;
  if (!done) {
    state.frequencyPending = null;
    return;
  }
  if (state.frequencyPending === 'spectra') {
    v.spectra.setModes(done.modes, pinned?.modes);
    v.spectra.update(done.spectra, pinned?.spectra ?? null, { current: done, pinned }, state.gestureOpen);
    v.spectra.setStale(false);
    state.frequencyPending = 'transmissibility';
  } else {
    v.transmissibility.setModes(done.modes, pinned?.modes);
    v.transmissibility.update(done.transmissibility, pinned?.transmissibility ?? null, state.gestureOpen);
    v.transmissibility.setStale(false);
    state.frequencyPending = null;
    state.frequencyDrawnMs = nowMs;
    flushUrl();
    logRun(done.id, 'allPlottedAt');
  }
}

/**
 * @param {View} v
 * @param {RunBuffer} run
 * @param {number} nowMs the animation frame's time
 */
function drawTimePanels(v, run, nowMs) {
  state.lastRedrawMs = nowMs;
  state.dirty = false;
  if (run.received > 0) state.drawnRunId = run.id;
  const t0 = performance.now();
  // During a gesture only the panels on screen follow each run (the others catch up after).
  v.timePanels.update(run, state.pinned, underlayFor(run), state.gestureOpen);
  // uPlot draws in a microtask queued by setData; this one runs after those.
  queueMicrotask(() => {
    const dt = performance.now() - t0;
    state.redrawCostMs = state.redrawCostMs > 0 ? 0.7 * state.redrawCostMs + 0.3 * dt : dt;
    state.counters.stats.redraws += 1;
    state.counters.stats.redrawMsTotal += dt;
    state.counters.stats.redrawMsMax = Math.max(state.counters.stats.redrawMsMax, dt);
  });
  if (run.received > 0) logRun(run.id, 'firstPlottedAt');
  if (run.result) logRun(run.id, 'fullPlottedAt');
}

/**
 * Whether `run` was replaced by a newer run before it finished (not failed, not cut off): it
 * is never drawn as it stands, the newer run will be.
 * @param {RunBuffer} run
 */
function supersededRun(run) {
  if (run.result !== null || state.pendingId === null || state.pendingId === run.id) return false;
  return state.serverError?.id !== run.id && state.connStatus === 'open';
}

/**
 * The complete run a streaming run is drawn over (time-panels.js): the last completed one,
 * while the new run is in flight on an open socket. A run that failed or was cut off is drawn
 * alone, as far as it came.
 * @param {RunBuffer} run
 * @returns {RunBuffer | null}
 */
function underlayFor(run) {
  if (run.result !== null || state.pendingId !== run.id || state.connStatus !== 'open') return null;
  const done = state.lastDone?.run ?? null;
  return done && done !== run ? done : null;
}

/**
 * A finished run, and the first data of a new one, are drawn on the next frame; while a run
 * streams in, redraws are spaced so that they leave the thread free for the socket. While a
 * slider is dragged (or stepped with keys) the runs follow each other quickly: each one is
 * drawn once, complete, and the panels keep the last complete run until then.
 * @param {RunBuffer} run
 * @param {number} nowMs
 */
function redrawDue(run, nowMs) {
  if (run.result !== null) return true;
  // A run no longer in flight (failed, cut off): drawn at once, as far as it came.
  if (state.pendingId !== run.id) return true;
  if (state.gestureOpen && state.lastDone) return false;
  // Over a complete run, a new one is drawn streaming only once it takes long: a quick run's
  // result comes sooner when no frame is spent on its first chunks (the main thread reads the
  // socket's messages between frames), and its frames would show little more than the run before.
  if (underlayFor(run) && (run.received === 0 || performance.now() - run.startedAtMs < STREAM_SHOW_AFTER_MS)) return false;
  if (run.id !== state.drawnRunId) return true;
  const gap = Math.max(STREAM_REDRAW_INTERVAL_MS, state.redrawCostMs / STREAM_REDRAW_DUTY);
  return nowMs - state.lastRedrawMs >= gap;
}


// ---------------------------------------------------------------- teaching (lessons)

/**
 * Opens a page link (a lesson's step) as a new history entry, as back/forward would walk to it.
 * @param {string} search the link's query, with `?`
 */
function openPageLink(search) {
  state.urlPending = null;
  clearTimeout(urlTimer);
  history.pushState({ q: search }, '', search);
  loadFromLocation();
  startRuns();
}

start();

// @ts-check
// The run flow: sending runs over the websocket (the committed settings, a gesture's runs one
// at a time, a link's pinned run A before B) and taking in what comes back (accepted, queued,
// progress, chunks, the result or an error) into the state the redraw loop draws.

import { RunBuffer } from './run-buffer.js';
import { prepareSpectra } from './spectrum-panels.js';
import { prepareTransmissibility } from './transmissibility-panels.js';
import { rawNumberMembers } from './format.js';
import { state } from './state.js';
import { $, parts, schema, studiesActive, view } from './page-parts.js';
import { logRun, logSent } from './run-log.js';
import { commitUrlSoon, flushUrl } from './url-sync.js';
import { refreshSettingsView } from './settings-view.js';
import { renderModes, renderTruth, runInfo, setProgress, setStale, showMessages } from './page-status.js';
import { pin, pinnedEntry } from './pinning.js';

/** @typedef {import('./protocol.js').RunMessage} RunMessage */
/** @typedef {import('./protocol.js').Result} Result */
/** @typedef {import('./chunk-frame.js').Chunk} Chunk */

/** Shortest gap between two updates of a gesture's history entry (ms); its end writes the last. */
const DRAG_URL_INTERVAL_MS = 1000;

// --- studies view ---
/** The Run view's run waits while the Studies view is shown (it runs when the Run tab is picked). */
let runDeferred = false;

/** The Studies view set the settings: the Run view's run waits for the Run tab. */
export function deferRuns() {
  runDeferred = true;
}

/** The Run view is shown again: runs what waited for it, if anything. */
export function startDeferredRuns() {
  if (runDeferred) startRuns();
}

/**
 * A run of a gesture in progress (a drag, or keys held on a slider). While the gesture's
 * previous run is still computing it waits for it, then runs the settings as they are then: a
 * run superseded before its result would never be drawn, so a server slower than the drag
 * would leave the panels on the run before the gesture until its end.
 */
export function sendDragRun() {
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
export function sendWaitingDragRun() {
  if (!state.dragWaiting) return;
  state.dragWaiting = false;
  if (state.gestureOpen) sendRun({ committed: false });
}

/** Runs what the URL asks for: the link's run A first when it pins one, else run B. */
export function startRuns() {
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
export function sendRun({ committed = true, restore = false } = {}) {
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
  logSent(id, { sentAt: performance.now(), query: state.lastSentQuery, committed, restore });
  conn.send({ type: 'run', id, spec: spec.toSpecJson(values) });
  setProgress(0, restore ? 'queued (run A of the link)' : 'queued');
  // The runs of a gesture follow each other too fast to dim and undim the plots for each.
  if (committed) setStale(true);
}

/**
 * @param {RunMessage} msg
 * @param {string} text
 */
export function onMessage(msg, text) {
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
      if (msg.kind === 'spec') parts.contactMap?.refused();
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
export function onChunk(chunk) {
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
  parts.teaching?.onResult(run);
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

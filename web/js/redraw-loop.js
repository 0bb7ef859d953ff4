// @ts-check
// The redraw loop: on every animation frame, the time panels when a run has new data (spaced
// while a run streams in, so that the socket is read in time), else the spectra and responses
// of the last completed run, one group per frame.

import { state } from './state.js';
import { logRun } from './run-log.js';
import { flushUrl } from './url-sync.js';

/** @typedef {import('./state.js').View} View */
/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */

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

/** Starts redrawing, once the page is built. */
export function startRedrawLoop() {
  requestAnimationFrame(redrawLoop);
}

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

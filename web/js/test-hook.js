// @ts-check
// The test and bench hook, `window.__hddas`: what the browser suite and the latency bench read
// of the page. It only reads; the teaching layer adds its own members (teaching.js).

import { linkQuery } from './share-link.js';
import { pageSuffix } from './teaching.js';
import { state } from './state.js';
import { parts } from './page-parts.js';
import { pinnedValues } from './url-sync.js';

/**
 * Test and bench hook (`window.__hddas`): the page's counters (`state.counters`, kept for the
 * hook only) and read-only views of the rest of the state.
 */
export const hook = {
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
  contactMap: () => parts.contactMap?.describe() ?? null,
  /** The Studies view: its study, run status, cells, timing and figure. */
  studies: () => parts.studies?.describe() ?? null,
};

/** Puts the hook on the page as `window.__hddas`. */
export function installHook() {
  Object.assign(window, { __hddas: hook });
}

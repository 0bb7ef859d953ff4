// @ts-check
// A control moved: the settings change, a run follows (during a drag, at most one per
// interval and one at a time), and the share link follows (one history entry per gesture).

import { sameValue } from './run-spec.js';
import { linkQuery } from './share-link.js';
import { pageSuffix } from './teaching.js';
import { state } from './state.js';
import { schema, view } from './page-parts.js';
import { commitUrlSoon, pinnedValues } from './url-sync.js';
import { refreshSettingsView } from './settings-view.js';
import { showMessages } from './page-status.js';
import { sendRun } from './run-flow.js';

/** @typedef {import('./protocol.js').SpecValue} SpecValue */

/**
 * @param {string} name
 * @param {SpecValue} value
 * @param {'drag' | 'commit'} phase
 */
export function onControl(name, value, phase) {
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

// @ts-check
// Pinning (A/B): the last completed run becomes run A, drawn grey and dashed under every run
// after it, compared with it in the indices table, and named in the share link; unpinning
// removes it.

import { state } from './state.js';
import { $, $as, schema, view } from './page-parts.js';
import { commitUrl } from './url-sync.js';
import { refreshSettingsView } from './settings-view.js';

/**
 * Run A's indices for the table's "vs A" column, null when none is pinned.
 * @returns {import('./index-table.js').IndexValues | null}
 */
export function pinnedEntry() {
  const r = state.pinned;
  return r?.result ? { values: r.result.indices, raw: r.rawIndices ?? {} } : null;
}

/** Pins the last completed run as run A. */
export function pin() {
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

/** Removes run A. */
export function unpin() {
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

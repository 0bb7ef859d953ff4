// @ts-check
// Reading a link into the page: the URL opened, an entry walked to with back/forward, a page
// link opened as a new entry (a lesson's step). The settings and the pinned run A come from the
// link, and the page rewrites a link it reads whole in its own form.

import { parseLink, linkQuery, describeLink } from './share-link.js';
import { openLessonAt, pageSuffix, lessonNotes } from './teaching.js';
import { state } from './state.js';
import { parts, schema, view } from './page-parts.js';
import { dropPendingUrl } from './url-sync.js';
import { refreshSettingsView } from './settings-view.js';
import { showMessages } from './page-status.js';
import { unpin } from './pinning.js';
import { startRuns } from './run-flow.js';

/** Follows back/forward: the entry walked to is read and run. */
export function followHistory() {
  if (!state.view) return;
  // The entry walked to is what the page shows now, not a write still waiting.
  state.urlPending = null;
  loadFromLocation();
  startRuns();
}

/** Reads the settings (and the pinned run A) from the URL. */
export function loadFromLocation() {
  // --- studies view --- (a `view=studies` link is the Studies view's; the Run view keeps its settings)
  if (parts.studies?.fromLocation()) return;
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
  parts.teaching?.onLocation();
}

/**
 * Opens a page link (a lesson's step) as a new history entry, as back/forward would walk to it.
 * @param {string} search the link's query, with `?`
 */
export function openPageLink(search) {
  dropPendingUrl();
  history.pushState({ q: search }, '', search);
  loadFromLocation();
  startRuns();
}

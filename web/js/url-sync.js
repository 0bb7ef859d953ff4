// @ts-check
// The share link in the URL: what it says (the settings, the pinned run A, the page's own part
// such as an open lesson), writing it into history (a new entry or an update of the current
// one, after the run it starts is drawn), and the "Copy link" button. Reading a link into the
// page is navigation.js's.

import { parseLink, linkQuery, sameRuns } from './share-link.js';
import { state } from './state.js';
import { pageSuffix, settingsOf } from './teaching.js';
import { $, $as, schema, studiesActive } from './page-parts.js';

/** Longest wait of a history write for the run it belongs to be drawn (ms). */
const URL_WRITE_WAIT_MS = 1000;
/**
 * Longest wait for the clipboard (ms). Browsers may leave `clipboard.writeText` pending for
 * long (a permission prompt, a headless browser): the link is shown and selected meanwhile,
 * and the page says how to copy it by hand once this has passed.
 */
const CLIPBOARD_TIMEOUT_MS = 1500;

/** The settings of the pinned run A (or of the A a link asks for), null when none. */
export function pinnedValues() {
  if (state.restoring) return state.restoring.values;
  return state.pinned && state.schema ? state.schema.valuesOfSpec(state.pinned.spec) : null;
}

/**
 * Puts the share link in the URL: a new history entry, or an update of the current one.
 * @param {boolean} push
 * @returns {boolean} whether a new entry was pushed
 */
export function commitUrl(push) {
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
export function commitUrlSoon(push) {
  state.urlPending = { push: push || (state.urlPending?.push ?? false) };
  clearTimeout(urlTimer);
  // Nothing to run or draw (a release that repeats the last run, a lost socket): write now.
  if (state.pendingId === null && state.frequencyPending === null && !state.dirty) flushUrl();
  else urlTimer = setTimeout(flushUrl, URL_WRITE_WAIT_MS);
}

/** @type {ReturnType<typeof setTimeout> | undefined} */
let urlTimer;

/** Drops the write that waits, if any: the page opens another link. */
export function dropPendingUrl() {
  state.urlPending = null;
  clearTimeout(urlTimer);
}

/** Writes the waiting share link, if any. */
export function flushUrl() {
  clearTimeout(urlTimer);
  if (state.urlPending) commitUrl(state.urlPending.push);
}

/** The share link of what the page shows, whole (origin and path too). */
export function shareUrl() {
  return `${location.origin}${location.pathname}?${linkQuery(schema(), state.values, pinnedValues())}${pageSuffix()}`;
}

/**
 * Shows the share link, selected, and copies it. The link is in the box and in the hook at
 * once; the clipboard may take long or never answer, so its wait is bounded and the page says
 * how it went either way.
 */
export async function copyLink() {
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

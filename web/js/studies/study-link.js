// @ts-check
// The Studies view's links. A link of the Studies view is
//
//     ?view=studies&study=sweep&speeds_rpm=100,400&dampings_ns_per_m=1200,3600&v=2&seed=3
//
// `view=studies`, then the query `GET /api/study` takes (the study, its parameters, the base
// run spec's share pairs with their version `v`): opening it opens the Studies view and reruns
// that study with the same numbers. After a run the page writes the plan's canonical `query`
// (the server's normalised form) behind `view=studies`. A link without `view` is a Run-view link
// and is read exactly as before (share-link.js); `view=run` is the Run view too.

/** The URL key that names the view. */
export const VIEW_KEY = 'view';
/** The URL key that names the study (also the server's). */
export const STUDY_KEY = 'study';

/** @typedef {'run' | 'studies'} ViewName */

/**
 * @param {string} text
 * @returns {string}
 */
function enc(text) {
  // Commas and the usual safe characters stay readable: `speeds_rpm=100,400`.
  return encodeURIComponent(text).replace(/%2C/gi, ',').replace(/%3B/gi, ';');
}

/**
 * The pairs of a query, in order, decoded (`+` is a space, as URLSearchParams reads it).
 * @param {string} search with or without the leading `?`
 * @returns {[string, string][]}
 */
export function queryPairs(search) {
  return [...new URLSearchParams(search.startsWith('?') ? search.slice(1) : search)];
}

/**
 * Writes pairs as a query (no `?`).
 * @param {Iterable<[string, string]>} pairs
 */
export function writeQuery(pairs) {
  return [...pairs].map(([k, v]) => `${enc(k)}=${enc(v)}`).join('&');
}

/**
 * Which view a location opens, and for the Studies view the query its study runs with.
 * @param {string} search `location.search`
 * @returns {{view: ViewName, study: string | null, query: string}} `query`: the pairs after
 *   `view`, as `GET /api/study` takes them (empty for the Run view)
 */
export function readViewLink(search) {
  const raw = search.startsWith('?') ? search.slice(1) : search;
  const parts = raw.split('&').filter((p) => p !== '');
  const keyOf = (/** @type {string} */ p) => decodePart(p.split('=')[0]);
  const viewPart = parts.find((p) => keyOf(p) === VIEW_KEY);
  const view = viewPart === undefined ? undefined : decodePart(viewPart.slice(viewPart.indexOf('=') + 1));
  if (view !== 'studies' || !viewPart?.includes('=')) return { view: 'run', study: null, query: '' };
  // The rest is kept as written, so that it compares equal to the plan's query it came from.
  const rest = parts.filter((p) => keyOf(p) !== VIEW_KEY);
  const studyPart = rest.find((p) => keyOf(p) === STUDY_KEY);
  const study = studyPart === undefined ? null : decodePart(studyPart.slice(studyPart.indexOf('=') + 1));
  return { view: 'studies', study, query: rest.join('&') };
}

/**
 * A query part decoded as URLSearchParams decodes it (`+` is a space); a malformed escape is
 * kept as it is.
 * @param {string} text
 */
function decodePart(text) {
  try {
    return decodeURIComponent(text.replace(/\+/g, ' '));
  } catch {
    return text;
  }
}

/**
 * The Studies view's link for a study query (`study=…&…`, e.g. the plan's `query`).
 * @param {string} studyQuery
 */
export function studiesLink(studyQuery) {
  const q = studyQuery.startsWith('?') ? studyQuery.slice(1) : studyQuery;
  return q ? `?${VIEW_KEY}=studies&${q}` : `?${VIEW_KEY}=studies`;
}

/**
 * The query a study runs with: the study, its parameters (as typed: lists comma-separated), and
 * the base run spec's share query (`v=…&…`), in that order. Parameters left empty are left out
 * (the server takes its default).
 * @param {string} study
 * @param {[string, string][]} params
 * @param {string} specQuery
 */
export function studyQuery(study, params, specQuery) {
  const own = writeQuery([[STUDY_KEY, study], ...params.filter(([, v]) => v.trim() !== '').map(([k, v]) => /** @type {[string, string]} */ ([k, v.trim()]))]);
  const spec = specQuery.startsWith('?') ? specQuery.slice(1) : specQuery;
  return spec ? `${own}&${spec}` : own;
}

/**
 * Splits a study query into the study, its parameters' texts and the run spec's share query.
 * @param {string} query
 * @param {Iterable<string>} paramNames the study's parameter names (from `/api/studies`)
 * @returns {{study: string | null, params: Map<string, string>, specQuery: string}}
 */
export function splitStudyQuery(query, paramNames) {
  const names = new Set(paramNames);
  /** @type {Map<string, string>} */
  const params = new Map();
  /** @type {[string, string][]} */
  const spec = [];
  let study = null;
  for (const [k, v] of queryPairs(query)) {
    if (k === STUDY_KEY) study = v;
    else if (k === VIEW_KEY) continue;
    else if (names.has(k)) params.set(k, v);
    else spec.push([k, v]);
  }
  return { study, params, specQuery: writeQuery(spec) };
}

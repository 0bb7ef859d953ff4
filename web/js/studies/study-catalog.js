// @ts-check
// The studies the server offers (`GET /api/studies`, docs/protocol.md "Studies"): their types,
// and the words the form shows for a parameter's allowed values. The page keeps no list of
// studies or parameters of its own.

/**
 * @typedef {object} StudyParam
 * @property {string} name
 * @property {string} label
 * @property {string} unit
 * @property {'number' | 'list' | 'choice'} kind
 * @property {number | string | number[] | null} default an empty list: the run spec's own value
 * @property {number | null} [min]
 * @property {number | null} [max]
 * @property {boolean} [integer]
 * @property {number | null} [max_items]
 * @property {string[] | null} [choices]
 * @property {string | null} [own] the run-spec field whose value an empty list stands for
 * @property {string} [description]
 */

/**
 * @typedef {object} StudyInfo
 * @property {string} name
 * @property {string} title
 * @property {string} [figure] the paper's figure numbers
 * @property {string} [description]
 * @property {StudyParam[]} params
 */

/** @typedef {{max_cells?: number, max_seeds?: number, studies: StudyInfo[]}} StudyCatalog */

/**
 * A number in the form's words: whole numbers without decimals, JavaScript's shortest form.
 * @param {number} v
 */
function num(v) {
  return Number.isSafeInteger(v) || Math.abs(v) < 1e15 ? String(v) : v.toExponential();
}

/**
 * What a parameter allows, in words: "50 to 1000 rpm, up to 100 values, whole numbers".
 * @param {StudyParam} p
 */
export function allowedText(p) {
  if (p.kind === 'choice') return `one of ${(p.choices ?? []).join(', ')}`;
  const unit = p.unit ? ` ${p.unit}` : '';
  const parts = [];
  const big = typeof p.max === 'number' && p.max >= Number.MAX_SAFE_INTEGER;
  if (typeof p.min === 'number' && typeof p.max === 'number' && !big) parts.push(`${num(p.min)} to ${num(p.max)}${unit}`);
  else if (typeof p.min === 'number') parts.push(`at least ${num(p.min)}${unit}`);
  if (p.kind === 'list') parts.push(p.max_items ? `up to ${p.max_items} values, comma-separated` : 'comma-separated');
  if (p.integer) parts.push('whole numbers');
  return parts.join(', ');
}

/**
 * A parameter's value as the form shows it: lists comma-separated.
 * @param {unknown} v
 */
export function paramInputText(v) {
  if (Array.isArray(v)) return v.map((x) => String(x)).join(',');
  return v === null || v === undefined ? '' : String(v);
}

/**
 * What an empty list default means (protocol: "the run spec's own value").
 * @param {StudyParam} p
 */
export function emptyMeans(p) {
  if (p.kind !== 'list') return '';
  if (p.own) return `empty: the run spec's ${p.own}`;
  return Array.isArray(p.default) && p.default.length === 0 ? "empty: the run spec's own value" : '';
}

/**
 * The catalog from `/api/studies`, checked for the members the page reads.
 * @param {unknown} body
 * @returns {StudyCatalog}
 */
export function readCatalog(body) {
  const b = /** @type {any} */ (body);
  const list = Array.isArray(b) ? b : b?.studies;
  if (!Array.isArray(list)) throw new Error('GET /api/studies: no `studies` list');
  const studies = list.map((/** @type {any} */ s) => {
    if (typeof s?.name !== 'string' || !Array.isArray(s.params)) throw new Error('GET /api/studies: a study without name or params');
    return /** @type {StudyInfo} */ ({ ...s, title: s.title ?? s.label ?? s.name });
  });
  return { max_cells: b?.max_cells, max_seeds: b?.max_seeds, studies };
}

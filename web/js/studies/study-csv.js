// @ts-check
// The CSV a study downloads, in the command line's form (docs/studies.md): `#` comment lines
// first (`# study: NAME`, `# query: …` the base run spec's share query, `# link: …` the page's
// link that reruns the study, then one `# NAME: VALUE` line per study parameter, lists joined
// by `;` so they never read as columns), then a header row and the rows. Numbers are written
// in JavaScript's shortest round-trip form (`String(x)`): read back, each is the exact f64 the
// server sent; a missing or NaN value is an empty cell.

/**
 * @typedef {object} CsvHead
 * @property {string} study
 * @property {string} query the base run spec's share-link query
 * @property {string} [link] the page's link that reruns the study
 * @property {[string, unknown][]} params the study's parameters, in the server's order
 */

/**
 * One CSV cell.
 * @param {unknown} v
 */
export function csvCell(v) {
  if (v === null || v === undefined) return '';
  // String(-0) is "0": the sign is kept, as Rust writes it.
  if (typeof v === 'number') return Number.isNaN(v) ? '' : Object.is(v, -0) ? '-0' : String(v);
  const s = String(v);
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

/**
 * A parameter's value on its `#` line: lists joined with `;`.
 * @param {unknown} v
 */
export function paramText(v) {
  if (Array.isArray(v)) return v.map((x) => (typeof x === 'number' ? csvCell(x) : String(x))).join(';');
  return v === null || v === undefined ? '' : String(v);
}

/**
 * The comment lines.
 * @param {CsvHead} head
 */
export function csvPreamble(head) {
  let out = `# study: ${head.study}\n# query: ${head.query}\n`;
  if (head.link) out += `# link: ${head.link}\n`;
  for (const [name, value] of head.params) out += `# ${name}: ${paramText(value).replace(/[\r\n]+/g, ' ')}\n`;
  return out;
}

/**
 * The whole CSV document.
 * @param {CsvHead} head
 * @param {string[]} columns
 * @param {unknown[][]} rows
 */
export function csvDocument(head, columns, rows) {
  let out = csvPreamble(head) + columns.map(csvCell).join(',') + '\n';
  for (const r of rows) out += r.map(csvCell).join(',') + '\n';
  return out;
}

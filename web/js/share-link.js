// @ts-check
// Share links that last. Every link the page writes starts with the version of the run-spec
// defaults it was made against (`v=1`), then the fields that differ from those defaults, then,
// when a run A is pinned, A's own pairs percent-encoded as one `pinned=` value (the outer `v`
// applies to both runs):
//
//   ?v=1&damping_ns_per_m=3600&seed=7&pinned=damping_ns_per_m%3D1200
//
// A link without `v` was made before versions existed: it is version 1 (the bare address, with
// no pairs at all, is today's defaults). A link of an older
// version is read against that version's defaults, so it names the run it named when it was
// made; the page says which version it came from and which defaults changed since. A link of
// a version this server does not know is read as the current version, and the page says so.

import { sameValue } from './run-spec.js';

/** @typedef {import('./run-spec.js').SpecSchema} SpecSchema */
/** @typedef {import('./run-spec.js').Values} Values */
/** @typedef {import('./run-spec.js').SpecError} SpecError */
/** @typedef {import('./run-spec.js').DefaultChange} DefaultChange */

export const VERSION_PARAM = 'v';
export const PINNED_PARAM = 'pinned';
/** The version of a link that carries none: every link made before versions existed. */
export const UNVERSIONED = 1;

/**
 * @typedef {object} ParsedLink
 * @property {Values} values run B, against the current defaults
 * @property {Values | null} pinned run A, or null when the link pins none
 * @property {number} version the version the pairs were read with
 * @property {string | null} versionText `v` as the link gives it, null when absent
 * @property {SpecError | null} versionError `v` names no version this server knows
 * @property {DefaultChange[]} changes defaults changed since the link's (older) version
 * @property {SpecError[]} errors bad pairs of run B
 * @property {SpecError[]} pinnedErrors bad pairs of run A
 */

/**
 * Reads a link's query (with or without the leading `?`).
 * @param {SpecSchema} schema
 * @param {string} search
 * @returns {ParsedLink}
 */
export function parseLink(schema, search) {
  const params = new URLSearchParams(search.startsWith('?') ? search.slice(1) : search);
  const versionText = params.get(VERSION_PARAM);
  const known = schema.knownVersions();
  // A link without `v` was made before versions existed; an empty query is no link at all
  // (the page opened at its bare address) and means today's defaults.
  let version = [...params.keys()].length === 0 ? schema.version : UNVERSIONED;
  /** @type {SpecError | null} */
  let versionError = null;
  if (versionText !== null) {
    const n = /^\d+$/.test(versionText.trim()) ? Number(versionText.trim()) : NaN;
    if (known.includes(n)) version = n;
    else {
      version = schema.version;
      versionError = {
        field: VERSION_PARAM,
        value: versionText,
        allowed: known.join(', '),
        message: Number.isInteger(n) && n > schema.version
          ? `version ${n} is newer than this server's run settings (version ${schema.version})`
          : `\`${versionText}\` is not a version of the run settings`,
      };
    }
  }
  if (!known.includes(version)) version = schema.version; // a server that never published v1
  /** @type {[string, string][]} */
  const pairs = [];
  for (const [name, raw] of params) if (name !== VERSION_PARAM && name !== PINNED_PARAM) pairs.push([name, raw]);
  const b = schema.readPairs(pairs, version);
  const pinnedText = params.get(PINNED_PARAM);
  /** @type {Values | null} */
  let pinned = null;
  /** @type {SpecError[]} */
  let pinnedErrors = [];
  if (pinnedText !== null) {
    const a = schema.readPairs(new URLSearchParams(pinnedText), version);
    pinned = a.values;
    pinnedErrors = a.errors;
  }
  return {
    values: b.values,
    pinned,
    version,
    versionText,
    versionError,
    changes: versionError ? [] : schema.defaultChanges(version),
    errors: b.errors,
    pinnedErrors,
  };
}

/**
 * The query of a run for the server's endpoints (`api/run`, `api/run.csv`): version first,
 * then the run's pairs. Never `pinned`.
 * @param {SpecSchema} schema
 * @param {Values} values
 */
export function runQuery(schema, values) {
  const pairs = schema.query(values);
  return `${VERSION_PARAM}=${schema.version}${pairs ? '&' + pairs : ''}`;
}

/**
 * The query of a share link: the run's query, and run A's pairs as `pinned=` when one is
 * pinned (an empty value when A has the defaults).
 * @param {SpecSchema} schema
 * @param {Values} values
 * @param {Values | null} pinned
 */
export function linkQuery(schema, values, pinned) {
  const q = runQuery(schema, values);
  return pinned ? `${q}&${PINNED_PARAM}=${encodeURIComponent(schema.query(pinned))}` : q;
}

/**
 * Whether two links name the same runs (the same B and the same A, or both none).
 * @param {SpecSchema} schema
 * @param {ParsedLink} a
 * @param {ParsedLink} b
 */
export function sameRuns(schema, a, b) {
  return linkQuery(schema, a.values, a.pinned) === linkQuery(schema, b.values, b.pinned);
}

/**
 * What the page says about a link: one line per problem or notice, each with the field it is
 * about (`v`, a field name, or `pinned.<field>` for run A).
 * @param {SpecSchema} schema
 * @param {ParsedLink} link
 * @returns {{field: string, text: string}[]}
 */
export function describeLink(schema, link) {
  const lines = [];
  const e = link.versionError;
  if (e) {
    lines.push({
      field: VERSION_PARAM,
      text:
        `The link sets ${VERSION_PARAM} = “${e.value}”, which cannot be used: ${e.message} (allowed: ${e.allowed}). ` +
        `The rest of the link is read as version ${schema.version}, so the run may differ from the one it was made for.`,
    });
  } else if (link.version !== schema.version) {
    const changed = link.changes.map(
      (c) => `${c.field}: ${valueText(schema, c.field, c.then)} → ${valueText(schema, c.field, c.now)}`,
    );
    lines.push({
      field: VERSION_PARAM,
      text:
        `This link was made with version ${link.version} of the run settings; this server has version ${schema.version}. ` +
        `It is read with version ${link.version}'s defaults, so it runs what it ran then. ` +
        (changed.length ? `Defaults changed since: ${changed.join('; ')}.` : 'No default has changed since.'),
    });
  }
  const bad = [
    ...link.errors.map((err) => ({ field: err.field, text: badPair(schema, err, 'The link') })),
    ...link.pinnedErrors.map((err) => ({ field: `${PINNED_PARAM}.${err.field}`, text: badPair(schema, err, 'The link’s pinned run A') })),
  ];
  if (bad.length <= MAX_BAD_PAIR_LINES) return [...lines, ...bad];
  // Many bad pairs: one summary line, then the first few, so the banner stays a few lines long.
  const names = bad.map((b) => b.field);
  return [
    ...lines,
    {
      field: 'link',
      text:
        `${bad.length} fields of the link cannot be used: ${names.slice(0, SUMMARY_NAMES).join(', ')}, and ${bad.length - SUMMARY_NAMES} more. ` +
        'They run with their defaults. The first ones:',
    },
    ...bad.slice(0, SUMMARY_NAMES),
  ];
}

/**
 * Which preset the selector shows for the current settings: the one the user picked, while
 * the settings still equal it, else the first whose settings they equal (presets with the
 * same settings, such as fig15 and default, then show the first); and the others with the
 * same settings, for the description.
 * @param {{name: string, pairs: string}[]} presets each preset's share pairs, in selector order
 * @param {string} pairs the current settings' share pairs
 * @param {string | null} picked the name the user last picked
 * @returns {{name: string, same: string[]} | null}
 */
export function shownPreset(presets, pairs, picked) {
  const matching = presets.filter((p) => p.pairs === pairs).map((p) => p.name);
  if (matching.length === 0) return null;
  const name = picked !== null && matching.includes(picked) ? picked : matching[0];
  return { name, same: matching.filter((n) => n !== name) };
}

/** Most bad-pair lines shown one by one; more are summarised. */
export const MAX_BAD_PAIR_LINES = 5;
/** Bad pairs named in the summary and shown below it. */
const SUMMARY_NAMES = 3;

/**
 * @param {SpecSchema} schema
 * @param {SpecError} e
 * @param {string} who
 */
function badPair(schema, e, who) {
  const def = schema.defaultOf(e.field);
  return (
    `${who} sets ${e.field} = “${e.value}”, which cannot be used: ${e.message}${allowedSuffix(e)}.` +
    (def !== undefined ? ` Running with the default ${valueText(schema, e.field, def)} instead.` : '')
  );
}

/**
 * " (allowed: …)" unless the message already says it ("… outside the allowed range 50 to 1000 rpm").
 * @param {{message: string, allowed?: string}} e
 */
export function allowedSuffix(e) {
  return e.allowed && !e.message.includes(e.allowed) ? ` (allowed: ${e.allowed})` : '';
}

/**
 * A value with its field's unit, or "(none)" for a field that did not exist.
 * @param {SpecSchema} schema
 * @param {string} field
 * @param {unknown} v
 */
export function valueText(schema, field, v) {
  if (v === undefined) return '(none)';
  const unit = schema.field(field)?.unit;
  return `${String(v)}${unit ? ' ' + unit : ''}`;
}

/**
 * Whether a link changes nothing about the values (used to skip a history entry).
 * @param {Values} a
 * @param {Values} b
 */
export function sameValues(a, b) {
  if (a.size !== b.size) return false;
  for (const [k, v] of a) if (!b.has(k) || !sameValue(v, b.get(k))) return false;
  return true;
}

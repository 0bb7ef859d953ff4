// @ts-check
// Run specs on the page: a flat map from dotted RunSpec field name to value, validated
// against the schema the server sends in its hello message (fields with their types, ranges,
// units, labels and choices; the defaults of the current and of every published version).

/** @typedef {import('./protocol.js').SpecValue} SpecValue */
/** @typedef {import('./protocol.js').SpecJson} SpecJson */
/** @typedef {import('./protocol.js').FieldInfo & { default: SpecValue }} Field */
/** @typedef {Map<string, SpecValue>} Values the fields that differ from the current defaults */

/**
 * A value the page cannot use, in the form of the server's spec errors.
 * @typedef {object} SpecError
 * @property {string} field
 * @property {string} value the text as given
 * @property {string} allowed
 * @property {string} message
 */

/**
 * A default that changed between a published version and the current one.
 * @typedef {object} DefaultChange
 * @property {string} field
 * @property {SpecValue | undefined} then undefined when the field did not exist then
 * @property {SpecValue | undefined} now undefined when the field no longer exists
 */

/** Strict decimal number text; Number() alone would also take "", "0x10" and " 1 ". */
const NUMBER_TEXT = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;
const INTEGER_TEXT = /^\d+$/;

export class SpecSchema {
  /** @param {import('./protocol.js').SchemaInfo} schema */
  constructor(schema) {
    this.raw = schema;
    /** The current version of the run-spec defaults. */
    this.version = schema.version ?? 1;
    this.defaults = schema.defaults ?? {};
    /** @type {Map<string, Field>} every leaf field in declaration order */
    this.fields = new Map();
    for (const f of schema.fields ?? []) {
      const def = f.default !== undefined ? f.default : lookup(this.defaults, f.name);
      if (def !== undefined) this.fields.set(f.name, { ...f, default: def });
    }
    // Fields present in the defaults but not described get a type from their default value.
    for (const [name, def] of flatten(this.defaults)) {
      if (!this.fields.has(name)) {
        const type = typeof def === 'number' ? 'number' : typeof def === 'boolean' ? 'boolean' : 'string';
        this.fields.set(name, { name, type, default: def, unit: '', description: name });
      }
    }
    /** @type {Map<number, Map<string, SpecValue>>} flattened defaults of every published version */
    this.versionDefaults = new Map();
    for (const v of schema.versions ?? []) this.versionDefaults.set(v.version, new Map(flatten(v.defaults)));
    if (!this.versionDefaults.has(this.version)) this.versionDefaults.set(this.version, new Map(flatten(this.defaults)));
  }

  /** @param {string} name */
  field(name) {
    return this.fields.get(name);
  }

  /** @param {string} name */
  defaultOf(name) {
    return this.fields.get(name)?.default;
  }

  /** The versions a link may name, oldest first. */
  knownVersions() {
    return [...this.versionDefaults.keys()].sort((a, b) => a - b);
  }

  /**
   * Defaults that differ between version `version` and the current one, in field order (fields
   * that exist in only one of them included).
   * @param {number} version
   * @returns {DefaultChange[]}
   */
  defaultChanges(version) {
    const then = this.versionDefaults.get(version);
    if (!then || version === this.version) return [];
    /** @type {DefaultChange[]} */
    const changes = [];
    for (const [name, f] of this.fields) {
      const old = then.get(name);
      if (old === undefined || !sameValue(old, f.default)) changes.push({ field: name, then: old, now: f.default });
    }
    for (const [name, old] of then) if (!this.fields.has(name)) changes.push({ field: name, then: old, now: undefined });
    return changes;
  }

  /**
   * The allowed set or range of a field as text, e.g. "200 to 10000 N·s/m".
   * @param {string} name
   */
  allowed(name) {
    const f = this.fields.get(name);
    if (!f) return 'a field of the run spec';
    if (f.type === 'choice') return `one of ${(f.options ?? []).join(', ')}`;
    if (f.type === 'boolean') return 'true or false';
    if (f.type === 'number' || f.type === 'integer') {
      return `${f.min} to ${f.max}${f.unit ? ' ' + f.unit : ''}`;
    }
    return 'text';
  }

  /**
   * Checks one text value for one field, the way a share link or a numeric box gives it.
   * @param {string} name
   * @param {unknown} raw
   * @returns {{value: SpecValue, error?: undefined} | {error: SpecError, value?: undefined}}
   */
  check(name, raw) {
    const text = String(raw).trim();
    const f = this.fields.get(name);
    /** @param {string} message */
    const err = (message) => ({ error: { field: name, value: text, allowed: this.allowed(name), message } });
    if (!f) return err(`unknown field \`${name}\``);
    switch (f.type) {
      case 'number': {
        if (!NUMBER_TEXT.test(text)) return err(`\`${text}\` is not a number`);
        const v = Number(text);
        if (!Number.isFinite(v)) return err(`\`${text}\` is not a finite number`);
        if (outside(v, f)) return err(`${v} is outside the allowed range ${this.allowed(name)}`);
        return { value: v };
      }
      case 'integer': {
        if (!INTEGER_TEXT.test(text)) return err(`\`${text}\` is not a whole number`);
        const v = Number(text);
        if (!Number.isSafeInteger(v)) return err(`\`${text}\` is too large`);
        if (outside(v, f)) return err(`${v} is outside the allowed range ${this.allowed(name)}`);
        return { value: v };
      }
      case 'choice':
        if (!(f.options ?? []).includes(text)) return err(`\`${text}\` is not ${this.allowed(name)}`);
        return { value: text };
      case 'boolean':
        if (text === 'true' || text === '1') return { value: true };
        if (text === 'false' || text === '0') return { value: false };
        return err(`\`${text}\` is not true or false`);
      default:
        return { value: text };
    }
  }

  /**
   * Reads `name=value` pairs made against the defaults of `version` into values against the
   * current defaults: the run starts from that version's defaults, so a pair a link left out
   * because it was a default then keeps the value it had then. Bad pairs are reported and
   * left out, so the rest still applies.
   * @param {Iterable<[string, string]>} pairs
   * @param {number} [version] a version from knownVersions(); the current one by default
   * @returns {{values: Values, errors: SpecError[]}}
   */
  readPairs(pairs, version = this.version) {
    /** @type {Values} */
    const values = new Map();
    /** @type {SpecError[]} */
    const errors = [];
    for (const change of this.defaultChanges(version)) {
      if (change.then !== undefined && this.fields.has(change.field)) values.set(change.field, change.then);
    }
    /** @type {Map<string, string[]>} every value each name is given */
    const given = new Map();
    for (const [name, raw] of pairs) given.set(name, [...(given.get(name) ?? []), raw]);
    for (const [name, raws] of given) {
      if (raws.length > 1) {
        // Which of the values the link meant is unknown: refuse the field, naming it.
        const list = raws.join(', ');
        errors.push({ field: name, value: list, allowed: 'one value per field', message: `the link gives ${name} ${raws.length} times (${list}); give it once` });
        continue;
      }
      const r = this.check(name, raws[0]);
      if (r.error) errors.push(r.error);
      else values.set(name, r.value);
    }
    for (const [name, v] of values) if (sameValue(v, this.defaultOf(name))) values.delete(name);
    return { values, errors };
  }

  /**
   * Share pairs: the fields that differ from the current defaults, in field order, percent-
   * encoded, numbers in their shortest round-trip form. No version (see share-link.js).
   * @param {Values} values
   */
  query(values) {
    const parts = [];
    for (const name of this.fields.keys()) {
      const v = values.get(name);
      if (v === undefined || sameValue(v, this.defaultOf(name))) continue;
      parts.push(`${encodeURIComponent(name)}=${encodeURIComponent(String(v))}`);
    }
    return parts.join('&');
  }

  /**
   * Partial nested RunSpec JSON of the fields that differ from the defaults.
   * @param {Values} values
   * @returns {SpecJson}
   */
  toSpecJson(values) {
    /** @type {SpecJson} */
    const out = {};
    for (const [name, v] of values) {
      if (sameValue(v, this.defaultOf(name))) continue;
      setDotted(out, name, v);
    }
    return out;
  }

  /**
   * The full nested spec the values stand for: the current defaults with the values set.
   * @param {Values} values
   * @returns {SpecJson}
   */
  fullSpec(values) {
    /** @type {SpecJson} */
    const out = structuredClone(this.defaults);
    for (const [name, v] of values) setDotted(out, name, v);
    return out;
  }

  /**
   * The values of a full spec (as the server echoes it in `accepted`): its fields that differ
   * from the current defaults.
   * @param {SpecJson} spec
   * @returns {Values}
   */
  valuesOfSpec(spec) {
    /** @type {Values} */
    const values = new Map();
    for (const [name, v] of flatten(spec)) {
      if (this.fields.has(name) && !sameValue(v, this.defaultOf(name))) values.set(name, v);
    }
    return values;
  }

  /**
   * Current value of a field: the given one, else the default.
   * @param {Values} values
   * @param {string} name
   */
  valueOf(values, name) {
    return values.get(name) ?? this.defaultOf(name);
  }

  /**
   * Current value of a numeric field, or `fallback` when it is not a number.
   * @param {Values} values
   * @param {string} name
   * @param {number} fallback
   */
  numberOf(values, name, fallback) {
    const v = this.valueOf(values, name);
    return typeof v === 'number' ? v : fallback;
  }
}

/**
 * @param {number} v
 * @param {Field} f
 */
function outside(v, f) {
  return (f.min !== undefined && v < f.min) || (f.max !== undefined && v > f.max);
}

/**
 * @param {unknown} a
 * @param {unknown} b
 */
export function sameValue(a, b) {
  return a === b || (typeof a === 'number' && typeof b === 'number' && Number.isNaN(a) && Number.isNaN(b));
}

/**
 * The value at a dotted path of a nested spec.
 * @param {SpecJson} root
 * @param {string} dotted
 * @returns {SpecValue | undefined}
 */
export function lookup(root, dotted) {
  /** @type {SpecValue | SpecJson | undefined} */
  let v = root;
  for (const key of dotted.split('.')) {
    if (v == null || typeof v !== 'object') return undefined;
    v = v[key];
  }
  return v !== null && typeof v === 'object' ? undefined : v;
}

/**
 * @param {SpecJson} root
 * @param {string} dotted
 * @param {SpecValue} value
 */
function setDotted(root, dotted, value) {
  const keys = dotted.split('.');
  let node = root;
  for (const k of keys.slice(0, -1)) {
    const next = node[k];
    if (next !== null && typeof next === 'object') node = next;
    else node = node[k] = {};
  }
  node[keys[keys.length - 1]] = value;
}

/**
 * The leaves of a nested spec as [dotted name, value] (lists, which no link sets, left out).
 * @param {SpecJson | undefined} obj
 * @param {string} [prefix]
 * @returns {Generator<[string, SpecValue]>}
 */
export function* flatten(obj, prefix = '') {
  for (const [k, v] of Object.entries(obj ?? {})) {
    const name = prefix ? `${prefix}.${k}` : k;
    if (Array.isArray(v)) continue; // not a leaf a link or a control can set
    if (v !== null && typeof v === 'object') yield* flatten(v, name);
    else yield [name, v];
  }
}

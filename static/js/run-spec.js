// Run specs on the page: a flat map from dotted RunSpec field name to value, validated
// against the schema the server sends in its hello message (defaults, ranges, units, choices).

/** Strict decimal number text; Number() alone would also take "", "0x10" and " 1 ". */
const NUMBER_TEXT = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;
const INTEGER_TEXT = /^\d+$/;

export class SpecSchema {
  /** @param {{defaults: object, fields: object[]}} schema */
  constructor(schema) {
    this.raw = schema;
    this.defaults = schema.defaults ?? {};
    this.fields = new Map();
    for (const f of schema.fields ?? []) {
      const def = f.default !== undefined ? f.default : lookup(this.defaults, f.name);
      this.fields.set(f.name, { ...f, default: def });
    }
    // Fields present in the defaults but not described get a type from their default value.
    for (const [name, def] of flatten(this.defaults)) {
      if (!this.fields.has(name)) {
        const type = typeof def === 'number' ? 'number' : typeof def === 'boolean' ? 'boolean' : 'string';
        this.fields.set(name, { name, type, default: def, unit: '', description: name });
      }
    }
  }

  field(name) {
    return this.fields.get(name);
  }

  defaultOf(name) {
    return this.fields.get(name)?.default;
  }

  /** The allowed set or range of a field as text, e.g. "200 ..= 10000 N·s/m". */
  allowed(name) {
    const f = this.fields.get(name);
    if (!f) return 'a field of the run spec';
    if (f.type === 'choice') return `one of ${f.options.join(', ')}`;
    if (f.type === 'boolean') return 'true or false';
    if (f.type === 'number' || f.type === 'integer') {
      return `${f.min} ..= ${f.max}${f.unit ? ' ' + f.unit : ''}`;
    }
    return 'text';
  }

  /**
   * Checks one text value for one field, the way a share link or a numeric box gives it.
   * @returns {{value:any}|{error:{field:string,value:string,allowed:string,message:string}}}
   */
  check(name, raw) {
    const text = String(raw).trim();
    const f = this.fields.get(name);
    const err = (message) => ({ error: { field: name, value: text, allowed: this.allowed(name), message } });
    if (!f) return err(`unknown field \`${name}\``);
    switch (f.type) {
      case 'number': {
        if (!NUMBER_TEXT.test(text)) return err(`\`${text}\` is not a number`);
        const v = Number(text);
        if (!Number.isFinite(v)) return err(`\`${text}\` is not a finite number`);
        if (v < f.min || v > f.max) return err(`${v} is outside the allowed range ${this.allowed(name)}`);
        return { value: v };
      }
      case 'integer': {
        if (!INTEGER_TEXT.test(text)) return err(`\`${text}\` is not a whole number`);
        const v = Number(text);
        if (!Number.isSafeInteger(v)) return err(`\`${text}\` is too large`);
        if (v < f.min || v > f.max) return err(`${v} is outside the allowed range ${this.allowed(name)}`);
        return { value: v };
      }
      case 'choice':
        if (!f.options.includes(text)) return err(`\`${text}\` is not ${this.allowed(name)}`);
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
   * Reads a query string (share link) into values. Bad pairs are reported and left out, so the
   * rest of the link still applies.
   * @returns {{values: Map<string, any>, errors: object[]}}
   */
  parseQuery(search) {
    const values = new Map();
    const errors = [];
    const params = new URLSearchParams(search.startsWith('?') ? search.slice(1) : search);
    for (const [name, raw] of params) {
      const r = this.check(name, raw);
      if (r.error) errors.push(r.error);
      else values.set(name, r.value);
    }
    return { values, errors };
  }

  /** Canonical share query: the fields that differ from the defaults, in schema order. */
  query(values) {
    const parts = [];
    for (const name of this.fields.keys()) {
      if (!values.has(name)) continue;
      const v = values.get(name);
      if (sameValue(v, this.defaultOf(name))) continue;
      parts.push(`${encodeURIComponent(name)}=${encodeURIComponent(String(v))}`);
    }
    return parts.join('&');
  }

  /** Partial nested RunSpec JSON of the fields that differ from the defaults. */
  toSpecJson(values) {
    const out = {};
    for (const [name, v] of values) {
      if (sameValue(v, this.defaultOf(name))) continue;
      const keys = name.split('.');
      let node = out;
      for (const k of keys.slice(0, -1)) node = node[k] ??= {};
      node[keys[keys.length - 1]] = v;
    }
    return out;
  }

  /** Current value of a field: the given one, else the default. */
  valueOf(values, name) {
    return values.has(name) ? values.get(name) : this.defaultOf(name);
  }
}

export function sameValue(a, b) {
  return a === b || (typeof a === 'number' && typeof b === 'number' && Number.isNaN(a) && Number.isNaN(b));
}

export function lookup(root, dotted) {
  let v = root;
  for (const key of dotted.split('.')) {
    if (v == null || typeof v !== 'object') return undefined;
    v = v[key];
  }
  return v;
}

function* flatten(obj, prefix = '') {
  for (const [k, v] of Object.entries(obj ?? {})) {
    const name = prefix ? `${prefix}.${k}` : k;
    if (v !== null && typeof v === 'object' && !Array.isArray(v)) yield* flatten(v, name);
    else yield [name, v];
  }
}

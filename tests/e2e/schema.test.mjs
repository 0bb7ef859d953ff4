// @ts-check
// The run spec's JSON Schema as generic tools read it, fetched from a real `hddas serve`:
// Ajv (draft 2020-12, strict mode, told the extension keywords the schema declares in
// `x-keywords`) compiles it and accepts every frozen run-spec version; the single-field specs
// that a rule between fields refuses are refused by the schema too, and the server's error
// repeats that rule's words; and react-jsonschema-form's own utilities (@rjsf/utils with its
// Ajv 8 validator) build a form from it: every field typed, titled, with a default in its
// range, every choice titled.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { Ajv2020 } from 'ajv/dist/2020.js';
import { customizeValidator } from '@rjsf/validator-ajv8';
import { getDefaultFormState, optionsList, retrieveSchema } from '@rjsf/utils';
import { startServer, ROOT } from './harness.mjs';

/** @type {{url: string, stop: () => Promise<void>} | null} */
let server = null;
/** @type {any} */
let schema = null;

before(async () => {
  server = await startServer();
  const res = await fetch(new URL('api/schema', server.url));
  assert.equal(res.status, 200);
  schema = await res.json();
});
after(async () => {
  await server?.stop();
});

/** Ajv 2020 in strict mode, told the keywords the schema declares (and nothing else). */
function strictAjv() {
  const ajv = new Ajv2020({ strict: true, allErrors: true });
  for (const [keyword, metaSchema] of Object.entries(schema['x-keywords'])) ajv.addKeyword({ keyword, metaSchema });
  return ajv;
}

/** The frozen run-spec versions, `core/spec-versions/v<N>.json`. */
function frozenVersions() {
  const dir = join(ROOT, 'core', 'spec-versions');
  return readdirSync(dir)
    .filter((f) => /^v\d+\.json$/.test(f))
    .map((f) => ({ name: f, spec: JSON.parse(readFileSync(join(dir, f), 'utf8')) }));
}

/**
 * A spec object with one field set by its dotted name, nested as the JSON form nests it.
 * @param {string} dotted @param {unknown} value
 */
function nested(dotted, value) {
  return dotted.split('.').reduceRight((inner, key) => ({ [key]: inner }), /** @type {any} */ (value));
}

test('Ajv 2020 in strict mode compiles the schema once its declared x- keywords are added', () => {
  assert.equal(schema.$schema, 'https://json-schema.org/draft/2020-12/schema');
  // Without the declarations strict mode refuses the schema: the keywords are really checked.
  assert.throws(() => new Ajv2020({ strict: true }).compile(schema), /unknown keyword/);
  const validate = strictAjv().compile(schema);
  assert.equal(validate({}), true, JSON.stringify(validate.errors));
  // Every x- keyword the schema uses is declared.
  /** @type {Set<string>} */
  const used = new Set();
  /** @param {unknown} node @param {string} key */
  const walk = (node, key) => {
    if (Array.isArray(node)) node.forEach((n) => walk(n, key));
    else if (node && typeof node === 'object' && key !== 'x-keywords' && key !== 'x-rules') {
      for (const [k, v] of Object.entries(node)) {
        if (k.startsWith('x-')) used.add(k);
        walk(v, k);
      }
    }
  };
  walk(schema, '');
  for (const k of used) assert.ok(k in schema['x-keywords'], `${k} is used but not declared`);
});

test('every frozen run-spec version validates, and bad specs do not', () => {
  const validate = strictAjv().compile(schema);
  const versions = frozenVersions();
  assert.ok(versions.length >= 5, `${versions.length} frozen versions`);
  for (const { name, spec } of versions) assert.equal(validate(spec), true, `${name}: ${JSON.stringify(validate.errors)}`);
  for (const bad of [{ damping_ns_per_m: 99999 }, { model: 'hdd' }, { seed: 1.5 }, { dampin: 3 }, { vehicle: { sprung_mass_kg: -1 } }]) {
    assert.equal(validate(bad), false, JSON.stringify(bad));
  }
});

test('the single-field specs a rule between fields refuses are refused by the schema, in the rule the server names', async () => {
  const validate = strictAjv().compile(schema);
  const rules = new Map(schema['x-rules'].map((/** @type {{id: string, text: string}} */ r) => [r.id, r]));
  const cases = [
    ['duration_s', 0.5, 3],
    ['transient_s', 30, 9.5],
    ['dynamic_eccentricity_mm', 0.5, 0.3],
    ['motor.coil_pitch_slots', 60, 24],
    ['motor.air_gap_m', 0.0002, 0.0004],
    ['duration_s', 1, 2.5],
  ];
  for (const [name, refused, kept] of cases) {
    const spec = nested(String(name), refused);
    assert.equal(validate(spec), false, `the schema accepts ${JSON.stringify(spec)}`);
    // The failing condition names its rule (`x-rule` on the allOf entry).
    const failed = (validate.errors ?? []).map((e) => e.schemaPath.match(/^#\/allOf\/(\d+)\//)?.[1]).filter((i) => i !== undefined);
    assert.ok(failed.length > 0, `${name}: ${JSON.stringify(validate.errors)}`);
    const ruleIds = failed.map((i) => schema.allOf[Number(i)]['x-rule']);
    // The server refuses the same spec for that rule, repeating its words.
    const res = await fetch(new URL(`api/run?v=${schema['x-version']}&${name}=${refused}`, server?.url));
    assert.equal(res.status, 400);
    const { error } = await res.json();
    assert.equal(error.field, name, JSON.stringify(error));
    assert.ok(ruleIds.includes(error.rule), `${name}: schema ${ruleIds}, server ${error.rule}`);
    assert.ok(error.message.includes(rules.get(error.rule).text), error.message);
    // The nearest value the rule allows passes both.
    const ok = nested(String(name), kept);
    assert.equal(validate(ok), true, `${JSON.stringify(ok)}: ${JSON.stringify(validate.errors)}`);
  }
  // A spec that gives both fields is the server's to judge: the schema's conditions assume
  // the defaults only for the fields left out.
  assert.equal(validate({ duration_s: 1, transient_s: 0.5 }), true);
});

test('the suggestions offer no value the defaults refuse', () => {
  const validate = strictAjv().compile(schema);
  /** @type {[string, any][]} */
  const props = Object.entries(schema.properties);
  for (const [name, p] of props) {
    for (const s of p['x-suggestions'] ?? []) assert.equal(validate({ [name]: s }), true, `${name} suggests ${s}: ${JSON.stringify(validate.errors)}`);
  }
});

test('react-jsonschema-form builds a form from it: every field typed, titled, defaulted in range, every choice titled', () => {
  const validator = customizeValidator({ AjvClass: Ajv2020 });
  // The form's initial data is today's default spec, exactly the frozen file of the schema's version.
  const formData = getDefaultFormState(validator, schema, {}, schema);
  const current = frozenVersions().find((v) => v.name === `v${schema['x-version']}.json`);
  if (current) assert.deepEqual(formData, current.spec);
  assert.deepEqual(validator.validateFormData(formData, schema).errors, []);
  let fields = 0;
  let choices = 0;
  /** @param {any} object @param {string} path */
  const walk = (object, path) => {
    for (const [key, raw] of Object.entries(object.properties)) {
      const name = path ? `${path}.${key}` : key;
      const p = retrieveSchema(validator, /** @type {any} */ (raw), schema, undefined);
      assert.ok(typeof p.title === 'string' && p.title.length > 0, `${name}: no title`);
      assert.ok(typeof p.description === 'string' && p.description.length > 0, `${name}: no description`);
      const unit = /** @type {any} */ (raw)['x-unit'];
      if (unit) assert.ok(p.description.includes(unit), `${name}: the help does not name its unit ${unit}`);
      assert.ok(['number', 'integer', 'string', 'boolean', 'object'].includes(/** @type {string} */ (p.type)), `${name}: type ${p.type}`);
      if (p.type === 'object') {
        walk(p, name);
        continue;
      }
      fields += 1;
      assert.ok(p.default !== undefined, `${name}: no default`);
      if (p.type === 'number' || p.type === 'integer') {
        assert.ok(typeof p.minimum === 'number' && typeof p.maximum === 'number', `${name}: no range`);
        assert.ok(p.minimum <= p.default && p.default <= p.maximum, `${name}: default ${p.default} outside ${p.minimum}..${p.maximum}`);
        if (p.type === 'integer') assert.ok(Number.isInteger(p.default), `${name}`);
      }
      if (p.type === 'string') {
        const options = optionsList(p) ?? [];
        assert.ok(options.length >= 2, `${name}: ${options.length} choices`);
        for (const o of options) {
          assert.ok(o.label && o.label !== o.value, `${name}: choice ${o.value} has no title of its own`);
          assert.ok(o.schema?.description, `${name}: choice ${o.value} has no description`);
          choices += 1;
        }
        assert.ok(options.some((o) => o.value === p.default), `${name}: default ${p.default} is no choice`);
      }
    }
  };
  walk(schema, '');
  assert.ok(fields > 60 && choices > 20, `${fields} fields, ${choices} choices`);
});

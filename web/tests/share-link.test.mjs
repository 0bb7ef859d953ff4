// @ts-check
// Share links that last: the version goes first, a link without one is version 1, an older
// version's link still names the run it named, unknown versions are reported, and a pinned
// run A travels with the link. Against schemas of the server's form, one of them a fake
// second version in which a default changed.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { SpecSchema } from '../js/run-spec.js';
import { parseLink, linkQuery, runQuery, describeLink, sameRuns } from '../js/share-link.js';

/** @type {import('../js/protocol.js').FieldInfo[]} */
const FIELDS = [
  { name: 'speed_rpm', type: 'number', min: 50, max: 1000, unit: 'rpm', control: 'slider' },
  { name: 'damping_ns_per_m', type: 'number', min: 200, max: 10000, unit: 'N·s/m', control: 'slider' },
  { name: 'vehicle.sprung_mass_kg', type: 'number', min: 50, max: 2000, unit: 'kg' },
  { name: 'seed', type: 'integer', min: 0, max: 2 ** 53 - 1, unit: '', control: 'select', suggestions: [0, 1, 2] },
  { name: 'road_class', type: 'choice', options: ['A', 'B', 'C'], control: 'select' },
];
const V1 = { speed_rpm: 500, damping_ns_per_m: 2300, seed: 1, road_class: 'B', vehicle: { sprung_mass_kg: 320 } };
/** Version 2: the damping default went from 2300 to 2500 N·s/m and the sprung mass from 320 to 300 kg. */
const V2 = { speed_rpm: 500, damping_ns_per_m: 2500, seed: 1, road_class: 'B', vehicle: { sprung_mass_kg: 300 } };

/** The schema as a server with only version 1 sends it. */
const one = new SpecSchema({ version: 1, defaults: V1, fields: FIELDS, versions: [{ version: 1, defaults: V1 }] });
/** The same fields after version 2 changed two defaults; version 1 is still published. */
const two = new SpecSchema({
  version: 2,
  defaults: V2,
  fields: FIELDS,
  versions: [
    { version: 1, defaults: V1 },
    { version: 2, defaults: V2 },
  ],
});

test('every link starts with the version; the default run is ?v=1', () => {
  assert.equal(linkQuery(one, new Map(), null), 'v=1');
  assert.equal(runQuery(one, new Map([['seed', 4], ['damping_ns_per_m', 3000]])), 'v=1&damping_ns_per_m=3000&seed=4');
  assert.equal(linkQuery(two, new Map([['seed', 4]]), null), 'v=2&seed=4');
  const link = parseLink(one, '?v=1&damping_ns_per_m=3000&seed=4');
  assert.equal(link.version, 1);
  assert.deepEqual([...link.values], [['damping_ns_per_m', 3000], ['seed', 4]]);
  assert.deepEqual(describeLink(one, link), [], 'a current link needs no word');
});

test('a link without v is version 1', () => {
  const link = parseLink(one, '?damping_ns_per_m=3000&seed=4');
  assert.equal(link.version, 1);
  assert.equal(link.versionText, null);
  assert.equal(link.versionError, null);
  assert.equal(linkQuery(one, link.values, link.pinned), 'v=1&damping_ns_per_m=3000&seed=4');
  // On a server at version 2 it is read with version 1's defaults too.
  const later = parseLink(two, '?seed=4');
  assert.equal(later.version, 1);
  assert.deepEqual(two.fullSpec(later.values), one.fullSpec(parseLink(one, '?seed=4').values));
});

test('after a default changed, a v1 link gives the same full spec as before the change', () => {
  for (const q of ['v=1', 'v=1&seed=3', 'v=1&damping_ns_per_m=3000&seed=3', 'v=1&vehicle.sprung_mass_kg=258.6', 'seed=3&speed_rpm=700']) {
    const before = one.fullSpec(parseLink(one, q).values);
    const after = two.fullSpec(parseLink(two, q).values);
    assert.deepEqual(after, before, q);
  }
  // The defaults it left out then are written out now, against version 2's defaults.
  const link = parseLink(two, 'v=1&seed=3');
  assert.equal(linkQuery(two, link.values, null), 'v=2&damping_ns_per_m=2300&vehicle.sprung_mass_kg=320&seed=3');
  // A value the link set to what is now the default is left out, and still runs the same.
  const same = parseLink(two, 'v=1&damping_ns_per_m=2500');
  assert.equal(linkQuery(two, same.values, null), 'v=2&vehicle.sprung_mass_kg=320');
  assert.deepEqual(two.fullSpec(same.values), one.fullSpec(parseLink(one, 'v=1&damping_ns_per_m=2500').values));
  // The same pairs read as the current version name another run: the link's version matters.
  assert.notDeepEqual(two.fullSpec(parseLink(two, 'v=2&seed=3').values), one.fullSpec(parseLink(one, 'v=1&seed=3').values));
});

test('an older link says which version it came from and what changed since', () => {
  const link = parseLink(two, 'v=1&seed=3');
  assert.deepEqual(link.changes, [
    { field: 'damping_ns_per_m', then: 2300, now: 2500 },
    { field: 'vehicle.sprung_mass_kg', then: 320, now: 300 },
  ]);
  const lines = describeLink(two, link);
  assert.equal(lines.length, 1);
  assert.equal(lines[0].field, 'v');
  assert.match(lines[0].text, /made with version 1\b/);
  assert.match(lines[0].text, /this server has version 2/);
  assert.match(lines[0].text, /damping_ns_per_m: 2300 N·s\/m → 2500 N·s\/m/);
  assert.match(lines[0].text, /vehicle\.sprung_mass_kg: 320 kg → 300 kg/);
  // A current link of the same server gets no such line.
  assert.deepEqual(describeLink(two, parseLink(two, 'v=2&seed=3')), []);
});

test('a link of an unknown version is reported naming v and read as the current version', () => {
  for (const v of ['99', '3', '0', 'abc', '1.5', '']) {
    const link = parseLink(two, `?v=${v}&seed=3`);
    assert.ok(link.versionError, v);
    assert.equal(link.versionError.field, 'v');
    assert.equal(link.versionError.value, v);
    assert.equal(link.versionError.allowed, '1, 2');
    assert.equal(link.version, 2, v);
    assert.deepEqual([...link.values], [['seed', 3]], v);
    const [line] = describeLink(two, link);
    assert.equal(line.field, 'v');
    assert.match(line.text, new RegExp(`sets v = “${v}”`));
    assert.match(line.text, /allowed: 1, 2/);
  }
  assert.match(parseLink(one, 'v=99').versionError?.message ?? '', /newer than this server's run settings \(version 1\)/);
});

test('a pinned run A travels as one encoded pinned value and comes back as the same pair of runs', () => {
  const b = new Map([['damping_ns_per_m', 3600], ['seed', 7]]);
  const a = new Map([['damping_ns_per_m', 1200]]);
  const q = linkQuery(one, b, a);
  assert.equal(q, 'v=1&damping_ns_per_m=3600&seed=7&pinned=damping_ns_per_m%3D1200');
  assert.equal(new URLSearchParams(q).get('pinned'), 'damping_ns_per_m=1200');
  const link = parseLink(one, q);
  assert.deepEqual(link.values, b);
  assert.deepEqual(link.pinned, a);
  assert.equal(linkQuery(one, link.values, link.pinned), q);
  // A pinned at the defaults is an empty value, not a missing one.
  const q0 = linkQuery(one, b, new Map());
  assert.equal(q0, 'v=1&damping_ns_per_m=3600&seed=7&pinned=');
  assert.deepEqual(parseLink(one, q0).pinned, new Map());
  assert.equal(parseLink(one, 'v=1&seed=7').pinned, null);
  assert.ok(!sameRuns(one, parseLink(one, q0), parseLink(one, 'v=1&damping_ns_per_m=3600&seed=7')));
  // Several pairs of A, dotted names and choices among them, come back as they were.
  const odd = new Map(/** @type {[string, string | number][]} */ ([['road_class', 'C'], ['vehicle.sprung_mass_kg', 258.6]]));
  assert.deepEqual(parseLink(one, linkQuery(one, b, odd)).pinned, odd);
});

test('the outer version applies to the pinned run A too', () => {
  const link = parseLink(two, 'v=1&seed=7&pinned=seed%3D2');
  assert.deepEqual(two.fullSpec(link.pinned ?? new Map()), one.fullSpec(new Map([['seed', 2]])));
  assert.deepEqual(two.fullSpec(link.values), one.fullSpec(new Map([['seed', 7]])));
});

test('bad pairs of B and of the pinned A are reported with their field and the rest applies', () => {
  const link = parseLink(one, 'v=1&damping_ns_per_m=abc&seed=7&pinned=speed_rpm%3D5000%26seed%3D2');
  assert.deepEqual([...link.values], [['seed', 7]]);
  assert.deepEqual([...(link.pinned ?? [])], [['seed', 2]]);
  const lines = describeLink(one, link);
  assert.deepEqual(lines.map((l) => l.field), ['damping_ns_per_m', 'pinned.speed_rpm']);
  assert.match(lines[0].text, /The link sets damping_ns_per_m = “abc”, which cannot be used: `abc` is not a number/);
  assert.match(lines[0].text, /Running with the default 2300 N·s\/m instead/);
  assert.match(lines[1].text, /pinned run A sets speed_rpm = “5000”.*outside the allowed range 50 to 1000 rpm/);
});

test('a run query carries the version and never pinned', () => {
  const q = runQuery(one, new Map([['seed', 7]]));
  assert.equal(q, 'v=1&seed=7');
  assert.equal(new URLSearchParams(q).get('pinned'), null);
});

test('issue 8: a duplicated parameter is refused naming it; many bad pairs make one bounded summary', async () => {
  const { parseLink: parse, describeLink: describe, MAX_BAD_PAIR_LINES } = await import('../js/share-link.js');
  const s = one;
  const dup = parse(s, '?v=1&speed_rpm=300&speed_rpm=400');
  assert.equal(dup.values.has('speed_rpm'), false, 'neither value is used');
  assert.equal(dup.errors.length, 1);
  assert.equal(dup.errors[0].field, 'speed_rpm');
  assert.match(describe(s, dup)[0].text, /gives speed_rpm 2 times \(300, 400\); give it once/);
  const many = parse(s, '?v=1&' + Array.from({ length: 400 }, (_, i) => `bogus_${i}=1`).join('&'));
  const lines = describe(s, many);
  assert.ok(lines.length <= MAX_BAD_PAIR_LINES, `${lines.length} lines`);
  assert.match(lines[0].text, /^400 fields of the link cannot be used: bogus_0, bogus_1, bogus_2, and 397 more\./);
  // A range is said once, in plain words.
  const range = describe(s, parse(s, '?v=1&speed_rpm=5000'))[0].text;
  assert.match(range, /outside the allowed range 50 to 1000 rpm\./);
  assert.doesNotMatch(range, /allowed:/);
});

test('issue 8: the preset selector keeps the preset picked while the settings equal it', async () => {
  const { shownPreset } = await import('../js/share-link.js');
  const presets = [{ name: 'default', pairs: '' }, { name: 'bench', pairs: 'speed_rpm=196.5' }, { name: 'fig15', pairs: '' }];
  assert.deepEqual(shownPreset(presets, '', 'fig15'), { name: 'fig15', same: ['default'] });
  assert.deepEqual(shownPreset(presets, '', null), { name: 'default', same: ['fig15'] });
  assert.deepEqual(shownPreset(presets, '', 'bench'), { name: 'default', same: ['fig15'] }, 'bench no longer matches');
  assert.deepEqual(shownPreset(presets, 'speed_rpm=196.5', 'fig15'), { name: 'bench', same: [] });
  assert.equal(shownPreset(presets, 'seed=2', 'fig15'), null);
});

test('the bare address is today’s defaults; pairs without v are version 1', () => {
  assert.equal(parseLink(two, '').version, 2);
  assert.equal(parseLink(two, '?').version, 2);
  assert.equal(linkQuery(two, parseLink(two, '').values, null), 'v=2');
  assert.equal(parseLink(two, '?seed=3').version, 1);
});

// Every number a Run-view export writes is in the unit its header names: each time panel's,
// spectrum panel's, the run-history overlay's and the indices table's CSV, downloaded from the
// page in a real browser, is compared with the server's own SI output (`/api/run.csv`, the
// result message) converted by the unit the header names, with known values from the spec
// (e₀ at t = 0 in a "(mm)" column), with the axis ticks of the panel's SVG, and read back with
// pandas, as a person taking the file away would.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { useServerAndBrowser, openPage, waitForRuns, readHello } from './harness.mjs';

const lab = useServerAndBrowser();

/**
 * What one unit is in another, for the conversions the page may show: value in `to` = value in
 * `from` × this. Written out here, from the definition of the units, not read from the server.
 */
function unitFactor(from, to) {
  if (from === to) return 1;
  const known = { 'm→mm': 1e3, '1→–': 1 };
  const f = known[`${from}→${to}`];
  if (f === undefined) throw new Error(`no known conversion ${from} → ${to}`);
  return f;
}

/** Clicks a button and returns the download it starts: its name, text and file path. */
async function download(page, locator) {
  const [d] = await Promise.all([page.waitForEvent('download'), locator.click()]);
  const path = await d.path();
  return { name: d.suggestedFilename(), text: readFileSync(path, 'utf8'), path };
}

/** One CSV line's fields (quoted fields as RFC 4180 writes them). */
function csvFields(line) {
  const out = [];
  let cur = '';
  let quoted = false;
  for (let i = 0; i < line.length; i++) {
    const c = line[i];
    if (quoted) {
      if (c === '"' && line[i + 1] === '"') (cur += '"'), i++;
      else if (c === '"') quoted = false;
      else cur += c;
    } else if (c === '"') quoted = true;
    else if (c === ',') out.push(cur), (cur = '');
    else cur += c;
  }
  out.push(cur);
  return out;
}

/** A CSV with `#` comment lines: its header and its columns as numbers (NaN for an empty field). */
function parseCsv(text) {
  const lines = text.split('\n').filter((l) => l !== '' && !l.startsWith('#'));
  const header = csvFields(lines[0]);
  const rows = lines.slice(1).map((l) => csvFields(l).map((f) => (f === '' ? NaN : Number(f))));
  const columns = header.map((_, j) => rows.map((r) => r[j]));
  return { header, columns };
}

/** Whether `got` is `want` to 1e-12 relative (the page's × factor in f64 against the test's). */
function close(got, want) {
  return Math.abs(got - want) <= 1e-12 * Math.max(Math.abs(want), 1e-300) + 1e-300;
}

/** The y-axis tick labels of a panel's SVG export as numbers (the labels right-aligned left of the plot). */
function yTicks(svg) {
  const ticks = [...svg.matchAll(/<text x="[\d.]+" y="[\d.]+" text-anchor="end">([^<]+)<\/text>/g)].map((m) => Number(m[1].replace('−', '-')));
  return ticks.filter(Number.isFinite).sort((a, b) => a - b);
}

/** A log axis's tick label as a number ("10⁻⁵", "2×10⁻⁵", "0.001"), null for another text. */
function logTickValue(label) {
  const sup = { '⁻': '-', '⁰': '0', '¹': '1', '²': '2', '³': '3', '⁴': '4', '⁵': '5', '⁶': '6', '⁷': '7', '⁸': '8', '⁹': '9' };
  const m = /^(?:([\d.]+)×)?10([⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)$/.exec(label);
  if (m) return Number(m[1] ?? 1) * 10 ** Number([...m[2]].map((c) => sup[c]).join(''));
  return /^[\d.]+$/.test(label) ? Number(label) : null;
}

/** Reads a CSV with pandas (comment lines `#`) and returns what the script prints (JSON). */
function pandas(path, script) {
  const code = `import json, sys, pandas\ndf = pandas.read_csv(sys.argv[1], comment='#')\n${script}`;
  const r = spawnSync('python3', ['-c', code, path], { encoding: 'utf8' });
  assert.equal(r.status, 0, `pandas could not read the CSV: ${r.stderr}`);
  return JSON.parse(r.stdout);
}

/** The server's own CSV of the page's last run (`/api/run.csv`, SI), by signal name. */
async function serverColumns(page) {
  const text = await page.evaluate(async () => {
    const href = document.querySelector('[data-testid="csv-link"]')?.getAttribute('href') ?? '';
    return (await fetch(href)).text();
  });
  const { header, columns } = parseCsv(text);
  return new Map(header.map((name, j) => [name, columns[j]]));
}

test('every time panel’s CSV is in the unit its header names: e₀ in mm at t = 0, the deflection’s peak on its axis in mm, pandas reads the same', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const hello = await readHello(page);
  const signal = new Map(hello.signals.map((s) => [s.name, s]));
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  const si = await serverColumns(page);
  const shown = (await page.evaluate(() => window.__hddas.describePlots())).filter((p) => p.kind === 'time' && !p.absent);
  assert.ok(shown.length >= 8, `${shown.length} time panels`);
  const files = new Map();
  for (const group of hello.panels.time.filter((g) => shown.some((p) => p.id === g.id))) {
    const bar = page.getByTestId(`export-time-${group.id}`);
    await bar.scrollIntoViewIfNeeded();
    const file = await download(page, bar.locator('button[data-kind="csv"]'));
    files.set(group.id, file);
    const { header, columns } = parseCsv(file.text);
    assert.equal(header[0], 't (s)');
    const t = si.get('time_s');
    assert.equal(columns[0].length, t.length, `${group.id}: a row per sample of the run`);
    assert.ok(columns[0].every((v, k) => close(v, t[k])), `${group.id}: the time column is the run's`);
    group.signals.forEach((name, i) => {
      const s = signal.get(name);
      const m = /\(([^()]*)\)$/.exec(header[1 + i]);
      assert.ok(m, `${group.id}: "${header[1 + i]}" names its unit`);
      assert.equal(header[1 + i], `${s.label} (${m[1]})`);
      // The numbers are the server's SI samples in the unit the header names.
      const f = unitFactor(s.unit, m[1]);
      const want = si.get(name);
      const got = columns[1 + i];
      const bad = got.findIndex((v, k) => !close(v, want[k] * f));
      assert.equal(bad, -1, `${group.id} ${header[1 + i]}: row ${bad} is ${got[bad]}, the run's ${want[bad]} ${s.unit} is ${want[bad] * f} ${m[1]}`);
    });
  }

  // Known value: the eccentricity starts at the spec's e₀ (a field in mm), in a "(mm)" column.
  const ecc = files.get('eccentricity');
  const { header: eh, columns: ec } = parseCsv(ecc.text);
  assert.equal(eh[1], 'Eccentricity (mm)');
  assert.ok(spec.eccentricity_mm > 0, 'the defaults have a static eccentricity');
  assert.ok(Math.abs(ec[1][0] - spec.eccentricity_mm) < 1e-9, `e(0) = ${ec[1][0]} mm, e₀ = ${spec.eccentricity_mm} mm`);

  // The suspension deflection's CSV peak lies on the axis its SVG draws: within one tick step
  // of the outermost ticks (a factor of 1000 between the two would put it far outside).
  const bar = page.getByTestId('export-time-suspension_deflection');
  const svg = await download(page, bar.locator('button[data-kind="svg"]'));
  const ticks = yTicks(svg.text);
  assert.ok(ticks.length >= 3, `y ticks of the deflection SVG: ${ticks}`);
  const step = ticks[1] - ticks[0];
  const defl = parseCsv(files.get('suspension_deflection').text);
  assert.equal(defl.header[1], 'Suspension deflection (mm)');
  const hi = Math.max(...defl.columns[1]);
  const lo = Math.min(...defl.columns[1]);
  assert.ok(hi <= ticks.at(-1) + step && hi >= ticks.at(-1) - step, `peak ${hi} mm against the ticks ${ticks}`);
  assert.ok(lo >= ticks[0] - step && lo <= ticks[0] + step, `trough ${lo} mm against the ticks ${ticks}`);
  assert.ok(Math.abs(hi) > 0.1 && Math.abs(hi) < 100, `a deflection of ${hi} mm is a few millimetres`);

  // pandas reads both files to the same numbers and headers.
  const p = pandas(ecc.path, "print(json.dumps({'columns': list(df.columns), 'first': float(df['Eccentricity (mm)'].iloc[0]), 'rows': len(df)}))");
  assert.deepEqual(p.columns, ['t (s)', 'Eccentricity (mm)']);
  assert.equal(p.first, ec[1][0]);
  assert.equal(p.rows, ec[0].length);
  const q = pandas(files.get('suspension_deflection').path, "print(json.dumps({'peak': float(df['Suspension deflection (mm)'].max())}))");
  assert.equal(q.peak, hi);
  assert.deepEqual(errors, []);
  await page.close();
});

test('every spectrum panel’s CSV is the result’s amplitude spectrum in the unit its header names', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const hello = await readHello(page);
  const signal = new Map(hello.signals.map((s) => [s.name, s]));
  const result = await page.evaluate(() => window.__hddas.lastResult());
  const f = result.spectra.frequency_hz;
  const first = f.findIndex((v) => v > 0);
  const shown = (await page.evaluate(() => window.__hddas.describePlots())).filter((p) => p.kind === 'spectrum' && !p.absent);
  assert.ok(shown.some((p) => p.id === 'eccentricity_m'), 'the eccentricity spectrum is drawn');
  for (const group of hello.panels.spectra.filter((g) => shown.some((p) => p.id === g.id))) {
    const bar = page.getByTestId(`export-spectrum-${group.id}`);
    await bar.scrollIntoViewIfNeeded();
    const file = await download(page, bar.locator('button[data-kind="csv"]'));
    const { header, columns } = parseCsv(file.text);
    assert.equal(header[0], 'f (Hz)');
    assert.deepEqual(columns[0], f.slice(first), `${group.id}: the result's frequencies from the first above 0 Hz`);
    const name = group.signals[0];
    const s = signal.get(name);
    const m = /\(([^()]*)\)$/.exec(header[1]);
    assert.ok(m, `${group.id}: "${header[1]}" names its unit`);
    assert.equal(header[1], `${s.label} amplitude (${m[1]})`);
    const k = unitFactor(s.unit, m[1]);
    const want = result.spectra.signals[name].slice(first);
    const bad = columns[1].findIndex((v, i) => (want[i] > 0 ? !close(v, want[i] * k) : !Number.isNaN(v)));
    assert.equal(bad, -1, `${group.id}: at ${columns[0][bad]} Hz ${columns[1][bad]} ${m[1]}, the result's ${want[bad]} ${s.unit}`);
    if (name === 'eccentricity_m') {
      assert.equal(header[1], 'Eccentricity amplitude (mm)');
      // Its axis (SVG) spans the CSV's amplitudes: the decade ticks bracket the highest peak.
      const svg = await download(page, bar.locator('button[data-kind="svg"]'));
      const labels = [...svg.text.matchAll(/text-anchor="end">([^<]+)<\/text>/g)].map((d) => d[1]);
      const decades = labels.map(logTickValue).filter((v) => v !== null).map(Math.log10);
      const peak = Math.max(...columns[1].filter(Number.isFinite));
      assert.ok(decades.length >= 2, `decade ticks ${labels}`);
      assert.ok(peak <= 10 ** (Math.max(...decades) + 1) && peak >= 10 ** Math.min(...decades), `peak ${peak} mm on an axis of ${labels}`);
      const p = pandas(file.path, "print(json.dumps({'columns': list(df.columns), 'peak': float(df['Eccentricity amplitude (mm)'].max())}))");
      assert.deepEqual(p.columns, ['f (Hz)', 'Eccentricity amplitude (mm)']);
      assert.equal(p.peak, peak);
    }
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test('the run-history overlay and the indices table export in the unit they name', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const hello = await readHello(page);
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  const result = await page.evaluate(() => window.__hddas.lastResult());
  // The overlay: the eccentricity's time history of the one run of the tab.
  await page.getByTestId('history-kind').selectOption('time');
  await page.getByTestId('history-signal').selectOption('eccentricity_m');
  await page.waitForFunction(() => window.__hddas.history().series.length === 1 && window.__hddas.history().series[0].points > 1000);
  const bar = page.getByTestId('export-history-plot');
  await bar.scrollIntoViewIfNeeded();
  const file = await download(page, bar.locator('button[data-kind="csv"]'));
  const { header, columns } = parseCsv(file.text);
  assert.deepEqual(header, ['t (s)', 'defaults: Eccentricity (mm)']);
  assert.ok(Math.abs(columns[1][0] - spec.eccentricity_mm) < 1e-9, `e(0) = ${columns[1][0]} mm, e₀ = ${spec.eccentricity_mm} mm`);

  // The indices table: each "this run" number is the result's index in the row's unit, at
  // full precision (not the 4 digits shown), and readable as a number by pandas.
  const tbar = page.getByTestId('export-indices');
  await tbar.scrollIntoViewIfNeeded();
  const table = await download(page, tbar.locator('button[data-kind="csv"]'));
  const p = pandas(
    table.path,
    "print(json.dumps({'columns': list(df.columns), 'rows': [[r['index'], r['unit'], float(r['this run'])] for _, r in df.iterrows()]}))",
  );
  assert.deepEqual(p.columns.slice(0, 3), ['index', 'unit', 'this run']);
  assert.equal(p.rows.length, hello.indices.length);
  for (const [i, ix] of hello.indices.entries()) {
    const [label, unit, value] = p.rows[i];
    assert.equal(label, ix.label);
    const want = result.indices[ix.name] * unitFactor(ix.unit, unit);
    assert.ok(close(value, want), `${label}: ${value} ${unit}, the result's ${result.indices[ix.name]} ${ix.unit}`);
  }
  const defl = p.rows.find((r) => r[0] === 'Suspension deflection RMS');
  assert.equal(defl[1], 'mm');
  // Within a few per cent of the RMS of the deflection panel's own CSV after the start-up (the
  // index sums the solver steps, the CSV holds the recorded samples).
  const dbar = page.getByTestId('export-time-suspension_deflection');
  await dbar.scrollIntoViewIfNeeded();
  const d = parseCsv((await download(page, dbar.locator('button[data-kind="csv"]'))).text);
  const after = d.columns[1].filter((_, k) => d.columns[0][k] >= spec.transient_s);
  const rms = Math.sqrt(after.reduce((a, v) => a + v * v, 0) / after.length);
  assert.ok(Math.abs(rms - defl[2]) < 0.03 * defl[2], `RMS of the CSV ${rms} mm, the index ${defl[2]} mm`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the responses’ CSVs are in the dB their headers name: a transmissibility panel and the run’s FRF', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const hello = await readHello(page);
  const result = await page.evaluate(() => window.__hddas.lastResult());
  const input = hello.panels.transmissibility.inputs.find((i) => i.id === 'road');
  const bar = page.getByTestId('export-transmissibility-road-suspension_deflection_m');
  await bar.scrollIntoViewIfNeeded();
  const t = parseCsv((await download(page, bar.locator('button[data-kind="csv"]'))).text);
  assert.deepEqual(t.header, ['f (Hz)', `Suspension deflection (dB re 1 m/${input.per_unit})`]);
  const want = result.transmissibility.road.suspension_deflection_m;
  assert.deepEqual(t.columns[0], result.transmissibility.frequency_hz);
  assert.ok(t.columns[1].every((v, k) => (typeof want[k] === 'number' ? v === want[k] : Number.isNaN(v))), 'the result’s dB, as sent');

  // The run's FRF, opened: its magnitude CSV names the dB reference after each reading.
  await page.getByTestId('frf-details').locator('summary').click();
  await page.waitForFunction(() => window.__hddas.frf().length === 3);
  const frf = await page.evaluate(async () => (await fetch(`api/frf?${window.__hddas.lastQuery()}`)).json());
  const output = await page.getByTestId('frf-output').inputValue();
  const mag = page.getByTestId('export-frf-magnitude');
  await mag.scrollIntoViewIfNeeded();
  const m = parseCsv((await download(page, mag.locator('button[data-kind="csv"]'))).text);
  const unit = hello.signals.find((s) => s.name === output).unit;
  assert.equal(m.header[0], 'f (Hz)');
  assert.equal(m.header[1], `linearised model: FRF H(f): dB re 1 ${unit}/${input.per_unit}`);
  assert.match(m.header[2], new RegExp(`^this run: H1 .*: dB re 1 ${unit}/${input.per_unit.replace('/', '\\/')}$`));
  const k = Math.floor(frf.linear.frequency_hz.length / 2);
  const row = m.columns[0].indexOf(frf.linear.frequency_hz[k]);
  assert.ok(row >= 0, 'the linear FRF’s frequencies are rows of the CSV');
  assert.equal(m.columns[1][row], frf.linear.road[output].db[k]);
  assert.deepEqual(errors, []);
  await page.close();
});

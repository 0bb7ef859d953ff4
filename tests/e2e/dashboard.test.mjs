// The dashboard against the real server: every plot gets data, the damping slider moves the
// suspension-deflection RMS the way a damper does, and run A can be pinned against B.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { startServer, launchBrowser, openPage, waitForRuns, readIndices, ensureArtifacts } from './harness.mjs';

let server;
let browser;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.stop();
});

const INDEX_NAMES = [
  'suspension_deflection_rms_m',
  'tire_dynamic_load_rms_n',
  'sprung_accel_rms_mps2',
  'eccentricity_rms_m',
  'driving_force_std_n',
  'load_torque_std_nm',
];

/** Moves a range input through intermediate values as a drag does, then releases it. */
async function dragSlider(page, testid, from, to, steps) {
  const slider = page.getByTestId(testid);
  for (let i = 0; i <= steps; i++) {
    const v = from + ((to - from) * i) / steps;
    await slider.evaluate((el, value) => {
      el.value = String(value);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }, v);
    await page.waitForTimeout(40);
  }
  await slider.evaluate((el) => el.dispatchEvent(new Event('change', { bubbles: true })));
}

async function waitForSpec(page, field, value) {
  await page.waitForFunction(
    ([f, v]) => window.__hddas.lastSpec()?.[f] === v && !window.__hddas.busy,
    [field, value],
    { timeout: 120_000, polling: 50 },
  );
}

test('the page loads, every plot has data and the indices table is filled', async () => {
  const { page, errors } = await openPage(browser.context, server.url);
  await waitForRuns(page, 1);
  const plots = await page.evaluate(() => window.__hddas.describePlots());
  const total = await page.evaluate(() => window.__hddas.lastResult() && window.__hddas.plots().time[0].data[0].length);
  const time = plots.filter((p) => p.kind === 'time');
  const spectra = plots.filter((p) => p.kind === 'spectrum');
  assert.equal(time.length, 9, 'nine time-history panels');
  assert.equal(spectra.length, 8, 'eight spectrum panels');
  for (const p of time) {
    assert.ok(p.lengths[0] > 1000, `${p.id}: x has ${p.lengths[0]} samples`);
    assert.ok(p.lengths.every((n) => n === total), `${p.id}: all series as long as the run`);
    assert.ok(p.finite.every((n) => n === total), `${p.id}: every sample finite (${p.finite})`);
  }
  for (const p of spectra) {
    assert.ok(p.lengths[0] > 10, `${p.id}: spectrum has ${p.lengths[0]} bins`);
    assert.ok(p.finite[0] > p.lengths[0] / 2, `${p.id}: most amplitudes plotted (${p.finite[0]})`);
  }
  // Road and UMP transmissibility of the linearised model: 200 frequencies, four outputs, all
  // finite for the HDD-AS model (its eccentricity responds to both inputs).
  const trans = plots.filter((p) => p.kind === 'transmissibility');
  assert.deepEqual(trans.map((p) => p.id).sort(), ['transmissibility-road', 'transmissibility-ump']);
  for (const p of trans) {
    assert.deepEqual(p.lengths, [200, 200, 200, 200, 200], `${p.id}: lengths ${p.lengths}`);
    assert.deepEqual(p.finite, [200, 200, 200, 200], `${p.id}: finite ${p.finite}`);
  }
  // The total matches the run's duration at its output rate.
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  assert.ok(Math.abs(total - spec.duration_s * spec.output_rate_hz) <= 1, `${total} samples for ${spec.duration_s} s`);

  const indices = await readIndices(page);
  assert.deepEqual(Object.keys(indices).sort(), [...INDEX_NAMES].sort());
  for (const [name, text] of Object.entries(indices)) {
    const v = Number(text);
    assert.ok(Number.isFinite(v) && v > 0, `${name} = ${text}`);
  }
  // The shown text and the exact value agree (display is in mm for lengths).
  const shown = await page.getByTestId('index-suspension_deflection_rms_m').innerText();
  const exact = Number(indices.suspension_deflection_rms_m) * 1e3;
  assert.ok(Math.abs(Number(shown) - exact) <= 5e-4 * exact, `shown ${shown} mm vs ${exact} mm`);

  // Natural-frequency markers come from the run's modes: three for the HDD-AS model.
  const modes = await page.$$eval('#modes tbody tr', (trs) => trs.map((tr) => tr.dataset.mode));
  assert.deepEqual(modes.length, 3, `modes ${modes}`);
  assert.ok(await page.getByTestId('anim-scale').innerText().then((t) => /×/.test(t)), 'schematic states its scale');

  await page.waitForTimeout(500); // let the schematic animate a few frames
  await page.screenshot({ path: join(ensureArtifacts(), 'dashboard.png'), fullPage: true });
  assert.deepEqual(errors, []);
  await page.close();
});

test('moving the damping slider from 1200 to 3600 N·s/m lowers the suspension-deflection RMS', async () => {
  const { page, errors } = await openPage(browser.context, `${server.url}?damping_ns_per_m=1200`);
  await waitForSpec(page, 'damping_ns_per_m', 1200);
  const soft = Number((await readIndices(page)).suspension_deflection_rms_m);
  const sentBefore = await page.evaluate(() => window.__hddas.runLog.size);

  await dragSlider(page, 'slider-damping_ns_per_m', 1200, 3600, 12);
  await waitForSpec(page, 'damping_ns_per_m', 3600);
  const stiff = Number((await readIndices(page)).suspension_deflection_rms_m);
  assert.ok(stiff < soft, `deflection RMS ${stiff} m at 3600 N·s/m should be below ${soft} m at 1200 N·s/m`);

  const sent = (await page.evaluate(() => window.__hddas.runLog.size)) - sentBefore;
  assert.ok(sent >= 2, `a drag sends runs while it moves (sent ${sent})`);
  assert.ok(sent <= 13, `no more runs than slider steps (sent ${sent})`);
  assert.equal(new URL(page.url()).searchParams.get('damping_ns_per_m') !== null, true);
  assert.equal(Number(new URL(page.url()).searchParams.get('damping_ns_per_m')), 3600);
  assert.equal(await page.getByTestId('num-damping_ns_per_m').inputValue(), '3600');
  // The change column compares with the previous completed run.
  const change = await page.getByTestId('change-suspension_deflection_rms_m').innerText();
  assert.match(change, /^−/, `change shown as a decrease: ${change}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a pinned run A is overlaid on run B in the plots and the table', async () => {
  const { page, errors } = await openPage(browser.context, `${server.url}?damping_ns_per_m=1200`);
  await waitForSpec(page, 'damping_ns_per_m', 1200);
  const a = await readIndices(page);
  await page.getByTestId('pin').click();
  const box = page.getByTestId('num-damping_ns_per_m');
  await box.fill('3600');
  await box.press('Enter');
  await waitForSpec(page, 'damping_ns_per_m', 3600);
  const b = await readIndices(page);
  const pinned = await page.$$eval('#indices td[data-testid^="pinned-"]', (tds) =>
    Object.fromEntries(tds.map((td) => [td.dataset.testid.slice('pinned-'.length), td.dataset.value])),
  );
  assert.deepEqual(pinned, a, 'column A holds the pinned run to the last digit');
  assert.notDeepEqual(b, a);
  const plots = await page.evaluate(() => window.__hddas.describePlots());
  for (const p of plots) {
    assert.ok(p.series.some((s) => /\bA\b/.test(s)), `${p.id} has an A series: ${p.series}`);
    const n = p.lengths[0];
    assert.ok(p.finite.every((f) => f > n / 2), `${p.id}: both runs drawn (${p.finite} of ${n})`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test('the time panels share their cursor, and a drag-zoom on one zooms all of them', async () => {
  const { page, errors } = await openPage(browser.context, server.url);
  await waitForRuns(page, 1);
  const over = page.locator('#time-sprung_accel .u-over');
  const bb = await over.boundingBox();
  const y = bb.y + bb.height / 2;

  await page.mouse.move(bb.x + bb.width * 0.25, y);
  const cursorTimes = await page.evaluate(() =>
    window.__hddas.plots().time.map((u) => (u.cursor.idx == null ? null : u.data[0][u.cursor.idx])),
  );
  assert.ok(cursorTimes[0] !== null, 'the hovered panel has a cursor');
  assert.ok(cursorTimes.every((t) => t === cursorTimes[0]), `one time under the cursor everywhere: ${cursorTimes}`);

  await page.mouse.down();
  await page.mouse.move(bb.x + bb.width * 0.5, y, { steps: 5 });
  await page.mouse.up();
  const ranges = await page.evaluate(() => window.__hddas.plots().time.map((u) => [u.scales.x.min, u.scales.x.max]));
  const [min0, max0] = ranges[0];
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  assert.ok(min0 > 0.1 * spec.duration_s && max0 < 0.9 * spec.duration_s, `zoomed to ${min0}..${max0} s`);
  for (const [min, max] of ranges) {
    assert.ok(Math.abs(min - min0) < 1e-9 && Math.abs(max - max0) < 1e-9, `all panels at ${min0}..${max0}: ${min}..${max}`);
  }

  await page.mouse.dblclick(bb.x + bb.width * 0.5, y);
  const reset = await page.evaluate(() => window.__hddas.plots().time.map((u) => [u.scales.x.min, u.scales.x.max]));
  for (const [min, max] of reset) assert.ok(min <= 1e-9 && max > 0.99 * spec.duration_s, `reset to ${min}..${max}`);
  assert.deepEqual(errors, []);
  await page.close();
});

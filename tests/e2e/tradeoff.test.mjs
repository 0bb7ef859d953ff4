// Trade-off curves beside the sliders: moving a slider sweeps its range at the other settings
// and draws the three vertical indices with a marker at the slider's value; a second visit to
// the same settings comes from the page's cache.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { useServerAndBrowser, openPage, waitForRuns, waitForSpec } from './harness.mjs';

const lab = useServerAndBrowser();

test('moving the damping slider draws deflection, body acceleration and tyre load against damping', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const slider = page.getByTestId('slider-damping_ns_per_m');
  await slider.focus();
  await slider.press('ArrowRight');
  await waitForSpec(page, 'spec.damping_ns_per_m !== 2300');
  const handle = await page.waitForFunction(() => {
    const t = window.__hddas.tradeoff();
    return t && t.field === 'damping_ns_per_m' && t.charts === 3 ? t : null;
  }, null, { timeout: 120_000 });
  const t = await handle.jsonValue();
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  assert.equal(t.value, spec.damping_ns_per_m, 'the marker is at the slider');
  assert.equal(t.points.length, 9);
  assert.deepEqual([t.points[0].value, t.points[8].value], [200, 10000]);
  // docs/model.md §11: with damping the deflection falls while the body acceleration rises.
  const ok = t.points.filter((p) => p.indices);
  const first = ok[0].indices;
  const last = ok[ok.length - 1].indices;
  assert.ok(last.suspension_deflection_rms_m < first.suspension_deflection_rms_m, 'deflection falls');
  assert.ok(last.sprung_accel_rms_mps2 > first.sprung_accel_rms_mps2, 'body acceleration rises');
  // A point at the run's own damping would be the run itself: the sweep is ordinary runs.
  assert.match(await page.getByTestId('tradeoff-title').innerText(), /Against Damping c \(N·s\/m\)/);
  assert.equal(await page.locator('[data-testid^="tradeoff-"] canvas').count(), 3);
  // The sweep exports like any plot: its CSV opens with the run's spec and holds the 9 points.
  const bar = page.getByTestId('export-tradeoff-tire_dynamic_load_rms_n');
  await bar.scrollIntoViewIfNeeded();
  const [download] = await Promise.all([page.waitForEvent('download'), bar.locator('button[data-kind="csv"]').click()]);
  const lines = readFileSync(await download.path(), 'utf8').split('\n');
  assert.ok(lines[1].startsWith('# link: ') && lines[2].startsWith('# spec: {'), lines.slice(0, 3).join('\n'));
  assert.equal(lines.slice(4).filter((l) => l !== '').length, 9, lines.join('\n'));
  assert.deepEqual(errors, []);
  await page.close();
});

test('points where the run touches the stator are gaps, named, and the page logs no error for them', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=2&road_class=D&speed_rpm=100`);
  await waitForRuns(page, 1);
  const slider = page.getByTestId('slider-damping_ns_per_m');
  await slider.focus();
  await slider.press('End');
  const handle = await page.waitForFunction(() => {
    const t = window.__hddas.tradeoff();
    return t && t.field === 'damping_ns_per_m' && t.charts === 3 ? t : null;
  }, null, { timeout: 120_000 });
  const t = await handle.jsonValue();
  const stopped = t.points.filter((p) => p.indices === null);
  assert.ok(stopped.length > 0 && stopped.length < t.points.length, `some points touch: ${JSON.stringify(t.points.map((p) => [p.value, !!p.indices]))}`);
  assert.match(await page.getByTestId('tradeoff-status').innerText(), /rotor-stator-contact/);
  assert.deepEqual(errors, []);
  await page.close();
});

// Phase and the run's own transmissibility in the page: the linear FRF's magnitude and phase
// beside the run's H1 and its coherence, each reading named.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useServerAndBrowser, openPage, waitForRuns } from './harness.mjs';

const lab = useServerAndBrowser();

test('opening the section draws |H|, phase and coherence, the linear FRF and the run’s H1 named apart', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const details = page.getByTestId('frf-details');
  await details.locator('summary').click();
  await page.waitForFunction(() => window.__hddas.frf().length === 3);
  const drawn = await page.evaluate(() => window.__hddas.frf());
  assert.deepEqual(drawn.map((c) => c.id), ['frf-magnitude', 'frf-phase', 'frf-coherence']);
  const [mag, phase, coh] = drawn;
  assert.equal(mag.series[0], 'linearised model: FRF H(f)');
  assert.match(mag.series[1], /^this run: H1 = S_uy\/S_uu \(Welch, 3 × 4 s\)$/);
  assert.deepEqual(phase.series, mag.series);
  assert.deepEqual(coh.series, [mag.series[1]]);
  assert.ok(mag.points.every((n) => n > 50) && coh.points[0] > 50, JSON.stringify(drawn));
  // Every coherence the endpoint sends for this run lies in [0, 1].
  const check = await page.evaluate(async () => {
    const q = window.__hddas.lastQuery();
    const r = await (await fetch(`api/frf?${q}`)).json();
    const c = r.measured.road.eccentricity_m.coherence;
    return { inRange: c.length > 50 && c.every((v) => v >= 0 && v <= 1 + 1e-12) };
  });
  assert.ok(check.inRange);
  assert.match(await page.getByTestId('frf-status').innerText(), /Two readings .* the linearised model: FRF H\(f\) \(blue\) and this run: H1/);
  // Another input: the UMP pair; its note says why the run's estimate is the UMP law in HDD-AS.
  await page.getByTestId('frf-input').selectOption('ump');
  await page.waitForFunction(() => /UMP law itself/.test(document.querySelector('[data-testid="frf-status"]').textContent));
  // Exports reach these plots too.
  assert.equal(await page.getByTestId('export-frf-phase').count(), 1);
  assert.deepEqual(errors, []);
  await page.close();
});

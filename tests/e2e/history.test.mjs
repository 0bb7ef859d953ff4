// The runs of this tab: three runs, overlaid in one plot with a legend that names each by
// its settings; A/B pinning still works beside it.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useServerAndBrowser, openPage, waitForRuns, waitForSpec } from './harness.mjs';

const lab = useServerAndBrowser();

test('three runs of the tab overlaid draw three named series; unticking one leaves two', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const box = page.getByTestId('num-damping_ns_per_m');
  for (const c of [1200, 3600]) {
    await box.fill(String(c));
    await box.press('Enter');
    await waitForSpec(page, `spec.damping_ns_per_m === ${c}`);
  }
  await page.waitForFunction(() => window.__hddas.history().series.length === 3);
  const h = await page.evaluate(() => window.__hddas.history());
  assert.deepEqual(h.history, ['damping_ns_per_m = 3600', 'damping_ns_per_m = 1200', 'defaults']);
  assert.deepEqual(h.series.map((s) => s.label), h.history, 'the legend says which is which');
  assert.ok(h.series.every((s) => s.points > 100), `every series has data: ${JSON.stringify(h.series)}`);
  // The plot's legend on the page names them too.
  const legend = await page.locator('#history-plot .u-legend .u-series .u-label').allInnerTexts();
  for (const name of h.history) assert.ok(legend.includes(name), `${name} in ${legend}`);
  // Three different curves: each run's own spectrum.
  assert.equal(new Set(h.series.map((s) => s.rms.toPrecision(6))).size, 3, JSON.stringify(h.series));

  // A time history of the same three runs, then one unticked.
  await page.getByTestId('history-kind').selectOption('time');
  await page.waitForFunction(() => window.__hddas.history().series.length === 3 && window.__hddas.history().series[0].points > 1000);
  await page.getByTestId('history-1').uncheck();
  await page.waitForFunction(() => window.__hddas.history().series.length === 2);
  assert.deepEqual(
    (await page.evaluate(() => window.__hddas.history())).series.map((s) => s.label),
    ['damping_ns_per_m = 3600', 'defaults'],
  );
  // A/B stays: pinning adds run A to the ordinary plots.
  await page.getByTestId('pin').click();
  await page.waitForFunction(() => window.__hddas.pinnedSpec() !== null);
  assert.deepEqual(errors, []);
  await page.close();
});

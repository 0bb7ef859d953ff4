// Share links: a copied link reproduces the run to the last digit, a bad value is reported
// with its field named, and back/forward walk through earlier settings.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, waitForRuns, readIndices } from './harness.mjs';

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

async function waitForQuery(page, predicate) {
  await page.waitForFunction(
    (src) => {
      const h = window.__hddas;
      const spec = h.lastSpec();
      return spec && !h.busy && new Function('spec', `return (${src})`)(spec);
    },
    predicate,
    { timeout: 120_000, polling: 50 },
  );
}

test('a copied share link opened in a new page shows the same indices to the last digit', async () => {
  const { page, errors } = await openPage(browser.context, server.url);
  await waitForRuns(page, 1);
  await page.getByTestId('sel-seed').selectOption('3');
  await waitForQuery(page, 'spec.seed === 3');
  const speed = page.getByTestId('num-speed_rpm');
  await speed.fill('700');
  await speed.press('Enter');
  await waitForQuery(page, 'spec.seed === 3 && spec.speed_rpm === 700');
  const first = await readIndices(page);

  await page.getByTestId('copy-link').click();
  const link = await page.evaluate(() => window.__hddas.copiedLink);
  assert.equal(link, await page.getByTestId('share-url').inputValue());
  const q = new URL(link).searchParams;
  assert.equal(q.get('seed'), '3');
  assert.equal(Number(q.get('speed_rpm')), 700);
  assert.equal(q.get('damping_ns_per_m'), null, 'defaults are left out of the link');

  const other = await openPage(browser.context, link);
  await waitForRuns(other.page, 1);
  const second = await readIndices(other.page);
  assert.equal(Object.keys(first).length, 6);
  assert.deepEqual(second, first);
  assert.equal(await other.page.getByTestId('sel-seed').inputValue(), '3');
  assert.equal(await other.page.getByTestId('num-speed_rpm').inputValue(), '700');
  assert.deepEqual([...errors, ...other.errors], []);
  await other.page.close();
  await page.close();
});

test('?damping_ns_per_m=abc opens the page with a message naming the field', async () => {
  const { page, errors } = await openPage(browser.context, `${server.url}?damping_ns_per_m=abc`);
  const message = page.getByTestId('message');
  await message.waitFor({ state: 'visible' });
  const text = await message.innerText();
  assert.match(text, /damping_ns_per_m/);
  assert.match(text, /abc/);
  assert.match(text, /not a number/);
  assert.equal(await message.getAttribute('data-fields'), 'damping_ns_per_m');
  // The rest of the page works: the default value runs and the plots fill.
  await waitForRuns(page, 1);
  assert.equal(await page.getByTestId('num-damping_ns_per_m').inputValue(), String(await page.evaluate(() => window.__hddas.lastSpec().damping_ns_per_m)));
  const plots = await page.evaluate(() => window.__hddas.describePlots());
  assert.ok(plots.every((p) => p.lengths[0] > 0));
  assert.deepEqual(errors, []);
  await page.close();
});

test('a value the schema allows but the server refuses shows the server error naming the field', async () => {
  // Each value is inside its own range, but e₀ may be at most a quarter of the air gap.
  const { page, errors } = await openPage(browser.context, `${server.url}?eccentricity_mm=0.5&motor.air_gap_m=0.0005`);
  const message = page.getByTestId('message');
  await message.waitFor({ state: 'visible', timeout: 60_000 });
  const text = await message.innerText();
  assert.match(text, /eccentricity_mm/);
  assert.match(text, /server refused/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('back and forward walk through committed settings and re-run them', async () => {
  const { page, errors } = await openPage(browser.context, server.url);
  await waitForRuns(page, 1);
  const box = page.getByTestId('num-damping_ns_per_m');
  await box.fill('3000');
  await box.press('Enter');
  await waitForQuery(page, 'spec.damping_ns_per_m === 3000');
  const at3000 = await readIndices(page);
  await page.getByTestId('sel-seed').selectOption('4');
  await waitForQuery(page, 'spec.seed === 4 && spec.damping_ns_per_m === 3000');

  await page.goBack();
  await waitForQuery(page, 'spec.seed === 1 && spec.damping_ns_per_m === 3000');
  assert.equal(new URL(page.url()).searchParams.get('seed'), null);
  assert.equal(await page.getByTestId('sel-seed').inputValue(), '1');
  assert.deepEqual(await readIndices(page), at3000, 'the earlier run is reproduced exactly');

  await page.goBack();
  await waitForQuery(page, 'spec.damping_ns_per_m === 2300');
  assert.equal(new URL(page.url()).search, '');

  await page.goForward();
  await page.goForward();
  await waitForQuery(page, 'spec.seed === 4 && spec.damping_ns_per_m === 3000');
  assert.equal(await page.getByTestId('sel-seed').inputValue(), '4');
  assert.equal(new URL(page.url()).search, '?damping_ns_per_m=3000&seed=4');
  assert.deepEqual(errors, []);
  await page.close();
});

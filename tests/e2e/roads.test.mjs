// Rough roads: the contact map next to the controls shows which speed × road class
// combinations touch the stator at the current settings, frames the current cell, follows the
// speed and road class without a new sweep, and asks for a new map when another setting changes.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useServerAndBrowser, openPage, waitForRuns } from './harness.mjs';

const lab = useServerAndBrowser();

/** Waits until the page shows a map for its current settings and returns its description. */
async function waitForMap(page, minFetches = 1) {
  const handle = await page.waitForFunction(
    (n) => {
      const m = window.__hddas.contactMap();
      return m && !m.pending && m.fetches >= n && document.querySelector('[data-testid="contact-map-grid"]') ? m : null;
    },
    minFetches,
    { timeout: 120_000 },
  );
  return handle.jsonValue();
}

/** The framed cell: [speed, class, touches]. */
function currentCell(page) {
  return page.$$eval('#contact-map td.current', (tds) => tds.map((td) => [td.dataset.speed, td.dataset.class, td.dataset.contact]));
}

test('the contact map appears, marks rough roads as touching and frames the current cell', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const map = await waitForMap(page);
  const grid = page.getByTestId('contact-map-grid');
  assert.equal(await grid.isVisible(), true);
  assert.equal(map.map.cells.length, map.map.speeds_rpm.length * 8);
  // Axes with units: speeds in rpm down the side, ISO classes across.
  assert.equal(await page.locator('#contact-map th').first().innerText(), 'rpm');
  assert.match(await page.locator('#contact-map caption').innerText(), /road class \(ISO 8608\)/);
  // Road H touches at every speed at the defaults; road A at none.
  const h = await page.$$eval('#contact-map td[data-class="H"]', (tds) => tds.map((td) => td.dataset.contact));
  assert.ok(h.length > 0 && h.every((c) => c === 'true'), `H: ${h}`);
  const a = await page.$$eval('#contact-map td[data-class="A"]', (tds) => tds.map((td) => td.dataset.contact));
  assert.ok(a.every((c) => c === 'false'), `A: ${a}`);
  const touching = page.locator('#contact-map td[data-class="H"][data-speed="500"]');
  assert.equal(await touching.innerText(), '✕');
  assert.match(await touching.getAttribute('title'), /touches the stator at t = \d\.\d{3} s/);
  // The default run: 500 rpm, class B, framed, and clear.
  assert.deepEqual(await currentCell(page), [['500', 'B', 'false']]);
  const label = await page.getByTestId('contact-map').getAttribute('aria-label');
  assert.match(label, /touches the stator in \d+ of 56 combinations/);
  assert.match(label, /Current cell, 500 rpm and class B: no contact/);

  // Speed and class move the frame, from the same map.
  // (Road H's run itself fails with the contact the map predicts; the map does not wait for it.)
  await page.getByTestId('sel-road_class').selectOption('H');
  const speed = page.getByTestId('num-speed_rpm');
  await speed.fill('680');
  await speed.press('Enter');
  await page.waitForFunction(() => document.querySelector('#contact-map td.current')?.dataset.class === 'H' && document.querySelector('#contact-map td.current')?.dataset.speed === '700');
  assert.deepEqual(await currentCell(page), [['700', 'H', 'true']]);
  assert.match(await page.getByTestId('contact-map').getAttribute('aria-label'), /Current cell, 700 rpm and class H: touches at t = /);
  assert.equal((await page.evaluate(() => window.__hddas.contactMap())).fetches, 1, 'no new sweep for speed or class');
  assert.deepEqual(errors, []);
  await page.close();
});

test('changing another setting asks for a new map, which the server computes anew', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=2&road_class=D&speed_rpm=100`);
  const first = await waitForMap(page);
  assert.doesNotMatch(first.query, /road_class|speed_rpm/, 'the map is asked for without the speed and road class');
  const box = page.getByTestId('num-damping_ns_per_m');
  await box.fill('9000');
  await box.press('Enter');
  const second = await waitForMap(page, 2);
  assert.match(second.query, /damping_ns_per_m=9000/);
  assert.equal(second.map.held_fixed.spec.damping_ns_per_m, 9000);
  assert.notDeepEqual(second.map.cells, first.map.cells, 'a stiffer damper changes where the rotor touches');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the map is readable at 414 px: no horizontal scrolling, every cell at least 20 px wide', async () => {
  const page = await lab.context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.setViewportSize({ width: 414, height: 900 });
  await page.goto(lab.url);
  await waitForMap(page);
  const widths = await page.$$eval('#contact-map td', (tds) => tds.map((td) => td.getBoundingClientRect().width));
  assert.ok(Math.min(...widths) >= 20, `narrowest cell ${Math.min(...widths)} px`);
  const box = await page.getByTestId('contact-map').boundingBox();
  assert.ok(box && box.x >= 0 && box.x + box.width <= 414, JSON.stringify(box));
  const sw = await page.evaluate(() => document.querySelector('#contact-map').scrollWidth - document.querySelector('#contact-map').clientWidth);
  assert.ok(sw <= 0, `the map scrolls sideways by ${sw} px`);
  assert.deepEqual(errors, []);
  await page.close();
});

/**
 * Opens `query` and waits until its run has ended, by a result or a failure: the failure (or
 * null) and whether a result of these settings arrived.
 */
async function outcomeOf(query) {
  const { page, errors } = await openPage(lab.context, `${lab.url}?${query}`);
  const handle = await page.waitForFunction(
    () => {
      const h = window.__hddas;
      if (!h || h.busy || h.pendingId !== null) return null;
      const err = h.serverError();
      if (err) return { error: { kind: err.kind, time_s: err.time_s ?? null }, query: h.query() };
      return h.lastResult() ? { error: null, query: h.query() } : null;
    },
    null,
    { timeout: 120_000, polling: 50 },
  );
  const out = await handle.jsonValue();
  await page.close();
  return { ...out, errors };
}

test('start-up: road H at 50 rpm touched from the initial step in version 1; version 2 fades the road in', async () => {
  const rough = 'road_class=H&speed_rpm=50&eccentricity_mm=0&damping_ns_per_m=10000';
  const v1 = await outcomeOf(`v=1&${rough}`);
  assert.equal(v1.error?.kind, 'rotor-stator-contact', JSON.stringify(v1));
  assert.ok(v1.error.time_s < 0.02, `version 1 touched at ${v1.error.time_s} s`);
  assert.match(v1.query, /startup_ramp_s=0/, 'a version-1 link keeps its run: no start-up ramp');
  const v2 = await outcomeOf(`v=2&${rough}`);
  if (v2.error) {
    // Road H is rough enough to touch by driving on it, but not in the start-up's first moments.
    assert.equal(v2.error.kind, 'rotor-stator-contact', JSON.stringify(v2));
    assert.ok(v2.error.time_s > 0.2, `version 2 touched at ${v2.error.time_s} s`);
  }
  assert.doesNotMatch(v2.query, /startup_ramp_s/, 'the 1 s ramp is version 2’s default');
  assert.deepEqual([...v1.errors, ...v2.errors], []);
});

test('tyre enveloping, chosen in the page, smooths what the tyre cannot follow', async () => {
  const rough = 'v=2&road_class=E&speed_rpm=50&eccentricity_mm=0&damping_ns_per_m=10000';
  const plain = await outcomeOf(rough);
  assert.equal(plain.error?.kind, 'rotor-stator-contact', `without enveloping road E touches: ${JSON.stringify(plain)}`);
  const enveloped = await outcomeOf(`${rough}&road_enveloping=contact-average`);
  assert.ok(
    enveloped.error === null || enveloped.error.time_s > plain.error.time_s,
    `with enveloping: ${JSON.stringify(enveloped.error)}, without: ${JSON.stringify(plain.error)}`,
  );
  assert.deepEqual([...plain.errors, ...enveloped.errors], []);
});

test('a contact map the server could not give (busy, or gone) is asked for again until it comes', async () => {
  // The first two asks answer 503 (as a server that is busy or past a deadline does), then
  // the real server answers. The page says it will try again, and then shows the map.
  let asked = 0;
  await lab.context.route('**/api/contact-map?*', async (route) => {
    asked += 1;
    if (asked <= 2) {
      await route.fulfill({ status: 503, contentType: 'application/json', body: JSON.stringify({ error: { kind: 'busy', message: 'all run slots are taken' } }) });
    } else {
      await route.continue();
    }
  });
  try {
    const { page, errors } = await openPage(lab.context, `${lab.url}?speed_rpm=300`);
    await page.waitForFunction(() => /trying again in \d+ s/.test(document.getElementById('contact-map-status')?.textContent ?? ''), null, { timeout: 30_000 });
    assert.match(await page.locator('#contact-map-status').innerText(), /could not be loaded \(all run slots are taken\); trying again in [12] s/);
    const map = await waitForMap(page);
    assert.equal(asked, 3, 'two failed asks, then the one that gave the map');
    assert.equal(map.failures, 0);
    assert.equal(map.map.cells.length, map.map.speeds_rpm.length * 8);
    // The two 503s are the browser's own console lines about the failed loads, not page errors.
    assert.deepEqual(errors.filter((e) => !/status of 503/.test(e)), []);
  } finally {
    await lab.context.unroute('**/api/contact-map?*');
  }
});

// A study link on another site, clicked in a real Chromium: the browser's own Fetch Metadata
// (Sec-Fetch-Site: cross-site, Sec-Fetch-User: ?1) reaches the server, which answers a page
// that says what the link would compute instead of computing; the "Yes" link on that page is
// a same-origin navigation, and the study runs. The other site is a second origin on loopback
// (`localhost` against the server's `127.0.0.1`: a different site to the browser).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, useServerAndBrowser, openPage } from './harness.mjs';

const env = useServerAndBrowser();

/** @type {import('node:http').Server} */
let other;
let otherUrl = '';

before(async () => {
  other = createServer((req, res) => {
    const study = `${env.url}api/study?study=sweep&speeds_rpm=300,500&dampings_ns_per_m=1200&duration_s=2.5&transient_s=0.5`;
    res.writeHead(200, { 'content-type': 'text/html; charset=utf-8' });
    res.end(`<!doctype html><title>Another site</title><a id="go" href="${study}">a study someone shared</a>`);
  });
  await new Promise((resolve) => other.listen(0, '127.0.0.1', () => resolve(undefined)));
  const address = other.address();
  assert.ok(address && typeof address === 'object');
  otherUrl = `http://localhost:${address.port}/`;
});

after(async () => {
  await new Promise((resolve) => other.close(() => resolve(undefined)));
});

test('a study link from another site asks before it computes, and computes once confirmed', async () => {
  const { page, errors } = await openPage(env.context, otherUrl);
  await Promise.all([page.waitForURL(/\/api\/study\?/), page.click('#go')]);
  assert.equal(await page.locator('h1').textContent(), 'Confirm: compute a study?');
  const body = (await page.locator('body').textContent()) ?? '';
  assert.match(body, /speeds_rpm\s*=\s*300,500/);
  assert.doesNotMatch(body, /"type":"plan"/, 'nothing was computed');
  for (const [name, size] of [
    ['desktop', { width: 1440, height: 900 }],
    ['phone', { width: 414, height: 896 }],
  ]) {
    await page.setViewportSize(size);
    const shot = await page.screenshot({ path: join(ARTIFACTS, `cross-site-confirm-${name}.png`) });
    assert.ok(shot.length > 1000);
    // Readable without zooming: the text is not wider than the viewport.
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert.ok(overflow <= 0, `${name}: the page is ${overflow} px wider than the viewport`);
  }
  // Confirmed from the server's own page: the study's lines arrive (shown, or downloaded as
  // the NDJSON they are).
  const download = page.waitForEvent('download', { timeout: 60_000 }).catch(() => null);
  await page.click('#confirm');
  const file = await Promise.race([
    download.then(async (d) => (d ? readFileSync(/** @type {string} */ (await d.path()), 'utf8') : null)),
    page
      .waitForFunction(() => document.body && /"type":"done"/.test(document.body.textContent ?? ''), null, {
        timeout: 60_000,
      })
      .then(async () => (await page.locator('body').textContent()) ?? ''),
  ]);
  assert.ok(file, 'no study output');
  const lines = file.trim().split('\n').map((l) => JSON.parse(l));
  assert.equal(lines[0].type, 'plan');
  assert.equal(lines.at(-1).type, 'done');
  assert.equal(lines.filter((l) => l.type === 'cell').length, 2);
  assert.deepEqual(errors, []);
});

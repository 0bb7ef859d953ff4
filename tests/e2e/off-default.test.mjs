// The dashboard a step away from the default settings (issue "The dashboard off the default
// path"): heavy damping, every model, failed runs, a dropped socket, bad links.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, waitForSpec } from './harness.mjs';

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

/** The modes table as {mode name: [undamped, damped motion, ζ]} texts. */
async function readModes(page) {
  return page.$$eval('#modes tbody tr', (trs) =>
    Object.fromEntries(trs.map((tr) => [tr.dataset.mode, [...tr.cells].slice(1).map((c) => c.textContent)])),
  );
}

test('at c = 8040 N·s/m the modes table names the overdamped and merged modes', async () => {
  const { page, errors } = await openPage(browser.context, `${server.url}?v=1&damping_ns_per_m=8040`);
  await waitForSpec(page, 'spec.damping_ns_per_m === 8040');
  const modes = await readModes(page);
  const [, hop, hopZeta] = modes['wheel hop'];
  assert.match(hop, /^overdamped \(τ₁ = \d[\d.]* s, τ₂ = \d[\d.]* s\)/, `wheel hop: ${hop}`);
  assert.ok(Number(hopZeta) > 1, `ζ of an overdamped mode is above 1: ${hopZeta}`);
  const [bodyUndamped, body] = modes.body;
  assert.match(body, /merged with wheel hop/, `body: ${body}`);
  // The body pair oscillates above the body's undamped frequency: the table says why.
  assert.ok(parseFloat(body) > Number(bodyUndamped), `${body} vs ${bodyUndamped}`);
  assert.ok(Object.values(modes).every(([, d]) => !/^0\.00\b/.test(d)), JSON.stringify(modes));

  // Back at the default damping every mode shows a plain damped frequency.
  await page.goto(server.url);
  await waitForSpec(page, 'spec.damping_ns_per_m === 2300');
  const plain = await readModes(page);
  for (const [name, [, d]] of Object.entries(plain)) assert.match(d, /^\d+\.\d\d$/, `${name}: ${d}`);
  assert.deepEqual(errors, []);
});

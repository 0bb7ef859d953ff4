// The self-contained binary: the release `hddas` (as `cargo install --path server` builds it),
// copied alone into an empty directory and started with `/` as its working directory, serves a
// dashboard that loads, runs and plots. To prove the page comes from inside the binary and not
// from the source tree, the server runs in a private mount namespace in which the tree's `web/`
// and `static/` are covered by empty tmpfs mounts (util-linux `unshare`, as root).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, mkdtempSync, rmSync, existsSync, chmodSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { ROOT, startServer, launchBrowser, openPage, waitForRuns, readIndices } from './harness.mjs';

const RELEASE = process.env.HDDAS_RELEASE_BIN ?? join(ROOT, 'target', 'release', 'hddas');

let dir;
let server;
let browser;

before(async () => {
  assert.ok(existsSync(RELEASE), `${RELEASE} not found: run 'cargo build --release -p hddas' first`);
  dir = mkdtempSync(join(tmpdir(), 'hddas-installed-'));
  const bin = join(dir, 'hddas');
  copyFileSync(RELEASE, bin);
  chmodSync(bin, 0o755);
  const hide = ['web', 'static'].map((d) => `mount -t tmpfs hddas-hidden ${join(ROOT, d)}`).join(' && ');
  server = await startServer({
    bin: '/usr/bin/unshare',
    args: ['--mount', '--propagation', 'private', 'sh', '-c', `${hide} && exec ${bin} serve --port 0`],
    cwd: '/',
  });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await server?.stop();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

test('the release binary copied to an empty directory serves a working dashboard from /', async () => {
  const { page, errors } = await openPage(browser.context, server.url);
  await waitForRuns(page, 1);
  const indices = await readIndices(page);
  assert.equal(Object.keys(indices).length, 6);
  assert.ok(Object.values(indices).every((v) => Number.isFinite(Number(v)) && Number(v) > 0), JSON.stringify(indices));
  const plots = await page.evaluate(() => window.__hddas.describePlots());
  assert.ok(plots.length > 0 && plots.every((p) => p.lengths[0] > 0), JSON.stringify(plots));
  // The vendored chart library came from inside the binary too, byte for byte.
  const uplot = await page.evaluate(async () => (await fetch('vendor/uPlot.esm.js')).text());
  assert.equal(uplot, readFileSync(join(ROOT, 'static', 'vendor', 'uPlot.esm.js'), 'utf8'));
  assert.deepEqual(errors, []);
  await page.close();
});

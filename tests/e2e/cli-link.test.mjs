// A link copied from the page runs from the command line: `hddas simulate --link '<the copied
// link>'` gives the indices the page shows, bit for bit (the same f64s), for a link the page made
// and for an older-version link the page opened.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFile } from 'node:child_process';
import { promisify } from 'node:util';
import { join } from 'node:path';
import { useServerAndBrowser, openPage, waitForRuns, waitForSpec, readIndices, ROOT } from './harness.mjs';

const run = promisify(execFile);
const HDDAS = process.env.HDDAS_BIN ?? join(ROOT, 'target', 'debug', 'hddas');
const lab = useServerAndBrowser();

/** Clicks "Copy link" and returns the link the page made. */
async function copyLink(page) {
  const before = await page.evaluate(() => window.__hddas.copiedLink);
  await page.getByTestId('copy-link').click();
  const handle = await page.waitForFunction((old) => {
    const link = window.__hddas.copiedLink;
    return link && link !== old ? link : null;
  }, before);
  return handle.jsonValue();
}

/**
 * The command line's indices for a link, as numbers.
 * @param {string} link
 */
async function cliIndices(link) {
  const { stdout } = await run(HDDAS, ['simulate', '--link', link, '--json'], { maxBuffer: 1 << 24 });
  return JSON.parse(stdout).indices;
}

/**
 * The page's six indices (the exact texts it holds) as numbers.
 * @param {import('playwright-core').Page} page
 */
async function pageIndices(page) {
  const shown = await readIndices(page);
  assert.equal(Object.keys(shown).length, 6, JSON.stringify(shown));
  return Object.fromEntries(Object.entries(shown).map(([k, v]) => [k, Number(v)]));
}

test('hddas simulate --link with a link copied from the page gives the page\'s indices bit for bit', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  await page.getByTestId('sel-seed').selectOption('3');
  await waitForSpec(page, 'spec.seed === 3');
  const speed = page.getByTestId('num-speed_rpm');
  await speed.fill('700');
  await speed.press('Enter');
  await waitForSpec(page, 'spec.seed === 3 && spec.speed_rpm === 700');
  const shown = await pageIndices(page);
  const link = await copyLink(page);
  assert.match(link, /^http:\/\/.*\?v=\d+&/);
  assert.deepEqual(await cliIndices(link), shown, link);
  assert.deepEqual(errors, []);
  await page.close();
});

test('an older-version link the page opened runs the same from the command line', async () => {
  const link = `${lab.url}?v=2&speed_rpm=300&damping_ns_per_m=1200&seed=2`;
  const { page, errors } = await openPage(lab.context, link);
  await waitForRuns(page, 1);
  await waitForSpec(page, 'spec.speed_rpm === 300 && spec.seed === 2');
  const shown = await pageIndices(page);
  // What the page rewrote the address to (today's version, version 2's values) and the link as
  // it came both run the page's run.
  const rewritten = await page.evaluate(() => location.href);
  assert.notEqual(rewritten, link);
  assert.deepEqual(await cliIndices(link), shown, link);
  assert.deepEqual(await cliIndices(rewritten), shown, rewritten);
  assert.deepEqual(errors, []);
  await page.close();
});

// A link copied from the page runs from the command line: `hddas simulate --link '<the copied
// link>'` gives the indices the page shows, bit for bit (the same f64s), for a link the page made
// and for an older-version link the page opened; `hddas sweep --link '<the Studies view's link>'`
// gives every cell the page's study computed.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFile } from 'node:child_process';
import { readFileSync } from 'node:fs';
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

test('hddas sweep --link with the Studies view\'s link gives every cell of the page\'s study bit for bit', async () => {
  const version = (await (await fetch(new URL('api/schema', lab.url))).json())['x-version'];
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${version}&duration_s=2&transient_s=0.5&seed=4`);
  await waitForRuns(page, 1);
  // The Run view's contact map is computed before the study, not beside it.
  await page.waitForFunction(() => {
    const m = window.__hddas.contactMap();
    return m && !m.pending && m.fetches >= 1;
  });
  await page.getByTestId('tab-studies').click();
  await page.waitForFunction(() => document.querySelectorAll('[data-testid="study-picker"] option').length >= 5);
  await page.getByTestId('study-picker').selectOption('sweep');
  await page.getByTestId('study-param-speeds_rpm').fill('300,600');
  await page.getByTestId('study-param-dampings_ns_per_m').fill('1200,3600');
  await page.getByTestId('study-run').click();
  await page.waitForFunction(() => {
    const st = window.__hddas.studies();
    return st && st.log.length > 0 && st.log[st.log.length - 1].status === 'done';
  }, null, { timeout: 120_000, polling: 50 });
  const link = await page.getByTestId('study-share-url').inputValue();
  assert.equal(new URL(link).searchParams.get('view'), 'studies');
  const [d] = await Promise.all([page.waitForEvent('download'), page.getByTestId('study-json').click()]);
  const shown = JSON.parse(readFileSync(await d.path(), 'utf8'));
  assert.equal(shown.cells.length, 4);

  const { stdout } = await run(HDDAS, ['sweep', '--link', link, '--json'], { maxBuffer: 1 << 24 });
  const cli = JSON.parse(stdout);
  assert.equal(cli.points.length, 4);
  for (const cell of shown.cells) {
    const point = cli.points[cell.index];
    assert.equal(point.speed_rpm, cell.speed_rpm);
    assert.equal(point.damping_ns_per_m, cell.damping_ns_per_m);
    assert.equal(cli.base.seed, 4, 'the base spec of the link');
    assert.deepEqual(point.indices.Ok, cell.indices, `cell ${cell.index}`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

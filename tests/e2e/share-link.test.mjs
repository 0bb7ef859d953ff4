// Share links: a copied link reproduces the run to the last digit, every link carries the
// run-spec version first (the server's current one, from its schema), a link of version 1 or
// without one runs version 1's run and is rewritten in the current version, an unknown version is reported,
// a pinned run A travels with the link, a bad value is reported with its field named, and
// back/forward walk through earlier settings.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useServerAndBrowser, openPage, openPinnedComparison, waitForRuns, waitForSpec, readIndices } from './harness.mjs';
import { rawNumberMembers } from '../../web/js/format.js';

const lab = useServerAndBrowser();

/** The run-spec version the server writes (its schema's `x-version`). */
let currentVersion = null;
async function current() {
  if (currentVersion === null) {
    const res = await fetch(new URL('api/schema', lab.url));
    currentVersion = (await res.json())['x-version'];
    assert.ok(Number.isInteger(currentVersion) && currentVersion >= 1, String(currentVersion));
  }
  return currentVersion;
}

/** The query of the page's URL as the page itself sees it. */
function search(page) {
  return page.evaluate(() => location.search);
}

/** Clicks "Copy link" and waits for the link the page made (it may still be writing the clipboard). */
async function copyLink(page) {
  const before = await page.evaluate(() => window.__hddas.copiedLink);
  await page.getByTestId('copy-link').click();
  const handle = await page.waitForFunction((old) => {
    const link = window.__hddas.copiedLink;
    return link && link !== old ? link : null;
  }, before);
  const link = await handle.jsonValue();
  // Whether the clipboard took it or not, the page says so within its clipboard timeout.
  await page.waitForFunction(() => /copied|copy it/.test(document.getElementById('copy-feedback').textContent));
  return link;
}

/** The six indices of the server's own run report for a query, as exact number texts. */
async function reportIndices(query) {
  const res = await fetch(new URL(`api/run?${query}`, lab.url));
  assert.equal(res.status, 200, `api/run?${query}`);
  return rawNumberMembers(await res.text(), 'indices');
}

test('a copied share link opened in a new page shows the same indices to the last digit', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  await page.getByTestId('sel-seed').selectOption('3');
  await waitForSpec(page, 'spec.seed === 3');
  const speed = page.getByTestId('num-speed_rpm');
  await speed.fill('700');
  await speed.press('Enter');
  await waitForSpec(page, 'spec.seed === 3 && spec.speed_rpm === 700');
  const first = await readIndices(page);

  const link = await copyLink(page);
  assert.equal(link, await page.getByTestId('share-url').inputValue());
  const url = new URL(link);
  assert.equal(url.search.split('&')[0], `?v=${await current()}`, 'the version comes first');
  assert.equal(url.searchParams.get('seed'), '3');
  assert.equal(Number(url.searchParams.get('speed_rpm')), 700);
  assert.equal(url.searchParams.get('damping_ns_per_m'), null, 'defaults are left out of the link');
  assert.equal(url.searchParams.get('pinned'), null, 'nothing pinned, no pinned');
  assert.equal(await search(page), url.search, 'the URL bar holds the same link');

  const other = await openPage(lab.context, link);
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

test('Copy link gives the link at once and says how to copy it when the clipboard never answers', async () => {
  const page = await lab.context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  // A clipboard that keeps its promise pending, as headless browsers may, and notes what the
  // page had exposed when it was asked to write.
  await page.addInitScript(() => {
    const writeText = (text) => {
      window.__clipboardCall = { text, copiedLink: window.__hddas?.copiedLink ?? null };
      return new Promise(() => {});
    };
    Object.defineProperty(navigator, 'clipboard', { value: { writeText } });
    document.execCommand = () => false;
  });
  const v = await current();
  await page.goto(`${lab.url}?v=${v}&seed=5`);
  await waitForRuns(page, 1);
  await page.getByTestId('copy-link').click();
  const call = await page.waitForFunction(() => window.__clipboardCall).then((h) => h.jsonValue());
  assert.equal(call.text, `${lab.url}?v=${v}&seed=5`);
  assert.equal(call.copiedLink, call.text, 'the link is exposed before the clipboard is written');
  assert.equal(await page.getByTestId('share-url').inputValue(), call.text);
  // The page stops waiting for the clipboard and says how to copy by hand.
  await page.waitForFunction(() => document.getElementById('copy-feedback').textContent === 'Select the link above and copy it.');
  assert.equal(await page.evaluate(() => window.__hddas.copiedLink), call.text);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a link of the current version reproduces its run to the last digit', async () => {
  const query = `v=${await current()}&speed_rpm=700&damping_ns_per_m=3000&seed=3`;
  const { page, errors } = await openPage(lab.context, `${lab.url}?${query}`);
  await waitForRuns(page, 1);
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  assert.equal(spec.damping_ns_per_m, 3000);
  assert.equal(spec.speed_rpm, 700);
  assert.equal(spec.seed, 3);
  const shown = await readIndices(page);
  const report = await reportIndices(query);
  assert.equal(Object.keys(report).length, 6);
  assert.deepEqual(shown, report, 'the page and the server report print the same digits');
  assert.equal(await page.getByTestId('message').isHidden(), true, 'a current link needs no message');
  assert.equal(await search(page), `?${query}`, 'the link is already in the page’s own form');
  assert.equal(await page.evaluate(() => window.__hddas.lastQuery()), query, 'the server writes the same link');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a v=1 link, and one without v, run version 1’s run to the last digit in the current version’s words', async () => {
  const v = await current();
  // Version 2 added the road's start-up ramp (1 s); a version-1 link has none. Version 3
  // lengthened the step from 0.2 ms; a version-1 or -2 link keeps it. Version 4 changed the
  // current-zero search; older links keep the four regula-falsi trials. Version 5 made the
  // step slip-limited and the indices time averages; older links keep a fixed step and samples.
  const older = [
    '&startup_ramp_s=0',
    v >= 3 ? '&time_step_s=0.0002' : '',
    v >= 5 ? '&time_step_rule=fixed' : '',
    v >= 4 ? '&current_zero_search=four-secant-trials' : '',
    v >= 5 ? '&index_averaging=step-samples' : '',
    v >= 6 ? '&contact_search=step-start' : '',
  ].join('');
  const rewritten = v === 1 ? '?v=1&damping_ns_per_m=3000&seed=3' : `?v=${v}&damping_ns_per_m=3000&seed=3${older}`;
  for (const query of ['v=1&damping_ns_per_m=3000&seed=3', 'seed=3&damping_ns_per_m=3000']) {
    const { page, errors } = await openPage(lab.context, `${lab.url}?${query}`);
    await waitForRuns(page, 1);
    assert.equal(await search(page), rewritten, query);
    assert.equal(`?${await page.evaluate(() => window.__hddas.lastQuery())}`, rewritten, 'the server writes the same link');
    assert.equal((await page.evaluate(() => window.__hddas.lastSpec())).startup_ramp_s, 0);
    const indices = await readIndices(page);
    assert.deepEqual(indices, await reportIndices('v=1&damping_ns_per_m=3000&seed=3'), query);
    assert.deepEqual(indices, await reportIndices(rewritten.slice(1)), 'the rewritten link names the same run');
    if (v !== 1) {
      const text = await page.getByTestId('message').innerText();
      assert.match(text, /made with version 1 of the run settings/);
      assert.match(text, /startup_ramp_s: 0 s → 1 s/);
    }
    assert.deepEqual(errors, []);
    await page.close();
  }
});

test('?v=99 opens the page with a message naming v, and runs the rest of the link', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=99&seed=3`);
  const message = page.getByTestId('message');
  await message.waitFor({ state: 'visible' });
  const text = await message.innerText();
  assert.match(text, /\bv = “99”/);
  assert.match(text, /allowed: 1\b/);
  assert.equal(await message.getAttribute('data-fields'), 'v');
  await waitForSpec(page, 'spec.seed === 3');
  assert.equal(await search(page), '?v=99&seed=3', 'a link with a problem stays as it was opened');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a link with pinned= opens with A pinned and the same A/B indices as the page that made it', async () => {
  const { page, errors, indicesA } = await openPinnedComparison(lab.context, lab.url, 1200, 3600);
  const b = await readIndices(page);
  const a = await readIndices(page, 'pinned');
  assert.deepEqual(a, indicesA, 'column A is the run that was pinned');
  assert.equal(Object.keys(a).length, 6);
  assert.notDeepEqual(a, b);
  const info = await page.getByTestId('pinned-info').innerText();

  const link = await copyLink(page);
  const url = new URL(link);
  const v = await current();
  assert.equal(url.search.split('&')[0], `?v=${v}`);
  assert.equal(url.searchParams.get('pinned'), 'damping_ns_per_m=1200', 'A travels as its own encoded pairs');
  assert.equal(url.searchParams.get('damping_ns_per_m'), '3600');
  assert.equal(await search(page), url.search, 'the URL bar holds the pinned A too');
  // The CSV and JSON links name run B alone, with the version.
  assert.equal(await page.getByTestId('csv-link').getAttribute('href'), `api/run.csv?v=${v}&damping_ns_per_m=3600`);
  assert.equal(await page.getByTestId('json-link').getAttribute('href'), `api/run?v=${v}&damping_ns_per_m=3600`);
  await page.close();

  const other = await openPage(lab.context, link);
  await waitForRuns(other.page, 2);
  const pinnedSpec = await other.page.evaluate(() => window.__hddas.pinnedSpec());
  assert.equal(pinnedSpec?.damping_ns_per_m, 1200, 'A is pinned');
  assert.equal((await other.page.evaluate(() => window.__hddas.lastSpec())).damping_ns_per_m, 3600, 'B is shown');
  assert.deepEqual(await readIndices(other.page), b, 'B to the last digit');
  assert.deepEqual(await readIndices(other.page, 'pinned'), a, 'A to the last digit');
  assert.equal(await other.page.getByTestId('pinned-info').innerText(), info);
  assert.equal(await other.page.getByTestId('unpin').isEnabled(), true);
  assert.equal(await other.page.getByTestId('num-damping_ns_per_m').inputValue(), '3600');
  assert.equal(await search(other.page), url.search);
  const plots = await other.page.evaluate(() => window.__hddas.describePlots());
  for (const p of plots) assert.ok(p.series.some((s) => /\bA\b/.test(s)), `${p.id} has an A series: ${p.series}`);

  // Clearing A takes it out of the link.
  await other.page.getByTestId('unpin').click();
  await other.page.waitForFunction(() => !new URLSearchParams(location.search).has('pinned'));
  assert.equal(new URL(await other.page.getByTestId('share-url').inputValue()).searchParams.get('pinned'), null);
  assert.deepEqual([...errors, ...other.errors], []);
  await other.page.close();
});

test('?damping_ns_per_m=abc opens the page with a message naming the field', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${await current()}&damping_ns_per_m=abc`);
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
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${await current()}&eccentricity_mm=0.5&motor.air_gap_m=0.0005`);
  const message = page.getByTestId('message');
  await message.waitFor({ state: 'visible', timeout: 60_000 });
  const text = await message.innerText();
  assert.match(text, /eccentricity_mm/);
  assert.match(text, /server refused/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('back and forward walk through committed settings and re-run them', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const v = await current();
  assert.equal(await search(page), `?v=${v}`, 'the default run is the version alone');
  const box = page.getByTestId('num-damping_ns_per_m');
  await box.fill('3000');
  await box.press('Enter');
  await waitForSpec(page, 'spec.damping_ns_per_m === 3000');
  const at3000 = await readIndices(page);
  await page.getByTestId('sel-seed').selectOption('4');
  await waitForSpec(page, 'spec.seed === 4 && spec.damping_ns_per_m === 3000');

  await page.goBack();
  await waitForSpec(page, 'spec.seed === 1 && spec.damping_ns_per_m === 3000');
  assert.equal(await search(page), `?v=${v}&damping_ns_per_m=3000`);
  assert.equal(await page.getByTestId('sel-seed').inputValue(), '1');
  assert.deepEqual(await readIndices(page), at3000, 'the earlier run is reproduced exactly');

  await page.goBack();
  await waitForSpec(page, 'spec.damping_ns_per_m === 2300');
  assert.equal(await search(page), `?v=${v}`);

  await page.goForward();
  await page.goForward();
  await waitForSpec(page, 'spec.seed === 4 && spec.damping_ns_per_m === 3000');
  assert.equal(await page.getByTestId('sel-seed').inputValue(), '4');
  assert.equal(await search(page), `?v=${v}&damping_ns_per_m=3000&seed=4`);
  assert.deepEqual(errors, []);
  await page.close();
});

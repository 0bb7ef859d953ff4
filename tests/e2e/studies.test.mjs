// The Studies view against the real server: the tab bar (keyboard, aria, the view in the URL,
// back/forward, Run-view links unchanged); every study run from the page with small ranges and
// short runs, streaming with progress, drawing its figure with the streamed number of points;
// its link opened in a new page reruns it with the same numbers (the downloaded JSON and CSV
// byte for byte); a study cancelled mid-way gets no more cells and says so; a refused
// parameter is shown as the server words it, on its field. The time from pressing Run to the
// first cell on screen is reported (a diagnostic, not an assertion).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { request } from 'node:http';
import { useServerAndBrowser, openPage, waitForRuns } from './harness.mjs';

const lab = useServerAndBrowser();

/** Short runs: 2 s with a 0.5 s transient (every study's window fits its 0.5–1 s segments). */
const SHORT = 'duration_s=2&transient_s=0.5';

/** The server's run-spec version. */
async function version() {
  const res = await fetch(new URL('api/schema', lab.url));
  return (await res.json())['x-version'];
}

/** The Studies view's state, from the page's test hook. */
function studies(page) {
  return page.evaluate(() => window.__hddas.studies());
}

/** Opens the Run view on short runs, waits for its run, and switches to the Studies tab. */
async function openStudies() {
  const opened = await openPage(lab.context, `${lab.url}?v=${await version()}&${SHORT}`);
  await waitForRuns(opened.page, 1);
  // The Run view's contact map (56 runs) is computed before the study, not beside it.
  await opened.page.waitForFunction(() => {
    const m = window.__hddas.contactMap();
    return m && !m.pending && m.fetches >= 1;
  });
  await opened.page.getByTestId('tab-studies').click();
  await opened.page.waitForFunction(() => document.querySelectorAll('[data-testid="study-picker"] option').length >= 5);
  return opened;
}

/** Waits until the last study run of the page has ended with `status`. */
async function waitForStudy(page, status = 'done', timeout = 60_000) {
  await page.waitForFunction(
    (s) => {
      const st = window.__hddas.studies();
      return st && st.log.length > 0 && st.log[st.log.length - 1].status === s;
    },
    status,
    { timeout, polling: 50 },
  );
  return studies(page);
}

/**
 * Picks `study`, types its parameters and presses Run study; waits until it is done.
 * @param {import('playwright-core').Page} page
 * @param {string} study
 * @param {Record<string, string>} params
 */
async function runFromPage(page, study, params) {
  await runFromPageNoWait(page, study, params);
  return waitForStudy(page);
}

/**
 * Picks `study`, types its parameters and presses Run study; returns once the run started.
 * @param {import('playwright-core').Page} page
 * @param {string} study
 * @param {Record<string, string>} params
 */
async function runFromPageNoWait(page, study, params) {
  await page.getByTestId('study-picker').selectOption(study);
  for (const [name, value] of Object.entries(params)) {
    const box = page.getByTestId(`study-param-${name}`);
    if ((await box.evaluate((el) => el.tagName)) === 'SELECT') await box.selectOption(value);
    else await box.fill(value);
  }
  const runs = (await studies(page)).log.length;
  await page.getByTestId('study-run').click();
  await page.waitForFunction((n) => window.__hddas.studies().log.length > n, runs);
}

/** Clicks a download button and returns the downloaded file's bytes. */
async function download(page, testid) {
  const [d] = await Promise.all([page.waitForEvent('download'), page.getByTestId(testid).click()]);
  return readFileSync(await d.path());
}

/**
 * Checks progress and streaming, opens the study's link in a new page, waits for it and
 * compares the downloads byte for byte. Returns the first page's state and JSON document.
 */
async function checkRunAndLink(page, errors, st) {
  assert.equal(st.cells, st.planCells, 'every cell of the plan streamed in');
  assert.ok(st.planCells > 0);
  assert.equal(await page.getByTestId('study-progress').getAttribute('aria-valuenow'), String(st.planCells));
  assert.match(await page.getByTestId('study-status').textContent(), new RegExp(`^Done: ${st.planCells} cells`));
  const link = await page.getByTestId('study-share-url').inputValue();
  const url = new URL(link);
  assert.equal(url.searchParams.get('view'), 'studies');
  assert.equal(url.searchParams.get('study'), st.study);
  assert.equal(url.search, await page.evaluate(() => location.search), 'the address bar holds the study link');
  const json = await download(page, 'study-json');
  const csv = await download(page, 'study-csv');
  assert.match(csv.toString('utf8'), new RegExp(`^# study: ${st.study}\\n# query: v=\\d+&[^\\n]*\\n# link: ${link.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}\\n`));

  const other = await openPage(lab.context, link);
  await other.page.waitForFunction(() => window.__hddas?.studies()?.log.length > 0);
  const again = await waitForStudy(other.page);
  assert.equal(await other.page.getByTestId('tab-studies').getAttribute('aria-selected'), 'true', 'the link opens the Studies view');
  assert.equal(again.study, st.study);
  assert.equal(again.query, st.query);
  assert.ok((await download(other.page, 'study-json')).equals(json), 'the same JSON, byte for byte');
  assert.ok((await download(other.page, 'study-csv')).equals(csv), 'the same CSV, byte for byte');
  assert.deepEqual([...errors, ...other.errors], []);
  await other.page.close();
  return JSON.parse(json.toString('utf8'));
}

test('the tab bar: tabs with aria and keys, the view in the URL, back and forward, Run links unchanged', async () => {
  const v = await version();
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${v}&damping_ns_per_m=3600`);
  await waitForRuns(page, 1);
  const run = page.getByTestId('tab-run');
  const stud = page.getByTestId('tab-studies');
  assert.equal(await page.getByRole('tablist').count(), 1);
  assert.equal(await run.getAttribute('aria-selected'), 'true');
  assert.equal(await stud.getAttribute('aria-selected'), 'false');
  assert.equal(await stud.getAttribute('tabindex'), '-1', 'only the selected tab is in the tab order');
  await run.focus();
  await page.keyboard.press('ArrowRight');
  await page.waitForFunction(() => location.search === '?view=studies');
  assert.equal(await stud.getAttribute('aria-selected'), 'true');
  assert.ok(await page.getByTestId('view-studies').isVisible());
  assert.ok(!(await page.locator('#view-run').isVisible()));
  assert.equal(await page.evaluate(() => document.activeElement?.id), 'tab-studies');
  // The base run spec is the Run view's settings.
  assert.match(await page.getByTestId('study-base').textContent(), /damping_ns_per_m=3600/);
  await page.goBack();
  await page.waitForFunction(() => document.getElementById('view-studies').hidden);
  assert.equal(await page.evaluate(() => location.search), `?v=${v}&damping_ns_per_m=3600`, 'the Run-view link as it was');
  assert.equal(await run.getAttribute('aria-selected'), 'true');
  await page.goForward();
  await page.waitForFunction(() => !document.getElementById('view-studies').hidden);
  await page.keyboard.press('Home');
  await stud.focus();
  await page.keyboard.press('ArrowLeft');
  await page.waitForFunction((q) => location.search === q, `?v=${v}&damping_ns_per_m=3600`);
  await waitForRuns(page, 1);
  assert.deepEqual(errors, []);
  await page.close();
});

test('sweep: runs from the page, streams, draws lines and heatmaps with every cell, reruns from its link', async (t) => {
  const { page, errors } = await openStudies();
  const st = await runFromPage(page, 'sweep', { speeds_rpm: '100,400,700', dampings_ns_per_m: '1200,3600', seeds: '' });
  assert.equal(st.planCells, 6);
  // Drawn: the figure's draw calls with the first cell done; on screen: the frame that renders
  // it has been laid out, painted and committed (timed by the page).
  await page.waitForFunction(() => window.__hddas.studies().timing.firstCellShownMs > 0);
  const timing = (await studies(page)).timing;
  const ms = (k) => (timing[k] - timing.pressedMs).toFixed(0);
  t.diagnostic(`sweep: Run pressed → plan ${ms('planMs')} ms, first cell received ${ms('firstCellMs')} ms, drawn ${ms('firstCellDrawnMs')} ms, on screen ${ms('firstCellShownMs')} ms`);
  const { plots, heatmaps } = st.figure;
  assert.equal(plots.length, 6, 'one line family per index');
  assert.equal(heatmaps.length, 6, 'one heatmap per index');
  const stopped = st.figure.plots[0].labels.length;
  for (const p of plots) {
    assert.deepEqual(p.series.slice(1), ['c = 1200 N·s/m', 'c = 3600 N·s/m'], 'a line per damping, named');
    assert.deepEqual(p.lengths, [3, 3, 3], 'a point per speed');
    assert.equal(p.finite[0] + p.finite[1] + stopped, 6, 'every cell is a point or marked');
    assert.match(p.series[0], /Motor speed \(rpm\)/);
  }
  for (const m of heatmaps) {
    assert.equal(m.columns * m.rows, 6);
    assert.equal(m.filled + m.marks.length, 6);
    assert.ok(m.domain && m.domain[0] <= m.domain[1]);
  }
  const doc = await checkRunAndLink(page, errors, st);
  assert.equal(doc.cells.length, 6);
  assert.deepEqual(doc.cells.map((c) => [c.speed_rpm, c.damping_ns_per_m]), [[100, 1200], [100, 3600], [400, 1200], [400, 3600], [700, 1200], [700, 3600]]);
  await page.close();
});

test('sweep: the fixed y-axis keeps its range, typed or locked, as cells arrive', async () => {
  const { page, errors } = await openStudies();
  await runFromPage(page, 'sweep', { speeds_rpm: '100,700', dampings_ns_per_m: '2300', seeds: '' });
  await page.getByTestId('study-y-mode').selectOption('typed');
  await page.getByTestId('study-y-range').fill('0, 5');
  await page.getByTestId('study-y-range').press('Enter');
  let st = await studies(page);
  for (const p of st.figure.plots) assert.deepEqual(p.yRange, [0, 5]);
  await page.getByTestId('study-y-mode').selectOption('lock');
  st = await studies(page);
  const locked = st.figure.plots.map((p) => p.yRange);
  // A new study with other numbers: the locked axes stay where they were.
  await runFromPage(page, 'sweep', { speeds_rpm: '300,500', dampings_ns_per_m: '1200', seeds: '' });
  st = await studies(page);
  assert.deepEqual(st.figure.plots.map((p) => p.yRange), locked);
  assert.deepEqual(errors, []);
  await page.close();
});

test('compare: the ratio of every index for both traditional models, with its spread over two seeds', async () => {
  const { page, errors } = await openStudies();
  const st = await runFromPage(page, 'compare', { seeds: '1,2' });
  assert.equal(st.planCells, 6, '3 models × 2 seeds');
  const [plot] = st.figure.plots;
  assert.equal(plot.lengths[0], 6, 'six indices');
  assert.match(plot.series[1], /traditional-3dof \/ hdd-as/);
  assert.match(plot.series[2], /traditional-2dof \/ hdd-as/);
  assert.ok(plot.guides.some((g) => /^1/.test(g)), 'the ratio 1 drawn as a guide');
  assert.ok(plot.finite[0] >= 5 && plot.finite[1] >= 5, 'the ratios are drawn');
  // The spread over the two seeds: a whisker on every bar, from the smaller seed's ratio to
  // the larger's, around the ratio of the means (a mediant lies between the ratios it joins).
  assert.equal(plot.whiskers.length, plot.finite[0] + plot.finite[1], 'a whisker per bar');
  for (const w of plot.whiskers) {
    assert.ok(w.lo <= w.hi, JSON.stringify(w));
    assert.ok(w.bar !== null && w.lo <= w.bar * (1 + 1e-12) && w.bar <= w.hi * (1 + 1e-12), `the bar within its whisker: ${JSON.stringify(w)}`);
  }
  assert.ok(plot.whiskers.some((w) => w.hi > w.lo), 'two roads give two ratios');
  assert.deepEqual(plot.series.slice(1, 3).map((s) => s.replace(/ \(.*$/, '')), ['traditional-3dof / hdd-as', 'traditional-2dof / hdd-as']);
  await checkRunAndLink(page, errors, st);
  await page.close();
});

test('transmissibility: linear FRF and the run H1 with coherence, per damping, modes marked', async () => {
  const { page, errors } = await openStudies();
  const st = await runFromPage(page, 'transmissibility', { input: 'road', dampings_ns_per_m: '1200,3600', segment_s: '0.5', seeds: '' });
  assert.equal(st.planCells, 2);
  const plots = st.figure.plots;
  assert.ok(plots.length >= 3 && plots.length % 3 === 0, 'magnitude, phase and coherence per response');
  for (const p of plots) {
    assert.ok(p.lengths[0] > 10);
    assert.ok(p.finite.every((n) => n > 0), `${p.title}: every curve has points (${p.finite})`);
    assert.ok(p.guides.some((g) => /Hz/.test(g)), 'natural frequencies marked');
  }
  const mag = plots[0];
  assert.deepEqual(mag.series.slice(1).map((s) => s.replace(/ N·s\/m$/, '')), ['linearised FRF, c = 1200', 'run H1, c = 1200', 'linearised FRF, c = 3600', 'run H1, c = 3600']);
  assert.match(mag.series[0], /Frequency \(Hz\)/);
  await checkRunAndLink(page, errors, st);
  await page.close();
});

test('bench: the acceleration ASD with its peaks labelled, and the phase current', async () => {
  const { page, errors } = await openStudies();
  const st = await runFromPage(page, 'bench', { base: 'spec', segment_s: '0.5', seeds: '' });
  assert.equal(st.planCells, 1);
  const [asd, current] = st.figure.plots;
  assert.ok(asd.lengths[0] > 10 && asd.finite[0] > 10);
  assert.equal(asd.labels.length, st.figure.peaks.length, 'every peak labelled');
  assert.ok(asd.labels.every((l) => / Hz$/.test(l)));
  // The peak labels and the modes' names are SVG text placed by a collision pass: every one
  // shown, inside the plot, and no two boxes meet.
  const boxes = await page.evaluate(() =>
    [...document.querySelectorAll('[data-testid="plot-labels-bench-asd"] text')].map((t) => {
      const b = /** @type {SVGTextElement} */ (t).getBBox();
      const area = t.closest('svg')?.getBoundingClientRect();
      return { text: t.textContent, shown: t.getAttribute('display') !== 'none', x: b.x, y: b.y, w: b.width, h: b.height, W: area?.width ?? 0, H: area?.height ?? 0 };
    }),
  );
  assert.equal(asd.hiddenLabels, 0, `every label found a place: ${JSON.stringify(boxes)}`);
  const peakBoxes = boxes.filter((b) => /^[\d.]+ Hz$/.test(b.text ?? ''));
  assert.equal(peakBoxes.length, asd.labels.length, 'a box per peak');
  assert.ok(boxes.length > peakBoxes.length, `the modes are named too: ${boxes.map((b) => b.text)}`);
  for (const b of boxes) {
    assert.ok(b.shown && b.w > 0 && b.h > 0, `${b.text} drawn`);
    assert.ok(b.x >= -1 && b.y >= -1 && b.x + b.w <= b.W + 1 && b.y + b.h <= b.H + 1, `${b.text} inside the plot: ${JSON.stringify(b)}`);
  }
  for (let i = 0; i < boxes.length; i++) {
    for (let j = i + 1; j < boxes.length; j++) {
      const [a, c] = [boxes[i], boxes[j]];
      const meet = a.x < c.x + c.w && c.x < a.x + a.w && a.y < c.y + c.h && c.y < a.y + a.h;
      assert.ok(!meet, `labels "${a.text}" and "${c.text}" overlap: ${JSON.stringify([a, c])}`);
    }
  }
  assert.ok(current.lengths[0] > 10 && current.finite[0] === current.lengths[0]);
  await checkRunAndLink(page, errors, st);
  await page.close();
});

test('campbell: four spectrograms filled by every speed, orders and modes over them, mean of two seeds', async () => {
  const { page, errors } = await openStudies();
  const st = await runFromPage(page, 'campbell', { from_rpm: '300', to_rpm: '700', speed_count: '3', seeds: '1,2', figure_max_hz: '100' });
  assert.equal(st.planCells, 6, '3 speeds × 2 seeds');
  assert.equal(st.figure.heatmaps.length, 4);
  for (const m of st.figure.heatmaps) {
    assert.equal(m.columns, 3);
    assert.ok(m.rows > 50);
    assert.ok(m.filled > m.columns * (m.rows - 2), `${m.title}: ${m.filled} of ${m.columns * m.rows}`);
    assert.ok(m.lines.includes('1×'), `orders drawn: ${m.lines}`);
    assert.ok(m.lines.some((l) => / mode$/.test(l)), `natural frequencies drawn: ${m.lines}`);
  }
  // The spread over the two seeds: the colour shows the largest, the smallest seed's ASD or the
  // band's width instead of the mean. Bin by bin max ≥ mean ≥ min, so are the panels' tops; a
  // band's width is never negative.
  assert.equal(st.figure.statistic, 'mean');
  const tops = async (statistic) => {
    await page.getByTestId('campbell-statistic').selectOption(statistic);
    const f = (await studies(page)).figure;
    assert.equal(f.statistic, statistic);
    return f.heatmaps.map((m) => m.domain);
  };
  const mean = st.figure.heatmaps.map((m) => m.domain);
  const max = await tops('max');
  const min = await tops('min');
  const band = await tops('band');
  mean.forEach((d, i) => {
    assert.ok(max[i][1] >= d[1] && d[1] >= min[i][1], `panel ${i}: max ${max[i][1]} ≥ mean ${d[1]} ≥ min ${min[i][1]}`);
    assert.ok(band[i][0] >= 0 && band[i][1] > 0, `panel ${i}: band widths ${band[i]}`);
  });
  assert.match(await page.locator('[data-testid^="study-heatmap-campbell-"]').first().textContent(), /largest \/ smallest of 2 seeds/);
  assert.deepEqual(await tops('mean'), mean, 'back to the mean: the same colours');
  await checkRunAndLink(page, errors, st);
  await page.close();
});

test('a study is cancelled mid-way: no more cells arrive and the page says cancelled', async () => {
  const v = await version();
  // Opened from a link (it runs at once): 20 cells of 20 s runs at a 50 µs step, about a second
  // of work each. (At the default step the whole study took under a second, and could end
  // before the cancel landed.)
  const { page, errors } = await openPage(lab.context, `${lab.url}?view=studies&study=sweep&speeds_rpm=100,200,300,400,500,600,700,800,900,1000&dampings_ns_per_m=1200,3600&v=${v}&duration_s=20&time_step_s=0.00005`);
  await page.waitForFunction(() => window.__hddas?.studies()?.cells >= 1, null, { polling: 20, timeout: 60_000 });
  await page.getByTestId('study-cancel').click();
  const st = await waitForStudy(page, 'cancelled');
  const at = st.log[0].cells;
  assert.ok(at >= 1 && at < 20, `cancelled after ${at} cells`);
  assert.match(await page.getByTestId('study-status').textContent(), /^Cancelled after \d+ of 20 cells/);
  assert.equal(await page.getByTestId('study-run').isEnabled(), true);
  assert.equal(await page.getByTestId('study-cancel').isEnabled(), false);
  // Another study runs to its end; the cancelled one got no cell meanwhile.
  await runFromPage(page, 'sweep', { speeds_rpm: '100', dampings_ns_per_m: '2300', seeds: '' });
  const after = await studies(page);
  assert.equal(after.log[0].cells, at);
  assert.equal(after.log[0].status, 'cancelled');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a refused parameter is shown as the server words it, on its field', async () => {
  const { page, errors } = await openStudies();
  await page.getByTestId('study-picker').selectOption('sweep');
  await page.getByTestId('study-param-speeds_rpm').fill('100,5000');
  await page.getByTestId('study-run').click();
  const st = await waitForStudy(page, 'error');
  assert.equal(st.error.field, 'speeds_rpm');
  assert.match(st.error.text, /speeds_rpm: .*5000.*allowed: 50 to 1000 rpm/);
  assert.equal(await page.getByTestId('study-param-speeds_rpm').getAttribute('aria-invalid'), 'true');
  assert.deepEqual(errors.filter((e) => !/status of 400/.test(e)), []);
  await page.close();
});

test('a study that would hold more memory than a client may is refused before it starts, on its largest field', async () => {
  const { page, errors } = await openStudies();
  await page.getByTestId('study-picker').selectOption('campbell');
  // 200 speeds × 10 seeds: 2000 cells, whose spectra and table would hold ≈ 150 MB.
  await page.getByTestId('study-param-speed_count').fill('200');
  await page.getByTestId('study-param-seeds').fill('1,2,3,4,5,6,7,8,9,10');
  await page.getByTestId('study-run').click();
  const st = await waitForStudy(page, 'error');
  assert.equal(st.error.field, 'speed_count');
  assert.match(st.error.text, /^The server refused the study — the campbell study would hold about \d+ MB .*--max-memory-mb/);
  assert.equal(await page.getByTestId('study-param-speed_count').getAttribute('aria-invalid'), 'true');
  assert.equal(st.cells, 0);
  assert.deepEqual(errors.filter((e) => !/status of 400/.test(e)), []);
  await page.close();
});

test('readable at 414 px: nothing of the Studies view is wider than the screen', async () => {
  const page = await lab.context.newPage();
  await page.setViewportSize({ width: 414, height: 800 });
  await page.goto(`${lab.url}?v=${await version()}&${SHORT}`);
  await page.getByTestId('tab-studies').click();
  await page.waitForFunction(() => document.querySelectorAll('[data-testid="study-picker"] option').length >= 5);
  await page.getByTestId('study-param-speeds_rpm').fill('100,700');
  await page.getByTestId('study-param-dampings_ns_per_m').fill('2300');
  await page.getByTestId('study-run').click();
  await waitForStudy(page);
  const wide = await page.evaluate(() =>
    [...document.querySelectorAll('#view-studies *')]
      .filter((el) => el.getBoundingClientRect().right > document.documentElement.clientWidth + 1)
      .map((el) => `${el.tagName}.${el.className}`),
  );
  assert.deepEqual(wide, []);
  await page.close();
});

test("a Studies link's base run spec becomes the Run view's settings, run when its tab is picked", async () => {
  const v = await version();
  const { page, errors } = await openPage(lab.context, `${lab.url}?view=studies&study=compare&seeds=4&v=${v}&seed=3&${SHORT}`);
  const st = await waitForStudy(page);
  assert.equal(st.planCells, 3);
  assert.match(await page.getByTestId('study-base').textContent(), /seed=3/);
  assert.equal(await page.evaluate(() => window.__hddas.runsCompleted), 0, 'the Run view waits while the Studies view is shown');
  await page.getByTestId('tab-run').click();
  await waitForRuns(page, 1);
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  assert.equal(spec.seed, 3);
  assert.equal(spec.duration_s, 2);
  const search = await page.evaluate(() => location.search);
  assert.ok(!search.includes('view='), `a Run-view link: ${search}`);
  assert.equal(new URLSearchParams(search).get('seed'), '3');
  // Back: the study's link again; the study shown is not run again.
  await page.goBack();
  await page.waitForFunction(() => !document.getElementById('view-studies').hidden);
  assert.equal((await studies(page)).log.length, 1);
  assert.deepEqual(errors, []);
  await page.close();
});

/**
 * Opens a study from another client address (127.0.0.N) and resolves once a line of type
 * `until` has come; `close()` drops the stream (the server stops that study). Resolves with
 * `got: null` instead if the study ends (or the stream closes) without such a line, and
 * rejects after `timeoutMs`: a wait here never hangs the suite.
 * @param {number} n
 * @param {string} query
 * @param {string} until
 * @param {number} [timeoutMs]
 * @returns {Promise<{close: () => void, got: string | null}>}
 */
function studyFrom(n, query, until, timeoutMs = 60_000) {
  return new Promise((resolve, reject) => {
    const url = new URL(`api/study?${query}`, lab.url);
    let settled = false;
    const settle = (/** @type {string | null} */ got) => {
      if (settled) return;
      settled = true;
      clearTimeout(timer);
      resolve({ close: () => req.destroy(), got });
    };
    const timer = setTimeout(() => {
      if (settled) return;
      settled = true;
      req.destroy();
      reject(new Error(`client 127.0.0.${n}: no "${until}" line in ${timeoutMs} ms for ${query}`));
    }, timeoutMs);
    const req = request({ host: url.hostname, port: url.port, path: `${url.pathname}${url.search}`, localAddress: `127.0.0.${n}` }, (res) => {
      let text = '';
      res.setEncoding('utf8');
      res.on('data', (piece) => {
        text += piece;
        const lines = text.split('\n');
        text = lines.pop() ?? '';
        const types = lines.map((l) => JSON.parse(l).type);
        if (types.includes(until)) settle(until);
        else if (types.some((t) => t === 'done' || t === 'error')) settle(null);
      });
      res.on('end', () => settle(null));
      res.on('error', () => {});
    });
    req.on('error', (e) => (e.code === 'ECONNRESET' ? undefined : reject(e)));
    req.end();
  });
}

test('a study waiting for a run slot says its place in the queue on its status line', async () => {
  const v = await version();
  const { page, errors } = await openStudies();
  // Both run slots are held (one each: a client's share is half of them): one by the page's own
  // client (the browser's 127.0.0.1), one by another. A lighter client's run would get a slot
  // within a quantum (the fair order), so the page's study waits for its own client's share.
  const slow = `study=sweep&speeds_rpm=300,400&dampings_ns_per_m=2300&v=${v}&duration_s=60&time_step_s=1e-5`;
  const holders = [await studyFrom(1, slow, 'plan'), await studyFrom(9, slow, 'plan')];
  try {
    // Both slots are taken once a third client's study is told it waits. A holder's cell takes
    // its slot just after its plan line, so the first probe can come before the second holder
    // has one and run instead: then it is dropped and asked again.
    const probe = `study=sweep&speeds_rpm=300&dampings_ns_per_m=2300&v=${v}&${SHORT}`;
    let queued = false;
    for (let attempt = 0; attempt < 20 && !queued; attempt++) {
      const p = await studyFrom(10, probe, 'queued');
      p.close();
      queued = p.got === 'queued';
      if (!queued) await new Promise((r) => setTimeout(r, 100));
    }
    assert.ok(queued, 'a third client was never queued behind the two holders');
    await runFromPageNoWait(page, 'sweep', { speeds_rpm: '300', dampings_ns_per_m: '2300', seeds: '' });
    await page.waitForFunction(() => /^Queued: position 1 for a run slot/.test(document.querySelector('[data-testid="study-status"]')?.textContent ?? ''), null, { polling: 20, timeout: 30_000 });
    assert.equal((await studies(page)).cells, 0, 'no cell while queued');
  } finally {
    for (const h of holders) h.close();
  }
  // The slots come free: the study runs to its end and says so.
  const st = await waitForStudy(page);
  assert.equal(st.cells, 1);
  assert.match(await page.getByTestId('study-status').textContent(), /^Done: 1 cells/);
  assert.deepEqual(errors, []);
  await page.close();
});

// Exports for slides: every plot panel saves PNG, SVG and CSV, the schematic PNG and SVG; the
// files open in a browser, every CSV starts with the run's spec and link, and every file name
// carries the run's settings.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { useServerAndBrowser, openPage, waitForRuns, currentSpecVersion } from './harness.mjs';

const lab = useServerAndBrowser();

/** Clicks a button and returns the download it starts: its suggested name and its bytes. */
async function download(page, locator) {
  const [d] = await Promise.all([page.waitForEvent('download'), locator.click()]);
  const path = await d.path();
  return { name: d.suggestedFilename(), bytes: readFileSync(path) };
}

/** Whether a browser page can open the image: its natural size once decoded. */
async function openImage(context, bytes, type) {
  const page = await context.newPage();
  const size = await page.evaluate(
    async ([b64, t]) => {
      const img = new Image();
      img.src = `data:${t};base64,${b64}`;
      await img.decode();
      return [img.naturalWidth, img.naturalHeight];
    },
    [bytes.toString('base64'), type],
  );
  await page.close();
  return size;
}

test('a spectrum panel saves a PNG and an SVG a browser opens, and a CSV headed by the spec and link', async () => {
  // Written in the server's version, so the names carry only the settings the test chose.
  const v = await currentSpecVersion(lab.url);
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${v}&damping_ns_per_m=3600&seed=7`);
  await waitForRuns(page, 1);
  const bar = page.getByTestId('export-spectrum-sprung_accel_mps2');
  await bar.scrollIntoViewIfNeeded();
  const png = await download(page, bar.locator('button[data-kind="png"]'));
  assert.equal(png.name, `hddas-spectrum-sprung_accel_mps2-v${v}_damping_ns_per_m-3600_seed-7.png`);
  assert.deepEqual([...png.bytes.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  const [pw, ph] = await openImage(lab.context, png.bytes, 'image/png');
  assert.ok(pw > 300 && ph > 200, `PNG ${pw}×${ph}`);

  const svg = await download(page, bar.locator('button[data-kind="svg"]'));
  assert.equal(svg.name, `hddas-spectrum-sprung_accel_mps2-v${v}_damping_ns_per_m-3600_seed-7.svg`);
  const text = svg.bytes.toString('utf8');
  assert.match(text, /^<svg xmlns="http:\/\/www.w3.org\/2000\/svg"/);
  assert.ok((text.match(/<polyline /g) ?? []).length >= 1, 'the curve is in it');
  assert.match(text, /Body acceleration/, 'with its title and legend');
  assert.match(text, /wheel hop|8\.35 Hz/, 'with the mode markers’ labels');
  const [sw, sh] = await openImage(lab.context, svg.bytes, 'image/svg+xml');
  assert.ok(sw > 300 && sh > 200, `SVG ${sw}×${sh}`);

  const csv = await download(page, bar.locator('button[data-kind="csv"]'));
  assert.equal(csv.name, `hddas-spectrum-sprung_accel_mps2-v${v}_damping_ns_per_m-3600_seed-7.csv`);
  const lines = csv.bytes.toString('utf8').split('\n');
  assert.match(lines[0], /^# HDD-AS Lab: /);
  assert.equal(lines[1], `# link: ${new URL(lab.url).origin}/?v=${v}&damping_ns_per_m=3600&seed=7`);
  assert.ok(lines[2].startsWith('# spec: '), lines[2]);
  const spec = JSON.parse(lines[2].slice('# spec: '.length));
  assert.deepEqual(spec, await page.evaluate(() => window.__hddas.lastSpec()), 'the full spec that ran');
  assert.match(lines[3], /^frequency \(Hz\)|^[^,]+,Body acceleration/);
  // The rows are the plotted data: as many as the plot has, numbers where it has numbers.
  const plotted = await page.evaluate(() => window.__hddas.plots().spectra[0].data[0].length);
  assert.equal(lines.slice(4).filter((l) => l !== '').length, plotted);
  assert.ok(lines.slice(4, 10).every((l) => /^[\d.e+-]+,[\d.e+-]*$/.test(l)), lines.slice(4, 10).join(' | '));
  // The run's own CSV (the server's time histories) is named by its settings too, and starts
  // with the run's spec and query.
  assert.equal(await page.getByTestId('csv-link').getAttribute('download'), `hddas-run-v${v}_damping_ns_per_m-3600_seed-7.csv`);
  const runCsv = await page.evaluate(async () => {
    const href = document.querySelector('[data-testid="csv-link"]')?.getAttribute('href') ?? '';
    return (await (await fetch(href)).text()).split('\n').slice(0, 4);
  });
  assert.match(runCsv[0], /^# HDD-AS Lab run/);
  assert.equal(runCsv[1], `# query: v=${v}&damping_ns_per_m=3600&seed=7`);
  assert.deepEqual(JSON.parse(runCsv[2].slice('# spec: '.length)), spec, 'the spec that ran');
  assert.match(runCsv[3], /^time_s,/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the schematic saves SVG and PNG with its styles; a transmissibility and a time panel save CSV', async () => {
  const v = await currentSpecVersion(lab.url);
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const bar = page.getByTestId('export-schematic');
  const svg = await download(page, bar.locator('button[data-kind="svg"]'));
  assert.equal(svg.name, `hddas-schematic-v${v}_defaults.svg`);
  const text = svg.bytes.toString('utf8');
  assert.match(text, /class="magnet mag-n"[^>]*fill="rgb\(192, 57, 43\)"/, 'the magnets keep their colour outside the page');
  const [w, h] = await openImage(lab.context, svg.bytes, 'image/svg+xml');
  assert.ok(w > 300 && h > 400, `SVG ${w}×${h}`);
  const png = await download(page, bar.locator('button[data-kind="png"]'));
  const [pw] = await openImage(lab.context, png.bytes, 'image/png');
  assert.ok(pw > 300, `PNG ${pw} px wide`);

  const frf = page.getByTestId('export-transmissibility-ump-eccentricity_m');
  await frf.scrollIntoViewIfNeeded();
  const csv = await download(page, frf.locator('button[data-kind="csv"]'));
  const lines = csv.bytes.toString('utf8').split('\n');
  assert.ok(lines[1].startsWith('# link: ') && lines[2].startsWith('# spec: {'), lines.slice(0, 3).join('\n'));
  assert.match(lines[3], /dB/, `the response's unit in its header: ${lines[3]}`);
  const time = page.getByTestId('export-time-sprung_accel');
  await time.scrollIntoViewIfNeeded();
  const tcsv = await download(page, time.locator('button[data-kind="csv"]'));
  assert.equal(tcsv.name, `hddas-time-sprung_accel-v${v}_defaults.csv`);
  assert.ok(tcsv.bytes.toString('utf8').startsWith('# HDD-AS Lab: '));
  assert.deepEqual(errors, []);
  await page.close();
});

test('the indices and modes tables save PNG and SVG a browser opens, and CSV headed by the spec with the numbers shown', async () => {
  const v = await currentSpecVersion(lab.url);
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const bar = page.getByTestId('export-indices');
  await bar.scrollIntoViewIfNeeded();
  const svg = await download(page, bar.locator('button[data-kind="svg"]'));
  assert.equal(svg.name, `hddas-indices-v${v}_defaults.svg`);
  const text = svg.bytes.toString('utf8');
  assert.match(text, /Evaluation indices/);
  // Every cell of the table as shown is in the picture.
  const shown = await page.evaluate(() =>
    [...document.querySelectorAll('#indices tr')].map((r) => [...r.children].map((c) => (c.textContent ?? '').replace(/\s+/g, ' ').trim())),
  );
  assert.ok(shown.length >= 7, `${shown.length} rows`);
  const escaped = (s) => s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;').replace(/"/g, '&quot;').replace(/'/g, '&apos;');
  for (const cell of shown.flat().filter((c) => c !== '')) assert.ok(text.includes(`>${escaped(cell)}</text>`), `the cell "${cell}"`);
  const [sw, sh] = await openImage(lab.context, svg.bytes, 'image/svg+xml');
  assert.ok(sw > 200 && sh > 100, `SVG ${sw}×${sh}`);
  const png = await download(page, bar.locator('button[data-kind="png"]'));
  assert.deepEqual([...png.bytes.subarray(0, 4)], [0x89, 0x50, 0x4e, 0x47]);
  const [pw] = await openImage(lab.context, png.bytes, 'image/png');
  assert.ok(pw > 200, `PNG ${pw} px wide`);
  const csv = await download(page, bar.locator('button[data-kind="csv"]'));
  const lines = csv.bytes.toString('utf8').split('\n');
  assert.equal(lines[0], '# HDD-AS Lab: Evaluation indices');
  assert.ok(lines[1].startsWith('# link: ') && lines[2].startsWith('# spec: {'), lines.slice(0, 3).join('\n'));
  assert.equal(lines.slice(3).filter((l) => l !== '').length, shown.length, 'a line per row of the table');
  const modes = await download(page, page.getByTestId('export-modes').locator('button[data-kind="csv"]'));
  assert.match(modes.bytes.toString('utf8'), /^# HDD-AS Lab: Modes of the linearised model\n# link: .*\n# spec: \{/);
  // The contact map, drawn anew with each map, exports the map shown: a row per speed and the header.
  await page.getByTestId('contact-map-grid').waitFor({ timeout: 60_000 });
  const mapRows = await page.locator('[data-testid="contact-map-grid"] tr').count();
  const map = await download(page, page.getByTestId('export-contact-map').locator('button[data-kind="csv"]'));
  const mapLines = map.bytes.toString('utf8').split('\n').filter((l) => l !== '');
  assert.match(mapLines[0], /^# HDD-AS Lab: Where the rotor touches the stator/);
  assert.equal(mapLines.length - 3, mapRows, mapLines.join('\n'));
  const mapSvg = await download(page, page.getByTestId('export-contact-map').locator('button[data-kind="svg"]'));
  const [mw] = await openImage(lab.context, mapSvg.bytes, 'image/svg+xml');
  assert.ok(mw > 200, `contact map SVG ${mw} px wide`);
  assert.deepEqual(errors, []);
  await page.close();
});

// The README's screenshot, taken by the browser suite so that it shows the page as it is: the
// dashboard at 1280 × 800 after its first complete run at the defaults, scrolled to the time
// histories (the controls stay in view beside them, the sidebar is sticky), written to
// docs/figures/dashboard.png. Before it writes the picture the test checks that it is worth
// showing: every plot on screen has drawn curves in its plotting area (pixels on the canvas,
// not only axes and grid), the indices table is filled, the contact map has come, and the page
// reported no error. The same build draws the same picture, so a test run leaves the checked-in
// file as it was: the schematic stands still (prefers-reduced-motion) and the run's wall time in
// the header, the one text that changes from run to run, is left out of the picture.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useServerAndBrowser, openPage, waitForRuns, readIndices, ROOT } from './harness.mjs';

const lab = useServerAndBrowser();

/** The picture the README shows. */
const FIGURE = join(ROOT, 'docs', 'figures', 'dashboard.png');
const VIEWPORT = { width: 1280, height: 800 };

/**
 * Every uPlot of the page that is on screen, with how many pixels of its plotting area (its
 * `bbox`, inside the axes) are drawn opaque: the curves. The grid is drawn at an alpha of a few
 * per cent and the axis labels lie outside the box, so a plot without data counts about none.
 */
function plotsOnScreen(page) {
  return page.evaluate(() => {
    const { time, spectra, transmissibility } = window.__hddas.plots();
    const out = [];
    for (const [kind, plots] of [['time', time], ['spectrum', spectra], ['transmissibility', transmissibility]]) {
      for (const u of plots) {
        const r = u.root.getBoundingClientRect();
        if (r.bottom <= 0 || r.top >= innerHeight || r.right <= 0 || r.left >= innerWidth || r.width === 0) continue;
        const { left, top, width, height } = u.bbox;
        const px = u.ctx.getImageData(Math.round(left), Math.round(top), Math.max(1, Math.round(width)), Math.max(1, Math.round(height))).data;
        let opaque = 0;
        for (let i = 3; i < px.length; i += 4) if (px[i] > 128) opaque += 1;
        const title = u.root.querySelector('.u-title')?.textContent ?? '';
        out.push({ kind, title, opaque, area: (px.length / 4) | 0 });
      }
    }
    return out;
  });
}

test('the README screenshot: the dashboard at 1280 × 800 with a complete run, its plots and indices', async () => {
  const { page, errors } = await openPage(lab.context, 'about:blank');
  await page.setViewportSize(VIEWPORT);
  await page.emulateMedia({ reducedMotion: 'reduce', colorScheme: 'light' });
  await page.goto(lab.url);
  await waitForRuns(page, 1);
  // The contact map beside the controls: fetched after the first run, then drawn.
  await page.waitForFunction(
    () => {
      const m = window.__hddas.contactMap();
      return m && !m.pending && m.fetches >= 1 && m.map;
    },
    null,
    { timeout: 120_000, polling: 100 },
  );
  await page.waitForFunction(() => !window.__hddas.busy, null, { timeout: 60_000, polling: 50 });
  // The time histories' card just under the sticky header.
  await page.evaluate(() => {
    const card = document.getElementById('time-panels')?.closest('section');
    const header = document.querySelector('header');
    if (!card) throw new Error('no time-panels card');
    const headerHeight = header ? header.getBoundingClientRect().height : 0;
    window.scrollTo(0, card.getBoundingClientRect().top + window.scrollY - headerHeight - 8);
  });
  // Two frames, so that whatever the last change scheduled has been painted.
  await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(() => resolve(null)))));

  // Every plot has the run's data …
  const described = await page.evaluate(() => window.__hddas.describePlots());
  assert.ok(described.some((p) => p.kind === 'time') && described.some((p) => p.kind === 'spectrum'), 'time and spectrum plots');
  for (const p of described) assert.ok(p.lengths[0] > 1 && p.finite.some((n) => n > 1), `${p.id} has data (${p.lengths}, finite ${p.finite})`);
  // … and those on screen have drawn it.
  const shown = await plotsOnScreen(page);
  assert.ok(shown.filter((p) => p.kind === 'time').length >= 4, `at least four time plots on screen at ${VIEWPORT.width} × ${VIEWPORT.height}: ${JSON.stringify(shown)}`);
  for (const p of shown) {
    assert.ok(p.opaque >= 150, `${p.kind} plot "${p.title}" has curves drawn in its plotting area (${p.opaque} of ${p.area} pixels)`);
  }
  // The indices table is filled with the run's numbers.
  const indices = await readIndices(page);
  assert.equal(Object.keys(indices).length, 6, `six indices: ${JSON.stringify(indices)}`);
  for (const [name, text] of Object.entries(indices)) {
    const v = Number(text);
    assert.ok(Number.isFinite(v) && v > 0, `${name} = ${text}`);
  }
  assert.deepEqual(errors, []);

  // Set through the CSSOM: the page's Content-Security-Policy refuses an injected stylesheet.
  await page.evaluate(() => {
    const wallTime = document.getElementById('progress-text');
    if (wallTime) wallTime.style.visibility = 'hidden';
  });
  const png = await page.screenshot({ path: FIGURE, animations: 'disabled', caret: 'hide' });
  assert.deepEqual([...png.subarray(1, 4)].map((c) => String.fromCharCode(c)).join(''), 'PNG');
  assert.equal(png.readUInt32BE(16), VIEWPORT.width, 'the picture is as wide as the viewport');
  assert.equal(png.readUInt32BE(20), VIEWPORT.height, 'and as high');
  await page.close();
});

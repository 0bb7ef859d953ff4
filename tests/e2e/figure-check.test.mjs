// The figure check: every study figure the page makes, exported as the user exports it (the
// SVG and PNG buttons of the Studies view), is laid out in a real Chromium and measured: no two
// text boxes overlap, every text box lies inside the SVG, every axis's and colour bar's ticks
// are round (1-2-5 × 10^k, ticks.js's rule), the PNG is the SVG at twice its size, and the
// caption names the study, its grid, road class and seeds, the model, the run-spec version
// and the link. A Campbell SVG holds its cells as one image and stays under 1 MB. The check
// itself is shown to fail on a figure with a label moved over another, a label outside the
// canvas and ticks at 50, 161, 272 rpm. Every Run-view panel's SVG export is checked the same
// way: no text over another or outside, its ticks (the uPlot axes' splits and texts that
// plot-export.js writes) round, each tick text reading as its value.
//
// With HDDAS_UPDATE_FIGURES=1 the PNGs of four of them are also written to
// docs/figures/page-<study>.png (the reference images web/README.md shows).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { useServerAndBrowser, openPage, waitForRuns, ROOT } from './harness.mjs';
import { ticksAreRound } from '../../web/js/studies/ticks.js';

const lab = useServerAndBrowser();
const SHORT = 'duration_s=2&transient_s=0.5';

const STUDIES = {
  sweep: 'study=sweep&speeds_rpm=100,400,700&dampings_ns_per_m=1200,3600&seeds=1,2',
  compare: 'study=compare&seeds=1,2',
  transmissibility: 'study=transmissibility&input=road&dampings_ns_per_m=1200,3600&segment_s=0.5',
  bench: 'study=bench&base=spec&segment_s=0.5',
  campbell: 'study=campbell&from_rpm=50&to_rpm=1000&speed_count=6&seeds=1&figure_max_hz=200',
};

/** The studies whose PNG is kept as a reference image. */
const REFERENCE = ['sweep', 'compare', 'transmissibility', 'campbell'];

async function version() {
  return (await (await fetch(new URL('api/schema', lab.url))).json())['x-version'];
}

/** Clicks a download button (its test id or a locator); the file's bytes. */
async function download(page, button) {
  const target = typeof button === 'string' ? page.getByTestId(button) : button;
  const [d] = await Promise.all([page.waitForEvent('download'), target.click()]);
  return readFileSync(await d.path());
}

/** Width and height of a PNG from its IHDR chunk. */
function pngSize(buf) {
  assert.equal(buf.toString('latin1', 1, 4), 'PNG');
  return { width: buf.readUInt32BE(16), height: buf.readUInt32BE(20) };
}

/**
 * Lays out an SVG document in a blank page and measures it: every text's box (after
 * transforms), the SVG's box, and the ticks by part and axis.
 * @returns {Promise<string[]>} the faults found, in words
 */
async function figureFaults(page, svg) {
  await page.setContent(`<!doctype html><html><body style="margin:0">${svg}</body></html>`);
  const m = await page.evaluate(() => {
    const root = document.querySelector('svg');
    const r = root.getBoundingClientRect();
    const texts = [...root.querySelectorAll('text')]
      .filter((t) => t.getAttribute('display') !== 'none' && (t.textContent ?? '').trim() !== '')
      .map((t) => {
        const b = t.getBoundingClientRect();
        // A tick's axis and value on its text (study figures) or on its group (Run-view panels).
        const tk = t.closest('[data-axis]');
        return { text: t.textContent, x0: b.left, y0: b.top, x1: b.right, y1: b.bottom, part: t.closest('[data-part]')?.getAttribute('data-part') ?? '', axis: tk?.getAttribute('data-axis'), tick: tk?.getAttribute('data-tick'), log: tk?.getAttribute('data-log') === '1' };
      });
    return { box: { x0: r.left, y0: r.top, x1: r.right, y1: r.bottom }, texts };
  });
  const faults = [];
  const tol = 0.5;
  for (const t of m.texts) {
    if (t.x0 < m.box.x0 - tol || t.y0 < m.box.y0 - tol || t.x1 > m.box.x1 + tol || t.y1 > m.box.y1 + tol) faults.push(`"${t.text}" outside the figure: ${JSON.stringify(t)}`);
  }
  for (let i = 0; i < m.texts.length; i++) {
    for (let j = i + 1; j < m.texts.length; j++) {
      const a = m.texts[i];
      const b = m.texts[j];
      const w = Math.min(a.x1, b.x1) - Math.max(a.x0, b.x0);
      const h = Math.min(a.y1, b.y1) - Math.max(a.y0, b.y0);
      if (w > tol && h > tol) faults.push(`"${a.text}" and "${b.text}" overlap by ${w.toFixed(1)} × ${h.toFixed(1)} px`);
    }
  }
  /** @type {Map<string, {values: number[], log: boolean}>} */
  const axes = new Map();
  for (const t of m.texts) {
    if (!t.axis) continue;
    const key = `${t.part}/${t.axis}`;
    if (!axes.has(key)) axes.set(key, { values: [], texts: [], log: t.log });
    axes.get(key).values.push(Number(t.tick));
    axes.get(key).texts.push(t.text);
  }
  /** @param {string} s decimals written */
  const decimals = (s) => (/\.(\d+)/.exec(s)?.[1].length ?? 0);
  for (const [key, a] of axes) {
    const values = [...a.values].sort((x, y) => x - y);
    if (!ticksAreRound(values, a.log)) faults.push(`ticks of ${key} not round: ${values.join(', ')}`);
    // No spurious decimals: a log tick as short as its value ("5", "0.5"), a linear axis's
    // ticks with the decimals of its step ("0.2, 0.4": one; "200": none).
    const step = values.length > 1 ? values[1] - values[0] : values[0];
    a.texts.forEach((text, i) => {
      const v = a.values[i];
      // A log tick written as a power of ten ("10⁻⁶", "2×10⁻⁵", the Run view's panels): its
      // mantissa as short as its value.
      const power = a.log ? /^(?:([\d.]+)×)?10[⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+$/.exec(text) : null;
      const shown = power ? (power[1] ?? '1') : text;
      const want = power ? decimals(String(Number(shown))) : a.log ? decimals(String(v)) : decimals(String(Number(step.toPrecision(6))));
      if (decimals(shown) !== want || /e/i.test(text)) faults.push(`tick "${text}" of ${key} has spurious or missing decimals`);
    });
  }
  if (axes.size === 0) faults.push('no ticks found');
  return faults;
}

/** Superscript digits and the minus signs of the page's tick texts ("2×10⁻⁵", "−0.5"). */
const SUPER = { '⁻': '-', '⁰': '0', '¹': '1', '²': '2', '³': '3', '⁴': '4', '⁵': '5', '⁶': '6', '⁷': '7', '⁸': '8', '⁹': '9' };

/**
 * The number a tick text writes: plain ("0.25", "−3"), "10⁻⁵" or "2×10³".
 * @param {string} text
 */
function readTick(text) {
  const s = text.trim().replace(/\u2212/g, '-');
  const m = /^(?:([-\d.]+)×)?10([⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)$/.exec(s);
  if (m) return Number(m[1] ?? 1) * 10 ** Number([...m[2]].map((c) => SUPER[c]).join(''));
  return s === '' ? NaN : Number(s);
}

/**
 * The faults of a panel SVG's tick texts: fewer than two ticks on x or on y, or a text that
 * does not read as the value it is written for (so a round data-tick cannot hide an unround
 * text).
 * @param {string} svg
 * @returns {string[]}
 */
function tickTextFaults(svg) {
  const ticks = [...svg.matchAll(/data-axis="(\w+)" data-tick="([^"]+)"(?: data-log="1")?>(?:<text [^>]*>)?([^<]*)</g)];
  const faults = [];
  for (const axis of ['x', 'y']) if (ticks.filter((t) => t[1] === axis).length < 2) faults.push(`fewer than two ticks on ${axis}`);
  for (const [, axis, tick, text] of ticks) {
    const read = readTick(text);
    if (!(Math.abs(read - Number(tick)) <= Math.abs(Number(tick)) * 1e-9)) faults.push(`${axis} tick "${text}" is not its value ${tick}`);
  }
  return faults;
}

/** Runs a study from its link; its SVG and PNG as exported. */
async function exportStudy(name) {
  const { page, errors } = await openPage(lab.context, `${lab.url}?view=studies&${STUDIES[name]}&v=${await version()}&${SHORT}`);
  await page.waitForFunction(() => {
    const s = window.__hddas?.studies();
    return s && s.log.length > 0 && s.log[s.log.length - 1].status === 'done';
  }, null, { timeout: 120_000, polling: 50 });
  const svg = (await download(page, 'study-svg')).toString('utf8');
  const png = await download(page, 'study-png');
  const link = await page.getByTestId('study-share-url').inputValue();
  assert.deepEqual(errors, []);
  await page.close();
  return { svg, png, link };
}

for (const name of Object.keys(STUDIES)) {
  test(`figure check: the ${name} figure's SVG and PNG`, async () => {
    const { svg, png, link } = await exportStudy(name);
    const page = await lab.context.newPage();
    const faults = await figureFaults(page, svg);
    assert.deepEqual(faults, [], `${name}: ${faults.length} faults`);
    // The PNG is the SVG at twice its size.
    const w = Number(/<svg[^>]* width="(\d+)"/.exec(svg)?.[1]);
    const h = Number(/<svg[^>]* height="(\d+)"/.exec(svg)?.[1]);
    assert.deepEqual(pngSize(png), { width: 2 * w, height: 2 * h });
    // The caption: study, grid, road class and seeds, model, version, link.
    const text = svg.replace(/<[^>]+>/g, ' ').replace(/&amp;/g, '&').replace(/&quot;/g, '"').replace(/&apos;/g, "'").replace(/\s+/g, ' ');
    assert.match(text, new RegExp(`study "${name}", run-spec version ${await version()}`));
    assert.match(text, /Grid: \S/);
    assert.match(text, /model hdd-as; road class B \(filtered-noise\), seeds? \d/);
    // The link may be broken over lines: compare without the breaks.
    assert.ok(text.replace(/ /g, '').includes(`Link:${link}`), `the link in the caption: ${link}`);
    if (name === 'campbell') {
      assert.ok(svg.length < 1_000_000, `Campbell SVG ${svg.length} bytes`);
      assert.equal((svg.match(/<image /g) ?? []).length, 4, 'each map as one image');
      assert.ok((svg.match(/<rect /g) ?? []).length < 100, 'no rectangle per cell');
      for (const order of ['1×', 'p× (4)', '6p× (24) = slot order (24×)', 'body mode', 'wheel hop mode', 'rotor–stator mode']) {
        assert.equal((svg.match(new RegExp(`>${order.replace(/[()×]/g, (c) => `\\${c}`)}<`, 'g')) ?? []).length, 4, `"${order}" named on every map`);
      }
      assert.ok(!/found no free place/.test(svg));
      assert.ok((svg.match(/data-axis="x"/g) ?? []).length >= 8, 'round speed ticks on every map (not the speeds of the cells)');
      assert.ok((svg.match(/data-axis="c"/g) ?? []).length >= 8, 'colour bars with ticks');
    }
    if (name === 'compare') {
      for (const label of ['Suspension deflection', 'Tyre dynamic load RMS', 'Load torque std. dev.']) assert.ok(text.includes(label), `the full name "${label}"`);
      assert.match(svg, /data-axis="y" data-tick="0"/, 'the y axis from 0');
    }
    if (name === 'sweep') assert.match(text, /Suspension deflection RMS \(mm\)/, 'lengths in mm, as the Run view');
    if (process.env.HDDAS_UPDATE_FIGURES === '1' && REFERENCE.includes(name)) {
      mkdirSync(join(ROOT, 'docs', 'figures'), { recursive: true });
      writeFileSync(join(ROOT, 'docs', 'figures', `page-${name}.png`), png);
    }
    await page.close();
  });
}

test('figure check: the check finds a label over another, a label outside, ticks that are not round', async () => {
  const { svg } = await exportStudy('bench');
  const page = await lab.context.newPage();
  assert.deepEqual(await figureFaults(page, svg), []);
  // A label put over the first y tick, beside it in the same group.
  const tick = /<text x="([\d.]+)" y="([\d.]+)" text-anchor="end" fill="#1d2330" data-axis="y"[^>]*>[^<]*<\/text>/.exec(svg);
  assert.ok(tick, 'a y tick');
  const over = await figureFaults(page, svg.replace(tick[0], `${tick[0]}<text x="${tick[1]}" y="${tick[2]}" text-anchor="end">overlapping label</text>`));
  assert.ok(over.some((f) => /"overlapping label" overlap/.test(f)), `the overlap found: ${over}`);
  const outside = await figureFaults(page, svg.replace('</svg>', '<text x="-30" y="5">outside</text></svg>'));
  assert.ok(outside.some((f) => /"outside" outside the figure/.test(f)), `the label outside found: ${outside}`);
  const ticks = await figureFaults(page, svg.replace('</svg>', ['50', '161', '272', '383'].map((v, i) => `<text x="${100 + 60 * i}" y="40" data-axis="x" data-tick="${v}">${v}</text>`).join('') + '</svg>'));
  assert.ok(ticks.some((f) => /ticks of \/x not round: 50, 161, 272, 383/.test(f)), `the ticks found: ${ticks}`);
  const zeros = await figureFaults(page, svg.replace('</svg>', ['100', '200', '300'].map((v, i) => `<text x="${100 + 60 * i}" y="40" data-axis="x" data-tick="${v}">${v}.0</text>`).join('') + '</svg>'));
  assert.ok(zeros.some((f) => /tick "200.0" of \/x has spurious/.test(f)), `the decimals found: ${zeros}`);
  await page.close();
});

test('figure check: every Run-view panel’s SVG has no text over another, none outside, and round ticks', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${await version()}&${SHORT}`);
  await waitForRuns(page, 1);
  const bars = page.locator('.export-bar:not(.schematic-export):not(.table-export) button[data-kind="svg"]');
  const n = await bars.count();
  assert.ok(n >= 6, `${n} panels`);
  // Every SVG downloaded first, then checked in a second page, so the page with the panels
  // stays in front while it is clicked (the harness also turns background throttling off).
  const svgs = [];
  for (let i = 0; i < n; i++) {
    const bar = bars.nth(i);
    await bar.scrollIntoViewIfNeeded();
    const svg = (await download(page, bar)).toString('utf8');
    const id = await bar.evaluate((b) => b.closest('.export-bar')?.getAttribute('data-testid') ?? '');
    svgs.push({ id, svg });
  }
  const check = await lab.context.newPage();
  const all = [];
  for (const { id, svg } of svgs) {
    // The tick labels uPlot drew, each with its axis and value (plot-export.js): the same
    // check as the study figures', round 1-2-5 ticks with no spurious decimals included.
    const faults = await figureFaults(check, svg);
    all.push(...faults.map((f) => `${id}: ${f}`), ...tickTextFaults(svg).map((f) => `${id}: ${f}`));
  }
  const first = svgs[0].svg;
  assert.deepEqual(all, []);
  // The check fails on a panel whose tick texts are not its values, or whose ticks are 2.5 apart.
  const tick = /<g data-axis="x" data-tick="([^"]+)"[^>]*><text [^>]*>([^<]*)<\/text><\/g>/.exec(first);
  assert.ok(tick, 'an x tick');
  const wrong = tickTextFaults(first.replace(tick[0], tick[0].replace(`>${tick[2]}<`, '>1234<')));
  assert.ok(wrong.some((f) => f.includes('tick "1234" is not its value')), `the wrong text found: ${wrong}`);
  const ticks25 = await figureFaults(check, first.replace(/data-axis="x"/g, 'data-axis="old"').replace('</svg>', ['0', '0.25', '0.5', '0.75'].map((v, k) => `<text x="${100 + 60 * k}" y="40" data-axis="x" data-tick="${v}">${v}</text>`).join('') + '</svg>'));
  assert.ok(ticks25.some((f) => /ticks of \/x not round: 0, 0.25, 0.5, 0.75/.test(f)), `the 2.5 step found: ${ticks25}`);
  assert.deepEqual(errors, []);
  await check.close();
  await page.close();
});

// The teaching layer of the Run view: modes shown moving in the schematic (picked in the modes
// table or on a spectrum's mode marker), the UMP arrow, the magnified air gap and the key.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { useServerAndBrowser, openPage, waitForRuns, ROOT } from './harness.mjs';

const lab = useServerAndBrowser();
const SHOTS = join(ROOT, 'target', 'e2e-artifacts', 'teaching');
mkdirSync(SHOTS, { recursive: true });

/**
 * Samples the schematic over animation frames until `n` different drawings of the stator were
 * seen: the drawn y of stator, rotor and body (px, from their transforms and attributes) and
 * the UMP arrow's length, per frame.
 * @param {import('playwright-core').Page} page
 * @param {number} n
 */
async function sampleSchematic(page, n) {
  const handle = await page.waitForFunction(
    (count) => {
      const w = /** @type {any} */ (window);
      const y = (/** @type {string} */ sel) => {
        const t = document.querySelector(sel)?.getAttribute('transform') ?? '';
        const m = /translate\(\S+ (\S+)\)/.exec(t);
        return m ? Number(m[1]) : NaN;
      };
      const arrow = document.querySelector('#sch-ump-arrow');
      const s = {
        stator: y('#sch-stator'),
        rotor: y('#sch-rotor'),
        body: Number(document.querySelector('#sch-body')?.getAttribute('y')),
        arrow: Math.abs(Number(arrow?.getAttribute('y2')) - Number(arrow?.getAttribute('y1'))),
      };
      w.__samples = w.__samples ?? [];
      const last = w.__samples[w.__samples.length - 1];
      if (!last || last.stator !== s.stator || last.body !== s.body) w.__samples.push(s);
      if (w.__samples.length < count) return null;
      const out = w.__samples;
      w.__samples = [];
      return out;
    },
    n,
    { polling: 'raf', timeout: 30_000 },
  );
  return /** @type {{stator: number, rotor: number, body: number, arrow: number}[]} */ (await handle.jsonValue());
}

/** Correlation of two series (−1 … 1). */
function correlation(a, b) {
  const mean = (v) => v.reduce((s, x) => s + x, 0) / v.length;
  const [ma, mb] = [mean(a), mean(b)];
  let sab = 0;
  let saa = 0;
  let sbb = 0;
  for (let i = 0; i < a.length; i++) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) ** 2;
    sbb += (b[i] - mb) ** 2;
  }
  return sab / Math.sqrt(saa * sbb);
}

test('a mode picked in the modes table moves in the schematic, slowed and exaggerated, and stops', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const rows = page.locator('#modes tbody tr[data-mode]');
  assert.equal(await rows.count(), 3);
  await page.locator('#modes tbody tr', { hasText: 'rotor–stator' }).click();
  await page.waitForFunction(() => window.__hddas.modeShown === 'rotor–stator');
  // The slow-motion setting at its fastest: a cycle in 0.3 s, so the frames sampled span it.
  await page.getByTestId('anim-speed').selectOption('1');
  const box = page.getByTestId('mode-anim');
  assert.equal(await box.isVisible(), true);
  const text = await page.getByTestId('mode-anim-text').innerText();
  assert.match(text, /rotor–stator.*f_n = 39\.9\d Hz/, text);
  assert.match(text, /slower than real time/);
  assert.match(text, /exaggerated/);
  assert.match(text, /k_ump = 5\.6\d×10⁵ N\/m/, text);
  assert.match(await page.getByTestId('schematic-mode-badge').textContent(), /mode: rotor–stator/);
  // Stator and rotor move against each other on the bearing: opposite drawn motions. The
  // pull follows e, so the arrow's length changes over the cycle.
  const s = await sampleSchematic(page, 40);
  const stator = s.map((x) => x.stator);
  const rotor = s.map((x) => x.rotor);
  assert.ok(Math.max(...stator) - Math.min(...stator) > 2, `stator moves: ${stator}`);
  assert.ok(correlation(stator, rotor) < -0.9, `stator against rotor: ${correlation(stator, rotor)}`);
  const arrows = s.map((x) => x.arrow);
  assert.ok(Math.max(...arrows) - Math.min(...arrows) > 3, `the UMP arrow follows e: ${arrows}`);
  await page.screenshot({ path: join(SHOTS, 'mode-rotor-stator.png'), fullPage: false });

  // The wheel-hop mode moves stator and rotor together.
  // By keyboard: the rows take the focus and Enter.
  await page.locator('#modes tbody tr', { hasText: 'wheel hop' }).press('Enter');
  await page.waitForFunction(() => window.__hddas.modeShown === 'wheel hop');
  const hop = await sampleSchematic(page, 40);
  assert.ok(correlation(hop.map((x) => x.stator), hop.map((x) => x.rotor)) > 0.9, 'wheel hop: stator with rotor');

  // Stopped: the schematic plays the run again (its clock moves), the status box goes.
  await page.getByTestId('mode-stop').click();
  await page.waitForFunction(() => window.__hddas.modeShown === null);
  assert.equal(await box.isHidden(), true);
  assert.equal(await page.getByTestId('schematic-mode-badge').textContent(), '');
  const t0 = await page.getByTestId('anim-time').innerText();
  await page.waitForFunction((t) => document.querySelector('[data-testid="anim-time"]').textContent !== t, t0);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a click on a mode marker in a spectrum shows that mode; the key names every symbol', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  // The dashed line of the body mode in the first spectrum.
  await page.getByTestId('anim-speed').selectOption('1');
  await page.evaluate(() => window.__hddas.plots().spectra[0].root.scrollIntoView({ block: 'center' }));
  const at = await page.evaluate(() => {
    const u = window.__hddas.plots().spectra[0];
    const f = window.__hddas.lastResult().modes.find((m) => m.name === 'body').natural_frequency_hz;
    const r = u.over.getBoundingClientRect();
    return { x: r.left + u.valToPos(f, 'x'), y: r.top + r.height / 2 };
  });
  await page.mouse.click(at.x, at.y);
  await page.waitForFunction(() => window.__hddas.modeShown === 'body');
  const s = await sampleSchematic(page, 40);
  const body = s.map((x) => x.body);
  assert.ok(Math.max(...body) - Math.min(...body) > 10, `the body moves most in the body mode: ${body}`);
  // The key explains every symbol drawn; the labels are readable (≥ 13 px on screen).
  await page.locator('#schematic-key-section > summary').click();
  assert.equal(await page.locator('.schematic-key').isVisible(), true);
  const key = await page.locator('.schematic-key dt').allInnerTexts();
  for (const sym of ['m_s, z_s', 'k_b', 'N', 'S', 'e/g', 'F_ump', 'e', 'g', 'q', 'k_t']) assert.ok(key.includes(sym), `key has ${sym}: ${key}`);
  const px = await page.evaluate(() => {
    const t = document.querySelector('#lab-bearing');
    return t ? t.getBoundingClientRect().height : 0;
  });
  assert.ok(px >= 13, `label height ${px} px`);
  // The gauge reads e/g of the mode's instant; the inset names both gaps.
  assert.match(await page.locator("#sch-gauge-text").textContent(), /^e\/g = −?-?\d+\.\d %$/);
  assert.match(await page.locator('#sch-inset-text').textContent(), /^g − e \d\.\d\d mmg \+ e \d\.\d\d mm$/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('every panel and the controls have a note, collapsed; the UMP note has the run’s k_ump, k_b and modes', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=2&vehicle.bearing_stiffness_n_per_m=2000000`);
  await waitForRuns(page, 1);
  const ids = ['controls', 'models', 'schematic', 'indices', 'ump', 'time', 'spectra', 'transmissibility', 'contact-map', 'compare'];
  for (const id of ids) {
    const note = page.getByTestId(`note-${id}`);
    assert.equal(await note.count(), 1, id);
    assert.equal(await note.getAttribute('open'), null, `${id} is collapsed`);
  }
  // Opened, the UMP note reads the run: this bearing, the motor's k_ump, the modes as sent.
  const ump = page.getByTestId('note-ump');
  await ump.locator('summary').click();
  const text = await ump.innerText();
  const run = await page.evaluate(() => {
    const h = window.__hddas;
    return { modes: h.lastResult().modes };
  });
  const rs = run.modes.find((m) => m.name === 'rotor–stator').natural_frequency_hz;
  assert.match(text, /beside k_b = 2×10⁶ N\/m/, text);
  assert.match(text, /k_ump = 5\.6\d×10⁵ N\/m/);
  assert.ok(text.includes(`to ${rs.toPrecision(3)} Hz`), `the sent rotor–stator mode ${rs} in ${text}`);
  // The transmissibility note names the reading shown.
  const t = page.getByTestId('note-transmissibility');
  await t.locator('summary').click();
  assert.match(await t.innerText(), /not the phase, and not an estimate from this run’s random response/);
  // The controls' note has a line for every control of the sidebar.
  const c = page.getByTestId('note-controls');
  await c.locator('summary').click();
  const labels = await page.$$eval('#controls .control label, #controls label.control', (ls) => ls.map((l) => (l.firstChild?.textContent ?? '').trim()));
  const lines = await c.locator('.note-body p').allInnerTexts();
  for (const l of labels.filter(Boolean)) assert.ok(lines.some((x) => x.startsWith(l)), `a line for “${l}”: ${lines.join(' | ')}`);
  assert.deepEqual(errors, []);
  await page.close();
});

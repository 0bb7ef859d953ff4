// The dashboard against the real server: the page is built from the server's hello (controls,
// panels, index rows), every plot gets data, the damping slider moves the suspension-deflection
// RMS the way a damper does, and run A can be pinned against B.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useServerAndBrowser, openPage, openPinnedComparison, waitForRuns, waitForSpec, readIndices, readHello, ensureArtifacts } from './harness.mjs';

const lab = useServerAndBrowser();

/**
 * Moves a range input through intermediate values as a drag does, then releases it. The
 * pause between two input events is the pace of a hand on a mouse (it makes the drag span
 * several throttle intervals); nothing waits on it.
 */
async function dragSlider(page, testid, from, to, steps) {
  const slider = page.getByTestId(testid);
  for (let i = 0; i <= steps; i++) {
    const v = from + ((to - from) * i) / steps;
    await slider.evaluate((el, value) => {
      el.value = String(value);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }, v);
    await page.waitForTimeout(40);
  }
  await slider.evaluate((el) => el.dispatchEvent(new Event('change', { bubbles: true })));
}


test('the page builds its controls, panels and index rows from the hello message', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  // The hello as a socket of its own gets it, not the page's copy.
  const hello = await readHello(page);
  assert.ok(hello.panels.time.length > 0 && hello.panels.spectra.length > 0 && hello.indices.length > 0, 'hello has panels and indices');
  const titles = (id) => page.$$eval(`#${id} .u-title`, (els) => els.map((e) => e.textContent));
  assert.deepEqual(await titles('time-panels'), hello.panels.time.map((p) => p.title));
  assert.deepEqual(await titles('spectrum-panels'), hello.panels.spectra.map((p) => `${p.title} — amplitude spectrum`));
  // One group per transmissibility input, one plot per output in it, titled with the output's label.
  const { inputs, outputs } = hello.panels.transmissibility;
  const signalLabel = (name) => hello.signals.find((s) => s.name === name)?.label ?? name;
  assert.deepEqual(
    await page.$$eval('#transmissibility-panels .group-title', (els) => els.map((e) => e.textContent)),
    inputs.map((p) => `${p.title} — linearised model`),
  );
  assert.deepEqual(await titles('transmissibility-panels'), inputs.flatMap(() => outputs.map((o) => signalLabel(o.signal))));
  // Each time panel draws the signals the server groups into it, under their labels and units.
  const plots = await page.evaluate(() => window.__hddas.describePlots());
  const currents = hello.panels.time.find((p) => p.signals.length > 1);
  if (currents) {
    const shown = plots.find((p) => p.kind === 'time' && p.id === currents.id);
    const unit = (name) => hello.signals.find((s) => s.name === name)?.unit;
    assert.deepEqual(shown.series.slice(1), currents.signals.map((n) => `${signalLabel(n)} (${unit(n)})`), `${currents.id} legend`);
  }
  const responses = plots.filter((p) => p.kind === 'transmissibility').map((p) => p.series[1].replace(/ \(.*\)$/, ''));
  assert.deepEqual(responses, inputs.flatMap(() => outputs.map((o) => signalLabel(o.signal))));
  // One row per index, in the server's order, with its label.
  const rows = await page.$$eval('#indices tbody tr', (trs) => trs.map((tr) => [tr.dataset.index, tr.querySelector('td').textContent]));
  assert.deepEqual(rows, hello.indices.map((ix) => [ix.name, ix.label]));
  // A slider for every field whose control is "slider", a selector for every "select", with
  // the field's label and its options or suggestions; no control for any other field.
  const fields = hello.schema.fields;
  const sliders = fields.filter((f) => f.control === 'slider');
  const selects = fields.filter((f) => f.control === 'select');
  assert.ok(sliders.length > 0 && selects.length > 0, 'hello names sliders and selects');
  const shownSliders = await page.$$eval('#controls input[type=range]', (els) => els.map((e) => e.dataset.testid.slice('slider-'.length)));
  assert.deepEqual(shownSliders.sort(), sliders.map((f) => f.name).sort());
  const shownSelects = await page.$$eval('#controls select', (els) => els.map((e) => e.dataset.testid.slice('sel-'.length)));
  assert.deepEqual(shownSelects.sort(), selects.map((f) => f.name).sort());
  for (const f of sliders) {
    assert.equal(await page.locator(`label[for="num-${f.name}"]`).innerText(), f.label, `${f.name} label`);
    const range = page.getByTestId(`slider-${f.name}`);
    assert.equal(Number(await range.getAttribute('min')), f.min, `${f.name} min`);
    assert.equal(Number(await range.getAttribute('max')), f.max, `${f.name} max`);
  }
  for (const f of selects) {
    const label = await page.locator(`label[for="sel-${f.name}"]`).evaluate((el) => el.firstChild.textContent);
    assert.equal(label, f.label, `${f.name} label`);
    const values = await page.getByTestId(`sel-${f.name}`).evaluate((el) => [...el.options].map((o) => o.value));
    if (f.type === 'choice') assert.deepEqual(values, f.options, `${f.name} options`);
    else {
      const inRange = (f.suggestions ?? []).filter((v) => v >= f.min && v <= f.max).map(String);
      assert.ok(inRange.every((v) => values.includes(v)) || f.name === 'duration_s', `${f.name}: ${values} holds ${inRange}`);
      assert.ok(values.every((v) => inRange.includes(v) || Number(v) === f.default), `${f.name}: ${values} only suggestions and the value`);
    }
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test('the page loads, every plot has data and the indices table is filled', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const hello = await readHello(page);
  const plots = await page.evaluate(() => window.__hddas.describePlots());
  const total = await page.evaluate(() => window.__hddas.lastResult() && window.__hddas.plots().time[0].data[0].length);
  const time = plots.filter((p) => p.kind === 'time');
  const spectra = plots.filter((p) => p.kind === 'spectrum');
  assert.deepEqual(time.map((p) => p.id), hello.panels.time.map((p) => p.id), 'the time panels of the hello');
  assert.deepEqual(spectra.map((p) => p.id), hello.panels.spectra.map((p) => p.id), 'the spectrum panels of the hello');
  for (const p of time) {
    assert.ok(p.lengths[0] > 1000, `${p.id}: x has ${p.lengths[0]} samples`);
    assert.ok(p.lengths.every((n) => n === total), `${p.id}: all series as long as the run`);
    assert.ok(p.finite.every((n) => n === total), `${p.id}: every sample finite (${p.finite})`);
  }
  for (const p of spectra) {
    assert.ok(p.lengths[0] > 10, `${p.id}: spectrum has ${p.lengths[0]} bins`);
    assert.ok(p.finite[0] > p.lengths[0] / 2, `${p.id}: most amplitudes plotted (${p.finite[0]})`);
  }
  // Road and UMP transmissibility of the linearised model: 200 frequencies, one plot per input
  // and output, all finite for the HDD-AS model (its eccentricity responds to both inputs).
  const trans = plots.filter((p) => p.kind === 'transmissibility');
  const { inputs, outputs } = hello.panels.transmissibility;
  assert.deepEqual(trans.map((p) => p.id), inputs.flatMap((i) => outputs.map((o) => `transmissibility-${i.id}-${o.signal}`)));
  for (const p of trans) {
    assert.deepEqual(p.lengths, [200, 200], `${p.id}: lengths ${p.lengths}`);
    assert.deepEqual(p.finite, [200], `${p.id}: finite ${p.finite}`);
  }
  // The total matches the run's duration at its output rate.
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  assert.ok(Math.abs(total - spec.duration_s * spec.output_rate_hz) <= 1, `${total} samples for ${spec.duration_s} s`);

  const indices = await readIndices(page);
  assert.deepEqual(Object.keys(indices), hello.indices.map((ix) => ix.name));
  assert.equal(Object.keys(indices).length, 6);
  for (const [name, text] of Object.entries(indices)) {
    const v = Number(text);
    assert.ok(Number.isFinite(v) && v > 0, `${name} = ${text}`);
  }
  // The shown text and the exact value agree (display is in mm for lengths).
  const shown = await page.getByTestId('index-suspension_deflection_rms_m').innerText();
  const exact = Number(indices.suspension_deflection_rms_m) * 1e3;
  assert.ok(Math.abs(Number(shown) - exact) <= 5e-4 * exact, `shown ${shown} mm vs ${exact} mm`);

  // Natural-frequency markers come from the run's modes: three for the HDD-AS model.
  const modes = await page.$$eval('#modes tbody tr', (trs) => trs.map((tr) => tr.dataset.mode));
  assert.deepEqual(modes.length, 3, `modes ${modes}`);
  assert.ok(await page.getByTestId('anim-scale').innerText().then((t) => /×/.test(t)), 'schematic states its scale');

  // The schematic plays the run: wait until its clock has moved before the screenshot.
  await page.waitForFunction(() => /^t = (?!0\.00 )/.test(document.querySelector('[data-testid="anim-time"]').textContent));
  await page.screenshot({ path: join(ensureArtifacts(), 'dashboard.png'), fullPage: true });
  assert.deepEqual(errors, []);
  await page.close();
});

test('moving the damping slider from 1200 to 3600 N·s/m lowers the suspension-deflection RMS', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=1&damping_ns_per_m=1200`);
  await waitForSpec(page, 'spec.damping_ns_per_m === 1200');
  const soft = Number((await readIndices(page)).suspension_deflection_rms_m);
  const sentBefore = await page.evaluate(() => window.__hddas.runLog.size);

  await dragSlider(page, 'slider-damping_ns_per_m', 1200, 3600, 12);
  await waitForSpec(page, 'spec.damping_ns_per_m === 3600');
  const stiff = Number((await readIndices(page)).suspension_deflection_rms_m);
  assert.ok(stiff < soft, `deflection RMS ${stiff} m at 3600 N·s/m should be below ${soft} m at 1200 N·s/m`);

  const sent = (await page.evaluate(() => window.__hddas.runLog.size)) - sentBefore;
  assert.ok(sent >= 2, `a drag sends runs while it moves (sent ${sent})`);
  assert.ok(sent <= 13, `no more runs than slider steps (sent ${sent})`);
  assert.equal(new URL(page.url()).searchParams.get('damping_ns_per_m') !== null, true);
  assert.equal(Number(new URL(page.url()).searchParams.get('damping_ns_per_m')), 3600);
  assert.equal(await page.getByTestId('num-damping_ns_per_m').inputValue(), '3600');
  // The change column compares with the previous completed run.
  const change = await page.getByTestId('change-suspension_deflection_rms_m').innerText();
  assert.match(change, /^−/, `change shown as a decrease: ${change}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a pinned run A is overlaid on run B in the plots and the table', async () => {
  const { page, errors, indicesA: a } = await openPinnedComparison(lab.context, lab.url, 1200, 3600);
  const b = await readIndices(page);
  const pinned = await page.$$eval('#indices td[data-testid^="pinned-"]', (tds) =>
    Object.fromEntries(tds.map((td) => [td.dataset.testid.slice('pinned-'.length), td.dataset.value])),
  );
  assert.deepEqual(pinned, a, 'column A holds the pinned run to the last digit');
  assert.notDeepEqual(b, a);
  const plots = await page.evaluate(() => window.__hddas.describePlots());
  for (const p of plots) {
    assert.ok(p.series.some((s) => /\bA\b/.test(s)), `${p.id} has an A series: ${p.series}`);
    const n = p.lengths[0];
    assert.ok(p.finite.every((f) => f > n / 2), `${p.id}: both runs drawn (${p.finite} of ${n})`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test('the time panels share their cursor, and a drag-zoom on one zooms all of them', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const over = page.locator('#time-sprung_accel .u-over');
  const bb = await over.boundingBox();
  const y = bb.y + bb.height / 2;

  // Each panel's own view: the whole run, or the last few periods of a fast periodic one.
  const home = await page.evaluate(() => window.__hddas.plots().time.map((u) => [u.scales.x.min, u.scales.x.max]));
  await page.mouse.move(bb.x + bb.width * 0.25, y);
  // The hovered panel's cursor and the ones it syncs are placed as the browser handles the
  // move; a panel whose view does not reach that time has no cursor.
  const cursorTimes = await page
    .waitForFunction(() => {
      const plots = window.__hddas.plots().time;
      const t = plots[0].cursor.idx == null ? null : plots[0].data[0][plots[0].cursor.idx];
      if (t === null) return null;
      const inView = plots.filter((u) => u.scales.x.min <= t && t <= u.scales.x.max);
      const times = inView.map((u) => (u.cursor.idx == null ? null : u.data[0][u.cursor.idx]));
      return times.every((x) => x !== null) ? times : null;
    })
    .then((h) => h.jsonValue());
  assert.ok(cursorTimes.length >= 2 && cursorTimes.every((t) => t === cursorTimes[0]), `one time under the cursor everywhere: ${cursorTimes}`);

  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  await page.mouse.down();
  await page.mouse.move(bb.x + bb.width * 0.5, y, { steps: 5 });
  await page.mouse.up();
  // The zoom of the dragged panel: wait until it has left the full range, then compare all.
  await page.waitForFunction((d) => {
    const x = window.__hddas.plots().time[0].scales.x;
    return x.min > 0.1 * d && x.max < 0.9 * d;
  }, spec.duration_s);
  const ranges = await page.evaluate(() => window.__hddas.plots().time.map((u) => [u.scales.x.min, u.scales.x.max]));
  const [min0, max0] = ranges[0];
  assert.ok(min0 > 0.1 * spec.duration_s && max0 < 0.9 * spec.duration_s, `zoomed to ${min0}..${max0} s`);
  for (const [min, max] of ranges) {
    assert.ok(Math.abs(min - min0) < 1e-9 && Math.abs(max - max0) < 1e-9, `all panels at ${min0}..${max0}: ${min}..${max}`);
  }

  // A double-click brings every panel back to its own view.
  await page.mouse.dblclick(bb.x + bb.width * 0.5, y);
  await page.waitForFunction(
    (home) => window.__hddas.plots().time.every((u, i) => Math.abs(u.scales.x.min - home[i][0]) < 1e-9 && Math.abs(u.scales.x.max - home[i][1]) < 1e-9),
    home,
  );
  const reset = await page.evaluate(() => window.__hddas.plots().time.map((u) => [u.scales.x.min, u.scales.x.max]));
  assert.ok(reset.filter(([min, max]) => min <= 1e-9 && max > 0.99 * spec.duration_s).length >= reset.length - 1, `reset to ${JSON.stringify(reset)}`);
  assert.deepEqual(errors, []);
  await page.close();
});

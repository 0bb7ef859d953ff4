// The dashboard while dragging and for every reader (issue "The dashboard off the default path",
// items 5 and 6, and the advanced section of item 3): no blank or partial frame while a slider
// moves, locked y-axes, one history entry per gesture, keyboard steps; human labels with units,
// readable phase currents, a colour-blind-safe palette, mode labels that never overlap, a 414 px
// layout, a text alternative with the RMS on every plot, reduced motion; every other spec field
// reachable in the advanced section, in the run and in the link.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useServerAndBrowser, openPage, waitForRuns, waitForSpec, readHello, readIndices } from './harness.mjs';
import { contrastRatio } from '../../web/js/palette.js';

const lab = useServerAndBrowser();

/** Waits until the page is idle and no slider gesture is open (a key gesture ends after a rest). */
async function waitIdle(page) {
  await page.waitForFunction(() => window.__hddas && !window.__hddas.busy && !window.__hddas.gestureOpen, null, { timeout: 120_000, polling: 50 });
}

/**
 * In the page, on every animation frame for `ms` milliseconds: with `drag`, moves the damping
 * slider as a hand does (a new position and an input event per frame, back and forth between
 * 1200 and 3600 N·s/m); checks every time panel of the model: blank (no samples) or partial
 * (fewer samples than the complete run the page showed before, or a drawn curve that does not
 * reach its end).
 */
async function sampleFrames(page, ms, drag) {
  return page.evaluate(
    async ({ ms, drag }) => {
      const h = window.__hddas;
      const slider = document.querySelector('[data-testid="slider-damping_ns_per_m"]');
      const step = (frame, t) => {
        if (!drag) return;
        slider.value = String(Math.round((2400 + 1200 * Math.sin((Math.PI * t) / 1500)) / 10) * 10);
        slider.dispatchEvent(new Event('input', { bubbles: true }));
      };
      const full = Math.max(...h.plots().time.map((u) => u.data[0].length));
      const described = h.describePlots().filter((p) => p.kind === 'time');
      const out = { frames: 0, blank: 0, partial: 0, full, notes: [] };
      const t0 = performance.now();
      await new Promise((resolve) => {
        const tick = (t) => {
          out.frames++;
          let blank = false;
          let partial = false;
          h.plots().time.forEach((u, i) => {
            if (described[i].absent) return;
            const n = u.data[0].length;
            if (n === 0) blank = true;
            else if (n < full) partial = true;
            else {
              for (let s = 1; s < u.data.length; s++) {
                if (u.series[s].show === false) continue;
                const y = u.data[s];
                if (y.length < n || !Number.isFinite(y[0]) || !Number.isFinite(y[n - 1])) partial = true;
              }
            }
            if ((blank || partial) && out.notes.length < 5) out.notes.push(`${described[i].id}: ${n} of ${full} at frame ${out.frames}`);
          });
          if (blank) out.blank++;
          else if (partial) out.partial++;
          step(out.frames, t - t0);
          if (t - t0 < ms) requestAnimationFrame(tick);
          else resolve();
        };
        requestAnimationFrame(tick);
      });
      return out;
    },
    { ms, drag },
  );
}

test('dragging a slider continuously: every frame shows complete runs, and they follow the drag', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const sentBefore = await page.evaluate(() => window.__hddas.lastSentId);
  // A hand on the slider for three seconds, then the release.
  const frames = await sampleFrames(page, 3000, true);
  const final = await page.getByTestId('slider-damping_ns_per_m').evaluate((el) => {
    el.dispatchEvent(new Event('change', { bubbles: true }));
    return Number(el.value);
  });
  assert.ok(frames.frames > 20, `${frames.frames} frames sampled`);
  assert.equal(frames.blank, 0, `blank frames while dragging: ${frames.notes}`);
  assert.equal(frames.partial, 0, `partial frames while dragging: ${frames.notes}`);
  // The panels did follow: runs of the drag were drawn complete while it went on.
  const drawn = await page.evaluate(
    (after) => [...window.__hddas.runLog.entries()].filter(([id, e]) => id > after && !e.committed && e.fullPlottedAt).length,
    sentBefore,
  );
  assert.ok(drawn >= 2, `${drawn} runs of the drag drawn during it`);
  await waitForSpec(page, `spec.damping_ns_per_m === ${final}`);

  // A typed value streams in over the run before: no blank or partial frame either.
  const box = page.getByTestId('num-damping_ns_per_m');
  await box.fill('5000');
  const typed = sampleFrames(page, 1500, false);
  await box.press('Enter');
  const after = await typed;
  assert.equal(after.blank + after.partial, 0, `a typed value: ${after.notes}`);
  await waitForSpec(page, 'spec.damping_ns_per_m === 5000');
  assert.deepEqual(errors, []);
  await page.close();
});

test('locked y-axes keep their range across runs, so a smaller amplitude shows smaller', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=1&damping_ns_per_m=600`);
  await waitForSpec(page, 'spec.damping_ns_per_m === 600');
  const ranges = () =>
    page.evaluate(() => Object.fromEntries(window.__hddas.describePlots().filter((p) => !p.absent).map((p) => [`${p.kind}:${p.id}`, p.yRange])));
  await page.getByTestId('y-lock').check();
  const locked = await ranges();
  const soft = Number((await readIndices(page)).suspension_deflection_rms_m);
  const box = page.getByTestId('num-damping_ns_per_m');
  await box.fill('6000');
  await box.press('Enter');
  await waitForSpec(page, 'spec.damping_ns_per_m === 6000');
  const stiff = Number((await readIndices(page)).suspension_deflection_rms_m);
  assert.ok(stiff < 0.8 * soft, `the amplitude changed: ${stiff} vs ${soft} m`);
  assert.deepEqual(await ranges(), locked, 'every locked axis kept its range');
  // Freed, the axes fit the new run again.
  await page.getByTestId('y-lock').uncheck();
  await page.waitForFunction(
    (before) => {
      const p = window.__hddas.describePlots().find((d) => d.kind === 'time' && d.id === 'suspension_deflection');
      return p.yRange[1] < 0.9 * before[1];
    },
    locked['time:suspension_deflection'],
  );
  assert.deepEqual(errors, []);
  await page.close();
});

test('one history entry per gesture: a pointer drag, and a run of key presses', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const length = () => page.evaluate(() => history.length);
  const start = await length();
  const slider = page.getByTestId('slider-damping_ns_per_m');
  for (let i = 0; i <= 15; i++) {
    await slider.evaluate((el, v) => {
      el.value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }, 2300 + 100 * i);
  }
  await slider.evaluate((el) => el.dispatchEvent(new Event('change', { bubbles: true })));
  await waitForSpec(page, 'spec.damping_ns_per_m === 3800');
  await waitIdle(page);
  assert.equal(await length(), start + 1, 'sixteen input events, one entry');

  // Keys: six presses in a row are one gesture, committed once the keys rest.
  await slider.focus();
  for (let i = 0; i < 6; i++) await page.keyboard.press('ArrowRight');
  await waitIdle(page);
  await waitForSpec(page, 'spec.damping_ns_per_m === 4400');
  assert.equal(await length(), start + 2, 'six key presses, one entry');
  assert.equal(new URL(page.url()).searchParams.get('damping_ns_per_m'), '4400');
  // A second run of presses after the rest is a gesture of its own.
  await page.keyboard.press('PageDown');
  await page.keyboard.press('PageDown');
  await waitIdle(page);
  await waitForSpec(page, 'spec.damping_ns_per_m === 2400');
  assert.equal(await length(), start + 3);
  // Back walks the gestures, not the presses.
  await page.goBack();
  await waitForSpec(page, 'spec.damping_ns_per_m === 4400');
  await page.goBack();
  await waitForSpec(page, 'spec.damping_ns_per_m === 3800');
  assert.deepEqual(errors, []);
  await page.close();
});

test('every slider steps by about 1 % of its range per arrow key and 10 % per Page Up/Down', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const hello = await readHello(page);
  const sliders = hello.schema.fields.filter((f) => f.control === 'slider');
  assert.ok(sliders.length >= 3);
  for (const f of sliders) {
    const range = page.getByTestId(`slider-${f.name}`);
    const value = () => range.evaluate((el) => Number(el.value));
    await range.focus();
    const span = f.max - f.min;
    const v0 = await value();
    await page.keyboard.press('ArrowRight');
    const v1 = await value();
    await page.keyboard.press('ArrowLeft');
    const v2 = await value();
    await page.keyboard.press('PageUp');
    const v3 = await value();
    await page.keyboard.press('PageDown');
    const v4 = await value();
    const key = (v1 - v0) / span;
    const pageStep = (v3 - v2) / span;
    assert.ok(key >= 0.005 && key <= 0.02, `${f.name}: an arrow moved ${v0} → ${v1}, ${(100 * key).toFixed(2)} % of ${span}`);
    assert.ok(Math.abs(v2 - v0) < 1e-9 * span, `${f.name}: back with the opposite arrow (${v2} vs ${v0})`);
    assert.ok(pageStep >= 0.05 && pageStep <= 0.2, `${f.name}: Page Up moved ${v2} → ${v3}, ${(100 * pageStep).toFixed(1)} %`);
    assert.ok(Math.abs(v4 - v2) < 1e-9 * span, `${f.name}: Page Down back (${v4} vs ${v2})`);
    // The box beside the slider follows the keys.
    assert.equal(Number(await page.getByTestId(`num-${f.name}`).inputValue()), v4);
  }
  const damping = page.getByTestId('slider-damping_ns_per_m');
  await damping.focus();
  await page.keyboard.press('Home');
  assert.equal(await damping.evaluate((el) => Number(el.value)), sliders.find((f) => f.name === 'damping_ns_per_m').min);
  await page.keyboard.press('End');
  assert.equal(await damping.evaluate((el) => Number(el.value)), sliders.find((f) => f.name === 'damping_ns_per_m').max);
  await waitIdle(page);
  await waitForSpec(page, 'spec.damping_ns_per_m === 10000');
  assert.deepEqual(errors, []);
  await page.close();
});

/** The display unit the page shows a quantity in: the one the hello gives beside it (the signal table's). */
const displayUnit = (q) => q.display_unit;

test('every legend and table names its quantity and unit in words, never a signal id', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const hello = await readHello(page);
  const signal = new Map(hello.signals.map((s) => [s.name, s]));
  const ids = hello.signals.map((s) => s.name);
  const plots = await page.evaluate(() => window.__hddas.describePlots());
  for (const p of plots) {
    for (const label of p.series.slice(1)) {
      assert.ok(!ids.some((id) => label.includes(id)), `${p.kind} ${p.id}: "${label}" shows a signal id`);
      assert.match(label, /\(.+\)$/, `${p.kind} ${p.id}: "${label}" gives its unit`);
    }
  }
  for (const group of hello.panels.time) {
    const p = plots.find((d) => d.kind === 'time' && d.id === group.id);
    group.signals.forEach((name, i) => {
      const s = signal.get(name);
      assert.equal(p.series[1 + i], `${s.label} (${displayUnit(s)})`, `${group.id} legend`);
    });
  }
  for (const group of hello.panels.spectra) {
    const p = plots.find((d) => d.kind === 'spectrum' && d.id === group.id);
    const s = signal.get(group.signals[0]);
    assert.equal(p.series[1], `${s.label} amplitude (${displayUnit(s)})`);
  }
  for (const input of hello.panels.transmissibility.inputs) {
    for (const o of hello.panels.transmissibility.outputs) {
      const p = plots.find((d) => d.id === `transmissibility-${input.id}-${o.signal}`);
      const s = signal.get(o.signal);
      assert.equal(p.series[1], `${s.label} (dB re 1 ${s.unit}/${input.per_unit})`);
    }
  }
  // The indices: label and display unit per row; the run outcome: labels and units, no ids.
  const rows = await page.$$eval('#indices tbody tr', (trs) => trs.map((tr) => [...tr.cells].slice(0, 2).map((c) => c.textContent)));
  assert.deepEqual(rows, hello.indices.map((ix) => [ix.label, displayUnit(ix)]));
  const outcome = await page.$$eval('#outcome tbody tr', (trs) => trs.map((tr) => [...tr.cells].map((c) => c.textContent)));
  assert.ok(outcome.length > 3, 'the outcome table has rows');
  for (const cells of outcome) assert.ok(!cells.some((c) => /[a-z]_[a-z]/.test(c)), `outcome row in words: ${cells}`);
  // Each row as hello.outcome describes it, in the display unit.
  assert.deepEqual(
    outcome.map(([label, unit]) => [label, unit]),
    hello.outcome.map((o) => [o.label, o.unit ? displayUnit(o) : '']),
  );
  assert.ok(outcome.some(([label, unit]) => /eccentricity/i.test(label) && unit === 'mm'), JSON.stringify(outcome));
  assert.deepEqual(errors, []);
  await page.close();
});

test('the phase currents open on their last few periods; the other panels on the whole run', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const plots = await page.evaluate(() => window.__hddas.describePlots().filter((p) => p.kind === 'time'));
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  const currents = plots.find((p) => p.id === 'currents');
  const [min, max] = currents.xRange;
  // A few electrical periods: pole pairs × speed / 60 Hz is the electrical frequency.
  const periodS = 60 / (spec.motor.pole_pairs * spec.speed_rpm);
  assert.ok(max > spec.duration_s - 0.01, `the window ends at the run's end: ${max}`);
  assert.ok((max - min) / periodS >= 2 && (max - min) / periodS <= 8, `${((max - min) / periodS).toFixed(1)} periods shown`);
  assert.match(await page.getByTestId('window-note-currents').innerText(), /last 4 periods/);
  for (const p of plots.filter((d) => d.id !== 'currents')) assert.ok(p.xRange[1] - p.xRange[0] > 0.99 * (spec.duration_s - 0.001), `${p.id}: ${p.xRange}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('every two curves drawn in a plot, and run A against run B, are ≥ 3:1 apart in luminance', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=1&damping_ns_per_m=1200&pinned=damping_ns_per_m%3D3600`);
  await page.waitForFunction(() => window.__hddas?.pinnedSpec() && !window.__hddas.busy, null, { timeout: 120_000 });
  for (const pinned of [true, false]) {
    if (!pinned) {
      await page.getByTestId('unpin').click();
      await waitIdle(page);
    }
    const plots = await page.evaluate(() => window.__hddas.describePlots());
    for (const p of plots) {
      const drawn = p.colors.filter((c, i) => p.shown[i]);
      assert.ok(drawn.length >= 1 && drawn.length <= 3, `${p.id}: ${drawn.length} curves drawn`);
      if (pinned) assert.ok(p.series.some((s) => /run A/.test(s)), `${p.id} draws run A`);
      for (let i = 0; i < drawn.length; i++) {
        for (let j = i + 1; j < drawn.length; j++) {
          const c = contrastRatio(drawn[i], drawn[j]);
          assert.ok(c >= 3, `${p.kind} ${p.id}: ${drawn[i]} vs ${drawn[j]} is ${c.toFixed(2)}:1`);
        }
      }
    }
  }
  assert.deepEqual(errors, []);
  await page.close();
});

/** The natural-frequency labels of every frequency plot: none overlaps another in its row. */
async function assertModeLabelsApart(page, where) {
  const plots = await page.evaluate(() => window.__hddas.describePlots().filter((p) => p.kind !== 'time' && !p.absent));
  const modes = await page.evaluate(() => window.__hddas.lastResult()?.modes?.length ?? 0);
  assert.ok(plots.length > 0);
  for (const p of plots) {
    const labels = p.modeLabels;
    assert.ok(labels.length > 0, `${where} ${p.id}: labels drawn`);
    for (let i = 0; i < labels.length; i++) {
      for (let j = i + 1; j < labels.length; j++) {
        const [a, b] = [labels[i], labels[j]];
        if (a.row === b.row) assert.ok(a.x1 <= b.x0 || b.x1 <= a.x0, `${where} ${p.id}: "${a.text}" and "${b.text}" overlap`);
      }
    }
    // A label left out (or shortened) is in the plot's tooltip.
    const title = await page.locator(`#${p.kind === 'spectrum' ? 'spectrum-' : ''}${p.id} .uplot`).getAttribute('title');
    if (p.modeLabelsLeftOut || labels.length < modes) assert.match(title ?? '', /Natural frequencies: /, `${where} ${p.id}`);
  }
}

test('at 414 px nothing scrolls sideways and the mode labels still never overlap', async () => {
  const page = await lab.context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.setViewportSize({ width: 414, height: 860 });
  await page.goto(lab.url);
  await waitForRuns(page, 1);
  const scroll = () => page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok((await scroll()) <= 414, `scroll width ${await scroll()} px`);
  await page.locator('#advanced-section > summary').click();
  assert.ok((await scroll()) <= 414, `with the advanced section open: ${await scroll()} px`);
  await page.getByTestId('pin').click();
  await waitIdle(page);
  assert.ok((await scroll()) <= 414, `with run A pinned: ${await scroll()} px`);
  await assertModeLabelsApart(page, '414 px');
  await page.setViewportSize({ width: 1440, height: 900 });
  await page.waitForFunction(() => window.__hddas.plots().spectra[0].width > 500);
  await waitIdle(page);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await assertModeLabelsApart(page, '1440 px');
  assert.deepEqual(errors, []);
  await page.close();
});

test('every plot has a text alternative with what it shows and its RMS, updated per run', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const labels = () =>
    page.$$eval('#time-panels canvas, #spectrum-panels canvas, #transmissibility-panels canvas', (els) =>
      els.map((c) => ({ id: c.closest('.panel')?.id ?? '', role: c.getAttribute('role'), text: c.getAttribute('aria-label') ?? '' })),
    );
  const first = await labels();
  assert.equal(first.length, (await page.evaluate(() => window.__hddas.describePlots().length)), 'one canvas per plot');
  for (const l of first) {
    assert.equal(l.role, 'img', l.id);
    if (l.id.startsWith('transmissibility-')) assert.match(l.text, /peak -?\d[\d.]* dB at [\d.]+ Hz/, l.id);
    else assert.match(l.text, /RMS \d[\d.]*(×10[⁻\d]+)? \S+/, `${l.id}: ${l.text}`);
  }
  // The suspension deflection's label gives the RMS the indices table gives.
  const deflection = first.find((l) => l.id === 'time-suspension_deflection').text;
  const shown = Number(await page.getByTestId('index-suspension_deflection_rms_m').innerText());
  const said = Number(/RMS ([\d.]+) mm/.exec(deflection)[1]);
  assert.ok(Math.abs(said - shown) <= 0.01 * shown, `${said} mm in the label, ${shown} mm in the table`);

  const box = page.getByTestId('num-damping_ns_per_m');
  await box.fill('900');
  await box.press('Enter');
  await waitForSpec(page, 'spec.damping_ns_per_m === 900');
  const next = await labels();
  const changed = next.filter((l, i) => l.text !== first[i].text).map((l) => l.id);
  assert.ok(changed.includes('time-suspension_deflection') && changed.includes('spectrum-suspension_deflection_m'), `updated: ${changed}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('under prefers-reduced-motion the schematic stands still until Play is pressed', async () => {
  const page = await lab.context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.emulateMedia({ reducedMotion: 'reduce' });
  await page.goto(lab.url);
  await waitForRuns(page, 1);
  /** How many different drawings the schematic showed over 40 animation frames. */
  const drawings = () =>
    page.evaluate(
      () =>
        new Promise((resolve) => {
          const svg = document.querySelector('[data-testid="schematic"]');
          const seen = new Set();
          let n = 0;
          const tick = () => {
            seen.add(svg.innerHTML);
            if (++n < 40) requestAnimationFrame(tick);
            else resolve(seen.size);
          };
          requestAnimationFrame(tick);
        }),
    );
  assert.equal(await drawings(), 1, 'one drawing over 40 frames');
  assert.equal(await page.getByTestId('anim-play').innerText(), 'Play');
  await page.getByTestId('anim-play').click();
  assert.ok((await drawings()) > 1, 'Play animates it');
  await page.getByTestId('anim-play').click();
  // Without the preference it plays from the start.
  await page.emulateMedia({ reducedMotion: 'no-preference' });
  await page.reload();
  await waitForRuns(page, 1);
  assert.ok((await drawings()) > 1, 'animated without the preference');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the advanced section reaches every other spec field; bearing stiffness goes into the run and the link', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForRuns(page, 1);
  const hello = await readHello(page);
  const others = hello.schema.fields.filter((f) => !f.control);
  assert.ok(others.some((f) => f.name === 'vehicle.bearing_stiffness_n_per_m') && others.some((f) => f.name === 'vehicle.tire_stiffness_n_per_m'));
  assert.equal(await page.locator('#advanced-section').evaluate((d) => d.open), false, 'collapsed at first');
  // One input per field without a control, with the field's label and unit.
  const shown = await page.$$eval('#advanced .advanced-field', (els) =>
    els.map((el) => ({ name: el.dataset.field, label: el.querySelector('label').textContent, unit: el.querySelector('.unit')?.textContent ?? null })),
  );
  assert.deepEqual(shown.map((s) => s.name), others.map((f) => f.name));
  for (const f of others) {
    const s = shown.find((x) => x.name === f.name);
    assert.equal(s.label, f.label);
    if (f.type === 'number' || f.type === 'integer') assert.equal(s.unit, f.unit, `${f.name} unit`);
  }
  await page.locator('#advanced-section > summary').click();
  const bearing = page.getByTestId('adv-vehicle.bearing_stiffness_n_per_m');
  assert.equal(await bearing.inputValue(), '1450000');
  // Out of range: refused, named, not run.
  const sent = await page.evaluate(() => window.__hddas.lastSentId);
  await bearing.fill('5');
  await bearing.press('Enter');
  await page.waitForFunction(() => document.querySelector('[data-testid="message"]').dataset.fields.includes('vehicle.bearing_stiffness_n_per_m'));
  assert.equal(await page.evaluate(() => window.__hddas.lastSentId), sent);
  await bearing.fill('3000000');
  await bearing.press('Enter');
  await waitForSpec(page, 'spec.vehicle.bearing_stiffness_n_per_m === 3000000');
  assert.equal(new URL(page.url()).searchParams.get('vehicle.bearing_stiffness_n_per_m'), '3000000');
  assert.match(await page.getByTestId('share-url').inputValue(), /vehicle\.bearing_stiffness_n_per_m=3000000/);
  const tyre = page.getByTestId('adv-vehicle.tire_stiffness_n_per_m');
  await tyre.fill('200000');
  await tyre.press('Enter');
  await waitForSpec(page, 'spec.vehicle.tire_stiffness_n_per_m === 200000 && spec.vehicle.bearing_stiffness_n_per_m === 3000000');
  assert.match(await page.locator('#advanced-section summary').innerText(), /2 changed/);
  // The link opens the same run, with the section showing the values.
  const link = page.url();
  const { page: again } = await openPage(lab.context, link);
  await waitForSpec(again, 'spec.vehicle.bearing_stiffness_n_per_m === 3000000 && spec.vehicle.tire_stiffness_n_per_m === 200000');
  assert.equal(await again.getByTestId('adv-vehicle.bearing_stiffness_n_per_m').inputValue(), '3000000');
  assert.deepEqual(await readIndices(again), await readIndices(page));
  await again.close();
  // Back to the default: the link carries only what differs.
  await page.getByTestId('adv-reset-vehicle.bearing_stiffness_n_per_m').click();
  await waitForSpec(page, 'spec.vehicle.bearing_stiffness_n_per_m === 1450000');
  assert.equal(new URL(page.url()).searchParams.get('vehicle.bearing_stiffness_n_per_m'), null);
  assert.equal(new URL(page.url()).searchParams.get('vehicle.tire_stiffness_n_per_m'), '200000');
  assert.deepEqual(errors, []);
  await page.close();
});

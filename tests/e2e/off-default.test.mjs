// The dashboard a step away from the default settings (issue "The dashboard off the default
// path"): heavy damping, every model, failed runs, a dropped socket, bad links.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useServerAndBrowser, startServer, openPage, waitForSpec } from './harness.mjs';

const lab = useServerAndBrowser();

/** The run-spec version the server writes (its schema's `x-version`): the links below are in it. */
async function current() {
  const res = await fetch(new URL('api/schema', lab.url));
  return (await res.json())['x-version'];
}

/** The modes table as {mode name: [undamped, damped motion, ζ]} texts. */
async function readModes(page) {
  return page.$$eval('#modes tbody tr', (trs) =>
    Object.fromEntries(trs.map((tr) => [tr.dataset.mode, [...tr.cells].slice(1).map((c) => c.textContent)])),
  );
}

test('at c = 8040 N·s/m the modes table names the overdamped and merged modes', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${await current()}&damping_ns_per_m=8040`);
  await waitForSpec(page, 'spec.damping_ns_per_m === 8040');
  const modes = await readModes(page);
  const [, hop, hopZeta] = modes['wheel hop'];
  assert.match(hop, /^overdamped \(τ₁ = \d[\d.]* s, τ₂ = \d[\d.]* s\)/, `wheel hop: ${hop}`);
  assert.ok(Number(hopZeta) > 1, `ζ of an overdamped mode is above 1: ${hopZeta}`);
  const [bodyUndamped, body] = modes.body;
  assert.match(body, /merged with wheel hop/, `body: ${body}`);
  // The body pair oscillates above the body's undamped frequency: the table says why.
  assert.ok(parseFloat(body) > Number(bodyUndamped), `${body} vs ${bodyUndamped}`);
  assert.ok(Object.values(modes).every(([, d]) => !/^0\.00\b/.test(d)), JSON.stringify(modes));

  // Back at the default damping every mode shows a plain damped frequency.
  await page.goto(lab.url);
  await waitForSpec(page, 'spec.damping_ns_per_m === 2300');
  const plain = await readModes(page);
  for (const [name, [, d]] of Object.entries(plain)) assert.match(d, /^\d+\.\d\d$/, `${name}: ${d}`);
  assert.deepEqual(errors, []);
});

/**
 * Waits until a run sent after `sentBefore` has finished (result or error) and the page is idle.
 * @returns {Promise<object | null>} the server's error of that run, null when it succeeded
 */
async function settled(page, sentBefore) {
  await page.waitForFunction(
    (n) => {
      const h = window.__hddas;
      return h.lastSentId !== null && h.lastSentId > n && !h.busy;
    },
    sentBefore,
    { timeout: 120_000, polling: 50 },
  );
  return page.evaluate(() => window.__hddas.serverError());
}

/**
 * Selects `value` in the selector `testid` and waits for the run it starts. Selecting what the
 * settings already are starts no run: then it returns 'unchanged' at once.
 * @returns {Promise<object | null | 'unchanged'>} as `settled`
 */
async function choose(page, testid, value) {
  const [sent, query] = await page.evaluate(() => [window.__hddas.lastSentId, window.__hddas.query()]);
  await page.getByTestId(testid).selectOption(value);
  const [sentNow, queryNow] = await page.evaluate(() => [window.__hddas.lastSentId, window.__hddas.query()]);
  if (sentNow === sent && queryNow === query) return 'unchanged';
  return settled(page, sent);
}

/** Every plot the page shows (not marked absent) has finite data in every drawn series of this run. */
async function assertShownPlotsFinite(page, where) {
  const plots = await page.evaluate(() => window.__hddas.describePlots());
  for (const p of plots) {
    if (p.absent) continue;
    // Without a pinned run every y series is this run's.
    p.finite.forEach((n, i) => {
      if (p.shown[i]) assert.ok(n > 0, `${where}: ${p.kind} ${p.id} series ${p.series[i + 1]} has no finite data`);
    });
  }
  return plots;
}

test('every model × every preset (and a few road classes) draws without a page error', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await page.waitForFunction(() => window.__hddas?.ready && window.__hddas.runsCompleted >= 1 && !window.__hddas.busy);
  const hello = await page.evaluate(() => window.__hddas.hello());
  const models = hello.panels.models;
  assert.deepEqual(Object.keys(models).sort(), ['hdd-as', 'traditional-2dof', 'traditional-3dof']);
  const two = models['traditional-2dof'];
  const walked = [];
  for (const preset of hello.presets.map((p) => p.name)) {
    await choose(page, 'preset', preset);
    for (const model of ['hdd-as', 'traditional-2dof', 'traditional-3dof', 'hdd-as']) {
      const outcome = await choose(page, 'sel-model', model);
      const error = outcome === 'unchanged' ? await page.evaluate(() => window.__hddas.serverError()) : outcome;
      walked.push(`${preset}/${model}${error ? ` (${error.kind})` : ''}`);
      assert.deepEqual(errors, [], `${preset}/${model}`);
      if (error) continue;
      const spec = await page.evaluate(() => window.__hddas.lastSpec());
      assert.equal(spec.model, model);
      const plots = await assertShownPlotsFinite(page, `${preset}/${model}`);
      const absent = plots.filter((p) => p.absent).map((p) => `${p.kind}:${p.id}`).sort();
      if (model === 'traditional-2dof') {
        // The eccentricity and UMP panels (and the eccentricity's responses) are hidden and say
        // why; the other panels draw.
        const eccResponses = hello.panels.transmissibility.inputs.map((i) => `transmissibility:transmissibility-${i.id}-eccentricity_m`);
        assert.deepEqual(absent, ['spectrum:eccentricity_m', 'spectrum:ump_fy_n', 'time:eccentricity', 'time:ump', ...eccResponses].sort(), `${preset}`);
        assert.equal(await page.getByTestId('time-eccentricity').getByTestId('absent-note').isVisible(), true);
        assert.match(await page.getByTestId('spectrum-eccentricity_m').innerText(), /not in this model/);
        assert.equal(await page.locator('#spectrum-eccentricity_m .uplot').isVisible(), false);
        assert.match(await page.getByTestId('transmissibility-road-eccentricity_m').innerText(), /not in this model/);
        assert.equal(await page.locator('#transmissibility-road-eccentricity_m .uplot').isVisible(), false);
        // No rotor–stator row and no rotor–stator marker: the model has no such mode.
        const modes = await page.$$eval('#modes tbody tr', (trs) => trs.map((tr) => tr.dataset.mode));
        assert.deepEqual(modes, two.modes);
      } else {
        assert.deepEqual(absent, [], `${preset}/${model}`);
      }
    }
  }
  // A few road classes on the model that froze the page, and back.
  for (const road of ['A', 'D', 'C']) {
    for (const model of ['traditional-2dof', 'hdd-as']) {
      await choose(page, 'sel-road_class', road);
      const outcome = await choose(page, 'sel-model', model);
      const error = outcome === 'unchanged' ? await page.evaluate(() => window.__hddas.serverError()) : outcome;
      walked.push(`road ${road}/${model}${error ? ` (${error.kind})` : ''}`);
      assert.deepEqual(errors, [], `road ${road}/${model}`);
      if (!error) await assertShownPlotsFinite(page, `road ${road}/${model}`);
    }
  }
  assert.ok(walked.filter((w) => !/\(/.test(w)).length >= walked.length / 2, walked.join(', '));
});

test('after switching from hdd-as to traditional-2dof no plot keeps the previous model’s spectra', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForSpec(page, "spec.model === 'hdd-as'");
  const before = await page.evaluate(() => window.__hddas.plots().spectra.map((u) => u.data[1].length));
  assert.ok(before.every((n) => n > 0));
  // Hold the result back: as soon as the 2-DOF run is accepted, the spectra must be empty or 2-DOF's.
  await page.evaluate(() => {
    window.__acceptedSpectra = null;
    const h = window.__hddas;
    const check = () => {
      if (h.pendingId !== null && h.lastSentId !== null && document.querySelector('[data-testid="sel-model"]').value === 'traditional-2dof' && window.__acceptedSpectra === null) {
        const run = h.plots().spectra.map((u) => u.data[1]?.length ?? 0);
        if (document.querySelector('#time-eccentricity')?.dataset.absent === 'true') window.__acceptedSpectra = run;
      }
      if (window.__acceptedSpectra === null) requestAnimationFrame(check);
    };
    requestAnimationFrame(check);
  });
  const sent = await page.evaluate(() => window.__hddas.lastSentId);
  await page.getByTestId('sel-model').selectOption('traditional-2dof');
  await settled(page, sent);
  const during = await page.evaluate(() => window.__acceptedSpectra);
  assert.ok(Array.isArray(during), 'the page marked the 2-DOF panels while its run computed');
  assert.ok(during.every((n) => n === 0), `spectra of the hdd-as run still drawn under the 2-DOF run: ${during}`);
  assert.deepEqual(errors, []);
});

test('the spectra’s log axes take zero, constant, denormal and 1e-18 data without an error', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForSpec(page, "spec.model === 'hdd-as'");
  const cases = { tiny: 1e-18, denormal: 5e-324, zero: 0, constant: 0.25 };
  for (const [name, value] of Object.entries(cases)) {
    const t0 = Date.now();
    const scale = await page.evaluate((v) => {
      const u = window.__hddas.plots().spectra[0];
      const x = u.data[0];
      u.setData([x, x.map(() => (v > 0 ? v : null))]);
      return [u.scales.y.min, u.scales.y.max, u.axes[1]._splits?.length ?? null];
    }, value);
    assert.ok(Date.now() - t0 < 2000, `${name}: drawing took ${Date.now() - t0} ms`);
    assert.ok(scale[0] > 0 && Number.isFinite(scale[1]) && scale[1] > scale[0], `${name}: y range ${scale}`);
  }
  assert.deepEqual(errors, []);
});

test('after a failed run the older indices, spectra and responses say which run they are from, and the contact is marked', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${await current()}&seed=7`);
  await waitForSpec(page, 'spec.seed === 7');
  for (const id of ['outdated-indices', 'outdated-spectra', 'outdated-time']) {
    assert.equal(await page.getByTestId(id).isVisible().catch(() => false), false, `${id} hidden after a good run`);
  }
  // Road H touches the stator at the default speed: the run fails after some chunks.
  const outcome = await choose(page, 'sel-road_class', 'H');
  assert.equal(outcome?.kind, 'rotor-stator-contact', JSON.stringify(outcome));
  for (const id of ['outdated-indices', 'outdated-spectra', 'outdated-transmissibility']) {
    const text = await page.getByTestId(id).innerText();
    assert.match(text, /The last run failed \(rotor-stator-contact at t = \d+\.\d{3} s\)/, `${id}: ${text}`);
    assert.match(text, /the run at seed=7\./, `${id} names the settings it came from: ${text}`);
  }
  assert.equal(await page.locator('#indices').evaluate((el) => el.classList.contains('outdated') && Number(getComputedStyle(el).opacity) < 1), true);
  assert.equal(await page.locator('#spectrum-panels').evaluate((el) => Number(getComputedStyle(el).opacity) < 1), true);
  // The time panels show the failed run up to the contact, which is marked on each of them.
  assert.match(await page.getByTestId('outdated-time').innerText(), /road_class=H, seed=7 stop there/);
  const plots = (await page.evaluate(() => window.__hddas.describePlots())).filter((p) => p.kind === 'time');
  for (const p of plots) {
    assert.ok(p.event && Math.abs(p.event.timeS - outcome.time_s) < 1e-12, `${p.id}: ${JSON.stringify(p.event)}`);
    assert.match(p.event.label, /^contact t = /);
  }
  // A good run again clears every label and the marker.
  assert.equal(await choose(page, 'sel-road_class', 'B'), null);
  for (const id of ['outdated-indices', 'outdated-spectra', 'outdated-time']) {
    assert.equal(await page.getByTestId(id).isVisible(), false, `${id} hidden again`);
  }
  const after = (await page.evaluate(() => window.__hddas.describePlots())).filter((p) => p.kind === 'time');
  assert.ok(after.every((p) => p.event === null));
  assert.deepEqual(errors, []);
});

test('with the socket down every index and plot says it is from the run before', async () => {
  const own = await startServer();
  try {
    const { page, errors } = await openPage(lab.context, `${own.url}?v=${await current()}&speed_rpm=300`);
    await waitForSpec(page, 'spec.speed_rpm === 300');
    // Let the contact map's sweep finish first: stopping the server under it answers 503.
    await page.waitForFunction(() => {
      const m = window.__hddas.contactMap();
      return m !== null && !m.pending && m.fetches >= 1;
    });
    await own.stop();
    await page.waitForFunction(() => document.querySelector('[data-testid="connection"], #connection')?.dataset.state === 'closed', null, { timeout: 30_000 });
    // The pill says why: the server's close frame (1001 "server shutting down"), kept while the
    // page fails to reconnect.
    assert.match(await page.getByTestId('connection').innerText(), /server shutting down/);
    assert.match((await page.getByTestId('connection').getAttribute('title')) ?? '', /code 1001/);
    for (const id of ['outdated-indices', 'outdated-spectra', 'outdated-transmissibility', 'outdated-time']) {
      const text = await page.getByTestId(id).innerText();
      assert.match(text, /^Disconnected from the server: shown here is the run at speed_rpm=300\.$/, `${id}: ${text}`);
    }
    for (const sel of ['#indices', '#time-panels', '#spectrum-panels', '#transmissibility-panels']) {
      assert.equal(await page.locator(sel).evaluate((el) => el.classList.contains('outdated')), true, `${sel} dimmed`);
    }
    // The page's own websocket closing is not a page error.
    assert.deepEqual(errors.filter((e) => !/WebSocket|ERR_CONNECTION_REFUSED/.test(e)), []);
  } finally {
    await own.stop();
  }
});

test('link errors: a duplicated parameter is refused naming it, many bad ones make one short banner, ranges in words', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${await current()}&speed_rpm=300&speed_rpm=400&seed=3`);
  await waitForSpec(page, 'spec.seed === 3');
  const spec = await page.evaluate(() => window.__hddas.lastSpec());
  assert.equal(spec.speed_rpm, 500, 'neither duplicated value is run');
  const banner = page.getByTestId('message');
  assert.match(await banner.innerText(), /gives speed_rpm 2 times \(300, 400\); give it once/);
  // The server refuses the same link, naming the field.
  const api = await page.evaluate(async () => {
    const r = await fetch('api/run?v=1&speed_rpm=300&speed_rpm=400');
    return { status: r.status, body: await r.json() };
  });
  assert.equal(api.status, 400);
  assert.equal(api.body.error.field, 'speed_rpm');
  assert.match(api.body.error.message, /`speed_rpm` 2 times/);

  const bogus = Array.from({ length: 400 }, (_, i) => `bogus_${i}=1`).join('&');
  await page.goto(`${lab.url}?v=${await current()}&${bogus}&damping_ns_per_m=99999&seed=4`);
  await waitForSpec(page, 'spec.seed === 4');
  const lines = await page.$$eval('[data-testid="message"] p', (ps) => ps.map((p) => p.textContent));
  assert.ok(lines.length <= 5, `${lines.length} banner lines`);
  assert.match(lines[0], /^401 fields of the link cannot be used: bogus_0, bogus_1, bogus_2, and 398 more\./);
  const box = await banner.boundingBox();
  assert.ok(box && box.height < 300, `banner height ${box?.height}`);

  await page.goto(`${lab.url}?v=${await current()}&speed_rpm=5000&seed=5`);
  await waitForSpec(page, 'spec.seed === 5');
  const range = await banner.innerText();
  assert.match(range, /outside the allowed range 50 to 1000 rpm\./);
  assert.doesNotMatch(range, /\.\.=|allowed:/);
  // The one console error is the browser logging the 400 this test fetched on purpose.
  assert.deepEqual(errors.filter((e) => !/status of 400/.test(e)), []);
});

test('presets keep their name when picked, and the bench preset writes a short link', async () => {
  const { page, errors } = await openPage(lab.context, lab.url);
  await waitForSpec(page, 'spec.seed === 1');
  const sel = page.getByTestId('preset');
  await choose(page, 'preset', 'fig15');
  assert.equal(await sel.inputValue(), 'fig15', 'fig15 equals the default settings and still reads fig15');
  assert.match(await page.locator('#preset-description').innerText(), /the same settings as default/);
  await choose(page, 'preset', 'bench');
  assert.equal(await sel.inputValue(), 'bench');
  const query = await page.evaluate(() => window.__hddas.query());
  assert.match(query, /(^|&)speed_rpm=196\.5(&|$)/, query);
  assert.equal(new URL(page.url()).searchParams.get('speed_rpm'), '196.5');
  // The re-solved air-spring rate is rounded to six significant digits.
  assert.match(query, /(^|&)vehicle\.air_spring_area_rate_m=0\.0220325(&|$)/, query);
  await choose(page, 'preset', 'default');
  assert.equal(await sel.inputValue(), 'default');
  assert.match(await page.locator('#preset-description').innerText(), /the same settings as fig15/);
  assert.deepEqual(errors, []);
});

test('after a refused run every index and plot of the run before says so', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=${await current()}&seed=8`);
  await waitForSpec(page, 'spec.seed === 8');
  // Each field is in range, but a coil pitch of 30 slots exceeds the 24 slots: the page sends
  // it and the server refuses the run (kind "spec").
  const sent = await page.evaluate(() => window.__hddas.lastSentId);
  await page.evaluate((v) => {
    history.pushState(null, '', `?v=${v}&seed=8&motor.coil_pitch_slots=30`);
    dispatchEvent(new PopStateEvent('popstate'));
  }, await current());
  const error = await settled(page, sent);
  assert.equal(error?.kind, 'spec', JSON.stringify(error));
  assert.equal(error.field, 'motor.coil_pitch_slots');
  for (const id of ['outdated-indices', 'outdated-spectra', 'outdated-transmissibility', 'outdated-time']) {
    const text = await page.getByTestId(id).innerText();
    assert.equal(text, 'The last run was refused: shown here is the run at seed=8.', id);
  }
  assert.deepEqual(errors, []);
});

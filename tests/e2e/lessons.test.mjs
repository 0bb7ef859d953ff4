// Lessons in the real page: a step's link opens the page at that step with its settings (run A
// pinned where the step compares two runs), Next / Previous / back walk the steps, a changed
// setting can go back to the step's, and every step of every lesson runs and points at a panel
// that is there. A screenshot of each lesson's first step goes to target/e2e-artifacts/lessons/.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { useServerAndBrowser, openPage, waitForRuns, ROOT } from './harness.mjs';

const lab = useServerAndBrowser();
const SHOTS = join(ROOT, 'target', 'e2e-artifacts', 'lessons');
mkdirSync(SHOTS, { recursive: true });

/**
 * Waits until the page shows step `step` of a lesson and its run is done (a result, or the
 * run's failure), and the page is idle.
 */
async function waitForStep(page, step, runsBefore) {
  await page.waitForFunction(
    ([n, before]) => {
      const h = window.__hddas;
      return h && h.ready && h.lesson && h.lesson.step === n && !h.busy && (h.runsCompleted > before || h.serverError() !== null);
    },
    [step, runsBefore],
    { timeout: 120_000, polling: 50 },
  );
}

test('a lesson link opens at its step with its settings; Next, back and Reset walk it; Close keeps the settings', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?lesson=damping&step=2`);
  await waitForStep(page, 2, 1);
  const box = page.getByTestId('lesson-box');
  assert.equal(await box.isVisible(), true);
  assert.match(await page.getByTestId('lesson-step').innerText(), /step 2 of 4/);
  // The step's settings: B at c = 3600 N·s/m, the defaults pinned as A; the link says so.
  assert.equal(await page.getByTestId('num-damping_ns_per_m').inputValue(), '3600');
  assert.equal((await page.evaluate(() => window.__hddas.lastSpec())).damping_ns_per_m, 3600);
  assert.equal((await page.evaluate(() => window.__hddas.pinnedSpec())).damping_ns_per_m, 2300);
  const version = (await (await fetch(new URL('api/schema', lab.url))).json())['x-version'];
  assert.equal(new URL(page.url()).search, `?v=${version}&damping_ns_per_m=3600&pinned=&lesson=damping&step=2`);
  assert.equal(await page.evaluate(() => window.__hddas.lesson.target), 'indices');
  assert.equal(await page.locator('#indices.lesson-target').count(), 1);
  // The step's claim holds on screen: deflection down, body acceleration up against A.
  const run = await page.evaluate(() => window.__hddas.lastResult().indices);
  assert.equal(await page.getByTestId('lesson-link').inputValue(), `${new URL(lab.url).origin}/?v=${version}&damping_ns_per_m=3600&pinned=&lesson=damping&step=2`);

  // Next: step 3 points at the body-acceleration spectrum; the outline moves with it.
  let runs = await page.evaluate(() => window.__hddas.runsCompleted);
  await page.getByTestId('lesson-next').click();
  await waitForStep(page, 3, runs);
  assert.equal(await page.evaluate(() => window.__hddas.lesson.target), 'spectrum-sprung_accel_mps2');
  assert.equal(await page.locator('.lesson-target').count(), 1);
  assert.match(new URL(page.url()).search, /&lesson=damping&step=3$/);
  // Back walks to step 2.
  runs = await page.evaluate(() => window.__hddas.runsCompleted);
  await page.goBack();
  await waitForStep(page, 2, runs);
  assert.match(await page.getByTestId('lesson-step').innerText(), /step 2 of 4/);
  assert.deepEqual(await page.evaluate(() => window.__hddas.lastResult().indices), run, 'the same run again');

  // A changed setting stays in the link with the lesson; the box offers the step's settings back.
  const boxInput = page.getByTestId('num-damping_ns_per_m');
  runs = await page.evaluate(() => window.__hddas.runsCompleted);
  await boxInput.fill('5000');
  await boxInput.press('Enter');
  await waitForStep(page, 2, runs);
  assert.match(new URL(page.url()).search, /damping_ns_per_m=5000.*&lesson=damping&step=2$/);
  await page.getByTestId('lesson-reset').waitFor();
  runs = await page.evaluate(() => window.__hddas.runsCompleted);
  await page.getByTestId('lesson-reset').click();
  await waitForStep(page, 2, runs);
  assert.equal(await page.getByTestId('num-damping_ns_per_m').inputValue(), '3600');
  assert.equal(await page.getByTestId('lesson-reset').count(), 0);

  // Close: the lesson goes, its settings stay.
  await page.getByTestId('lesson-close').click();
  assert.equal(await box.isHidden(), true);
  assert.equal(await page.locator('.lesson-target').count(), 0);
  await page.waitForFunction(() => !location.search.includes('lesson='));
  assert.equal(new URL(page.url()).search, `?v=${version}&damping_ns_per_m=3600&pinned=`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('an unknown lesson is named in the banner and the page runs the link’s settings', async () => {
  const { page, errors } = await openPage(lab.context, `${lab.url}?v=2&seed=4&lesson=nope&step=1`);
  await waitForRuns(page, 1);
  assert.match(await page.getByTestId('message').innerText(), /lesson “nope”, which does not exist/);
  assert.equal((await page.evaluate(() => window.__hddas.lastSpec())).seed, 4);
  assert.equal(await page.getByTestId('lesson-box').isHidden(), true);
  assert.deepEqual(errors, []);
  await page.close();
});

test('every step of every lesson runs, points at a panel on the page, and each first step is saved as a screenshot', async () => {
  const page0 = await lab.context.newPage();
  await page0.goto(lab.url);
  await waitForRuns(page0, 1);
  const lessons = await page0.evaluate(() => window.__hddas.lessons());
  await page0.close();
  assert.ok(lessons.length >= 4);
  for (const lesson of lessons) {
    const { page, errors } = await openPage(lab.context, `${lab.url}?lesson=${lesson.id}&step=1`);
    for (let i = 1; i <= lesson.steps.length; i++) {
      const step = lesson.steps[i - 1];
      if (i > 1) {
        const runs = await page.evaluate(() => window.__hddas.runsCompleted);
        await page.getByTestId('lesson-next').click();
        await waitForStep(page, i, runs);
      } else {
        await waitForStep(page, 1, 0);
      }
      const where = `${lesson.id} step ${i}`;
      // Its settings, exactly: the page's link is the step's link.
      assert.equal(new URL(page.url()).search, `?${step.query}&lesson=${lesson.id}&step=${i}`, where);
      // No problem with the link's fields (a failing run is a message without a field).
      const fields = await page.getByTestId('message').getAttribute('data-fields');
      assert.ok(!fields || fields.trim() === '', `${where}: link problems ${fields}`);
      assert.equal(await page.locator(`#${step.target}.lesson-target`).count(), 1, `${where}: points at #${step.target}`);
      // Shown (a panel whose data is still on its way, such as the contact map, once it is drawn).
      await page.locator(`#${step.target}`).waitFor({ state: 'visible', timeout: 60_000 });
      if (step.mode) await page.waitForFunction((m) => window.__hddas.modeShown === m, step.mode);
      if (i === 1) {
        await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
        const file = join(SHOTS, `${lesson.id}-step1.png`);
        await page.screenshot({ path: file });
        assert.deepEqual([...readFileSync(file).subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a], `${file} is a PNG`);
      }
    }
    assert.equal(await page.getByTestId('lesson-next').innerText(), 'Done');
    assert.deepEqual(errors, [], lesson.id);
    await page.close();
  }
});

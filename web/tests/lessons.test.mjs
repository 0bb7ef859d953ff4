// Lessons: a step is a link (`lesson=…&step=…`) whose settings are a versioned share query.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { LESSONS, lessonById, lessonSuffix, settingsQuery, splitLesson, stepLink } from '../js/lessons.js';

test('four or five lessons, each with steps whose settings name their run-spec version', () => {
  assert.ok(LESSONS.length >= 4 && LESSONS.length <= 5, `${LESSONS.length} lessons`);
  assert.equal(new Set(LESSONS.map((l) => l.id)).size, LESSONS.length, 'ids are unique');
  for (const l of LESSONS) {
    assert.ok(l.steps.length >= 2, l.id);
    for (const s of l.steps) {
      assert.match(s.query, /^v=\d+(&|$)/, `${l.id}: the version comes first`);
      assert.ok(!/(^|&)(lesson|step)=/.test(s.query), `${l.id}: settings only`);
      assert.ok(s.target && s.text && s.look, `${l.id}: points somewhere and says what to look for`);
    }
  }
});

test('a bare lesson link runs its step’s settings; a link with settings keeps its own', () => {
  const bare = splitLesson('?lesson=damping&step=2');
  assert.deepEqual([bare.lesson, bare.step, bare.rest, bare.problem], ['damping', 2, '', null]);
  assert.equal(settingsQuery(bare), lessonById('damping')?.steps[1].query);
  const edited = splitLesson('?v=2&damping_ns_per_m=5000&lesson=damping&step=2');
  assert.equal(settingsQuery(edited), 'v=2&damping_ns_per_m=5000');
  const none = splitLesson('?v=2&seed=3');
  assert.deepEqual([none.lesson, settingsQuery(none)], [null, 'v=2&seed=3']);
});

test('an unknown lesson or step is named, and the page falls back to the settings or step 1', () => {
  const unknown = splitLesson('?v=2&seed=3&lesson=nope');
  assert.equal(unknown.lesson, null);
  assert.match(unknown.problem ?? '', /“nope”, which does not exist/);
  assert.equal(settingsQuery(unknown), 'v=2&seed=3');
  const far = splitLesson('?lesson=ump&step=99');
  assert.deepEqual([far.lesson, far.step], ['ump', 1]);
  assert.match(far.problem ?? '', /steps 1 to \d/);
  assert.equal(splitLesson('?lesson=ump&step=1.5').step, 1);
});

test('a step link is its settings, then lesson and step; the suffix reads back', () => {
  const l = LESSONS[0];
  const link = stepLink(l, 2);
  assert.equal(link, `?${l.steps[1].query}&lesson=${l.id}&step=2`);
  const back = splitLesson(link);
  assert.deepEqual([back.lesson, back.step, back.rest], [l.id, 2, l.steps[1].query]);
  assert.equal(lessonSuffix(null), '');
});

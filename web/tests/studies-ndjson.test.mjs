// @ts-check
// The NDJSON line reader of the Studies view: lines cut anywhere (inside a number, inside a
// multi-byte character, between \r and \n) give the same values as the whole text; a last line
// without newline counts; a line that is not JSON is an error naming its number; a Response body
// read in pieces gives the lines as they come, and an abort stops it.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { NdjsonReader, NdjsonError, readNdjson } from '../js/studies/ndjson.js';

const LINES = [
  { type: 'plan', study: 'sweep', cells: 4, query: 'study=sweep&speeds_rpm=100,400' },
  { type: 'cell', index: 2, done: 1, cells: 4, indices: { a: 0.022032470760926175 } },
  { type: 'cell', index: 0, done: 2, label: 'rotor–stator µ' },
  { type: 'done', wall_time_s: 1.93, summary: null },
];
const TEXT = LINES.map((l) => JSON.stringify(l)).join('\n') + '\n';

/** @param {string[]} pieces */
function readPieces(pieces) {
  /** @type {unknown[]} */
  const out = [];
  const r = new NdjsonReader((v) => out.push(v));
  for (const p of pieces) r.push(p);
  r.end();
  return out;
}

test('the whole text and every two-piece cut of it give the same values', () => {
  assert.deepEqual(readPieces([TEXT]), LINES);
  for (let cut = 0; cut <= TEXT.length; cut++) {
    assert.deepEqual(readPieces([TEXT.slice(0, cut), TEXT.slice(cut)]), LINES, `cut at ${cut}`);
  }
});

test('one character at a time, CRLF line ends, blank lines and no final newline', () => {
  const crlf = '\r\n' + LINES.map((l) => JSON.stringify(l)).join('\r\n\r\n');
  assert.deepEqual(readPieces([...crlf]), LINES);
});

test('a line that is not JSON is an error naming its line number', () => {
  const r = new NdjsonReader(() => {});
  r.push('{"a":1}\n');
  assert.throws(
    () => r.push('{"a":\n'),
    (e) => e instanceof NdjsonError && e.line === 2 && /line 2/.test(e.message),
  );
});

/**
 * A Response whose body is the given byte pieces, each a chunk of the stream.
 * @param {Uint8Array[]} chunks
 */
function responseOf(chunks) {
  const stream = new ReadableStream({
    start(controller) {
      for (const c of chunks) controller.enqueue(c);
      controller.close();
    },
  });
  return new Response(stream);
}

test('a response body cut inside a multi-byte character is read whole', async () => {
  const bytes = new TextEncoder().encode(TEXT);
  // "–" (U+2013) is three bytes in UTF-8: cut after its first byte.
  const at = bytes.indexOf(0xe2);
  assert.ok(at > 0);
  /** @type {unknown[]} */
  const out = [];
  await readNdjson(responseOf([bytes.slice(0, at + 1), bytes.slice(at + 1)]), (v) => out.push(v));
  assert.deepEqual(out, LINES);
});

test('an aborted read hands on no line after the abort', async () => {
  const bytes = new TextEncoder().encode(TEXT);
  const controller = new AbortController();
  /** @type {unknown[]} */
  const out = [];
  const lines = TEXT.split('\n');
  const first = new TextEncoder().encode(lines[0] + '\n');
  const rest = bytes.slice(first.length);
  /** @type {ReadableStreamDefaultController<Uint8Array> | null} */
  let ctl = null;
  const stream = new ReadableStream({
    start(c) {
      ctl = c;
      c.enqueue(first);
    },
  });
  const reading = readNdjson(new Response(stream), (v) => {
    out.push(v);
    // Abort on the first line, then let the rest arrive.
    controller.abort();
    ctl?.enqueue(rest);
    ctl?.close();
  }, controller.signal);
  await assert.rejects(reading, (e) => e instanceof Error && e.name === 'AbortError');
  assert.deepEqual(out, [LINES[0]]);
});

// @ts-check
// Newline-delimited JSON (one JSON value a line, `\n` between lines, as `GET /api/study`
// streams it): a reader that takes the body in arbitrary pieces, and the loop that feeds it a
// fetch response's body until the end or until the fetch is aborted.

/** A line that is not JSON: its number (from 1) and its text, shortened. */
export class NdjsonError extends Error {
  /**
   * @param {number} line
   * @param {string} text
   */
  constructor(line, text) {
    super(`line ${line} of the stream is not JSON: ${text.length > 80 ? text.slice(0, 80) + '…' : text}`);
    this.line = line;
  }
}

/**
 * Splits text that arrives in pieces into lines and parses each. A line may be cut anywhere
 * (within a number, within a multi-byte character when the caller decodes with
 * `TextDecoder({stream: true})`); blank lines and a `\r` before `\n` are ignored.
 */
export class NdjsonReader {
  /** @param {(value: any) => void} onValue called once per line, in order */
  constructor(onValue) {
    this.onValue = onValue;
    /** the text after the last newline */
    this.rest = '';
    /** lines read so far */
    this.lines = 0;
  }

  /** @param {string} text the next piece of the body */
  push(text) {
    let start = 0;
    const buf = this.rest + text;
    for (let nl = buf.indexOf('\n'); nl >= 0; nl = buf.indexOf('\n', start)) {
      this.line(buf.slice(start, nl));
      start = nl + 1;
    }
    this.rest = buf.slice(start);
  }

  /** The body ended: the last line may have no newline after it. */
  end() {
    const last = this.rest;
    this.rest = '';
    this.line(last);
  }

  /** @param {string} raw */
  line(raw) {
    const text = raw.endsWith('\r') ? raw.slice(0, -1) : raw;
    if (text.trim() === '') return;
    this.lines += 1;
    let value;
    try {
      value = JSON.parse(text);
    } catch {
      throw new NdjsonError(this.lines, text);
    }
    this.onValue(value);
  }
}

/**
 * Reads a response body as NDJSON, calling `onValue` per line as the bytes come. Resolves when
 * the body ends; rejects with the fetch's AbortError when its signal is aborted (no value is
 * passed on after that).
 * @param {Response} response
 * @param {(value: any) => void} onValue
 * @param {AbortSignal} [signal]
 */
export async function readNdjson(response, onValue, signal) {
  if (!response.body) throw new Error('the response has no body');
  const reader = response.body.getReader();
  const decoder = new TextDecoder();
  const lines = new NdjsonReader((v) => {
    if (!signal?.aborted) onValue(v);
  });
  try {
    for (;;) {
      const { done, value } = await reader.read();
      if (signal?.aborted) throw signal.reason ?? new DOMException('aborted', 'AbortError');
      if (done) break;
      lines.push(decoder.decode(value, { stream: true }));
    }
    lines.push(decoder.decode());
    lines.end();
  } finally {
    reader.releaseLock();
  }
}

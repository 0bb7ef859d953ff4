// @ts-check
// One study run: `GET /api/study?<query>` read as NDJSON (docs/protocol.md, "Studies"), its
// lines handed on as they come, and cancel = aborting the fetch (the server stops the study
// when the response is dropped; no line is handed on after the abort).

import { readNdjson } from './ndjson.js';

/**
 * The server's error body (`{"error": {…}}`) or a study's `error` line.
 * @typedef {{kind: string, message: string, field?: string, value?: string, allowed?: string, [k: string]: unknown}} StudyError
 */

/**
 * @typedef {object} RunHandlers
 * @property {(plan: any) => void} onPlan
 * @property {(cell: any) => void} onCell
 * @property {(done: any) => void} onDone
 * @property {(error: StudyError) => void} onError the study was refused or failed
 * @property {(position: number) => void} [onQueued] the server says the study waits for a slot
 * @property {() => void} [onCancelled] the run was cancelled by `cancel()`
 */

export class StudyRun {
  /**
   * Starts the study at once.
   * @param {string} url `api/study?…`
   * @param {RunHandlers} handlers
   */
  constructor(url, handlers) {
    this.url = url;
    this.handlers = handlers;
    this.controller = new AbortController();
    /** @type {'running' | 'done' | 'error' | 'cancelled'} */
    this.status = 'running';
    /** when the request was made, when the plan and the first cell came (performance.now() ms) */
    this.times = { startMs: performance.now(), planMs: NaN, firstCellMs: NaN, endMs: NaN };
    this.cellsSeen = 0;
    this.finished = this.run();
  }

  /** Stops the study: the fetch is aborted, no more lines are handed on. */
  cancel() {
    if (this.status !== 'running') return;
    this.status = 'cancelled';
    this.times.endMs = performance.now();
    this.controller.abort();
    this.handlers.onCancelled?.();
  }

  async run() {
    const signal = this.controller.signal;
    try {
      const res = await fetch(this.url, { signal, headers: { Accept: 'application/x-ndjson' } });
      if (!res.ok) {
        let error = /** @type {StudyError} */ ({ kind: `http-${res.status}`, message: res.statusText || `HTTP ${res.status}` });
        try {
          const body = await res.json();
          if (body && typeof body.error === 'object') error = body.error;
        } catch {
          // not JSON: keep the status line
        }
        this.fail(error);
        return;
      }
      await readNdjson(res, (line) => this.line(line), signal);
      if (this.status === 'running') this.fail({ kind: 'incomplete', message: 'the stream ended before the study was done' });
    } catch (e) {
      if (this.status === 'cancelled' || signal.aborted) return;
      this.fail({ kind: 'network', message: e instanceof Error ? e.message : String(e) });
    }
  }

  /** @param {StudyError} error */
  fail(error) {
    if (this.status !== 'running') return;
    this.status = 'error';
    this.times.endMs = performance.now();
    this.handlers.onError(error);
  }

  /** @param {any} line */
  line(line) {
    if (this.status !== 'running' || !line || typeof line !== 'object') return;
    switch (line.type) {
      case 'plan':
        this.times.planMs = performance.now();
        this.handlers.onPlan(line);
        break;
      case 'queued':
        this.handlers.onQueued?.(Number(line.position));
        break;
      case 'cell':
        if (this.cellsSeen === 0) this.times.firstCellMs = performance.now();
        this.cellsSeen += 1;
        this.handlers.onCell(line);
        break;
      case 'done':
        this.status = 'done';
        this.times.endMs = performance.now();
        this.handlers.onDone(line);
        break;
      case 'error':
        this.fail(line.error && typeof line.error === 'object' ? line.error : { kind: 'error', message: String(line.message ?? 'the study failed') });
        break;
      default:
        break;
    }
  }
}

/**
 * A server error in words, as the server puts it: the field and its allowed range first.
 * @param {StudyError} e
 */
export function errorText(e) {
  const field = e.field ? `${e.field}: ` : '';
  const value = e.value !== undefined && e.value !== null && e.value !== '' ? ` (got ${e.value})` : '';
  const allowed = e.allowed ? `; allowed: ${e.allowed}` : '';
  return `${field}${e.message}${value}${allowed}`;
}

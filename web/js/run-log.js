// @ts-check
// When each run's messages came (`state.counters.runLog`, read by the test and bench hook).

import { state } from './state.js';

/** Runs the log keeps (the oldest is dropped). */
const RUN_LOG_SIZE = 200;

/**
 * @param {number} id
 * @param {string} key
 */
export function logRun(id, key) {
  const e = state.counters.runLog.get(id);
  if (e && e[key] === undefined) e[key] = performance.now();
}

/**
 * Notes a run sent, and drops the oldest run once the log is full.
 * @param {number} id
 * @param {Record<string, number | string | boolean>} entry
 */
export function logSent(id, entry) {
  state.counters.runLog.set(id, entry);
  if (state.counters.runLog.size > RUN_LOG_SIZE) {
    const oldest = state.counters.runLog.keys().next().value;
    if (oldest !== undefined) state.counters.runLog.delete(oldest);
  }
}

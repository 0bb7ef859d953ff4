// @ts-check
// At most one call per interval while a value keeps changing, and always the last value:
// a drag sends a run immediately, then one per interval, then the final one on release.

/** @template T */
export class Throttle {
  /**
   * @param {number} intervalMs
   * @param {(value: T | undefined) => void} fn
   */
  constructor(intervalMs, fn) {
    this.intervalMs = intervalMs;
    this.fn = fn;
    this.lastAt = -Infinity;
    /** @type {ReturnType<typeof setTimeout> | null} */
    this.timer = null;
    /** @type {T | undefined} */
    this.pending = undefined;
  }

  /** @param {T} [value] */
  push(value) {
    this.pending = value;
    const wait = this.lastAt + this.intervalMs - performance.now();
    if (wait <= 0) this.fire();
    else if (this.timer === null) this.timer = setTimeout(() => this.fire(), wait);
  }

  /**
   * Sends the latest value now (the release of a drag).
   * @param {T} [value]
   */
  flush(value) {
    if (value !== undefined) this.pending = value;
    if (this.pending !== undefined) this.fire();
  }

  cancel() {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
    this.pending = undefined;
  }

  fire() {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
    const v = this.pending;
    this.pending = undefined;
    this.lastAt = performance.now();
    this.fn(v);
  }
}

// @ts-check
// The samples of one run as they arrive: one preallocated Float64Array per signal, filled
// chunk by chunk; plots view the filled prefix with subarray() so nothing is copied per frame.

export class RunBuffer {
  /**
   * @param {import('./protocol.js').Accepted} accepted the server's "accepted" message
   * @param {string[]} signalNames column order from the hello message
   */
  constructor(accepted, signalNames) {
    this.id = accepted.id;
    this.accepted = accepted;
    this.spec = accepted.spec;
    this.query = accepted.query ?? '';
    this.sampleRateHz = accepted.sample_rate_hz;
    this.totalSamples = accepted.total_samples;
    this.modes = accepted.modes ?? [];
    this.signalNames = signalNames;
    this.columns = signalNames.map(() => new Float64Array(this.totalSamples));
    this.received = 0;
    /** @type {import('./protocol.js').Result | null} the result message, once it came */
    this.result = null;
    /** @type {Record<string, string> | null} the indices' exact number texts */
    this.rawIndices = null;
    /** @type {import('./spectrum-panels.js').PreparedSpectra | null} */
    this.spectra = null;
    /** @type {import('./transmissibility-panels.js').PreparedTransmissibility | null} */
    this.transmissibility = null;
    this.startedAtMs = performance.now();
    /** @type {number | null} */
    this.firstChunkAtMs = null;
    /** @type {number | null} */
    this.doneAtMs = null;
  }

  /**
   * Copies a decoded chunk into place; chunks arrive in order but are placed by first_sample.
   * @param {import('./chunk-frame.js').Chunk} chunk
   */
  append(chunk) {
    if (this.firstChunkAtMs === null) this.firstChunkAtMs = performance.now();
    const n = Math.min(chunk.nSamples, this.totalSamples - chunk.firstSample);
    if (n <= 0) return;
    const cols = Math.min(chunk.nSignals, this.columns.length);
    for (let s = 0; s < cols; s++) {
      this.columns[s].set(n === chunk.nSamples ? chunk.columns[s] : chunk.columns[s].subarray(0, n), chunk.firstSample);
    }
    this.received = Math.max(this.received, chunk.firstSample + n);
  }

  /**
   * Filled prefix of one signal.
   * @param {string} name
   * @returns {Float64Array | null}
   */
  column(name) {
    const i = this.signalNames.indexOf(name);
    return i < 0 ? null : this.columns[i].subarray(0, this.received);
  }

  get fraction() {
    return this.totalSamples > 0 ? this.received / this.totalSamples : 0;
  }

  get durationS() {
    const d = this.spec?.duration_s;
    return typeof d === 'number' ? d : (this.totalSamples - 1) / this.sampleRateHz;
  }
}

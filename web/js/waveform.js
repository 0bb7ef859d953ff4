// @ts-check
// What a sampled waveform is like, for choosing how to show it: whether it is a steady periodic
// waveform, and its period. Pure functions, unit-tested in web/tests/waveform.test.mjs.

/**
 * The period (s) of a signal that is a steady periodic waveform after its first fifth, or null:
 * the rising crossings of ±½ RMS about its mean (a hysteresis that noise cannot trigger) must
 * come at intervals that vary by less than 10 %.
 * @param {ArrayLike<number>} y
 * @param {number} rateHz
 * @returns {number | null}
 */
export function periodicPeriod(y, rateHz) {
  const n = y.length;
  const start = Math.floor(n / 5);
  if (n - start < 16 || !(rateHz > 0)) return null;
  let mean = 0;
  for (let i = start; i < n; i++) mean += y[i];
  mean /= n - start;
  let ss = 0;
  for (let i = start; i < n; i++) ss += (y[i] - mean) ** 2;
  const rms = Math.sqrt(ss / (n - start));
  if (!(rms > 0) || !Number.isFinite(rms)) return null;
  const th = 0.5 * rms;
  let side = 0;
  /** @type {number[]} */
  const ups = [];
  for (let i = start; i < n; i++) {
    const d = y[i] - mean;
    if (side <= 0 && d > th) {
      if (side < 0) ups.push(i);
      side = 1;
    } else if (side >= 0 && d < -th) side = -1;
  }
  if (ups.length < 8) return null;
  const gaps = ups.slice(1).map((u, i) => u - ups[i]);
  const m = gaps.reduce((a, b) => a + b, 0) / gaps.length;
  const sd = Math.sqrt(gaps.reduce((a, g) => a + (g - m) ** 2, 0) / gaps.length);
  return sd / m < 0.1 ? m / rateHz : null;
}

// @ts-check
// The spread of a study over its seeds: per point, the mean of the seeds that finished and the
// band from the smallest to the largest of them (with two to five seeds a standard deviation
// says little; the band shows every seed). Non-finite values (a seed that failed) are left out
// of the point and counted.

/**
 * @typedef {object} Spread
 * @property {(number | null)[]} mean per point, null where no seed has a finite value
 * @property {(number | null)[]} lo the smallest seed's value
 * @property {(number | null)[]} hi the largest seed's value
 * @property {number[]} count how many seeds had a finite value at the point
 */

/**
 * @param {ArrayLike<number | null | undefined>[]} seeds one array per seed, all of one length
 *   (a missing seed can be an empty array: it counts nowhere)
 * @param {number} [length] points per array (default: the longest)
 * @returns {Spread}
 */
export function spread(seeds, length) {
  const n = length ?? Math.max(0, ...seeds.map((s) => s.length));
  /** @type {Spread} */
  const out = { mean: new Array(n).fill(null), lo: new Array(n).fill(null), hi: new Array(n).fill(null), count: new Array(n).fill(0) };
  for (let i = 0; i < n; i++) {
    let sum = 0;
    let k = 0;
    let lo = Infinity;
    let hi = -Infinity;
    for (const s of seeds) {
      const v = s[i];
      if (typeof v !== 'number' || !Number.isFinite(v)) continue;
      sum += v;
      k += 1;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    out.count[i] = k;
    if (k > 0) {
      out.mean[i] = sum / k;
      out.lo[i] = lo;
      out.hi[i] = hi;
    }
  }
  return out;
}

/**
 * Decibels of a power-like quantity (an ASD): 10·log10(v / ref); null for v ≤ 0 or not finite.
 * @param {number | null | undefined} v
 * @param {number} [ref]
 */
export function powerDb(v, ref = 1) {
  return typeof v === 'number' && Number.isFinite(v) && v > 0 ? 10 * Math.log10(v / ref) : null;
}

// @ts-check
// The trade-off sweep of one slider's parameter (tradeoff-panel.js draws it): its points over
// the range, each point's run query, and the cache key (the parameter and the other settings).

/** Points of a sweep. */
export const SWEEP_POINTS = 9;
/** Wait after the last change before a sweep starts (ms): a drag sends its own runs first. */
export const SWEEP_DELAY_MS = 600;

/** The indices drawn: result key and label (their display units come from the hello, units.js). */
export const TRADEOFF_INDICES = [
  { key: 'suspension_deflection_rms_m', label: 'Suspension deflection RMS' },
  { key: 'sprung_accel_rms_mps2', label: 'Body acceleration RMS' },
  { key: 'tire_dynamic_load_rms_n', label: 'Tyre dynamic load RMS' },
];

/**
 * `n` values evenly over [min, max], rounded to 3 significant digits (whole numbers for an
 * integer field), ends included.
 * @param {number} min
 * @param {number} max
 * @param {number} [n]
 * @param {boolean} [integer]
 */
export function sweepValues(min, max, n = SWEEP_POINTS, integer = false) {
  const out = [];
  for (let i = 0; i < n; i++) {
    const v = min + ((max - min) * i) / (n - 1);
    const r = v === 0 ? 0 : Number(v.toPrecision(3));
    out.push(integer ? Math.round(r) : Math.min(max, Math.max(min, r)));
  }
  return [...new Set(out)];
}

/**
 * The run query of one point: the run's query with `name` set to `value`.
 * @param {string} base the run's share query (`v=2&…`)
 * @param {string} name
 * @param {number} value
 */
export function pointQuery(base, name, value) {
  const p = new URLSearchParams(base);
  p.set(name, String(value));
  return p.toString();
}

/**
 * The cache key of a sweep: the parameter and the other settings (the run's query without it).
 * @param {string} base
 * @param {string} name
 */
export function sweepKey(base, name) {
  const p = new URLSearchParams(base);
  p.delete(name);
  return `${name}|${p.toString()}`;
}

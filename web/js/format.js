// @ts-check
// Number formatting for people, and the exact number texts of a JSON message for tests and
// for anyone comparing two runs digit by digit.

import { displayUnit, unitSuffix } from './units.js';

/**
 * Four significant digits, switching to exponent form outside 1e-3 ..< 1e5.
 * @param {number | null | undefined} v
 * @param {number} [digits]
 * @returns {string}
 */
export function formatValue(v, digits = 4) {
  if (v === null || v === undefined || Number.isNaN(v)) return '—';
  if (!Number.isFinite(v)) return v > 0 ? '∞' : '−∞';
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e-3 && a < 1e5) return trimZeros(v.toPrecision(digits)).replace('-', '−');
  const [m, e] = v.toExponential(digits - 1).split('e');
  return `${trimZeros(m).replace('-', '−')}×10${superscript(Number(e))}`;
}

/**
 * Tick label of a log axis: plain numbers near 1, powers of ten far from it.
 * @param {number | null | undefined} v
 * @returns {string | null}
 */
export function formatLogTick(v) {
  if (v === null || v === undefined) return null;
  if (v >= 1e-3 && v < 1e4) return String(+v.toPrecision(6));
  const e = Math.round(Math.log10(v));
  const m = v / Math.pow(10, e);
  return Math.abs(m - 1) < 1e-9 ? `10${superscript(e)}` : `${+m.toPrecision(3)}×10${superscript(e)}`;
}

/** @type {Record<string, string>} */
const SUPERSCRIPT = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
/** @param {number} n */
function superscript(n) {
  return String(n).replace(/[-0-9]/g, (c) => SUPERSCRIPT[c]);
}

/**
 * Relative change a → b in percent, signed, or null when a is zero.
 * @param {unknown} b
 * @param {unknown} a
 * @returns {number | null}
 */
export function relativeChangePercent(b, a) {
  if (typeof a !== 'number' || typeof b !== 'number' || a === 0) return null;
  return ((b - a) / Math.abs(a)) * 100;
}

/** @param {number | null} p */
export function formatPercent(p) {
  if (p === null || !Number.isFinite(p)) return '—';
  const sign = p > 0 ? '+' : p < 0 ? '−' : '±';
  const a = Math.abs(p);
  return `${sign}${a >= 10 ? a.toFixed(1) : a >= 0.01 ? a.toFixed(2) : a.toExponential(1)} %`;
}

/** @param {string} s */
function trimZeros(s) {
  return s.includes('.') && !s.includes('e') ? s.replace(/\.?0+$/, '') : s;
}

/**
 * The number texts of the members of a flat JSON object inside a message, exactly as the
 * server wrote them (serde_json prints the shortest text that round-trips the f64).
 * @param {string} text the whole JSON message
 * @param {string} key the member that holds the object, e.g. "indices"
 * @returns {Record<string, string>} member name → number text (or "null")
 */
export function rawNumberMembers(text, key) {
  /** @type {Record<string, string>} */
  const out = {};
  const start = text.indexOf(`"${key}":`);
  if (start < 0) return out;
  const open = text.indexOf('{', start);
  const close = text.indexOf('}', open);
  if (open < 0 || close < 0) return out;
  const body = text.slice(open + 1, close);
  const member = /"((?:[^"\\]|\\.)*)"\s*:\s*(-?(?:\d+)(?:\.\d+)?(?:[eE][+-]?\d+)?|null)/g;
  for (const m of body.matchAll(member)) out[m[1]] = m[2];
  return out;
}

/**
 * A curve's legend label: the signal's human label and its display unit (units.js), e.g. "Body
 * acceleration (m/s²)", "Suspension deflection, run A (mm)". The label comes from
 * `hello.signals`; the signal's name stands in only when the server gave no label.
 * @param {{label?: string} | undefined} info the signal's entry in `hello.signals`
 * @param {string} name the signal's name
 * @param {string} [run] which run the curve is ("this run", "run A"), empty for none
 */
export function seriesLabel(info, name, run = '') {
  return `${info?.label ?? name}${run ? `, ${run}` : ''}${unitSuffix(displayUnit(name))}`;
}

/**
 * Root mean square of `y` from index `from` on, about zero (what the indices call RMS); NaN for
 * no samples.
 * @param {ArrayLike<number> | null | undefined} y
 * @param {number} [from]
 */
export function rmsFrom(y, from = 0) {
  if (!y) return NaN;
  const start = Math.max(0, Math.min(y.length, Math.floor(from)));
  let ss = 0;
  let n = 0;
  for (let i = start; i < y.length; i++) {
    const v = y[i];
    if (Number.isFinite(v)) {
      ss += v * v;
      n++;
    }
  }
  return n > 0 ? Math.sqrt(ss / n) : NaN;
}

/**
 * "RMS 3.214 mm" in the display unit.
 * @param {number} rms in the signal's SI unit
 * @param {{factor: number, unit: string}} disp from units.js's displayUnit
 */
export function describeRms(rms, disp) {
  const unit = disp.unit && disp.unit !== '–' ? ` ${disp.unit}` : '';
  return Number.isFinite(rms) ? `RMS ${formatValue(rms * disp.factor)}${unit}` : 'RMS not available';
}

/**
 * A row of the run-outcome table in words: the member's label as the server names it in
 * `hello.outcome`, its display unit (units.js) and its value in that unit ("Largest
 * |eccentricity|", "mm", "1.039"). A member the server did not describe shows its name and no unit.
 * @param {string} key e.g. `eccentricity_max_abs_m`
 * @param {unknown} value
 * @param {import('./protocol.js').OutcomeInfo | undefined} info
 * @returns {{label: string, unit: string, text: string}}
 */
export function outcomeRow(key, value, info) {
  const disp = displayUnit(key);
  const text =
    typeof value === 'number' ? formatValue(value * disp.factor, 6) : typeof value === 'boolean' ? (value ? 'yes' : 'no') : JSON.stringify(value);
  return { label: info?.label ?? key, unit: info?.unit ? disp.unit : '', text };
}

/**
 * What a damped mode does, for the modes table: its damped frequency in Hz ("1.07"), or
 * "overdamped (τ₁ = 0.0040 s, τ₂ = 0.40 s)" when its roots are real (it has no damped
 * frequency), then "· merged with wheel hop" when its motion has merged with other modes.
 * @param {import('./protocol.js').Mode} m
 * @returns {string}
 */
export function modeMotionText(m) {
  const taus = m.time_constants_s;
  /** @param {number} t time constant (s) */
  const tau = (t) => `${formatValue(t, 2)} s`;
  const motion =
    m.kind === 'overdamped' && Array.isArray(taus)
      ? `overdamped (τ₁ = ${tau(taus[0])}, τ₂ = ${tau(taus[1])})`
      : typeof m.damped_frequency_hz === 'number'
        ? m.damped_frequency_hz.toFixed(2)
        : '—';
  const merged = m.merged_with ?? [];
  return merged.length ? `${motion} · merged with ${merged.join(' and ')}` : motion;
}

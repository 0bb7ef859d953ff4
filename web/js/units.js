// @ts-check
// Display units: the unit a person reads a quantity in (mm for a length in metres) and the
// factor from its SI value. The server defines them once, beside each signal in core's
// `signals!` table, and sends them in `hello.signals`, `hello.indices` and `hello.outcome`
// (`display_unit`, `display_factor`); the page defines no conversion of its own. Every plot,
// tooltip, legend, table and export of the page draws its numbers through `displayUnit`, so
// that each number is in the unit its axis or header names.
//
//   setDisplayUnits(hello)                    once, when the hello arrives (main.js)
//   displayUnit('eccentricity_m')             → {factor: 1e3, unit: 'mm', si: 'm'}
//   displayUnit('suspension_deflection_rms_m') → {factor: 1e3, unit: 'mm', si: 'm'} (an index)
//   toDisplay(0.0001, 'eccentricity_m')       → 0.1
//   unitSuffix(displayUnit(name))             → ' (mm)', '' for no unit

/**
 * A quantity's display unit: value in `unit` = SI value × `factor`; `si` is the SI unit.
 * @typedef {{factor: number, unit: string, si: string}} Display
 */

/**
 * What a hello list entry says about its unit (`hello.signals[]`, `hello.indices[]`,
 * `hello.outcome[]`).
 * @typedef {{name: string, unit?: string, display_unit?: string, display_factor?: number}} UnitInfo
 */

/** @type {Map<string, Display>} */
const known = new Map();

/** A quantity the server did not describe: its numbers as they come, no unit named. */
const UNKNOWN = Object.freeze({ factor: 1, unit: '', si: '' });

/**
 * Takes the display units of every signal, index and outcome member of a hello message (the
 * earlier ones are forgotten). An entry without `display_unit` (an older server) shows its
 * SI unit with factor 1.
 * @param {{signals?: UnitInfo[], indices?: UnitInfo[], outcome?: UnitInfo[]}} hello
 */
export function setDisplayUnits(hello) {
  known.clear();
  for (const list of [hello.signals, hello.indices, hello.outcome]) {
    for (const q of list ?? []) {
      const si = q.unit ?? '';
      const factor = typeof q.display_factor === 'number' && Number.isFinite(q.display_factor) ? q.display_factor : 1;
      known.set(q.name, { factor, unit: q.display_unit ?? si, si });
    }
  }
}

/**
 * The display unit of a signal, index or outcome member, by its name as the server sends it
 * (`eccentricity_m`, `suspension_deflection_rms_m`, `eccentricity_max_abs_m`); factor 1 and no
 * unit for a name the hello did not list.
 * @param {string | undefined} name
 * @returns {Display}
 */
export function displayUnit(name) {
  return (name !== undefined && known.get(name)) || UNKNOWN;
}

/**
 * The display unit of the quantities whose SI unit is `si` ("m" → mm), as the hello's signals
 * give it (core's `Signal::display_of_unit`: every signal of one SI unit has the same display
 * unit): for a study's result, which names its unit but is not a signal. Factor 1 and the SI
 * unit itself where no signal of that unit was sent.
 * @param {string} si
 * @returns {Display}
 */
export function displayOfUnit(si) {
  for (const d of known.values()) if (d.si === si && si !== '') return d;
  return { factor: 1, unit: si, si };
}

/**
 * An SI value in the named quantity's display unit (null and non-numbers as null).
 * @param {number | null | undefined} v
 * @param {string} name
 * @returns {number | null}
 */
export function toDisplay(v, name) {
  return typeof v === 'number' ? v * displayUnit(name).factor : null;
}

/**
 * The samples of a column in a display unit: the column itself when the factor is 1, else a
 * scaled copy (into `into` when it has the right length, so that a redraw allocates nothing).
 * Gaps (null) stay gaps.
 * @param {ArrayLike<number | null>} values SI values
 * @param {number} factor
 * @param {Float64Array | (number | null)[]} [into]
 * @returns {ArrayLike<number | null>}
 */
export function scaleColumn(values, factor, into) {
  if (factor === 1) return values;
  if (values instanceof Float64Array) {
    const out = into instanceof Float64Array && into.length === values.length ? into : new Float64Array(values.length);
    for (let i = 0; i < values.length; i++) out[i] = values[i] * factor;
    return out;
  }
  /** @type {(number | null)[]} */
  const out = Array.isArray(into) && into.length === values.length ? into : new Array(values.length);
  for (let i = 0; i < values.length; i++) {
    const v = values[i];
    out[i] = v == null ? null : v * factor;
  }
  return out;
}

/**
 * " (mm)" after a label, nothing for a quantity without a unit.
 * @param {Display} disp
 */
export function unitSuffix(disp) {
  return disp.unit ? ` (${disp.unit})` : '';
}

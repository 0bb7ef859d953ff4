// @ts-check
// The "fixed y-axis" option of a study's figure: the y range of every plot either follows the
// data (auto), stays where it was when the option was set (locked: the axes no longer jump as
// cells arrive), or is the range the user typed. One instance per figure; each plot asks it for
// its range through its y scale's `range` function.

/** @typedef {'auto' | 'lock' | 'typed'} YMode */

export class YAxisFix {
  constructor() {
    /** @type {YMode} */
    this.mode = 'auto';
    /** @type {[number, number] | null} */
    this.typed = null;
    /** the range each plot had when it was locked, by plot id */
    /** @type {Map<string, [number, number]>} */
    this.locked = new Map();
    /** the last range each plot showed, by plot id */
    /** @type {Map<string, [number, number]>} */
    this.last = new Map();
  }

  /**
   * @param {YMode} mode
   * @param {[number, number] | null} [typed] for 'typed': [min, max], min < max
   */
  set(mode, typed = null) {
    this.mode = mode;
    this.typed = typed;
    this.locked = mode === 'lock' ? new Map(this.last) : new Map();
  }

  /**
   * A plot's y range: `auto` is the range the data alone would get.
   * @param {string} id the plot
   * @param {[number, number]} auto
   * @param {{log?: boolean}} [options] a log axis ignores a typed range that is not positive
   * @returns {[number, number]}
   */
  range(id, auto, options = {}) {
    /** @type {[number, number]} */
    let r = auto;
    if (this.mode === 'typed' && this.typed && !(options.log && this.typed[0] <= 0)) r = this.typed;
    else if (this.mode === 'lock') {
      const held = this.locked.get(id);
      if (held) r = held;
      else this.locked.set(id, auto);
    }
    this.last.set(id, r);
    return r;
  }
}

/**
 * Reads "min, max" as typed into the range box.
 * @param {string} text
 * @returns {{range: [number, number]} | {error: string}}
 */
export function parseRange(text) {
  const parts = text.split(/[,;\s]+/).filter(Boolean).map(Number);
  if (parts.length !== 2 || !parts.every(Number.isFinite)) return { error: 'type two numbers, min and max (e.g. 0, 2)' };
  if (!(parts[0] < parts[1])) return { error: 'the first number (min) must be smaller than the second (max)' };
  return { range: [parts[0], parts[1]] };
}

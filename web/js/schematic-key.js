// @ts-check
// The key of the schematic: every symbol and colour it draws, in words
// (the equations: docs/model.md, docs/model/linear-model.md).

/**
 * One entry of the key: the swatch's class (a coloured mark, or none), the symbol as drawn,
 * what it is.
 * @typedef {{swatch: string, symbol: string, text: string}} KeyEntry
 */

/** @type {KeyEntry[]} */
export const SCHEMATIC_KEY = [
  { swatch: 'key-body', symbol: 'm_s, z_s', text: 'body (sprung mass) and its displacement from static equilibrium' },
  { swatch: 'key-air', symbol: 'k', text: 'air spring, linear stiffness k = k₁ + k₂ at design height (the run uses the nonlinear polytropic spring)' },
  { swatch: 'key-damper', symbol: 'c', text: 'suspension damper' },
  { swatch: 'key-stator', symbol: 'm_st, z_st', text: 'stator with the axle (fixed to the suspension), and its displacement' },
  { swatch: 'key-bearing', symbol: 'k_b', text: 'wheel bearing between stator and rotor (the balls round the axle)' },
  { swatch: 'key-rotor', symbol: 'm_r, z_r', text: 'outer rotor with rim and tyre, and its displacement' },
  { swatch: 'mag-n', symbol: 'N', text: 'rotor magnet, north pole facing the air gap' },
  { swatch: 'mag-s', symbol: 'S', text: 'rotor magnet, south pole facing the air gap' },
  { swatch: 'key-gap', symbol: 'g', text: 'air gap between the stator and the magnets (drawn as the white ring)' },
  { swatch: 'key-ecc', symbol: 'e', text: 'eccentricity e = e₀ + z_st − z_r: how far the stator’s centre sits above the rotor’s (red dot); e₀ is the assembly eccentricity' },
  { swatch: 'key-gauge', symbol: 'e/g', text: 'eccentricity as a share of the air gap: at 100 % the stator touches the magnets' },
  { swatch: 'key-ump', symbol: 'F_ump', text: 'unbalanced magnetic pull on the stator, towards the narrowest gap; the arrow’s length is in proportion to its value (longest: the largest pull shown)' },
  { swatch: 'key-tyre', symbol: 'k_t', text: 'tyre’s vertical stiffness' },
  { swatch: 'key-road', symbol: 'q', text: 'road height under the tyre (the road ahead scrolls past at the run’s speed)' },
];

/**
 * Fills `root` with the key as a description list.
 * @param {HTMLElement} root
 */
export function buildSchematicKey(root) {
  const dl = document.createElement('dl');
  dl.className = 'schematic-key';
  for (const e of SCHEMATIC_KEY) {
    const dt = document.createElement('dt');
    const sw = document.createElement('span');
    sw.className = `key-swatch ${e.swatch}`;
    const sym = document.createElement('span');
    sym.className = 'key-symbol';
    sym.textContent = e.symbol;
    dt.append(sw, sym);
    const dd = document.createElement('dd');
    dd.textContent = e.text;
    dl.append(dt, dd);
  }
  root.replaceChildren(dl);
}

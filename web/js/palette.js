// @ts-check
// Colours shared by the plots, the schematic and the legend (kept in step with style.css).

export const SERIES_COLORS = ['#1f5fbf', '#c0392b', '#1e8449', '#8e44ad', '#b9770e'];
export const PINNED_COLOR = '#8a8f98';
export const PINNED_DASH = [5, 3];

/** @type {Record<string, string>} */
export const MODE_COLORS = {
  body: '#d35400',
  'wheel hop': '#16a085',
  'rotor–stator': '#8e44ad',
};

/** @param {string} name a mode's name */
export function modeColor(name) {
  return MODE_COLORS[name] ?? MODE_COLORS[String(name).replace('-', '–')] ?? '#555';
}

/**
 * CSS class of a mode's swatch: "wheel hop" → "mode-wheel-hop".
 * @param {string} name
 */
export function modeClass(name) {
  return 'mode-' + String(name).toLowerCase().replace(/[^a-z]+/g, '-');
}

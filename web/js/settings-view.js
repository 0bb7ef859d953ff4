// @ts-check
// What the page shows of the settings beside the controls: the share link's box, the run's
// downloads, the Rerun buttons, the contact map around them, the preset they equal, the fields
// a link set that have no control.

import { parseLink, runQuery, shownPreset } from './share-link.js';
import { MAP_AXES } from './contact-map.js';
import { setText, setProp, setAttr } from './dom-write.js';
import { state } from './state.js';
import { $, $as, parts, schema, studiesActive, view } from './page-parts.js';
import { pinnedValues, shareUrl } from './url-sync.js';

/** @typedef {import('./run-spec.js').SpecSchema} SpecSchema */

/** Shows the settings as they are now beside the controls (called on every input event of a drag). */
export function refreshSettingsView() {
  const spec = schema();
  const v = view();
  parts.teaching?.onSettings();
  const q = runQuery(spec, state.values);
  setProp($as('share-url', HTMLInputElement), 'value', shareUrl());
  setAttr($('csv-link'), 'href', `api/run.csv?${q}`);
  setAttr($('json-link'), 'href', `api/run?${q}`);
  const pinned = pinnedValues();
  v.rerun.update(spec.version, spec.query(state.values), pinned ? spec.query(pinned) : null);
  const others = new Map([...state.values].filter(([k]) => !MAP_AXES.includes(k)));
  parts.studies?.refreshBase();
  if (!studiesActive()) parts.contactMap?.show(runQuery(spec, others), spec.numberOf(state.values, 'speed_rpm', NaN), String(spec.valueOf(state.values, 'road_class') ?? ''));
  const pairs = spec.query(state.values);
  const presets = presetPairs(spec);
  const chosen = shownPreset(presets, pairs, state.pickedPreset);
  const preset = chosen ? presets.find((p) => p.name === chosen.name) : undefined;
  setProp($as('preset', HTMLSelectElement), 'value', preset ? preset.name : '');
  setText(
    $('preset-description'),
    preset ? preset.description + (chosen?.same.length ? ` (the same settings as ${chosen.same.join(', ')})` : '') : '',
  );
  const shown = new Set(v.controls.names());
  const extra = [...state.values].filter(([k]) => !shown.has(k));
  setText(
    $('extra-fields'),
    extra.length
      ? 'Also set by the link: ' + extra.map(([k, value]) => `${spec.field(k)?.label ?? k} = ${value}${unitSuffix(k)}`).join(', ')
      : '',
  );
}

/** @type {(import('./protocol.js').Preset & {pairs: string})[] | null} the presets with their share pairs, read once */
let presetsRead = null;

/**
 * The presets with their share pairs (refreshSettingsView runs on every input event of a drag).
 * @param {SpecSchema} spec
 */
function presetPairs(spec) {
  presetsRead ??= (state.hello?.presets ?? []).map((p) => ({ ...p, pairs: spec.query(parseLink(spec, p.query ?? '').values) }));
  return presetsRead;
}

/** @param {string} field */
function unitSuffix(field) {
  const unit = state.schema?.field(field)?.unit;
  return unit ? ' ' + unit : '';
}

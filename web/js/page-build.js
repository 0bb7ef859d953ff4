// @ts-check
// Building the page from the server's hello: the controls, panels, table and schematic, the
// presets, the buttons (pin, copy link, y lock, the animation's), the contact map and the
// Studies view, each wired to what it drives.

import { parseLink, linkQuery, runQuery, describeLink } from './share-link.js';
import { Controls } from './controls.js';
import { TimePanels } from './time-panels.js';
import { SpectrumPanels } from './spectrum-panels.js';
import { TransmissibilityPanels } from './transmissibility-panels.js';
import { IndexTable } from './index-table.js';
import { Schematic } from './schematic.js';
import { Throttle } from './throttle.js';
import { formatValue } from './format.js';
import { RerunButtons } from './rerun-buttons.js';
import { ContactMap } from './contact-map.js';
import { setText } from './dom-write.js';
import { mountStudies } from './studies/studies-page.js';
import { state } from './state.js';
import { $, $as, parts } from './page-parts.js';
import { commitUrl, copyLink, pinnedValues } from './url-sync.js';
import { refreshSettingsView } from './settings-view.js';
import { showMessages } from './page-status.js';
import { pin, unpin } from './pinning.js';
import { deferRuns, sendDragRun, sendRun, startDeferredRuns } from './run-flow.js';
import { onControl } from './settings-input.js';
import { startRedrawLoop } from './redraw-loop.js';

/** @typedef {import('./state.js').View} View */
/** @typedef {import('./run-spec.js').SpecSchema} SpecSchema */
/** @typedef {import('./protocol.js').Hello} Hello */

/** Shortest gap between two runs sent while a slider is dragged (ms). */
const DRAG_INTERVAL_MS = 120;

/**
 * Builds the controls, panels and table from the hello message.
 * @param {Hello} hello
 * @param {SpecSchema} spec
 * @returns {View}
 */
export function buildPage(hello, spec) {
  const signals = hello.signals ?? [];
  const panels = hello.panels ?? { time: [], spectra: [], transmissibility: { inputs: [], outputs: [] } };
  const none = new Map();
  const schematic = new Schematic($('schematic'), {
    rollingRadiusM: spec.numberOf(none, 'vehicle.rolling_radius_m', 0.27),
    airGapM: spec.numberOf(none, 'motor.air_gap_m', 0.002),
  });
  schematic.onScale = (motion, ecc) => {
    setText(
      $('anim-scale'),
      `Drawing: wheel to scale; vertical motions ×${formatValue(motion)}; ` +
        `stator offset ×${formatValue(ecc)} against the drawn air gap (the stator would touch the magnets at e = g).`,
    );
  };
  schematic.onTime = (t, avail, total) => setText($('anim-time'), `t = ${t.toFixed(2)} s / ${total.toFixed(1)} s`);
  /** @type {View} */
  const v = {
    controls: new Controls(
      $('controls'),
      spec,
      onControl,
      (error) => {
        state.inputError = error;
        showMessages();
      },
      $('advanced'),
    ),
    timePanels: new TimePanels($('time-panels'), signals, panels.time ?? []),
    spectra: new SpectrumPanels($('spectrum-panels'), signals, panels.spectra ?? []),
    transmissibility: new TransmissibilityPanels($('transmissibility-panels'), signals, panels.transmissibility ?? { inputs: [], outputs: [] }),
    table: new IndexTable($as('indices', HTMLTableElement), hello.indices ?? []),
    schematic,
    throttle: new Throttle(DRAG_INTERVAL_MS, sendDragRun),
    rerun: new RerunButtons(hello.rerun, {
      link: $as('rrd-link', HTMLAnchorElement),
      send: $as('rerun-send', HTMLButtonElement),
      feedback: $('rerun-feedback'),
    }),
  };

  const presetSel = $as('preset', HTMLSelectElement);
  for (const p of hello.presets ?? []) {
    const opt = document.createElement('option');
    opt.value = p.name;
    opt.textContent = p.name;
    opt.title = p.description;
    presetSel.appendChild(opt);
  }
  presetSel.addEventListener('change', () => {
    const p = (hello.presets ?? []).find((x) => x.name === presetSel.value);
    if (!p) return;
    const link = parseLink(spec, p.query ?? '');
    state.pickedPreset = p.name;
    state.values = link.values;
    state.linkNotes = describeLink(spec, link);
    state.restoring = null;
    commitUrl(true);
    v.controls.setValues(state.values);
    refreshSettingsView();
    showMessages();
    sendRun();
  });

  $('pin').addEventListener('click', pin);
  $('unpin').addEventListener('click', unpin);
  $('copy-link').addEventListener('click', copyLink);
  const yLock = $as('y-lock', HTMLInputElement);
  yLock.addEventListener('change', () => {
    v.timePanels.setYLock(yLock.checked);
    v.spectra.setYLock(yLock.checked);
    v.transmissibility.setYLock(yLock.checked);
  });
  const play = $('anim-play');
  play.textContent = schematic.playing ? 'Pause' : 'Play';
  schematic.onPlaying = (playing) => (play.textContent = playing ? 'Pause' : 'Play');
  play.addEventListener('click', () => schematic.setPlaying(!schematic.playing));
  const speed = $as('anim-speed', HTMLSelectElement);
  speed.addEventListener('change', () => schematic.setSpeed(Number(speed.value)));
  schematic.setSpeed(Number(speed.value));
  parts.contactMap = new ContactMap($('contact-map'), $('contact-map-status'));
  // --- studies view ---
  parts.studies = mountStudies({
    indices: hello.indices ?? [],
    baseQuery: () => runQuery(spec, state.values),
    baseSummary: () => {
      const pairs = spec.query(state.values);
      return pairs ? decodeURIComponent(pairs).replaceAll('&', ', ') : `the defaults of run-spec version ${spec.version}`;
    },
    runLink: () => `?${linkQuery(spec, state.values, pinnedValues())}`,
    setBase: (specQuery) => {
      const link = parseLink(spec, `?${specQuery}`);
      state.values = link.values;
      state.linkNotes = describeLink(spec, link);
      v.controls.setValues(state.values);
      refreshSettingsView();
      showMessages();
      deferRuns();
    },
    onRunViewShown: () => {
      refreshSettingsView();
      startDeferredRuns();
    },
  });
  startRedrawLoop();
  return v;
}

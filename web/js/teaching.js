// @ts-check
// The teaching layer of the Run view, wired to the page: the schematic's key, modes shown
// moving (mode-picker.js), lessons (lessons.js, lesson-panel.js). main.js builds it once with
// the page, reads page links through it (a lesson's `lesson=…&step=…` pairs are not run-spec
// fields) and tells it of each location and result.

import { ModePicker } from './mode-picker.js';
import { buildSchematicKey } from './schematic-key.js';
import { LessonPanel } from './lesson-panel.js';
import { Notes, runViewNotes } from './notes.js';
import { ExportBars } from './export-bars.js';
import { downloadName } from './plot-export.js';
import { HistoryPanel } from './history-panel.js';
import { FrfPanel } from './frf-panel.js';
import { TradeoffPanel } from './tradeoff-panel.js';
import { LESSONS, lessonById, lessonSuffix, settingsQuery, splitLesson } from './lessons.js';
import { parseLink, linkQuery } from './share-link.js';
import { state } from './state.js';

/** The lesson step the page's link opens, null when none. @type {{lesson: string, step: number} | null} */
let openLesson = null;
/** What was wrong with the link's lesson pairs, if anything. @type {string | null} */
let lessonProblem = null;

/**
 * Reads the lesson a page link opens (it becomes the open lesson) and returns the settings
 * part of the link, for share-link.js: the link's own pairs, or a bare lesson link's step's.
 * @param {string} search location.search
 */
export function openLessonAt(search) {
  const loc = splitLesson(search);
  openLesson = loc.lesson ? { lesson: loc.lesson, step: loc.step } : null;
  lessonProblem = loc.problem;
  return settingsQuery(loc);
}

/**
 * The settings part of a page link (without touching the open lesson).
 * @param {string} search
 */
export function settingsOf(search) {
  return settingsQuery(splitLesson(search));
}

/** What the page's links end with while a lesson is open (`&lesson=…&step=…`), or ''. */
export function pageSuffix() {
  return lessonSuffix(openLesson);
}

/** The message lines about the link's lesson pairs (an unknown lesson or step). */
export function lessonNotes() {
  return lessonProblem ? [{ field: 'lesson', text: lessonProblem }] : [];
}

/** @typedef {import('./state.js').View} View */
/** @typedef {import('./run-spec.js').SpecSchema} SpecSchema */
/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */

/**
 * @typedef {object} Teaching
 * @property {(run: RunBuffer) => void} onResult a run's result is shown
 * @property {() => void} onModesTable the modes table was rebuilt
 * @property {() => void} onLocation the page read its link (load, back/forward, a step opened)
 * @property {() => void} onSettings the settings changed (the lesson box says when they leave the step's)
 */

/**
 * What the page does for the teaching layer.
 * @typedef {object} PageActions
 * @property {(search: string) => void} open opens a page link as a new history entry and runs it
 * @property {() => void} rewriteUrl writes the page's link again (after the lesson closed)
 * @property {() => string} linkQuery the page's current share query (settings and pinned A, no lesson)
 */

/**
 * @template {Element} T
 * @param {string} id
 * @param {{new (...args: any[]): T}} type
 * @returns {T}
 */
function byId(id, type) {
  const el = document.getElementById(id);
  if (!(el instanceof type)) throw new Error(`#${id} is missing or not a ${type.name}`);
  return el;
}

/**
 * A table of the page that stays the same element, as an export source.
 * @param {string} id
 * @param {string} title
 * @returns {import('./export-bars.js').TableSource}
 */
function tableOf(id, title) {
  const table = byId(id, HTMLTableElement);
  return { id, title, anchor: table, find: () => table };
}

/**
 * Builds the teaching layer over the page's view.
 * @param {object} hook the page's test hook (`window.__hddas`): gets `modeShown`, `lesson`, `lessons`
 * @param {View} view
 * @param {SpecSchema} schema
 * @param {PageActions} page
 * @returns {Teaching}
 */
export function buildTeaching(hook, view, schema, page) {
  buildSchematicKey(byId('schematic-key', HTMLElement));
  const picker = new ModePicker(view.schematic, {
    table: byId('modes', HTMLTableElement),
    grids: [byId('spectrum-panels', HTMLElement), byId('transmissibility-panels', HTMLElement)],
    plots: () => [...view.spectra.plots(), ...view.transmissibility.plots()],
    box: byId('mode-anim', HTMLElement),
    text: byId('mode-anim-text', HTMLElement),
    stop: byId('mode-stop', HTMLButtonElement),
    run: () => state.lastDone?.run ?? null,
    defaultGapM: schema.numberOf(new Map(), 'motor.air_gap_m', 0.002),
    runOnly: [byId('anim-scale', HTMLElement), byId('anim-time', HTMLElement)],
  });
  Object.defineProperty(hook, 'modeShown', { get: () => picker.shown, enumerable: true });
  const exports = new ExportBars({
    grids: [
      byId('time-panels', HTMLElement),
      byId('spectrum-panels', HTMLElement),
      byId('transmissibility-panels', HTMLElement),
      byId('frf-plots', HTMLElement),
      byId('history-card', HTMLElement),
      byId('tradeoff-plots', HTMLElement),
    ],
    plots: () => [
      ...view.timePanels.plots(),
      ...view.spectra.plots(),
      ...view.transmissibility.plots(),
      ...frf.charts,
      ...(history.plot ? [history.plot] : []),
      ...tradeoff.charts,
    ],
    schematicCard: /** @type {HTMLElement} */ (byId('schematic', HTMLElement).closest('.card') ?? byId('schematic', HTMLElement)),
    run: () => state.lastDone?.run ?? null,
    tables: [
      tableOf('indices', 'Evaluation indices'),
      tableOf('modes', 'Modes of the linearised model'),
      {
        id: 'contact-map',
        title: 'Where the rotor touches the stator: contact time (s) by motor speed and road class',
        anchor: byId('contact-map', HTMLElement),
        find: () => byId('contact-map', HTMLElement).querySelector('table'),
      },
    ],
  });
  Object.defineProperty(hook, 'lastExport', { get: () => exports.lastSaved, enumerable: true });
  const history = new HistoryPanel(
    {
      list: byId('history-list', HTMLElement),
      kind: byId('history-kind', HTMLSelectElement),
      signal: byId('history-signal', HTMLSelectElement),
      plot: byId('history-plot', HTMLElement),
      status: byId('history-status', HTMLElement),
    },
    state.hello?.signals ?? [],
    (state.hello?.panels.spectra ?? []).flatMap((p) => p.signals),
  );
  Object.defineProperty(hook, 'history', { value: () => history.describe(), enumerable: true });
  const frf = new FrfPanel(
    {
      details: byId('frf-details', HTMLDetailsElement),
      input: byId('frf-input', HTMLSelectElement),
      output: byId('frf-output', HTMLSelectElement),
      plots: byId('frf-plots', HTMLElement),
      status: byId('frf-status', HTMLElement),
    },
    state.hello?.panels.transmissibility ?? { inputs: [], outputs: [] },
    state.hello?.signals ?? [],
    () => state.lastDone?.run.query ?? null,
  );
  Object.defineProperty(hook, 'frf', { value: () => frf.describe(), enumerable: true });
  const tradeoff = new TradeoffPanel(
    {
      root: byId('tradeoff-plots', HTMLElement),
      title: byId('tradeoff-title', HTMLElement),
      status: byId('tradeoff-status', HTMLElement),
      controls: byId('controls', HTMLElement),
    },
    (state.hello?.schema.fields ?? []).filter((f) => f.control === 'slider'),
    () => (state.lastDone ? { query: state.lastDone.run.query, values: state.values } : null),
    (q) => schema.toSpecJson(parseLink(schema, q).values),
  );
  Object.defineProperty(hook, 'tradeoff', { value: () => tradeoff.describe(), enumerable: true });
  const notes = new Notes(runViewNotes((state.hello?.schema.fields ?? []).filter((f) => f.control)));
  const lessons = new LessonPanel(
    { box: byId('lesson-box', HTMLElement), select: byId('lesson-select', HTMLSelectElement) },
    {
      open: page.open,
      close: () => {
        openLesson = null;
        lessonProblem = null;
        lastStep = null;
        page.rewriteUrl();
        lessons.show(null, false);
      },
    },
  );
  /** The step's mode to show once its run is done, and whether its panel is still to be scrolled to. */
  let pendingMode = /** @type {string | null} */ (null);
  let revealPending = false;
  /** The step the last location opened ("lesson step"), to tell a new step from the same one. */
  let lastStep = /** @type {string | null} */ (null);
  /** The open step's settings as the page writes them (to tell when the user changed them). */
  const stepQuery = () => {
    const l = openLesson ? lessonById(openLesson.lesson) : null;
    if (!l || !openLesson) return null;
    const link = parseLink(schema, l.steps[openLesson.step - 1].query);
    return linkQuery(schema, link.values, link.pinned);
  };
  const showLesson = () => {
    const q = stepQuery();
    lessons.show(openLesson, q !== null && q !== page.linkQuery());
  };
  Object.defineProperty(hook, 'lesson', { get: () => (openLesson ? { ...openLesson, target: lessons.target?.id ?? null } : null), enumerable: true });
  Object.defineProperty(hook, 'lessons', { value: () => LESSONS.map((l) => ({ id: l.id, title: l.title, steps: l.steps.map((st) => ({ ...st })) })), enumerable: true });
  return {
    onResult: (run) => {
      picker.refresh();
      notes.update(run);
      frf.refresh();
      if (tradeoff.field !== null) tradeoff.schedule();
      // The history keeps committed runs: a drag's intermediate runs are not its entries.
      if (state.counters.runLog.get(run.id)?.committed !== false) history.add(run);
      if (pendingMode !== null) {
        picker.pick(pendingMode);
        pendingMode = null;
      }
      if (revealPending) {
        revealPending = false;
        lessons.reveal();
      }
    },
    onModesTable: () => picker.decorateRows(),
    onLocation: () => {
      showLesson();
      const now = openLesson ? `${openLesson.lesson} ${openLesson.step}` : null;
      const before = lastStep;
      lastStep = now;
      if (now !== null && now !== before) {
        const l = lessonById(openLesson?.lesson ?? null);
        pendingMode = l && openLesson ? (l.steps[openLesson.step - 1].mode ?? null) : null;
        revealPending = true;
        if (pendingMode === null && picker.shown !== null) picker.pick(null);
      }
    },
    onSettings: () => {
      if (openLesson) showLesson();
      // The run's CSV download is named by its settings, like every export.
      const csv = document.getElementById('csv-link');
      const run = page.linkQuery().replace(/&pinned=.*$/, '');
      csv?.setAttribute('download', downloadName('run', run, 'csv'));
    },
  };
}

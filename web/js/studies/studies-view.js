// @ts-check
// The Studies view: pick one of the paper's studies, set its parameters (a form generated from
// `GET /api/studies`), run it on the Run view's current settings as its base run spec, follow
// its cells as they stream in (progress, elapsed time, queue position, cancel), and read it as
// a figure, a CSV, a JSON document and a link that reruns it.

import { readCatalog } from './study-catalog.js';
import { StudyForm } from './study-form.js';
import { StudyRun, errorText } from './study-run.js';
import { studyQuery, studiesLink, splitStudyQuery } from './study-link.js';
import { csvDocument } from './study-csv.js';
import { parseRange, YAxisFix } from './y-axis-fix.js';
import { FigureBase } from './figure-base.js';
import { SweepFigure } from './sweep-figure.js';
import { CompareFigure } from './compare-figure.js';
import { TransmissibilityFigure } from './transmissibility-figure.js';
import { BenchFigure } from './bench-figure.js';
import { CampbellFigure } from './campbell-figure.js';
import { figureSvg } from './figure-svg.js';
import { downloadName, saveBlob, svgToPng } from '../plot-export.js';

/** @typedef {import('./study-catalog.js').StudyCatalog} StudyCatalog */
/** @typedef {import('./study-catalog.js').StudyInfo} StudyInfo */

/**
 * How long after the plan line the figure waits for the first cell before it is drawn empty
 * (ms): a 10 s cell of the default sweep takes ~30–50 ms on a debug server, and a figure shown
 * 150 ms after Run is pressed still reads as at once.
 */
const FIGURE_WAIT_MS = 150;

/** The figure of each study; another study gets none (its numbers are in the downloads). */
const FIGURES = {
  sweep: SweepFigure,
  compare: CompareFigure,
  transmissibility: TransmissibilityFigure,
  bench: BenchFigure,
  campbell: CampbellFigure,
};

/**
 * @typedef {object} StudiesHost what the view asks the rest of the page
 * @property {{name: string, label: string, unit: string}[]} indices `hello.indices`
 * @property {() => string} baseQuery the Run view's settings as a share query with `v`
 * @property {() => string} baseSummary the same in words
 * @property {(specQuery: string) => void} setBase a link's base run spec becomes the Run view's settings
 * @property {(search: string, push: boolean) => void} writeUrl puts the view's link in the address bar
 */

/**
 * @template {keyof HTMLElementTagNameMap} K
 * @param {K} tag
 * @param {{[k: string]: string}} [attrs] `text` is the text content, `testid` the data-testid
 * @param {(Node | string)[]} [children]
 * @returns {HTMLElementTagNameMap[K]}
 */
function h(tag, attrs = {}, children = []) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'text') el.textContent = v;
    else if (k === 'testid') el.dataset.testid = v;
    else if (k === 'class') el.className = v;
    else el.setAttribute(k, v);
  }
  el.append(...children);
  return el;
}

export class StudiesView {
  /**
   * @param {HTMLElement} root the view's tab panel, filled here
   * @param {StudiesHost} host
   */
  constructor(root, host) {
    this.root = root;
    this.host = host;
    /** @type {StudyCatalog | null} */
    this.catalog = null;
    /** @type {StudyForm | null} */
    this.form = null;
    /** @type {StudyRun | null} */
    this.run = null;
    /** @type {FigureBase | null} */
    this.figure = null;
    /** whether `warmUp` has run */
    this.warmed = false;
    /** builds the figure of a plan whose first cell is slow to come */
    /** @type {ReturnType<typeof setTimeout> | undefined} */
    this.figureTimer = undefined;
    /** @type {any} */
    this.plan = null;
    /** @type {any} */
    this.done = null;
    /** the query of the study shown (its plan's canonical query once the plan came) */
    this.shownQuery = '';
    /** a link waiting for the catalog */
    /** @type {string | null} */
    this.pendingLink = null;
    /** when the last run was started, and its milestones (performance.now() ms), for tests */
    /** @type {Record<string, number>} */
    this.timing = {};
    this.counters = { runs: 0, cells: 0 };
    /** the fixed-y option of every figure of the view */
    this.yFix = new YAxisFix();
    /**
     * Every run of this page, for tests: its query, how it ended and the cells it received
     * (a cancelled run's count must not change after the cancel).
     * @type {{query: string, status: string, cells: number, planCells: number | null, pressedMs: number, firstCellDrawnMs: number | null, firstCellShownMs: number | null}[]}
     */
    this.log = [];
    /** @type {ReturnType<typeof setInterval> | undefined} */
    this.clock = undefined;
    /** the cell count at the last aria-live announcement */
    this.announcedQuarter = -1;
    this.picker = h('select', { id: 'study-picker', testid: 'study-picker' });
    this.description = h('p', { class: 'hint', id: 'study-description', testid: 'study-description' });
    this.formRoot = h('div', { class: 'study-form', testid: 'study-form' });
    this.baseText = h('p', { class: 'hint', testid: 'study-base' });
    this.baseLink = h('a', { testid: 'study-base-link', text: 'open the base run in the Run view' });
    this.runButton = h('button', { type: 'button', testid: 'study-run', class: 'primary', text: 'Run study' });
    this.cancelButton = h('button', { type: 'button', testid: 'study-cancel', text: 'Cancel' });
    this.cancelButton.disabled = true;
    this.bar = h('div', { class: 'study-progress-bar', testid: 'study-progress-bar' });
    this.progress = h('div', { class: 'study-progress', role: 'progressbar', 'aria-label': 'Study progress: cells done', 'aria-valuemin': '0', 'aria-valuemax': '1', 'aria-valuenow': '0', testid: 'study-progress' }, [this.bar]);
    this.count = h('span', { class: 'mono', testid: 'study-count' });
    this.status = h('p', { class: 'hint', 'aria-live': 'polite', testid: 'study-status', text: 'Pick a study, set its ranges and press Run study.' });
    this.errorBox = h('div', { class: 'message', role: 'alert', testid: 'study-error' });
    this.errorBox.hidden = true;
    this.yMode = h('select', { id: 'study-y-mode', testid: 'study-y-mode' }, [
      h('option', { value: 'auto', text: 'follows the data' }),
      h('option', { value: 'lock', text: 'fixed at the current range' }),
      h('option', { value: 'typed', text: 'fixed at the range typed' }),
    ]);
    this.yRange = h('input', { type: 'text', id: 'study-y-range', testid: 'study-y-range', placeholder: 'min, max', 'aria-describedby': 'study-y-hint' });
    this.yRange.disabled = true;
    this.yHint = h('span', { class: 'hint', id: 'study-y-hint', text: 'in the plots’ y units (the maps’ colour scale too)' });
    this.csvButton = h('button', { type: 'button', testid: 'study-csv', text: 'CSV' });
    this.jsonButton = h('button', { type: 'button', testid: 'study-json', text: 'JSON' });
    this.pngButton = h('button', { type: 'button', testid: 'study-png', text: 'PNG', title: 'The figure as a PNG at twice its size, with a caption of its settings (for slides)' });
    this.svgButton = h('button', { type: 'button', testid: 'study-svg', text: 'SVG', title: 'The figure as SVG, with a caption of its settings' });
    /** @type {string | null} the name of the last figure file saved (for tests) */
    this.lastSaved = null;
    this.shareBox = h('input', { type: 'text', readonly: '', 'aria-label': 'link to this study', testid: 'study-share-url' });
    this.copyButton = h('button', { type: 'button', testid: 'study-copy-link', text: 'Copy link' });
    this.copyFeedback = h('span', { class: 'hint', 'aria-live': 'polite' });
    this.figureRoot = h('div', { class: 'study-figure', testid: 'study-figure' });
    this.figureNote = h('p', { class: 'hint', testid: 'study-figure-note', text: 'The figure is drawn as the cells arrive.' });
    for (const b of [this.csvButton, this.jsonButton, this.pngButton, this.svgButton, this.copyButton]) b.disabled = true;

    const side = h('aside', { class: 'sidebar studies-sidebar' }, [
      h('section', {}, [
        h('h2', { text: 'Study' }),
        h('label', { class: 'row', for: 'study-picker', text: 'Study ' }, [this.picker]),
        this.description,
        this.formRoot,
        h('h3', { text: 'Base run spec' }),
        this.baseText,
        h('p', { class: 'hint' }, [this.baseLink]),
        h('div', { class: 'buttons' }, [this.runButton, this.cancelButton]),
        this.progress,
        h('p', { class: 'hint study-count-row' }, [this.count]),
        this.status,
      ]),
    ]);
    const main = h('main', { class: 'content' }, [
      this.errorBox,
      h('section', { class: 'card' }, [
        h('div', { class: 'card-head study-tools' }, [
          h('label', { for: 'study-y-mode', text: 'y-axis ' }, [this.yMode]),
          h('label', { for: 'study-y-range', class: 'visually-hidden', text: 'y range typed (min, max)' }),
          this.yRange,
          this.yHint,
          h('span', { class: 'buttons' }, [h('span', { class: 'hint', text: 'Download' }), this.pngButton, this.svgButton, this.csvButton, this.jsonButton]),
        ]),
        h('div', { class: 'buttons study-share' }, [this.shareBox, this.copyButton, this.copyFeedback]),
        this.figureNote,
        this.figureRoot,
      ]),
    ]);
    this.root.replaceChildren(h('div', { class: 'layout' }, [side, main]));

    this.picker.addEventListener('change', () => this.pick(this.picker.value));
    this.runButton.addEventListener('click', () => this.start());
    this.cancelButton.addEventListener('click', () => this.cancel());
    this.yMode.addEventListener('change', () => this.applyYMode());
    this.yRange.addEventListener('change', () => this.applyYMode());
    this.yRange.addEventListener('keydown', (ev) => ev.key === 'Enter' && this.applyYMode());
    this.csvButton.addEventListener('click', () => this.download('csv'));
    this.jsonButton.addEventListener('click', () => this.download('json'));
    this.pngButton.addEventListener('click', () => this.saveFigure('png'));
    this.svgButton.addEventListener('click', () => this.saveFigure('svg'));
    this.copyButton.addEventListener('click', () => this.copyLink());
  }

  /** Asks the server for its studies and builds the picker. */
  async load() {
    try {
      const res = await fetch('api/studies');
      if (!res.ok) throw new Error(`GET api/studies: HTTP ${res.status}`);
      this.catalog = readCatalog(await res.json());
    } catch (e) {
      this.showError({ kind: 'catalog', message: `the server's studies could not be read (${e instanceof Error ? e.message : e})` });
      return;
    }
    this.picker.replaceChildren(...this.catalog.studies.map((s) => h('option', { value: s.name, text: s.figure && /\w/.test(s.figure) ? `${s.title} (${s.figure})` : s.title })));
    if (this.pendingLink !== null) {
      const q = this.pendingLink;
      this.pendingLink = null;
      this.openLink(q);
    } else {
      this.pick(this.catalog.studies[0]?.name ?? '');
    }
    // While the form is filled in: see `warmUp`.
    const idle = window.requestIdleCallback ?? ((/** @type {() => void} */ f) => setTimeout(f, 200));
    idle(() => this.warmUp(), { timeout: 2000 });
  }

  /**
   * Builds and draws a small sweep figure once, off the document, and drops it: the first
   * figure of a page was 3–5 times slower to build than the next ones (V8 compiling the figure,
   * uPlot and heatmap code on first use: ~200 ms of a first sweep's first cell at load 9 against
   * ~40 ms), and that was on the path of the first study's first cell. Skipped while a study
   * runs (it warms the code itself) and when the page has no indices yet.
   */
  warmUp() {
    const indices = this.host.indices ?? [];
    if (this.warmed || this.run?.status === 'running' || indices.length === 0) return;
    this.warmed = true;
    const grid = { speeds_rpm: [100, 400], dampings_ns_per_m: [1200, 3600], seeds: [1] };
    const plan = { type: 'plan', study: 'sweep', params: grid, grid, indices, cells: 4, spec: { seed: 1 } };
    const figure = new SweepFigure(document.createElement('div'), plan, { indices, yFix: new YAxisFix() });
    const values = Object.fromEntries(indices.map((ix, i) => [ix.name, 1 + i]));
    figure.addCell({ type: 'cell', index: 0, done: 1, cells: 4, speed_rpm: 100, damping_ns_per_m: 1200, seed: 1, indices: values, error: null });
    figure.addCell({ type: 'cell', index: 3, done: 2, cells: 4, speed_rpm: 400, damping_ns_per_m: 3600, seed: 1, indices: values, error: { kind: 'rotor-stator-contact', time_s: 0.5, message: '' } });
    figure.flush();
    // After the plots' first commit (a microtask).
    setTimeout(() => figure.destroy(), 0);
  }

  /** @param {string} name */
  info(name) {
    return this.catalog?.studies.find((s) => s.name === name) ?? null;
  }

  /**
   * Shows a study's form (its defaults).
   * @param {string} name
   */
  pick(name) {
    const info = this.info(name);
    if (!info) return;
    this.picker.value = name;
    this.description.textContent = info.description ?? '';
    this.form = new StudyForm(this.formRoot, info, () => this.start());
  }

  /** The Run view's settings changed or this view is shown: the base summary follows. */
  refreshBase() {
    this.baseText.textContent = `The Run view's current settings: ${this.host.baseSummary()}.`;
    this.baseLink.setAttribute('href', `?${this.host.baseQuery()}`);
  }

  /** The link of what the view shows (for the address bar when its tab is picked). */
  link() {
    return studiesLink(this.shownQuery);
  }

  /**
   * Opens a Studies link: the study's form gets the link's numbers, the link's base spec
   * becomes the Run view's settings, and the study runs with the link's very query.
   * @param {string} query the link's pairs after `view=studies`
   */
  openLink(query) {
    if (!this.catalog) {
      this.pendingLink = query;
      return;
    }
    if (query === this.shownQuery && this.run) return;
    const study = splitStudyQuery(query, []).study;
    const info = study ? this.info(study) : null;
    if (!info) {
      if (study) this.showError({ kind: 'spec', field: 'study', message: `no study named ${study}`, allowed: this.catalog.studies.map((s) => s.name).join(', ') });
      this.shownQuery = query;
      return;
    }
    const split = splitStudyQuery(query, info.params.map((p) => p.name));
    this.pick(info.name);
    this.form?.setValues(split.params);
    this.host.setBase(split.specQuery);
    this.refreshBase();
    this.timing = { pressedMs: performance.now() };
    this.launch(query, false);
  }

  /** Run pressed: the form's study on the Run view's settings. */
  start() {
    if (!this.form) return;
    this.timing = { pressedMs: performance.now() };
    const query = studyQuery(this.form.study.name, this.form.values(), this.host.baseQuery());
    this.launch(query, true);
  }

  /**
   * @param {string} query
   * @param {boolean} push a new history entry once the plan names the study
   */
  launch(query, push) {
    this.run?.cancel();
    this.figure?.destroy();
    this.figure = null;
    clearTimeout(this.figureTimer);
    this.plan = null;
    this.done = null;
    this.shownQuery = query;
    this.counters.runs += 1;
    this.counters.cells = 0;
    this.announcedQuarter = -1;
    this.hideError();
    this.form?.markInvalid(null);
    this.setRunning(true);
    this.setProgress(0, 1);
    this.count.textContent = '';
    this.status.textContent = 'Starting the study…';
    this.figureNote.textContent = 'The figure is drawn as the cells arrive.';
    for (const b of [this.csvButton, this.jsonButton, this.pngButton, this.svgButton]) b.disabled = true;
    const started = performance.now();
    this.clock = setInterval(() => this.tick(started), 250);
    const record = { query, status: 'running', cells: 0, planCells: /** @type {number | null} */ (null), pressedMs: this.timing.pressedMs, firstCellDrawnMs: /** @type {number | null} */ (null), firstCellShownMs: /** @type {number | null} */ (null) };
    this.log.push(record);
    if (this.log.length > 50) this.log.shift();
    const run = new StudyRun(`api/study?${query}`, {
      onPlan: (plan) => {
        record.planCells = plan.cells;
        this.onPlan(plan, push);
      },
      onQueued: (position) => {
        this.status.textContent = `Queued: position ${position} for a run slot.`;
      },
      onCell: (cell) => {
        record.cells += 1;
        this.onCell(cell, record);
      },
      onDone: (done) => {
        record.status = 'done';
        this.onDone(done);
      },
      onError: (e) => {
        record.status = 'error';
        this.onError(e);
      },
      onCancelled: () => {
        record.status = 'cancelled';
        this.onCancelled();
      },
    });
    this.run = run;
  }

  /** @param {number} started */
  tick(started) {
    if (!this.run || this.run.status !== 'running') return;
    const cells = this.plan?.cells ?? 0;
    this.count.textContent = `${this.counters.cells} / ${cells || '?'} cells · ${((performance.now() - started) / 1000).toFixed(1)} s`;
  }

  /**
   * @param {any} plan
   * @param {boolean} push
   */
  onPlan(plan, push) {
    this.plan = plan;
    this.timing.planMs = performance.now();
    if (typeof plan.query === 'string' && plan.query) this.shownQuery = plan.query;
    // The figure is built with the first cell, not here (see `figureFor`), unless that cell is
    // slow to come: then its empty axes are shown after FIGURE_WAIT_MS.
    clearTimeout(this.figureTimer);
    this.figureTimer = setTimeout(() => this.figureFor(plan), FIGURE_WAIT_MS);
    this.setProgress(0, plan.cells);
    this.status.textContent = `Running ${plan.cells} cells…`;
    this.host.writeUrl(this.link(), push);
    const url = `${location.origin}${location.pathname}${this.link()}`;
    this.shareBox.value = url;
    this.copyButton.disabled = false;
    for (const b of [this.csvButton, this.jsonButton, this.pngButton, this.svgButton]) b.disabled = false;
  }

  /**
   * The figure of `plan`, built on first use.
   *
   * Why not on the plan line: building a figure (six uPlot plots and six heatmaps for a sweep)
   * takes the page's main thread 20–100 ms, and rendering it empty another frame of ~50 ms
   * (layout, the plots' first draw, paint, the compositor's commit). The server's first cell
   * line comes 15–30 ms after the plan (a 2 s cell on a debug server), but it waited in the
   * browser until the main thread was free: traced, the line was on the socket 30 ms after
   * Run was pressed and handed to the page at 140 ms, after the empty figure's frame, and
   * then drawn in a second frame. Built with the first cell and drawn in the same task, the
   * figure and that cell take one task and one frame (each plot is committed once, with data).
   * A first cell slower than FIGURE_WAIT_MS gets the empty figure first.
   * @param {any} plan
   */
  figureFor(plan) {
    clearTimeout(this.figureTimer);
    if (this.figure || plan !== this.plan) return this.figure;
    const Figure = /** @type {Record<string, typeof FigureBase>} */ (FIGURES)[plan.study] ?? FigureBase;
    this.figure = new Figure(this.figureRoot, plan, { indices: this.host.indices, yFix: this.yFix });
    // A typed range applies to the new figure's maps too; a locked range stays as it was.
    if (this.yMode.value === 'typed') this.applyYMode();
    return this.figure;
  }

  /** The figure of the shown plan, built now if it was not yet; null before a plan. */
  currentFigure() {
    return this.plan ? this.figureFor(this.plan) : null;
  }

  /**
   * @param {any} cell
   * @param {{firstCellDrawnMs: number | null, firstCellShownMs: number | null}} record
   */
  onCell(cell, record) {
    const received = performance.now();
    const figure = this.currentFigure();
    if (!figure) return;
    this.counters.cells += 1;
    figure.addCell(cell);
    if (this.counters.cells === 1) {
      this.timing.firstCellMs = received;
      // Drawn at once, in the task that built the figure: the plots' first commit (uPlot's, a
      // microtask) then draws them once, with the cell, and one frame renders it.
      figure.flush();
      this.timing.firstCellDrawnMs = performance.now();
      record.firstCellDrawnMs = this.timing.firstCellDrawnMs;
      // On screen: the frame that renders it has been laid out, painted and handed to the
      // compositor (a message posted from its animation callback is taken after those steps).
      requestAnimationFrame(() => {
        const channel = new MessageChannel();
        channel.port1.onmessage = () => {
          this.timing.firstCellShownMs = performance.now();
          record.firstCellShownMs = this.timing.firstCellShownMs;
          channel.port1.close();
        };
        channel.port2.postMessage(null);
      });
    }
    const cells = Number(cell.cells ?? this.plan?.cells ?? 1);
    const done = Number(cell.done ?? this.counters.cells);
    this.setProgress(done, cells);
    const quarter = Math.floor((4 * done) / Math.max(1, cells));
    if (quarter > this.announcedQuarter && done < cells) {
      this.announcedQuarter = quarter;
      this.status.textContent = `${done} of ${cells} cells done…`;
    }
  }

  /** @param {any} done */
  onDone(done) {
    this.done = done;
    this.timing.doneMs = performance.now();
    const figure = this.currentFigure();
    figure?.setDone(done);
    figure?.flush();
    this.setRunning(false);
    const cells = this.plan?.cells ?? this.counters.cells;
    this.setProgress(cells, cells);
    this.bar.dataset.state = 'done';
    const stopped = this.figure ? [...this.figure.cells.values()].filter((c) => c.error).length : 0;
    this.status.textContent = `Done: ${cells} cells in ${Number(done.wall_time_s).toFixed(2)} s on the server${stopped ? `; ${stopped} stopped (marked on the figure)` : ''}.`;
    this.count.textContent = `${this.counters.cells} / ${cells} cells`;
  }

  /** @param {import('./study-run.js').StudyError} e */
  onError(e) {
    this.setRunning(false);
    this.bar.dataset.state = 'error';
    this.showError(e);
    this.currentFigure()?.flush();
    this.status.textContent = this.plan ? `Stopped after ${this.counters.cells} of ${this.plan.cells} cells: ${e.kind}.` : `Refused: ${e.kind}.`;
  }

  onCancelled() {
    this.setRunning(false);
    this.bar.dataset.state = 'cancelled';
    this.currentFigure()?.flush();
    const total = this.plan?.cells;
    this.status.textContent = `Cancelled after ${this.counters.cells}${total ? ` of ${total}` : ''} cells; the figure shows those.`;
    this.figureNote.textContent = 'Cancelled: the figure and the downloads hold the cells that came before.';
  }

  cancel() {
    this.run?.cancel();
  }

  /** @param {boolean} running */
  setRunning(running) {
    this.runButton.disabled = running;
    this.cancelButton.disabled = !running;
    this.form?.setDisabled(running);
    this.picker.disabled = running;
    if (!running) clearInterval(this.clock);
    this.root.dataset.running = String(running);
    if (running) this.bar.dataset.state = 'running';
  }

  /**
   * @param {number} done
   * @param {number} total
   */
  setProgress(done, total) {
    this.progress.setAttribute('aria-valuemax', String(total));
    this.progress.setAttribute('aria-valuenow', String(done));
    this.progress.setAttribute('aria-valuetext', `${done} of ${total} cells`);
    this.bar.style.transform = `scaleX(${total > 0 ? done / total : 0})`;
  }

  /** @param {import('./study-run.js').StudyError} e */
  showError(e) {
    // An over-budget refusal names the fields that make the study large (`fields`, most to
    // blame first): the first of them the form has is marked.
    const fields = Array.isArray(e.fields) ? e.fields.map(String) : [];
    const field = e.field ? String(e.field) : (fields.find((f) => !!this.form?.inputs.has(f)) ?? '');
    const own = !!this.form && this.form.inputs.has(field);
    this.form?.markInvalid(own ? field : null);
    const where = field && !own && field !== 'study' && field !== 'cells' ? ' (a field of the base run spec: change it in the Run view)' : '';
    const lead = e.kind === 'catalog' ? 'No studies' : this.plan ? 'The study stopped' : 'The server refused the study';
    this.errorBox.textContent = `${lead} — ${errorText(e)}${where}.`;
    this.errorBox.dataset.field = field;
    this.errorBox.dataset.kind = e.kind;
    this.errorBox.hidden = false;
  }

  hideError() {
    this.errorBox.hidden = true;
    this.errorBox.textContent = '';
    delete this.errorBox.dataset.field;
  }

  applyYMode() {
    const mode = /** @type {import('./y-axis-fix.js').YMode} */ (this.yMode.value);
    this.yRange.disabled = mode !== 'typed';
    if (mode === 'typed') {
      const r = parseRange(this.yRange.value);
      if ('error' in r) {
        this.yHint.textContent = r.error;
        this.yRange.classList.add('invalid');
        return;
      }
      this.yRange.classList.remove('invalid');
      this.yHint.textContent = 'in the plots’ y units (the maps’ colour scale too)';
      if (this.figure) this.figure.setYMode('typed', r.range);
      else this.yFix.set('typed', r.range);
    } else {
      if (this.figure) this.figure.setYMode(mode);
      else this.yFix.set(mode);
    }
  }

  /** The study's CSV, as the command line writes it (comment lines first). */
  csv() {
    this.currentFigure();
    if (!this.figure || !this.plan) return '';
    const info = this.info(this.plan.study);
    const names = info ? info.params.map((p) => p.name) : Object.keys(this.plan.params ?? {});
    const params = /** @type {[string, unknown][]} */ (names.filter((n) => n in (this.plan.params ?? {})).map((n) => [n, this.plan.params[n]]));
    const t = this.figure.table();
    return csvDocument(
      { study: this.plan.study, query: splitStudyQuery(this.plan.query ?? '', names).specQuery, link: `${location.origin}${location.pathname}${this.link()}`, params },
      t.columns,
      t.rows,
    );
  }

  /** The study's numbers as JSON text. */
  json() {
    this.currentFigure();
    if (!this.figure || !this.plan) return '';
    return JSON.stringify({ study: this.plan.study, query: this.plan.query, complete: !!this.done, ...this.figure.json() }, null, 1) + '\n';
  }

  /**
   * The caption of the figure's file: what was run, on what, and the link that runs it again.
   * @returns {string[]}
   */
  caption() {
    const plan = this.plan;
    if (!plan) return [];
    const info = this.info(plan.study);
    const names = info ? info.params.map((p) => p.name) : Object.keys(plan.params ?? {});
    const params = plan.params ?? {};
    const grid = names
      .filter((n) => n in params)
      .map((n) => `${n} = ${Array.isArray(params[n]) ? params[n].join(', ') : String(params[n])}`)
      .join('; ');
    const spec = plan.spec ?? {};
    const version = new URLSearchParams(plan.query ?? '').get('v') ?? '?';
    const seeds = this.figure?.seeds() ?? [spec.seed];
    const road = `road class ${spec.road_class ?? '?'}${spec.road_generator ? ` (${spec.road_generator})` : ''}, seed${seeds.length > 1 ? 's' : ''} ${seeds.join(', ')}`;
    const base = [
      `model ${spec.model ?? '?'}`,
      road,
      spec.speed_rpm !== undefined ? `speed ${spec.speed_rpm} rpm` : '',
      spec.damping_ns_per_m !== undefined ? `damping ${spec.damping_ns_per_m} N·s/m` : '',
      spec.duration_s !== undefined ? `${spec.duration_s} s runs, first ${spec.transient_s} s left out` : '',
      spec.time_step_s !== undefined ? `step ${spec.time_step_s} s` : '',
    ].filter(Boolean);
    const cells = this.figure?.cells.size ?? 0;
    const state = this.done ? `${cells} of ${plan.cells} cells` : `incomplete: ${cells} of ${plan.cells} cells (${this.run?.status ?? 'running'})`;
    return [
      `HDD-AS Lab study "${plan.study}", run-spec version ${version}; ${state}.`,
      `Grid: ${grid || 'none'}.`,
      `Base run: ${base.join('; ')}.`,
      `Link: ${location.origin}${location.pathname}${this.link()}`,
    ];
  }

  /** The figure as one SVG document with its caption; '' before a plan. */
  figureSvgText() {
    const figure = this.currentFigure();
    if (!figure || !this.plan) return '';
    figure.flush();
    const info = this.info(this.plan.study);
    const { parts, columns } = figure.exportLayout();
    const width = columns >= 3 ? 520 : columns === 2 ? 600 : 960;
    const title = `${info?.title ?? this.plan.study}${info?.figure && /\w/.test(info.figure) ? ` (${info.figure})` : ''}`;
    return figureSvg(title, parts.map((p) => p.svgPart(width)), this.caption(), columns);
  }

  /** @param {'png' | 'svg'} kind */
  async saveFigure(kind) {
    const svg = this.figureSvgText();
    if (!svg || !this.plan) return;
    const name = downloadName(`study-${this.plan.study}`, this.plan.query ?? this.shownQuery, kind);
    const blob = kind === 'svg' ? new Blob([svg], { type: 'image/svg+xml' }) : await svgToPng(svg, 2);
    this.lastSaved = name;
    saveBlob(blob, name);
  }

  /** @param {'csv' | 'json'} kind */
  download(kind) {
    const text = kind === 'csv' ? this.csv() : this.json();
    if (!text) return;
    const blob = new Blob([text], { type: kind === 'csv' ? 'text/csv' : 'application/json' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = `hddas-${this.plan?.study ?? 'study'}.${kind}`;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
  }

  async copyLink() {
    const url = this.shareBox.value;
    this.shareBox.select();
    try {
      await Promise.race([navigator.clipboard.writeText(url), new Promise((_, reject) => setTimeout(() => reject(new Error('timeout')), 1500))]);
      this.copyFeedback.textContent = 'Link copied.';
    } catch {
      this.copyFeedback.textContent = 'Select the link and copy it.';
    }
  }

  /** What the view shows, for tests (`window.__hddas.studies()`). */
  describe() {
    return {
      study: this.plan?.study ?? this.form?.study.name ?? null,
      status: this.run?.status ?? null,
      planCells: this.plan?.cells ?? null,
      cells: this.counters.cells,
      runs: this.counters.runs,
      query: this.shownQuery,
      timing: { ...this.timing },
      log: this.log.map((r) => ({ ...r })),
      error: this.errorBox.hidden ? null : { text: this.errorBox.textContent, field: this.errorBox.dataset.field ?? '' },
      statusText: this.status.textContent,
      figure: this.figure?.describe() ?? null,
    };
  }
}

// @ts-check
// Export buttons on every plot panel (PNG, SVG, CSV), on the schematic (PNG, SVG) and on the
// indices and modes tables (PNG, SVG, CSV). Panels
// are rebuilt when a run is pinned or unpinned; the bars follow (a MutationObserver puts one on
// every panel that lacks it).

import { downloadName, plotCsv, plotSvg, saveBlob, standaloneSvg, svgToPng, tableCells, tableCsv, tableCsvCells, tableSvg } from './plot-export.js';
/** @typedef {import('../vendor/uPlot.esm.js')} uPlot */
/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */

/**
 * @typedef {object} ExportSource
 * @property {HTMLElement[]} grids the grids whose `.panel`s (and trade-off plots) get a bar
 * @property {() => uPlot[]} plots every plot of those grids
 * @property {HTMLElement} schematicCard the card the schematic's bar goes in
 * @property {TableSource[]} [tables] tables that get a bar (PNG, SVG, CSV) above them
 * @property {() => RunBuffer | null} run the run shown (its spec and share query name the files)
 */

/**
 * A table to export: `find` gives it as it is now (a table drawn anew with each result, such
 * as the contact map, is found again), the bar goes before `anchor`, `id` names the files.
 * @typedef {object} TableSource
 * @property {string} id
 * @property {string} title
 * @property {HTMLElement} anchor
 * @property {() => HTMLTableElement | null} find
 */

export class ExportBars {
  /** @param {ExportSource} src */
  constructor(src) {
    this.src = src;
    /** @type {string | null} the name of the last file saved (for tests) */
    this.lastSaved = null;
    const observer = new MutationObserver(() => this.decorate());
    for (const g of src.grids) observer.observe(g, { childList: true, subtree: true });
    this.decorate();
    const bar = this.bar(['PNG', 'SVG'], (kind) => this.saveSchematic(kind));
    bar.classList.add('schematic-export');
    bar.dataset.testid = 'export-schematic';
    src.schematicCard.append(bar);
    for (const t of src.tables ?? []) {
      const tbar = this.bar(['PNG', 'SVG', 'CSV'], (kind) => this.saveTable(t, kind));
      tbar.classList.add('table-export');
      tbar.dataset.testid = `export-${t.id}`;
      t.anchor.before(tbar);
    }
  }

  /**
   * A table as it is shown, for slides (PNG, SVG) or as numbers (CSV headed by the run).
   * @param {TableSource} t
   * @param {string} kind png, svg or csv
   */
  async saveTable(t, kind) {
    const table = t.find();
    if (!table) return;
    const rows = tableCells(table);
    const title = t.title;
    const info = this.runInfo();
    const name = downloadName(t.id, info.query, kind);
    if (kind === 'csv') {
      this.save(new Blob([tableCsv(tableCsvCells(table), { title, link: info.link, spec: info.spec })], { type: 'text/csv' }), name);
      return;
    }
    const svg = tableSvg(rows, title);
    this.save(kind === 'svg' ? new Blob([svg], { type: 'image/svg+xml' }) : await svgToPng(svg), name);
  }

  /** Puts a bar on every panel that has none. */
  decorate() {
    for (const g of this.src.grids) {
      for (const panel of g.querySelectorAll('.panel, .tradeoff-plot')) {
        if (!(panel instanceof HTMLElement) || panel.querySelector(':scope > .export-bar')) continue;
        const bar = this.bar(['PNG', 'SVG', 'CSV'], (kind) => this.savePanel(panel, kind));
        bar.dataset.testid = `export-${panel.id}`;
        panel.prepend(bar);
      }
    }
  }

  /**
   * @param {string[]} kinds
   * @param {(kind: string) => void} act
   */
  bar(kinds, act) {
    const bar = document.createElement('div');
    bar.className = 'export-bar';
    for (const k of kinds) {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = k;
      b.title = k === 'CSV' ? 'The plotted data as CSV, headed by the run’s spec and link' : `Save as ${k} (for slides)`;
      b.dataset.kind = k.toLowerCase();
      b.addEventListener('click', () => act(k.toLowerCase()));
      bar.append(b);
    }
    return bar;
  }

  /** The run's share query and link and spec, for names and CSV heads. */
  runInfo() {
    const run = this.src.run();
    const query = run?.query || 'v=1';
    return { query, link: `${location.origin}${location.pathname}?${query}`, spec: run?.spec ?? null };
  }

  /**
   * @param {HTMLElement} panel
   * @param {string} kind png, svg or csv
   */
  async savePanel(panel, kind) {
    const u = this.src.plots().find((p) => panel.contains(p.root));
    if (!u) return;
    const title = u.root.querySelector('.u-title')?.textContent ?? panel.getAttribute('aria-label') ?? panel.id;
    const info = this.runInfo();
    const name = downloadName(panel.id, info.query, kind);
    if (kind === 'csv') {
      this.save(new Blob([plotCsv(u, { title, link: info.link, spec: info.spec })], { type: 'text/csv' }), name);
      return;
    }
    const svg = plotSvg(u, title);
    this.save(kind === 'svg' ? new Blob([svg], { type: 'image/svg+xml' }) : await svgToPng(svg), name);
  }

  /** @param {string} kind png or svg */
  async saveSchematic(kind) {
    const svgEl = this.src.schematicCard.querySelector('svg');
    if (!(svgEl instanceof SVGSVGElement)) return;
    const svg = standaloneSvg(svgEl);
    const name = downloadName('schematic', this.runInfo().query, kind);
    this.save(kind === 'svg' ? new Blob([svg], { type: 'image/svg+xml' }) : await svgToPng(svg, 1), name);
  }

  /**
   * @param {Blob} blob
   * @param {string} name
   */
  save(blob, name) {
    this.lastSaved = name;
    saveBlob(blob, name);
  }
}

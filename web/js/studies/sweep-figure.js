// @ts-check
// The speed × damping sweep (paper Figs. 11–12): each of the six indices as a line family (one
// line per damping against speed, as the paper plots them; with several seeds the mean and its
// min–max band) and as a heatmap (speed × damping, colour = the index, mean over the seeds).
// Cells whose rotor touched the stator are marked with their contact time on both.

import { FigureBase, familyColors, withUnit, contactTime, stoppedText, studyDisplayUnit, scaled, fittingLabel } from './figure-base.js';
import { StudyPlot } from './study-plot.js';
import { Heatmap } from './heatmap.js';
import { spread } from './spread.js';

export class SweepFigure extends FigureBase {
  /**
   * @param {HTMLElement} root
   * @param {any} plan
   * @param {any} context
   */
  constructor(root, plan, context) {
    super(root, plan, context);
    /** @type {number[]} */
    this.speeds = plan.grid?.speeds_rpm ?? plan.params.speeds_rpm;
    /** @type {number[]} */
    this.dampings = plan.grid?.dampings_ns_per_m ?? plan.params.dampings_ns_per_m;
    this.nSeeds = this.seeds().length;
    const colors = familyColors(this.dampings.length);
    const lines = document.createElement('div');
    lines.className = 'study-grid';
    lines.dataset.testid = 'sweep-lines';
    const maps = document.createElement('div');
    maps.className = 'study-grid';
    maps.dataset.testid = 'sweep-heatmaps';
    const h1 = document.createElement('h3');
    h1.textContent = 'Indices against speed, one line per damping (Figs. 11–12)';
    const h2 = document.createElement('h3');
    h2.textContent = 'The same indices as maps: speed × damping';
    root.append(h1, lines, h2, maps);
    const many = this.nSeeds > 1;
    /** @type {StudyPlot[]} */
    this.plots = [];
    /** @type {Heatmap[]} */
    this.maps = [];
    for (const ix of this.indices()) {
      const unit = studyDisplayUnit(ix.unit).unit;
      /** @type {import('./study-plot.js').CurveSpec[]} */
      const curves = [];
      /** @type {[number, number][]} */
      const bands = [];
      this.dampings.forEach((c, i) => {
        curves.push({ label: `c = ${c} N·s/m${many ? `, mean of ${this.nSeeds} seeds` : ''}`, color: colors[i], points: true });
      });
      if (many) {
        this.dampings.forEach((c, i) => {
          curves.push({ label: `c = ${c} N·s/m, max over seeds`, color: colors[i], width: 0.5, legend: false });
          curves.push({ label: `c = ${c} N·s/m, min over seeds`, color: colors[i], width: 0.5, legend: false });
          const hi = this.dampings.length + 2 * i;
          bands.push([hi, hi + 1]);
        });
      }
      const height = 240;
      const plot = new StudyPlot(lines, { id: `sweep-${ix.name}`, title: withUnit(ix.label, unit), xLabel: 'Motor speed (rpm)', yLabel: fittingLabel(ix.label, unit, height - 100), curves, bands, height, bandNote: many ? `Shaded: from the smallest to the largest of the ${this.nSeeds} seeds.` : undefined }, this.yFix);
      this.plots.push(plot);
      this.parts.push(plot);
      const map = new Heatmap(maps, {
        id: `sweep-${ix.name}`,
        title: ix.label,
        xLabel: 'Motor speed (rpm)',
        yLabel: 'Damping (N·s/m)',
        valueLabel: withUnit(ix.label, unit) + (many ? `, mean of ${this.nSeeds} seeds` : ''),
        valueUnit: unit,
        xs: this.speeds,
        ys: this.dampings,
        height: Math.max(140, Math.min(260, 40 + 26 * this.dampings.length)),
      });
      this.maps.push(map);
      this.parts.push(map);
    }
    this.schedule();
  }

  /**
   * The grid index of (speed i, damping j, seed k): speeds outer, seeds innermost.
   * @param {number} i @param {number} j @param {number} k
   */
  gridIndex(i, j, k) {
    return (i * this.dampings.length + j) * this.nSeeds + k;
  }

  /**
   * Every seed's value of index `name` at (speed i, damping j).
   * @param {string} name @param {number} i @param {number} j
   */
  seedValues(name, i, j) {
    /** @type {(number | null)[]} */
    const out = [];
    for (let k = 0; k < this.nSeeds; k++) {
      const c = this.cells.get(this.gridIndex(i, j, k));
      const v = c?.indices?.[name];
      out.push(typeof v === 'number' ? v : null);
    }
    return out;
  }

  /** @override */
  draw() {
    const S = this.speeds.length;
    const D = this.dampings.length;
    // The cells that stopped, with their position.
    /** @type {{i: number, j: number, text: string}[]} */
    const stopped = [];
    for (const [index, c] of this.cells) {
      if (!c.error) continue;
      const k = Math.floor(index / this.nSeeds);
      stopped.push({ i: Math.floor(k / D), j: k % D, text: stoppedText(c) });
    }
    const colors = familyColors(D);
    this.indices().forEach((ix, n) => {
      const factor = studyDisplayUnit(ix.unit).factor;
      /** @type {(number | null)[][]} */
      const means = [];
      /** @type {(number | null)[][]} */
      const extra = [];
      for (let j = 0; j < D; j++) {
        /** @type {(number | null)[][]} per seed, across speeds */
        const bySeed = Array.from({ length: this.nSeeds }, () => /** @type {(number | null)[]} */ ([]));
        for (let i = 0; i < S; i++) this.seedValues(ix.name, i, j).forEach((v, k) => bySeed[k].push(v));
        const s = spread(bySeed, S);
        const mean = scaled(s.mean, factor);
        means.push(mean);
        if (this.nSeeds > 1) extra.push(scaled(s.hi, factor), scaled(s.lo, factor));
        for (let i = 0; i < S; i++) this.maps[n].set(i, j, mean[i]);
      }
      const finite = means.flat().filter((v) => v !== null).length;
      this.plots[n].setData(this.speeds, [...means, ...extra], `${finite} of ${S * D} points${stopped.length ? `; stopped: ${stopped.map((s) => s.text).join(', ')}` : ''}.`);
      this.plots[n].setOverlay(
        {},
        stopped.map((s) => ({ x: this.speeds[s.i], y: NaN, text: `✕ ${s.text} (c = ${this.dampings[s.j]})`, color: colors[s.j] })),
      );
      this.maps[n].setOverlay([], stopped.map((s) => ({ xi: s.i, yi: s.j, text: `✕ ${s.text.replace('contact ', '')}` })));
      this.maps[n].draw();
    });
  }

  /**
   * @override
   * @param {import('./y-axis-fix.js').YMode} mode
   * @param {[number, number] | null} [typed]
   */
  setYMode(mode, typed = null) {
    this.yFix.set(mode, typed);
    // The maps' colour scale follows the option too: locked at its current domain.
    for (const m of this.maps) m.setFixedDomain(mode === 'lock' ? m.domain : mode === 'typed' ? typed : null);
    this.draw();
  }

  /** @override */
  table() {
    const names = this.indices().map((i) => i.name);
    return {
      columns: ['speed_rpm', 'damping_ns_per_m', 'seed', ...names, 'contact_time_s', 'stopped'],
      rows: this.ordered().map((c) => [c.speed_rpm, c.damping_ns_per_m, c.seed, ...names.map((n) => c.indices?.[n] ?? null), contactTime(c), c.error ? c.error.kind : '']),
    };
  }

  /** @override */
  exportLayout() {
    return { parts: [...this.plots, ...this.maps], columns: 2 };
  }

  /** @override */
  describe() {
    return { plots: this.plots.map((p) => p.describe()), heatmaps: this.maps.map((m) => m.describe()) };
  }
}

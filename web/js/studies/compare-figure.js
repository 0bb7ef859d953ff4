// @ts-check
// The model comparison (paper Fig. 14): for every index, the ratio traditional / HDD-AS under
// the same inputs, for both traditional models (bars side by side), with 1 drawn as a guide.
// With several seeds the ratio is of the means over the seeds, and a whisker on each bar spans
// the seeds' own ratios, from the smallest to the largest.

import { FigureBase, familyColors } from './figure-base.js';
import { StudyPlot } from './study-plot.js';
import { spread } from './spread.js';

const HDD = 'hdd-as';

export class CompareFigure extends FigureBase {
  /**
   * @param {HTMLElement} root
   * @param {any} plan
   * @param {any} context
   */
  constructor(root, plan, context) {
    super(root, plan, context);
    /** @type {string[]} */
    this.models = plan.models ?? plan.params?.models ?? [HDD, 'traditional-3dof', 'traditional-2dof'];
    this.others = this.models.filter((m) => m !== HDD);
    this.nSeeds = this.seeds().length;
    const colors = familyColors(this.others.length);
    const names = this.indices().map((i) => i.label);
    const host = document.createElement('div');
    host.className = 'study-grid wide';
    root.appendChild(host);
    /** @type {import('./study-plot.js').CurveSpec[]} */
    const curves = this.others.map((m, i) => ({ label: `${m} / hdd-as${this.nSeeds > 1 ? ` (means of ${this.nSeeds} seeds)` : ''}`, color: colors[i], bars: i === 0 ? 'bars-left' : 'bars-right' }));
    /** @type {import('./study-plot.js').Whisker[]} */
    const whiskers = [];
    if (this.nSeeds > 1) {
      this.others.forEach((m, i) => {
        // Drawn as the whisker on bar i, not as curves of their own.
        curves.push({ label: `${m} / hdd-as, largest ratio of one seed`, color: colors[i], line: false, legend: false });
        curves.push({ label: `${m} / hdd-as, smallest ratio of one seed`, color: colors[i], line: false, legend: false });
        const hi = this.others.length + 2 * i;
        whiskers.push({ hi, lo: hi + 1, bar: i });
      });
    }
    this.plot = new StudyPlot(
      host,
      {
        id: 'compare-ratios',
        title: 'Traditional model / HDD-AS, per index (Fig. 14)',
        xLabel: 'Index',
        yLabel: 'Ratio traditional / HDD-AS (1)',
        curves,
        categories: names,
        yFromZero: true,
        height: 340,
        whiskers,
        bandNote: this.nSeeds > 1 ? `Whiskers: from the smallest to the largest ratio of one seed (of the ${this.nSeeds}); the bar is the ratio of the means.` : undefined,
      },
      this.yFix,
    );
    this.parts.push(this.plot);
    this.schedule();
  }

  /**
   * The values of index `name` of model m over the seeds.
   * @param {number} m model position @param {string} name
   */
  bySeed(m, name) {
    return Array.from({ length: this.nSeeds }, (_, k) => {
      const v = this.cells.get(m * this.nSeeds + k)?.indices?.[name];
      return typeof v === 'number' ? v : null;
    });
  }

  /**
   * Ratio per traditional model and index, [model][index]: the mean over the seeds of the
   * traditional model's index over the mean of HDD-AS's (the seeds that finished).
   */
  ratios() {
    const h = this.models.indexOf(HDD);
    /** @param {(number | null)[]} xs */
    const mean = (xs) => spread(xs.map((v) => [v]), 1).mean[0];
    return this.others.map((m) => {
      const mi = this.models.indexOf(m);
      return this.indices().map((ix) => {
        const b = mean(this.bySeed(h, ix.name));
        const t = mean(this.bySeed(mi, ix.name));
        return b !== null && t !== null && b !== 0 ? t / b : null;
      });
    });
  }

  /** @override */
  draw() {
    const n = this.indices().length;
    const x = Array.from({ length: n }, (_, i) => i + 1);
    const r = this.ratios();
    /** @type {(number | null)[][]} */
    const ys = [...r];
    if (this.nSeeds > 1) {
      // The spread: the largest and smallest ratio of a single seed (the same x as the bar).
      const h = this.models.indexOf(HDD);
      this.others.forEach((m) => {
        const mi = this.models.indexOf(m);
        const per = this.indices().map((ix) => {
          const b = this.bySeed(h, ix.name);
          const t = this.bySeed(mi, ix.name);
          return /** @type {number[]} */ (b.map((v, k) => (v !== null && t[k] !== null && v !== 0 ? /** @type {number} */ (t[k]) / v : null)).filter((v) => v !== null));
        });
        ys.push(per.map((r) => (r.length ? Math.max(...r) : null)), per.map((r) => (r.length ? Math.min(...r) : null)));
      });
    }
    const words = this.indices()
      .map((ix, i) => `${ix.label}: ${this.others.map((m, k) => `${m} ${r[k][i] === null ? '—' : /** @type {number} */ (r[k][i]).toFixed(3)}`).join(', ')}`)
      .join('; ');
    this.plot.setData(x, ys, `${this.cells.size} of ${this.models.length * this.nSeeds} runs. ${words}.`);
    this.plot.setOverlay({ y: [{ value: 1, label: '1: same as HDD-AS', color: '#5d6573' }] });
  }

  /** @override */
  table() {
    const names = this.indices().map((i) => i.name);
    return {
      columns: ['model', 'seed', ...names, 'stopped'],
      rows: this.ordered().map((c) => [c.model, c.seed, ...names.map((n) => c.indices?.[n] ?? null), c.error ? c.error.kind : '']),
    };
  }

  /** @override */
  describe() {
    return { plots: [this.plot.describe()], ratios: this.ratios() };
  }
}

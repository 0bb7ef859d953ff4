// @ts-check
// Which plots are on screen (or about to be): while a slider is dragged only those are redrawn
// for each run, the others once the gesture ends or when they scroll into view.

/** How far outside the viewport a plot still counts as in view (CSS margin). */
const MARGIN = '150px';

export class InView {
  constructor() {
    /** @type {Set<Element>} */
    this.shown = new Set();
    /** @type {IntersectionObserver | null} */
    this.io =
      typeof IntersectionObserver === 'function'
        ? new IntersectionObserver(
            (entries) => {
              for (const e of entries) {
                if (e.isIntersecting) this.shown.add(e.target);
                else this.shown.delete(e.target);
              }
            },
            { rootMargin: MARGIN },
          )
        : null;
  }

  /** @param {Element} el */
  watch(el) {
    this.io?.observe(el);
  }

  /** @param {Element} el */
  forget(el) {
    this.io?.unobserve(el);
    this.shown.delete(el);
  }

  /**
   * Whether `el` is in view (always, without IntersectionObserver).
   * @param {Element} el
   */
  has(el) {
    return !this.io || this.shown.has(el);
  }
}

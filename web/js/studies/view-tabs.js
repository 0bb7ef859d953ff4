// @ts-check
// The tab bar "Run | Studies": WAI-ARIA tabs (role tablist/tab/tabpanel, aria-selected,
// aria-controls; the selected tab alone in the tab order; Left/Right/Home/End move between
// tabs and select them, as the APG's tabs with automatic activation).

/** @typedef {import('./study-link.js').ViewName} ViewName */

export class ViewTabs {
  /**
   * @param {HTMLElement} bar the `role="tablist"` element holding `role="tab"` buttons with
   *   `data-view` and `aria-controls`
   * @param {(view: ViewName) => void} onSelect the user picked a tab
   */
  constructor(bar, onSelect) {
    this.bar = bar;
    /** @type {HTMLButtonElement[]} */
    this.tabs = [...bar.querySelectorAll('[role="tab"]')].filter((t) => t instanceof HTMLButtonElement);
    /** @type {ViewName} */
    this.view = 'run';
    for (const tab of this.tabs) {
      tab.addEventListener('click', () => onSelect(/** @type {ViewName} */ (tab.dataset.view)));
      tab.addEventListener('keydown', (ev) => {
        const i = this.tabs.indexOf(tab);
        const n = this.tabs.length;
        const to = { ArrowRight: (i + 1) % n, ArrowLeft: (i - 1 + n) % n, Home: 0, End: n - 1 }[ev.key];
        if (to === undefined) return;
        ev.preventDefault();
        this.tabs[to].focus();
        onSelect(/** @type {ViewName} */ (this.tabs[to].dataset.view));
      });
    }
  }

  /**
   * Shows a view: its tab selected, its panel shown, the others hidden.
   * @param {ViewName} view
   */
  show(view) {
    this.view = view;
    for (const tab of this.tabs) {
      const on = tab.dataset.view === view;
      tab.setAttribute('aria-selected', String(on));
      tab.tabIndex = on ? 0 : -1;
      const panel = document.getElementById(tab.getAttribute('aria-controls') ?? '');
      if (panel) panel.hidden = !on;
    }
    document.body.dataset.view = view;
  }
}

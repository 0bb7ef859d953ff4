// @ts-check
// The Studies view on the page: the tab bar "Run | Studies", which view the address bar names
// (study-link.js), and the Studies view itself, wired to the Run view through the few calls
// main.js makes (`mountStudies`). A link without `view` is the Run view's, unchanged.

import { ViewTabs } from './view-tabs.js';
import { StudiesView } from './studies-view.js';
import { readViewLink } from './study-link.js';

/**
 * @typedef {object} RunViewHooks what the Run view gives the Studies view
 * @property {{name: string, label: string, unit: string}[]} indices
 * @property {() => string} baseQuery the Run view's run query (share pairs with `v`)
 * @property {() => string} baseSummary the Run view's settings in words
 * @property {() => string} runLink the Run view's link (`?v=…`)
 * @property {(specQuery: string) => void} setBase a Studies link's base spec becomes the Run view's settings
 * @property {() => void} onRunViewShown the Run tab was picked (the Run view runs what it deferred)
 */

/**
 * Builds the tab bar and the Studies view (`#view-tabs`, `#view-studies` in index.html).
 * @param {RunViewHooks} run
 */
export function mountStudies(run) {
  const panel = document.getElementById('view-studies');
  const bar = document.getElementById('view-tabs');
  if (!panel || !bar) throw new Error('#view-studies or #view-tabs is missing from index.html');
  const studies = new StudiesView(panel, {
    indices: run.indices,
    baseQuery: run.baseQuery,
    baseSummary: run.baseSummary,
    setBase: run.setBase,
    writeUrl: (search, push) => {
      if (location.search === search) return;
      if (push) history.pushState({ q: search }, '', search);
      else history.replaceState({ q: search }, '', search);
    },
  });
  const tabs = new ViewTabs(bar, (view) => {
    if (view === tabs.view) return;
    const search = view === 'studies' ? studies.link() : run.runLink();
    if (location.search !== search) history.pushState({ q: search }, '', search);
    show(view);
    if (view === 'run') run.onRunViewShown();
  });
  /** @param {'run' | 'studies'} view */
  const show = (view) => {
    tabs.show(view);
    if (view !== 'studies') return;
    // The studies are asked for when the view is first shown: a Run-view page makes no request more.
    if (!loading) loading = studies.load();
    studies.refreshBase();
  };
  /** @type {Promise<void> | null} */
  let loading = null;
  tabs.show('run');
  return {
    /** Whether the Studies view is shown. */
    active: () => tabs.view === 'studies',
    /**
     * Shows the view the address bar names; for the Studies view, opens its link (which reruns
     * its study). Returns whether the Studies view took the location.
     */
    fromLocation() {
      const link = readViewLink(location.search);
      show(link.view);
      if (link.view === 'studies') studies.openLink(link.query);
      return link.view === 'studies';
    },
    /** The Run view's settings changed. */
    refreshBase: () => {
      if (tabs.view === 'studies') studies.refreshBase();
    },
    describe: () => studies.describe(),
  };
}

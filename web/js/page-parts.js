// @ts-check
// The page's parts, for the modules main.js wires: its elements by id, the view and schema
// built from the hello (state.js), and the parts built with the page that the view does not
// hold (the contact map, the teaching layer, the Studies view).

import { state } from './state.js';

/** @typedef {import('./state.js').View} View */
/** @typedef {import('./run-spec.js').SpecSchema} SpecSchema */

/**
 * The element with this id, checked to be of the given type.
 * @template {Element} T
 * @param {string} id
 * @param {{new (...args: any[]): T}} type
 * @returns {T}
 */
export function $as(id, type) {
  const el = document.getElementById(id);
  if (!(el instanceof type)) throw new Error(`#${id} is missing or not a ${type.name}`);
  return el;
}

/** @param {string} id */
export const $ = (id) => $as(id, HTMLElement);

/**
 * The parts built with the page that are not in the view.
 * @type {{contactMap: import('./contact-map.js').ContactMap | null, teaching: import('./teaching.js').Teaching | null, studies: ReturnType<typeof import('./studies/studies-page.js').mountStudies> | null}}
 */
export const parts = {
  /** The speed × road class contact map next to the controls (built with the page). */
  contactMap: null,
  /** The teaching layer (teaching.js), built with the page. */
  teaching: null,
  // --- studies view ---
  /** The tab bar and the Studies view (built with the page). */
  studies: null,
};

// --- studies view ---
/** The Studies view is shown. */
export const studiesActive = () => parts.studies?.active() ?? false;

/** @returns {View} */
export function view() {
  if (!state.view) throw new Error('the page is not built yet (no hello from the server)');
  return state.view;
}

/** @returns {SpecSchema} */
export function schema() {
  if (!state.schema) throw new Error('no schema yet (no hello from the server)');
  return state.schema;
}

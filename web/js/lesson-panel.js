// @ts-check
// The open lesson's box: the step's text and what to look for, the panel it points at outlined
// and scrolled to, Previous / Next, the step's link to hand out, and a way back to the step's
// own settings when they were changed.

import { LESSONS, lessonById, stepLink } from './lessons.js';

/** @typedef {import('./lessons.js').Lesson} Lesson */

/** Class of the element a lesson step points at. */
export const TARGET_CLASS = 'lesson-target';

export class LessonPanel {
  /**
   * @param {{box: HTMLElement, select: HTMLSelectElement}} parts the floating box and the sidebar's selector
   * @param {{open: (search: string) => void, close: () => void}} actions open a step's link (a new
   *   history entry), close the lesson (the link keeps the settings)
   */
  constructor(parts, actions) {
    this.parts = parts;
    this.actions = actions;
    /** @type {{lesson: Lesson, step: number} | null} */
    this.shown = null;
    /** @type {Element | null} */
    this.target = null;
    /** @type {string | null} what the box shows now (it is rebuilt only when that changes) */
    this.key = null;
    for (const l of LESSONS) {
      const opt = document.createElement('option');
      opt.value = l.id;
      opt.textContent = `${l.title} (${l.steps.length} steps)`;
      parts.select.appendChild(opt);
    }
    parts.select.addEventListener('change', () => {
      const l = lessonById(parts.select.value);
      if (l) actions.open(stepLink(l, 1));
    });
  }

  /**
   * Shows a step (or nothing, for null).
   * @param {{lesson: string, step: number} | null} open
   * @param {boolean} edited whether the settings differ from the step's own
   */
  show(open, edited) {
    const key = JSON.stringify([open, edited]);
    if (key === this.key) return;
    this.key = key;
    const lesson = open ? lessonById(open.lesson) : null;
    const { box, select } = this.parts;
    select.value = lesson ? lesson.id : '';
    if (!lesson || !open) {
      this.shown = null;
      box.hidden = true;
      box.replaceChildren();
      this.point(null);
      return;
    }
    this.shown = { lesson, step: open.step };
    const step = lesson.steps[open.step - 1];
    const n = lesson.steps.length;
    const el = (/** @type {string} */ tag, /** @type {string} */ cls, /** @type {string} */ text) => {
      const e = document.createElement(tag);
      if (cls) e.className = cls;
      if (text) e.textContent = text;
      return e;
    };
    const head = el('div', 'lesson-head', '');
    const title = el('h2', '', `${lesson.title}`);
    const count = el('span', 'hint', ` step ${open.step} of ${n}`);
    count.dataset.testid = 'lesson-step';
    title.append(count);
    const close = el('button', 'lesson-close', '×');
    close.setAttribute('aria-label', 'Close the lesson');
    close.dataset.testid = 'lesson-close';
    close.addEventListener('click', () => this.actions.close());
    head.append(title, close);
    const text = el('p', '', step.text);
    text.dataset.testid = 'lesson-text';
    const look = el('p', 'lesson-look', '');
    look.append(el('strong', '', 'Look for: '), step.look);
    const nav = el('div', 'buttons', '');
    const prev = /** @type {HTMLButtonElement} */ (el('button', '', '← Previous'));
    prev.disabled = open.step <= 1;
    prev.dataset.testid = 'lesson-prev';
    prev.addEventListener('click', () => this.actions.open(stepLink(lesson, open.step - 1)));
    const next = /** @type {HTMLButtonElement} */ (el('button', '', open.step < n ? 'Next →' : 'Done'));
    next.dataset.testid = 'lesson-next';
    next.addEventListener('click', () => (open.step < n ? this.actions.open(stepLink(lesson, open.step + 1)) : this.actions.close()));
    nav.append(prev, next);
    const parts = [head, text, look];
    if (edited) {
      const note = el('p', 'hint lesson-edited', 'You changed the settings of this step. ');
      const reset = el('button', 'link-button', 'Back to the step’s settings');
      reset.dataset.testid = 'lesson-reset';
      reset.addEventListener('click', () => this.actions.open(stepLink(lesson, open.step)));
      note.append(reset);
      parts.push(note);
    }
    const link = /** @type {HTMLInputElement} */ (el('input', 'lesson-link', ''));
    link.readOnly = true;
    link.value = `${location.origin}${location.pathname}${stepLink(lesson, open.step)}`;
    link.setAttribute('aria-label', 'link to this step');
    link.dataset.testid = 'lesson-link';
    link.addEventListener('focus', () => link.select());
    parts.push(nav, link);
    box.replaceChildren(...parts);
    box.hidden = false;
    this.point(document.getElementById(step.target));
  }

  /**
   * Outlines the element the step points at (and only it).
   * @param {Element | null} target
   */
  point(target) {
    if (this.target && this.target !== target) this.target.classList.remove(TARGET_CLASS);
    this.target = target;
    target?.classList.add(TARGET_CLASS);
  }

  /** Scrolls the pointed element into view (once its run is drawn, so the layout stands). */
  reveal() {
    this.target?.scrollIntoView({ block: 'center' });
  }
}

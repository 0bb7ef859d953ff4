// @ts-check
// The form of one study, generated from its parameters in `/api/studies`: a labelled box per
// parameter (a list is one comma-separated box, a choice a selector), its unit and allowed
// values beside it, the server's default as the box's starting text. The form only collects
// texts; the server checks them and its refusal is shown on the field it names.

import { allowedText, paramInputText, emptyMeans } from './study-catalog.js';

/** @typedef {import('./study-catalog.js').StudyInfo} StudyInfo */

export class StudyForm {
  /**
   * @param {HTMLElement} root emptied and filled
   * @param {StudyInfo} study
   * @param {() => void} onSubmit Enter in a box
   */
  constructor(root, study, onSubmit) {
    this.root = root;
    this.study = study;
    /** @type {Map<string, HTMLInputElement | HTMLSelectElement>} */
    this.inputs = new Map();
    root.replaceChildren();
    for (const p of study.params) {
      const id = `study-${study.name}-${p.name}`;
      const row = document.createElement('div');
      row.className = 'study-param';
      row.dataset.param = p.name;
      const label = document.createElement('label');
      label.htmlFor = id;
      label.textContent = p.label + (p.unit ? ` (${p.unit})` : '');
      /** @type {HTMLInputElement | HTMLSelectElement} */
      let input;
      if (p.kind === 'choice') {
        const sel = document.createElement('select');
        for (const c of p.choices ?? []) {
          const opt = document.createElement('option');
          opt.value = c;
          opt.textContent = c;
          sel.appendChild(opt);
        }
        input = sel;
      } else {
        const box = document.createElement('input');
        box.type = 'text';
        box.inputMode = p.kind === 'list' ? 'text' : 'decimal';
        box.spellcheck = false;
        box.autocomplete = 'off';
        box.placeholder = emptyMeans(p) ? "the run spec's own" : '';
        box.addEventListener('keydown', (ev) => {
          if (ev.key === 'Enter') onSubmit();
        });
        input = box;
      }
      input.id = id;
      input.name = p.name;
      input.dataset.testid = `study-param-${p.name}`;
      const hint = document.createElement('p');
      hint.className = 'hint';
      hint.id = `${id}-hint`;
      hint.textContent = [allowedText(p), emptyMeans(p)].filter(Boolean).join('; ');
      if (p.description) hint.title = p.description;
      input.setAttribute('aria-describedby', hint.id);
      row.append(label, input, hint);
      root.appendChild(row);
      this.inputs.set(p.name, input);
    }
    this.reset();
  }

  /** Every box back to the server's default. */
  reset() {
    for (const p of this.study.params) {
      const input = this.inputs.get(p.name);
      if (input) input.value = paramInputText(p.default);
    }
    this.markInvalid(null);
  }

  /**
   * Sets the boxes of the parameters given (the others keep their text).
   * @param {Map<string, string> | Record<string, unknown>} values
   */
  setValues(values) {
    const entries = values instanceof Map ? [...values] : Object.entries(values);
    for (const [name, v] of entries) {
      const input = this.inputs.get(name);
      if (input) input.value = paramInputText(v);
    }
  }

  /**
   * The parameters as typed, in the server's order; a box left as its default is still given
   * (the link then says every number).
   * @returns {[string, string][]}
   */
  values() {
    return this.study.params.map((p) => [p.name, this.inputs.get(p.name)?.value.trim() ?? '']);
  }

  /**
   * Marks the box the server's refusal names (null: none).
   * @param {string | null} name
   */
  markInvalid(name) {
    for (const [n, input] of this.inputs) {
      const bad = n === name;
      input.classList.toggle('invalid', bad);
      if (bad) input.setAttribute('aria-invalid', 'true');
      else input.removeAttribute('aria-invalid');
    }
  }

  /** @param {boolean} disabled */
  setDisabled(disabled) {
    for (const input of this.inputs.values()) input.disabled = disabled;
  }
}

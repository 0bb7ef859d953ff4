// @ts-check
// The run controls, built from the schema the server sends: every field whose `control` is
// "slider" gets a slider with an editable numeric box, every "select" field a selector with
// the field's `options` (choices) or `suggestions` (round numbers); labels are the fields'
// `label`s. Every change is reported as either part of a gesture in progress ("drag") or a
// committed value ("commit").

import { setText, setProp } from './dom-write.js';

/** @typedef {import('./run-spec.js').SpecSchema} SpecSchema */
/** @typedef {import('./run-spec.js').Field} Field */
/** @typedef {import('./run-spec.js').Values} Values */
/** @typedef {import('./run-spec.js').SpecError} SpecError */
/** @typedef {import('./protocol.js').SpecValue} SpecValue */
/**
 * @typedef {{kind: 'slider', field: Field, range: HTMLInputElement, box: HTMLInputElement}
 *   | {kind: 'select', field: Field, select: HTMLSelectElement}} Input
 */

/** Seconds the indices need after the start-up transient (the server refuses shorter runs). */
const INDEX_WINDOW_MIN_S = 0.5;

export class Controls {
  /**
   * @param {HTMLElement} root
   * @param {SpecSchema} schema
   * @param {(name: string, value: SpecValue, phase: 'drag' | 'commit') => void} onChange
   * @param {(error: SpecError | null, name: string) => void} onInvalid a numeric box holds a bad value
   */
  constructor(root, schema, onChange, onInvalid) {
    this.root = root;
    this.schema = schema;
    this.onChange = onChange;
    this.onInvalid = onInvalid;
    /** @type {Map<string, Input>} */
    this.inputs = new Map();
    root.replaceChildren();
    const fields = [...schema.fields.values()];
    for (const f of fields) if (f.control === 'slider') this.addSlider(f);
    for (const f of fields) if (f.control === 'select') this.addSelector(f);
  }

  /** Names of the fields that have a control, in page order. */
  names() {
    return [...this.inputs.keys()];
  }

  /** @param {Field} f */
  addSlider(f) {
    const name = f.name;
    const min = f.min ?? 0;
    const max = f.max ?? 1;
    const step = niceStep((max - min) / 1000);
    const unit = f.unit ?? '';
    const wrap = document.createElement('div');
    wrap.className = 'control slider';
    wrap.innerHTML = `
      <div class="control-head">
        <label for="num-${name}"></label>
        <span class="numbox"><input id="num-${name}" data-testid="num-${name}" type="text" inputmode="decimal"
          autocomplete="off" spellcheck="false"><span class="unit"></span></span>
      </div>
      <input id="slider-${name}" data-testid="slider-${name}" type="range" min="${min}" max="${max}" step="${step}">
      <div class="control-foot"><span>${min}</span><span class="derived" id="derived-${name}" data-testid="derived-${name}"></span><span>${max}</span></div>`;
    // Texts from the server go in as text, never as markup.
    setText(wrap.querySelector('label'), f.label ?? name);
    setText(wrap.querySelector('.unit'), unit);
    this.root.appendChild(wrap);
    const range = /** @type {HTMLInputElement} */ (wrap.querySelector('input[type=range]'));
    const box = /** @type {HTMLInputElement} */ (wrap.querySelector('input[type=text]'));
    range.setAttribute('aria-label', `${f.description ?? f.label ?? name}${unit ? ` (${unit})` : ''}`);
    if (f.description) wrap.title = f.description;
    const decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    const fromRange = () => Number(Number(range.value).toFixed(decimals));
    range.addEventListener('input', () => {
      const v = fromRange();
      box.value = String(v);
      box.classList.remove('invalid');
      this.onChange(name, v, 'drag');
    });
    range.addEventListener('change', () => this.onChange(name, fromRange(), 'commit'));
    const commitBox = () => {
      const r = this.schema.check(name, box.value);
      if (r.error) {
        box.classList.add('invalid');
        this.onInvalid(r.error, name);
        return;
      }
      box.classList.remove('invalid');
      this.onInvalid(null, name);
      range.value = String(r.value);
      this.onChange(name, r.value, 'commit');
    };
    box.addEventListener('change', commitBox);
    box.addEventListener('keydown', (e) => {
      if (e.key === 'Enter') commitBox();
    });
    this.inputs.set(name, { kind: 'slider', field: f, range, box });
  }

  /** @param {Field} f */
  addSelector(f) {
    const name = f.name;
    const wrap = document.createElement('label');
    wrap.className = 'control row';
    wrap.htmlFor = `sel-${name}`;
    wrap.textContent = f.label ?? name;
    const select = document.createElement('select');
    select.id = `sel-${name}`;
    select.dataset.testid = `sel-${name}`;
    select.title = f.description ?? name;
    wrap.appendChild(select);
    this.root.appendChild(wrap);
    select.addEventListener('change', () => {
      const r = this.schema.check(name, select.value);
      if (!r.error) this.onChange(name, r.value, 'commit');
    });
    this.inputs.set(name, { kind: 'select', field: f, select });
  }

  /**
   * Options of a selector: the field's choices, or its suggestions inside its range, and
   * always the current value.
   * @param {Field} f
   * @param {SpecValue} current
   * @param {Values} values
   * @returns {SpecValue[]}
   */
  optionsFor(f, current, values) {
    if (f.type === 'choice') return f.options ?? [];
    let base = (f.suggestions ?? [f.default]).filter(
      (v) => typeof v === 'number' && (f.min === undefined || v >= f.min) && (f.max === undefined || v <= f.max),
    );
    if (f.name === 'duration_s') {
      // The indices need a window after the start-up transient.
      const transient = this.schema.numberOf(values, 'transient_s', 0);
      base = base.filter((v) => typeof v === 'number' && v >= transient + INDEX_WINDOW_MIN_S);
    }
    if (!base.includes(current)) base = [...base, current].sort((a, b) => Number(a) - Number(b));
    return base;
  }

  /**
   * Shows the given values (a full map of the run's fields).
   * @param {Values} values
   */
  setValues(values) {
    for (const [name, input] of this.inputs) {
      const v = this.schema.valueOf(values, name) ?? '';
      if (input.kind === 'slider') {
        input.range.value = String(v);
        if (document.activeElement !== input.box || !input.box.classList.contains('invalid')) input.box.value = String(v);
        input.box.classList.remove('invalid');
      } else {
        const f = input.field;
        const opts = this.optionsFor(f, v, values);
        const texts = opts.map(String);
        const have = [...input.select.options].map((o) => o.value);
        if (have.join('|') !== texts.join('|')) {
          input.select.replaceChildren(
            ...opts.map((o) => {
              const opt = document.createElement('option');
              opt.value = String(o);
              opt.textContent = f.type !== 'choice' && f.unit ? `${o} ${f.unit}` : String(o);
              const help = f.option_descriptions?.[String(o)];
              if (help) opt.title = help;
              return opt;
            }),
          );
        }
        input.select.value = String(v);
      }
    }
    this.showDerived(values);
  }

  /** @param {Values} values */
  showDerived(values) {
    const derived = this.root.querySelector('#derived-speed_rpm');
    if (derived) {
      const rpm = this.schema.numberOf(values, 'speed_rpm', NaN);
      const r = this.schema.valueOf(values, 'vehicle.rolling_radius_m');
      setText(derived, typeof r === 'number' ? `v = ${vehicleSpeedKmh(rpm, r).toFixed(1)} km/h` : '');
      setProp(/** @type {HTMLElement} */ (derived), 'title', `v = π·n·r/30 with r = ${r} m`);
    }
  }

  /**
   * Reflects a value dragged on a slider in its box without re-rendering the rest.
   * @param {string} name
   * @param {SpecValue} value
   * @param {Values} values
   */
  echo(name, value, values) {
    const input = this.inputs.get(name);
    if (input?.kind === 'slider') input.box.value = String(value);
    this.showDerived(values);
  }
}

/**
 * Vehicle speed (km/h) for a wheel speed n (rpm) and rolling radius r (m): v = π n r / 30.
 * @param {number} rpm
 * @param {number} radiusM
 */
export function vehicleSpeedKmh(rpm, radiusM) {
  return ((Math.PI * rpm * radiusM) / 30) * 3.6;
}

/**
 * The 1-2-5 step at or below `raw`.
 * @param {number} raw
 */
export function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const m = raw / p;
  return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

// @ts-check
// The run controls, built from the schema the server sends: every field whose `control` is
// "slider" gets a slider with an editable numeric box, every "select" field a selector with
// the field's `options` (choices) or `suggestions` (round numbers); labels are the fields'
// `label`s. Every other field gets a box (or a selector of its choices) in the collapsed
// "advanced" section, grouped by the part of the spec it belongs to (`vehicle.`, `motor.`), with
// its unit, range and suggestions: the bearing and tyre stiffness, the masses and every other
// parameter are reachable, and go into the run and the link like the sliders.
//
// Every change is reported as either part of a gesture in progress ("drag") or a committed
// value ("commit"). A gesture is a pointer drag (committed on release) or a run of key presses
// on one slider (committed KEY_GESTURE_IDLE_MS after the last, or when the slider loses focus):
// one gesture, one history entry. A key moves a slider by about 1 % of its range (arrows),
// 10 % (Page Up/Down), or to its ends (Home/End).

import { setText, setProp } from './dom-write.js';
import { formatValue } from './format.js';

/** @typedef {import('./run-spec.js').SpecSchema} SpecSchema */
/** @typedef {import('./run-spec.js').Field} Field */
/** @typedef {import('./run-spec.js').Values} Values */
/** @typedef {import('./run-spec.js').SpecError} SpecError */
/** @typedef {import('./protocol.js').SpecValue} SpecValue */
/**
 * @typedef {{kind: 'slider', field: Field, range: HTMLInputElement, box: HTMLInputElement}
 *   | {kind: 'select', field: Field, select: HTMLSelectElement}
 *   | {kind: 'box', field: Field, box: HTMLInputElement}} Input
 */

/** Seconds the indices need after the start-up transient (the server refuses shorter runs). */
const INDEX_WINDOW_MIN_S = 0.5;
/** A keyboard gesture ends this long after its last key press (ms). */
export const KEY_GESTURE_IDLE_MS = 500;
/** Share of a slider's range one arrow key moves it, and one Page Up/Down. */
export const KEY_STEP_FRACTION = 0.01;
export const PAGE_STEP_FRACTION = 0.1;

export class Controls {
  /**
   * @param {HTMLElement} root
   * @param {SpecSchema} schema
   * @param {(name: string, value: SpecValue, phase: 'drag' | 'commit') => void} onChange
   * @param {(error: SpecError | null, name: string) => void} onInvalid a numeric box holds a bad value
   * @param {HTMLElement | null} [advanced] where the fields without a control of their own go
   */
  constructor(root, schema, onChange, onInvalid, advanced = null) {
    this.root = root;
    this.schema = schema;
    this.onChange = onChange;
    this.onInvalid = onInvalid;
    /** @type {Map<string, Input>} */
    this.inputs = new Map();
    /** @type {Map<string, ReturnType<typeof setTimeout>>} pending ends of keyboard gestures per slider */
    this.keyTimers = new Map();
    root.replaceChildren();
    const fields = [...schema.fields.values()];
    for (const f of fields) if (f.control === 'slider') this.addSlider(f);
    for (const f of fields) if (f.control === 'select') this.addSelector(f);
    /** @type {Map<string, HTMLElement>} the advanced section's groups, by spec part */
    this.groups = new Map();
    this.advanced = advanced;
    if (advanced) {
      advanced.replaceChildren();
      for (const f of fields) if (!f.control) this.addAdvanced(advanced, f);
    }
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
    // Keys step by a share of the range (the native step is the fine one a pointer needs); a
    // run of presses is one gesture, committed once the keys rest.
    const keyStep = niceStepNear((max - min) * KEY_STEP_FRACTION);
    const pageStep = niceStepNear((max - min) * PAGE_STEP_FRACTION);
    range.addEventListener('keydown', (e) => {
      const now = Number(range.value);
      const to = keyTarget(e.key, now, { min, max, keyStep, pageStep });
      if (to === null || e.altKey || e.ctrlKey || e.metaKey) return;
      e.preventDefault();
      const v = Number(to.toFixed(decimals));
      range.value = String(v);
      box.value = String(v);
      box.classList.remove('invalid');
      this.onChange(name, v, 'drag');
      this.endKeyGestureLater(name, fromRange);
    });
    range.addEventListener('blur', () => this.endKeyGesture(name, fromRange));
    const commitBox = () => {
      const value = this.checkBox(box, name, box.value);
      if (value === null) return;
      range.value = String(value);
      this.onChange(name, value, 'commit');
    };
    box.addEventListener('change', commitBox);
    box.addEventListener('keydown', (e) => {
      if (e.key === 'Enter') commitBox();
    });
    this.inputs.set(name, { kind: 'slider', field: f, range, box });
  }

  /**
   * Checks what was typed into `box` for field `name`: the value, or null after marking the
   * box invalid and reporting the error (which also clears an earlier one on success).
   * @param {HTMLInputElement} box
   * @param {string} name
   * @param {string} text
   * @returns {SpecValue | null}
   */
  checkBox(box, name, text) {
    const r = this.schema.check(name, text);
    box.classList.toggle('invalid', r.error !== undefined);
    this.onInvalid(r.error ?? null, name);
    return r.error === undefined ? r.value : null;
  }

  /**
   * Ends a slider's keyboard gesture KEY_GESTURE_IDLE_MS after its last key press.
   * @param {string} name
   * @param {() => number} value the slider's value then
   */
  endKeyGestureLater(name, value) {
    const t = this.keyTimers.get(name);
    if (t !== undefined) clearTimeout(t);
    this.keyTimers.set(name, setTimeout(() => this.endKeyGesture(name, value), KEY_GESTURE_IDLE_MS));
  }

  /**
   * Commits a slider's keyboard gesture now, if one is open.
   * @param {string} name
   * @param {() => number} value
   */
  endKeyGesture(name, value) {
    const t = this.keyTimers.get(name);
    if (t === undefined) return;
    clearTimeout(t);
    this.keyTimers.delete(name);
    this.onChange(name, value(), 'commit');
  }

  /**
   * A field of the advanced section: a box with its unit and range (suggestions offered as a
   * list), or a selector of its choices, in the group of its spec part.
   * @param {HTMLElement} container
   * @param {Field} f
   */
  addAdvanced(container, f) {
    const name = f.name;
    const part = name.includes('.') ? name.slice(0, name.indexOf('.')) : '';
    let group = this.groups.get(part);
    if (!group) {
      const fs = document.createElement('fieldset');
      fs.className = 'advanced-group';
      fs.dataset.testid = `advanced-group-${part || 'run'}`;
      const legend = document.createElement('legend');
      legend.textContent = part ? part[0].toUpperCase() + part.slice(1) : 'Run and road';
      fs.appendChild(legend);
      container.appendChild(fs);
      this.groups.set(part, fs);
      group = fs;
    }
    const wrap = document.createElement('div');
    wrap.className = 'control advanced-field';
    wrap.dataset.field = name;
    const label = document.createElement('label');
    label.htmlFor = `adv-${name}`;
    label.textContent = f.label ?? name;
    if (f.description) wrap.title = f.description;
    wrap.appendChild(label);
    const unit = f.unit ?? '';
    if (f.type === 'choice' || f.type === 'boolean') {
      const select = document.createElement('select');
      select.id = `adv-${name}`;
      select.dataset.testid = `adv-${name}`;
      const options = f.type === 'choice' ? (f.options ?? []) : ['true', 'false'];
      select.replaceChildren(
        ...options.map((o) => {
          const opt = document.createElement('option');
          opt.value = String(o);
          opt.textContent = String(o);
          const help = f.option_descriptions?.[String(o)];
          if (help) opt.title = help;
          return opt;
        }),
      );
      select.addEventListener('change', () => {
        const r = this.schema.check(name, select.value);
        if (!r.error) this.onChange(name, r.value, 'commit');
      });
      wrap.appendChild(select);
      group.appendChild(wrap);
      this.inputs.set(name, { kind: 'select', field: f, select });
      return;
    }
    const line = document.createElement('span');
    line.className = 'numbox';
    const box = document.createElement('input');
    box.id = `adv-${name}`;
    box.dataset.testid = `adv-${name}`;
    box.type = 'text';
    box.inputMode = f.type === 'integer' ? 'numeric' : 'decimal';
    box.autocomplete = 'off';
    box.spellcheck = false;
    box.placeholder = String(f.default);
    const unitEl = document.createElement('span');
    unitEl.className = 'unit';
    unitEl.textContent = unit;
    line.append(box, unitEl);
    if (f.suggestions?.length) {
      const list = document.createElement('datalist');
      list.id = `adv-list-${name}`;
      list.replaceChildren(
        ...f.suggestions.map((v) => {
          const o = document.createElement('option');
          o.value = String(v);
          return o;
        }),
      );
      box.setAttribute('list', list.id);
      line.appendChild(list);
    }
    const reset = document.createElement('button');
    reset.type = 'button';
    reset.className = 'reset';
    reset.dataset.testid = `adv-reset-${name}`;
    reset.textContent = '↺';
    reset.title = `back to the default, ${f.default}${unit ? ' ' + unit : ''}`;
    reset.setAttribute('aria-label', `${f.label ?? name}: back to the default`);
    line.appendChild(reset);
    const foot = document.createElement('div');
    foot.className = 'control-foot';
    const range = document.createElement('span');
    range.textContent =
      f.min !== undefined && f.max !== undefined ? `${formatValue(f.min)} to ${formatValue(f.max)}${unit ? ' ' + unit : ''}` : '';
    const def = document.createElement('span');
    def.textContent = `default ${formatValue(Number(f.default))}`;
    foot.append(range, def);
    wrap.append(line, foot);
    group.appendChild(wrap);
    box.setAttribute('aria-label', `${f.label ?? name}${unit ? ` (${unit})` : ''}, ${range.textContent}`);
    const commit = () => {
      const value = this.checkBox(box, name, box.value === '' ? String(f.default) : box.value);
      if (value !== null) this.onChange(name, value, 'commit');
    };
    box.addEventListener('change', commit);
    box.addEventListener('keydown', (e) => {
      if (e.key === 'Enter') commit();
    });
    reset.addEventListener('click', () => {
      box.value = String(f.default);
      commit();
    });
    this.inputs.set(name, { kind: 'box', field: f, box });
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
        setProp(input.range, 'ariaValueText', `${v}${input.field.unit ? ' ' + input.field.unit : ''}`);
        if (document.activeElement !== input.box || !input.box.classList.contains('invalid')) input.box.value = String(v);
        input.box.classList.remove('invalid');
      } else if (input.kind === 'box') {
        if (document.activeElement !== input.box || !input.box.classList.contains('invalid')) {
          input.box.value = String(v);
          input.box.classList.remove('invalid');
        }
        input.box.closest('.advanced-field')?.classList.toggle('changed', values.has(name));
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
        input.select.closest('.advanced-field')?.classList.toggle('changed', values.has(name));
      }
    }
    this.showDerived(values);
    this.showAdvancedCount(values);
  }

  /**
   * The advanced section's summary counts the fields it holds that differ from the defaults.
   * @param {Values} values
   */
  showAdvancedCount(values) {
    const summary = this.advanced?.closest('details')?.querySelector('summary .count');
    if (!summary) return;
    let n = 0;
    for (const [name, input] of this.inputs) if (values.has(name) && input.field.control === undefined) n++;
    setText(summary, n ? `${n} changed` : 'all at their defaults');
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
    if (input?.kind === 'slider') {
      input.box.value = String(value);
      setProp(input.range, 'ariaValueText', `${value}${input.field.unit ? ' ' + input.field.unit : ''}`);
    }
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
 * Where a key press moves a slider: arrows to the next multiple of `keyStep` (from a value on
 * that grid, by one `keyStep`), Page Up/Down by `pageStep`, Home/End to the ends; null for any
 * other key.
 * @param {string} key KeyboardEvent.key
 * @param {number} value the slider's value
 * @param {{min: number, max: number, keyStep: number, pageStep: number}} r
 * @returns {number | null}
 */
export function keyTarget(key, value, { min, max, keyStep, pageStep }) {
  let to;
  if (key === 'Home') to = min;
  else if (key === 'End') to = max;
  else if (key === 'ArrowRight' || key === 'ArrowUp') to = (Math.floor(value / keyStep + 1e-9) + 1) * keyStep;
  else if (key === 'ArrowLeft' || key === 'ArrowDown') to = (Math.ceil(value / keyStep - 1e-9) - 1) * keyStep;
  else if (key === 'PageUp' || key === 'PageDown') {
    // A page is ten key steps or so, landing on the key-step grid.
    to = Math.round((value + (key === 'PageUp' ? pageStep : -pageStep)) / keyStep) * keyStep;
  } else return null;
  return Math.min(max, Math.max(min, to));
}

/**
 * The 1-2-5 step nearest to `raw` (in ratio).
 * @param {number} raw
 */
export function niceStepNear(raw) {
  if (!(raw > 0) || !Number.isFinite(raw)) return 1;
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const m = raw / p;
  const best = [1, 2, 5, 10].reduce((a, b) => (Math.abs(Math.log(b / m)) < Math.abs(Math.log(a / m)) ? b : a));
  return best * p;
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

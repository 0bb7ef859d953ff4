// The run controls, built from the schema: sliders with editable numeric boxes for the
// continuous parameters, selectors for the discrete ones. Every change is reported as
// either part of a gesture in progress ("drag") or a committed value ("commit").

import { setText, setProp } from './dom-write.js';

const SLIDERS = ['damping_ns_per_m', 'speed_rpm', 'eccentricity_mm'];
const SLIDER_LABELS = {
  damping_ns_per_m: 'Damping c',
  speed_rpm: 'Motor speed n',
  eccentricity_mm: 'Static eccentricity e₀',
};
const SELECTORS = [
  { name: 'road_class', label: 'Road class (ISO 8608)' },
  { name: 'seed', label: 'Road seed' },
  { name: 'duration_s', label: 'Duration' },
  { name: 'model', label: 'Model' },
];
const SEED_CHOICES = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10];
const DURATION_CHOICES = [1, 2, 3, 5, 10, 20, 30, 60, 120];

export class Controls {
  /**
   * @param {HTMLElement} root
   * @param {import('./run-spec.js').SpecSchema} schema
   * @param {(name:string, value:any, phase:'drag'|'commit') => void} onChange
   * @param {(error:object|null, name:string) => void} onInvalid a numeric box holds a bad value
   */
  constructor(root, schema, onChange, onInvalid) {
    this.root = root;
    this.schema = schema;
    this.onChange = onChange;
    this.onInvalid = onInvalid;
    this.inputs = new Map();
    root.replaceChildren();
    for (const name of SLIDERS) if (schema.field(name)) this.addSlider(name);
    for (const sel of SELECTORS) if (schema.field(sel.name)) this.addSelector(sel);
  }

  addSlider(name) {
    const f = this.schema.field(name);
    const step = niceStep((f.max - f.min) / 1000);
    const wrap = document.createElement('div');
    wrap.className = 'control slider';
    wrap.innerHTML = `
      <div class="control-head">
        <label for="num-${name}">${SLIDER_LABELS[name] ?? f.description}</label>
        <span class="numbox"><input id="num-${name}" data-testid="num-${name}" type="text" inputmode="decimal"
          autocomplete="off" spellcheck="false"><span class="unit">${f.unit}</span></span>
      </div>
      <input id="slider-${name}" data-testid="slider-${name}" type="range" min="${f.min}" max="${f.max}" step="${step}"
        aria-label="${f.description} (${f.unit})">
      <div class="control-foot"><span>${f.min}</span><span class="derived" id="derived-${name}" data-testid="derived-${name}"></span><span>${f.max}</span></div>`;
    this.root.appendChild(wrap);
    const range = wrap.querySelector('input[type=range]');
    const box = wrap.querySelector('input[type=text]');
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
    this.inputs.set(name, { kind: 'slider', range, box });
  }

  addSelector({ name, label }) {
    const f = this.schema.field(name);
    const wrap = document.createElement('label');
    wrap.className = 'control row';
    wrap.htmlFor = `sel-${name}`;
    wrap.textContent = label;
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
    this.inputs.set(name, { kind: 'select', select, field: f });
  }

  /** Options of a selector: the schema's choices, or round values inside its range. */
  optionsFor(name, f, current, values) {
    if (f.type === 'choice') return f.options;
    let base = name === 'seed' ? SEED_CHOICES : name === 'duration_s' ? DURATION_CHOICES : [f.default];
    base = base.filter((v) => v >= f.min && v <= f.max);
    if (name === 'duration_s') {
      // The indices need 0.5 s after the start-up transient.
      const transient = this.schema.valueOf(values, 'transient_s') ?? 0;
      base = base.filter((v) => v >= transient + 0.5);
    }
    if (!base.includes(current)) base = [...base, current].sort((a, b) => a - b);
    return base;
  }

  /** Shows the given values (a full map of the run's fields). */
  setValues(values) {
    for (const [name, input] of this.inputs) {
      const v = this.schema.valueOf(values, name);
      if (input.kind === 'slider') {
        input.range.value = String(v);
        if (document.activeElement !== input.box || !input.box.classList.contains('invalid')) input.box.value = String(v);
        input.box.classList.remove('invalid');
      } else {
        const opts = this.optionsFor(name, input.field, v, values);
        const texts = opts.map(String);
        const have = [...input.select.options].map((o) => o.value);
        if (have.join('|') !== texts.join('|')) {
          input.select.replaceChildren(
            ...opts.map((o) => {
              const opt = document.createElement('option');
              opt.value = String(o);
              opt.textContent = name === 'duration_s' ? `${o} s` : String(o);
              return opt;
            }),
          );
        }
        input.select.value = String(v);
      }
    }
    this.showDerived(values);
  }

  showDerived(values) {
    const derived = this.root.querySelector('#derived-speed_rpm');
    if (derived) {
      const rpm = this.schema.valueOf(values, 'speed_rpm');
      const r = this.schema.valueOf(values, 'vehicle.rolling_radius_m');
      setText(derived, typeof r === 'number' ? `v = ${vehicleSpeedKmh(rpm, r).toFixed(1)} km/h` : '');
      setProp(derived, 'title', `v = π·n·r/30 with r = ${r} m`);
    }
    setText(this.root.querySelector('#derived-damping_ns_per_m'), '');
  }

  /** Reflects a value dragged on a slider in its box without re-rendering the rest. */
  echo(name, value, values) {
    const input = this.inputs.get(name);
    if (input?.kind === 'slider') input.box.value = String(value);
    this.showDerived(values);
  }
}

/** Vehicle speed (km/h) for a wheel speed n (rpm) and rolling radius r (m): v = π n r / 30. */
export function vehicleSpeedKmh(rpm, radiusM) {
  return ((Math.PI * rpm * radiusM) / 30) * 3.6;
}

/** The 1-2-5 step at or below `raw`. */
export function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const m = raw / p;
  return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

// @ts-check
// "What am I looking at?": a short, sourced note for every panel and for the controls,
// collapsed by default. The notes that hold numbers take them from the run shown (its modes and
// `accepted.stiffnesses`), never from constants of the page. Sources: the model's documents in
// the repository (docs/model.md, docs/model/*.md) and the literature they list.

import { formatValue } from './format.js';

/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */
/** @typedef {import('./protocol.js').FieldInfo} FieldInfo */

/**
 * A note's text: paragraphs, each a string; built from the run shown (null before the first).
 * @typedef {(run: RunBuffer | null) => string[]} NoteText
 */

/**
 * @typedef {object} NoteDef
 * @property {string} id the note's id (`note-<id>`, data-testid the same)
 * @property {string} anchor id of the element the note goes after (or into, with `inside`)
 * @property {boolean} [inside] put the note at the end of the anchor instead of after it
 * @property {string} [before] id of a child of the anchor to put the note before
 * @property {NoteText} text
 */

/** @param {number | undefined | null} v @param {number} [digits] */
const num = (v, digits = 3) => (typeof v === 'number' && Number.isFinite(v) ? formatValue(v, digits) : '—');

/**
 * The rotor–stator mode's frequency in a run, Hz.
 * @param {RunBuffer | null} run
 */
function rotorStatorHz(run) {
  return run?.modes.find((m) => m.name === 'rotor–stator')?.natural_frequency_hz;
}

/**
 * The note on the UMP's negative stiffness, with the run's numbers.
 * @type {NoteText}
 */
export function umpNote(run) {
  const k = run?.accepted.stiffnesses;
  const model = String(run?.spec?.model ?? 'hdd-as');
  const e0 = typeof run?.spec?.eccentricity_mm === 'number' ? run.spec.eccentricity_mm : NaN;
  const lines = [
    'The unbalanced magnetic pull (UMP): the magnets pull the stator towards the narrowest part of the air gap. The pull grows with the eccentricity e at a rate k_ump = ∂F_ump/∂e, so it acts like a spring of negative stiffness in parallel with the bearing k_b (docs/model/linear-model.md; Luo & Tan 2012, IEEE Trans. Veh. Technol. 61(8):3510). The larger e, the harder the pull that widens it.',
  ];
  if (k) {
    const share = k.ump_n_per_m / k.bearing_n_per_m;
    lines.push(
      `This run: k_ump = ${num(k.ump_n_per_m)} N/m beside k_b = ${num(k.bearing_n_per_m)} N/m, so the bearing holds the stator with k_b − k_ump = ${num(k.bearing_n_per_m - k.ump_n_per_m)} N/m, ${num(100 * share, 3)} % softer.`,
    );
    const f = rotorStatorHz(run);
    const f0 = k.rotor_stator_without_ump_hz;
    if (model === 'hdd-as' && typeof f === 'number' && typeof f0 === 'number') {
      lines.push(
        `That lowers the rotor–stator mode from ${num(f0)} Hz (k_b alone) to ${num(f)} Hz, close to √(1 − k_ump/k_b) = ${num(Math.sqrt(Math.max(0, 1 - share)))} of it. The static offset grows too: e_eq = e₀ k_b/(k_b − k_ump) = ${num(e0 * k.bearing_n_per_m / (k.bearing_n_per_m - k.ump_n_per_m))} mm for e₀ = ${num(e0)} mm (docs/model.md §4).`,
      );
    } else if (model === 'traditional-3dof') {
      lines.push(`This model leaves the negative stiffness out: its rotor–stator mode is ${num(f)} Hz, on k_b alone; the HDD-AS model puts it lower.`);
    } else {
      lines.push('This model has no bearing (stator and rotor are one mass): e stays at e₀ and the pull is a constant force.');
    }
    if (k.ump_n_per_m >= k.bearing_n_per_m) lines.push('Here k_ump ≥ k_b: the bearing cannot hold the stator, which is pulled onto the magnets.');
  }
  return lines;
}

/**
 * What each model variant computes and leaves out.
 * @type {NoteText}
 */
export function modelsNote() {
  return [
    'hdd-as: three masses (body, stator with axle, rotor with rim and tyre), the UMP from the analytic air-gap field at the instantaneous eccentricity at every solver stage, so the pull feeds back on e (its negative stiffness), with the motor’s currents and speed loop (docs/model.md §1–§5).',
    'traditional-3dof: the same three masses, but the UMP computed once at the static e₀ and applied from outside: it leaves out the feedback, so the rotor–stator mode sits on k_b alone (about 51 Hz instead of 40) and e is underestimated.',
    'traditional-2dof: the classical quarter car (Gillespie 1992, Fundamentals of Vehicle Dynamics, ch. 5): motor and wheel are one unsprung mass on the tyre, no bearing; e stays at e₀, so the eccentricity and UMP panels are “not in this model”.',
  ];
}

/**
 * The damping trade-off, with the run's indices.
 * @type {NoteText}
 */
export function dampingNote(run) {
  const i = run?.result?.indices;
  const c = run?.spec?.damping_ns_per_m;
  const lines = [
    'Each index is computed after the start-up transient (transient_s): the RMS of the suspension deflection z_s − z_st, of the tyre dynamic load F_t0 − F_z, of the body acceleration z̈_s and of the eccentricity e (mean included), and the standard deviation of the driving force and the load torque (docs/model.md §9). “Change vs previous” compares with the last committed run; with a run pinned, “this − A” compares with A.',
    'The damping trade-off: the damper’s force c·(ż_s − ż_st) holds the body to the wheel. Near the body mode (about 1 Hz) that cuts the bounce, so more damping lowers the suspension deflection; above about √2 × the body frequency the same force carries the wheel’s faster motion into the body, so more damping raises the body acceleration (Gillespie 1992, ch. 5). Road holding (the tyre load) is best in between: too little damping lets the wheel hop, too much ties the wheel to the body.',
  ];
  if (i && typeof c === 'number') {
    lines.push(
      `This run, c = ${c} N·s/m: deflection ${num(i.suspension_deflection_rms_m * 1e3, 4)} mm, body acceleration ${num(i.sprung_accel_rms_mps2, 4)} m/s², tyre load ${num(i.tire_dynamic_load_rms_n, 4)} N. The lesson “Body bounce and damping” walks through it.`,
    );
  }
  return lines;
}

/**
 * What a transmissibility is and which reading is shown, with the run's static UMP limit.
 * @type {NoteText}
 */
export function transmissibilityNote(run) {
  const k = run?.accepted.stiffnesses;
  const lines = [
    'A transmissibility is the ratio of an output’s amplitude to an input’s, frequency by frequency, for a steady sine input: here |H(f)| of the model linearised about static equilibrium, (K − ω²M + iωC) X = B, for a road input (per metre of road height q) and for the UMP pair (per newton, pulling stator and rotor apart) (docs/model/linear-model.md, “Frequency responses”; paper Figs. 15–16).',
    'Which reading: the plots show the magnitude 20·log₁₀|H| in dB of that linear model, for these settings; not the phase, and not an estimate from this run’s random response. Both are in “Phase, and this run’s own estimate” below: the model’s phase, and the run’s H1 = S_uy/S_uu with its coherence γ² (Bendat & Piersol 2010, §9.2), trustworthy where γ² is near 1. Peaks sit at the dashed natural frequencies; at f → 0 the road responses vanish (the whole car follows the road).',
  ];
  if (k && k.net_bearing_n_per_m > 0) {
    lines.push(
      `UMP → eccentricity starts flat at 1/(k_b − k_ump) = ${num(1 / k.net_bearing_n_per_m)} m/N (${num(20 * Math.log10(1 / k.net_bearing_n_per_m), 4)} dB) and peaks at the rotor–stator mode (${num(rotorStatorHz(run))} Hz).`,
    );
  }
  return lines;
}

/** What each control does, by field name (fields without an entry use their schema description). */
export const CONTROL_NOTES = /** @type {Record<string, string>} */ ({
  speed_rpm: 'The wheel’s speed; the vehicle speed is v = n·π/30·r (shown under the slider). At a fixed frequency the road puts in power per hertz in proportion to v (ISO 8608’s spectrum ∝ n⁻² in cycles/m, docs/model/road-and-spectra.md §1), and the motor’s electrical frequencies scale with n.',
  damping_ns_per_m: 'The suspension damper c between body and stator: the ride trade-off (see the note on the indices).',
  eccentricity_mm: 'The static assembly offset e₀ of the stator in the rotor; the UMP’s negative stiffness makes it grow to e_eq = e₀ k_b/(k_b − k_ump) (docs/model.md §4). Allowed up to a quarter of the air gap.',
  model: 'Which model runs: see “What each model computes”.',
  road_class: 'ISO 8608 road class, A (very good) to H: each class doubles the road’s amplitude (four times its spectrum), so a nearly linear car’s RMS indices double too (docs/model/road-and-spectra.md §1).',
  seed: 'Which random road of that class: the same seed gives the same road, bit for bit; another seed another sample of the same statistics.',
  road_enveloping: 'Whether the tyre sees the road through its contact patch (an average over its length) instead of at a point (docs/model/road-and-spectra.md §9).',
  duration_s: 'Simulated time. The indices and spectra use the part after the start-up transient, so a longer run averages over more road.',
});

/**
 * The controls' note: one line per control of the sidebar, by its label.
 * @param {FieldInfo[]} fields the schema's fields with a control
 * @returns {NoteText}
 */
export function controlsNote(fields) {
  return () => [
    ...fields.map((f) => `${f.label ?? f.name}${f.unit ? ` (${f.unit})` : ''}: ${CONTROL_NOTES[f.name] ?? f.description ?? ''}`),
    'Arrow keys step a slider by about 1 % of its range; “Advanced parameters” holds every other field of the run spec (masses, bearing, tyre, air spring, motor) with the source of its default in docs/parameters.md.',
  ];
}

/**
 * Every note of the Run view.
 * @param {FieldInfo[]} controlFields
 * @returns {NoteDef[]}
 */
export function runViewNotes(controlFields) {
  return [
    { id: 'controls', anchor: 'controls', text: controlsNote(controlFields) },
    { id: 'models', anchor: 'note-controls', text: modelsNote },
    {
      id: 'schematic',
      anchor: 'schematic-key-section',
      inside: true,
      text: () => [
        'The quarter car with its outer-rotor hub motor, the wheel to scale; the masses move with the run’s displacements (or a mode’s), exaggerated by the factor stated under it, played slowed down. The strip below: the air gap to scale (g − e above the stator, g + e below) and e/g, where 100 % is contact (docs/model.md §4–§5).',
      ],
    },
    { id: 'indices', anchor: 'run-info', text: dampingNote },
    { id: 'ump', anchor: 'modes', text: umpNote },
    {
      id: 'time',
      anchor: 'time-panels',
      before: '',
      text: () => [
        'Time histories of the run, sampled at the output rate: the road fades in over the start-up ramp (startup_ramp_s), and the indices skip the transient_s before it settles. With a run pinned, A is grey and dashed. The UMP is the vertical pull on the stator; the currents are the three phases of the six-step drive (docs/model.md §2–§3).',
      ],
    },
    {
      id: 'spectra',
      anchor: 'spectrum-panels',
      before: '',
      text: () => [
        'Amplitude spectra of the signals after the transient: one Hann-windowed FFT of the record, scaled so that a sine of amplitude A reads A (docs/model/road-and-spectra.md §6; Harris 1978). Log–log axes. The dashed lines are the undamped natural frequencies of the linearised model; a click on one (or on a row of the modes table) shows that mode moving.',
      ],
    },
    { id: 'transmissibility', anchor: 'transmissibility-panels', before: '', text: transmissibilityNote },
    {
      id: 'contact-map',
      anchor: 'contact-map-status',
      text: () => [
        'Each cell is a run at that speed and road class with the other settings as they are: ✕ where |e| reaches the air gap g (the rotor touches the stator and the run stops), · where it stays clear. 56 runs of up to 10 s, cached by the server (docs/model/road-and-spectra.md §10).',
      ],
    },
    {
      id: 'compare',
      anchor: 'pinned-info',
      text: () => [
        '“Pin run as A” keeps the run shown; later runs are B. Every plot overlays A (grey, dashed) and the table adds A and B − A. The link holds both, so a colleague who opens it sees the same comparison.',
      ],
    },
  ];
}

export class Notes {
  /** @param {NoteDef[]} defs */
  constructor(defs) {
    /** @type {{def: NoteDef, body: HTMLElement, key: string}[]} */
    this.items = [];
    for (const def of defs) {
      const anchor = document.getElementById(def.anchor);
      if (!anchor) continue;
      const details = document.createElement('details');
      details.className = 'note';
      details.id = `note-${def.id}`;
      details.dataset.testid = `note-${def.id}`;
      const summary = document.createElement('summary');
      summary.textContent = def.id === 'models' ? 'What each model computes' : 'What am I looking at?';
      const body = document.createElement('div');
      body.className = 'note-body';
      details.append(summary, body);
      if (def.inside) anchor.append(details);
      else if (def.before !== undefined) anchor.before(details);
      else anchor.after(details);
      this.items.push({ def, body, key: '' });
    }
    this.update(null);
  }

  /**
   * Writes every note for the run shown (only those whose text changed).
   * @param {RunBuffer | null} run
   */
  update(run) {
    for (const it of this.items) {
      const lines = it.def.text(run);
      const key = lines.join('\n');
      if (key === it.key) continue;
      it.key = key;
      it.body.replaceChildren(
        ...lines.map((t) => {
          const p = document.createElement('p');
          p.textContent = t;
          return p;
        }),
      );
    }
  }
}

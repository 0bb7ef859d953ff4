// @ts-check
// Guided lessons: each a sequence of steps that set the controls (a versioned share query, so a
// step keeps its run after a default changes, see share-link.js), point at a panel and say what
// to look for. A step is a link: `?lesson=<id>&step=<n>` (n from 1) opens the page on it; the
// page writes its settings before them (`?v=6&damping_ns_per_m=3600&lesson=damping&step=2`),
// and settings changed during the step stay in the link.
//
// The physics the steps point at: docs/model.md, docs/model/linear-model.md (modes, the UMP's
// negative stiffness), docs/model/road-and-spectra.md (ISO 8608 roads).

export const LESSON_PARAM = 'lesson';
export const STEP_PARAM = 'step';

/**
 * @typedef {object} LessonStep
 * @property {string} query the step's settings as a share query (`v` first; `pinned=` pins run A)
 * @property {string} target id of the element the step points at (a panel, a table)
 * @property {string} text what the step does
 * @property {string} look what to look for there
 * @property {string} [mode] a natural mode to show moving once the run is done
 */

/**
 * @typedef {object} Lesson
 * @property {string} id
 * @property {string} title
 * @property {LessonStep[]} steps
 */

/** @type {Lesson[]} */
export const LESSONS = [
  {
    id: 'damping',
    title: 'Body bounce and damping',
    steps: [
      {
        query: 'v=6',
        target: 'modes',
        text: 'The defaults: 500 rpm on an ISO B road, damper c = 2300 N·s/m. The body (320 kg) bounces on the air spring at about 1.1 Hz.',
        look: 'The “body” row: undamped f_n and its damping ratio ζ ≈ 0.4. Click the row to see the body move on the air spring, the wheel almost still.',
        mode: 'body',
      },
      {
        query: 'v=6&damping_ns_per_m=3600&pinned=',
        target: 'indices',
        text: 'More damping, c = 3600 N·s/m (B), against the defaults pinned as A (grey, dashed).',
        look: 'Suspension deflection RMS falls, body acceleration RMS rises (column “this − A”): the damper holds the body closer to the wheel, so it also passes more of the wheel’s motion on to the body.',
      },
      {
        query: 'v=6&damping_ns_per_m=3600&pinned=',
        target: 'spectrum-sprung_accel_mps2',
        text: 'Where the extra acceleration comes from: the body-acceleration spectrum, B over A.',
        look: 'Near the body mode (about 1 Hz) B is lower; above it, around the wheel-hop mode (about 8 Hz), B is higher. The RMS sums all frequencies, and the high ones win.',
      },
      {
        query: 'v=6&damping_ns_per_m=3600&pinned=',
        target: 'transmissibility-road-sprung_accel_mps2',
        text: 'The linearised model says the same per metre of road, without the randomness of one road sample.',
        look: 'From about √2 × the body frequency (1.5 Hz) up to the wheel hop the more damped curve (B) lies above A: past that point a damper transmits more, not less (Gillespie 1992, ch. 5). Only at the wheel-hop peak, which damping flattens, does B dip below A.',
      },
    ],
  },
  {
    id: 'wheel-hop',
    title: 'Wheel hop and road holding',
    steps: [
      {
        query: 'v=6',
        target: 'modes',
        text: 'Wheel hop: stator, rotor and wheel (60 kg) bounce together on the tyre spring at about 8 Hz, the body nearly still.',
        look: 'The schematic: stator and rotor move together, in phase, and the tyre spring works.',
        mode: 'wheel hop',
      },
      {
        query: 'v=6',
        target: 'spectrum-tire_dynamic_load_n',
        text: 'Road holding is the tyre’s dynamic load: the less it varies, the steadier the grip.',
        look: 'The tyre-load spectrum peaks at the wheel-hop marker: most of the load variation is wheel hop.',
      },
      {
        query: 'v=6&damping_ns_per_m=1200&pinned=',
        target: 'indices',
        text: 'Too little damping: c = 1200 N·s/m (B) against the defaults (A).',
        look: 'Tyre dynamic load RMS rises: nothing damps the wheel hop any more.',
      },
      {
        query: 'v=6&damping_ns_per_m=3600&pinned=',
        target: 'indices',
        text: 'Too much damping: c = 3600 N·s/m (B) against the defaults (A).',
        look: 'Tyre dynamic load RMS rises again: a stiff damper couples the wheel to the body. Road holding has a best damping between the two.',
      },
    ],
  },
  {
    id: 'ump',
    title: 'UMP, eccentricity and the 40 Hz mode',
    steps: [
      {
        query: 'v=6',
        target: 'schematic',
        text: 'The motor’s magnets pull the stator towards the narrowest part of the air gap: the unbalanced magnetic pull (UMP). The pull grows with the eccentricity e, at a rate k_ump, so it acts like a spring of negative stiffness beside the bearing k_b.',
        look: 'The rotor–stator mode moving: stator against rotor on the bearing. The orange arrow (the pull) grows as e grows, and turns as e changes sign; e/g shows how close the stator comes to the magnets.',
        mode: 'rotor–stator',
      },
      {
        query: 'v=6&model=traditional-3dof&pinned=',
        target: 'modes',
        text: 'The same masses without the pull’s feedback: the traditional 3-DOF model (B) against HDD-AS (A).',
        look: 'The rotor–stator mode is about 51 Hz on the bare bearing k_b and about 40 Hz with k_b − k_ump: the negative stiffness lowers it by √(1 − k_ump/k_b).',
      },
      {
        query: 'v=6&eccentricity_mm=0.3&pinned=',
        target: 'time-eccentricity',
        text: 'Three times the assembly eccentricity: e₀ = 0.3 mm (B) against 0.1 mm (A).',
        look: 'The eccentricity settles about 1.6 × e₀ (e_eq = e₀ k_b/(k_b − k_ump)), and the UMP below it follows: the larger the offset, the stronger the pull that widens it.',
      },
      {
        query: 'v=6&eccentricity_mm=0.3&pinned=',
        target: 'transmissibility-ump-eccentricity_m',
        text: 'How the air gap answers a pull: eccentricity per newton of UMP, the linearised model.',
        look: 'Flat at 1/(k_b − k_ump) below the mode, a peak at the rotor–stator mode, then the mass line. Those curves do not depend on e₀ (a linear model); the time histories did.',
      },
    ],
  },
  {
    id: 'models',
    title: 'What the traditional models miss',
    steps: [
      {
        query: 'v=6&model=traditional-2dof&pinned=',
        target: 'indices',
        text: 'The classical quarter car (B): motor and wheel are one unsprung mass, no bearing, the UMP at the fixed e₀ (Gillespie 1992). A is the HDD-AS model.',
        look: 'The body indices barely change, but the eccentricity stays at e₀ (its RMS is e₀ itself) and the eccentricity and UMP panels are marked “not in this model”.',
      },
      {
        query: 'v=6&model=traditional-3dof&pinned=',
        target: 'indices',
        text: 'Stator and rotor on a bearing, but the UMP computed at the fixed e₀ and applied from outside (B), against HDD-AS (A).',
        look: 'The eccentricity RMS is smaller in B: without the pull’s feedback the model underestimates how far the stator moves towards the magnets.',
      },
      {
        query: 'v=6&model=traditional-3dof&pinned=',
        target: 'spectrum-eccentricity_m',
        text: 'Where the difference lies: the eccentricity spectrum.',
        look: 'The rotor–stator marker of B sits near 51 Hz, A’s near 40 Hz: the traditional model puts the motor’s own resonance in the wrong place.',
      },
    ],
  },
  {
    id: 'roads',
    title: 'Roads and speed',
    steps: [
      {
        query: 'v=6&road_class=A&pinned=',
        target: 'indices',
        text: 'A very good road, ISO 8608 class A (B), against the default class B (A).',
        look: 'Each ISO class doubles the road’s amplitude; the car is nearly linear, so the RMS indices of class A are about half those of class B.',
      },
      {
        query: 'v=6&speed_rpm=1000&pinned=',
        target: 'spectrum-sprung_accel_mps2',
        text: 'The same road at twice the speed: 1000 rpm (B) against 500 rpm (A).',
        look: 'A road wavelength passes twice as often. ISO 8608’s road spectrum ∝ n⁻² (n in cycles/m) becomes ∝ v/f² in time, so at every frequency the road puts in twice the power per hertz: the spectrum rises across the band, and the body, deflection, tyre-load and eccentricity indices rise.',
      },
      {
        query: 'v=6&road_class=C',
        target: 'contact-map',
        text: 'A rougher road, class C, at 500 rpm.',
        look: 'The run stops: the rotor touches the stator (the message says when). The contact map shows which speeds and roads stay clear at these settings.',
      },
    ],
  },
];

/**
 * A lesson by id.
 * @param {string | null} id
 */
export function lessonById(id) {
  return LESSONS.find((l) => l.id === id) ?? null;
}

/**
 * @typedef {object} LessonLocation
 * @property {string | null} lesson the lesson's id, null when the link opens none (or an unknown one)
 * @property {number} step the step, from 1 (clamped to the lesson's steps)
 * @property {string} rest the link's other pairs (its settings), without `?`
 * @property {string | null} problem what was wrong with `lesson`/`step`, if anything
 */

/**
 * Splits a page query into the lesson it opens and the rest (the settings).
 * @param {string} search with or without `?`
 * @returns {LessonLocation}
 */
export function splitLesson(search) {
  const params = new URLSearchParams(search.startsWith('?') ? search.slice(1) : search);
  const id = params.get(LESSON_PARAM);
  const stepText = params.get(STEP_PARAM);
  params.delete(LESSON_PARAM);
  params.delete(STEP_PARAM);
  const rest = [...params].map(([k, v]) => `${encodeURIComponent(k)}=${encodeURIComponent(v)}`).join('&');
  if (id === null) return { lesson: null, step: 1, rest: search.startsWith('?') ? search.slice(1) : search, problem: null };
  const lesson = lessonById(id);
  if (!lesson) {
    return { lesson: null, step: 1, rest, problem: `The link opens the lesson “${id}”, which does not exist (lessons: ${LESSONS.map((l) => l.id).join(', ')}).` };
  }
  const n = stepText === null ? 1 : Number(stepText);
  const ok = Number.isInteger(n) && n >= 1 && n <= lesson.steps.length;
  return {
    lesson: lesson.id,
    step: ok ? n : 1,
    rest,
    problem: ok ? null : `The link opens step “${stepText}” of the lesson “${lesson.title}”, which has steps 1 to ${lesson.steps.length}: showing step 1.`,
  };
}

/**
 * The settings a page query names: its own pairs when it has any, else (a bare lesson link)
 * the step's.
 * @param {LessonLocation} loc
 */
export function settingsQuery(loc) {
  const lesson = lessonById(loc.lesson);
  if (!lesson || loc.rest !== '') return loc.rest;
  return lesson.steps[loc.step - 1].query;
}

/**
 * The pairs a page link ends with while a lesson is open (`&lesson=…&step=…`), or ''.
 * @param {{lesson: string, step: number} | null} open
 */
export function lessonSuffix(open) {
  return open ? `&${LESSON_PARAM}=${encodeURIComponent(open.lesson)}&${STEP_PARAM}=${open.step}` : '';
}

/**
 * The link of a step: its settings, then the lesson and step.
 * @param {Lesson} lesson
 * @param {number} step from 1
 */
export function stepLink(lesson, step) {
  return `?${lesson.steps[step - 1].query}${lessonSuffix({ lesson: lesson.id, step })}`;
}

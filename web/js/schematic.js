// @ts-check
// SVG schematic of the quarter car with the outer-rotor hub motor. The masses move with the
// run's displacements, exaggerated by a stated factor and played back slowed down, or with a
// natural mode of the linearised model (mode-animation.js). The UMP on the stator is an arrow
// scaled to its value; beside the drawing, the air gap magnified to scale and an e/g gauge.
//
//   body m_s ── air spring ‖ damper c ── stator on the axle ── bearing k_b (+ magnetic pull)
//   ── rotor + wheel ── tyre spring k_t ── road q

import { displayUnit } from './units.js';
import { equilibriumEccentricityM, modeExtremes, modeInstant, modeSlowdown } from './mode-animation.js';

const SVG_NS = 'http://www.w3.org/2000/svg';
const W = 340;
/** Height of the drawing of the quarter car (px); below it, the air gap and e/g strip. */
const H = 430;
/** Height of the whole picture (px). */
const H_ALL = 492;
const CX = 150;
const BODY_TOP = 24;
const BODY_H = 58;
const WHEEL_Y = 282;
const RIM_R = 82;
const ROTOR_OUT_R = 64;
const MAGNET_IN_R = 54;
const GAP_PX = 12;
const STATOR_R = MAGNET_IN_R - GAP_PX;
const BEAM_ABOVE_AXLE = 104;
const ROAD_Y = 398;
/** Largest drawn motion of any mass (px) after exaggeration. */
const MOTION_BUDGET_PX = 22;
/** Largest drawn stator offset as a fraction of the drawn air gap. */
const ECC_BUDGET = 0.6;
/** Centre line of the air spring and thickness of its plates (px). */
const AIR_X = CX - 48;
const PLATE_PX = 5;
/** The readout beside the body, one line per quantity; # is the value. */
/** The readout's lines: symbol, the signal shown (its display unit, units.js) and decimals. */
const READOUT_LINES = /** @type {const} */ ([
  ['z_s ', 'sprung_displacement_m', 2],
  ['z_st', 'stator_displacement_m', 2],
  ['z_r ', 'rotor_displacement_m', 2],
  ['q   ', 'road_height_m', 2],
  ['e  ', 'eccentricity_m', 3],
  ['F_ump', 'ump_fy_n', 0],
]);
/** Top of the strip below the drawing: the air gap to scale and the e/g gauge (px). */
const STRIP_Y = H + 4;
/** The air-gap inset: its left and top, the drawn air gap g (px), magnet and stator heights. */
const INSET_X = 8;
const INSET_TOP = STRIP_Y + 2;
const INSET_GAP_PX = 16;
const INSET_MAG_PX = 4;
const INSET_STATOR_PX = 14;
const INSET_W = 40;
/** The e/g gauge: its left, top and length (px); it ends at e/g = 1, contact. */
const GAUGE_X = 160;
const GAUGE_Y = STRIP_Y + 22;
const GAUGE_LEN = 130;
/** Longest UMP arrow (px): the largest |F_ump| of the run (or of the mode's cycle). */
const ARROW_MAX_PX = 40;
/** Largest share of the drawn air gap a mode's stator offset may take. */
const MODE_GAP_SHARE = 0.85;

/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */
/**
 * The drawing's moving parts.
 * @typedef {object} Parts
 * @property {Element} road
 * @property {Element} tyre
 * @property {Element} rotor
 * @property {Element} spin
 * @property {Element} stator
 * @property {Element} beam
 * @property {Element[]} airPlates
 * @property {Element[]} airLobes
 * @property {Element} cyl
 * @property {Element} rod
 * @property {Element} piston
 * @property {Element} body
 * @property {Element} bodyLabel
 * @property {Element[]} readoutLines
 * @property {Element} labAir
 * @property {Element} labDamper
 * @property {Element} labStator
 * @property {Element} labBearing
 * @property {Element} labRotor
 * @property {Element} umpArrow
 * @property {Element} umpHead
 * @property {Element} insetStator
 * @property {Element} insetText
 * @property {Element} gaugeFill
 * @property {Element} gaugeText
 * @property {Element} modeBadge
 */
/** @typedef {import('./mode-animation.js').ModeSetup} ModeSetup */

export class Schematic {
  /**
   * @param {HTMLElement} root
   * @param {{rollingRadiusM:number, airGapM:number}} geometry from the schema defaults
   */
  constructor(root, geometry) {
    this.root = root;
    this.geometry = geometry;
    this.pxPerM = RIM_R / geometry.rollingRadiusM;
    /** @type {RunBuffer | null} */
    this.run = null;
    // Under prefers-reduced-motion the drawing stands still (on the run's first instant) until
    // the user presses Play; it stops again when the preference is turned on.
    const reduce = typeof matchMedia === 'function' ? matchMedia('(prefers-reduced-motion: reduce)') : null;
    this.playing = !reduce?.matches;
    reduce?.addEventListener('change', () => this.setPlaying(!reduce.matches));
    this.speed = 0.25;
    this.tSim = 0;
    this.angle = 0;
    this.lastFrameMs = null;
    this.motionGain = 1;
    this.eccGain = 1;
    /** @type {number | undefined} the air gap of the run shown (m) */
    this.gapM = undefined;
    /** Largest |F_ump| of the run (or mode) shown (N): the longest arrow. */
    this.umpScaleN = 0;
    /** @type {ModeSetup | null} the mode shown moving instead of the run, null for the run */
    this.mode = null;
    /** Phase of the mode shown (rad). */
    this.modePhase = 0;
    /** How much slower than real time the mode is shown (1 = real time). */
    this.modeSlowdown = 1;
    /** The mode's equilibrium eccentricity e_eq (m), the centre of its stator's swing. */
    this.modeEqM = NaN;
    /** @type {Map<Element, Record<string, string>>} */
    this.written = new Map();
    /** @type {string | null} */
    this.drawnKey = null;
    this.el = this.buildSvg();
    this.draw(0, 0, 0, 0, 0, () => 0, 0);
    /** @type {((motionGain: number, eccGain: number) => void) | null} told when the exaggeration changes */
    this.onScale = null;
    /** @type {((tSim: number, availableS: number, totalS: number) => void) | null} told on every frame */
    this.onTime = null;
    /** @type {((playing: boolean) => void) | null} told when playing starts or stops */
    this.onPlaying = null;
    /** @type {((mode: ModeSetup | null) => void) | null} told when a mode animation starts or stops */
    this.onMode = null;
    const loop = (/** @type {number} */ ms) => {
      this.frame(ms);
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  /** @returns {Parts} */
  buildSvg() {
    const magnets = [];
    const slots = [];
    for (let i = 0; i < 8; i++) {
      const a0 = (i * Math.PI) / 4;
      const a1 = a0 + Math.PI / 4 - 0.04;
      magnets.push(`<path class="magnet ${i % 2 ? 'mag-s' : 'mag-n'}" d="${annulusSector(MAGNET_IN_R, ROTOR_OUT_R - 4, a0, a1)}"/>`);
    }
    for (let i = 0; i < 12; i++) {
      const a = (i * Math.PI) / 6;
      const x = Math.cos(a);
      const y = Math.sin(a);
      slots.push(`<line class="slot" x1="${(STATOR_R - 12) * x}" y1="${(STATOR_R - 12) * y}" x2="${(STATOR_R - 1) * x}" y2="${(STATOR_R - 1) * y}"/>`);
    }
    const balls = [];
    for (let i = 0; i < 10; i++) {
      const a = (i * Math.PI) / 5;
      balls.push(`<circle class="ball" r="2.2" cx="${15 * Math.cos(a)}" cy="${15 * Math.sin(a)}"/>`);
    }
    this.root.innerHTML = `
<svg viewBox="0 0 ${W} ${H_ALL}" role="img" aria-label="quarter-car schematic with hub motor" data-testid="schematic-svg">
  <defs>
    <pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)">
      <line x1="0" y1="0" x2="0" y2="6" class="hatch-line"/>
    </pattern>
  </defs>
  <path id="sch-road" class="road" d=""/>
  <polyline id="sch-tyre-spring" class="spring" points=""/>
  <g id="sch-rotor">
    <circle class="rim" r="${RIM_R}"/>
    <circle class="rim-inner" r="${RIM_R - 9}"/>
    <g id="sch-rotor-spin">
      <circle class="rotor-yoke" r="${ROTOR_OUT_R}"/>
      ${magnets.join('')}
      <line class="spoke" x1="0" y1="${-ROTOR_OUT_R}" x2="0" y2="${-(RIM_R - 9)}"/>
      <line class="spoke" x1="0" y1="${ROTOR_OUT_R}" x2="0" y2="${RIM_R - 9}"/>
      <line class="spoke" x1="${-ROTOR_OUT_R}" y1="0" x2="${-(RIM_R - 9)}" y2="0"/>
      <line class="spoke" x1="${ROTOR_OUT_R}" y1="0" x2="${RIM_R - 9}" y2="0"/>
    </g>
    <circle class="gap" r="${MAGNET_IN_R}"/>
    <circle id="sch-rotor-centre" class="centre-mark" r="2"/>
  </g>
  <g id="sch-stator">
    <circle class="stator" r="${STATOR_R}"/>
    ${slots.join('')}
    <circle class="axle" r="9"/>
    ${balls.join('')}
    <line id="sch-strut" class="strut" x1="0" y1="0" x2="0" y2="${-BEAM_ABOVE_AXLE}"/>
  </g>
  <line id="sch-beam" class="beam" x1="${CX - 75}" x2="${CX + 85}" y1="0" y2="0"/>
  <g id="sch-airspring">
    <rect class="spring-plate" x="${AIR_X - 26}" width="52" height="${PLATE_PX}" y="0"/>
    <rect class="spring-plate" x="${AIR_X - 26}" width="52" height="${PLATE_PX}" y="0"/>
    <ellipse class="lobe" cx="${AIR_X}" rx="24" cy="0" ry="2"/>
    <ellipse class="lobe" cx="${AIR_X}" rx="24" cy="0" ry="2"/>
    <ellipse class="lobe" cx="${AIR_X}" rx="24" cy="0" ry="2"/>
  </g>
  <g id="sch-damper">
    <rect id="sch-damper-cyl" class="damper-cyl" x="${CX + 52}" width="18" y="0" height="46" rx="2"/>
    <line id="sch-damper-rod" class="damper-rod" x1="${CX + 61}" x2="${CX + 61}" y1="0" y2="0"/>
    <rect id="sch-damper-piston" class="damper-piston" x="${CX + 54}" width="14" y="0" height="4"/>
  </g>
  <rect id="sch-body" class="body" x="${CX - 95}" width="190" y="${BODY_TOP}" height="${BODY_H}" rx="4"/>
  <text id="sch-body-label" class="mass-label" x="${CX}" y="${BODY_TOP + BODY_H / 2 + 5}" text-anchor="middle">body m_s</text>
  <g id="sch-ump" class="ump">
    <line id="sch-ump-arrow" class="ump-arrow" x1="0" y1="0" x2="0" y2="0"/>
    <path id="sch-ump-head" class="ump-head" d=""/>
  </g>
  <g class="labels">
    <text id="lab-air" x="${AIR_X - 30}" y="0" text-anchor="end">k</text>
    <text id="lab-damper" x="${CX + 76}" y="0">c</text>
    <text id="lab-stator" x="${CX + RIM_R + 8}" y="0">stator m_st</text>
    <text id="lab-bearing" x="${CX + RIM_R + 8}" y="0">bearing k_b</text>
    <text id="lab-rotor" x="${CX + RIM_R + 8}" y="0">rotor m_r</text>
    <text id="lab-tyre" x="${CX + 20}" y="${ROAD_Y - 14}">tyre k_t</text>
    <text x="8" y="${H - 12}">road q</text>
  </g>
  <text id="sch-mode-badge" class="mode-badge" x="8" y="16" data-testid="schematic-mode-badge"></text>
  <g id="sch-column">
    <rect class="strip-bg" x="0" y="${H}" width="${W}" height="${H_ALL - H}"/>
    <text class="readout" id="sch-readout" x="${W - 92}" y="${BODY_TOP - 4}">${READOUT_LINES.map((_, i) => `<tspan x="${W - 92}" dy="${i === 0 ? 10 : 13}"></tspan>`).join('')}</text>
    <g transform="translate(${INSET_X}, ${INSET_TOP})">
      <rect class="mag-n" x="0" y="0" width="${INSET_W}" height="${INSET_MAG_PX}"/>
      <rect class="inset-gap" x="0" y="${INSET_MAG_PX}" width="${INSET_W}" height="${2 * INSET_GAP_PX + INSET_STATOR_PX}"/>
      <rect class="mag-s" x="0" y="${INSET_MAG_PX + 2 * INSET_GAP_PX + INSET_STATOR_PX}" width="${INSET_W}" height="${INSET_MAG_PX}"/>
      <rect id="sch-inset-stator" class="stator" x="0" y="${INSET_MAG_PX + INSET_GAP_PX}" width="${INSET_W}" height="${INSET_STATOR_PX}"/>
      <text id="sch-inset-text" class="inset-text" x="${INSET_W + 6}" y="${INSET_MAG_PX + INSET_GAP_PX / 2 + 4}"><tspan x="${INSET_W + 6}" dy="0"></tspan><tspan x="${INSET_W + 6}" dy="${INSET_STATOR_PX + INSET_GAP_PX}"></tspan></text>
      <text class="col-title" x="${INSET_W + 6}" y="${INSET_MAG_PX + INSET_GAP_PX + INSET_STATOR_PX / 2 + 4}">air gap to scale</text>
    </g>
    <text id="sch-gauge-text" class="readout" x="${GAUGE_X}" y="${GAUGE_Y - 6}"></text>
    <rect class="gauge-track" x="${GAUGE_X}" y="${GAUGE_Y}" width="${GAUGE_LEN}" height="12"/>
    <rect id="sch-gauge-fill" class="gauge-fill" x="${GAUGE_X}" y="${GAUGE_Y}" width="0" height="12"/>
    <line class="gauge-tick" x1="${GAUGE_X + GAUGE_LEN}" x2="${GAUGE_X + GAUGE_LEN}" y1="${GAUGE_Y - 3}" y2="${GAUGE_Y + 15}"/>
    <text class="col-title" x="${GAUGE_X + GAUGE_LEN - 2}" y="${GAUGE_Y + 28}" text-anchor="end">contact at 100 %</text>
  </g>
</svg>`;
    const $ = (/** @type {string} */ id) => {
      const el = this.root.querySelector('#' + id);
      if (!el) throw new Error(`schematic: #${id} missing`);
      return el;
    };
    return {
      road: $('sch-road'),
      tyre: $('sch-tyre-spring'),
      rotor: $('sch-rotor'),
      spin: $('sch-rotor-spin'),
      stator: $('sch-stator'),
      beam: $('sch-beam'),
      airPlates: [...$('sch-airspring').querySelectorAll('rect')],
      airLobes: [...$('sch-airspring').querySelectorAll('ellipse')],
      cyl: $('sch-damper-cyl'),
      rod: $('sch-damper-rod'),
      piston: $('sch-damper-piston'),
      body: $('sch-body'),
      bodyLabel: $('sch-body-label'),
      readoutLines: [...$('sch-readout').querySelectorAll('tspan')],
      labAir: $('lab-air'),
      labDamper: $('lab-damper'),
      labStator: $('lab-stator'),
      labBearing: $('lab-bearing'),
      labRotor: $('lab-rotor'),
      umpArrow: $('sch-ump-arrow'),
      umpHead: $('sch-ump-head'),
      insetStator: $('sch-inset-stator'),
      insetText: $('sch-inset-text'),
      gaugeFill: $('sch-gauge-fill'),
      gaugeText: $('sch-gauge-text'),
      modeBadge: $('sch-mode-badge'),
    };
  }

  /**
   * Sets an attribute (or the text, for name null) unless it already has that value. The last
   * value written per element and attribute is kept: the animation writes only what changed,
   * so a paused or slowly moving drawing costs no style, layout or paint work.
   * @param {Element} el
   * @param {string | null} name
   * @param {string} value
   */
  put(el, name, value) {
    let w = this.written.get(el);
    if (!w) this.written.set(el, (w = {}));
    const key = name ?? '#text';
    if (w[key] === value) return;
    w[key] = value;
    if (name === null) el.textContent = value;
    else el.setAttribute(name, value);
  }

  /**
   * Plays a run; exaggeration factors are chosen from its largest motions.
   * @param {RunBuffer} run
   */
  setRun(run) {
    this.run = run;
    this.chooseGains();
  }

  /** Re-chooses the gains once the whole run is known. */
  refreshGains() {
    this.chooseGains();
  }

  chooseGains() {
    if (this.mode) {
      this.chooseModeGains(this.mode);
      return;
    }
    const run = this.run;
    if (!run || run.received === 0) return;
    let zMax = 0;
    for (const name of ['sprung_displacement_m', 'stator_displacement_m', 'rotor_displacement_m', 'road_height_m']) {
      const c = run.column(name);
      if (c) for (let i = 0; i < c.length; i++) zMax = Math.max(zMax, Math.abs(c[i]));
    }
    const e0 = numberAt(run.spec?.eccentricity_mm, 0) * 1e-3;
    let eMax = Math.abs(e0);
    const ec = run.column('eccentricity_m');
    if (ec) for (let i = 0; i < ec.length; i++) eMax = Math.max(eMax, Math.abs(ec[i]));
    this.motionGain = zMax > 0 ? niceDown(MOTION_BUDGET_PX / (zMax * this.pxPerM)) : 1;
    const motor = run.spec?.motor;
    const gap = numberAt(motor !== null && typeof motor === 'object' ? motor.air_gap_m : undefined, this.geometry.airGapM);
    this.gapM = gap;
    this.eccGain = eMax > 0 ? Math.max(1, niceDown((ECC_BUDGET * gap) / eMax)) : 1;
    let fMax = 0;
    const fc = run.column('ump_fy_n');
    if (fc) for (let i = 0; i < fc.length; i++) fMax = Math.max(fMax, Math.abs(fc[i]));
    this.umpScaleN = fMax;
    this.drawnKey = null;
    this.onScale?.(this.motionGain, this.eccGain);
  }

  /**
   * The exaggeration of a mode: its largest motion drawn as large as a run's largest, its
   * eccentricity against the drawn air gap as a run's, the arrow at its largest pull.
   * @param {ModeSetup} setup
   */
  chooseModeGains(setup) {
    const ex = modeExtremes(setup);
    // Every motion to one scale, so the relative motion of body, stator and rotor is true; the
    // scale is the largest that keeps the stator's swing about e_eq inside the drawn gap.
    this.gapM = setup.gapM;
    this.modeEqM = equilibriumEccentricityM(setup);
    const staticPx = Number.isFinite(this.modeEqM) ? Math.abs((this.modeEqM / setup.gapM) * GAP_PX) : 0;
    const byMotion = ex.zM > 0 ? MOTION_BUDGET_PX / (ex.zM * this.pxPerM) : Infinity;
    const byGap = ex.relM > 0 ? (MODE_GAP_SHARE * GAP_PX - staticPx) / (ex.relM * this.pxPerM) : Infinity;
    const gain = Math.min(byMotion, byGap);
    this.motionGain = Number.isFinite(gain) ? niceDown(gain) : 1;
    this.eccGain = 1;
    this.umpScaleN = Number.isFinite(ex.fUmpN) ? ex.fUmpN : 0;
    this.drawnKey = null;
    this.onScale?.(this.motionGain, this.eccGain);
  }

  /**
   * Shows a natural mode moving (slowed down, exaggerated) instead of the run, or the run again
   * (null). A mode asked for is played even where the run stands still (reduced motion): the
   * user asked to see it move; Pause stops it.
   * @param {ModeSetup | null} setup
   * @param {boolean} [fresh] a mode newly asked for (it starts from rest and plays); false for
   *   the same mode of a newer run (it goes on as it was, playing or paused)
   */
  showMode(setup, fresh = true) {
    this.mode = setup;
    if (fresh) this.modePhase = 0;
    this.lastFrameMs = null;
    if (setup) {
      this.modeSlowdown = modeSlowdown(setup.mode.natural_frequency_hz ?? 0, this.speed);
      this.chooseModeGains(setup);
      if (fresh) this.setPlaying(true);
    } else {
      this.chooseGains();
    }
    this.drawnKey = null;
    this.put(this.el.modeBadge, null, setup ? `mode: ${setup.mode.name} (exaggerated)` : '');
    this.onMode?.(setup);
  }

  /** @param {boolean} p */
  setPlaying(p) {
    this.playing = p;
    this.onPlaying?.(p);
  }

  /** @param {number} s playback speed (simulated seconds per second) */
  setSpeed(s) {
    this.speed = s;
    if (this.mode) {
      this.modeSlowdown = modeSlowdown(this.mode.mode.natural_frequency_hz ?? 0, s);
      this.onMode?.(this.mode);
    }
  }

  /** @param {number} ms the animation frame's time */
  frame(ms) {
    const dtReal = this.lastFrameMs === null ? 0 : Math.min(0.1, (ms - this.lastFrameMs) / 1000);
    this.lastFrameMs = ms;
    if (this.mode) {
      this.modeFrame(this.mode, dtReal);
      return;
    }
    const run = this.run;
    if (!run || run.received < 2) return;
    const rate = run.sampleRateHz;
    const availS = (run.received - 1) / rate;
    if (this.playing) {
      this.tSim += dtReal * this.speed;
      if (this.tSim > availS) this.tSim = run.result ? 0 : availS;
    }
    const k = Math.min(run.received - 1, Math.max(0, Math.round(this.tSim * rate)));
    const col = (/** @type {string} */ name) => run.column(name)?.[k] ?? 0;
    const rpm = col('rotor_speed_rpm');
    if (this.playing) this.angle = (this.angle + rpm * 6 * dtReal * this.speed) % 360;
    this.onTime?.(this.tSim, availS, run.durationS);
    // The drawing depends on the sample shown, the wheel angle, the gains and (for the road
    // ahead of the wheel) how much of the run has arrived.
    const key = `${run.id} ${run.received} ${k} ${this.angle.toFixed(1)} ${this.motionGain} ${this.eccGain} ${this.gapM}`;
    if (key === this.drawnKey) return;
    this.drawnKey = key;
    const speedMps = ((Math.PI * numberAt(run.spec?.speed_rpm, rpm)) / 30) * this.geometry.rollingRadiusM;
    const road = run.column('road_height_m');
    const roadAt = (/** @type {number} */ dxPx) => {
      if (!road || !(speedMps > 0)) return 0;
      const t = this.tSim + dxPx / this.pxPerM / speedMps;
      const j = Math.round(t * rate);
      return j >= 0 && j < road.length ? road[j] : road[Math.max(0, Math.min(road.length - 1, j))];
    };
    this.draw(
      col('sprung_displacement_m'),
      col('stator_displacement_m'),
      col('rotor_displacement_m'),
      col('eccentricity_m'),
      col('road_height_m'),
      roadAt,
      col('ump_fy_n'),
    );
  }

  /**
   * One frame of a mode: its phase advances at the mode's frequency slowed down.
   * @param {ModeSetup} setup
   * @param {number} dtReal seconds since the last frame
   */
  modeFrame(setup, dtReal) {
    const f = setup.mode.natural_frequency_hz ?? 0;
    this.modeSlowdown = modeSlowdown(f, this.speed);
    if (this.playing && f > 0) this.modePhase = (this.modePhase + (2 * Math.PI * f * dtReal) / this.modeSlowdown) % (2 * Math.PI);
    const key = `mode ${setup.mode.name} ${this.modePhase.toFixed(3)} ${this.motionGain} ${this.eccGain}`;
    if (key === this.drawnKey) return;
    this.drawnKey = key;
    const m = modeInstant(setup, this.modePhase);
    this.draw(m.zs, m.zst, m.zr, m.e, 0, () => 0, m.fUmp);
  }

  /**
   * Draws one instant; displacements in metres, upwards positive.
   * @param {number} zs body
   * @param {number} zst stator
   * @param {number} zr rotor
   * @param {number} e eccentricity
   * @param {number} q road height under the tyre
   * @param {(dxPx: number) => number} roadAt road height at a horizontal offset from the contact (px)
   * @param {number} fUmp vertical UMP on the stator (N), upwards positive
   */
  draw(zs, zst, zr, e, q, roadAt, fUmp) {
    const g = this.motionGain * this.pxPerM;
    const bodyY = BODY_TOP - g * zs;
    const rotorY = WHEEL_Y - g * zr;
    const gap = this.gapM ?? this.geometry.airGapM;
    // Stator offset drawn against the drawn air gap: contact would be at e = g (before exaggeration).
    // A mode: its swing about e_eq to the motions' scale, e_eq itself to the drawn gap's.
    const eq = this.modeEqM;
    const rawOffsetPx = this.mode && Number.isFinite(eq) ? g * (e - eq) + (eq * GAP_PX) / gap : (this.eccGain * e * GAP_PX) / gap;
    const eOffsetPx = Math.max(-GAP_PX, Math.min(GAP_PX, rawOffsetPx));
    const statorY = rotorY - eOffsetPx;
    const beamY = statorY - BEAM_ABOVE_AXLE;
    const contactY = ROAD_Y - g * q;
    const el = this.el;
    this.put(el.body, 'y', bodyY.toFixed(2));
    this.put(el.bodyLabel, 'y', (bodyY + BODY_H / 2 + 4).toFixed(2));
    this.put(el.rotor, 'transform', `translate(${CX} ${rotorY.toFixed(2)})`);
    this.put(el.spin, 'transform', `rotate(${this.angle.toFixed(1)})`);
    this.put(el.stator, 'transform', `translate(${CX} ${statorY.toFixed(2)})`);
    this.put(el.beam, 'y1', beamY.toFixed(2));
    this.put(el.beam, 'y2', beamY.toFixed(2));
    const bodyBottom = bodyY + BODY_H;
    this.placeBellows(bodyBottom, beamY);
    this.put(el.cyl, 'y', (beamY - 46).toFixed(2));
    const pistonY = Math.min(beamY - 8, Math.max(beamY - 44, bodyBottom + 20));
    this.put(el.rod, 'y1', bodyBottom.toFixed(2));
    this.put(el.rod, 'y2', pistonY.toFixed(2));
    this.put(el.piston, 'y', (pistonY - 2).toFixed(2));
    this.put(el.tyre, 'points', zigzag(CX, rotorY + RIM_R, contactY, 5, 12));
    const pts = [];
    for (let x = 0; x <= W; x += 6) pts.push(`${x},${(ROAD_Y - g * roadAt(x - CX)).toFixed(2)}`);
    this.put(el.road, 'd', `M0,${H} L${pts.join(' L')} L${W},${H} Z`);
    this.put(el.labAir, 'y', ((bodyBottom + beamY) / 2).toFixed(1));
    this.put(el.labDamper, 'y', (beamY - 20).toFixed(1));
    this.put(el.labStator, 'y', (statorY - 28).toFixed(1));
    this.put(el.labBearing, 'y', (statorY + 4).toFixed(1));
    this.put(el.labRotor, 'y', (rotorY + RIM_R - 14).toFixed(1));
    [zs, zst, zr, q, e, fUmp].forEach((v, i) => {
      const [symbol, name, decimals] = READOUT_LINES[i];
      const disp = displayUnit(name);
      const text = Number.isFinite(v) ? (v * disp.factor).toFixed(decimals).padStart(6) : '     —';
      this.put(el.readoutLines[i], null, `${symbol} ${text} ${disp.unit}`);
    });
    this.drawUmp(statorY, fUmp);
    this.drawGap(e, gap);
  }

  /**
   * The UMP on the stator: an arrow from the stator's centre, up when it pulls the stator up
   * (towards the narrowest gap, above it when e > 0), its length in proportion to |F_ump|.
   * @param {number} statorY
   * @param {number} fUmp (N)
   */
  drawUmp(statorY, fUmp) {
    const len = this.umpScaleN > 0 && Number.isFinite(fUmp) ? (ARROW_MAX_PX * Math.min(1, Math.abs(fUmp) / this.umpScaleN)) : 0;
    const x = CX - 26;
    const dir = fUmp >= 0 ? -1 : 1;
    const tip = statorY + dir * len;
    this.put(this.el.umpArrow, 'x1', x.toFixed(1));
    this.put(this.el.umpArrow, 'x2', x.toFixed(1));
    this.put(this.el.umpArrow, 'y1', statorY.toFixed(2));
    this.put(this.el.umpArrow, 'y2', (tip - dir * Math.min(len, 6)).toFixed(2));
    const head = len > 1 ? `M${x - 5},${(tip - dir * 7).toFixed(2)} L${x},${tip.toFixed(2)} L${x + 5},${(tip - dir * 7).toFixed(2)} Z` : '';
    this.put(this.el.umpHead, 'd', head);
  }

  /**
   * The air gap magnified to scale (the stator between the magnets above and below it) and
   * the e/g gauge: e/g = 1 is contact.
   * @param {number} e eccentricity (m), the stator above the rotor's centre when positive
   * @param {number} gap air gap g (m)
   */
  drawGap(e, gap) {
    const ratio = gap > 0 ? e / gap : 0;
    const shift = Math.max(-1, Math.min(1, ratio)) * INSET_GAP_PX;
    this.put(this.el.insetStator, 'y', (INSET_MAG_PX + INSET_GAP_PX - shift).toFixed(2));
    const [top, bottom] = this.el.insetText.querySelectorAll('tspan');
    const mmText = (/** @type {number} */ v) => `${(v * 1e3).toFixed(2)} mm`;
    if (top) this.put(top, null, `g − e ${mmText(gap - e)}`);
    if (bottom) this.put(bottom, null, `g + e ${mmText(gap + e)}`);
    this.put(this.el.gaugeFill, 'width', (Math.min(1, Math.abs(ratio)) * GAUGE_LEN).toFixed(1));
    this.put(this.el.gaugeText, null, `e/g = ${(100 * ratio).toFixed(1)} %`);
  }

  /**
   * Rolling-lobe air spring between two heights: three rubber lobes between two plates.
   * @param {number} yTop
   * @param {number} yBottom
   */
  placeBellows(yTop, yBottom) {
    const inner = yBottom - yTop - 2 * PLATE_PX;
    const [top, bottom] = this.el.airPlates;
    this.put(top, 'y', yTop.toFixed(2));
    this.put(bottom, 'y', (yBottom - PLATE_PX).toFixed(2));
    this.el.airLobes.forEach((lobe, i) => {
      this.put(lobe, 'cy', (yTop + PLATE_PX + (inner * (i + 0.5)) / 3).toFixed(2));
      this.put(lobe, 'ry', Math.max(2, inner / 6).toFixed(2));
    });
  }
}

/**
 * @param {number} r0
 * @param {number} r1
 * @param {number} a0
 * @param {number} a1
 */
function annulusSector(r0, r1, a0, a1) {
  const p = (/** @type {number} */ r, /** @type {number} */ a) => `${(r * Math.cos(a)).toFixed(2)},${(r * Math.sin(a)).toFixed(2)}`;
  return `M${p(r0, a0)} L${p(r1, a0)} A${r1},${r1} 0 0 1 ${p(r1, a1)} L${p(r0, a1)} A${r0},${r0} 0 0 0 ${p(r0, a0)} Z`;
}

/**
 * @param {number} x
 * @param {number} y0
 * @param {number} y1
 * @param {number} coils
 * @param {number} halfWidth
 */
function zigzag(x, y0, y1, coils, halfWidth) {
  const pts = [`${x},${y0.toFixed(2)}`];
  const lead = 4;
  const a = y0 + lead;
  const b = y1 - lead;
  pts.push(`${x},${a.toFixed(2)}`);
  const n = coils * 2;
  for (let i = 1; i < n; i++) {
    const y = a + ((b - a) * i) / n;
    pts.push(`${x + (i % 2 ? -halfWidth : halfWidth)},${y.toFixed(2)}`);
  }
  pts.push(`${x},${b.toFixed(2)}`, `${x},${y1.toFixed(2)}`);
  return pts.join(' ');
}

/**
 * A spec value that should be a number, or the fallback.
 * @param {unknown} v
 * @param {number} fallback
 */
function numberAt(v, fallback) {
  return typeof v === 'number' ? v : fallback;
}

/**
 * The 1-2-5 number at or below v.
 * @param {number} v
 */
function niceDown(v) {
  if (!(v > 0) || !Number.isFinite(v)) return 1;
  const p = Math.pow(10, Math.floor(Math.log10(v)));
  const m = v / p;
  return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

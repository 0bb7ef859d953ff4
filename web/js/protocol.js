// @ts-check
// The messages the server sends (docs/protocol.md), as JSDoc types for the other modules.
// Nothing here runs: the page takes every name, label, unit, panel group and control from
// the hello message, and these types say what it reads there.

/** @typedef {number | string | boolean} SpecValue a leaf value of the run spec */

/** @typedef {{ [key: string]: SpecValue | SpecJson }} SpecJson a (partial) nested RunSpec */

/**
 * One leaf field of the run spec (dotted name), as `hello.schema.fields` lists it.
 * @typedef {object} FieldInfo
 * @property {string} name dotted RunSpec field name, e.g. `motor.air_gap_m`
 * @property {'number' | 'integer' | 'choice' | 'boolean' | 'string'} type
 * @property {string} [label] short name for a control, e.g. "Motor speed n"
 * @property {string} [unit]
 * @property {string} [description]
 * @property {number} [min]
 * @property {number} [max]
 * @property {SpecValue} [default] the current version's default
 * @property {string[]} [options] the choices of a `choice` field
 * @property {Record<string, string>} [option_descriptions]
 * @property {'slider' | 'select'} [control] the sidebar control, if the field has one
 * @property {number[]} [suggestions] the values a numeric select offers
 */

/**
 * @typedef {object} SchemaVersion a published version of the run-spec defaults
 * @property {number} version
 * @property {SpecJson} defaults the full nested spec of that version
 */

/**
 * `hello.schema` (and `GET /api/schema`).
 * @typedef {object} SchemaInfo
 * @property {number} [version] the current version (1 when absent)
 * @property {SpecJson} defaults
 * @property {FieldInfo[]} fields every leaf field, in declaration order
 * @property {SchemaVersion[]} [versions] every published version, the current one included
 */

/**
 * @typedef {object} SignalInfo a recorded signal, in chunk column order
 * @property {string} name
 * @property {string} unit SI unit, the unit of the chunk frames' numbers
 * @property {string} [display_unit] the unit the page shows it in ("mm" for "m"); units.js
 * @property {number} [display_factor] SI value × this = value in `display_unit`
 * @property {string} [label]
 * @property {string} [description]
 */

/** @typedef {{ id: string, title: string, signals: string[] }} PanelGroup */

/** @typedef {{ id: string, title: string, per_unit: string }} TransmissibilityInput */

/** @typedef {{ signal: string, label: string }} TransmissibilityOutput */

/**
 * @typedef {object} PanelLayout `hello.panels`
 * @property {PanelGroup[]} time
 * @property {PanelGroup[]} spectra
 * @property {{ inputs: TransmissibilityInput[], outputs: TransmissibilityOutput[] }} transmissibility
 * @property {Record<string, ModelPanels>} [models] per model variant name: what it draws
 */

/**
 * @typedef {object} ModelPanels what one model variant draws (subsets of the full lists)
 * @property {string[]} time time-panel ids
 * @property {string[]} spectra spectrum-panel ids
 * @property {string[]} transmissibility_outputs output signals of the transmissibility panels
 * @property {string[]} modes mode names
 * @property {string} absent_because why the panels left out are not in this model
 */

/**
 * An index (`hello.indices`): its name, label, SI unit and the display unit of the signals in
 * that SI unit, with the factor SI value × `display_factor` = value in `display_unit`.
 * @typedef {{ name: string, label: string, unit: string, display_unit?: string, display_factor?: number }} IndexInfo
 */
/** @typedef {IndexInfo} OutcomeInfo one member of a result's `outcome`, described as an index is */

/** @typedef {{ name: string, description: string, query: string }} Preset */

/** @typedef {{ rrd?: boolean, send?: boolean }} RerunCapabilities */

/**
 * @typedef {object} Hello
 * @property {'hello'} type
 * @property {number} protocol
 * @property {string} [server]
 * @property {SignalInfo[]} signals
 * @property {PanelLayout} panels
 * @property {IndexInfo[]} indices
 * @property {OutcomeInfo[]} outcome
 * @property {SchemaInfo} schema
 * @property {Preset[]} [presets]
 * @property {RerunCapabilities} [rerun]
 */

/**
 * @typedef {object} Mode a natural mode of the linearised model
 * @property {string} name
 * @property {number} [natural_frequency_hz]
 * @property {'underdamped' | 'overdamped'} [kind] a conjugate pair of roots, or two real roots
 * @property {number | null} [damped_frequency_hz] Hz; null when overdamped
 * @property {[number, number] | null} [time_constants_s] time constants of the two real roots, τ = -1/λ (s), shorter first; null when underdamped
 * @property {number} [damping_ratio]
 * @property {string[]} [merged_with] the other modes this mode's damped motion has merged with
 * @property {number[]} [shape] the undamped mode shape, one entry per dof, largest entry +1
 * @property {string[]} [dofs] the degrees of freedom of `shape` (`sprung`, `stator`, `rotor`; `sprung`, `unsprung` in the 2-DOF model)
 */

/**
 * The linearised model's springs (`accepted.stiffnesses`, `/api/run`'s `stiffnesses`), N/m.
 * @typedef {object} Stiffnesses
 * @property {number} air_spring_n_per_m air spring's linear stiffness k = k₁ + k₂ (N/m)
 * @property {number} bearing_n_per_m bearing stiffness k_b (N/m)
 * @property {number} ump_n_per_m UMP gradient k_ump = ∂F_y/∂e of the motor (N/m)
 * @property {number} net_bearing_n_per_m k_b − k_ump (HDD-AS), k_b (3-DOF), 0 (2-DOF) (N/m)
 * @property {number} tire_n_per_m tyre stiffness k_t (N/m)
 * @property {number | null} [rotor_stator_without_ump_hz] the rotor–stator mode on k_b alone (Hz); null without a bearing
 */

/**
 * @typedef {object} Accepted
 * @property {'accepted'} type
 * @property {number} id
 * @property {SpecJson} spec the full spec that runs
 * @property {string} [query]
 * @property {number} sample_rate_hz
 * @property {number} total_samples
 * @property {number} [n_signals]
 * @property {Mode[]} [modes]
 * @property {Stiffnesses} [stiffnesses]
 */

/** @typedef {{ frequency_hz: number[], signals?: Record<string, number[]> }} Spectra */

/**
 * Responses in dB per input id (`road`, `ump`), then per output signal; `null` is −∞ dB.
 * @typedef {{ frequency_hz: number[] } & Record<string, unknown>} Transmissibility
 */

/**
 * @typedef {object} Result
 * @property {'result'} type
 * @property {number} id
 * @property {Record<string, number>} indices
 * @property {Record<string, number | boolean>} [outcome]
 * @property {number} [wall_time_s]
 * @property {Mode[]} [modes]
 * @property {Spectra} [spectra]
 * @property {Transmissibility} [transmissibility]
 */

/**
 * @typedef {object} ServerError
 * @property {'error'} type
 * @property {number | null} [id]
 * @property {string} kind `spec`, `rotor-stator-contact`, `non-finite`, `internal`, `protocol`
 * @property {string} message
 * @property {string} [field]
 * @property {string} [value]
 * @property {string} [allowed]
 * @property {number} [time_s] when the run failed (rotor–stator contact, non-finite state), s
 */

/** @typedef {{ type: 'progress', id: number, fraction: number, sim_time_s?: number }} Progress */

/** @typedef {{ type: 'cancelled', id: number }} Cancelled */

/** @typedef {{ type: 'queued', id: number, position: number }} Queued the run waits for a run slot; 1 is next */

/** @typedef {Accepted | Queued | Progress | Result | ServerError | Cancelled} RunMessage */

export {};

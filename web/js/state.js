// @ts-check
// The page's state: one object, every field declared and typed here and set to its starting
// value. Only main.js and the modules it wires (page-parts.js … page-build.js, listed there)
// change it; the others get what they need as arguments. The parts of the page built from the
// hello message are in `view`, which is null until the hello came.

/** @typedef {import('./run-spec.js').SpecSchema} SpecSchema */
/** @typedef {import('./run-spec.js').Values} Values */
/** @typedef {import('./run-spec.js').SpecError} SpecError */
/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */
/** @typedef {import('./index-table.js').IndexValues} IndexValues */
/** @typedef {import('./protocol.js').Hello} Hello */
/** @typedef {import('./protocol.js').ServerError} ServerError */

/**
 * A completed run as the indices table sees it.
 * @typedef {IndexValues & {run: RunBuffer}} DoneRun
 */

/**
 * A pinned run A that a link asked for and that is being run before B.
 * @typedef {object} PinRestore
 * @property {Values} values A's settings
 * @property {number | null} runId the id of A's run, once it is sent
 */

/**
 * What the page shows about one plot, for tests (`window.__hddas.describePlots()`).
 * @typedef {object} PlotDescription
 * @property {string} id
 * @property {'time' | 'spectrum' | 'transmissibility'} kind
 * @property {string} title the panel's title as the server names it
 * @property {string[]} series legend labels, x first
 * @property {number[]} lengths data length per series, x first
 * @property {number[]} finite finite values per y series
 * @property {boolean} absent the panel is not in the shown run's model (hidden, with a note)
 * @property {boolean[]} shown per y series: drawn (false: hidden, e.g. an output the model lacks)
 * @property {{timeS: number, label: string} | null} [event] the instant marked on a time panel (a failure)
 * @property {string} [aria] the plot's text alternative (what it shows, the RMS of each curve)
 * @property {string[]} [colors] stroke colour per y series
 * @property {[number, number]} [yRange] the y scale's range
 * @property {[number, number]} [xRange] the x scale's range
 * @property {import('./mode-markers.js').PlacedLabel[]} [modeLabels] the natural-frequency labels as laid out (CSS px)
 * @property {string} [modeLabelsLeftOut] the labels left out for lack of room (in the plot's tooltip)
 */

/**
 * The parts of the page built once from the hello message.
 * @typedef {object} View
 * @property {import('./controls.js').Controls} controls
 * @property {import('./time-panels.js').TimePanels} timePanels
 * @property {import('./spectrum-panels.js').SpectrumPanels} spectra
 * @property {import('./transmissibility-panels.js').TransmissibilityPanels} transmissibility
 * @property {import('./index-table.js').IndexTable} table
 * @property {import('./schematic.js').Schematic} schematic
 * @property {import('./throttle.js').Throttle<void>} throttle
 * @property {import('./rerun-buttons.js').RerunButtons} rerun
 */

/**
 * What the page counts and notes for the test and bench hook (`window.__hddas`, test-hook.js).
 * @typedef {object} Counters
 * @property {boolean} ready the page is built from the hello
 * @property {number} runsCompleted
 * @property {number | null} lastResultId
 * @property {string | null} copiedLink the link the last "Copy link" click made, set before the clipboard is written
 * @property {Map<number, Record<string, number | string | boolean>>} runLog when each run's messages came
 * @property {{redraws: number, redrawMsTotal: number, redrawMsMax: number}} stats
 */

/**
 * @typedef {object} AppState
 * @property {Hello | null} hello the server's hello message
 * @property {SpecSchema | null} schema run-spec schema from the hello
 * @property {View | null} view
 * @property {import('./connection.js').Connection | null} conn
 * @property {Values} values the settings of run B: the fields that differ from the defaults
 * @property {number} nextId id of the next run sent
 * @property {number | null} pendingId the run whose messages are awaited, null when none
 * @property {number | null} lastSentId the last run sent
 * @property {string | null} lastSentQuery share pairs of the last run sent
 * @property {Set<number>} committedIds runs sent as committed settings (not intermediate drag runs)
 * @property {RunBuffer | null} current the run shown (streaming or done)
 * @property {DoneRun | null} lastDone the last completed run
 * @property {DoneRun | null} previousDone the committed run before it, the reference of "change"
 * @property {DoneRun | null} baseline the last completed committed run
 * @property {RunBuffer | null} pinned run A
 * @property {PinRestore | null} restoring a link's run A that runs before B, then is pinned
 * @property {{field: string, text: string}[]} linkNotes what the page says about the link it opened
 * @property {SpecError | null} inputError a numeric box holds a bad value
 * @property {ServerError | null} serverError the server refused or failed the last run
 * @property {string | null} messagesKey what the message box shows, as text: rebuilt only when this changes
 * @property {string | null} modesKey what the modes table shows, as text
 * @property {string | null} shownModel model of the run whose spectra the plots show
 * @property {'connecting' | 'open' | 'closed'} connStatus the socket to the server
 * @property {string | null} pickedPreset the preset the user last picked: shown while the settings equal it
 * @property {boolean} gestureOpen a slider drag is in progress (one history entry per gesture)
 * @property {boolean} dragWaiting the gesture's next run waits for its previous one to end
 * @property {boolean} gestureEntry the open gesture's history entry is pushed (or waits in urlPending)
 * @property {number} gestureUrlAt when the open gesture's history entry was last written
 * @property {{push: boolean} | null} urlPending a write of the share link into the URL that waits for its run to be drawn
 * @property {boolean} dirty the time panels need a redraw
 * @property {'spectra' | 'transmissibility' | null} frequencyPending the last run's spectra and responses still to draw (one group per frame)
 * @property {number} frequencyDrawnMs when the spectra and responses were last drawn
 * @property {number} lastRedrawMs when the time panels were last redrawn
 * @property {number} redrawCostMs script time of a time-panel redraw (ms), smoothed; sets the streaming redraw gap
 * @property {number | null} drawnRunId run whose samples the time panels last showed: a new run's first chunk is drawn at once
 * @property {Counters} counters what the page counts and notes for the test and bench hook
 */

/** @type {AppState} */
export const state = {
  hello: null,
  schema: null,
  view: null,
  conn: null,
  values: new Map(),
  nextId: 1,
  pendingId: null,
  lastSentId: null,
  lastSentQuery: null,
  committedIds: new Set(),
  current: null,
  lastDone: null,
  previousDone: null,
  baseline: null,
  pinned: null,
  restoring: null,
  linkNotes: [],
  inputError: null,
  serverError: null,
  messagesKey: null,
  modesKey: null,
  shownModel: null,
  connStatus: 'connecting',
  pickedPreset: null,
  gestureOpen: false,
  dragWaiting: false,
  gestureEntry: false,
  gestureUrlAt: -Infinity,
  urlPending: null,
  dirty: false,
  frequencyPending: null,
  frequencyDrawnMs: -Infinity,
  lastRedrawMs: -Infinity,
  redrawCostMs: 0,
  drawnRunId: null,
  counters: {
    ready: false,
    runsCompleted: 0,
    lastResultId: null,
    copiedLink: null,
    runLog: new Map(),
    stats: { redraws: 0, redrawMsTotal: 0, redrawMsMax: 0 },
  },
};

//! The JSON messages of the websocket protocol (`docs/protocol.md`), both directions.

use hddas_core::analysis::indices::{INDEX_INFO, Indices};
use hddas_core::analysis::linear_model::Mode;
use hddas_core::solver::{OUTCOME_INFO, QuantityInfo};
use hddas_core::{Preset, RunOutcome, RunSpec, Signal, SimError, SpecError};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::MAX_CLIENT_MESSAGE_BYTES;
use crate::PROTOCOL_VERSION;
use crate::api_error::{sim_error_json, spec_error_json};
use crate::payload::linear_frf::Transmissibility;
use crate::payload::panels::Panels;
use crate::payload::share_query::share_query;
use crate::payload::spectra::Spectra;
use crate::payload::stiffnesses::Stiffnesses;

/// A message from the page.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ClientMessage {
    /// Start a run; cancels the one in flight on this socket. `spec` is a JSON object of
    /// fields by their dotted names or nested in their groups (see
    /// [`RunSpec::from_json_value_over`]); a missing or null `spec` is the empty one. Missing
    /// fields take the defaults of run-spec version `v` (a number, or its text as in a share
    /// link), of this build's version without one.
    Run {
        id: u32,
        #[serde(default)]
        v: Option<Value>,
        #[serde(default)]
        spec: Option<Value>,
    },
    /// Cancel run `id` if it is the one in flight.
    Cancel { id: u32 },
}

/// A client message that could not be understood.
#[derive(Debug, Clone, PartialEq)]
pub struct ProtocolError {
    /// The message's `id`, when it had a readable one.
    pub id: Option<u32>,
    pub message: String,
}

impl ClientMessage {
    /// Parses one text message, refusing oversized, malformed and unknown messages.
    pub fn parse(text: &str) -> Result<Self, ProtocolError> {
        if text.len() > MAX_CLIENT_MESSAGE_BYTES {
            return Err(ProtocolError {
                id: None,
                message: format!(
                    "message of {} bytes exceeds the limit of {MAX_CLIENT_MESSAGE_BYTES} bytes",
                    text.len()
                ),
            });
        }
        let value: Value = serde_json::from_str(text)
            .map_err(|e| ProtocolError { id: None, message: format!("malformed JSON: {e}") })?;
        let id = value.get("id").and_then(Value::as_u64).and_then(|v| u32::try_from(v).ok());
        serde_json::from_value(value).map_err(|e| ProtocolError { id, message: format!("not a protocol message: {e}") })
    }
}

/// The spec a `run` message names: its `spec` read over the defaults of its `v` (this build's
/// version without one), with the share link's words for a `v` this server does not know.
pub fn run_spec_of(v: Option<&Value>, spec: Option<&Value>) -> Result<RunSpec, SpecError> {
    use hddas_core::run_spec::versions::{defaults_of, parse_version};
    let version = match v {
        None | Some(Value::Null) => hddas_core::run_spec::SPEC_VERSION,
        Some(Value::String(text)) => parse_version(Some(text))?,
        Some(other) => parse_version(Some(&other.to_string()))?,
    };
    let base = defaults_of(version).expect("parse_version returns known versions");
    RunSpec::from_json_value_over(&base, spec.unwrap_or(&Value::Null))
}

impl ClientMessage {
    /// The run id the message names.
    pub fn id(&self) -> u32 {
        match self {
            Self::Run { id, .. } | Self::Cancel { id } => *id,
        }
    }
}

impl ProtocolError {
    pub fn binary_not_expected() -> Self {
        Self { id: None, message: "binary messages are not part of the client protocol".into() }
    }
}

/// One entry of `hello.signals`.
#[derive(Debug, Serialize)]
pub struct SignalInfo {
    pub name: &'static str,
    pub label: &'static str,
    /// SI unit (the unit of the chunk frames' numbers).
    pub unit: &'static str,
    /// The unit the page shows and exports the signal in ([`Signal::display_unit`]).
    pub display_unit: &'static str,
    /// SI value × this = value in `display_unit` ([`Signal::display_factor`]).
    pub display_factor: f64,
    pub description: &'static str,
}

/// One entry of `hello.indices` and `hello.outcome`: the quantity's name, label and SI unit, and
/// the display unit of the signals in that SI unit ([`Signal::display_of_unit`]), so that an index of
/// the eccentricity reads in the eccentricity's unit.
#[derive(Debug, Serialize)]
pub struct QuantityDisplayInfo {
    pub name: &'static str,
    pub label: &'static str,
    /// SI unit ("" for a count or a yes/no).
    pub unit: &'static str,
    /// The unit the page shows it in (the SI unit where no signal has that unit).
    pub display_unit: &'static str,
    /// SI value × this = value in `display_unit`.
    pub display_factor: f64,
}

impl QuantityDisplayInfo {
    fn of(q: &QuantityInfo) -> Self {
        let (display_unit, display_factor) = Signal::display_of_unit(q.unit).unwrap_or((q.unit, 1.0));
        Self { name: q.name, label: q.label, unit: q.unit, display_unit, display_factor }
    }
}

/// `hello.rerun`: which Rerun endpoints this server has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct RerunCapabilities {
    /// `GET /api/run.rrd` exists (the binary was built with the `rerun` feature).
    pub rrd: bool,
    /// `POST /api/rerun/send` has a viewer to send to (`--rerun-viewer`).
    pub send: bool,
}

impl RerunCapabilities {
    pub fn new(has_viewer: bool) -> Self {
        let built = cfg!(feature = "rerun");
        Self { rrd: built, send: built && has_viewer }
    }
}

/// One entry of `hello.presets`.
#[derive(Debug, Serialize)]
pub struct PresetInfo {
    pub name: &'static str,
    pub description: &'static str,
    pub query: String,
}

/// A message to the page.
#[derive(Debug, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ServerMessage<'a> {
    Hello {
        protocol: u32,
        /// Server name and version.
        server: &'static str,
        signals: Vec<SignalInfo>,
        /// The plots and the signals each one draws.
        panels: Panels,
        /// The six indices in report order, with labels, SI and display units.
        indices: Vec<QuantityDisplayInfo>,
        /// Every field of a result's `outcome`, in order, with labels, SI and display units.
        outcome: Vec<QuantityDisplayInfo>,
        /// The run spec's field table ([`RunSpec::field_table_json`]).
        schema: Value,
        presets: Vec<PresetInfo>,
        rerun: RerunCapabilities,
    },
    Accepted {
        id: u32,
        spec: &'a RunSpec,
        query: String,
        sample_rate_hz: f64,
        total_samples: usize,
        /// Signals per chunk (= `hello.signals.len()`).
        n_signals: usize,
        modes: &'a [Mode],
        /// The linearised model's springs (N/m), k_ump beside k_b.
        stiffnesses: Stiffnesses,
    },
    /// The run waits for a run slot: `position` 1 is next. Sent when it starts waiting and
    /// each time it moves up; `accepted` follows once it has a slot.
    Queued {
        id: u32,
        position: usize,
    },
    Progress {
        id: u32,
        fraction: f64,
        sim_time_s: f64,
    },
    Result {
        id: u32,
        indices: &'a Indices,
        outcome: &'a RunOutcome,
        wall_time_s: f64,
        modes: &'a [Mode],
        spectra: &'a Spectra,
        /// Frequency responses of the linearised model of the same spec.
        transmissibility: &'a Transmissibility,
    },
    /// `kind` and `message` always; spec errors add `field`, `value`, `allowed`; run
    /// errors add their diagnostics (`time_s`, …).
    Error {
        id: Option<u32>,
        #[serde(flatten)]
        detail: Value,
    },
    Cancelled {
        id: u32,
    },
}

impl ServerMessage<'_> {
    /// The message as JSON text.
    pub fn to_json(&self) -> String {
        // Every payload is plain data with string keys; serialising cannot fail.
        serde_json::to_string(self).unwrap_or_else(|e| {
            json!({ "type": "error", "id": null, "kind": "internal", "message": e.to_string() }).to_string()
        })
    }

    pub fn spec_error(id: u32, err: &SpecError) -> Self {
        Self::Error { id: Some(id), detail: spec_error_json(err) }
    }

    pub fn sim_error(id: u32, err: &SimError) -> Self {
        match err {
            SimError::Spec(spec) => Self::spec_error(id, spec),
            other => Self::Error { id: Some(id), detail: sim_error_json(other) },
        }
    }

    pub fn protocol_error(err: &ProtocolError) -> Self {
        Self::Error { id: err.id, detail: json!({ "kind": "protocol", "message": err.message }) }
    }

    /// A refusal or failure of the server's own (budget, share of runs, queue, deadline) with
    /// the same body as the HTTP error.
    pub fn api_error(id: u32, err: &crate::api_error::ApiError) -> Self {
        Self::Error { id: Some(id), detail: err.body() }
    }

    /// A message over the socket's message rate, not acted on.
    pub fn rate_limited(id: Option<u32>, per_second: f64) -> Self {
        let message = format!(
            "more than {per_second} messages per second on this socket (hddas serve --max-messages-per-s); \
             this one was not acted on"
        );
        Self::Error { id, detail: json!({ "kind": "rate-limited", "limit_per_s": per_second, "message": message }) }
    }

    pub fn internal_error(id: u32, message: &str) -> Self {
        Self::Error { id: Some(id), detail: json!({ "kind": "internal", "message": message }) }
    }

    pub fn accepted(id: u32, spec: &RunSpec, total_samples: usize, modes: &[Mode], stiffnesses: Stiffnesses) -> String {
        ServerMessage::Accepted {
            id,
            spec,
            query: share_query(spec),
            // The rate the histories really have (the output rate rounded to whole steps).
            sample_rate_hz: 1.0 / (spec.effective_time_step_s() * spec.steps_per_output() as f64),
            total_samples,
            n_signals: Signal::ALL.len(),
            modes,
            stiffnesses,
        }
        .to_json()
    }
}

/// The `hello` message sent on connect.
pub fn hello_message(rerun: RerunCapabilities) -> String {
    ServerMessage::Hello {
        protocol: PROTOCOL_VERSION,
        server: concat!("hddas ", env!("CARGO_PKG_VERSION")),
        signals: Signal::ALL
            .iter()
            .map(|s| SignalInfo {
                name: s.name(),
                label: s.label(),
                unit: s.unit(),
                display_unit: s.display_unit(),
                display_factor: s.display_factor(),
                description: s.description(),
            })
            .collect(),
        panels: Panels::dashboard(),
        indices: INDEX_INFO.iter().map(QuantityDisplayInfo::of).collect(),
        outcome: OUTCOME_INFO.iter().map(QuantityDisplayInfo::of).collect(),
        schema: RunSpec::field_table_json(),
        presets: Preset::ALL
            .into_iter()
            .map(|p| PresetInfo { name: p.name(), description: p.description(), query: share_query(&p.spec()) })
            .collect(),
        rerun,
    }
    .to_json()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_and_cancel_parse() {
        let run = ClientMessage::parse(r#"{"type":"run","id":3,"spec":{"seed":7}}"#).unwrap();
        assert_eq!(run, ClientMessage::Run { id: 3, v: None, spec: Some(json!({"seed": 7})) });
        assert_eq!(
            ClientMessage::parse(r#"{"type":"run","id":4}"#).unwrap(),
            ClientMessage::Run { id: 4, v: None, spec: None }
        );
        let run = ClientMessage::parse(r#"{"type":"run","id":5,"v":2,"spec":{"motor.slots":48}}"#).unwrap();
        assert_eq!(run, ClientMessage::Run { id: 5, v: Some(json!(2)), spec: Some(json!({"motor.slots": 48})) });
        assert_eq!(ClientMessage::parse(r#"{"type":"cancel","id":3}"#).unwrap(), ClientMessage::Cancel { id: 3 });
    }

    #[test]
    fn bad_messages_are_protocol_errors_keeping_the_id() {
        assert_eq!(ClientMessage::parse("{not json").unwrap_err().id, None);
        let unknown = ClientMessage::parse(r#"{"type":"explode","id":9}"#).unwrap_err();
        assert_eq!(unknown.id, Some(9));
        assert!(unknown.message.contains("explode"), "{}", unknown.message);
        assert!(ClientMessage::parse(r#"{"type":"run","id":-1}"#).is_err());
        let huge = format!(r#"{{"type":"run","id":1,"spec":{{"pad":"{}"}}}}"#, "x".repeat(MAX_CLIENT_MESSAGE_BYTES));
        assert!(ClientMessage::parse(&huge).unwrap_err().message.contains("exceeds"));
    }

    #[test]
    fn error_messages_are_flat() {
        let err = SpecError::out_of_range("damping_ns_per_m", 99999.0, 200.0, 10000.0, "N·s/m");
        let v: Value = serde_json::from_str(&ServerMessage::spec_error(5, &err).to_json()).unwrap();
        assert_eq!(v["type"], "error");
        assert_eq!(v["id"], 5);
        assert_eq!(v["kind"], "spec");
        assert_eq!(v["field"], "damping_ns_per_m");
        assert_eq!(v["allowed"], "200 to 10000 N·s/m");
        let contact = SimError::RotorStatorContact { time_s: 1.5, eccentricity_mm: 0.8, air_gap_mm: 0.8 };
        let v: Value = serde_json::from_str(&ServerMessage::sim_error(6, &contact).to_json()).unwrap();
        assert_eq!(v["kind"], "rotor-stator-contact");
        assert_eq!(v["time_s"], 1.5);
        assert!(v["message"].as_str().unwrap().contains("rotor touches the stator"));
    }

    #[test]
    fn hello_lists_every_signal_and_preset() {
        let v: Value = serde_json::from_str(&hello_message(RerunCapabilities::new(false))).unwrap();
        assert_eq!(v["type"], "hello");
        assert_eq!(v["protocol"], 3);
        assert_eq!(v["signals"].as_array().unwrap().len(), Signal::ALL.len());
        assert_eq!(v["signals"][0]["name"], Signal::ALL[0].name());
        assert_eq!(v["signals"][5]["label"], "Body acceleration");
        assert_eq!(v["presets"].as_array().unwrap().len(), Preset::ALL.len());
        assert!(v["schema"]["fields"].is_array());
        assert_eq!(v["panels"]["time"][7]["signals"].as_array().unwrap().len(), 3, "three phase currents");
        assert_eq!(v["panels"]["spectra"].as_array().unwrap().len(), crate::payload::spectra::SPECTRUM_SIGNALS.len());
        // Per model: the 2-DOF model has no eccentricity panel and no rotor–stator mode.
        let two = &v["panels"]["models"]["traditional-2dof"];
        assert!(!two["time"].as_array().unwrap().iter().any(|id| id == "eccentricity"), "{two}");
        assert_eq!(two["modes"].as_array().unwrap().len(), 2);
        assert_eq!(
            v["panels"]["models"]["hdd-as"]["time"].as_array().unwrap().len(),
            v["panels"]["time"].as_array().unwrap().len()
        );
        assert_eq!(v["indices"][2]["name"], "sprung_accel_rms_mps2");
        assert_eq!(v["outcome"][0]["name"], "eccentricity_mean_m");
        assert_eq!(v["outcome"][0]["unit"], "m");
        // Display units from the signal table: lengths in mm, the rest as they are.
        let ecc = v["signals"].as_array().unwrap().iter().find(|s| s["name"] == "eccentricity_m").unwrap();
        assert_eq!((ecc["display_unit"].as_str(), ecc["display_factor"].as_f64()), (Some("mm"), Some(1e3)));
        assert_eq!(
            (v["indices"][0]["display_unit"].as_str(), v["indices"][0]["display_factor"].as_f64()),
            (Some("mm"), Some(1e3))
        );
        assert_eq!(
            (v["indices"][2]["display_unit"].as_str(), v["indices"][2]["display_factor"].as_f64()),
            (Some("m/s²"), Some(1.0))
        );
        assert_eq!(
            (v["outcome"][0]["display_unit"].as_str(), v["outcome"][0]["display_factor"].as_f64()),
            (Some("mm"), Some(1e3))
        );
        assert_eq!(
            (v["outcome"][4]["display_unit"].as_str(), v["outcome"][4]["display_factor"].as_f64()),
            (Some("J"), Some(1.0))
        );
        assert_eq!(v["rerun"]["send"], false);
        assert_eq!(v["rerun"]["rrd"], cfg!(feature = "rerun"));
    }
}

//! Errors of the command line, each with its exit code.

use std::fmt;
use std::process::ExitCode;

use hddas_core::{SimError, SpecError};
use serde_json::{Value, json};

use crate::api_error::{sim_error_json, spec_error_json};

/// Why a command failed.
#[derive(Debug)]
pub enum CliError {
    /// The run spec was refused.
    Spec(SpecError),
    /// The run did not finish.
    Sim(SimError),
    /// A study cell's run did not finish: the error as the cell carries it (`kind`, its fields
    /// and `message`; see `hddas_core::analysis::study::error_json`).
    Cell(Value),
    /// Bad usage that clap cannot see (unknown preset, missing static dir, `--set` without `=`).
    Usage(String),
    /// A file or socket could not be used.
    Io(String),
}

impl CliError {
    pub fn exit_code(&self) -> ExitCode {
        match self {
            Self::Spec(_) | Self::Usage(_) => ExitCode::from(2),
            Self::Sim(_) | Self::Cell(_) | Self::Io(_) => ExitCode::from(1),
        }
    }
}

impl CliError {
    /// The error as JSON, the body the HTTP endpoints put under `"error"`: `kind` and
    /// `message` (a refused spec adds `field`, `value`, `allowed`; a failed run its own
    /// fields); `kind` is `usage` or `io` for the CLI's own errors.
    pub fn json_body(&self) -> Value {
        match self {
            Self::Spec(e) => spec_error_json(e),
            Self::Sim(e) => sim_error_json(e),
            Self::Cell(e) => e.clone(),
            Self::Usage(m) => json!({ "kind": "usage", "message": m }),
            Self::Io(m) => json!({ "kind": "io", "message": m }),
        }
    }
}

impl From<SpecError> for CliError {
    fn from(err: SpecError) -> Self {
        Self::Spec(err)
    }
}

impl From<SimError> for CliError {
    fn from(err: SimError) -> Self {
        match err {
            SimError::Spec(spec) => Self::Spec(spec),
            other => Self::Sim(other),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Spec(e) => {
                // A study's own parameters (`--speeds-rpm`, `--seeds`, …) are not run-spec fields.
                let study_param = hddas_core::analysis::study::Study::ALL
                    .iter()
                    .any(|s| s.info().params.iter().any(|p| p.name == e.field))
                    || e.field == "cells";
                let what = if study_param { "invalid study parameter" } else { "invalid run spec" };
                writeln!(f, "error: {what}: {}", e.message)?;
                writeln!(f, "  field:   {}", e.field)?;
                if !e.value.is_empty() {
                    writeln!(f, "  value:   {}", e.value)?;
                }
                write!(f, "  allowed: {}", e.allowed)
            }
            Self::Sim(e) => write!(f, "error: the run failed: {e}"),
            Self::Cell(e) => write!(f, "error: the run failed: {}", e["message"].as_str().unwrap_or("(no message)")),
            Self::Usage(m) | Self::Io(m) => write!(f, "error: {m}"),
        }
    }
}

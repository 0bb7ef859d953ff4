//! A run's recorded time histories: a chunk of consecutive samples as the solver delivers it,
//! and the whole history, both column-major with one column per [`Signal`].

use crate::run_spec::{SIGNAL_COUNT, Signal};

/// A block of consecutive recorded samples, column-major (`columns[signal.index()][k]`).
#[derive(Debug, Clone, PartialEq)]
pub struct SignalChunk {
    /// Index of the first sample of this chunk in the whole run.
    pub first_sample: usize,
    /// One column per [`Signal`], all of the same length.
    pub columns: Vec<Vec<f64>>,
}

impl SignalChunk {
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn column(&self, s: Signal) -> &[f64] {
        &self.columns[s.index()]
    }
}

/// The whole recorded history of a run, column-major.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeHistories {
    /// Sample rate (Hz).
    pub sample_rate_hz: f64,
    pub columns: Vec<Vec<f64>>,
}

impl TimeHistories {
    pub fn new(sample_rate_hz: f64, capacity: usize) -> Self {
        Self { sample_rate_hz, columns: (0..SIGNAL_COUNT).map(|_| Vec::with_capacity(capacity)).collect() }
    }
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn column(&self, s: Signal) -> &[f64] {
        &self.columns[s.index()]
    }
    /// Samples at or after `t0_s`, for one signal.
    pub fn after(&self, s: Signal, t0_s: f64) -> &[f64] {
        let start = self.column(Signal::Time).partition_point(|&t| t < t0_s - 1e-12);
        &self.column(s)[start..]
    }
    /// Writes the history as CSV with a header of signal names.
    pub fn write_csv(&self, mut w: impl std::io::Write) -> std::io::Result<()> {
        let header: Vec<&str> = Signal::ALL.iter().map(|s| s.name()).collect();
        writeln!(w, "{}", header.join(","))?;
        let mut line = String::new();
        for k in 0..self.len() {
            line.clear();
            for (j, col) in self.columns.iter().enumerate() {
                if j > 0 {
                    line.push(',');
                }
                use std::fmt::Write as _;
                let _ = write!(line, "{}", col[k]);
            }
            writeln!(w, "{line}")?;
        }
        Ok(())
    }
}

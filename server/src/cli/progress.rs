//! A percentage on stderr while a run computes.

use std::io::{IsTerminal, Write};
use std::ops::ControlFlow;

use hddas_core::{RunObserver, SignalChunk};

/// Runs at least this long (simulated s) report progress even when stderr is not a terminal.
const LONG_RUN_S: f64 = 30.0;

/// Prints `simulating… 42%` on stderr: rewritten in place on a terminal, one line per 10 %
/// otherwise (and then only for long runs, so scripts' logs stay short).
pub struct Progress {
    terminal: bool,
    enabled: bool,
    last_percent: Option<u32>,
}

impl Progress {
    pub fn new(duration_s: f64) -> Self {
        let terminal = std::io::stderr().is_terminal();
        Self { terminal, enabled: terminal || duration_s >= LONG_RUN_S, last_percent: None }
    }

    /// Clears the in-place line.
    pub fn finish(&self) {
        if self.enabled && self.terminal && self.last_percent.is_some() {
            eprint!("\r\x1b[K");
        }
    }
}

impl RunObserver for Progress {
    fn on_chunk(&mut self, _chunk: &SignalChunk, fraction_done: f64) -> ControlFlow<()> {
        if !self.enabled {
            return ControlFlow::Continue(());
        }
        let percent = (fraction_done * 100.0).clamp(0.0, 100.0) as u32;
        let step = if self.terminal { 1 } else { 10 };
        if self.last_percent.is_none_or(|last| percent >= last + step) {
            self.last_percent = Some(percent);
            let mut err = std::io::stderr().lock();
            if self.terminal {
                let _ = write!(err, "\rsimulating… {percent:3}%");
            } else {
                let _ = writeln!(err, "simulating… {percent}%");
            }
            let _ = err.flush();
        }
        ControlFlow::Continue(())
    }
}

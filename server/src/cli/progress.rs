//! A percentage on stderr while a run computes, only for a person watching: while standard
//! error is a terminal, and not with `--quiet`. A script's log (stderr to a file or a pipe)
//! gets none.

use std::io::{IsTerminal, Write};
use std::ops::ControlFlow;

use hddas_core::{RunObserver, SignalChunk};

/// Prints `simulating… 42%` on stderr, rewritten in place, when stderr is a terminal.
pub struct Progress {
    enabled: bool,
    last_percent: Option<u32>,
}

impl Progress {
    /// Shown unless `quiet` or standard error is not a terminal.
    pub fn new(quiet: bool) -> Self {
        Self { enabled: !quiet && std::io::stderr().is_terminal(), last_percent: None }
    }

    /// Clears the in-place line.
    pub fn finish(&self) {
        if self.enabled && self.last_percent.is_some() {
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
        if self.last_percent.is_none_or(|last| percent > last) {
            self.last_percent = Some(percent);
            let mut err = std::io::stderr().lock();
            let _ = write!(err, "\rsimulating… {percent:3}%");
            let _ = err.flush();
        }
        ControlFlow::Continue(())
    }
}

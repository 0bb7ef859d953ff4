//! The limits a server holds its clients to (`hddas serve` flags), with their defaults.
//!
//! The CLI's own commands (`simulate` …) run any spec the field table accepts; these limits
//! are the server's only.

use std::time::Duration;

use clap::Args;
use hddas_core::spec::CostBudget;

use crate::run_slots::RunSlots;

/// Every limit of the server. `Default` gives the defaults `hddas serve --help` lists.
#[derive(Debug, Clone, PartialEq, Args)]
#[command(next_help_heading = "Limits")]
pub struct ServerLimits {
    /// Largest run cost in solver steps (duration_s / time_step_s, plus the motor model's
    /// preparation); a costlier spec is refused before it starts, naming its costly fields.
    /// The default is about 5 s of one core
    #[arg(long, value_name = "STEPS", default_value_t = 10_000_000)]
    pub max_run_cost: u64,
    /// Most recorded samples per signal (duration_s × output_rate_hz) a run may produce; a run
    /// holds them in memory (22 signals × 8 bytes each: 250000 samples are 44 MB)
    #[arg(long, value_name = "N", default_value_t = 250_000)]
    pub max_output_samples: u64,
    /// Longest simulated duration_s a run may have (s)
    #[arg(long, value_name = "S", default_value_t = 120.0)]
    pub max_duration_s: f64,
    /// Runs computing at once, all clients together [default: one per core]
    #[arg(long, value_name = "N")]
    pub max_runs: Option<usize>,
    /// Runs one client (IP address) may have computing or waiting at once, over all its
    /// sockets and downloads; more are refused (HTTP 429)
    #[arg(long, value_name = "N", default_value_t = 4)]
    pub max_client_runs: usize,
    /// Runs one client may have computing at once, so that one client never takes every
    /// slot: its further runs wait while others' runs pass [default: half the runs, at least 1]
    #[arg(long, value_name = "N")]
    pub max_client_slots: Option<usize>,
    /// Runs that may wait for a free slot, all clients together; a waiting run is told its
    /// place, one more is refused (HTTP 503) until the queue moves
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub max_queue: usize,
    /// Messages a websocket may send per second (a burst of twice as many is allowed); the
    /// messages over it are answered with an error and not acted on
    #[arg(long, value_name = "N", default_value_t = 40.0)]
    pub max_messages_per_s: f64,
    /// Wall time a whole run over a socket, or a whole download, may take from its start (s):
    /// a run still unfinished then (a slow reader) is stopped and its slot freed
    #[arg(long, value_name = "S", default_value_t = 120.0)]
    pub run_deadline_s: f64,
    /// Longest a client may accept no bytes of its download, or no frame of its socket, before
    /// it is cut off and its run stopped (s)
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub stall_timeout_s: f64,
    /// Time a client has to send a request's headers, and the longest an idle keep-alive
    /// connection is kept (s)
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub header_timeout_s: f64,
    /// Interval of the websocket keep-alive ping (s); a socket that sends nothing, not even the
    /// answering pong, for two intervals is closed
    #[arg(long, value_name = "S", default_value_t = 20.0)]
    pub ping_interval_s: f64,
    /// Open TCP connections, websockets included; one more is answered 503 and closed. Keep
    /// it below the process's open-file limit (`ulimit -n`, often 1024)
    #[arg(long, value_name = "N", default_value_t = 768)]
    pub max_connections: usize,
    /// Open websockets; one more upgrade is answered 503
    #[arg(long, value_name = "N", default_value_t = 384)]
    pub max_sockets: usize,
}

impl Default for ServerLimits {
    fn default() -> Self {
        Self {
            max_run_cost: 10_000_000,
            max_output_samples: 250_000,
            max_duration_s: 120.0,
            max_runs: None,
            max_client_runs: 4,
            max_client_slots: None,
            max_queue: 64,
            max_messages_per_s: 40.0,
            run_deadline_s: 120.0,
            stall_timeout_s: 10.0,
            header_timeout_s: 10.0,
            ping_interval_s: 20.0,
            max_connections: 768,
            max_sockets: 384,
        }
    }
}

impl ServerLimits {
    /// The cost budget every spec is checked against before it runs.
    pub fn budget(&self) -> CostBudget {
        CostBudget {
            max_compute_steps: self.max_run_cost,
            max_samples: self.max_output_samples,
            max_duration_s: self.max_duration_s,
        }
    }

    /// Runs computing at once.
    pub fn runs(&self) -> usize {
        self.max_runs.unwrap_or_else(RunSlots::default_size).max(1)
    }

    /// Runs one client may compute at once.
    pub fn client_slots(&self) -> usize {
        self.max_client_slots.unwrap_or(self.runs() / 2).clamp(1, self.runs())
    }

    pub fn run_deadline(&self) -> Duration {
        secs(self.run_deadline_s)
    }

    pub fn stall_timeout(&self) -> Duration {
        secs(self.stall_timeout_s)
    }

    pub fn header_timeout(&self) -> Duration {
        secs(self.header_timeout_s)
    }

    pub fn ping_interval(&self) -> Duration {
        secs(self.ping_interval_s)
    }

    /// A limit that cannot work (zero, negative or not a number), as a usage error.
    pub fn check(&self) -> Result<(), String> {
        let positive = [
            ("--max-duration-s", self.max_duration_s),
            ("--max-messages-per-s", self.max_messages_per_s),
            ("--run-deadline-s", self.run_deadline_s),
            ("--stall-timeout-s", self.stall_timeout_s),
            ("--header-timeout-s", self.header_timeout_s),
            ("--ping-interval-s", self.ping_interval_s),
        ];
        for (flag, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{flag} must be a positive number of seconds (or per second), got {v}"));
            }
        }
        let counts = [
            ("--max-run-cost", self.max_run_cost as usize),
            ("--max-output-samples", self.max_output_samples as usize),
            ("--max-runs", self.runs()),
            ("--max-client-runs", self.max_client_runs),
            ("--max-connections", self.max_connections),
            ("--max-sockets", self.max_sockets),
        ];
        for (flag, n) in counts {
            if n == 0 {
                return Err(format!("{flag} must be at least 1"));
            }
        }
        Ok(())
    }
}

fn secs(s: f64) -> Duration {
    Duration::try_from_secs_f64(s).unwrap_or(Duration::MAX)
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        limits: ServerLimits,
    }

    #[test]
    fn defaults_of_the_flags_are_the_default_limits() {
        assert_eq!(Cli::parse_from(["x"]).limits, ServerLimits::default());
        assert!(ServerLimits::default().check().is_ok());
    }

    #[test]
    fn unusable_limits_are_refused() {
        let zero = ServerLimits { max_client_runs: 0, ..ServerLimits::default() };
        assert!(zero.check().unwrap_err().contains("--max-client-runs"));
        let nan = ServerLimits { run_deadline_s: f64::NAN, ..ServerLimits::default() };
        assert!(nan.check().unwrap_err().contains("--run-deadline-s"));
    }
}

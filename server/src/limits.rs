//! The limits a server holds its clients to (`hddas serve` flags), with their defaults.
//!
//! The CLI's own commands (`simulate` …) run any spec the field table accepts; these limits
//! are the server's only. The accounting that keeps them lives beside it:
//!
//! - [`run_slots`]: the run accounting (slots, the fair queue with places and time slicing,
//!   per-client shares, each run's memory) and the blocking-thread bridge;
//! - [`client_key`]: who a client is (an address prefix), for every per-client share;
//! - [`client_counts`]: one client's share of the connection and socket caps;
//! - [`memory_budget`]: the bytes work may hold, all clients together and per client.

pub mod client_counts;
pub mod client_key;
pub mod memory_budget;
pub mod run_slots;

use std::time::Duration;

use clap::Args;
use hddas_core::run_spec::CostBudget;

use crate::limits::client_key::ClientPrefixes;
use crate::limits::memory_budget::{MB, MemoryBudget, fixed_bytes};
use crate::limits::run_slots::RunSlots;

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
    /// Runs one client (an address prefix: --client-prefix-v4, --client-prefix-v6) may have
    /// computing or waiting at once, over all its sockets and downloads; more are refused
    /// (HTTP 429)
    #[arg(long, value_name = "N", default_value_t = 4)]
    pub max_client_runs: usize,
    /// Runs one client may have computing at once, so that one client never takes every
    /// slot: its further runs wait while others' runs pass [default: half the runs, at least 1]
    #[arg(long, value_name = "N")]
    pub max_client_slots: Option<usize>,
    /// Runs that may wait for a free slot, all clients together; a waiting run is told its
    /// place, one more is refused (HTTP 503) until the queue moves. A waiting run holds only its
    /// memory reservation (under --max-memory-mb), so the queue is sized for people: 64
    /// clients each with their --max-client-runs waiting
    #[arg(long, value_name = "N", default_value_t = 256)]
    pub max_queue: usize,
    /// Messages a websocket may send per second (a burst of twice as many is allowed); the
    /// messages over it are answered with an error and not acted on
    #[arg(long, value_name = "N", default_value_t = 40.0)]
    pub max_messages_per_s: f64,
    /// Wall time a whole run over a socket, or a whole download, may take from its start (s):
    /// a run still unfinished then (a slow reader) is stopped and its slot freed
    #[arg(long, value_name = "S", default_value_t = 120.0)]
    pub run_deadline_s: f64,
    /// Longest a client may take less than one 64 KiB frame of its socket, or no byte of its
    /// download, before it is cut off and its run stopped (s); a socket is closed with 1008 and
    /// the reason. Readers of 6.4 KB/s and up are served at the default
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub stall_timeout_s: f64,
    /// Time a client has to send a request's headers, and the longest an idle keep-alive
    /// connection is kept (s)
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub header_timeout_s: f64,
    /// Interval of the websocket keep-alive ping (s); a socket that for two intervals sends
    /// nothing, not even the answering pong, and takes no frame is closed (1008, with the reason)
    #[arg(long, value_name = "S", default_value_t = 20.0)]
    pub ping_interval_s: f64,
    /// Open TCP connections, websockets included; one more is answered 503 and closed. Keep
    /// it below the process's open-file limit (`ulimit -n`, often 1024)
    #[arg(long, value_name = "N", default_value_t = 768)]
    pub max_connections: usize,
    /// Open websockets; one more upgrade is answered 503
    #[arg(long, value_name = "N", default_value_t = 384)]
    pub max_sockets: usize,
    /// Memory the server may hold, all clients together (MB): the program and each open
    /// connection's buffers are budgeted first, the rest is shared by runs, studies and
    /// queued frames, at most half of it per client; work that would pass it waits or is refused
    #[arg(long, value_name = "MB", default_value_t = 300)]
    pub max_memory_mb: u64,
    /// Bits of an IPv4 address that name one client, for every per-client share (32: each
    /// address is a client)
    #[arg(long, value_name = "BITS", default_value_t = 32)]
    pub client_prefix_v4: u8,
    /// Bits of an IPv6 address that name one client (64: each /64 network, what one host is
    /// usually given, is a client)
    #[arg(long, value_name = "BITS", default_value_t = 64)]
    pub client_prefix_v6: u8,
    // Per-client shares of the caps and time slicing of the run slots.
    /// Open TCP connections one client may hold, websockets included; one more is answered 429
    /// and closed [default: a quarter of --max-connections, so that one client never takes
    /// every place: with three clients at their share a fourth is still served]
    #[arg(long, value_name = "N")]
    pub max_client_connections: Option<usize>,
    /// Open websockets one client may hold; one more upgrade is answered 429 [default: a
    /// quarter of --max-sockets, for the same reason]
    #[arg(long, value_name = "N")]
    pub max_client_sockets: Option<usize>,
    /// How long a run keeps its slot while another client's run waits (ms); it then gives the
    /// slot to the client that has used the least slot time recently and waits its turn. 0: a
    /// run keeps its slot to its end (first come, first served within the fair order)
    #[arg(long, value_name = "MS", default_value_t = 50)]
    pub run_quantum_ms: u64,

    // Studies and contact maps.
    /// Largest cost of one study or contact map in solver steps, all its cells together
    /// (each cell's as --max-run-cost counts it); a costlier one is refused before it starts,
    /// naming the fields that make it costly. The default is about 2 minutes of one core
    /// (≈ 2 M steps/s, as --max-run-cost counts): 15 times the costliest default study (the
    /// Campbell diagram at version 1's defaults, 15.7 M steps), room for a Campbell diagram of
    /// 120 s runs (183 M), while a 2000-cell sweep of long runs (up to 20 G) is refused
    #[arg(long, value_name = "STEPS", default_value_t = 240_000_000)]
    pub max_study_cost: u64,
    /// Wall time a study or a contact map may take from its start (s): a study still running
    /// then ends with an `error` line of kind `deadline`, a contact map is answered 503
    /// `deadline`. The default is 5 times what the costliest accepted study takes alone in one
    /// slot (--max-study-cost), for its cells' waits in the queue behind other clients' runs
    #[arg(long, value_name = "S", default_value_t = 600.0)]
    pub study_deadline_s: f64,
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
            max_queue: 256,
            max_messages_per_s: 40.0,
            run_deadline_s: 120.0,
            stall_timeout_s: 10.0,
            header_timeout_s: 10.0,
            ping_interval_s: 20.0,
            max_connections: 768,
            max_sockets: 384,
            max_memory_mb: 300,
            client_prefix_v4: 32,
            client_prefix_v6: 64,
            max_client_connections: None,
            max_client_sockets: None,
            run_quantum_ms: 50,
            max_study_cost: 240_000_000,
            study_deadline_s: 600.0,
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

    /// The prefixes that make addresses one client.
    pub fn client_prefixes(&self) -> ClientPrefixes {
        ClientPrefixes { v4: self.client_prefix_v4, v6: self.client_prefix_v6 }
    }

    /// Bytes of `--max-memory-mb` left for work once the program and the connections'
    /// buffers are budgeted (zero if none is).
    pub fn work_memory_bytes(&self) -> u64 {
        self.max_memory_mb.saturating_mul(MB).saturating_sub(fixed_bytes(self.max_connections))
    }

    /// The memory budget of `--max-memory-mb`: the work part, half of it per client.
    pub fn memory_budget(&self) -> std::sync::Arc<MemoryBudget> {
        let total = self.work_memory_bytes();
        MemoryBudget::new(total, total / 2)
    }

    /// Runs computing at once.
    pub fn runs(&self) -> usize {
        self.max_runs.unwrap_or_else(RunSlots::default_size).max(1)
    }

    /// Runs one client may compute at once.
    pub fn client_slots(&self) -> usize {
        self.max_client_slots.unwrap_or(self.runs() / 2).clamp(1, self.runs())
    }

    /// Connections one client may hold: `--max-client-connections`, or a quarter of the total
    /// (at least 1, at most the total).
    pub fn client_connections(&self) -> usize {
        self.max_client_connections.unwrap_or(self.max_connections / 4).clamp(1, self.max_connections.max(1))
    }

    /// Websockets one client may hold: `--max-client-sockets`, or a quarter of the total.
    pub fn client_sockets(&self) -> usize {
        self.max_client_sockets.unwrap_or(self.max_sockets / 4).clamp(1, self.max_sockets.max(1))
    }

    /// The run slots' limits: slots, queue, per-client shares and the time-slicing quantum.
    pub fn slot_limits(&self) -> crate::limits::run_slots::SlotLimits {
        crate::limits::run_slots::SlotLimits {
            size: self.runs(),
            max_queue: self.max_queue,
            max_client_runs: self.max_client_runs,
            max_client_slots: self.client_slots(),
            quantum: (self.run_quantum_ms > 0).then(|| Duration::from_millis(self.run_quantum_ms)),
        }
    }

    pub fn run_deadline(&self) -> Duration {
        secs(self.run_deadline_s)
    }

    pub fn stall_timeout(&self) -> Duration {
        secs(self.stall_timeout_s)
    }

    pub fn study_deadline(&self) -> Duration {
        secs(self.study_deadline_s)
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
            ("--study-deadline-s", self.study_deadline_s),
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
            ("--max-client-connections", self.max_client_connections.unwrap_or(1)),
            ("--max-client-sockets", self.max_client_sockets.unwrap_or(1)),
            ("--max-study-cost", self.max_study_cost as usize),
        ];
        for (flag, n) in counts {
            if n == 0 {
                return Err(format!("{flag} must be at least 1"));
            }
        }
        self.client_prefixes().check()?;
        let fixed_mb = fixed_bytes(self.max_connections).div_ceil(MB);
        let least_mb = fixed_mb + 2 * crate::limits::memory_budget::RUN_OVERHEAD_BYTES.div_ceil(MB);
        if self.max_memory_mb < least_mb {
            return Err(format!(
                "--max-memory-mb must be at least {least_mb} with --max-connections {}: the program and the \
                 connections' buffers take {fixed_mb} MB before any run, got {}",
                self.max_connections, self.max_memory_mb
            ));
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
        let small = ServerLimits { max_memory_mb: 20, ..ServerLimits::default() };
        assert!(small.check().unwrap_err().contains("--max-memory-mb"));
        let none = ServerLimits { max_client_sockets: Some(0), ..ServerLimits::default() };
        assert!(none.check().unwrap_err().contains("--max-client-sockets"));
    }

    #[test]
    fn a_client_has_a_quarter_of_the_connections_and_sockets_by_default() {
        let limits = ServerLimits::default();
        assert_eq!((limits.client_connections(), limits.client_sockets()), (192, 96));
        let tiny = ServerLimits { max_connections: 3, max_sockets: 2, ..ServerLimits::default() };
        assert_eq!((tiny.client_connections(), tiny.client_sockets()), (1, 1), "at least one");
        let set = ServerLimits { max_client_connections: Some(10_000), ..ServerLimits::default() };
        assert_eq!(set.client_connections(), 768, "at most the total");
        assert_eq!(limits.slot_limits().quantum, Some(crate::limits::run_slots::QUANTUM));
        assert_eq!(ServerLimits { run_quantum_ms: 0, ..limits }.slot_limits().quantum, None);
    }

    #[test]
    fn every_default_study_and_the_default_contact_map_pass_the_default_study_budgets() {
        use hddas_core::analysis::contact_map::{check_contact_map_cost, contact_map_base};
        use hddas_core::analysis::study::{Study, StudyRequest};
        let limits = ServerLimits::default();
        let share = limits.memory_budget().share();
        let base = hddas_core::RunSpec::default();
        // Every version's defaults: a share link of an older version opens its studies too.
        for (v, study) in (1..=hddas_core::run_spec::SPEC_VERSION).flat_map(|v| Study::ALL.map(|s| (v, s))) {
            let base = hddas_core::run_spec::versions::defaults_of(v).unwrap();
            let plan = StudyRequest::defaults(study).plan(&base).unwrap();
            let cost = plan.check_cost(limits.max_study_cost).unwrap();
            let running = crate::limits::memory_budget::run_bytes(&plan.cells[0]) * limits.client_slots() as u64;
            println!(
                "v{v} {}: {} cells, {cost} steps ({:.1} % of --max-study-cost), keeps {} KB + {} KB running",
                study.name(),
                plan.cells.len(),
                100.0 * cost as f64 / limits.max_study_cost as f64,
                plan.retained_bytes() / 1024,
                running / 1024
            );
            assert!(plan.retained_bytes() + running <= share, "{}", study.name());
        }
        for v in 1..=hddas_core::run_spec::SPEC_VERSION {
            let base = hddas_core::run_spec::versions::defaults_of(v).unwrap();
            let map = check_contact_map_cost(&contact_map_base(&base), limits.max_study_cost).unwrap();
            println!("v{v} contact map: {map} steps");
        }
        let _ = base;
        // The costly map: 8 M steps a cell.
        let fine = hddas_core::RunSpec {
            time_step_s: 0.00000125,
            time_step_rule: hddas_core::run_spec::TimeStepRule::Fixed,
            ..hddas_core::run_spec::versions::defaults_of(5).unwrap()
        };
        assert!(check_contact_map_cost(&contact_map_base(&fine), limits.max_study_cost).is_err());
    }

    #[test]
    fn the_default_memory_budget_holds_the_largest_accepted_socket_run_in_a_clients_share() {
        let limits = ServerLimits::default();
        let budget = limits.memory_budget();
        let largest = crate::limits::memory_budget::run_bytes(&hddas_core::RunSpec {
            duration_s: 50.0,
            output_rate_hz: 5000.0,
            ..hddas_core::RunSpec::default()
        });
        let socket_run = largest + crate::ws::session::SOCKET_QUEUE_BYTES as u64;
        assert!(socket_run <= budget.share(), "{socket_run} > {}", budget.share());
        assert!(budget.total() + fixed_bytes(limits.max_connections) <= limits.max_memory_mb * MB);
    }
}

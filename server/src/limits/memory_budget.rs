//! The server's memory budget: the bytes that runs, studies and sockets' queued frames may
//! hold, all clients together and per client (`--max-memory-mb`; a client's share is half the
//! work part). Every piece of work that holds memory in proportion to what a client asked for
//! reserves its bytes here before it starts and gives them back when they are freed, so that
//! the sum stays under the bound however many clients ask at once.
//!
//! What is *not* reserved piece by piece is budgeted up front ([`fixed_bytes`]): the program
//! itself and its runtime, and each open connection's buffers (hyper's and the websocket
//! library's), at their worst, times `--max-connections`.
//!
//! A reservation is refused at once when it could never fit (larger than a client's share);
//! otherwise it is refused ([`MemoryBudget::try_reserve`]) or waits
//! ([`MemoryBudget::reserve_queued`]) while the client's share or the total is short.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};

use hddas_core::RunSpec;
use tokio::sync::Notify;

use crate::limits::client_key::ClientKey;

/// One mebibyte.
pub const MB: u64 = 1024 * 1024;

/// Resident memory of the idle server (binary, runtime, the embedded page, the schema): about
/// 12 MB measured on the release build (VmRSS after start), taken with room to spare.
pub const BASE_BYTES: u64 = 24 * MB;

/// Worst-case buffers of one open connection: hyper's read buffer grows to at most ~400 KB
/// only for a request head that large (refused at 64 KB of body, heads are small), its write
/// buffer, and for a websocket tungstenite's read buffer and write buffer (128 KB by
/// default). Measured: 200 idle websockets and 500 idle connections add ≈ 26 MB together
/// (≈ 37 KB each); 64 KB leaves room for partly read messages.
pub const CONNECTION_BYTES: u64 = 64 * 1024;

/// Memory a run holds besides its recorded histories and what is derived from them: the
/// plant, the stepper, the chunk buffers (≈ 0.3 MB measured for the default run).
pub const RUN_OVERHEAD_BYTES: u64 = MB / 2;

/// The part of `--max-memory-mb` that no reservation can take: [`BASE_BYTES`] and
/// [`CONNECTION_BYTES`] for each of `max_connections`.
pub fn fixed_bytes(max_connections: usize) -> u64 {
    BASE_BYTES + CONNECTION_BYTES.saturating_mul(max_connections as u64)
}

/// The bytes a run of `spec` holds while it computes: its recorded histories (samples ×
/// signals × 8 bytes, allocated up front by the solver), a quarter more for what is derived
/// from them (spectra, indices, the encoded result), and [`RUN_OVERHEAD_BYTES`].
///
/// Measured on the release server (peak VmHWM over the idle process, one websocket run read
/// at full speed): 50 s at 5 kHz (44.0 MB of histories) 55.6 MB, 10 s at 5 kHz (8.8 MB)
/// 12.0 MB, both with the socket's queue and the kernel's buffers; `hddas simulate` of the
/// first, 43.7 MB. The estimate with the socket's queue (`SOCKET_QUEUE_BYTES`) is 56.2 MB and
/// 11.8 MB.
pub fn run_bytes(spec: &RunSpec) -> u64 {
    let histories = spec.cost().output_bytes();
    histories.saturating_add(histories / 4).saturating_add(RUN_OVERHEAD_BYTES)
}

/// Why memory was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MemoryRefused {
    /// More than one client may ever hold: the request must be made smaller.
    #[error(
        "this needs about {needed_mb} MB of memory, more than one client may hold on this server ({share_mb} MB, \
         half of what hddas serve --max-memory-mb leaves for work); ask for less"
    )]
    TooLarge { needed_mb: u64, share_mb: u64 },
    /// The client already holds its share: it must wait for its other work to finish.
    #[error(
        "this client already holds {held_mb} MB of the server's memory and this needs {needed_mb} MB more, \
         past its share of {share_mb} MB (hddas serve --max-memory-mb); wait for its other runs to finish"
    )]
    ClientShare { needed_mb: u64, held_mb: u64, share_mb: u64 },
    /// All clients together hold the whole budget (only from [`MemoryBudget::try_reserve`]).
    #[error(
        "the server's memory budget is taken ({total_mb} MB for work, hddas serve --max-memory-mb); try again shortly"
    )]
    Full { total_mb: u64 },
}

/// The budget; shared by every handler (`AppState::memory`).
#[derive(Debug)]
pub struct MemoryBudget {
    /// Bytes all reservations together may hold.
    total: u64,
    /// Bytes one client's reservations may hold.
    share: u64,
    ledger: Mutex<Ledger>,
    freed: Notify,
    /// Bytes given back since the allocator was last asked to return free pages
    /// ([`MemoryBudget::trim_if_freed`]).
    freed_since_trim: std::sync::atomic::AtomicU64,
}

#[derive(Debug, Default)]
struct Ledger {
    used: u64,
    per_client: HashMap<ClientKey, u64>,
}

impl MemoryBudget {
    /// A budget of `total` bytes for work, `share` of them per client (at most `total`).
    pub fn new(total: u64, share: u64) -> Arc<Self> {
        Arc::new(Self {
            total,
            share: share.min(total),
            ledger: Mutex::default(),
            freed: Notify::new(),
            freed_since_trim: Default::default(),
        })
    }

    /// No bound (tests and tools that do not serve).
    pub fn unbounded() -> Arc<Self> {
        Self::new(u64::MAX, u64::MAX)
    }

    /// Bytes for work, all clients together.
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Bytes one client may hold.
    pub fn share(&self) -> u64 {
        self.share
    }

    /// Bytes reserved now.
    pub fn used(&self) -> u64 {
        self.ledger().used
    }

    /// Bytes `client` holds now.
    pub fn held_by(&self, client: ClientKey) -> u64 {
        self.ledger().per_client.get(&client).copied().unwrap_or(0)
    }

    fn ledger(&self) -> MutexGuard<'_, Ledger> {
        // Only ever left consistent.
        self.ledger.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Whether `bytes` for `client` would be refused now (without reserving them).
    pub fn check(&self, client: Option<ClientKey>, bytes: u64) -> Result<(), MemoryRefused> {
        let ledger = self.ledger();
        self.check_share(&ledger, client, bytes)?;
        if ledger.used.saturating_add(bytes) > self.total {
            return Err(MemoryRefused::Full { total_mb: self.total / MB });
        }
        Ok(())
    }

    /// Reserves `bytes` for `client` at once, or says why not.
    pub fn try_reserve(self: &Arc<Self>, client: Option<ClientKey>, bytes: u64) -> Result<Reservation, MemoryRefused> {
        let mut ledger = self.ledger();
        self.check_share(&ledger, client, bytes)?;
        if ledger.used.saturating_add(bytes) > self.total {
            return Err(MemoryRefused::Full { total_mb: self.total / MB });
        }
        Ok(self.take(&mut ledger, client, bytes))
    }

    /// Reserves `bytes` for `client`, waiting while either the total or the client's share is
    /// short (a queued run waits for its client's other work to give memory back as for the
    /// others'); refused at once only if it could never fit. Dropping the future gives up.
    pub async fn reserve_queued(
        self: &Arc<Self>,
        client: Option<ClientKey>,
        bytes: u64,
    ) -> Result<Reservation, MemoryRefused> {
        loop {
            let freed = self.freed.notified();
            let mut freed = std::pin::pin!(freed);
            freed.as_mut().enable();
            match self.try_reserve(client, bytes) {
                Ok(r) => return Ok(r),
                Err(e @ MemoryRefused::TooLarge { .. }) => return Err(e),
                Err(_) => {}
            }
            freed.await;
        }
    }

    fn check_share(&self, ledger: &Ledger, client: Option<ClientKey>, bytes: u64) -> Result<(), MemoryRefused> {
        let Some(client) = client else {
            return if bytes > self.total {
                Err(MemoryRefused::TooLarge { needed_mb: bytes.div_ceil(MB), share_mb: self.total / MB })
            } else {
                Ok(())
            };
        };
        if bytes > self.share {
            return Err(MemoryRefused::TooLarge { needed_mb: bytes.div_ceil(MB), share_mb: self.share / MB });
        }
        let held = ledger.per_client.get(&client).copied().unwrap_or(0);
        if held.saturating_add(bytes) > self.share {
            return Err(MemoryRefused::ClientShare {
                needed_mb: bytes.div_ceil(MB),
                held_mb: held.div_ceil(MB),
                share_mb: self.share / MB,
            });
        }
        Ok(())
    }

    fn take(self: &Arc<Self>, ledger: &mut Ledger, client: Option<ClientKey>, bytes: u64) -> Reservation {
        ledger.used += bytes;
        if let Some(c) = client {
            *ledger.per_client.entry(c).or_default() += bytes;
        }
        Reservation { budget: self.clone(), client, bytes }
    }

    fn give_back(&self, client: Option<ClientKey>, bytes: u64) {
        if bytes == 0 {
            return;
        }
        {
            let mut ledger = self.ledger();
            ledger.used -= bytes;
            if let Some(c) = client
                && let Some(held) = ledger.per_client.get_mut(&c)
            {
                *held -= bytes;
                if *held == 0 {
                    ledger.per_client.remove(&c);
                }
            }
        }
        self.freed_since_trim.fetch_add(bytes, std::sync::atomic::Ordering::Relaxed);
        self.freed.notify_waiters();
    }

    /// Asks the allocator to hand free pages back to the system if work has given back at least
    /// [`TRIM_AFTER_BYTES`] since the last time; whether it did. glibc keeps freed blocks in its
    /// arenas (one per thread that allocated, and the runs' threads are many): measured, the
    /// server stayed at 104 MB after the load test's abusers left, against 8 MB at its start.
    /// `malloc_trim` walks the arenas (a few ms); call it off the runtime's threads.
    pub fn trim_if_freed(&self) -> bool {
        use std::sync::atomic::Ordering;
        if self.freed_since_trim.load(Ordering::Relaxed) < TRIM_AFTER_BYTES {
            return false;
        }
        self.freed_since_trim.store(0, Ordering::Relaxed);
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        // SAFETY: malloc_trim only releases free memory of the allocator's arenas.
        unsafe {
            libc::malloc_trim(0);
        }
        true
    }
}

/// Work given back before the allocator is asked to return free pages (see
/// [`MemoryBudget::trim_if_freed`]): a few default runs' worth, so that a busy server trims at
/// most about once per [`TRIM_INTERVAL`].
pub const TRIM_AFTER_BYTES: u64 = 16 * MB;

/// How often the server looks whether to trim.
pub const TRIM_INTERVAL: std::time::Duration = std::time::Duration::from_secs(1);

/// Trims the allocator every [`TRIM_INTERVAL`] when work has given memory back, until the
/// returned task is dropped or the runtime stops.
pub fn spawn_trimmer(budget: Arc<MemoryBudget>) -> tokio::task::JoinHandle<()> {
    tokio::spawn(async move {
        let mut ticks = tokio::time::interval(TRIM_INTERVAL);
        ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        loop {
            ticks.tick().await;
            let budget = budget.clone();
            let _ = tokio::task::spawn_blocking(move || budget.trim_if_freed()).await;
        }
    })
}

/// Bytes held in the budget until dropped.
#[derive(Debug)]
pub struct Reservation {
    budget: Arc<MemoryBudget>,
    client: Option<ClientKey>,
    bytes: u64,
}

impl Reservation {
    /// Bytes held.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }
}

impl Drop for Reservation {
    fn drop(&mut self) {
        self.budget.give_back(self.client, self.bytes);
    }
}

#[cfg(test)]
mod tests {
    use std::net::{IpAddr, Ipv4Addr};
    use std::time::Duration;

    use super::*;

    fn client(n: u8) -> Option<ClientKey> {
        Some(ClientKey::exact(IpAddr::V4(Ipv4Addr::new(127, 0, 0, n))))
    }

    #[test]
    fn a_client_holds_at_most_its_share_and_gets_it_back_on_drop() {
        let budget = MemoryBudget::new(100 * MB, 50 * MB);
        let a = budget.try_reserve(client(1), 30 * MB).unwrap();
        assert!(matches!(budget.try_reserve(client(1), 30 * MB), Err(MemoryRefused::ClientShare { .. })));
        assert!(matches!(budget.try_reserve(client(1), 60 * MB), Err(MemoryRefused::TooLarge { .. })));
        let b = budget.try_reserve(client(2), 50 * MB).unwrap();
        assert!(
            matches!(budget.try_reserve(client(3), 30 * MB), Err(MemoryRefused::Full { .. })),
            "the total is taken"
        );
        assert_eq!(budget.used(), 80 * MB);
        drop((a, b));
        assert_eq!(budget.used(), 0);
        assert_eq!(budget.held_by(client(1).unwrap()), 0);
    }

    #[tokio::test]
    async fn a_queued_reservation_waits_for_the_total_and_refuses_only_what_never_fits() {
        let budget = MemoryBudget::new(100 * MB, 60 * MB);
        let first = budget.try_reserve(client(1), 60 * MB).unwrap();
        let waiting = tokio::spawn({
            let budget = budget.clone();
            async move { budget.reserve_queued(client(2), 60 * MB).await.map(|r| r.bytes()) }
        });
        tokio::time::sleep(Duration::from_millis(20)).await;
        assert!(!waiting.is_finished(), "waits while the total is short");
        assert!(matches!(budget.reserve_queued(client(1), 61 * MB).await, Err(MemoryRefused::TooLarge { .. })));
        drop(first);
        assert_eq!(tokio::time::timeout(Duration::from_secs(1), waiting).await.unwrap().unwrap(), Ok(60 * MB));
    }
}

//! Whether an HTTP client takes the bytes of a streamed answer (a study's lines), measured on
//! its TCP connection rather than on the server's own buffers.
//!
//! A study's lines are small (a sweep's ≈ 0.6 KB): between the study and a client that reads
//! nothing sit the line channel, hyper's write buffer and the kernel's send buffer, which grows
//! to 4 MB on Linux (measured on loopback: 3.9 MB taken before a write blocks), so the lines of a
//! whole 2000-cell sweep fit and a stall timer on the channel never fires. The client's own
//! receive window is what fills: a client that reads nothing takes ≈ 50 KB (its receive buffer),
//! then acknowledges nothing more while the server's send queue holds bytes. So the client is
//! stalled once its socket's send queue (`SIOCOUTQ`: bytes not yet acknowledged) has held bytes
//! for the stall timeout with no byte acknowledged (`TCP_INFO`'s `tcpi_bytes_acked`).

use std::time::{Duration, Instant};

use crate::http::connections::Connection;

/// How often the socket is looked at while a study runs (two system calls each time).
const PROBE_EVERY: Duration = Duration::from_millis(200);

/// The TCP progress of one connection, from a duplicate of its socket's descriptor.
pub struct SocketProgress {
    #[cfg(target_os = "linux")]
    fd: std::os::fd::OwnedFd,
    acked: u64,
    progress_at: Instant,
}

#[cfg(target_os = "linux")]
impl SocketProgress {
    /// The progress of `connection`'s socket. Call it only while serving one of its requests:
    /// its socket is then open (hyper's connection task owns it and is polling this request).
    pub fn of(connection: &Connection) -> Option<Self> {
        use std::os::fd::{FromRawFd, OwnedFd};
        let raw = connection.raw_fd()?;
        // SAFETY: `raw` is the socket of the connection whose request is being served, so it is
        // open for the length of this call; `dup` gives a descriptor of our own, closed on drop.
        let fd = unsafe { libc::dup(raw) };
        if fd < 0 {
            return None;
        }
        // SAFETY: `fd` was just returned by `dup` and is owned by nothing else.
        let fd = unsafe { OwnedFd::from_raw_fd(fd) };
        let mut probe = Self { fd, acked: 0, progress_at: Instant::now() };
        probe.acked = probe.read()?.1;
        Some(probe)
    }

    /// (bytes in the send queue not yet acknowledged, bytes acknowledged so far).
    fn read(&self) -> Option<(u64, u64)> {
        use std::os::fd::AsRawFd;
        let fd = self.fd.as_raw_fd();
        let mut queued: libc::c_int = 0;
        // SAFETY: TIOCOUTQ (SIOCOUTQ) writes one int to the pointer given.
        if unsafe { libc::ioctl(fd, libc::TIOCOUTQ, &mut queued) } != 0 {
            return None;
        }
        // SAFETY: a zeroed tcp_info is valid; getsockopt writes at most `len` bytes into it.
        let mut info: libc::tcp_info = unsafe { std::mem::zeroed() };
        let mut len = std::mem::size_of::<libc::tcp_info>() as libc::socklen_t;
        let got =
            unsafe { libc::getsockopt(fd, libc::IPPROTO_TCP, libc::TCP_INFO, (&raw mut info).cast(), &raw mut len) };
        if got != 0 {
            return None;
        }
        Some((queued.max(0) as u64, info.tcpi_bytes_acked))
    }

    /// How long the client has had bytes waiting and taken none (zero while it keeps up).
    fn stalled_for(&mut self, now: Instant) -> Duration {
        let Some((queued, acked)) = self.read() else { return Duration::ZERO };
        if queued == 0 || acked != self.acked {
            self.acked = acked;
            self.progress_at = now;
        }
        now.duration_since(self.progress_at)
    }
}

#[cfg(not(target_os = "linux"))]
impl SocketProgress {
    /// Not measured on this system: only the line channel's timeout applies.
    pub fn of(_connection: &Connection) -> Option<Self> {
        None
    }

    fn stalled_for(&mut self, _now: Instant) -> Duration {
        Duration::ZERO
    }
}

/// Resolves once the client of `probe` has taken no byte for `stall` while bytes waited for it;
/// never without a probe.
pub async fn stalled(probe: Option<SocketProgress>, stall: Duration) {
    let Some(mut probe) = probe else { return std::future::pending().await };
    let mut tick = tokio::time::interval(PROBE_EVERY.min(stall / 4).max(Duration::from_millis(10)));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    loop {
        tick.tick().await;
        if probe.stalled_for(Instant::now()) >= stall {
            return;
        }
    }
}

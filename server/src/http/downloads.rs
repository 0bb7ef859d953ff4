//! Download bodies streamed as the run produces them: the run's thread writes (and, when the
//! client accepts it, gzip-compresses) the body into a bounded channel that the response
//! reads, so memory per download is bounded ([`PIECES_IN_FLIGHT`] × [`PIECE_BYTES`]) and a
//! client that reads slowly slows its own run down (back-pressure). The whole response has a
//! deadline, and a client that takes nothing for the stall timeout is treated as past it: the
//! run stops, its slot is freed and the connection is cut off, so a client that reads slowly
//! or not at all holds neither memory nor a slot for long.

use std::io::{self, Write};
use std::time::Duration;

use axum::body::Body;
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};
use bytes::Bytes;
use flate2::Compression;
use flate2::write::GzEncoder;
use hddas_core::{RunSpec, Signal, SignalChunk};
use tokio::sync::mpsc;
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

use crate::api_error::ApiError;
use crate::http::connections::Connection;
use crate::limits::run_slots::{CancelFlag, SlotTurn};

/// Bytes the run's thread writes before handing them to the response.
pub const PIECE_BYTES: usize = 64 * 1024;

/// Pieces that may wait between the run's thread and the socket.
pub const PIECES_IN_FLIGHT: usize = 4;

/// What the run's thread hands to the response: bytes, or the error response of why it stopped.
enum Piece {
    Bytes(Bytes),
    Failed(Response),
}

/// The writing end, used on the run's thread (blocking). Buffers [`PIECE_BYTES`], then waits
/// for room in the channel until the deadline.
pub struct BodyWriter {
    tx: mpsc::Sender<Piece>,
    buf: Vec<u8>,
    deadline: Instant,
    /// Longest wait for room in the channel (a client that reads nothing).
    stall: Duration,
    runtime: tokio::runtime::Handle,
    /// Set by [`MaybeGzip::fail`]: nothing more is sent.
    failed: bool,
    /// Shared with the reader: the body failed, so its end is an error, never a complete body
    /// (for when the failure itself finds no room in the channel), and the connection is cut.
    broken: CancellationToken,
    /// The run's turn in its slot, lent while the writer waits for the client to read
    /// ([`BodyWriter::lend_slot_while_waiting`]).
    lender: Option<(SlotTurn, CancelFlag)>,
}

/// The reading end: turned into the response once the first bytes (or a failure) arrive.
pub struct BodyReader {
    rx: mpsc::Receiver<Piece>,
    deadline: Instant,
    broken: CancellationToken,
}

/// A body channel whose writer gives up at `deadline`, or when the client has taken nothing
/// for `stall`. Must be called inside the runtime.
pub fn body_channel(deadline: Instant, stall: Duration) -> (BodyWriter, BodyReader) {
    let (tx, rx) = mpsc::channel(PIECES_IN_FLIGHT);
    let writer = BodyWriter {
        tx,
        buf: Vec::with_capacity(PIECE_BYTES),
        deadline,
        stall,
        runtime: tokio::runtime::Handle::current(),
        failed: false,
        broken: CancellationToken::new(),
        lender: None,
    };
    let broken = writer.broken.clone();
    (writer, BodyReader { rx, deadline, broken })
}

fn gone() -> io::Error {
    io::Error::new(io::ErrorKind::BrokenPipe, "the client stopped reading or went away")
}

impl BodyWriter {
    /// While it waits for the client to take its pieces, the run lends its CPU slot (its count
    /// and memory stay): a download that is read slowly, or not at all, never holds a slot idle.
    pub fn lend_slot_while_waiting(&mut self, turn: SlotTurn, cancel: CancelFlag) {
        self.lender = Some((turn, cancel));
    }

    fn send(&self, piece: Piece) -> io::Result<()> {
        let deadline = self.deadline.min(Instant::now() + self.stall);
        let lend = self.lender.as_ref().filter(|_| self.tx.capacity() == 0);
        if let Some((turn, _)) = lend {
            turn.lend();
        }
        let sent = self
            .runtime
            .block_on(async { tokio::time::timeout_at(deadline, self.tx.send(piece)).await })
            .map_err(|_| io::Error::new(io::ErrorKind::TimedOut, "the download passed its deadline"))?
            .map_err(|_| gone());
        if let Some((turn, cancel)) = lend
            && turn.take_back(cancel).is_break()
        {
            return Err(gone());
        }
        sent
    }
}

impl BodyWriter {
    /// Completes when the reading end is gone (the response was dropped: client gone).
    pub fn reader_gone(&self) -> impl std::future::Future<Output = ()> + Send + 'static {
        let tx = self.tx.clone();
        async move { tx.closed().await }
    }
}

impl Write for BodyWriter {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        if self.failed {
            return Err(gone());
        }
        self.buf.extend_from_slice(data);
        if self.buf.len() >= PIECE_BYTES {
            self.flush()?;
        }
        Ok(data.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.buf.is_empty() || self.failed {
            return Ok(());
        }
        let piece = Bytes::from(std::mem::replace(&mut self.buf, Vec::with_capacity(PIECE_BYTES)));
        self.send(Piece::Bytes(piece))
    }
}

impl Drop for BodyWriter {
    /// Whatever is left is sent when the writer is dropped (the body's end).
    fn drop(&mut self) {
        let _ = self.flush();
    }
}

/// The body written through `gzip` when the client accepts it, else as is.
pub enum MaybeGzip {
    Plain(BodyWriter),
    Gzip(GzEncoder<BodyWriter>),
}

impl MaybeGzip {
    pub fn new(writer: BodyWriter, gzip: bool) -> Self {
        // Level 1: a CSV still shrinks about fivefold, at a fraction of the default level's CPU.
        if gzip { Self::Gzip(GzEncoder::new(writer, Compression::fast())) } else { Self::Plain(writer) }
    }

    /// Writes the end of the stream (gzip trailer) and sends what is left.
    pub fn finish(self) -> io::Result<()> {
        let mut writer = match self {
            Self::Plain(w) => w,
            Self::Gzip(gz) => gz.finish()?,
        };
        writer.flush()
    }

    /// Ends the body with a failure, dropping what was not sent yet: before the first bytes
    /// it becomes the error response; after them the connection is cut off (the client sees a
    /// truncated body, never a complete-looking one).
    pub fn fail(mut self, err: impl IntoResponse + std::fmt::Display) {
        tracing::debug!(error = %err, "download failed");
        let w = match &mut self {
            Self::Plain(w) => w,
            Self::Gzip(gz) => gz.get_mut(),
        };
        w.failed = true;
        w.broken.cancel();
        let tx = w.tx.clone();
        drop(self);
        // Never waits: a reader that takes nothing gets the failure as the end of its body
        // (`broken`), and the watchdog cuts its connection.
        let _ = tx.try_send(Piece::Failed(err.into_response()));
    }
}

impl Write for MaybeGzip {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        match self {
            Self::Plain(w) => w.write(data),
            Self::Gzip(gz) => gz.write(data),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        // Only the end of the body flushes: a gzip flush per piece would cost compression.
        Ok(())
    }
}

/// Whether the request's `Accept-Encoding` accepts gzip (`gzip` or `*`, with a non-zero q).
pub fn accepts_gzip(headers: &HeaderMap) -> bool {
    headers.get_all(header::ACCEPT_ENCODING).iter().filter_map(|v| v.to_str().ok()).flat_map(|v| v.split(',')).any(
        |item| {
            let mut parts = item.split(';');
            let coding = parts.next().unwrap_or("").trim();
            let q = parts
                .filter_map(|p| p.trim().strip_prefix("q="))
                .find_map(|q| q.trim().parse::<f32>().ok())
                .unwrap_or(1.0);
            (coding.eq_ignore_ascii_case("gzip") || coding == "*") && q > 0.0
        },
    )
}

impl BodyReader {
    /// Waits (until the deadline) for the first piece: a failure before any byte becomes the
    /// error response (503 `deadline` if none came in time); otherwise the response streams
    /// the rest. `connection` is cut off if the
    /// body is still being sent at the deadline.
    pub async fn into_response(
        mut self,
        headers: Vec<(header::HeaderName, HeaderValue)>,
        gzip: bool,
        connection: Option<Connection>,
        seconds: f64,
    ) -> Response {
        let first = match tokio::time::timeout_at(self.deadline, self.rx.recv()).await {
            Err(_) => return ApiError::Deadline { seconds }.into_response(),
            Ok(None) => Bytes::new(),
            Ok(Some(Piece::Failed(err))) => return err,
            Ok(Some(Piece::Bytes(bytes))) => bytes,
        };
        // The watchdog: cuts the connection at the deadline unless the body has been sent
        // (the stream, dropped by hyper at its end, cancels it).
        let sent = CancellationToken::new();
        // It also cuts the connection as soon as the body fails (a stalled client included:
        // hyper, blocked writing to it, would not read the failure from the body).
        if let Some(connection) = connection {
            let (sent, broken, deadline) = (sent.clone(), self.broken.clone(), self.deadline);
            tokio::spawn(async move {
                tokio::select! {
                    () = tokio::time::sleep_until(deadline) => {
                        tracing::debug!(remote = %connection.remote, "download cut off at its deadline");
                        connection.abort();
                    }
                    () = broken.cancelled() => connection.abort(),
                    () = sent.cancelled() => {}
                }
            });
        }
        let state = (Some(first), self.rx, sent.drop_guard(), self.deadline);
        let broken = self.broken;
        let stream = futures_util::stream::unfold(state, move |(first, mut rx, guard, deadline)| {
            let broken = broken.clone();
            async move {
                if let Some(bytes) = first {
                    return Some((Ok(bytes), (None, rx, guard, deadline)));
                }
                match tokio::time::timeout_at(deadline, rx.recv()).await {
                    Ok(Some(Piece::Bytes(bytes))) => Some((Ok(bytes), (None, rx, guard, deadline))),
                    Ok(None) if broken.is_cancelled() => {
                        Some((Err(io::Error::other("the run failed")), (None, closed(), guard, deadline)))
                    }
                    Ok(None) => None,
                    Ok(Some(Piece::Failed(_))) => {
                        Some((Err(io::Error::other("the run failed")), (None, closed(), guard, deadline)))
                    }
                    Err(_) => Some((
                        Err(io::Error::new(io::ErrorKind::TimedOut, "deadline")),
                        (None, closed(), guard, deadline),
                    )),
                }
            }
        });
        let mut response = Body::from_stream(stream).into_response();
        let h = response.headers_mut();
        for (name, value) in headers {
            h.insert(name, value);
        }
        if gzip {
            h.insert(header::CONTENT_ENCODING, HeaderValue::from_static("gzip"));
        }
        h.insert(header::VARY, HeaderValue::from_static("accept-encoding"));
        // Runs are cheap to repeat and their results are not worth caching by proxies.
        h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
        response
    }
}

/// A receiver that yields nothing more (the stream ends after an error).
fn closed() -> mpsc::Receiver<Piece> {
    mpsc::channel(1).1
}

/// The CSV's head: `#` lines naming the run ([`csv_comment_lines`]), then the header line of
/// signal names.
pub fn csv_header(spec: &RunSpec, w: &mut impl Write) -> io::Result<()> {
    csv_comment_lines(spec, w)?;
    let header: Vec<&str> = Signal::ALL.iter().map(|s| s.name()).collect();
    writeln!(w, "{}", header.join(","))
}

/// The `#` lines a run's CSV opens with, here and in `hddas simulate --csv`, as the study CSVs
/// do: `# query:` its share query (which opens the page on it after `?`), `# spec:` the full spec
/// that ran, as JSON. (`pandas.read_csv(…, comment="#")` skips them.)
pub fn csv_comment_lines(spec: &RunSpec, w: &mut impl Write) -> io::Result<()> {
    writeln!(w, "# HDD-AS Lab run: time histories at {} Hz", spec.output_rate_hz)?;
    writeln!(w, "# query: {}", crate::payload::share_query::share_query(spec))?;
    writeln!(w, "# spec: {}", serde_json::to_string(spec).expect("a spec serialises"))
}

/// One CSV line per sample of `chunk`, columns in signal order, as
/// `TimeHistories::write_csv` writes them.
pub fn csv_rows(chunk: &SignalChunk, w: &mut impl Write) -> io::Result<()> {
    use std::fmt::Write as _;
    let mut line = String::new();
    for k in 0..chunk.len() {
        line.clear();
        for (j, col) in chunk.columns.iter().enumerate() {
            if j > 0 {
                line.push(',');
            }
            let _ = write!(line, "{}", col[k]);
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use hddas_core::solver::{SimOptions, simulate_with};
    use hddas_core::{RunObserver, RunSpec};

    use super::*;

    struct Rows(Vec<u8>);
    impl RunObserver for Rows {
        fn on_chunk(&mut self, chunk: &SignalChunk, _: f64) -> std::ops::ControlFlow<()> {
            csv_rows(chunk, &mut self.0).unwrap();
            std::ops::ControlFlow::Continue(())
        }
    }

    #[test]
    fn streamed_rows_are_the_histories_csv() {
        let spec = RunSpec { duration_s: 1.0, transient_s: 0.0, ..RunSpec::default() };
        let mut rows = Rows(Vec::new());
        csv_header(&spec, &mut rows.0).unwrap();
        let result =
            simulate_with(&spec, SimOptions { chunk_samples: 77, ..SimOptions::default() }, &mut rows).unwrap();
        let mut whole = Vec::new();
        result.histories.write_csv(&mut whole).unwrap();
        let text = String::from_utf8(rows.0).unwrap();
        let (head, body): (Vec<&str>, Vec<&str>) = text.split_inclusive('\n').partition(|l| l.starts_with('#'));
        assert_eq!(body.concat().into_bytes(), whole);
        assert_eq!(head.len(), 3);
        assert_eq!(head[1].trim_end(), format!("# query: {}", crate::payload::share_query::share_query(&spec)));
        let back: RunSpec = serde_json::from_str(head[2].trim_end().strip_prefix("# spec: ").unwrap()).unwrap();
        assert_eq!(back, spec, "the spec line gives back the spec that ran");
    }

    #[test]
    fn gzip_is_accepted_as_browsers_and_curl_ask_for_it() {
        let ask = |v: &str| {
            let mut h = HeaderMap::new();
            h.insert(header::ACCEPT_ENCODING, HeaderValue::from_str(v).unwrap());
            accepts_gzip(&h)
        };
        assert!(ask("gzip, deflate, br"));
        assert!(ask("br;q=1.0, gzip;q=0.8"));
        assert!(ask("*"));
        assert!(!ask("gzip;q=0"));
        assert!(!ask("identity"));
        assert!(!accepts_gzip(&HeaderMap::new()));
    }
}

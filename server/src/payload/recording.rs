//! Recordings of finished runs for the Rerun viewer (rerun.io): to an `.rrd` file, to bytes in
//! memory (for an HTTP download) or streamed to a running viewer over gRPC.
//!
//! Layout of a recording (entity tree), for one run:
//! - every recorded signal at its [`Signal::entity_path`] (`/vehicle/sprung/accel`,
//!   `/motor/current/a`, `/ump/fy`, `/tire/fx`, …) on the timeline `time` (simulation time);
//! - `/spectra/<signal name>`: the one-sided Hann amplitude spectrum of the signal after the
//!   start-up transient, as a static bar chart whose abscissa is the frequency in Hz (the
//!   viewer's time-series view only plots against a timeline, and a timeline cannot carry
//!   fractional hertz, so a bar chart is the one view that shows a spectrum on a true Hz axis);
//! - `/indices/<index name>` (static scalar, in the unit its name carries) and
//!   `/modes/<mode name>` (static scalar: undamped natural frequency, Hz);
//! - `/run/spec` (the full spec as JSON text), `/run/link` (the share link `/?<query>`) and
//!   `/run/summary` (a Markdown table of indices, modes and outcome).
//!
//! An A/B pair goes into one recording with the same tree under `/a` and `/b`, so that every
//! view overlays the two runs. A blueprint is sent with every recording: the vertical
//! dynamics, the motor and the spectra each get their own column of views.

use std::path::Path;
use std::time::Duration;

use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::{LinearModel, Mode};
use hddas_core::analysis::spectrum::amplitude_spectrum;
use hddas_core::{RunResult, Signal};
use re_sdk::blueprint::{
    BarChartView, Blueprint, ContainerLike, Horizontal, Tabs, TextDocumentView, TimePanel, TimeSeriesView, Vertical,
};
use re_sdk::log::TimeColumn;
use re_sdk::{RecordingStream, RecordingStreamBuilder};
use re_sdk_types::archetypes::{BarChart, Scalars, SeriesLines, TextDocument};
use re_sdk_types::components::Color;

use crate::payload::share_query::share_query;

/// Application id of every recording; the recording id and name identify the run.
pub const APPLICATION_ID: &str = "hddas_lab";

/// Name of the timeline that carries simulation time.
pub const TIMELINE: &str = "time";

/// The viewer's standard local gRPC address (`rerun+http://127.0.0.1:9876/proxy`).
pub const DEFAULT_VIEWER_URL: &str = re_sdk::DEFAULT_CONNECT_URL;

/// How long connecting to a viewer may take before it is reported as unreachable.
pub const VIEWER_CONNECT_TIMEOUT: Duration = Duration::from_secs(3);

/// How long delivering a recording to a connected viewer may take before it is reported as failed.
pub const VIEWER_TIMEOUT: Duration = Duration::from_secs(30);

/// Colours of run A and run B in an A/B recording (sRGB).
const RUN_COLOURS: [[u8; 3]; 2] = [[31, 119, 180], [255, 127, 14]];

/// One run to put into a recording.
#[derive(Debug, Clone, Copy)]
pub struct RunToRecord<'a> {
    pub result: &'a RunResult,
    /// Free text shown in the recording name (e.g. "A" or a preset name).
    pub label: Option<&'a str>,
}

impl<'a> RunToRecord<'a> {
    pub fn new(result: &'a RunResult) -> Self {
        Self { result, label: None }
    }
    pub fn labelled(result: &'a RunResult, label: &'a str) -> Self {
        Self { result, label: Some(label) }
    }
    /// Share-link query of the run (`damping_ns_per_m=3600&seed=7`; empty for the defaults).
    pub fn query(&self) -> String {
        share_query(&self.result.spec)
    }
}

/// Why a recording could not be written or sent.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("a recording needs one run or an A/B pair, got {0} runs")]
    RunCount(usize),
    #[error("Rerun SDK: {0}")]
    Sdk(String),
    #[error("could not write the recording: {0}")]
    Write(String),
    #[error("could not send the recording to the Rerun viewer at {url}: {reason} (is `rerun` running there?)")]
    Viewer { url: String, reason: String },
}

fn sdk(e: impl std::fmt::Display) -> RecordingError {
    RecordingError::Sdk(e.to_string())
}

/// Writes the recording of `runs` (one run, or an A/B pair) to an `.rrd` file at `path`.
pub fn save_rrd(runs: &[RunToRecord<'_>], path: &Path) -> Result<(), RecordingError> {
    let rec = builder(runs, false)?.save(path).map_err(sdk)?;
    log_runs(&rec, runs)?;
    rec.flush_blocking().map_err(sdk)?;
    Ok(())
}

/// The recording of `runs` as the bytes of an `.rrd` file.
pub fn rrd_bytes(runs: &[RunToRecord<'_>]) -> Result<Vec<u8>, RecordingError> {
    let (rec, storage) = builder(runs, false)?.memory().map_err(sdk)?;
    log_runs(&rec, runs)?;
    storage.drain_as_bytes().map_err(sdk)
}

/// Writes the recording of `runs` to `out` without holding it in memory: the SDK encodes it to a
/// scratch file (as [`save_rrd`] does), which is then copied to `out` piece by piece, so a
/// download's memory is its run's histories and the copy's buffer, and a slow reader slows the
/// copy down. The scratch file is removed when done. (The SDK's in-memory stream parts are each a
/// complete `.rrd` with its own footer, which readers do not take concatenated.)
pub fn stream_rrd(runs: &[RunToRecord<'_>], out: &mut dyn std::io::Write) -> Result<(), RecordingError> {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!("hddas-download-{}-{n}.rrd", std::process::id()));
    let scratch = ScratchFile(path);
    let rec = builder(runs, false)?.save(&scratch.0).map_err(sdk)?;
    log_runs(&rec, runs)?;
    rec.flush_blocking().map_err(sdk)?;
    // Swapping the file sink out drops it, which ends the stream and writes the footer.
    rec.disconnect();
    let write_error = |e: std::io::Error| RecordingError::Write(e.to_string());
    let mut file = std::fs::File::open(&scratch.0).map_err(write_error)?;
    std::io::copy(&mut file, out).map_err(write_error)?;
    Ok(())
}

/// A file removed when dropped.
struct ScratchFile(std::path::PathBuf);

impl Drop for ScratchFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Streams the recording of `runs` to a viewer listening at `address` (see
/// [`viewer_url`] for the accepted forms) and waits until it has been delivered.
pub fn send_to_viewer(runs: &[RunToRecord<'_>], address: &str) -> Result<(), RecordingError> {
    send_to_connected(runs, connect_viewer(address)?)
}

/// A connection to a viewer, made and confirmed by [`connect_viewer`].
pub struct ViewerConnection {
    sink: re_sdk::sink::GrpcSink,
    url: String,
}

/// Connects to the viewer at `address` and waits (at most [`VIEWER_CONNECT_TIMEOUT`]) until it
/// answers. This only waits, so the server does it before the run takes a slot.
///
/// The connection is made, and confirmed, before anything is logged: the SDK retries an
/// unreachable address for ever and its send queue is bounded, so logging into a sink that
/// never connects would block instead of failing.
pub fn connect_viewer(address: &str) -> Result<ViewerConnection, RecordingError> {
    use re_sdk::external::re_uri::ProxyUri;
    use re_sdk::sink::{GrpcSink, GrpcSinkConnectionState};

    let url = viewer_url(address);
    let viewer_error = |reason: String| RecordingError::Viewer { url: url.clone(), reason };
    let uri: ProxyUri = url.parse().map_err(|e| viewer_error(format!("not a viewer address: {e}")))?;
    let sink = GrpcSink::new(uri);
    let started = std::time::Instant::now();
    loop {
        match sink.status() {
            GrpcSinkConnectionState::Connected => break,
            GrpcSinkConnectionState::Disconnected(reason) => {
                return Err(viewer_error(format!("disconnected ({reason:?})")));
            }
            GrpcSinkConnectionState::Connecting { .. } if started.elapsed() > VIEWER_CONNECT_TIMEOUT => {
                return Err(viewer_error(format!("no answer within {} s", VIEWER_CONNECT_TIMEOUT.as_secs_f64())));
            }
            GrpcSinkConnectionState::Connecting { .. } => std::thread::sleep(Duration::from_millis(20)),
        }
    }
    Ok(ViewerConnection { sink, url })
}

/// Logs the recording of `runs` into a connected viewer and waits until it has been delivered.
pub fn send_to_connected(runs: &[RunToRecord<'_>], viewer: ViewerConnection) -> Result<(), RecordingError> {
    let ViewerConnection { sink, url } = viewer;
    let viewer_error = |reason: String| RecordingError::Viewer { url: url.clone(), reason };
    // A fresh recording id per send: sending the same run twice must not append its samples
    // a second time to the recording the viewer already holds.
    let rec = builder(runs, true)?.set_sinks((sink,)).map_err(|e| viewer_error(e.to_string()))?;
    log_runs(&rec, runs)?;
    rec.flush_with_timeout(VIEWER_TIMEOUT).map_err(|e| viewer_error(e.to_string()))?;
    Ok(())
}

/// The gRPC URL of a viewer given as `host:port`, `rerun+http://host:port/proxy` or empty
/// (= [`DEFAULT_VIEWER_URL`]).
pub fn viewer_url(address: &str) -> String {
    let address = address.trim();
    if address.is_empty() {
        DEFAULT_VIEWER_URL.to_string()
    } else if address.contains("://") {
        address.to_string()
    } else {
        format!("rerun+http://{address}/proxy")
    }
}

/// Human-readable name of the recording: label, model, speed, damping, e₀ and seed of each run.
pub fn recording_name(runs: &[RunToRecord<'_>]) -> String {
    let describe = |r: &RunToRecord<'_>| {
        let s = &r.result.spec;
        let body = format!(
            "{} {} rpm, c = {} N·s/m, e₀ = {} mm, road {:?}, seed {}",
            s.model.name(),
            s.speed_rpm,
            s.damping_ns_per_m,
            s.eccentricity_mm,
            s.road_class,
            s.seed
        );
        match r.label {
            Some(label) => format!("{label}: {body}"),
            None => body,
        }
    };
    runs.iter().map(describe).collect::<Vec<_>>().join(" vs ")
}

/// File-name stem of the recording, e.g. `hddas_hdd-as_500rpm_c2300_e0.1mm_s1` (and
/// `…_vs_…` for a pair); only `[A-Za-z0-9._-]`.
pub fn recording_slug(runs: &[RunToRecord<'_>]) -> String {
    slug_of_specs(&runs.iter().map(|r| &r.result.spec).collect::<Vec<_>>())
}

/// [`recording_slug`] from the specs alone (known before the runs are).
fn slug_of_specs(specs: &[&hddas_core::RunSpec]) -> String {
    let one = |s: &&hddas_core::RunSpec| {
        format!("{}_{}rpm_c{}_e{}mm_s{}", s.model.name(), s.speed_rpm, s.damping_ns_per_m, s.eccentricity_mm, s.seed)
    };
    let text = format!("hddas_{}", specs.iter().map(one).collect::<Vec<_>>().join("_vs_"));
    text.chars().map(|c| if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') { c } else { '_' }).collect()
}

/// Suggested download file name (`<slug>.rrd`).
pub fn rrd_filename(runs: &[RunToRecord<'_>]) -> String {
    format!("{}.rrd", recording_slug(runs))
}

/// [`rrd_filename`] from the specs alone, for the response headers sent before the runs end.
pub fn rrd_filename_of_specs(specs: &[&hddas_core::RunSpec]) -> String {
    format!("{}.rrd", slug_of_specs(specs))
}

/// Recording id: the slug plus a hash of the share queries, so that the same run always has
/// the same id and two runs that differ in any field never share one.
pub fn recording_id(runs: &[RunToRecord<'_>]) -> String {
    let queries: Vec<String> = runs.iter().map(RunToRecord::query).collect();
    format!("{}_{:016x}", recording_slug(runs), fnv1a64(queries.join("\n").as_bytes()))
}

/// FNV-1a, 64 bit (Fowler, Noll & Vo): a stable hash, unlike `DefaultHasher`, whose output
/// may change between Rust releases.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// Entity-path prefix of run `k` among `n`: none for a single run, `/a`, `/b` for a pair.
fn prefix(k: usize, n: usize) -> &'static str {
    if n == 1 { "" } else { ["/a", "/b"][k] }
}

fn builder(runs: &[RunToRecord<'_>], unique_id: bool) -> Result<RecordingStreamBuilder, RecordingError> {
    if !(1..=2).contains(&runs.len()) {
        return Err(RecordingError::RunCount(runs.len()));
    }
    let mut id = recording_id(runs);
    if unique_id {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        id = format!("{id}_{nanos}");
    }
    Ok(RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(id)
        .recording_name(recording_name(runs))
        .with_blueprint(blueprint(runs.len())))
}

fn log_runs(rec: &RecordingStream, runs: &[RunToRecord<'_>]) -> Result<(), RecordingError> {
    // The builder's name reaches neither file nor viewer in 0.36.3 (no properties chunk is
    // written), so the name and the share links go in as explicit properties.
    rec.send_recording_name(recording_name(runs)).map_err(sdk)?;
    for (k, run) in runs.iter().enumerate() {
        let key = if runs.len() == 1 { "share_link".to_string() } else { format!("share_link_{}", ["a", "b"][k]) };
        rec.send_property(key, &TextDocument::new(format!("/?{}", run.query()))).map_err(sdk)?;
    }
    for (k, run) in runs.iter().enumerate() {
        // One run: the viewer picks a colour per series. A pair: one colour per run.
        let colour = (runs.len() > 1).then(|| RUN_COLOURS[k]);
        log_run(rec, prefix(k, runs.len()), colour, run).map_err(sdk)?;
    }
    Ok(())
}

/// Path of a signal's spectrum, `/spectra/<signal name>`.
pub fn spectrum_path(signal: Signal) -> String {
    format!("/spectra/{}", signal.name())
}

/// Entity-path segment of a mode name: "wheel hop" → `wheel_hop`, "rotor–stator" → `rotor_stator`.
pub fn mode_segment(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_string()
}

fn log_run(
    rec: &RecordingStream,
    prefix: &str,
    colour: Option<[u8; 3]>,
    run: &RunToRecord<'_>,
) -> Result<(), Box<dyn std::error::Error>> {
    let colour = colour.map(|[r, g, b]| Color::from_rgb(r, g, b));
    let result = run.result;
    let h = &result.histories;
    let time = TimeColumn::new_duration_secs(TIMELINE, h.column(Signal::Time).iter().copied());
    for &signal in Signal::ALL.iter().filter(|&&s| s != Signal::Time) {
        let path = format!("{prefix}{}", signal.entity_path());
        let mut style = SeriesLines::new().with_names([series_name(signal, run.label)]);
        if let Some(c) = colour {
            style = style.with_colors([c]);
        }
        rec.log_static(path.as_str(), &style)?;
        // One bulk column per signal: a log call per sample would cost a row header each.
        rec.send_columns(
            path.as_str(),
            [time.clone()],
            Scalars::new(h.column(signal).iter().copied()).columns_of_unit_batches()?,
        )?;
    }

    let transient_s = result.spec.transient_s;
    for &signal in Signal::ALL.iter().filter(|&&s| s != Signal::Time) {
        let spectrum = amplitude_spectrum(h.after(signal, transient_s), h.sample_rate_hz);
        if spectrum.values.len() < 2 {
            continue;
        }
        let bin_hz = (spectrum.frequency_hz[1] - spectrum.frequency_hz[0]) as f32;
        let n = spectrum.values.len();
        let mut chart = BarChart::new(spectrum.values)
            .with_abscissa(spectrum.frequency_hz)
            .with_widths(std::iter::repeat_n(bin_hz, n));
        if let Some(c) = colour {
            chart = chart.with_color(c);
        }
        rec.log_static(format!("{prefix}{}", spectrum_path(signal)), &chart)?;
    }

    let indices = Indices::of_run(result);
    let modes = LinearModel::for_spec(&result.spec).modes();
    for (name, value) in indices.entries() {
        rec.log_static(format!("{prefix}/indices/{name}"), &Scalars::single(value))?;
    }
    for mode in &modes {
        rec.log_static(
            format!("{prefix}/modes/{}", mode_segment(&mode.name)),
            &Scalars::single(mode.natural_frequency_hz),
        )?;
    }

    let query = run.query();
    let link = format!("/?{query}");
    rec.log_static(format!("{prefix}/run/spec"), &TextDocument::new(serde_json::to_string_pretty(&result.spec)?))?;
    rec.log_static(format!("{prefix}/run/link"), &TextDocument::new(link.clone()))?;
    rec.log_static(
        format!("{prefix}/run/summary"),
        &TextDocument::from_markdown(summary_markdown(run, &link, &indices, &modes)),
    )?;
    Ok(())
}

fn series_name(signal: Signal, label: Option<&str>) -> String {
    match label {
        Some(label) => format!("{label}: {} ({})", signal.name(), signal.unit()),
        None => format!("{} ({})", signal.name(), signal.unit()),
    }
}

fn summary_markdown(run: &RunToRecord<'_>, link: &str, indices: &Indices, modes: &[Mode]) -> String {
    use std::fmt::Write as _;
    let r = run.result;
    let mut md = String::new();
    let _ = writeln!(md, "# {}\n", recording_name(std::slice::from_ref(run)));
    let _ = writeln!(md, "Share link: `{link}`\n");
    let _ = writeln!(md, "## Indices (over {} s ..= {} s)\n", r.spec.transient_s, r.spec.duration_s);
    let _ = writeln!(md, "| index | value |\n|---|---|");
    for (name, value) in indices.entries() {
        let _ = writeln!(md, "| {name} | {value} |");
    }
    let _ = writeln!(md, "\n## Modes of the linearised model\n");
    let _ = writeln!(md, "| mode | f_n (Hz) | damped motion | ζ |\n|---|---|---|---|");
    for m in modes {
        let _ = writeln!(
            md,
            "| {} | {:.4} | {} | {:.4} |",
            m.name,
            m.natural_frequency_hz,
            m.damped_motion_text(),
            m.damping_ratio
        );
    }
    let o = &r.outcome;
    let _ = writeln!(md, "\n## Outcome\n");
    let _ =
        writeln!(md, "- mean eccentricity: {} m, largest |e|: {} m", o.eccentricity_mean_m, o.eccentricity_max_abs_m);
    let _ = writeln!(md, "- mean rotor speed: {} rpm", o.rotor_speed_mean_rpm);
    let _ = writeln!(md, "- tyre lift-off: {}", o.tire_lift_off);
    let _ = writeln!(md, "- solver steps: {}, wall time: {:.3} s", o.steps, r.wall_time_s);
    md
}

/// The viewer layout: vertical dynamics, motor and spectra side by side, run text in tabs.
/// With a pair, each view lists the same entity under `/a` and `/b`, so the runs overlay.
fn blueprint(n_runs: usize) -> Blueprint {
    let paths = |suffixes: &[&str]| -> Vec<String> {
        (0..n_runs).flat_map(|k| suffixes.iter().map(move |s| format!("{}{s}", prefix(k, n_runs)))).collect()
    };
    let series = |name: &str, suffixes: &[&str]| -> ContainerLike {
        TimeSeriesView::new(name).with_contents(paths(suffixes)).into()
    };
    let vertical = Vertical::new([
        series("Body acceleration (m/s²)", &["/vehicle/sprung/accel"]),
        series("Suspension deflection (m)", &["/vehicle/suspension/deflection"]),
        series("Tyre dynamic load (N)", &["/tire/dynamic_load"]),
        series(
            "Road and displacements (m)",
            &[
                "/road/height",
                "/vehicle/sprung/displacement",
                "/vehicle/stator/displacement",
                "/vehicle/rotor/displacement",
            ],
        ),
    ])
    .with_name("Vertical dynamics");
    let motor = Vertical::new([
        series("Eccentricity (m)", &["/motor/eccentricity"]),
        series("UMP (N)", &["/ump/**"]),
        series("Phase currents (A)", &["/motor/current/**"]),
        series("Torques (N·m)", &["/motor/torque/**"]),
        series("Tyre longitudinal force (N)", &["/tire/fx"]),
        series("Rotor speed (rpm)", &["/motor/speed"]),
        series("Vehicle speed (m/s)", &["/vehicle/speed"]),
    ])
    .with_name("Motor and UMP");
    let spectrum = |signal: Signal| -> ContainerLike {
        BarChartView::new(format!("Spectrum: {} ({})", signal.name(), signal.unit()))
            .with_contents(paths(&[spectrum_path(signal).as_str()]))
            .into()
    };
    // The same signals whose spectra the dashboard shows.
    let spectra = Tabs::new(crate::payload::spectra::SPECTRUM_SIGNALS.map(spectrum)).with_name("Spectra");
    let texts = Tabs::new((0..n_runs).map(|k| -> ContainerLike {
        let p = prefix(k, n_runs);
        let title = if n_runs == 1 { "Run".to_string() } else { format!("Run {}", &p[1..].to_uppercase()) };
        // One document per view: the viewer shows a single text document in a view.
        TextDocumentView::new(title).with_contents([format!("{p}/run/summary")]).into()
    }))
    .with_name("Run");
    let right = Vertical::new([spectra.into(), texts.into()]).with_row_shares([2.0, 1.0]);
    Blueprint::new(Horizontal::new([vertical.into(), motor.into(), right.into()]))
        .with_time_panel(TimePanel::new().with_timeline(TIMELINE))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viewer_url_forms() {
        assert_eq!(viewer_url(""), "rerun+http://127.0.0.1:9876/proxy");
        assert_eq!(viewer_url("10.0.0.2:9000"), "rerun+http://10.0.0.2:9000/proxy");
        assert_eq!(viewer_url("rerun+http://h:1/proxy"), "rerun+http://h:1/proxy");
    }

    #[test]
    fn mode_names_become_path_segments() {
        assert_eq!(mode_segment("wheel hop"), "wheel_hop");
        assert_eq!(mode_segment("rotor–stator"), "rotor_stator");
        assert_eq!(mode_segment("body"), "body");
    }

    #[test]
    fn fnv_matches_published_vectors() {
        // Test vectors of the FNV reference (Fowler, Noll & Vo, draft-eastlake-fnv).
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}

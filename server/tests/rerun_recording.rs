//! Recordings of short runs: written to a file and to memory, in the RRD container format.
#![cfg(feature = "rerun")]

use hddas_core::{RunResult, RunSpec, simulate};
use hddas_server::payload::recording::{self, RecordingError, RunToRecord};

/// The four bytes that open every RRD stream of the Rerun 0.36 encoding.
const RRD_MAGIC: &[u8; 4] = b"RRF2";

fn short_run(damping_ns_per_m: f64) -> RunResult {
    let spec = RunSpec { duration_s: 1.0, transient_s: 0.5, damping_ns_per_m, ..RunSpec::default() };
    simulate(&spec, &mut ()).expect("a short default run succeeds")
}

#[test]
fn saved_file_is_an_rrd_stream() {
    let run = short_run(2300.0);
    let dir = std::env::temp_dir().join(format!("hddas-rrd-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("short.rrd");
    recording::save_rrd(&[RunToRecord::new(&run)], &path).expect("recording is written");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    // 1001 samples × 20 signals of f64 are 160 kB before compression; anything far smaller
    // would mean the histories were not written.
    assert!(bytes.len() > 20_000, "only {} bytes", bytes.len());
    assert_eq!(&bytes[..4], RRD_MAGIC);
}

#[test]
fn in_memory_pair_holds_both_runs() {
    let a = short_run(2300.0);
    let b = short_run(3600.0);
    let single = recording::rrd_bytes(&[RunToRecord::new(&a)]).unwrap();
    let pair = recording::rrd_bytes(&[RunToRecord::labelled(&a, "A"), RunToRecord::labelled(&b, "B")]).unwrap();
    assert_eq!(&single[..4], RRD_MAGIC);
    assert_eq!(&pair[..4], RRD_MAGIC);
    // The pair carries two full copies of the tree: its size is between 1.5× and 2.5× a single run.
    let ratio = pair.len() as f64 / single.len() as f64;
    assert!((1.5..2.5).contains(&ratio), "pair/single size ratio {ratio}");
}

#[test]
fn names_identify_the_run() {
    let a = short_run(2300.0);
    let b = short_run(3600.0);
    let ra = [RunToRecord::new(&a)];
    let rb = [RunToRecord::new(&b)];
    assert!(recording::recording_name(&rb).contains("c = 3600 N·s/m"), "{}", recording::recording_name(&rb));
    assert_ne!(recording::recording_id(&ra), recording::recording_id(&rb));
    assert_eq!(recording::recording_id(&ra), recording::recording_id(&[RunToRecord::new(&a)]));
    let file = recording::rrd_filename(&rb);
    assert!(file.ends_with(".rrd") && file.contains("c3600"), "{file}");
    assert!(file.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-')), "{file}");
}

#[test]
fn three_runs_are_refused() {
    let a = short_run(2300.0);
    let runs = [RunToRecord::new(&a); 3];
    assert!(matches!(recording::rrd_bytes(&runs), Err(RecordingError::RunCount(3))));
    assert!(matches!(recording::rrd_bytes(&[]), Err(RecordingError::RunCount(0))));
}

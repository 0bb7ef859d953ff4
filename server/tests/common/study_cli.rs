//! What the tests of the study subcommands share: running the real `hddas` binary, a scratch
//! directory per test, reading a file it wrote, counting a figure's data series
//! (`use crate::common::study_cli;`).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// A small sweep grid where some cells' rotors touch the stator (rough road C, e₀ = 0.5 mm): the
/// high-speed cells stop, the low-speed ones finish.
pub const CONTACT_GRID: [&str; 10] = [
    "--speeds-rpm",
    "100,200,1000",
    "--dampings-ns-per-m",
    "1200,3600",
    "--duration-s",
    "3",
    "--eccentricity-mm",
    "0.5",
    "--road-class",
    "C",
];

/// Runs `hddas ARGS…`: (exit code, stdout, stderr).
pub fn hddas(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hddas")).args(args).output().expect("run hddas");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// A fresh empty directory for one test's files (`group` names the test file).
pub fn scratch(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hddas-{group}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `dir/file` as a string argument.
pub fn path(dir: &Path, file: &str) -> String {
    dir.join(file).to_string_lossy().into_owned()
}

pub fn read(p: &str) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

/// The data series of a study figure: its 2 px polylines (axes, guides and legend keys are 1 px).
pub fn series_count(svg: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).expect("the SVG is well-formed XML");
    doc.descendants().filter(|n| n.has_tag_name("polyline") && n.attribute("stroke-width") == Some("2")).count()
}

/// The bars of a study figure (`compare`'s grouped bars).
pub fn bar_count(svg: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).expect("the SVG is well-formed XML");
    doc.descendants().filter(|n| n.has_tag_name("rect") && n.attribute("class") == Some("bar")).count()
}

/// Runs shard K of N of `args` into `files[K − 1]` (`--shard K/N --shard-out FILE`, N = the number
/// of files), asserting each succeeds; returns each shard file's JSON.
pub fn write_shards(args: &[&str], files: &[String]) -> Vec<serde_json::Value> {
    files
        .iter()
        .enumerate()
        .map(|(k, file)| {
            let spec = format!("{}/{}", k + 1, files.len());
            let mut shard_args = args.to_vec();
            shard_args.extend(["--shard", &spec, "--shard-out", file]);
            let (code, _, err) = hddas(&shard_args);
            assert_eq!(code, 0, "shard {spec}: {err}");
            serde_json::from_str(&read(file)).unwrap()
        })
        .collect()
}

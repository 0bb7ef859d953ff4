//! `--shard K/N` and `hddas merge` on `compare`, `transmissibility` and `bench` from the real
//! `hddas` binary: the shards of a run over several seeds merge to the CSV, JSON and SVG of the
//! unsharded run byte for byte, and merge refuses a missing or doubled shard, naming the files.

use crate::common::study_cli;
use study_cli::{hddas, path, read, scratch, write_shards};

/// Short runs (a 2 s index window), so the debug build stays quick.
const SHORT: [&str; 4] = ["--set", "duration_s=3", "--set", "transient_s=1"];

/// Runs `args` whole (CSV, JSON, SVG into `dir`), then as `n` shards merged in reverse order,
/// and asserts the merged files are the whole run's, byte for byte; returns the shard files.
fn round_trip(dir: &std::path::Path, args: &[&str], n: usize, cells: usize) -> Vec<String> {
    let (csv, json, svg) = (path(dir, "w.csv"), path(dir, "w.json"), path(dir, "w.svg"));
    let mut whole = args.to_vec();
    whole.extend(["--csv", &csv, "--json-out", &json, "--svg", &svg]);
    let (code, _, err) = hddas(&whole);
    assert_eq!(code, 0, "{err}");
    let shards: Vec<String> = (1..=n).map(|k| path(dir, &format!("s{k}.json"))).collect();
    let written = write_shards(args, &shards);
    assert_eq!(written[0]["study"], args[0]);
    assert_eq!(written[0]["total_cells"], cells);
    let held: usize = written.iter().map(|s| s["cells"].as_array().unwrap().len()).sum();
    assert_eq!(held, cells, "every cell in exactly one shard");
    let (csv_m, json_m, svg_m) = (path(dir, "m.csv"), path(dir, "m.json"), path(dir, "m.svg"));
    let mut merge = vec!["merge"];
    merge.extend(shards.iter().rev().map(String::as_str));
    merge.extend(["--csv", &csv_m, "--json-out", &json_m, "--svg", &svg_m]);
    let (code, _, err) = hddas(&merge);
    assert_eq!(code, 0, "{err}");
    assert_eq!(read(&csv_m), read(&csv), "{}: CSV", args[0]);
    assert_eq!(read(&json_m), read(&json), "{}: JSON", args[0]);
    assert_eq!(read(&svg_m), read(&svg), "{}: SVG", args[0]);
    shards
}

#[test]
fn compare_shards_over_models_and_seeds_merge_to_the_unsharded_files() {
    let dir = scratch("study-shards", "compare");
    let mut args = vec!["compare"];
    args.extend(SHORT);
    args.extend(["--seeds", "1,2"]);
    let shards = round_trip(&dir, &args, 4, 3 * 2);
    let first: serde_json::Value = serde_json::from_str(&read(&shards[0])).unwrap();
    // Models outer, seeds inner: shard 1 of 4 holds cells 0 and 4 (HDD-AS seed 1, 2-DOF seed 1).
    let cells = first["cells"].as_array().unwrap();
    assert_eq!((cells[0]["cell"].as_u64(), cells[1]["cell"].as_u64()), (Some(0), Some(4)));
    assert_eq!(cells[1]["result"]["model"], "traditional-2dof");
    assert_eq!(cells[1]["result"]["seed"], 1);
}

#[test]
fn compare_with_one_seed_shards_its_three_models() {
    let dir = scratch("study-shards", "compare-one");
    let mut args = vec!["compare"];
    args.extend(SHORT);
    round_trip(&dir, &args, 2, 3);
}

#[test]
fn transmissibility_shards_over_seeds_merge_to_the_unsharded_files() {
    let dir = scratch("study-shards", "transmissibility");
    let mut args = vec!["transmissibility", "--segment-s", "1", "--input", "ump"];
    args.extend(SHORT);
    args.extend(["--seeds", "1,2,3"]);
    round_trip(&dir, &args, 2, 3);
}

#[test]
fn bench_shards_over_seeds_merge_to_the_unsharded_files() {
    let dir = scratch("study-shards", "bench");
    let mut args = vec!["bench", "--segment-s", "1"];
    args.extend(SHORT);
    args.extend(["--seeds", "4,5,6"]);
    round_trip(&dir, &args, 3, 3);
}

#[test]
fn merge_refuses_a_missing_or_doubled_shard_naming_the_files() {
    let dir = scratch("study-shards", "refused");
    let mut args = vec!["compare"];
    args.extend(SHORT);
    let shards: Vec<String> = (1..=3).map(|k| path(&dir, &format!("c{k}.json"))).collect();
    write_shards(&args, &shards);
    let (code, _, err) = hddas(&["merge", &shards[0], &shards[2]]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing shard(s) 2/3 of the 3"), "{err}");
    assert!(err.contains(&format!("{} (1/3)", shards[0])) && err.contains(&format!("{} (3/3)", shards[2])), "{err}");
    let copy = path(&dir, "copy-of-c2.json");
    std::fs::copy(&shards[1], &copy).unwrap();
    let (code, _, err) = hddas(&["merge", &shards[0], &shards[1], &copy, &shards[2]]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("shard 2/3 given twice") && err.contains(&shards[1]) && err.contains(&copy), "{err}");
}

#[test]
fn bench_and_transmissibility_refuse_a_shard_of_one_seed() {
    for study in ["bench", "transmissibility"] {
        let mut args = vec![study];
        args.extend(SHORT);
        args.extend(["--segment-s", "1", "--shard", "1/2"]);
        let (code, _, err) = hddas(&args);
        assert_eq!(code, 2, "{study}: {err}");
        assert!(err.contains("--shard needs --seeds with at least two seeds"), "{study}: {err}");
    }
}

#[test]
fn bench_refuses_one_current_csv_for_several_seeds() {
    let dir = scratch("study-shards", "current-csv");
    let csv = dir.join("current.csv");
    let mut args = vec!["bench"];
    args.extend(SHORT);
    let csv_arg = csv.to_string_lossy().to_string();
    args.extend(["--segment-s", "1", "--seeds", "1,2", "--current-csv", csv_arg.as_str()]);
    let (code, _, err) = hddas(&args);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--current-csv writes one run's phase current"), "{err}");
    assert!(!csv.exists(), "nothing is written when the command is refused");
}

//! The server's integration tests, one module per file beside this one, built as one test
//! binary: each binary of its own linked the whole server (and, with `--features rerun`, the
//! Rerun SDK) again, 24 times. `load.rs` stays a binary of its own: it holds the release
//! server to latency bounds, which tests running beside it in this process would disturb.
//! A new test file is added to the list below (`integration_list_is_complete` checks).

mod common;

#[path = "cli.rs"]
mod cli;
#[path = "cli_docs.rs"]
mod cli_docs;
#[path = "cli_figures.rs"]
mod cli_figures;
#[path = "cli_pipe.rs"]
mod cli_pipe;
#[path = "cli_studies.rs"]
mod cli_studies;
#[path = "cli_study_outputs.rs"]
mod cli_study_outputs;
#[path = "cli_study_seeds.rs"]
mod cli_study_seeds;
#[path = "cli_study_shards.rs"]
mod cli_study_shards;
#[path = "client_shares.rs"]
mod client_shares;
#[path = "connections.rs"]
mod connections;
#[path = "contact_map.rs"]
mod contact_map;
#[path = "downloads.rs"]
mod downloads;
#[path = "frf_api.rs"]
mod frf_api;
#[path = "fuzz.rs"]
mod fuzz;
#[path = "http_api.rs"]
mod http_api;
#[path = "limits.rs"]
mod limits;
#[path = "protocol_docs.rs"]
mod protocol_docs;
#[path = "rerun_recording.rs"]
mod rerun_recording;
#[path = "same_origin.rs"]
mod same_origin;
#[path = "shutdown.rs"]
mod shutdown;
#[path = "studies_api.rs"]
mod studies_api;
#[path = "study_bounds.rs"]
mod study_bounds;
#[path = "ws_backpressure.rs"]
mod ws_backpressure;
#[path = "ws_protocol.rs"]
mod ws_protocol;
#[path = "ws_transmissibility.rs"]
mod ws_transmissibility;

/// Every `tests/*.rs` file is a module of this binary (or `load.rs`): a file left out of the
/// list would silently never run.
#[test]
fn integration_list_is_complete() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let listed = include_str!("integration.rs");
    for entry in std::fs::read_dir(&dir).expect("tests/ is readable") {
        let name = entry.expect("a directory entry").file_name().into_string().expect("a UTF-8 name");
        let Some(stem) = name.strip_suffix(".rs") else { continue };
        if stem == "integration" || stem == "load" {
            continue;
        }
        assert!(
            listed.contains(&format!("#[path = \"{name}\"]\nmod {stem};")),
            "tests/{name} is not a module of tests/integration.rs, so its tests never run: add it to the list"
        );
    }
}

//! The HTTP endpoints and static files over a real loopback socket.

use crate::common;

use common::*;
use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::LinearModel;
use hddas_core::{Preset, RunSpec, Signal, simulate};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn schema_endpoint_serves_the_run_spec_schema() {
    let addr = start_server().await;
    let res = http_get(addr, "/api/schema", &[]).await;
    assert_eq!(res.status, 200);
    assert_eq!(res.header("content-type"), Some("application/json"));
    let schema = res.json();
    assert_eq!(&schema, hddas_core::run_spec::field_table::json_schema());
    assert_eq!(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
    assert_eq!(schema["properties"]["damping_ns_per_m"]["x-unit"], "N·s/m");
    assert_eq!(schema["properties"]["damping_ns_per_m"]["maximum"], 10_000.0);
    assert_eq!(schema["x-version"], hddas_core::run_spec::SPEC_VERSION);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn presets_endpoint_lists_every_preset_with_a_query_that_reproduces_it() {
    let addr = start_server().await;
    let list = http_get(addr, "/api/presets", &[]).await.json();
    let list = list.as_array().unwrap();
    assert_eq!(list.len(), Preset::ALL.len());
    for (entry, preset) in list.iter().zip(Preset::ALL) {
        assert_eq!(entry["name"], preset.name());
        let query = entry["query"].as_str().unwrap();
        let pairs: Vec<(&str, &str)> = query.split('&').filter_map(|p| p.split_once('=')).collect();
        assert!(query.starts_with(&format!("v={}", hddas_core::run_spec::SPEC_VERSION)), "{query}");
        assert_eq!(RunSpec::from_link_pairs(pairs).unwrap(), preset.spec(), "{}: {query}", preset.name());
        // Same text parsed the same way (serde_json's float parsing is not the point here).
        let expected: serde_json::Value =
            serde_json::from_str(&serde_json::to_string(&preset.spec()).unwrap()).unwrap();
        assert_eq!(entry["spec"], expected, "{}", preset.name());
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_query_values_are_400_naming_the_field() {
    let addr = start_server().await;
    for (query, field) in [
        ("damping_ns_per_m=abc", "damping_ns_per_m"),
        ("damping_ns_per_m=99999", "damping_ns_per_m"),
        ("vehicle.sprung_mass_kg=-3", "vehicle.sprung_mass_kg"),
        ("no_such_field=1", "no_such_field"),
        ("seed=1.5", "seed"),
    ] {
        for route in ["/api/run", "/api/run.csv"] {
            let res = http_get(addr, &format!("{route}?{query}"), &[]).await;
            assert_eq!(res.status, 400, "{route}?{query}");
            let body = res.json();
            assert_eq!(body["error"]["field"], field, "{route}?{query}: {body}");
            assert!(!body["error"]["message"].as_str().unwrap().is_empty());
            assert!(body["error"]["allowed"].is_string());
        }
    }
    let res = http_get(addr, "/api/run?damping_ns_per_m=abc", &[]).await;
    assert_eq!(res.json()["error"]["value"], "abc");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn run_endpoint_reports_indices_identical_to_a_direct_run() {
    let addr = start_server().await;
    let query = "duration_s=1.5&transient_s=0.5&seed=5&speed_rpm=700";
    let res = http_get(addr, &format!("/api/run?{query}"), &[]).await;
    assert_eq!(res.status, 200, "{}", res.text());
    let raw = res.text();
    let report = res.json();
    let pairs: Vec<(&str, &str)> = query.split('&').filter_map(|p| p.split_once('=')).collect();
    // A query without `v` is a version-1 link (no start-up ramp).
    let spec = RunSpec::from_link_pairs(pairs).unwrap();
    assert_eq!(spec.startup_ramp_s, 0.0);
    let direct = simulate(&spec, &mut ()).unwrap();
    assert_eq!(report["spec"], serde_json::to_value(&spec).unwrap());
    for (name, value) in Indices::of_run(&direct).entries() {
        assert_eq!(raw_number(&raw, name).to_bits(), value.to_bits(), "{name}");
    }
    assert_eq!(report["modes"].as_array().unwrap().len(), LinearModel::for_spec(&direct.spec).modes().len());
    assert_eq!(
        report["stiffnesses"]["net_bearing_n_per_m"].as_f64(),
        Some(LinearModel::for_spec(&direct.spec).net_bearing_stiffness_n_per_m),
        "the report carries the linearised model's net bearing stiffness k_b − k_ump"
    );
    assert_eq!(report["outcome"]["steps"], direct.outcome.steps);
    let echoed: Vec<(&str, &str)> =
        report["query"].as_str().unwrap().split('&').filter_map(|p| p.split_once('=')).collect();
    assert_eq!(RunSpec::from_link_pairs(echoed).unwrap(), spec);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn csv_endpoint_has_the_signal_header_and_one_row_per_sample() {
    let addr = start_server().await;
    let res = http_get(addr, "/api/run.csv?duration_s=1&transient_s=0.25&output_rate_hz=500", &[]).await;
    assert_eq!(res.status, 200);
    assert_eq!(res.header("content-type"), Some("text/csv; charset=utf-8"));
    let text = res.text();
    // The run's spec and share query first, as comment lines.
    let head: Vec<&str> = text.lines().take_while(|l| l.starts_with('#')).collect();
    assert_eq!(head.len(), 3, "{head:?}");
    assert!(head[1].starts_with("# query: v=") && head[1].contains("duration_s=1&"), "{}", head[1]);
    let spec: serde_json::Value = serde_json::from_str(head[2].strip_prefix("# spec: ").unwrap()).unwrap();
    assert_eq!((spec["duration_s"].as_f64(), spec["output_rate_hz"].as_f64()), (Some(1.0), Some(500.0)));
    let mut lines = text.lines().skip(head.len());
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let names: Vec<&str> = Signal::ALL.iter().map(|s| s.name()).collect();
    assert_eq!(header, names);
    let rows: Vec<&str> = lines.collect();
    // 1 s at 500 Hz: samples at t = 0, 2 ms, …, 998 ms.
    assert_eq!(rows.len(), 500);
    let times: Vec<f64> = rows.iter().map(|r| r.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(times[0], 0.0);
    assert!((times[1] - 0.002).abs() < 1e-12 && (times[499] - 0.998).abs() < 1e-9, "{} {}", times[1], times[499]);
    assert!(rows.iter().all(|r| r.split(',').count() == names.len()));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn static_files_have_types_cache_headers_and_gzip() {
    let addr = start_server().await;
    let index = http_get(addr, "/", &[]).await;
    assert_eq!(index.status, 200);
    assert!(index.header("content-type").unwrap().starts_with("text/html"));
    assert_eq!(index.header("cache-control"), Some("no-cache"));
    assert!(index.text().contains("HDD-AS Lab"));

    // A share link is the page itself; the page reads the query.
    let shared = http_get(addr, "/?damping_ns_per_m=3600&speed_rpm=700", &[]).await;
    assert_eq!((shared.status, shared.text()), (200, index.text()));

    let js = http_get(addr, "/app.js", &[]).await;
    assert_eq!(js.status, 200);
    assert!(js.header("content-type").unwrap().contains("javascript"), "{:?}", js.header("content-type"));
    assert_eq!(js.header("cache-control"), Some("public, max-age=300"));
    assert!(js.header("content-encoding").is_none());

    let gz = http_get(addr, "/app.js", &[("Accept-Encoding", "gzip")]).await;
    assert_eq!(gz.header("content-encoding"), Some("gzip"));
    assert_eq!(&gz.body[..2], &[0x1f, 0x8b], "gzip magic");
    assert!(gz.body.len() < js.body.len() / 4, "a repetitive script compresses well");

    let missing = http_get(addr, "/nope.js", &[]).await;
    assert_eq!(missing.status, 404);
    assert_eq!(http_get(addr, "/api/schema", &[]).await.header("cache-control"), Some("no-store"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_built_in_page_and_vendored_uplot_are_served_with_etags() {
    let addr = start_server_embedded().await;
    let index = http_get(addr, "/", &[]).await;
    assert_eq!(index.status, 200);
    assert!(index.header("content-type").unwrap().starts_with("text/html"));
    assert_eq!(index.header("cache-control"), Some("no-cache"));
    assert!(index.text().contains("js/main.js"), "the real page");
    let main = http_get(addr, "/js/main.js", &[]).await;
    assert_eq!(main.status, 200);
    assert!(main.header("content-type").unwrap().contains("javascript"));
    let uplot = http_get(addr, "/vendor/uPlot.esm.js", &[]).await;
    assert_eq!(uplot.status, 200);
    assert!(uplot.text().contains("uPlot"));
    let etag = uplot.header("etag").unwrap().to_string();
    let again = http_get(addr, "/vendor/uPlot.esm.js", &[("If-None-Match", &etag)]).await;
    assert_eq!(again.status, 304);
    assert!(again.body.is_empty());
    // Tests and notes are source, not page.
    for path in ["/tests/run-spec.test.mjs", "/README.md", "/../Cargo.toml", "/js/nope.js"] {
        assert_eq!(http_get(addr, path, &[]).await.status, 404, "{path}");
    }
}

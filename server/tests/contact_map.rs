//! `GET /api/contact-map` over a real loopback socket.

use crate::common;

use common::*;
use hddas_core::RunSpec;
use hddas_core::analysis::contact_map::{CONTACT_MAP_SPEEDS_RPM, contact_map};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_contact_map_of_a_run_is_served_and_cached_by_its_settings_without_speed_and_class() {
    let addr = start_server_with_slots(2).await;
    let res = http_get(addr, "/api/contact-map?v=2&damping_ns_per_m=3000", &[]).await;
    assert_eq!(res.status, 200, "{}", res.text());
    assert_eq!(res.header("content-type"), Some("application/json"));
    let map = res.json();
    assert_eq!(map["cached"], false);
    assert_eq!(map["runs"], CONTACT_MAP_SPEEDS_RPM.len() * 8);
    assert_eq!(map["speeds_rpm"].as_array().unwrap().len(), CONTACT_MAP_SPEEDS_RPM.len());
    assert_eq!(map["road_classes"], serde_json::json!(["A", "B", "C", "D", "E", "F", "G", "H"]));
    assert_eq!(map["held_fixed"]["spec"]["damping_ns_per_m"], 3000.0);
    assert_eq!(map["held_fixed"]["varied"], serde_json::json!(["speed_rpm", "road_class"]));
    eprintln!("contact map over HTTP: {} runs in {} s", map["runs"], map["wall_time_s"]);
    // The same cells as the core's sweep, over the version-2 defaults the query names.
    let spec = RunSpec { damping_ns_per_m: 3000.0, ..hddas_core::run_spec::versions::defaults_of(2).unwrap() };
    let want = serde_json::to_value(contact_map(&spec).unwrap()).unwrap();
    assert_eq!(map["cells"], want["cells"]);
    let touching = map["cells"].as_array().unwrap().iter().filter(|c| c["contact_time_s"].is_number()).count();
    assert!(touching > 0 && touching < 56, "{touching} touching cells");
    // Another speed and road class: the same map, from the cache.
    let again =
        http_get(addr, "/api/contact-map?v=2&damping_ns_per_m=3000&speed_rpm=800&road_class=G", &[]).await.json();
    assert_eq!(again["cached"], true);
    assert_eq!(again["cells"], map["cells"]);
    // Another damping: a new sweep.
    let other = http_get(addr, "/api/contact-map?v=2&damping_ns_per_m=6000", &[]).await.json();
    assert_eq!(other["cached"], false);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_contact_map_query_is_400_naming_the_field() {
    let addr = start_server().await;
    for (query, field) in [
        ("damping_ns_per_m=abc", "damping_ns_per_m"),
        ("v=2&road_enveloping=sponge", "road_enveloping"),
        ("v=2&startup_ramp_s=50", "startup_ramp_s"),
        ("v=2&no_such_field=1", "no_such_field"),
    ] {
        let res = http_get(addr, &format!("/api/contact-map?{query}"), &[]).await;
        assert_eq!(res.status, 400, "{query}");
        let body = res.json();
        assert_eq!(body["error"]["field"], field, "{query}: {body}");
        assert!(body["error"]["allowed"].is_string(), "{query}: {body}");
    }
}

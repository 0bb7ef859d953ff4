//! The websocket protocol over a real loopback socket.

use crate::common;

use common::*;
use futures_util::SinkExt;
use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::LinearModel;
use hddas_core::{RunSpec, Signal, simulate};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

/// A short run: 1.5 s simulated, indices over the last second.
fn short_spec(seed: u64) -> Value {
    json!({ "duration_s": 1.5, "transient_s": 0.5, "seed": seed, "damping_ns_per_m": 3000 })
}

/// Long enough that it is certainly still computing when the test acts on it.
fn long_spec() -> Value {
    json!({ "duration_s": 60 })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn run_streams_contiguous_chunks_and_bit_identical_indices() {
    let addr = start_server().await;
    let (mut ws, hello) = connect(addr).await;
    assert_eq!(hello["protocol"], 3);
    assert_eq!(hello["signals"].as_array().unwrap().len(), Signal::ALL.len());

    send_json(&mut ws, &json!({ "type": "run", "id": 1, "spec": short_spec(3) })).await;
    let (run, others) = collect_run(&mut ws, 1).await;
    assert!(others.is_empty(), "frames of no run: {others:?}");

    let spec = RunSpec::from_json_value(short_spec(3)).unwrap();
    let direct = simulate(&spec, &mut ()).unwrap();

    let accepted = run.accepted.expect("accepted");
    assert_eq!(accepted["spec"], serde_json::to_value(&spec).unwrap());
    let query = accepted["query"].as_str().unwrap();
    let pairs: Vec<(&str, &str)> = query.split('&').filter_map(|p| p.split_once('=')).collect();
    let mut names: Vec<&str> = pairs.iter().map(|(k, _)| *k).collect();
    names.sort_unstable();
    assert_eq!(names, ["damping_ns_per_m", "duration_s", "seed", "transient_s", "v"], "{query}");
    assert_eq!(pairs[0], ("v", hddas_core::run_spec::SPEC_VERSION.to_string().as_str()), "the version comes first");
    assert_eq!(RunSpec::from_link_pairs(pairs).unwrap(), spec, "the share query reproduces the spec");
    let total = accepted["total_samples"].as_u64().unwrap() as usize;
    assert_eq!(total, direct.histories.len());
    assert_eq!(accepted["sample_rate_hz"].as_f64().unwrap(), direct.histories.sample_rate_hz);
    // The linearised model's springs: the bearing softened by the UMP's negative stiffness.
    let k = &accepted["stiffnesses"];
    let num = |name: &str| k[name].as_f64().unwrap_or_else(|| panic!("stiffnesses.{name} missing: {k}"));
    let linear = LinearModel::for_spec(&spec);
    assert_eq!(num("net_bearing_n_per_m"), linear.net_bearing_stiffness_n_per_m);
    assert_eq!(num("net_bearing_n_per_m"), num("bearing_n_per_m") - num("ump_n_per_m"));
    assert_eq!(num("bearing_n_per_m"), spec.vehicle.bearing_stiffness_n_per_m);
    assert_eq!(num("air_spring_n_per_m"), linear.air_spring_stiffness_n_per_m);
    assert_eq!(num("tire_n_per_m"), spec.vehicle.tire_stiffness_n_per_m);
    assert!(num("ump_n_per_m") > 1e5 && num("ump_n_per_m") < num("bearing_n_per_m"), "{k}");
    let rotor_stator = |m: &[hddas_core::analysis::linear_model::Mode]| {
        m.iter().find(|m| m.name == "rotor–stator").map(|m| m.natural_frequency_hz).unwrap()
    };
    let sent_modes = LinearModel::for_spec(&spec).modes();
    assert!(num("rotor_stator_without_ump_hz") > rotor_stator(&sent_modes), "the UMP lowers the mode: {k}");
    assert_eq!(num("rotor_stator_without_ump_hz"), rotor_stator(&LinearModel::new(&spec, 0.0).modes()));

    // Chunks are contiguous, cover the run exactly, and carry the direct run's samples bit for bit.
    let mut next = 0u32;
    for c in &run.chunks {
        assert_eq!(c.first_sample, next, "chunks out of order or with a gap");
        assert_eq!(c.columns.len(), Signal::ALL.len());
        next += c.n_samples;
    }
    assert_eq!(next as usize, total);
    assert!(run.chunks.len() > 1, "a 1.5 s run streams in several chunks");
    for s in Signal::ALL {
        let streamed: Vec<u64> =
            run.chunks.iter().flat_map(|c| c.columns[s.index()].iter().map(|v| v.to_bits())).collect();
        let direct_bits: Vec<u64> = direct.histories.column(*s).iter().map(|v| v.to_bits()).collect();
        assert_eq!(streamed, direct_bits, "streamed {} differs from the direct run", s.name());
    }

    // Progress is throttled and monotone.
    assert!(run.progress.len() <= 20, "{} progress messages", run.progress.len());
    let fractions: Vec<f64> = run.progress.iter().map(|p| p["fraction"].as_f64().unwrap()).collect();
    assert!(fractions.windows(2).all(|w| w[0] < w[1]), "{fractions:?}");
    assert!(fractions.iter().all(|&f| f > 0.0 && f < 1.0));

    let last = run.last.unwrap();
    assert_eq!(last["type"], "result", "{last}");
    for (name, value) in Indices::of_run(&direct).entries() {
        let sent = raw_number(&run.last_raw, name);
        assert_eq!(sent.to_bits(), value.to_bits(), "{name}: sent {sent:e}, direct {value:e}");
    }
    assert_eq!(last["modes"].as_array().unwrap().len(), LinearModel::for_spec(&direct.spec).modes().len());
    let spectra = &last["spectra"];
    let bins = spectra["frequency_hz"].as_array().unwrap().len();
    assert!(bins > 10 && bins <= hddas_server::payload::spectra::MAX_SPECTRUM_BINS, "{bins} bins");
    for s in hddas_server::payload::spectra::SPECTRUM_SIGNALS {
        assert_eq!(spectra["signals"][s.name()].as_array().map(Vec::len), Some(bins), "{}", s.name());
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_20_khz_run_streams_frames_of_at_most_64_kib_contiguous_and_bit_identical() {
    let addr = start_server().await;
    let (mut ws, _) = connect(addr).await;
    let spec_json = json!({ "duration_s": 1, "transient_s": 0.5, "output_rate_hz": 20000 });
    send_json(&mut ws, &json!({ "type": "run", "id": 1, "spec": spec_json })).await;
    let (run, _) = collect_run(&mut ws, 1).await;
    assert_eq!(run.last.as_ref().unwrap()["type"], "result");
    let direct = simulate(&RunSpec::from_json_value(spec_json).unwrap(), &mut ()).unwrap();
    let per_frame = (hddas_server::ws::chunk_frame::MAX_FRAME_BYTES - 20) / (8 * Signal::ALL.len());
    let mut next = 0u32;
    for c in &run.chunks {
        assert_eq!(c.first_sample, next, "frames out of order or with a gap");
        assert!(c.n_samples as usize <= per_frame, "a frame of {} samples", c.n_samples);
        next += c.n_samples;
    }
    assert_eq!(next as usize, direct.histories.len());
    assert!(run.chunks.len() >= 20000 / per_frame, "{} frames", run.chunks.len());
    for s in Signal::ALL {
        let streamed: Vec<u64> =
            run.chunks.iter().flat_map(|c| c.columns[s.index()].iter().map(|v| v.to_bits())).collect();
        let direct_bits: Vec<u64> = direct.histories.column(*s).iter().map(|v| v.to_bits()).collect();
        assert_eq!(streamed, direct_bits, "streamed {} differs from the direct run", s.name());
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn second_run_cancels_the_first() {
    // One run slot: run 2 can only compute once run 1 has really stopped and freed it.
    let addr = start_server_with_slots(1).await;
    let (mut ws, _) = connect(addr).await;
    send_json(&mut ws, &json!({ "type": "run", "id": 1, "spec": long_spec() })).await;
    let accepted = next_text(&mut ws).await;
    assert_eq!((accepted["type"].as_str(), accepted["id"].as_u64()), (Some("accepted"), Some(1)));

    send_json(&mut ws, &json!({ "type": "run", "id": 2, "spec": short_spec(4) })).await;
    let mut seen: Vec<(u64, String)> = Vec::new();
    loop {
        let (id, kind) = match next_frame(&mut ws).await {
            Frame::Chunk(c) => (c.id as u64, "chunk".to_string()),
            Frame::Text(v, _) => (v["id"].as_u64().unwrap(), v["type"].as_str().unwrap().to_string()),
        };
        let done = id == 2 && !matches!(kind.as_str(), "chunk" | "progress" | "accepted" | "queued");
        seen.push((id, kind));
        if done {
            break;
        }
    }
    let cancelled_at = seen.iter().position(|(id, k)| *id == 1 && k == "cancelled").expect("run 1 was not cancelled");
    assert!(seen[cancelled_at + 1..].iter().all(|(id, _)| *id == 2), "run 1 kept sending after its cancel: {seen:?}");
    assert!(!seen.iter().any(|(id, k)| *id == 1 && k == "result"));
    assert_eq!(seen.last().unwrap(), &(2, "result".to_string()), "{seen:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_message_stops_the_run_and_frees_its_slot() {
    let addr = start_server_with_slots(1).await;
    let (mut ws, _) = connect(addr).await;
    send_json(&mut ws, &json!({ "type": "run", "id": 7, "spec": long_spec() })).await;
    let accepted = next_text(&mut ws).await;
    assert_eq!(accepted["type"], "accepted");
    send_json(&mut ws, &json!({ "type": "cancel", "id": 7 })).await;
    let (run, _) = collect_run_after_accepted(&mut ws, 7, accepted).await;
    assert_eq!(run.last.unwrap()["type"], "cancelled");
    // A cancel for a run that is not in flight is ignored.
    send_json(&mut ws, &json!({ "type": "cancel", "id": 99 })).await;
    send_json(&mut ws, &json!({ "type": "run", "id": 8, "spec": short_spec(1) })).await;
    let (run, others) = collect_run(&mut ws, 8).await;
    assert_eq!(run.last.unwrap()["type"], "result");
    assert!(others.is_empty(), "{others:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn invalid_specs_get_errors_naming_the_field() {
    let addr = start_server().await;
    let (mut ws, _) = connect(addr).await;
    let cases = [
        (json!({ "damping_ns_per_m": 99999 }), "damping_ns_per_m"),
        (json!({ "speed_rpm": "fast" }), "speed_rpm"),
        (json!({ "vehicle": { "sprung_mass_kg": -1.0 } }), "vehicle.sprung_mass_kg"),
    ];
    for (k, (spec, field)) in cases.into_iter().enumerate() {
        let id = 10 + k as u32;
        send_json(&mut ws, &json!({ "type": "run", "id": id, "spec": spec })).await;
        let err = next_text(&mut ws).await;
        assert_eq!(err["type"], "error", "{err}");
        assert_eq!(err["id"], id);
        assert_eq!(err["kind"], "spec");
        assert_eq!(err["field"], field, "{err}");
        assert!(!err["message"].as_str().unwrap().is_empty());
        assert!(!err["allowed"].as_str().unwrap().is_empty());
    }
    let err = {
        send_json(&mut ws, &json!({ "type": "run", "id": 20, "spec": { "damping_ns_per_m": 99999 } })).await;
        next_text(&mut ws).await
    };
    assert_eq!(err["value"], "99999");
    assert_eq!(err["allowed"], "200 to 10000 N·s/m");

    send_json(&mut ws, &json!({ "type": "run", "id": 21, "spec": short_spec(2) })).await;
    let (run, _) = collect_run(&mut ws, 21).await;
    assert_eq!(run.last.unwrap()["type"], "result");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_messages_get_protocol_errors_and_the_server_keeps_serving() {
    let addr = start_server().await;
    let (mut ws, _) = connect(addr).await;

    send_text(&mut ws, "{not json").await;
    let err = next_text(&mut ws).await;
    assert_eq!((err["type"].as_str(), err["kind"].as_str()), (Some("error"), Some("protocol")), "{err}");
    assert!(err["id"].is_null());

    send_text(&mut ws, r#"{"type":"explode","id":4}"#).await;
    let err = next_text(&mut ws).await;
    assert_eq!((err["kind"].as_str(), err["id"].as_u64()), (Some("protocol"), Some(4)), "{err}");

    send_text(&mut ws, r#"{"type":"run","id":"five"}"#).await;
    assert_eq!(next_text(&mut ws).await["kind"], "protocol");

    ws.send(Message::binary(vec![1u8, 2, 3])).await.unwrap();
    assert_eq!(next_text(&mut ws).await["kind"], "protocol");

    let oversized = format!(r#"{{"type":"run","id":5,"spec":{{"note":"{}"}}}}"#, "x".repeat(70 * 1024));
    send_text(&mut ws, &oversized).await;
    let err = next_text(&mut ws).await;
    assert_eq!(err["kind"], "protocol");
    assert!(err["message"].as_str().unwrap().contains("exceeds"), "{err}");

    // Same socket still works …
    send_json(&mut ws, &json!({ "type": "run", "id": 6, "spec": short_spec(6) })).await;
    let (run, _) = collect_run(&mut ws, 6).await;
    assert_eq!(run.last.as_ref().unwrap()["type"], "result");
    // … and so does a new one.
    let (mut fresh, _) = connect(addr).await;
    send_json(&mut fresh, &json!({ "type": "run", "id": 1, "spec": short_spec(6) })).await;
    let (run2, _) = collect_run(&mut fresh, 1).await;
    assert_eq!(without_id_and_wall_time(run2.last.unwrap()), without_id_and_wall_time(run.last.unwrap()));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_message_over_1_mib_closes_the_socket_with_1009_and_a_reason() {
    use tokio_tungstenite::tungstenite::protocol::frame::coding::CloseCode;
    let addr = start_server().await;
    let (mut ws, _) = connect(addr).await;
    let huge = format!(r#"{{"type":"run","id":5,"spec":{{"note":"{}"}}}}"#, "x".repeat(1 << 20));
    let _ = ws.send(Message::text(huge)).await;
    let close = loop {
        match tokio::time::timeout(FRAME_WAIT, futures_util::StreamExt::next(&mut ws)).await.expect("no close frame") {
            Some(Ok(Message::Close(frame))) => break frame,
            Some(Ok(_)) => continue,
            other => panic!("expected a close frame, got {other:?}"),
        }
    };
    let frame = close.expect("a close frame with a code");
    assert_eq!(frame.code, CloseCode::Size, "{frame:?}");
    assert_eq!(frame.reason.as_str(), hddas_server::ws::session::TOO_BIG_REASON);
}

/// A result with the two fields that legitimately differ between identical runs removed.
fn without_id_and_wall_time(mut v: Value) -> Value {
    let map = v.as_object_mut().unwrap();
    map.remove("id");
    map.remove("wall_time_s");
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn closing_a_socket_mid_run_cancels_it_without_disturbing_others() {
    let addr = start_server_with_slots(1).await;
    let (mut a, _) = connect(addr).await;
    send_json(&mut a, &json!({ "type": "run", "id": 1, "spec": long_spec() })).await;
    assert_eq!(next_text(&mut a).await["type"], "accepted");
    assert!(matches!(next_frame(&mut a).await, Frame::Chunk(_)));
    drop(a);

    let (mut b, _) = connect(addr).await;
    send_json(&mut b, &json!({ "type": "run", "id": 1, "spec": short_spec(9) })).await;
    let (run, _) = collect_run(&mut b, 1).await;
    assert_eq!(run.last.unwrap()["type"], "result");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_spec_from_the_page_arrives_bit_exact() {
    // An air-spring rate whose shortest decimal form has 17 digits (the bench preset's
    // re-solved value before it was rounded) needs correctly rounded parsing to come back as
    // the same f64.
    let mut spec = hddas_core::Preset::Rig.spec();
    spec.vehicle.air_spring_area_rate_m = 0.022032470760926175;
    let addr = start_server().await;
    let (mut ws, _) = connect(addr).await;
    let text = format!(r#"{{"type":"run","id":3,"spec":{}}}"#, serde_json::to_string(&spec).unwrap());
    send_text(&mut ws, &text).await;
    let accepted = next_text(&mut ws).await;
    assert_eq!(accepted["type"], "accepted", "{accepted}");
    let query = accepted["query"].as_str().unwrap();
    let pairs: Vec<(&str, &str)> = query.split('&').filter_map(|p| p.split_once('=')).collect();
    assert_eq!(RunSpec::from_link_pairs(pairs).unwrap(), spec, "{query}");
    // Stop the run; on a fast machine it may already be over, so either end is fine here
    // (cancellation itself has its own tests).
    send_json(&mut ws, &json!({ "type": "cancel", "id": 3 })).await;
    let (run, _) = collect_run_after_accepted(&mut ws, 3, accepted.clone()).await;
    let end = run.last.unwrap();
    assert!(end["type"] == "cancelled" || end["type"] == "result", "{end}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn many_sessions_queue_for_the_run_slots_and_all_finish() {
    // Six sessions of one client (127.0.0.1): its share raised to all of them and both slots.
    let limits = hddas_server::limits::ServerLimits {
        max_client_runs: 10,
        max_client_slots: Some(2),
        ..hddas_server::limits::ServerLimits::default()
    };
    let addr = start_server_with_state(|addr| hddas_server::AppState::new(addr, 2).with_limits(limits)).await;
    let mut sockets = Vec::new();
    for k in 0..6u32 {
        let (mut ws, _) = connect(addr).await;
        send_json(&mut ws, &json!({ "type": "run", "id": k, "spec": short_spec(k as u64) })).await;
        sockets.push(ws);
    }
    // A rude client in the middle of it all: garbage, then gone without a close frame.
    let (mut rude, _) = connect(addr).await;
    send_text(&mut rude, "\u{0}\u{1}garbage").await;
    drop(rude);
    for (k, ws) in sockets.iter_mut().enumerate() {
        let (run, _) = collect_run(ws, k as u32).await;
        assert_eq!(run.last.unwrap()["type"], "result", "session {k}");
        // Places only count down: the queue moves in arrival order.
        let places: Vec<u64> = run.queued.iter().map(|q| q["position"].as_u64().unwrap()).collect();
        assert!(places.windows(2).all(|w| w[1] < w[0]) && places.iter().all(|&p| p >= 1), "{places:?}");
        let total = run.accepted.unwrap()["total_samples"].as_u64().unwrap();
        assert_eq!(run.chunks.iter().map(|c| c.n_samples as u64).sum::<u64>(), total);
    }
}

/// The socket reads a spec as HTTP and the CLI do: dotted names and nested groups in one
/// object, and `v` naming the run-spec version whose defaults the missing fields take. The run
/// is the one the same share query runs over HTTP, bit for bit.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_takes_dotted_names_nested_groups_and_a_version() {
    let addr = start_server().await;
    let (mut ws, _) = connect(addr).await;
    let spec = json!({
        "duration_s": 1.5,
        "transient_s": 0.5,
        "vehicle.sprung_mass_kg": 300,
        "motor": { "turns_per_coil": 9 },
        "damping_ns_per_m": 3000,
    });
    send_json(&mut ws, &json!({ "type": "run", "id": 1, "v": 2, "spec": spec })).await;
    let (run, _) = collect_run(&mut ws, 1).await;
    let query =
        "v=2&duration_s=1.5&transient_s=0.5&vehicle.sprung_mass_kg=300&motor.turns_per_coil=9&damping_ns_per_m=3000";
    let pairs: Vec<(&str, &str)> = query.split('&').filter_map(|p| p.split_once('=')).collect();
    let expected = RunSpec::from_link_pairs(pairs).unwrap();
    // Version 2's defaults: its 0.2 ms fixed step, not today's 1 ms slip-limited one.
    assert_eq!((expected.time_step_s, expected.time_step_rule), (2.0e-4, hddas_core::run_spec::TimeStepRule::Fixed));
    assert_eq!((expected.vehicle.sprung_mass_kg, expected.motor.turns_per_coil), (300.0, 9));
    let accepted = run.accepted.expect("accepted");
    assert_eq!(accepted["spec"], serde_json::to_value(&expected).unwrap());
    let last = run.last.unwrap();
    assert_eq!(last["type"], "result", "{last}");

    let http = http_get(addr, &format!("/api/run?{query}"), &[]).await;
    assert_eq!(http.status, 200, "{}", http.text());
    let http_raw = http.text();
    for (name, value) in Indices::of_run(&simulate(&expected, &mut ()).unwrap()).entries() {
        let (socket, over_http) = (raw_number(&run.last_raw, name), raw_number(&http_raw, name));
        assert_eq!(socket.to_bits(), value.to_bits(), "{name}: socket {socket:e}, direct {value:e}");
        assert_eq!(over_http.to_bits(), value.to_bits(), "{name}: HTTP {over_http:e}, direct {value:e}");
    }

    // `v` as a share link writes it (text) is the same version; an unknown one is refused as
    // over HTTP.
    send_json(&mut ws, &json!({ "type": "run", "id": 2, "v": "2", "spec": spec })).await;
    let accepted = next_text(&mut ws).await;
    assert_eq!(accepted["spec"], serde_json::to_value(&expected).unwrap(), "{accepted}");
    send_json(&mut ws, &json!({ "type": "cancel", "id": 2 })).await;
    let _ = collect_run_after_accepted(&mut ws, 2, accepted).await;
}

/// The socket's spec errors are HTTP's, word for word: the same field, value, allowed range,
/// message and (for a rule between fields) rule.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn spec_errors_carry_the_value_and_the_range_in_the_words_of_http() {
    let addr = start_server().await;
    let (mut ws, _) = connect(addr).await;
    let version = hddas_core::run_spec::SPEC_VERSION;
    let cases = [
        (json!({ "damping_ns_per_m": "abc" }), "damping_ns_per_m=abc"),
        (json!({ "vehicle.sprung_mass_kg": 5 }), "vehicle.sprung_mass_kg=5"),
        (json!({ "vehicle": { "sprung_mass_kg": 5 } }), "vehicle.sprung_mass_kg=5"),
        (json!({ "model": "hdd" }), "model=hdd"),
        (json!({ "seed": 1.5 }), "seed=1.5"),
        (json!({ "duration_s": 1 }), "duration_s=1"),
        (json!({ "motor": { "coil_pitch_slots": 60 } }), "motor.coil_pitch_slots=60"),
        (json!({ "motor.air_gap_m": 0.0002 }), "motor.air_gap_m=0.0002"),
        (json!({ "dampin": 3 }), "dampin=3"),
    ];
    for (k, (spec, query)) in cases.iter().enumerate() {
        let id = 30 + k as u32;
        send_json(&mut ws, &json!({ "type": "run", "id": id, "spec": spec })).await;
        let mut socket = next_text(&mut ws).await;
        assert_eq!((socket["type"].as_str(), socket["id"].as_u64()), (Some("error"), Some(u64::from(id))), "{socket}");
        let map = socket.as_object_mut().unwrap();
        map.remove("type");
        map.remove("id");
        let http = http_get(addr, &format!("/api/run?v={version}&{query}"), &[]).await;
        assert_eq!(http.status, 400, "{query}");
        assert_eq!(socket, http.json()["error"], "{spec} on the socket vs ?{query}");
        assert!(!socket["value"].as_str().unwrap().is_empty(), "{socket}");
    }
    // The two the issue named: the value as given and the range in words.
    send_json(&mut ws, &json!({ "type": "run", "id": 50, "spec": { "damping_ns_per_m": "abc" } })).await;
    let err = next_text(&mut ws).await;
    assert_eq!((err["field"].as_str(), err["value"].as_str()), (Some("damping_ns_per_m"), Some("abc")), "{err}");
    assert_eq!(err["allowed"], "a number in 200 to 10000 N·s/m");
    assert_eq!(err["message"], "`abc` is not a number");
    send_json(&mut ws, &json!({ "type": "run", "id": 51, "spec": { "duration_s": 1 } })).await;
    let err = next_text(&mut ws).await;
    assert_eq!((err["field"].as_str(), err["value"].as_str()), (Some("duration_s"), Some("1")), "{err}");
    assert_eq!(err["allowed"], "at least transient_s + 0.5 s = 2.5 s");
    assert_eq!(err["rule"], "transient-ends-before-the-run");
    let rule = hddas_core::run_spec::field_rules::rule("transient-ends-before-the-run").unwrap();
    assert!(err["message"].as_str().unwrap().contains(rule.text), "{err}");
    assert!(err["message"].as_str().unwrap().contains("transient_s left at its default"), "{err}");
    // An unknown `v` is refused with the share link's words.
    send_json(&mut ws, &json!({ "type": "run", "id": 52, "v": 99 })).await;
    let mut err = next_text(&mut ws).await;
    assert_eq!((err["kind"].as_str(), err["field"].as_str()), (Some("spec"), Some("v")), "{err}");
    let map = err.as_object_mut().unwrap();
    map.remove("type");
    map.remove("id");
    assert_eq!(err, http_get(addr, "/api/run?v=99", &[]).await.json()["error"]);
    // A field given both ways is refused, naming it.
    send_json(
        &mut ws,
        &json!({ "type": "run", "id": 53, "spec": { "vehicle.sprung_mass_kg": 300, "vehicle": { "sprung_mass_kg": 310 } } }),
    )
    .await;
    let err = next_text(&mut ws).await;
    assert_eq!((err["field"].as_str(), err["value"].as_str()), (Some("vehicle.sprung_mass_kg"), Some("300, 310")));
}

//! Fuzzers, driven by proptest, for the three parsers that read what a client sends: the JSON
//! spec parser (`RunSpec::from_json_str`), the share-link parser (`RunSpec::from_link_pairs`,
//! with the server's `vs=` reading) and the websocket message decoder (`ClientMessage::parse`).
//!
//! Each fuzzer first replays its checked-in corpus (`tests/fuzz-corpus/<target>/`: seeds and
//! every input that once failed), then runs a fixed number of cases from a fixed seed: random
//! text, byte-level mutations of the corpus, and structured inputs built from the spec's own
//! field names. The properties: no panic; an accepted input reads back to itself; a refused one
//! is a typed error that names what is wrong. `HDDAS_PROPTEST_SEED=<u64>` explores other cases;
//! a failing case is printed, to be added to the corpus.

use std::path::PathBuf;

use hddas_core::RunSpec;
use hddas_core::run_spec::field_table::fields;
use hddas_server::http::recording_api::specs_from_pairs;
use hddas_server::ws::messages::ClientMessage;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use serde_json::Value;

const CASES: u32 = 1500;

fn runner() -> TestRunner {
    let seed: u64 = std::env::var("HDDAS_PROPTEST_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(20_260_102);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config { cases: CASES, failure_persistence: None, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
}

/// The corpus of a target, as text.
fn corpus(target: &str) -> Vec<String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-corpus").join(target);
    let mut entries: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    let texts: Vec<String> =
        entries.iter().map(|p| String::from_utf8_lossy(&std::fs::read(p).unwrap()).into_owned()).collect();
    assert!(!texts.is_empty(), "empty corpus in {}", dir.display());
    texts
}

/// Characters that matter to the grammars, more often than a random code point would give.
const PUNCTUATION: &[char] = &[
    '{', '}', '[', ']', '"', ':', ',', '.', '-', '+', 'e', 'E', '0', '1', '9', '&', '=', '%', '\\', ' ', 'n', '\u{0}',
    'é',
];

/// A corpus entry with a few character-level mutations (insert, delete, duplicate, replace).
fn mutated(corpus: Vec<String>) -> impl Strategy<Value = String> {
    let edit = (0u8..4, any::<prop::sample::Index>(), any::<prop::sample::Index>(), prop::sample::select(PUNCTUATION));
    (prop::sample::select(corpus), prop::collection::vec(edit, 1..6)).prop_map(|(seed, edits)| {
        let mut chars: Vec<char> = seed.chars().collect();
        for (op, at, len, c) in edits {
            let at = if chars.is_empty() { 0 } else { at.index(chars.len() + 1) };
            match op {
                0 => chars.insert(at, c),
                1 if at < chars.len() => {
                    let end = (at + len.index(8) + 1).min(chars.len());
                    chars.drain(at..end);
                }
                2 if at < chars.len() => {
                    let end = (at + len.index(16) + 1).min(chars.len());
                    let piece: Vec<char> = chars[at..end].to_vec();
                    chars.splice(at..at, piece);
                }
                _ if at < chars.len() => chars[at] = c,
                _ => chars.push(c),
            }
        }
        chars.into_iter().collect()
    })
}

/// Any JSON value, a few levels deep.
fn json_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        any::<f64>().prop_map(|v| serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)),
        "[a-z0-9 .-]{0,12}".prop_map(Value::from),
    ];
    leaf.prop_recursive(3, 24, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::from),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..4)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

/// A spec object with a few of the spec's own fields (nested as the JSON form nests them) set
/// to arbitrary JSON, over the defaults or alone.
fn structured_spec() -> impl Strategy<Value = Value> {
    let names: Vec<String> = fields().iter().map(|f| f.name.clone()).collect();
    (prop::collection::vec((prop::sample::select(names), json_value()), 0..5), any::<bool>()).prop_map(
        |(sets, over_defaults)| {
            let mut root = if over_defaults {
                serde_json::to_value(RunSpec::default()).unwrap()
            } else {
                Value::Object(Default::default())
            };
            for (name, value) in sets {
                let mut slot = &mut root;
                for key in name.split('.') {
                    if !slot.is_object() {
                        *slot = Value::Object(Default::default());
                    }
                    slot = slot.as_object_mut().unwrap().entry(key.to_string()).or_insert(Value::Null);
                }
                *slot = value;
            }
            root
        },
    )
}

fn check_spec_text(text: &str) -> Result<(), TestCaseError> {
    match RunSpec::from_json_str(text) {
        Ok(spec) => {
            prop_assert!(spec.validate().is_ok());
            let again = RunSpec::from_json_str(&serde_json::to_string(&spec).unwrap());
            prop_assert_eq!(again.as_ref(), Ok(&spec), "the spec does not read back to itself");
        }
        Err(e) => prop_assert!(!e.field.is_empty() && !e.message.is_empty(), "{e:?}"),
    }
    Ok(())
}

#[test]
fn fuzz_spec_parser() {
    for text in corpus("spec") {
        check_spec_text(&text).unwrap_or_else(|e| panic!("corpus entry {text:?}: {e}"));
    }
    let inputs = prop_oneof![
        any::<String>(),
        mutated(corpus("spec")),
        structured_spec().prop_map(|v| v.to_string()),
        mutated(vec![serde_json::to_string(&RunSpec::default()).unwrap()]),
    ];
    runner().run(&inputs, |text| check_spec_text(&text)).unwrap();
}

fn check_link_text(query: &str) -> Result<(), TestCaseError> {
    let pairs: Vec<(String, String)> = form_urlencoded::parse(query.as_bytes()).into_owned().collect();
    match RunSpec::from_link_pairs(pairs.iter().map(|(k, v)| (k.as_str(), v.as_str()))) {
        Ok(spec) => {
            let link = spec.to_link_pairs();
            let again = RunSpec::from_link_pairs(link.iter().map(|(k, v)| (k.as_str(), v.as_str())));
            prop_assert_eq!(again.as_ref(), Ok(&spec), "the share link does not read back to its spec");
        }
        Err(e) => prop_assert!(!e.field.is_empty() && !e.message.is_empty(), "{e:?}"),
    }
    // The server's reading of an A/B pair (`vs=`) must not panic either.
    let _ = specs_from_pairs(&pairs);
    Ok(())
}

/// A query of `name=value` pairs: names of the spec's fields (and `v`, `vs`, junk), values that
/// are numbers, numbers' near misses and junk.
fn structured_link() -> impl Strategy<Value = String> {
    let mut names: Vec<String> = fields().iter().map(|f| f.name.clone()).collect();
    names.extend(["v", "vs", "", "motor", "vehicle.", "pinned"].map(String::from));
    let value = prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        any::<u64>().prop_map(|v| v.to_string()),
        any::<i32>().prop_map(|v| v.to_string()),
        prop::sample::select(vec![
            "NaN",
            "inf",
            "-0",
            "1e400",
            "0x10",
            " 5 ",
            "true",
            "hdd-as",
            "B",
            "%ZZ",
            "v%3D1%26seed%3D2"
        ])
        .prop_map(String::from),
        "[ -~]{0,10}",
    ];
    prop::collection::vec((prop::sample::select(names), value), 0..6).prop_map(|pairs| {
        pairs.iter().map(|(k, v)| format!("{k}={}", v.replace('&', "%26"))).collect::<Vec<_>>().join("&")
    })
}

#[test]
fn fuzz_share_link_parser() {
    for text in corpus("link") {
        check_link_text(&text).unwrap_or_else(|e| panic!("corpus entry {text:?}: {e}"));
    }
    let inputs = prop_oneof![any::<String>(), mutated(corpus("link")), structured_link()];
    runner().run(&inputs, |text| check_link_text(&text)).unwrap();
}

fn check_message_text(text: &str) -> Result<(), TestCaseError> {
    let readable_id = serde_json::from_str::<Value>(text)
        .ok()
        .and_then(|v| v.get("id").and_then(Value::as_u64))
        .and_then(|id| u32::try_from(id).ok());
    match ClientMessage::parse(text) {
        Ok(message) => {
            prop_assert_eq!(Some(message.id()), readable_id);
            if let ClientMessage::Run { spec: Some(spec), .. } = message {
                // What the session does next with the spec must not panic either.
                let _ = RunSpec::from_json_value(spec);
            }
        }
        Err(e) => {
            prop_assert!(!e.message.is_empty());
            if text.len() <= hddas_server::ws::MAX_CLIENT_MESSAGE_BYTES {
                prop_assert_eq!(e.id, readable_id, "the error does not carry the message's id");
            }
        }
    }
    Ok(())
}

/// A message object: a `type` (real or not), an `id` of any JSON, maybe a spec.
fn structured_message() -> impl Strategy<Value = String> {
    let kind = prop_oneof![Just(Value::from("run")), Just(Value::from("cancel")), json_value()];
    let id = prop_oneof![any::<u32>().prop_map(Value::from), json_value()];
    (kind, id, prop::option::of(prop_oneof![structured_spec(), json_value()])).prop_map(|(kind, id, spec)| {
        let mut m = serde_json::Map::new();
        m.insert("type".into(), kind);
        m.insert("id".into(), id);
        if let Some(spec) = spec {
            m.insert("spec".into(), spec);
        }
        Value::Object(m).to_string()
    })
}

#[test]
fn fuzz_websocket_message_decoder() {
    for text in corpus("message") {
        check_message_text(&text).unwrap_or_else(|e| panic!("corpus entry {text:?}: {e}"));
    }
    let inputs = prop_oneof![any::<String>(), mutated(corpus("message")), structured_message()];
    runner().run(&inputs, |text| check_message_text(&text)).unwrap();
}

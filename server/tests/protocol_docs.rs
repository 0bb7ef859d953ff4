//! `docs/protocol.md`'s examples, checked against a real server over a real socket.
//!
//! Every example the document marks with `<!-- example: REQUEST -->` just before a ```json
//! block is sent as it stands, and the block is compared with the real answer:
//!
//! - `<!-- example: GET /path?query -->` (optionally `→ STATUS`, 200 if not given): an HTTP
//!   request; the block is the JSON body.
//! - `<!-- example: ws hello -->`: the `hello` message a new socket receives.
//! - `<!-- example: ws {…message…} -->`: a client message sent on a fresh socket; the block is
//!   the first message of that exchange with the block's `type` (and the message's `id`).
//!
//! The block matches the answer by the rules the document states ("Examples" under
//! Conventions): `"…"` stands for any value; an object with a `"…"` member may have members it
//! does not show, one without has exactly the members shown; an array whose last item is `"…"`
//! starts with the items shown, one without has exactly them; a string ending in `…` is a
//! prefix; a number is the real one rounded to the digits shown.

use crate::common;

use std::net::SocketAddr;

use common::*;
use serde_json::Value;

const ELLIPSIS: &str = "…";

/// One marked example: the request line and the expected JSON.
#[derive(Debug)]
struct Example {
    line: usize,
    request: String,
    expected: Value,
}

fn examples() -> Vec<Example> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/protocol.md");
    let text = std::fs::read_to_string(path).expect("docs/protocol.md");
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(request) = line.trim().strip_prefix("<!-- example:").and_then(|r| r.strip_suffix("-->")) else {
            continue;
        };
        let open = i + 1;
        assert_eq!(lines.get(open).map(|l| l.trim()), Some("```json"), "line {}: a ```json block must follow", i + 1);
        let close = (open + 1..lines.len()).find(|&k| lines[k].trim() == "```").expect("the block ends");
        let body = lines[open + 1..close].join("\n");
        let expected = serde_json::from_str(&body)
            .unwrap_or_else(|e| panic!("docs/protocol.md line {}: the example is not JSON: {e}", open + 2));
        out.push(Example { line: i + 1, request: request.trim().to_string(), expected });
    }
    out
}

/// Whether `real` matches the documented `doc`, or where it does not.
fn matches(doc: &Value, real: &Value, at: &str) -> Result<(), String> {
    let differ = || Err(format!("{at}: the docs say {doc}, the server sent {real}"));
    match (doc, real) {
        (Value::String(d), _) if d == ELLIPSIS => Ok(()),
        (Value::String(d), Value::String(r)) => match d.strip_suffix(ELLIPSIS) {
            Some(prefix) if r.starts_with(prefix) => Ok(()),
            None if d == r => Ok(()),
            _ => differ(),
        },
        (Value::Object(d), Value::Object(r)) => {
            for (k, v) in d.iter().filter(|(k, _)| *k != ELLIPSIS) {
                let real = r.get(k).ok_or_else(|| format!("{at}.{k}: documented, not sent (sent: {real})"))?;
                matches(v, real, &format!("{at}.{k}"))?;
            }
            if !d.contains_key(ELLIPSIS)
                && let Some(extra) = r.keys().find(|k| !d.contains_key(*k))
            {
                return Err(format!("{at}.{extra}: sent, not documented (and the example has no \"…\" member)"));
            }
            Ok(())
        }
        (Value::Array(d), Value::Array(r)) => {
            let open = d.last().is_some_and(|l| l == ELLIPSIS);
            let shown = if open { &d[..d.len() - 1] } else { &d[..] };
            if r.len() < shown.len() || (!open && r.len() != shown.len()) {
                return Err(format!(
                    "{at}: the docs show {} items{}, the server sent {}",
                    shown.len(),
                    if open { " and more" } else { "" },
                    r.len()
                ));
            }
            shown.iter().zip(r).enumerate().try_for_each(|(k, (d, r))| matches(d, r, &format!("{at}[{k}]")))
        }
        (Value::Number(d), Value::Number(r)) => {
            let (d, r) = (d.as_f64().unwrap(), r.as_f64().unwrap());
            if (d - r).abs() <= half_last_digit(d) { Ok(()) } else { differ() }
        }
        _ if doc == real => Ok(()),
        _ => differ(),
    }
}

/// Half a unit of the last digit of `x` as its shortest decimal form writes it: a documented
/// 1.1165 stands for anything that rounds to it. A whole number (`50000`, `1.0`) stands for
/// itself: its trailing zeros are digits too, which the parsed value no longer shows.
fn half_last_digit(x: f64) -> f64 {
    if x.fract() == 0.0 {
        return 0.0;
    }
    let text = format!("{x:e}");
    let (mantissa, exponent) = text.split_once('e').unwrap();
    let exponent: i32 = exponent.parse().unwrap();
    let decimals = mantissa.split_once('.').map_or(0, |(_, f)| f.len()) as i32;
    0.5 * 10f64.powi(exponent - decimals)
}

/// The answer to one example's request.
async fn answer(addr: SocketAddr, example: &Example) -> Value {
    let request = example.request.as_str();
    if let Some(rest) = request.strip_prefix("GET ") {
        let (path, status) = match rest.split_once('→') {
            Some((path, status)) => (path.trim(), status.trim().parse::<u16>().expect("a status after →")),
            None => (rest.trim(), 200),
        };
        let res = http_get(addr, path, &[]).await;
        assert_eq!(res.status, status, "line {}: GET {path}: {}", example.line, res.text());
        return res.json();
    }
    let message =
        request.strip_prefix("ws ").unwrap_or_else(|| panic!("line {}: unknown request {request}", example.line));
    let (mut ws, hello) = connect(addr).await;
    if message == "hello" {
        return hello;
    }
    let sent: Value = serde_json::from_str(message).unwrap_or_else(|e| panic!("line {}: {e}", example.line));
    send_text(&mut ws, message).await;
    let want = example.expected["type"].as_str().expect("a websocket example has a type");
    loop {
        if let Frame::Text(v, _) = next_frame(&mut ws).await
            && v["type"] == want
            && v["id"] == sent["id"]
        {
            return v;
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_example_in_the_protocol_docs_is_what_the_server_sends() {
    let all = examples();
    let requests: Vec<&str> = all.iter().map(|e| e.request.as_str()).collect();
    // The ones the document must show: a bare run report (version 1's run), the errors of
    // both transports, and a socket run by dotted names with its version.
    for needed in ["GET /api/run", "ws hello"] {
        assert!(requests.contains(&needed), "no example of {needed}: {requests:?}");
    }
    assert!(
        requests.iter().any(|r| r.starts_with("ws ") && r.contains("\"v\"") && r.contains("vehicle.")),
        "{requests:?}"
    );
    assert!(all.iter().filter(|e| e.expected["kind"] == "spec" || e.expected["error"]["kind"] == "spec").count() >= 3);
    let addr = start_server().await;
    let mut failures = Vec::new();
    for example in &all {
        let real = answer(addr, example).await;
        if let Err(why) = matches(&example.expected, &real, "") {
            failures.push(format!("docs/protocol.md line {} ({}): {why}", example.line, example.request));
        }
    }
    assert!(failures.is_empty(), "{} of {} examples differ:\n{}", failures.len(), all.len(), failures.join("\n"));
}

#[test]
fn the_matching_rules_are_strict_where_the_docs_show_everything() {
    let doc = |s: &str| serde_json::from_str::<Value>(s).unwrap();
    let ok = |d: &str, r: &str| matches(&doc(d), &doc(r), "").is_ok();
    assert!(ok(r#"{"a": 1.1165}"#, r#"{"a": 1.11648}"#));
    assert!(!ok(r#"{"a": 1.1165}"#, r#"{"a": 1.1166}"#));
    assert!(!ok(r#"{"a": 0.003615251051675148}"#, r#"{"a": 0.003615251051675147}"#));
    assert!(!ok(r#"{"a": 1}"#, r#"{"a": 1, "b": 2}"#), "an undocumented member");
    assert!(ok(r#"{"a": 1, "…": "…"}"#, r#"{"a": 1, "b": 2}"#));
    assert!(!ok(r#"{"a": 1, "b": 2}"#, r#"{"a": 1}"#), "a documented member not sent");
    assert!(ok(r#"[1, "…"]"#, "[1, 2, 3]"));
    assert!(!ok("[1]", "[1, 2]"));
    assert!(ok(r#""v=5&…""#, r#""v=5&seed=2""#));
    assert!(!ok(r#""v=2&…""#, r#""v=5&seed=2""#));
    assert!(ok(r#"{"t": "…"}"#, r#"{"t": [1, {"x": null}]}"#));
    assert!(!ok("1450000.0", "1449999.0") && !ok("1.0", "1.04") && ok("1.0", "1"));
}

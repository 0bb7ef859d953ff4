//! Same-origin only, over a real loopback socket: `Host` on every route, `Origin` on the
//! websocket and on state-changing requests, the security headers, and `--static-dir`
//! files that never leave their directory.

use crate::common;

use common::*;
use hddas_server::AppState;
use tokio_tungstenite::tungstenite;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

/// Opens `/ws` with an `Origin` header; the refusal's status and JSON body if refused.
async fn ws_with_origin(addr: std::net::SocketAddr, origin: &str) -> Result<(), (u16, serde_json::Value)> {
    let mut request = format!("ws://{addr}/ws").into_client_request().unwrap();
    request.headers_mut().insert("origin", origin.parse().unwrap());
    match tokio_tungstenite::connect_async(request).await {
        Ok(_) => Ok(()),
        Err(tungstenite::Error::Http(response)) => {
            let body = response.body().clone().unwrap_or_default();
            Err((response.status().as_u16(), serde_json::from_slice(&body).unwrap_or_default()))
        }
        Err(other) => panic!("websocket failed otherwise: {other}"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn only_the_bound_host_and_its_loopback_names_are_served() {
    let addr = start_server().await;
    let port = addr.port();
    for host in [format!("127.0.0.1:{port}"), format!("localhost:{port}"), format!("[::1]:{port}")] {
        assert_eq!(http_request(addr, "GET", "/api/schema", &host, &[]).await.status, 200, "{host}");
    }
    for (path, host) in [
        ("/api/schema", format!("evil.example:{port}")),
        ("/", "evil.example".to_string()),
        ("/ws", format!("evil.example:{port}")),
        ("/api/run", format!("127.0.0.1:{}", port.wrapping_add(1))),
    ] {
        let res = http_request(addr, "GET", path, &host, &[]).await;
        assert_eq!(res.status, 421, "{path} with Host {host}");
        let error = &res.json()["error"];
        assert_eq!(error["kind"], "forbidden-host");
        assert_eq!(error["host"], host.as_str());
        assert!(error["message"].as_str().unwrap().contains("--allow-host"), "{error}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn allow_host_adds_a_name() {
    let addr = start_server_with_state(|addr| {
        AppState::new(addr, 2).with_allowed_hosts(&["Lab-PC".to_string(), "lab.example:80".to_string()])
    })
    .await;
    let port = addr.port();
    assert_eq!(http_request(addr, "GET", "/api/schema", &format!("lab-pc:{port}"), &[]).await.status, 200);
    assert_eq!(http_request(addr, "GET", "/api/schema", "lab.example:80", &[]).await.status, 200);
    assert_eq!(http_request(addr, "GET", "/api/schema", "lab.example", &[]).await.status, 421);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_websocket_accepts_no_origin_or_its_own_and_refuses_others() {
    let addr = start_server().await;
    // No Origin (the other tests' client) and the page's own origin are accepted.
    let (_ws, hello) = connect(addr).await;
    assert_eq!(hello["type"], "hello");
    ws_with_origin(addr, &format!("http://{addr}")).await.unwrap();
    for origin in ["http://evil.example", "null", &format!("http://localhost:{}", addr.port()), "https://127.0.0.1"] {
        let (status, body) = ws_with_origin(addr, origin).await.unwrap_err();
        assert_eq!(status, 403, "{origin}");
        assert_eq!(body["error"]["kind"], "forbidden-origin", "{origin}: {body}");
        assert_eq!(body["error"]["origin"], origin);
        assert!(body["error"]["message"].as_str().unwrap().contains(origin));
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn state_changing_requests_refuse_cross_site_callers() {
    let addr = start_server().await;
    let host = addr.to_string();
    let own = format!("http://{addr}");
    let refused = |res: &HttpResponse, kind: &str| {
        assert_eq!(res.status, 403);
        assert_eq!(res.json()["error"]["kind"], kind);
    };
    let evil = http_request(addr, "POST", "/api/rerun/send", &host, &[("Origin", "http://evil.example")]).await;
    refused(&evil, "forbidden-origin");
    let cross = http_request(addr, "POST", "/api/rerun/send", &host, &[("Sec-Fetch-Site", "cross-site")]).await;
    refused(&cross, "cross-site");
    let both = [("Origin", own.as_str()), ("Sec-Fetch-Site", "same-site")];
    refused(&http_request(addr, "POST", "/api/rerun/send", &host, &both).await, "cross-site");
    // The page's own request and a script's pass the check (and reach the route, absent
    // without the `rerun` feature or a viewer).
    let same = [("Origin", own.as_str()), ("Sec-Fetch-Site", "same-origin")];
    for headers in [&same[..], &[]] {
        let res = http_request(addr, "POST", "/api/rerun/send", &host, headers).await;
        assert_ne!(res.status, 403, "{headers:?}");
        assert_ne!(res.status, 421, "{headers:?}");
    }
    // Reading is not acting: a GET carrying a foreign Origin is answered (the browser keeps
    // the answer from the foreign page, which has no CORS grant).
    let get = http_request(addr, "GET", "/api/schema", &host, &[("Origin", "http://evil.example")]).await;
    assert_eq!(get.status, 200);
}

/// A page on another site cannot make the server compute: a browser's `GET` of the API that
/// its Fetch Metadata calls cross-site (an `<img>`, a `fetch` with `no-cors`) or same-site
/// (another port of localhost) is refused before any run starts; a link the user clicked is
/// followed, and the page itself is served to every site.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cross_site_api_reads_are_refused_unless_the_user_navigated() {
    let addr = start_server().await;
    let host = addr.to_string();
    let run = "/api/run.csv?duration_s=1&transient_s=0.2";
    for site in ["cross-site", "same-site"] {
        let img = [("Sec-Fetch-Site", site), ("Sec-Fetch-Mode", "no-cors"), ("Sec-Fetch-Dest", "image")];
        let res = http_request(addr, "GET", run, &host, &img).await;
        assert_eq!(res.status, 403, "{site}: {}", res.text());
        let error = &res.json()["error"];
        assert_eq!(error["kind"], "cross-site");
        assert_eq!(error["sec_fetch_site"], site);
        assert!(error["message"].as_str().unwrap().contains("only the dashboard's own page"), "{error}");
        // A navigation the page started without the user (no Sec-Fetch-User) is refused too.
        let scripted = [("Sec-Fetch-Site", site), ("Sec-Fetch-Mode", "navigate")];
        assert_eq!(http_request(addr, "GET", run, &host, &scripted).await.status, 403, "{site}");
        let clicked = [("Sec-Fetch-Site", site), ("Sec-Fetch-Mode", "navigate"), ("Sec-Fetch-User", "?1")];
        let res = http_request(addr, "GET", run, &host, &clicked).await;
        assert_eq!(res.status, 200, "{site}: a shared link the user clicked: {}", res.text());
        assert!(res.text().starts_with("# HDD-AS Lab run"), "the run's CSV");
        assert_eq!(http_request(addr, "GET", "/", &host, &img).await.status, 200, "{site}: the page");
    }
    // The page's own requests, a link typed into the address bar, and scripts.
    for headers in
        [&[("Sec-Fetch-Site", "same-origin"), ("Sec-Fetch-Mode", "cors")][..], &[("Sec-Fetch-Site", "none")], &[]]
    {
        assert_eq!(http_request(addr, "GET", run, &host, headers).await.status, 200, "{headers:?}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_response_carries_the_security_headers() {
    let addr = start_server_embedded().await;
    let port = addr.port();
    let responses = [
        http_get(addr, "/", &[]).await,
        http_get(addr, "/js/main.js", &[]).await,
        http_get(addr, "/api/schema", &[]).await,
        http_get(addr, "/nope.js", &[]).await,
        http_request(addr, "GET", "/", &format!("evil.example:{port}"), &[]).await,
    ];
    for res in &responses {
        let csp = res.header("content-security-policy").unwrap_or_else(|| panic!("no CSP on {}", res.status));
        assert!(csp.contains("default-src 'self'"), "{csp}");
        assert!(csp.contains("script-src 'self'") && !csp.contains("unsafe-inline"), "{csp}");
        assert!(csp.contains("connect-src 'self'") && csp.contains("worker-src 'self'"), "{csp}");
        assert!(csp.contains("frame-ancestors 'none'"), "{csp}");
        assert_eq!(res.header("x-content-type-options"), Some("nosniff"));
        assert_eq!(res.header("x-frame-options"), Some("DENY"));
        assert_eq!(res.header("referrer-policy"), Some("no-referrer"));
    }
    // The page needs nothing the policy forbids: every script is a file, no inline style.
    let page = responses[0].text();
    for (at, _) in page.match_indices("<script") {
        let tag = &page[at..at + page[at..].find('>').unwrap()];
        assert!(tag.contains(" src="), "inline script: {tag}");
    }
    assert!(!page.contains("<style") && !page.contains("style="), "inline style");
    let handler = page.split(|c: char| c.is_whitespace() || c == '<').find(|word| {
        word.split_once('=').is_some_and(|(name, _)| {
            name.len() > 2 && name.starts_with("on") && name.bytes().all(|b| b.is_ascii_lowercase())
        })
    });
    assert_eq!(handler, None, "inline event handler");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn static_dir_symlinks_never_lead_out_of_it() {
    let outside = std::env::temp_dir().join(format!("hddas-outside-{}.txt", std::process::id()));
    std::fs::write(&outside, "not for the web").unwrap();
    let dir = static_fixture();
    std::os::unix::fs::symlink(&outside, dir.join("leak.txt")).unwrap();
    std::os::unix::fs::symlink("/etc", dir.join("etc")).unwrap();
    std::os::unix::fs::symlink(dir.join("app.js"), dir.join("alias.js")).unwrap();
    let addr = start_server_with_state(|addr| AppState::new(addr, 2).with_static_dir(&dir)).await;
    for path in ["/leak.txt", "/etc/hostname", "/etc/passwd", "/%6Ceak.txt"] {
        let res = http_get(addr, path, &[]).await;
        assert_eq!(res.status, 403, "{path}");
        assert!(!res.text().contains("not for the web"), "{path}");
    }
    // A link that stays inside is served.
    let alias = http_get(addr, "/alias.js", &[]).await;
    assert_eq!(alias.status, 200);
    assert!(alias.text().contains("answer = 42"));
    let _ = std::fs::remove_file(outside);
}

/// A second copy of a checked header is refused, whichever copy is the bad one: today's check
/// and whatever reads the request later can never see different values.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_repeated_host_origin_or_fetch_site_is_refused() {
    let addr = start_server().await;
    let host = addr.to_string();
    let own = format!("http://{addr}");
    // (the header repeated, the request target, the headers sent besides Host)
    type Case<'a> = (&'a str, &'a str, Vec<(&'a str, &'a str)>);
    let cases: [Case; 3] = [
        ("host", "/api/schema", vec![("Host", "evil.example")]),
        (
            "sec-fetch-site",
            "/api/run?duration_s=1",
            vec![("Sec-Fetch-Site", "same-origin"), ("Sec-Fetch-Site", "cross-site")],
        ),
        ("origin", "/api/rerun/send", vec![("Origin", own.as_str()), ("Origin", "http://evil.example")]),
    ];
    for (name, path, headers) in cases {
        let method = if path == "/api/rerun/send" { "POST" } else { "GET" };
        let res = http_request(addr, method, path, &host, &headers).await;
        assert_eq!(res.status, 400, "{name}: {:.200}", res.text());
        let error = &res.json()["error"];
        assert_eq!(error["kind"], "repeated-header", "{name}: {error}");
        assert_eq!(error["header"], name);
        assert_eq!(error["count"], 2);
    }
    // The websocket upgrade too.
    let upgrade = [
        ("Upgrade", "websocket"),
        ("Connection", "Upgrade"),
        ("Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ=="),
        ("Sec-WebSocket-Version", "13"),
        ("Origin", own.as_str()),
        ("Origin", "http://evil.example"),
    ];
    let res = http_request(addr, "GET", "/ws", &host, &upgrade).await;
    assert_eq!(res.status, 400, "{}", res.text());
}

/// `GET http://evil.example/… HTTP/1.1` names its host in the target (RFC 9112 §3.2.2): it is
/// checked like a `Host` header.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_absolute_form_target_is_checked_against_the_allowed_hosts() {
    let addr = start_server().await;
    let port = addr.port();
    let host = addr.to_string();
    let evil = http_request(addr, "GET", &format!("http://evil.example:{port}/api/schema"), &host, &[]).await;
    assert_eq!(evil.status, 421, "{:.200}", evil.text());
    assert_eq!(evil.json()["error"]["host"], format!("evil.example:{port}"));
    let own = http_request(addr, "GET", &format!("http://localhost:{port}/api/schema"), &host, &[]).await;
    assert_eq!(own.status, 200, "an allowed name in absolute form is served");
}

/// A study or a contact map linked from another site is not computed on the click: a page says
/// what it would compute and links to it; followed from that page (same origin) it computes.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_costly_link_from_another_site_asks_for_confirmation() {
    let addr = start_server().await;
    let host = addr.to_string();
    let clicked = [("Sec-Fetch-Site", "cross-site"), ("Sec-Fetch-Mode", "navigate"), ("Sec-Fetch-User", "?1")];
    let study = "/api/study?study=sweep&speeds_rpm=300,500&dampings_ns_per_m=1200&duration_s=2&transient_s=0.5";
    for path in [study, "/api/contact-map?duration_s=2&transient_s=0.5"] {
        let res = http_request(addr, "GET", path, &host, &clicked).await;
        assert_eq!(res.status, 200, "{path}");
        assert_eq!(res.header("content-type"), Some("text/html; charset=utf-8"), "{path}");
        let page = res.text();
        assert!(page.contains("<h1>Confirm:"), "{page}");
        assert!(page.contains(&format!("href=\"{}\"", path.replace('&', "&amp;"))), "links to itself: {page}");
        assert!(!page.contains("\"type\":\"plan\"") && !page.contains("speeds_rpm\":"), "nothing computed: {page}");
    }
    let page = http_request(addr, "GET", study, &host, &clicked).await.text();
    assert!(page.contains("<code>speeds_rpm</code> = <code>300,500</code>"), "{page}");
    // The confirming click comes from the server's own page.
    let confirmed = [("Sec-Fetch-Site", "same-origin"), ("Sec-Fetch-Mode", "navigate"), ("Sec-Fetch-User", "?1")];
    let res = http_request(addr, "GET", study, &host, &confirmed).await;
    assert_eq!(res.status, 200);
    let last = res.text().lines().last().map(str::to_string).unwrap_or_default();
    assert!(last.contains("\"type\":\"done\""), "the confirmed study ran: {last}");
}

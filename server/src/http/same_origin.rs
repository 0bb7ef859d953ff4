//! Same-origin only: the `Host` every request names must be one this server answers to; a
//! request that can act (the `/ws` upgrade, any method other than `GET`/`HEAD`/`OPTIONS`)
//! must come from the dashboard's own origin; and a browser's `GET` of the API (`/api/…`) from
//! another site is refused unless it is the user's own navigation.
//!
//! Why: a browser lets any page it shows send requests to `127.0.0.1`. Without the `Host`
//! check a page on `evil.example` can rebind its name to `127.0.0.1` (DNS rebinding) and then
//! read every answer as same-origin; without the `Origin` check it can open `/ws` or `POST`
//! to the server directly. It cannot read the answer to a plain cross-site `GET`, but an
//! `<img src=".../api/run?...">` still makes the server compute, as often as the page likes,
//! and takes run slots from the people using the dashboard. The browser names where such a
//! request comes from in its Fetch Metadata headers (`Sec-Fetch-Site`, `Sec-Fetch-Mode`,
//! `Sec-Fetch-User`; W3C Fetch Metadata Request Headers, the "resource isolation policy"):
//! `cross-site` and `same-site` (another port of localhost is the same site) are refused on
//! `/api/`, except a top-level navigation the user started (a shared `/api/run.csv` link
//! clicked in a chat). The page itself, and any link to it, is served to every site.
//! Non-browser clients (scripts, the tests, the Rerun viewer) send none of these headers and
//! are not affected.
//!
//! The user's navigation is followed, except to the routes whose one request can keep the
//! server busy for minutes ([`CONFIRMED_ROUTES`]: a study, a contact map): opened from another
//! site, they answer a page that says what the link would compute and asks the user to confirm
//! with a click, which comes from this origin and so passes.
//!
//! Each of `Host`, `Origin` and the Fetch Metadata headers must appear at most once (a second
//! copy is refused, so that no check reads one copy while something else acts on another), and
//! a request in absolute form (`GET http://name/path`, RFC 9112 §3.2.2, which names its host in
//! the target and makes the `Host` header secondary) must name an allowed host there too.

use std::collections::BTreeSet;
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

use axum::Json;
use axum::extract::{Request, State};
use axum::http::{HeaderMap, HeaderValue, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use serde_json::json;

/// The `host[:port]` authorities this server answers to, lower-cased.
#[derive(Debug, Clone)]
pub struct AllowedHosts {
    authorities: BTreeSet<String>,
    /// The bound port, for the IP-literal rule of [`AllowedHosts::allows`].
    port: u16,
    /// Bound to `0.0.0.0` or `::`: any IP address literal with the port is accepted.
    any_ip: bool,
}

impl AllowedHosts {
    /// The names of the address the server is bound to: `127.0.0.1:<port>`, `localhost:<port>`
    /// and `[::1]:<port>` always; the bound address itself; and each of `extra` (`NAME` or
    /// `NAME:PORT`; a name without a port gets the bound one).
    ///
    /// Bound to an unspecified address (`0.0.0.0`, `::`), a request to any IP address literal
    /// with the bound port is accepted too: the server cannot know every address it is
    /// reachable at, and a rebinding attack always arrives with a *name*, never an address.
    pub fn for_bound(addr: SocketAddr, extra: &[String]) -> Self {
        let port = addr.port();
        let mut authorities: BTreeSet<String> =
            [format!("127.0.0.1:{port}"), format!("localhost:{port}"), format!("[::1]:{port}")].into();
        if !addr.ip().is_unspecified() {
            authorities.insert(authority_of(addr));
        }
        for name in extra {
            let name = name.trim().to_ascii_lowercase();
            if name.is_empty() {
                continue;
            }
            authorities.insert(if has_port(&name) { name } else { format!("{name}:{port}") });
        }
        Self { authorities, port, any_ip: addr.ip().is_unspecified() }
    }

    /// Whether `authority` (a `Host` header value) names this server.
    pub fn allows(&self, authority: &str) -> bool {
        let authority = authority.to_ascii_lowercase();
        if self.authorities.contains(&authority) {
            return true;
        }
        self.any_ip && ip_literal_port(&authority).is_some_and(|port| port == self.port)
    }

    /// The accepted authorities, for messages.
    pub fn list(&self) -> Vec<String> {
        self.authorities.iter().cloned().collect()
    }
}

/// `addr` as it appears in a `Host` header (`[v6]:port` for IPv6).
fn authority_of(addr: SocketAddr) -> String {
    match addr.ip() {
        IpAddr::V4(ip) => format!("{ip}:{}", addr.port()),
        IpAddr::V6(ip) => format!("[{ip}]:{}", addr.port()),
    }
}

/// `name:port` or `[v6]:port`, as opposed to a bare name or `[v6]`.
fn has_port(name: &str) -> bool {
    let port = if name.starts_with('[') {
        name.split_once("]:").map(|(_, port)| port)
    } else {
        name.rsplit_once(':').map(|(_, port)| port)
    };
    port.is_some_and(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
}

/// The port of an authority whose host is an IP address literal (`10.0.0.5:8080`,
/// `[fe80::1]:8080`); `None` for a name or a missing port.
fn ip_literal_port(authority: &str) -> Option<u16> {
    let (host, port) = authority.rsplit_once(':')?;
    let host = host.strip_prefix('[').and_then(|h| h.strip_suffix(']')).unwrap_or(host);
    host.parse::<IpAddr>().ok()?;
    port.parse().ok()
}

/// A request refused by the same-origin rules. Renders as `{"error": {"kind", "message", ...}}`
/// like [`crate::api_error::ApiError`].
#[derive(Debug, thiserror::Error)]
pub enum AccessError {
    /// The `Host` header is missing or names another server: 421 Misdirected Request.
    #[error(
        "this server does not answer to the host `{host}` (it answers to {allowed}); start it with \
         `hddas serve --allow-host NAME` to open it under another name"
    )]
    ForbiddenHost { host: String, allowed: String },
    /// The request comes from a page of another origin: 403.
    #[error("requests from the origin `{origin}` are refused: only the dashboard's own page may do this")]
    ForbiddenOrigin { origin: String },
    /// The browser says the request is cross-site (`Sec-Fetch-Site`): 403.
    #[error("a {site} request is refused: only the dashboard's own page may do this")]
    CrossSite { site: String },
    /// A header that must appear once appears more often: 400.
    #[error("the request has {count} `{header}` headers; it may have one")]
    RepeatedHeader { header: &'static str, count: usize },
}

/// Headers each request may carry at most once: the ones the checks read.
pub const SINGLE_HEADERS: [&str; 5] = ["host", "origin", "sec-fetch-site", "sec-fetch-mode", "sec-fetch-user"];

/// Routes that a navigation from another site does not start without the user's confirmation:
/// one request of each can keep the server's run slots busy for minutes.
pub const CONFIRMED_ROUTES: [(&str, &str); 2] =
    [("/api/study", "compute a study"), ("/api/contact-map", "compute a contact map")];

/// What [`check`] lets through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The request is served.
    Pass,
    /// The user followed a link from another site to a costly route: a confirmation page is
    /// served instead (see [`confirmation_page`]).
    Confirm,
}

impl AccessError {
    fn status(&self) -> StatusCode {
        match self {
            Self::ForbiddenHost { .. } => StatusCode::MISDIRECTED_REQUEST,
            Self::ForbiddenOrigin { .. } | Self::CrossSite { .. } => StatusCode::FORBIDDEN,
            Self::RepeatedHeader { .. } => StatusCode::BAD_REQUEST,
        }
    }

    /// The body under `"error"`: `kind` and `message`, and the refused value.
    pub fn body(&self) -> serde_json::Value {
        let message = self.to_string();
        match self {
            Self::ForbiddenHost { host, .. } => json!({ "kind": "forbidden-host", "message": message, "host": host }),
            Self::ForbiddenOrigin { origin } => {
                json!({ "kind": "forbidden-origin", "message": message, "origin": origin })
            }
            Self::CrossSite { site } => json!({ "kind": "cross-site", "message": message, "sec_fetch_site": site }),
            Self::RepeatedHeader { header, count } => {
                json!({ "kind": "repeated-header", "message": message, "header": header, "count": count })
            }
        }
    }
}

impl IntoResponse for AccessError {
    fn into_response(self) -> Response {
        (self.status(), Json(json!({ "error": self.body() }))).into_response()
    }
}

/// Checks a request's `Host` (and the authority of an absolute-form target, or in HTTP/2 the
/// `:authority`, which `uri_authority` is) and, for a request that can act, its `Origin` and
/// `Sec-Fetch-Site` (see the module documentation).
pub fn check(
    allowed: &AllowedHosts,
    method: &Method,
    uri_authority: Option<&str>,
    path: &str,
    headers: &HeaderMap,
) -> Result<Verdict, AccessError> {
    for name in SINGLE_HEADERS {
        let count = headers.get_all(name).iter().count();
        if count > 1 {
            return Err(AccessError::RepeatedHeader { header: name, count });
        }
    }
    let text = |name: header::HeaderName| headers.get(name).map(|v| String::from_utf8_lossy(v.as_bytes()).into_owned());
    let host_header = text(header::HOST);
    // Every authority the request names must be allowed; the target's wins (RFC 9112 §3.2.2).
    for named in [&host_header, &uri_authority.map(str::to_string)].into_iter().flatten() {
        if !allowed.allows(named) {
            return Err(AccessError::ForbiddenHost { host: named.clone(), allowed: allowed.list().join(", ") });
        }
    }
    let Some(host) = uri_authority.map(str::to_string).or(host_header) else {
        return Err(AccessError::ForbiddenHost { host: String::new(), allowed: allowed.list().join(", ") });
    };
    let fetch_metadata = |name: &str| headers.get(name).and_then(|v| v.to_str().ok());
    let foreign_site = match fetch_metadata("sec-fetch-site") {
        Some(site @ ("cross-site" | "same-site")) => Some(site.to_string()),
        _ => None,
    };
    let acts =
        !matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS) || headers.contains_key(header::UPGRADE);
    if !acts {
        let users_navigation =
            fetch_metadata("sec-fetch-mode") == Some("navigate") && fetch_metadata("sec-fetch-user") == Some("?1");
        return match foreign_site {
            Some(site) if path.starts_with("/api/") && !users_navigation => Err(AccessError::CrossSite { site }),
            Some(_) if confirmed_route(path).is_some() => Ok(Verdict::Confirm),
            _ => Ok(Verdict::Pass),
        };
    }
    if let Some(origin) = text(header::ORIGIN)
        && !origin.eq_ignore_ascii_case(&format!("http://{host}"))
    {
        return Err(AccessError::ForbiddenOrigin { origin });
    }
    match foreign_site {
        Some(site) => Err(AccessError::CrossSite { site }),
        None => Ok(Verdict::Pass),
    }
}

/// What the route at `path` would do, if it is one of [`CONFIRMED_ROUTES`].
fn confirmed_route(path: &str) -> Option<&'static str> {
    CONFIRMED_ROUTES.iter().find(|(route, _)| path == *route).map(|(_, does)| *does)
}

/// The page that asks the user to confirm a costly link opened from another site: what it
/// would compute (its query, one parameter a line), a link to compute it (followed from this
/// page, the request is same-origin and passes) and one to the dashboard. Plain HTML under the
/// server's Content-Security-Policy (no script, no inline style).
pub fn confirmation_page(path: &str, query: Option<&str>) -> Response {
    let does = confirmed_route(path).unwrap_or("compute");
    let target = match query {
        Some(q) => format!("{path}?{q}"),
        None => path.to_string(),
    };
    let pairs: String = query
        .unwrap_or_default()
        .split('&')
        .filter(|pair| !pair.is_empty())
        .map(|pair| {
            let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
            let decode =
                |t: &str| percent_encoding::percent_decode_str(&t.replace('+', " ")).decode_utf8_lossy().into_owned();
            format!("<li><code>{}</code> = <code>{}</code></li>\n", escape_html(&decode(k)), escape_html(&decode(v)))
        })
        .collect();
    let body = format!(
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <link rel=\"icon\" href=\"data:,\">\n<title>HDD-AS Lab: confirm this link</title>\n</head>\n<body>\n\
         <h1>Confirm: {does}?</h1>\n\
         <p>You followed a link from another site that asks the HDD-AS Lab server on this computer to {does}. \
         That can keep its run slots busy for minutes, so a link from another site does not start it without \
         asking you.</p>\n<ul>\n{pairs}</ul>\n\
         <p><a id=\"confirm\" href=\"{href}\">Yes, {does}</a></p>\n\
         <p><a href=\"/\">No, open the dashboard</a></p>\n</body>\n</html>\n",
        href = escape_html(&target),
    );
    let mut response = (StatusCode::OK, body).into_response();
    let headers = response.headers_mut();
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("text/html; charset=utf-8"));
    headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    response
}

/// `text` safe inside HTML text and double-quoted attributes.
fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The middleware in front of every route: [`check`] against the server's allowed hosts.
pub async fn guard(State(allowed): State<Arc<AllowedHosts>>, request: Request, next: Next) -> Response {
    let authority = request.uri().authority().map(|a| a.as_str());
    match check(&allowed, request.method(), authority, request.uri().path(), request.headers()) {
        Ok(Verdict::Pass) => next.run(request).await,
        Ok(Verdict::Confirm) => confirmation_page(request.uri().path(), request.uri().query()),
        Err(refused) => refused.into_response(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A request's headers: `Host: 127.0.0.1:8080` and `pairs`.
    fn headers(pairs: &[(&'static str, &str)]) -> HeaderMap {
        let mut map = HeaderMap::new();
        map.insert(header::HOST, "127.0.0.1:8080".parse().unwrap());
        for (k, v) in pairs {
            map.insert(*k, v.parse().unwrap());
        }
        map
    }

    fn hosts(addr: &str, extra: &[&str]) -> AllowedHosts {
        AllowedHosts::for_bound(addr.parse().unwrap(), &extra.iter().map(|s| s.to_string()).collect::<Vec<_>>())
    }

    #[test]
    fn loopback_names_and_the_bound_address() {
        let h = hosts("127.0.0.1:8080", &[]);
        for ok in ["127.0.0.1:8080", "localhost:8080", "LOCALHOST:8080", "[::1]:8080"] {
            assert!(h.allows(ok), "{ok}");
        }
        for refused in ["evil.example:8080", "127.0.0.1:8081", "localhost", "", "10.0.0.5:8080"] {
            assert!(!h.allows(refused), "{refused}");
        }
        assert!(hosts("10.0.0.5:80", &[]).allows("10.0.0.5:80"));
        assert!(hosts("[fe80::1]:80", &[]).allows("[fe80::1]:80"));
    }

    #[test]
    fn unspecified_accepts_ip_literals_but_not_names() {
        let h = hosts("0.0.0.0:8080", &[]);
        assert!(h.allows("192.168.1.20:8080"));
        assert!(h.allows("[fe80::1]:8080"));
        assert!(!h.allows("192.168.1.20:9999"));
        assert!(!h.allows("lab-pc:8080"));
    }

    #[test]
    fn extra_names_with_or_without_port() {
        let h = hosts("0.0.0.0:8080", &["Lab-PC", "lab.example:80", "[fe80::2]"]);
        assert!(h.allows("lab-pc:8080"));
        assert!(h.allows("lab.example:80"));
        assert!(!h.allows("lab.example:8080"));
        assert!(h.allows("[fe80::2]:8080"));
    }

    #[test]
    fn acting_requests_need_the_same_origin() {
        let h = hosts("127.0.0.1:8080", &[]);
        assert!(check(&h, &Method::POST, None, "/api/schema", &headers(&[])).is_ok());
        assert!(
            check(&h, &Method::POST, None, "/api/schema", &headers(&[("origin", "http://127.0.0.1:8080")])).is_ok()
        );
        assert!(check(&h, &Method::GET, None, "/api/schema", &headers(&[("origin", "http://evil.example")])).is_ok());
        for bad in ["http://evil.example", "null", "http://localhost:8080", "https://127.0.0.1:8080"] {
            let err = check(&h, &Method::POST, None, "/api/schema", &headers(&[("origin", bad)])).unwrap_err();
            assert!(matches!(err, AccessError::ForbiddenOrigin { .. }), "{bad}");
        }
        let ws = headers(&[("upgrade", "websocket"), ("origin", "http://evil.example")]);
        assert!(matches!(check(&h, &Method::GET, None, "/api/schema", &ws), Err(AccessError::ForbiddenOrigin { .. })));
        let mut no_host = HeaderMap::new();
        assert!(matches!(
            check(&h, &Method::GET, None, "/api/schema", &no_host),
            Err(AccessError::ForbiddenHost { .. })
        ));
        assert!(check(&h, &Method::GET, Some("localhost:8080"), "/api/schema", &no_host).is_ok(), "HTTP/2 :authority");
        no_host.insert(header::HOST, "evil.example:8080".parse().unwrap());
        assert!(check(&h, &Method::GET, Some("localhost:8080"), "/api/schema", &no_host).is_err(), "Host wins");
        let cross = headers(&[("sec-fetch-site", "cross-site")]);
        assert!(matches!(check(&h, &Method::POST, None, "/api/schema", &cross), Err(AccessError::CrossSite { .. })));
        assert!(check(&h, &Method::POST, None, "/api/schema", &headers(&[("sec-fetch-site", "same-origin")])).is_ok());
    }

    /// A browser's GET of the API from another site is refused, unless the user navigated there
    /// themselves; the page is served to every site; scripts (no Fetch Metadata) and the page's
    /// own requests pass.
    #[test]
    fn cross_site_api_reads_are_refused_but_the_users_navigation_and_the_page_pass() {
        let h = hosts("127.0.0.1:8080", &[]);
        let get = |path: &str, pairs: &[(&'static str, &str)]| check(&h, &Method::GET, None, path, &headers(pairs));
        for site in ["cross-site", "same-site"] {
            for mode in [&[("sec-fetch-mode", "no-cors")][..], &[("sec-fetch-mode", "navigate")], &[]] {
                let pairs: Vec<_> = [("sec-fetch-site", site)].into_iter().chain(mode.iter().copied()).collect();
                let err = get("/api/run", &pairs).unwrap_err();
                assert!(matches!(&err, AccessError::CrossSite { site: s } if s == site), "{pairs:?}");
                assert!(get("/", &pairs).is_ok(), "the page itself, {pairs:?}");
                assert!(get("/js/main.js", &pairs).is_ok(), "its modules, {pairs:?}");
            }
            let clicked = [("sec-fetch-site", site), ("sec-fetch-mode", "navigate"), ("sec-fetch-user", "?1")];
            assert!(get("/api/run.csv", &clicked).is_ok(), "a link the user clicked");
        }
        for site in ["same-origin", "none"] {
            assert!(get("/api/run", &[("sec-fetch-site", site), ("sec-fetch-mode", "cors")]).is_ok(), "{site}");
        }
        assert!(get("/api/run", &[]).is_ok(), "a script sends no Fetch Metadata");
    }

    #[test]
    fn a_study_or_contact_map_opened_from_another_site_asks_first() {
        let h = hosts("127.0.0.1:8080", &[]);
        let clicked =
            headers(&[("sec-fetch-site", "cross-site"), ("sec-fetch-mode", "navigate"), ("sec-fetch-user", "?1")]);
        for path in ["/api/study", "/api/contact-map"] {
            assert_eq!(check(&h, &Method::GET, None, path, &clicked).unwrap(), Verdict::Confirm, "{path}");
            let own = headers(&[("sec-fetch-site", "same-origin"), ("sec-fetch-mode", "navigate")]);
            assert_eq!(check(&h, &Method::GET, None, path, &own).unwrap(), Verdict::Pass, "confirmed from here");
            assert_eq!(check(&h, &Method::GET, None, path, &headers(&[])).unwrap(), Verdict::Pass, "a script");
        }
        assert_eq!(check(&h, &Method::GET, None, "/api/run.csv", &clicked).unwrap(), Verdict::Pass);
    }

    #[test]
    fn repeated_checked_headers_are_refused() {
        let h = hosts("127.0.0.1:8080", &[]);
        for name in SINGLE_HEADERS {
            let mut map = headers(&[]);
            let value = if name == "host" { "127.0.0.1:8080" } else { "same-origin" };
            map.append(name, value.parse().unwrap());
            if name != "host" {
                map.append(name, value.parse().unwrap());
            }
            let err = check(&h, &Method::GET, None, "/api/run", &map).unwrap_err();
            assert!(matches!(err, AccessError::RepeatedHeader { header, count: 2 } if header == name), "{name}: {err}");
        }
    }

    #[test]
    fn an_absolute_form_target_must_name_an_allowed_host() {
        let h = hosts("127.0.0.1:8080", &[]);
        let ok = headers(&[]);
        let err = check(&h, &Method::GET, Some("evil.example"), "/api/run", &ok).unwrap_err();
        assert!(matches!(&err, AccessError::ForbiddenHost { host, .. } if host == "evil.example"), "{err}");
        assert!(check(&h, &Method::GET, Some("user@127.0.0.1:8080"), "/api/run", &ok).is_err(), "userinfo");
        assert_eq!(check(&h, &Method::GET, Some("localhost:8080"), "/api/run", &ok).unwrap(), Verdict::Pass);
        // The target's authority is the one an Origin must match.
        let origin = headers(&[("upgrade", "websocket"), ("origin", "http://127.0.0.1:8080")]);
        assert!(check(&h, &Method::GET, Some("localhost:8080"), "/ws", &origin).is_err());
    }

    #[test]
    fn the_confirmation_page_shows_the_query_escaped_and_links_to_it() {
        let page = confirmation_page("/api/study", Some("study=sweep&x=%3Cscript%3E"));
        assert_eq!(page.status(), StatusCode::OK);
        assert_eq!(page.headers()[header::CONTENT_TYPE], "text/html; charset=utf-8");
    }
}

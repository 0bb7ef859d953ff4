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

use std::collections::BTreeSet;
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

use axum::Json;
use axum::extract::{Request, State};
use axum::http::{HeaderMap, Method, StatusCode, header};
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
}

impl AccessError {
    fn status(&self) -> StatusCode {
        match self {
            Self::ForbiddenHost { .. } => StatusCode::MISDIRECTED_REQUEST,
            Self::ForbiddenOrigin { .. } | Self::CrossSite { .. } => StatusCode::FORBIDDEN,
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
        }
    }
}

impl IntoResponse for AccessError {
    fn into_response(self) -> Response {
        (self.status(), Json(json!({ "error": self.body() }))).into_response()
    }
}

/// Checks a request's `Host` (or, in HTTP/2, the `:authority` that `uri_authority` is) and,
/// for a request that can act, its `Origin` and `Sec-Fetch-Site` (see the module
/// documentation).
pub fn check(
    allowed: &AllowedHosts,
    method: &Method,
    uri_authority: Option<&str>,
    path: &str,
    headers: &HeaderMap,
) -> Result<(), AccessError> {
    let text = |name: header::HeaderName| headers.get(name).map(|v| String::from_utf8_lossy(v.as_bytes()).into_owned());
    let host = text(header::HOST).or_else(|| uri_authority.map(str::to_string)).unwrap_or_default();
    if !allowed.allows(&host) {
        return Err(AccessError::ForbiddenHost { host, allowed: allowed.list().join(", ") });
    }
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
            _ => Ok(()),
        };
    }
    if let Some(origin) = text(header::ORIGIN)
        && !origin.eq_ignore_ascii_case(&format!("http://{host}"))
    {
        return Err(AccessError::ForbiddenOrigin { origin });
    }
    match foreign_site {
        Some(site) => Err(AccessError::CrossSite { site }),
        None => Ok(()),
    }
}

/// The middleware in front of every route: [`check`] against the server's allowed hosts.
pub async fn guard(State(allowed): State<Arc<AllowedHosts>>, request: Request, next: Next) -> Response {
    let authority = request.uri().authority().map(|a| a.as_str());
    match check(&allowed, request.method(), authority, request.uri().path(), request.headers()) {
        Ok(()) => next.run(request).await,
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
}

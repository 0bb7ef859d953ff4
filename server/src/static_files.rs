//! The front end, served from inside the binary: `web/` (our page: html, css, modules) and
//! `static/` (what is served as-is and is not ours: vendored uPlot) merged at `/`, a path
//! looked up in `web/` first. Release builds embed both directories (rust-embed), so an
//! installed `hddas` serves the whole dashboard from any working directory; debug builds read
//! them from the source tree at request time, so a page edit shows on reload. `--static-dir
//! DIR` puts a directory of files in front of the embedded ones, for front-end work.

use std::borrow::Cow;
use std::path::Path;

use axum::body::Body;
use axum::http::{HeaderMap, HeaderValue, Method, Response, StatusCode, Uri, header};
use rust_embed::{EmbeddedFile, RustEmbed};

/// The page's own source.
#[derive(RustEmbed)]
#[folder = "../web/"]
#[exclude = "tests/*"]
#[exclude = "*.md"]
struct PageSource;

/// Third-party files served as they are (vendored uPlot and its licence).
#[derive(RustEmbed)]
#[folder = "../static/"]
#[exclude = "*.md"]
struct Vendored;

/// Cache policy for HTML (the entry page): always revalidate, so a share link always loads
/// the current page.
pub const HTML_CACHE_CONTROL: &str = "no-cache";
/// Cache policy for every other asset.
pub const ASSET_CACHE_CONTROL: &str = "public, max-age=300";

/// Picks the cache policy from the response's content type (`/` has already been resolved to
/// `index.html`, so the type is the reliable signal).
pub fn cache_control_for<B>(response: &Response<B>) -> Option<HeaderValue> {
    if !response.status().is_success() {
        return None;
    }
    let is_html = response
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("text/html"));
    Some(HeaderValue::from_static(if is_html { HTML_CACHE_CONTROL } else { ASSET_CACHE_CONTROL }))
}

/// The embedded file at `path` (no leading `/`; a directory means its `index.html`).
fn lookup(path: &str) -> Option<EmbeddedFile> {
    let path =
        if path.is_empty() || path.ends_with('/') { Cow::Owned(format!("{path}index.html")) } else { path.into() };
    PageSource::get(&path).or_else(|| Vendored::get(&path))
}

/// `GET` of an embedded asset, with its content type, a strong `ETag` from the file's SHA-256
/// (a revalidation answers 304) and the cache policy of [`cache_control_for`].
pub async fn embedded_asset(method: Method, uri: Uri, headers: HeaderMap) -> Response<Body> {
    if method != Method::GET && method != Method::HEAD {
        return plain(StatusCode::METHOD_NOT_ALLOWED, "only GET and HEAD are served here");
    }
    let path = uri.path().trim_start_matches('/');
    let Some(file) = lookup(path) else {
        return plain(StatusCode::NOT_FOUND, "not found");
    };
    let etag = format!("\"{}\"", hex(&file.metadata.sha256_hash()));
    let builder =
        Response::builder().header(header::CONTENT_TYPE, file.metadata.mimetype()).header(header::ETAG, &etag);
    let revalidated = headers.get(header::IF_NONE_MATCH).and_then(|v| v.to_str().ok()) == Some(etag.as_str());
    let response = if revalidated {
        builder.status(StatusCode::NOT_MODIFIED).body(Body::empty())
    } else if method == Method::HEAD {
        builder.header(header::CONTENT_LENGTH, file.data.len()).body(Body::empty())
    } else {
        builder.body(Body::from(file.data.into_owned()))
    };
    let mut response = response.unwrap_or_else(|_| plain(StatusCode::INTERNAL_SERVER_ERROR, "bad asset headers"));
    if let Some(policy) = cache_control_for(&response) {
        response.headers_mut().insert(header::CACHE_CONTROL, policy);
    }
    response
}

fn plain(status: StatusCode, text: &'static str) -> Response<Body> {
    let mut response = Response::new(Body::from(text));
    *response.status_mut() = status;
    response.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("text/plain; charset=utf-8"));
    response
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Names of every embedded asset, `web/` first (for the CLI's diagnostics and the tests).
pub fn embedded_paths() -> Vec<String> {
    PageSource::iter().chain(Vendored::iter()).map(|p| p.into_owned()).collect()
}

/// Checks that the `--static-dir` override is a directory, with a message that says what to do.
pub fn check_static_dir(dir: &Path) -> Result<(), String> {
    if !dir.is_dir() {
        return Err(format!(
            "--static-dir {}: not a directory (leave the option out to serve the page built into this binary)",
            dir.display()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_and_vendored_uplot_are_embedded_and_tests_are_not() {
        let paths = embedded_paths();
        assert!(lookup("").is_some(), "index.html at /");
        assert!(paths.iter().any(|p| p == "js/main.js"), "{paths:?}");
        assert!(paths.iter().any(|p| p == "vendor/uPlot.esm.js"), "{paths:?}");
        assert!(!paths.iter().any(|p| p.starts_with("tests/") || p.ends_with(".md")), "{paths:?}");
        assert!(String::from_utf8_lossy(&lookup("index.html").unwrap().data).contains("HDD-AS Lab"));
    }
}

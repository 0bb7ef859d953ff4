//! The front end, served from inside the binary: `web/` (our page: html, css, modules) and
//! `static/` (what is served as-is and is not ours: vendored uPlot) merged at `/`, a path
//! looked up in `web/` first. Release builds embed both directories (rust-embed), so an
//! installed `hddas` serves the whole dashboard from any working directory; debug builds read
//! them from the source tree at request time, so a page edit shows on reload. `--static-dir
//! DIR` puts a directory of files in front of the embedded ones, for front-end work.

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use axum::body::Body;
use axum::extract::{Request, State};
use axum::http::{HeaderMap, HeaderValue, Method, Response, StatusCode, Uri, header};
use axum::middleware::Next;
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

/// Middleware in front of the `--static-dir` files: refuses (403) a request whose file, once
/// symlinks are resolved, lies outside the (canonical) directory `root`. `ServeDir` refuses
/// `..` but follows symlinks, so a link in the directory could otherwise serve any file the
/// server can read.
pub async fn confine_to_dir(State(root): State<Arc<PathBuf>>, request: Request, next: Next) -> Response<Body> {
    if leaves_dir(&root, request.uri().path()) {
        return plain(StatusCode::FORBIDDEN, "this path leads outside the static directory");
    }
    next.run(request).await
}

/// Whether the file that `uri_path` names under `root` resolves to somewhere outside `root`
/// (a directory stands for its `index.html`). A path that does not exist does not leave: it
/// falls through to the embedded files.
fn leaves_dir(root: &Path, uri_path: &str) -> bool {
    let decoded = percent_encoding::percent_decode_str(uri_path).decode_utf8_lossy();
    let mut path = root.to_path_buf();
    for part in decoded.split('/').filter(|p| !p.is_empty() && *p != ".") {
        if part == ".." || part.contains('\\') {
            return true;
        }
        path.push(part);
    }
    let Ok(mut real) = path.canonicalize() else {
        return false;
    };
    if real.is_dir()
        && let Ok(index) = real.join("index.html").canonicalize()
    {
        real = index;
    }
    !real.starts_with(root)
}

/// Names of every embedded asset, `web/` first.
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
    fn symlinks_out_of_the_directory_leave_it() {
        let base = std::env::temp_dir().join(format!("hddas-confine-{}", std::process::id()));
        let root = base.join("site");
        std::fs::create_dir_all(root.join("sub")).unwrap();
        std::fs::write(base.join("secret.txt"), "secret").unwrap();
        std::fs::write(root.join("sub/page.html"), "ok").unwrap();
        let _ = std::os::unix::fs::symlink(base.join("secret.txt"), root.join("out.txt"));
        let _ = std::os::unix::fs::symlink(root.join("sub/page.html"), root.join("in.html"));
        let _ = std::os::unix::fs::symlink(&base, root.join("up"));
        let root = root.canonicalize().unwrap();
        assert!(!leaves_dir(&root, "/sub/page.html"));
        assert!(!leaves_dir(&root, "/in.html"));
        assert!(!leaves_dir(&root, "/missing.js"));
        assert!(!leaves_dir(&root, "/"));
        assert!(leaves_dir(&root, "/out.txt"));
        assert!(leaves_dir(&root, "/%6Fut.txt"));
        assert!(leaves_dir(&root, "/up/secret.txt"));
        assert!(leaves_dir(&root, "/up/"));
        assert!(leaves_dir(&root, "/sub/../../secret.txt"));
        let _ = std::fs::remove_dir_all(base);
    }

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

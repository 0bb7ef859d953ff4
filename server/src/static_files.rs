//! The static front end: files from `static/`, with cache headers that let a rebuilt page
//! show up on reload while its assets are still cached briefly.

use std::path::Path;

use axum::http::{HeaderValue, Response, header};
use tower_http::services::ServeDir;
use tower_http::services::fs::ServeFileSystemResponseBody;
use tower_http::set_header::SetResponseHeader;

/// Cache policy for HTML (the entry page): always revalidate, so a share link always loads
/// the current page.
pub const HTML_CACHE_CONTROL: &str = "no-cache";
/// Cache policy for every other asset.
pub const ASSET_CACHE_CONTROL: &str = "public, max-age=300";

/// Picks the cache policy from the response's content type (ServeDir has already resolved
/// `/` to `index.html`, so the type is the reliable signal).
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

/// Function type of the cache policy applied to the file service's responses.
pub type CachePolicy = fn(&Response<ServeFileSystemResponseBody>) -> Option<HeaderValue>;

/// The static file service for `dir` (index.html at `/`, types from the file extension),
/// with `Cache-Control` from [`cache_control_for`].
pub fn static_files(dir: &Path) -> SetResponseHeader<ServeDir, CachePolicy> {
    let files = ServeDir::new(dir).append_index_html_on_directories(true);
    SetResponseHeader::if_not_present(
        files,
        header::CACHE_CONTROL,
        cache_control_for::<ServeFileSystemResponseBody> as CachePolicy,
    )
}

/// Checks that `dir` looks like a built front end, with a message that says what to do.
pub fn check_static_dir(dir: &Path) -> Result<(), String> {
    if !dir.is_dir() {
        return Err(format!(
            "static directory {} not found: build the front end into static/ or pass --static-dir DIR",
            dir.display()
        ));
    }
    if !dir.join("index.html").is_file() {
        return Err(format!(
            "{} has no index.html: build the front end into static/ or pass --static-dir DIR",
            dir.display()
        ));
    }
    Ok(())
}

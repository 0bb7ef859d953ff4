//! Extractor: a [`RunSpec`] from the query string (`?damping_ns_per_m=3600&seed=7`).

use axum::extract::{FromRequestParts, Query};
use axum::http::request::Parts;
use hddas_core::{RunSpec, SpecError};

use crate::api_error::ApiError;

/// The run spec named by the request's query string, with the share-link semantics of
/// [`RunSpec::from_link_pairs`]: `v` names the version whose defaults missing fields take
/// (none: version 1), dotted names reach nested parameters, a bad value is refused naming the
/// field.
pub struct SpecQuery(pub RunSpec);

impl<S: Send + Sync> FromRequestParts<S> for SpecQuery {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        let raw = parts.uri.query().unwrap_or_default().to_string();
        let Query(pairs) = Query::<Vec<(String, String)>>::from_request_parts(parts, state)
            .await
            .map_err(|e| SpecError::invalid("(query)", raw, "name=value pairs", e.body_text()))?;
        let spec = RunSpec::from_link_pairs(pairs.iter().map(|(k, v)| (k.as_str(), v.as_str())))?;
        Ok(Self(spec))
    }
}

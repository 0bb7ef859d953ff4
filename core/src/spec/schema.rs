//! `/api/schema`: the published JSON Schema of the run spec.

//! Serde helpers for f64 curves that may hold NaN: written as `null` (as serde_json writes a
//! NaN), read back as NaN.

use serde::{Deserialize, Deserializer};

pub fn vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

pub fn vec_vec<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<Vec<f64>>>, D::Error> {
    Ok(Option::<Vec<Vec<Option<f64>>>>::deserialize(d)?
        .map(|rows| rows.into_iter().map(|r| r.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect()).collect()))
}

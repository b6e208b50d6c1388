//! Figures read back from JSON exactly: a number's text parsed by Rust's `f64` parser, which
//! gives the nearest double, where serde_json's own parsing may miss it by an ulp or more and
//! drift further on each round trip. A row read back from a result file, then a slice file,
//! then the report's own JSON step is then the row that was computed, bit for bit, and a
//! merged report the same as an unsharded one. Only for serde_json (the number's raw text);
//! writing is unchanged (the shortest text that reads back as the same double).

use serde::de::Error;
use serde::{Deserialize, Deserializer};
use serde_json::value::RawValue;

/// An `f64` field.
pub fn f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let raw = Box::<RawValue>::deserialize(d)?;
    parse(raw.get()).map_err(D::Error::custom)
}

/// An `Option<f64>` field (`null`: `None`).
pub fn opt_f64<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    let raw = Box::<RawValue>::deserialize(d)?;
    match raw.get().trim() {
        "null" => Ok(None),
        text => parse(text).map(Some).map_err(D::Error::custom),
    }
}

fn parse(text: &str) -> Result<f64, String> {
    let text = text.trim();
    // JSON numbers only: Rust's parser would also take `inf` or `NaN`.
    if !text.starts_with(|c: char| c == '-' || c.is_ascii_digit()) {
        return Err(format!("expected a number, found `{text}`"));
    }
    text.parse::<f64>()
        .map_err(|e| format!("`{text}` is not a number: {e}"))
}

/// A `BTreeMap<String, f64>` field.
pub fn map_f64<'de, D: Deserializer<'de>>(
    d: D,
) -> Result<std::collections::BTreeMap<String, f64>, D::Error> {
    std::collections::BTreeMap::<String, Box<RawValue>>::deserialize(d)?
        .into_iter()
        .map(|(k, raw)| parse(raw.get()).map(|v| (k, v)))
        .collect::<Result<_, _>>()
        .map_err(D::Error::custom)
}

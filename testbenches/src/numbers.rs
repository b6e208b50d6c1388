//! Number formatting shared by the text outputs (the render summary, the report's tables):
//! thousands separators, fixed decimals of an optional figure, short scientific notation.

/// Thousands separators: 280916 -> "280,916".
pub fn group_digits(n: u64) -> String {
    let digits = n.to_string().into_bytes();
    let groups: Vec<&[u8]> = digits.rchunks(3).rev().collect();
    groups
        .iter()
        .map(|g| String::from_utf8_lossy(g).into_owned())
        .collect::<Vec<_>>()
        .join(",")
}

/// `v` with `digits` decimals; empty for `None`.
pub fn fixed(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(String::new, |v| format!("{v:.digits$}"))
}

/// `v` as `1.23e4` (two decimals); `0` as `0`.
pub fn sci(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.2e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_group_by_thousands() {
        assert_eq!(group_digits(0), "0");
        assert_eq!(group_digits(999), "999");
        assert_eq!(group_digits(1_000), "1,000");
        assert_eq!(group_digits(280_916), "280,916");
        assert_eq!(group_digits(u64::MAX), "18,446,744,073,709,551,615");
    }

    #[test]
    fn fixed_and_sci_cells() {
        assert_eq!(fixed(None, 3), "");
        assert_eq!(fixed(Some(1.23456), 3), "1.235");
        assert_eq!(sci(0.0), "0");
        assert_eq!(sci(12345.0), "1.23e4");
    }
}

//! The algorithms the datapath implements (see [`crate::datapath`] for the sphere's steps and
//! [`crate::datapath::triangle`] for the triangle's): `textbook` is the seed's sphere test and
//! POV-Ray 3.7's triangle test, `robust` the Ray Tracing Gems sphere test and the watertight
//! triangle test (Woop, Benthin and Wald, JCGT 2013). Planes have one test.

use std::fmt;
use std::str::FromStr;

/// Ray-sphere and ray-triangle algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Algorithm {
    /// The seed's sphere test (Ericson 5.3.2, with `c = m·m − r²`); POV-Ray 3.7's triangle.
    Textbook,
    /// Ray Tracing Gems ch. 7: discriminant from the perpendicular distance, `q = −b − sign(b)√Δ`;
    /// the watertight triangle.
    Robust,
}

impl Algorithm {
    /// Both algorithms.
    pub const ALL: [Algorithm; 2] = [Algorithm::Textbook, Algorithm::Robust];

    /// `"textbook"` or `"robust"`.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Textbook => "textbook",
            Algorithm::Robust => "robust",
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An algorithm name that is neither `textbook` nor `robust`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown algorithm `{0}` (expected `textbook` or `robust`)")]
pub struct AlgorithmError(pub String);

impl FromStr for Algorithm {
    type Err = AlgorithmError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "textbook" => Ok(Algorithm::Textbook),
            "robust" => Ok(Algorithm::Robust),
            _ => Err(AlgorithmError(s.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse() {
        assert_eq!("Robust".parse::<Algorithm>().unwrap(), Algorithm::Robust);
        assert_eq!(Algorithm::Textbook.to_string(), "textbook");
        assert!("fast"
            .parse::<Algorithm>()
            .unwrap_err()
            .to_string()
            .contains("fast"));
    }
}

//! The wave centres and frequencies behind `ripples` and `waves` (POV-Ray 3.7's
//! `Initialize_Waves`, controlled by `global_settings { number_of_waves }`, default 10).

use super::noise::{dnoise, PovRand};
use glam::DVec3;
use std::sync::OnceLock;

/// POV-Ray's default `number_of_waves`.
pub const DEFAULT_NUMBER_OF_WAVES: usize = 10;

/// Centres (unit vectors) and relative frequencies of the summed waves.
#[derive(Clone, Debug, PartialEq)]
pub struct WaveSources {
    /// Wave centres: the normalised `dnoise(<i, 0, 0>)`.
    pub centres: Vec<DVec3>,
    /// Relative frequencies in [0.01, 1.01], used by `waves` only.
    pub frequencies: Vec<f64>,
}

impl WaveSources {
    /// The sources for `number_of_waves n` (at least 1).
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        let mut rng = PovRand::new(-560_851_967);
        let mut centres = Vec::with_capacity(n);
        let mut frequencies = Vec::with_capacity(n);
        for i in 0..n {
            let d = dnoise(DVec3::new(i as f64, 0.0, 0.0));
            centres.push(d / d.length());
            frequencies.push(rng.next15() as f64 * 0.000030518509476 + 0.01);
        }
        WaveSources {
            centres,
            frequencies,
        }
    }

    /// The sources for POV-Ray's default of 10 waves, built once.
    pub fn standard() -> &'static WaveSources {
        static STANDARD: OnceLock<WaveSources> = OnceLock::new();
        STANDARD.get_or_init(|| WaveSources::new(DEFAULT_NUMBER_OF_WAVES))
    }

    /// Number of waves.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Whether there are no waves (never true for sources built by [`WaveSources::new`]).
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_sources_are_unit_and_in_range() {
        let s = WaveSources::standard();
        assert_eq!(s.len(), 10);
        for (c, f) in s.centres.iter().zip(&s.frequencies) {
            assert!((c.length() - 1.0).abs() < 1e-12);
            assert!((0.01..=1.01).contains(f));
        }
        assert_eq!(WaveSources::new(3).centres[..], s.centres[..3]);
    }
}

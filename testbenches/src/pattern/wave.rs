//! Wave types and the `frequency`/`phase` step POV-Ray 3.7 applies to a pattern's raw value
//! before the colour-map lookup (`Evaluate_TPat`).

/// The shape a pattern value is passed through (`ramp_wave`, `sine_wave`, ...).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum WaveType {
    /// Identity: 0 to 1, then jump back (the default for most patterns).
    #[default]
    Ramp,
    /// `(1 + sin(2 pi v)) / 2`.
    Sine,
    /// 0 up to 1 at 0.5 and back down (the default for marble, wood and the spirals).
    Triangle,
    /// `|sin(pi v)|`.
    Scallop,
    /// The smooth step `3v^2 - 2v^3`.
    Cubic,
    /// `v^exponent` (`poly_wave exponent`).
    Poly(f64),
}

/// A pattern's `frequency`, `phase` and wave type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveModifiers {
    /// Scale of the value before it is wrapped; 0 leaves the value unwrapped (POV-Ray sets 0 for
    /// checker, brick, hexagon, quilted and image-like patterns).
    pub frequency: f64,
    /// Offset added after scaling.
    pub phase: f64,
    /// The wave shape.
    pub wave: WaveType,
}

impl Default for WaveModifiers {
    fn default() -> Self {
        WaveModifiers {
            frequency: 1.0,
            phase: 0.0,
            wave: WaveType::Ramp,
        }
    }
}

/// A value as POV-Ray stores it: single precision.
#[inline]
pub(crate) fn single(x: f64) -> f64 {
    x as f32 as f64
}

/// POV-Ray's `cycloidal`: `sin(2 pi v)`, with the fraction formed so as to keep large arguments
/// accurate, and odd symmetry for negative arguments.
pub fn cycloidal(v: f64) -> f64 {
    use std::f64::consts::TAU;
    if v >= 0.0 {
        ((v - v.floor()) * 50000.0 / 50000.0 * TAU).sin()
    } else {
        -((-(v + (-v).floor())) * 50000.0 / 50000.0 * TAU).sin()
    }
}

/// POV-Ray's `Triangle_Wave`: 0 at integers, 1 at half-integers, linear between.
pub fn triangle_wave(v: f64) -> f64 {
    let offset = if v >= 0.0 {
        v - v.floor()
    } else {
        v + 1.0 + v.abs().floor()
    };
    if offset >= 0.5 {
        2.0 * (1.0 - offset)
    } else {
        2.0 * offset
    }
}

impl WaveModifiers {
    /// The modifiers with POV-Ray's defaults for a wave type, frequency 1 and phase 0.
    pub fn with_wave(wave: WaveType) -> Self {
        WaveModifiers {
            wave,
            ..Default::default()
        }
    }

    /// Frequency, phase and wave applied to a raw pattern value, as POV-Ray 3.7 does: the scaled
    /// value is wrapped with `fmod(.., 1.00001)` (POV-Ray's constant), negatives are folded into
    /// [0, 1), then the wave shape is applied. Frequency, phase and the poly exponent are rounded
    /// to single precision, the precision POV-Ray keeps them in.
    pub fn apply(&self, raw: f64) -> f64 {
        let frequency = single(self.frequency);
        let mut v = raw;
        if frequency != 0.0 {
            v = (v * frequency + single(self.phase)) % 1.00001;
        }
        if v < 0.0 {
            v -= v.floor();
        }
        match self.wave {
            WaveType::Ramp => v,
            WaveType::Sine => (1.0 + cycloidal(v)) * 0.5,
            WaveType::Triangle => triangle_wave(v),
            WaveType::Scallop => cycloidal(v * 0.5).abs(),
            WaveType::Cubic => v * v * (-2.0 * v + 3.0),
            WaveType::Poly(e) => v.powf(single(e)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_wraps_into_unit_interval() {
        let w = WaveModifiers::default();
        assert_eq!(w.apply(0.25), 0.25);
        assert!((w.apply(1.25) - (1.25 % 1.00001)).abs() < 1e-15);
        assert!((w.apply(-0.25) - 0.75).abs() < 1e-15);
        // Just below 1.00001 survives (POV-Ray's wrap constant is slightly above 1).
        assert_eq!(w.apply(1.0), 1.0);
    }

    #[test]
    fn frequency_and_phase() {
        let w = WaveModifiers {
            frequency: 2.0,
            phase: 0.5,
            wave: WaveType::Ramp,
        };
        assert!((w.apply(0.1) - 0.7).abs() < 1e-12);
        let off = WaveModifiers {
            frequency: 0.0,
            ..Default::default()
        };
        assert_eq!(off.apply(2.0), 2.0);
    }

    #[test]
    fn wave_shapes() {
        let sine = WaveModifiers::with_wave(WaveType::Sine);
        assert!((sine.apply(0.0) - 0.5).abs() < 1e-12);
        assert!((sine.apply(0.25) - 1.0).abs() < 1e-12);
        assert!((sine.apply(0.75) - 0.0).abs() < 1e-12);
        let tri = WaveModifiers::with_wave(WaveType::Triangle);
        assert_eq!(tri.apply(0.25), 0.5);
        assert_eq!(tri.apply(0.5), 1.0);
        assert_eq!(tri.apply(0.75), 0.5);
        let scallop = WaveModifiers::with_wave(WaveType::Scallop);
        assert!((scallop.apply(0.5) - 1.0).abs() < 1e-12);
        let cubic = WaveModifiers::with_wave(WaveType::Cubic);
        assert_eq!(cubic.apply(0.5), 0.5);
        assert_eq!(cubic.apply(0.25), 0.15625);
        let poly = WaveModifiers::with_wave(WaveType::Poly(2.0));
        assert_eq!(poly.apply(0.5), 0.25);
    }

    #[test]
    fn cycloidal_and_triangle_are_odd_and_even() {
        for &v in &[0.1, 0.3, 1.7, 12.2] {
            assert!((cycloidal(-v) + cycloidal(v)).abs() < 1e-9);
            assert!((triangle_wave(-v) - triangle_wave(v)).abs() < 1e-9);
        }
        assert_eq!(triangle_wave(-1.0), 0.0);
    }
}

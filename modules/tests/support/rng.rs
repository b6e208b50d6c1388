//! The tests' one random generator: PCG64 (`rand_pcg`), seeded. A test that draws from it
//! names the seed in its failure messages ([`Rng::seed`]).

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// A seeded PCG64 with the draws the tests use.
pub struct Rng {
    seed: u64,
    g: Pcg64,
}

#[allow(dead_code)] // each test binary uses some of the draws
impl Rng {
    /// The generator for `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng {
            seed,
            g: Pcg64::seed_from_u64(seed),
        }
    }

    /// The seed it was made from.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.g.random::<f64>()
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in `0..n`.
    pub fn below(&mut self, n: u64) -> u64 {
        self.g.random_range(0..n)
    }

    /// Each coordinate uniform in [-r, r).
    pub fn vec(&mut self, r: f64) -> DVec3 {
        DVec3::new(self.range(-r, r), self.range(-r, r), self.range(-r, r))
    }

    /// A random unit vector (uniform on the sphere).
    pub fn dir(&mut self) -> DVec3 {
        loop {
            let v = self.vec(1.0);
            let l = v.length_squared();
            if l > 1e-6 && l <= 1.0 {
                return v / l.sqrt();
            }
        }
    }
}

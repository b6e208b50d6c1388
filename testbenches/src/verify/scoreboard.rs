//! The scoreboard: every answer of the timed model compared bit-exactly with the untimed
//! golden model of the same design (same format, algorithm, tolerance): object id, the bits
//! of the depth and of the point, the shape tag, and the datapath's exception counters.
//! Accuracy against the one `f64` reference ([`SoftwareIntersector::new`]: POV-Ray 3.7's
//! sphere test, [`modules::datapath::REFERENCE_ALGORITHM`], whatever algorithm the design
//! runs) is measured separately ([`Accuracy`]): that is the format's error, not a bug.
//!
//! ```
//! use glam::DVec3;
//! use modules::accel::{AccelConfig, Accelerator, Design};
//! use modules::geom::{Ray, Shape};
//! use testbenches::verify::scoreboard::{bit_mismatch, Scoreboard};
//!
//! let scene = [Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 }];
//! let config = AccelConfig::new(Design::seed_parallel());
//! let mut dut = Accelerator::elaborate(config.clone(), &scene).unwrap();
//! let mut sb = Scoreboard::new(&config, &scene).unwrap();
//! let rays = [Ray::new(DVec3::ZERO, DVec3::Z)];
//! let want = sb.golden(&rays).unwrap();
//! let got = dut.find_intersections(&rays).unwrap();
//! assert_eq!(bit_mismatch(got[0], want[0]), None);
//! sb.measure(&rays[0], want[0]);
//! assert_eq!(sb.accuracy().same_object, 1);
//! ```

use modules::accel::{AccelConfig, Accelerator, BestHit, ElabError, Fidelity, RunError};
use modules::datapath::Counters;
use modules::geom::{Ray, Shape};

use crate::render::{Intersector, SoftwareIntersector};

/// The golden model, the `f64` reference and the accuracy figures.
pub struct Scoreboard {
    golden: Accelerator,
    reference: SoftwareIntersector,
    accuracy: Accuracy,
}

/// The golden model's answers against the `f64` reference.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Accuracy {
    /// Rays measured.
    pub rays: u64,
    /// Rays with the reference's object (or both missing).
    pub same_object: u64,
    /// Rays hit in one and missed in the other, or hitting another object.
    pub other_object: u64,
    /// Largest `|t - t_ref|` where both hit the same object.
    pub max_depth_error: f64,
    /// Sum of `|t - t_ref|` over those rays.
    pub sum_depth_error: f64,
}

impl Accuracy {
    /// Add `o`'s rays.
    pub fn add(&mut self, o: &Accuracy) {
        self.rays += o.rays;
        self.same_object += o.same_object;
        self.other_object += o.other_object;
        self.max_depth_error = self.max_depth_error.max(o.max_depth_error);
        self.sum_depth_error += o.sum_depth_error;
    }
    /// Mean `|t - t_ref|` over rays hitting the same object.
    pub fn mean_depth_error(&self) -> f64 {
        if self.same_object == 0 {
            0.0
        } else {
            self.sum_depth_error / self.same_object as f64
        }
    }
}

/// How `got` differs from `want` bit for bit, if it does.
pub fn bit_mismatch(got: Option<BestHit>, want: Option<BestHit>) -> Option<String> {
    let show = |b: Option<BestHit>| match b {
        None => "a miss".to_string(),
        Some(b) => format!(
            "object {} t {:?} (bits {:#018x}) point {:?} {}",
            b.object,
            b.hit.t,
            b.hit.t.to_bits(),
            b.hit.point.to_array(),
            b.hit.shape.name()
        ),
    };
    let same = match (got, want) {
        (None, None) => true,
        (Some(g), Some(w)) => {
            g.object == w.object
                && g.hit.t.to_bits() == w.hit.t.to_bits()
                && g.hit.shape == w.hit.shape
                && g.hit
                    .point
                    .to_array()
                    .iter()
                    .zip(w.hit.point.to_array())
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        }
        _ => false,
    };
    (!same).then(|| {
        format!(
            "the model answered {}, the golden model {}",
            show(got),
            show(want)
        )
    })
}

/// How two counter sets differ, if they do.
pub fn counters_mismatch(got: Counters, want: Counters) -> Option<String> {
    (got != want).then(|| format!("the model counted {got}, the golden model {want}"))
}

impl Scoreboard {
    /// The golden model of `config`'s design (untimed, no fault or mutant) for `objects`.
    pub fn new(config: &AccelConfig, objects: &[Shape]) -> Result<Scoreboard, ElabError> {
        let golden = Accelerator::elaborate(
            AccelConfig {
                fidelity: Fidelity::Untimed,
                fault: None,
                trace_rays: None,
                ..config.clone()
            },
            objects,
        )?;
        let mut reference = SoftwareIntersector::new();
        reference.load(objects).map_err(ElabError::Load)?;
        Ok(Scoreboard {
            golden,
            reference,
            accuracy: Accuracy::default(),
        })
    }
    /// Load another scene into the golden model and the reference.
    pub fn load_scene(&mut self, objects: &[Shape]) -> Result<(), ElabError> {
        self.golden.load_scene(objects)?;
        self.reference.load(objects).map_err(ElabError::Load)
    }
    /// The golden answers.
    pub fn golden(&mut self, rays: &[Ray]) -> Result<Vec<Option<BestHit>>, RunError> {
        self.golden.find_intersections(rays)
    }
    /// The golden answers of shadow rays, each with its depth bound
    /// ([`Accelerator::find_shadow_intersections`]).
    pub fn golden_shadow(
        &mut self,
        rays: &[Ray],
        t_max: &[f64],
    ) -> Result<Vec<Option<BestHit>>, RunError> {
        self.golden.find_shadow_intersections(rays, t_max)
    }
    /// The `f64` reference's nearest hit of `ray` in the loaded scene.
    pub fn reference_nearest(&mut self, ray: &Ray) -> Option<BestHit> {
        self.reference.find_intersections(std::slice::from_ref(ray))[0]
    }
    /// The golden model's counters so far (loads included).
    pub fn counters(&self) -> Counters {
        self.golden.stats().counters
    }
    /// The golden model itself.
    pub fn model(&self) -> &Accelerator {
        &self.golden
    }
    /// Measure the golden answer `want` of `ray` (in the loaded scene) against the `f64`
    /// reference's.
    pub fn measure(&mut self, ray: &Ray, want: Option<BestHit>) {
        let best = self.reference.find_intersections(std::slice::from_ref(ray))[0];
        let a = &mut self.accuracy;
        a.rays += 1;
        match (want, best) {
            (None, None) => a.same_object += 1,
            (Some(w), Some(r)) if w.object == r.object => {
                a.same_object += 1;
                let e = (w.hit.t - r.hit.t).abs();
                a.max_depth_error = a.max_depth_error.max(e);
                a.sum_depth_error += e;
            }
            _ => a.other_object += 1,
        }
    }
    /// The accuracy so far.
    pub fn accuracy(&self) -> Accuracy {
        self.accuracy
    }
}

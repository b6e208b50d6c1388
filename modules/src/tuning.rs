//! Per-signal word lengths: the intersect test with a fixed-point format per signal group,
//! what it costs, and the range analysis that sizes the integer bits (`rtaccel tune` searches
//! the fraction bits; docs/tuning.md).
//!
//! - [`crate::arith::signals`]: the groups ([`Signal`]), a format per group ([`SignalFormats`]), the
//!   `tuned.toml` file ([`TunedFormat`], [`parse_tuned`]).
//! - [`crate::datapath::mixed`]: the bit-true datapath with those formats ([`MixedDatapath`]), exceptions
//!   counted per group ([`SignalCounters`]); a uniform description is the uniform datapath.
//! - [`cost`]: DSP slices, LUTs and flip-flops of a design from each unit's operand widths.
//! - [`ranges`]: observed and static ranges per group, integer bits with a one-bit margin.
//! - [`report`](mod@report): one test with a description, as `rtaccel intersect` prints it.
//!
//! ```
//! use glam::DVec3;
//! use modules::format::FixedFormat;
//! use modules::geom::{Ray, Shape};
//! use modules::tuning::{MixedDatapath, Signal, SignalCounters, SignalFormat, SignalFormats};
//! use modules::Algorithm;
//!
//! let mut f = SignalFormats::uniform(FixedFormat::Q16_16);
//! f.set(Signal::Dir, SignalFormat::new(2, 16).unwrap());
//! let dp = MixedDatapath::new(f, Algorithm::Robust);
//! let mut c = SignalCounters::default();
//! let ray = dp.load_ray(&Ray::new(DVec3::ZERO, DVec3::Z), &mut c);
//! let ball = dp.load_shape(&Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 }, &mut c);
//! assert_eq!(dp.intersect(&ray, &ball, &mut c).unwrap().t, 8.0);
//! assert!(!c.total().any());
//! ```

pub mod cost;
pub mod ranges;
pub mod report;

pub use crate::arith::signals::{
    parse_tuned, read_tuned, Signal, SignalFormat, SignalFormatError, SignalFormats, SignalUnit,
    TunedFileError, TunedFormat, SIGNALS,
};
pub use crate::datapath::mixed::{
    MixedCamera, MixedDatapath, MixedRay, MixedShape, MixedSlab, SignalCounters,
};
pub use cost::{format_resources, tuned_resources, tuned_units, uniform_resources, UnitCost};
pub use ranges::{int_bits, static_bounds, Ranges};
pub use report::tuned_intersect_report;

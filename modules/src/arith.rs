//! The datapath's arithmetic, below the intersect test: number formats ([`format`](mod@format)), one
//! checked [`scalar::Scalar`] implementation per format ([`scalar`]), the exception counts
//! every operation updates ([`counters`]) and the bit-true units with their timing
//! ([`units`]); deliberate bugs for mutation testing ([`mutation`]); a format per signal group of the intersect test ([`signals`]). Nothing here knows of rays or shapes beyond the shape list `auto` reads.

pub mod counters;
pub mod format;
pub mod mutation;
pub mod resources;
pub mod scalar;
pub mod signals;
pub mod units;

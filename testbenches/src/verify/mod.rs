//! Verification: testbench processes in the simulation, monitors on the trace, protocol
//! checks, a scoreboard against the untimed golden model, functional coverage,
//! constrained-random stimulus, and the regression `rtaccel verify` runs (docs/verification.md).
//!
//! - [`monitor`]: callbacks and streams by hierarchical name, with simulated time.
//! - [`checks`]: the protocol checks, as monitors.
//! - [`scoreboard`]: bit-exact comparison with the golden model; accuracy against `f64`.
//! - [`exact`]: the exact reference (every operation exact, rounded by the format's rule).
//! - [`coverage`]: bins, the table, JSON.
//! - [`random`]: seeded scene and ray generators, [`random::Constraints`].
//! - [`reach`]: the bins of a design no legal input reaches, and why.
//! - [`regression`]: all of them together, [`regression::run`]; [`traversal`] and
//!   [`traversal_checks`]: the regression, checks and coverage of a design with a BVH
//!   traversal unit.
//!
//! The testbench's own processes drive the accelerator through
//! `modules::accel::Accelerator::host_port` and run with `Accelerator::run_processes`;
//! `modules::accel::Mutant` puts a deliberate bug in the model to show the checks catch it.

pub mod checks;
pub mod coverage;
pub mod exact;
pub mod monitor;
pub mod random;
pub mod reach;
pub mod regression;
pub mod scoreboard;
pub mod traversal;
pub mod traversal_checks;

pub use checks::{ProtocolChecks, Violation};
pub use coverage::Coverage;
pub use monitor::Monitors;
pub use random::{Constraints, Stimulus};
pub use regression::{run, Failure, VerifyConfig, VerifyError, VerifyReport};
pub use scoreboard::Scoreboard;

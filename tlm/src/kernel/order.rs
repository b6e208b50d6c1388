//! [`DeltaOrder`]: which of two orders the processes of one delta cycle run in.

/// The order in which the processes made runnable for one delta cycle run, and channel
/// updates are applied. IEEE 1666 leaves it to the implementation; the crate's scheduling
/// contract states both (see the crate docs). Cycle counts of a model whose behaviour does
/// not depend on it (every `modules` fidelity) are the same in either.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum DeltaOrder {
    /// Updates in request order; delta notifications trigger in the order they were made,
    /// a FIFO's wake-up of a blocked peer being one, made at the read or write. The default:
    /// the fastest (no ordering state per FIFO access).
    #[default]
    AsMade,
    /// The reference implementation's (Accellera SystemC): updates the last requested
    /// first, a FIFO's wake-ups made by its update; delta notifications trigger the last
    /// made first; a cancelled delta notification's place taken by the last one. Its
    /// regression logs are reproduced in this order (the conformance tests run in it); it
    /// costs a stamp per FIFO access and phase and a key per wake-up (`BENCHMARKS.md`).
    Reference,
}

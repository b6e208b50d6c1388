//! What travels through the pipeline's FIFOs.

/// A test entering stage 1: its number, the ray's slot in the ray registers, the cache slot.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TestIn {
    pub test: u64,
    pub ray_slot: u32,
    pub cache_slot: u32,
}

/// A test in stages 2-5: its number (its datapath result, computed once at stage 1, waits in
/// the result registers under that number) and timing state. Small and `Copy`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tok {
    pub test: u64,
    /// Cycle its current results are ready.
    pub ready: u64,
    /// Units whose results it still holds.
    pub used: u32,
    pub path: u8,
    pub miss_at: u8,
}

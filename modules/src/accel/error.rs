//! Why elaboration ([`ElabError`]) or a batch ([`RunError`]) failed.

use tlm::SimError;

use crate::arith::format::FormatError;
use crate::geom::ShapeTag;

use super::design::Design;
use super::microarch::Device;

/// Why elaboration failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ElabError {
    /// More objects than ObjectCache slots.
    #[error(
        "the scene has {objects} objects but the ObjectCache has {capacity} slots; \
         raise the limit with AccelConfig::cache_capacity (--cache-capacity {objects})"
    )]
    TooManyObjects {
        /// Objects in the scene.
        objects: usize,
        /// Slots.
        capacity: usize,
    },
    /// More unbounded objects (planes) than the traversal unit's registers.
    #[error(
        "the scene has {objects} unbounded objects (planes) but the traversal unit holds \
         {slots} (traversal.unbounded_slots in the design file)"
    )]
    TooManyUnbounded {
        /// Unbounded objects in the scene.
        objects: usize,
        /// The design's `unbounded_slots`.
        slots: usize,
    },
    /// The design's DSP slices, LUTs or flip-flops exceed its device.
    #[error(
        "{} (set AccelConfig::check_device = false to simulate it anyway)",
        does_not_fit(*preset, *multipliers, resources, device)
    )]
    DoesNotFit {
        /// The design (a shipped preset or a design file).
        preset: Design,
        /// Multipliers instantiated.
        multipliers: u32,
        /// DSP slices, LUTs and flip-flops needed.
        resources: crate::arith::resources::Resources,
        /// The device.
        device: Device,
    },
    /// `auto` could not pick a format.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// A new scene needs a shape path the elaboration did not instantiate.
    #[error(
        "the new scene has a {} but this accelerator was elaborated without a {} path; \
         elaborate again for this scene",
        .0.name(),
        .0.name()
    )]
    MissingPath(ShapeTag),
    /// The scene needs a shape path the design binds no units for (a design may leave out
    /// the triangle path).
    #[error(
        "design `{design}` has no units for the {} path (bind every `{}.*` operation to a unit)",
        .path.name(),
        .path.name()
    )]
    NoUnitsFor {
        /// The design's name.
        design: String,
        /// The path.
        path: ShapeTag,
    },
    /// A fault names no unit or FIFO of the elaboration.
    #[error(
        "fault injection names `{name}`, which is not in this elaboration (one of: {})",
        available.join(", ")
    )]
    UnknownFaultTarget {
        /// The name given.
        name: String,
        /// The names available.
        available: Vec<String>,
    },
    /// A configuration value out of range.
    #[error("{0}")]
    Config(String),
    /// Loading the scene did not finish.
    #[error("loading the scene failed: {0}")]
    Load(String),
}

/// Why a batch failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RunError {
    /// The kernel's error (a deadlock names every blocked process and what it waits on).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The model broke an invariant (a result matched to the wrong IdFifo entry).
    #[error("model error: {0}")]
    Model(String),
    /// Primary rays asked of a design that does not generate them, or a row out of the image.
    #[error("ray generation on the accelerator: {0}")]
    RayGeneration(String),
    /// Too many rays in one batch (ids are 32-bit in the link messages).
    #[error("a batch of {0} rays is too large")]
    TooManyRays(usize),
}

/// What does not fit: the design, its units' resources and the device's.
pub fn does_not_fit(
    preset: Design,
    multipliers: u32,
    resources: &crate::arith::resources::Resources,
    device: &Device,
) -> String {
    format!(
        "preset {preset} does not fit the {}: its units ({multipliers} multipliers) need {} {} \
         slices, {} LUTs and {} flip-flops, the device has {}, {} and {}",
        device.name,
        resources.dsp,
        device.dsp_kind,
        resources.luts,
        resources.flip_flops,
        device.dsp_slices,
        device.luts,
        device.flip_flops
    )
}

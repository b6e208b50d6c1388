//! What the triangle path asks of an elaboration: a design with units for its operations
//! (they are optional in a design file). Any format will do: one format, or one per signal
//! group ([`crate::datapath::mixed`]).

use crate::arith::signals::TunedFormat;
use crate::geom::{Paths, ShapeTag};

use super::config::AccelConfig;
use super::error::ElabError;

/// `Ok` unless `paths` has triangles that `config`'s design cannot test (every format can).
pub(crate) fn triangle_path_supported(
    config: &AccelConfig,
    _format: TunedFormat,
    paths: Paths,
) -> Result<(), ElabError> {
    if !paths.has(ShapeTag::Triangle) {
        return Ok(());
    }
    if !config.preset.spec().has_path(ShapeTag::Triangle) {
        return Err(ElabError::NoUnitsFor {
            design: config.preset.name().to_string(),
            path: ShapeTag::Triangle,
        });
    }
    Ok(())
}

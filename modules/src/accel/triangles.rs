//! What the triangle path asks of an elaboration: a design with units for its operations
//! (they are optional in a design file) and one format (triangles are not modeled per signal
//! group, see [`crate::datapath::mixed`]).

use crate::arith::signals::TunedFormat;
use crate::geom::{Paths, ShapeTag};

use super::config::AccelConfig;
use super::error::ElabError;

/// `Ok` unless `paths` has triangles that `config`'s design or `format` cannot test.
pub(crate) fn triangle_path_supported(
    config: &AccelConfig,
    format: TunedFormat,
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
    if let TunedFormat::Signals(_) = format {
        return Err(ElabError::Config(
            "triangles are modeled in one format (f64, f32, qI.F), not per signal group".into(),
        ));
    }
    Ok(())
}

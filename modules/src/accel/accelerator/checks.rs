//! What a configuration must satisfy before anything is elaborated: the window, the
//! ObjectCache and IdFifo sizes, the objects against the cache, and where fault injection is
//! modeled.

use crate::accel::config::{AccelConfig, Fault, Fidelity};
use crate::accel::error::ElabError;
use crate::accel::mutant::MutantTarget;

/// Checks `config` for a scene of `objects` objects.
pub(super) fn check_config(config: &AccelConfig, objects: usize) -> Result<(), ElabError> {
    if config.rays_in_flight == 0 {
        return Err(ElabError::Config(
            "rays_in_flight must be at least 1".into(),
        ));
    }
    if config.cache_capacity == 0 {
        return Err(ElabError::Config(
            "cache_capacity must be at least 1".into(),
        ));
    }
    if let Some(d) = config.id_fifo_capacity {
        if d == 0 || d > 1 << 20 {
            return Err(ElabError::Config(format!(
                "id_fifo_capacity must be between 1 and {} (got {d})",
                1 << 20
            )));
        }
    }
    let traversal = config.preset.traversal.is_some();
    if !traversal && objects > config.cache_capacity {
        return Err(ElabError::TooManyObjects {
            objects,
            capacity: config.cache_capacity,
        });
    }
    if let Some(Fault::Mutant(m)) = &config.fault {
        if m.target() == MutantTarget::Arithmetic || !m.applies_to(config.preset) {
            return Err(ElabError::Config(format!(
                "mutant {m} is not a fault of design {}: {}",
                config.preset.name(),
                if m.target() == MutantTarget::Arithmetic {
                    "it is switched on in the arithmetic (modules::arith::mutation)"
                } else {
                    "it changes a unit the design does not have"
                }
            )));
        }
    } else if traversal && config.fault.is_some() {
        return Err(ElabError::Config(
            "fault injection is modeled on the ObjectCache designs, not the traversal unit".into(),
        ));
    }
    if config.fault.is_some() && config.fidelity != Fidelity::At {
        return Err(ElabError::Config(
            "fault injection needs the `at` fidelity".into(),
        ));
    }
    Ok(())
}

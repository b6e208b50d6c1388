//! Scenes: a documented subset of POV-Ray 3.7's scene description language (`scenes/README.md`).
//!
//! Parsing is two steps, as smoltcp splits a raw packet view from its validated `Repr`: the parser
//! builds raw records that keep the source span of every value, and [`validate`](self) turns them
//! into a [`Scene`] whose invariants hold (finite numbers, radius > 0, unit plane normals, a camera
//! whose location differs from its `look_at`). Anything outside the subset is an error that names
//! the construct, with file, line, column and a caret snippet ([`miette`]).
//!
//! ```
//! use testbenches::scene::parse_str;
//! let scene = parse_str("demo.pov", r#"
//!     #version 3.7;
//!     global_settings { assumed_gamma 1.0 }
//!     #declare R = 0.5;
//!     camera { location <0, 1, -3> look_at <0, 0, 0> }
//!     light_source { <2, 4, -3> color rgb <1, 1, 1> }
//!     sphere { <0, 0, 0>, R*2 pigment { color rgb <1, 0, 0> } }
//!     plane { y, -1 pigment { color rgb 0.8 } }
//! "#).unwrap();
//! assert_eq!(scene.objects.len(), 2);
//!
//! let err = parse_str("bad.pov", "box { <0,0,0>, <1,1,1> }").unwrap_err();
//! assert!(err.to_string().starts_with("bad.pov:1:1: unsupported construct `box`"));
//! ```

mod cursor;
mod description;
mod error;
mod expr;
mod keywords;
mod lexer;
mod parser;
mod raw;
mod validate;

use std::path::Path;

pub use description::{Camera, Finish, Light, Object, Rgb, Scene, SceneNeeds};
use error::Source;
pub use error::{ErrorKind, LocatedError, SceneError, Span};

/// Parses scene text; `name` is used in error messages.
pub fn parse_str(name: &str, text: &str) -> Result<Scene, SceneError> {
    let source = Source { name, text };
    let raw = parser::parse(&source)?;
    validate::validate(&source, raw)
}

/// Reads and parses a scene file.
pub fn parse_file(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| SceneError::Io {
        path: name.clone(),
        reason: e.to_string(),
    })?;
    let text = String::from_utf8(bytes).map_err(|e| SceneError::Io {
        path: name.clone(),
        reason: format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })?;
    parse_str(&name, &text)
}

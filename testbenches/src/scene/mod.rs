//! Scenes: POV-Ray 3.7's scene description language (`scenes/README.md`).
//!
//! As in POV-Ray, directives act while tokens are read (`input`, `directive`): `#include`
//! finds files where POV-Ray does ([`ParseOptions`]), `#macro` bodies and `#while`/`#for`
//! loops are read again from their tokens, `#if`/`#switch` skip what they do not take.
//! Expressions (`expr`, `builtins`) have POV-Ray's types and promotion rules and its random
//! generator. Statements (`statement`, `object`, `material`, `settings`) build the scene: a
//! top-level sphere or plane is an [`Object`] the accelerator tests, every other shape a
//! [`HostObject`] tested on the host. Anything not implemented is an error that names the
//! construct, with file, line, column and a caret snippet ([`miette`]); `--stand-in` renders
//! listed appearance features with a documented stand-in instead.
//!
//! ```
//! use testbenches::scene::parse_str;
//! let scene = parse_str("demo.pov", r#"
//!     #version 3.7;
//!     global_settings { assumed_gamma 1.0 }
//!     #declare R = 0.5;
//!     #macro Ball(P) sphere { P, R pigment { color rgb <1, 0, 0> } } #end
//!     camera { location <0, 1, -3> look_at <0, 0, 0> }
//!     light_source { <2, 4, -3> color rgb <1, 1, 1> }
//!     #for (I, 0, 2) Ball(<I, 0, 0>) #end
//!     plane { y, -1 pigment { checker color rgb 1 color rgb 0 } }
//!     box { -1, 1 translate 3*z }
//! "#).unwrap();
//! assert_eq!(scene.objects.len(), 4); // three spheres and the plane: the accelerator's
//! assert_eq!(scene.host_objects.len(), 1); // the box: the host's
//!
//! let err = parse_str("bad.pov", "julia_fractal { <0.4, 0, 0, 0> }").unwrap_err();
//! assert!(err.to_string().starts_with("bad.pov:1:1: unsupported construct `julia_fractal`"));
//! ```

mod builtins;
mod description;
mod directive;
mod error;
mod expr;
mod input;
mod keywords;
mod lexer;
mod library;
mod material;
mod mesh;
mod object;
mod objects;
mod parsed;
mod parser;
mod settings;
mod shapes_more;
mod statement;
mod value;

use std::collections::HashMap;
use std::path::Path;
use std::rc::Rc;
use std::sync::Arc;

pub use description::{
    AreaLight, Camera, Color5, ColorMapDef, Finish, Fog, HostObject, Interior, Light, LightKind,
    NormalDef, Object, ObjectFlags, Objects, PatternDef, PigmentDef, Projection, Rgb, Scene,
    SceneNeeds, TextureDef,
};
pub use error::{ErrorKind, LocatedError, SceneError, Span};
pub use mesh::{MeshBuilder, TriangleMesh};
pub use objects::{Entry, MeshObject};
pub use parser::{ParseOptions, DEFAULT_MAX_TOKENS};

use error::{SourceFile, Sources};
use lexer::tokenize;
use library::Library;
use parser::{Defaults, Frame, FrameKind, Parser};

/// Stack size of the thread a parse runs on: deep macro recursion and nesting stay within it
/// (the parser's own limits stop a scene long before).
const PARSE_STACK_BYTES: usize = 256 << 20;

/// Parses scene text with the default options; `name` is used in error messages and include
/// files are searched in the current folder and POV-Ray's configured library paths.
pub fn parse_str(name: &str, text: &str) -> Result<Scene, SceneError> {
    parse_str_with(name, text, None, &ParseOptions::default())
}

/// Parses scene text; `dir` is the scene's folder (searched first for include files).
pub fn parse_str_with(
    name: &str,
    text: &str,
    dir: Option<&Path>,
    opts: &ParseOptions,
) -> Result<Scene, SceneError> {
    let (name, text, opts) = (name.to_string(), text.to_string(), opts.clone());
    let dir = dir.map(Path::to_path_buf);
    let run = move || parse_on_this_thread(&name, &text, dir.as_deref(), opts);
    match std::thread::Builder::new()
        .name("scene-parser".into())
        .stack_size(PARSE_STACK_BYTES)
        .spawn(run)
    {
        Ok(h) => h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
        Err(e) => Err(SceneError::Io {
            path: "<parser thread>".into(),
            reason: e.to_string(),
        }),
    }
}

fn parse_on_this_thread(
    name: &str,
    text: &str,
    dir: Option<&Path>,
    opts: ParseOptions,
) -> Result<Scene, SceneError> {
    let mut sources = Sources::default();
    sources.files.push(SourceFile {
        name: name.to_string(),
        text: Arc::from(text),
    });
    let toks = tokenize(0, text)
        .map_err(|(kind, msg, span, label)| sources.error(kind, msg, span, label, None))?;
    let library = Library::new(
        Some(dir.unwrap_or(Path::new("."))),
        &opts.library_paths,
        opts.povray_ini,
    );
    let mut p = Parser {
        sources,
        library,
        token_cache: HashMap::new(),
        frames: vec![Frame {
            tokens: Rc::new(toks),
            pos: 0,
            kind: FrameKind::Scene,
        }],
        conds: Vec::new(),
        cond_frames: Vec::new(),
        pushback: Vec::new(),
        symbols: vec![HashMap::new()],
        opts,
        rand_streams: Vec::new(),
        version: 3.7,
        version_set: false,
        defaults: Defaults::default(),
        tokens_read: 0,
        depth: 0,
        in_vector: 0,
        stand_ins: Vec::new(),
        last_span: Span::new(0, 0, 0),
        assumed_gamma: None,
        declaring: Vec::new(),
        taint: HashMap::new(),
    };
    let collected = p.statements()?;
    p.assemble(name.to_string(), collected)
}

/// Reads and parses a scene file with the default options.
pub fn parse_file(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
    parse_file_with(path, &ParseOptions::default())
}

/// Reads and parses a scene file; include files are searched in its folder first.
pub fn parse_file_with(path: impl AsRef<Path>, opts: &ParseOptions) -> Result<Scene, SceneError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| SceneError::Io {
        path: name.clone(),
        reason: e.to_string(),
    })?;
    // POV-Ray's own sample scenes hold a few Latin-1 bytes in comments: read them as such.
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => e.into_bytes().iter().map(|&b| b as char).collect(),
    };
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    parse_str_with(&name, &text, Some(dir.unwrap_or(Path::new("."))), opts)
}

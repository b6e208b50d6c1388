//! PLY through the `ply-rs-bw` crate: its header parser, then its element readers one element
//! at a time (a line of an ASCII file, the bytes of a binary one), so each vertex and face is
//! located (its line, or its byte offset) and nothing is kept for a declared count before the
//! data is there. Before any element is read, the header's counts are checked against the
//! bytes left in the file (each element takes at least a byte per scalar in binary, two
//! characters per property in ASCII). The `vertex` element's `x`, `y`, `z` (and its normal
//! `nx`, `ny`, `nz` when it has one) and the `face` element's `vertex_indices` (or
//! `vertex_index`) are read; other elements and properties are read past.

use std::io::{BufRead, Read};

use glam::DVec3;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, Header, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};

use super::{Location, Mesh, MeshError, Polygons};

/// A vertex as the reader fills it.
#[derive(Default)]
struct Vertex {
    xyz: [Option<f64>; 3],
    normal: [Option<f64>; 3],
}

impl Vertex {
    fn set(&mut self, name: &str, v: f64) -> PropertyAccessResult {
        match name {
            "x" => self.xyz[0] = Some(v),
            "y" => self.xyz[1] = Some(v),
            "z" => self.xyz[2] = Some(v),
            "nx" => self.normal[0] = Some(v),
            "ny" => self.normal[1] = Some(v),
            "nz" => self.normal[2] = Some(v),
            _ => return PropertyAccessResult::Ignored,
        }
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Vertex::default()
    }
    fn set_char(&mut self, n: &str, v: i8) -> PropertyAccessResult {
        self.set(n, f64::from(v))
    }
    fn set_uchar(&mut self, n: &str, v: u8) -> PropertyAccessResult {
        self.set(n, f64::from(v))
    }
    fn set_short(&mut self, n: &str, v: i16) -> PropertyAccessResult {
        self.set(n, f64::from(v))
    }
    fn set_ushort(&mut self, n: &str, v: u16) -> PropertyAccessResult {
        self.set(n, f64::from(v))
    }
    fn set_int(&mut self, n: &str, v: i32) -> PropertyAccessResult {
        self.set(n, f64::from(v))
    }
    fn set_uint(&mut self, n: &str, v: u32) -> PropertyAccessResult {
        self.set(n, f64::from(v))
    }
    fn set_float(&mut self, n: &str, v: f32) -> PropertyAccessResult {
        self.set(n, f64::from(v))
    }
    fn set_double(&mut self, n: &str, v: f64) -> PropertyAccessResult {
        self.set(n, v)
    }
}

/// A face as the reader fills it: its vertex indices, or a negative one.
#[derive(Default)]
struct Face {
    indices: Option<Vec<i64>>,
}

fn is_index_list(name: &str) -> bool {
    name == "vertex_indices" || name == "vertex_index"
}

impl Face {
    fn set<T: Copy + Into<i64>>(&mut self, name: &str, v: &[T]) -> PropertyAccessResult {
        if !is_index_list(name) {
            return PropertyAccessResult::Ignored;
        }
        self.indices = Some(v.iter().map(|&i| i.into()).collect());
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for Face {
    fn new() -> Self {
        Face::default()
    }
    fn set_list_char(&mut self, n: &str, v: Vec<i8>) -> PropertyAccessResult {
        self.set(n, &v)
    }
    fn set_list_uchar(&mut self, n: &str, v: Vec<u8>) -> PropertyAccessResult {
        self.set(n, &v)
    }
    fn set_list_short(&mut self, n: &str, v: Vec<i16>) -> PropertyAccessResult {
        self.set(n, &v)
    }
    fn set_list_ushort(&mut self, n: &str, v: Vec<u16>) -> PropertyAccessResult {
        self.set(n, &v)
    }
    fn set_list_int(&mut self, n: &str, v: Vec<i32>) -> PropertyAccessResult {
        self.set(n, &v)
    }
    fn set_list_uint(&mut self, n: &str, v: Vec<u32>) -> PropertyAccessResult {
        self.set(n, &v)
    }
    fn set_list_float(&mut self, n: &str, _: Vec<f32>) -> PropertyAccessResult {
        if is_index_list(n) {
            PropertyAccessResult::UnsupportedType
        } else {
            PropertyAccessResult::Ignored
        }
    }
    fn set_list_double(&mut self, n: &str, _: Vec<f64>) -> PropertyAccessResult {
        self.set_list_float(n, Vec::new())
    }
}

/// An element read past.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

/// The file as the parser reads it, counting the bytes it consumed.
struct Tracked<R> {
    inner: R,
    pos: u64,
}

impl<R: BufRead> Read for Tracked<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.pos += n as u64;
        Ok(n)
    }
}

impl<R: BufRead> BufRead for Tracked<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        self.inner.fill_buf()
    }
    fn consume(&mut self, amt: usize) {
        self.pos += amt as u64;
        self.inner.consume(amt);
    }
}

fn scalar_bytes(t: &ScalarType) -> u64 {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// The fewest bytes one element of `e` takes.
fn min_element_bytes(e: &ElementDef, encoding: Encoding) -> u64 {
    match encoding {
        // A token and a separator per property, or the line's end for none.
        Encoding::Ascii => (2 * e.properties.len() as u64).max(1),
        _ => e
            .properties
            .values()
            .map(|p| match &p.data_type {
                PropertyType::Scalar(t) => scalar_bytes(t),
                // An empty list is its count alone.
                PropertyType::List(count, _) => scalar_bytes(count),
            })
            .sum(),
    }
}

pub(super) fn read<R: BufRead>(file: &str, source: R, size: u64) -> Result<Mesh, MeshError> {
    let err = |at: Option<Location>, message: String| MeshError {
        file: file.to_string(),
        at,
        message,
    };
    let mut reader = Reader::new(Tracked {
        inner: source,
        pos: 0,
    });
    let header: Header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| {
            err(
                e.line().map(|l| Location::Line(l as u64)),
                if e.to_string().contains("Couldn't parse line") {
                    "not a PLY header line (ply, format, comment, obj_info, element, property or \
                 end_header)"
                        .to_string()
                } else {
                    format!("PLY header: {}", first_line(&e.to_string()))
                },
            )
        })?;
    let header_bytes = reader.get_ref().pos;
    // The reader stands on the line after `end_header`.
    let header_lines = (reader.line() as u64).saturating_sub(1);
    let kind = match header.encoding {
        Encoding::Ascii => "PLY ascii",
        Encoding::BinaryLittleEndian => "PLY binary little endian",
        Encoding::BinaryBigEndian => "PLY binary big endian",
    };
    // The counts against the file's size, before anything is read for them.
    let left = size.saturating_sub(header_bytes);
    let mut need: u64 = 0;
    for e in header.elements.values() {
        let each = min_element_bytes(e, header.encoding);
        need = need.saturating_add((e.count as u64).saturating_mul(each));
        if need > left {
            return Err(err(
                None,
                format!(
                    "the header declares {} `{}` elements (at least {each} bytes each), more \
                     than the {left} bytes after the header can hold",
                    e.count, e.name
                ),
            ));
        }
    }
    let Some(vdef) = header.elements.get("vertex") else {
        return Err(err(
            None,
            "the header declares no `vertex` element".to_string(),
        ));
    };
    for axis in ["x", "y", "z"] {
        match vdef.properties.get(axis).map(|p| &p.data_type) {
            Some(PropertyType::Scalar(_)) => {}
            Some(PropertyType::List(..)) => {
                return Err(err(None, format!("the vertex property `{axis}` is a list")))
            }
            None => {
                return Err(err(
                    None,
                    format!("the vertex element has no `{axis}` property"),
                ))
            }
        }
    }
    if let Some(fdef) = header.elements.get("face") {
        if !fdef
            .properties
            .iter()
            .any(|(n, p)| is_index_list(n) && matches!(p.data_type, PropertyType::List(..)))
        {
            return Err(err(
                None,
                "the face element has no `vertex_indices` list".to_string(),
            ));
        }
    }
    let mut line = header_lines;
    let mut text = String::new();
    let mut vertices: Vec<DVec3> = Vec::new();
    // Vertex normals when the vertex element has scalar `nx`, `ny`, `nz`: each face's
    // corners then take their vertices' normals.
    let with_normals = ["nx", "ny", "nz"].iter().all(|a| {
        matches!(
            vdef.properties.get(*a).map(|p| &p.data_type),
            Some(PropertyType::Scalar(_))
        )
    });
    let mut normals: Vec<DVec3> = Vec::new();
    let mut polys = Polygons::default();
    let vparser = Parser::<Vertex>::new();
    let fparser = Parser::<Face>::new();
    let sparser = Parser::<Skip>::new();
    let mut poly: Vec<u32> = Vec::new();
    for (name, def) in &header.elements {
        for k in 0..def.count {
            let offset = reader.get_ref().pos;
            let at = match header.encoding {
                Encoding::Ascii => Location::Line(line + 1),
                _ => Location::Byte(offset),
            };
            let failed = |e: ply_rs_bw::parser::ParseError| {
                let what = if e.kind() == std::io::ErrorKind::UnexpectedEof {
                    format!(
                        "the file ends in `{name}` element {k} of the {} the header declares",
                        def.count
                    )
                } else {
                    format!("`{name}` element {k}: {}", first_line(&e.to_string()))
                };
                err(Some(at), what)
            };
            macro_rules! element {
                ($parser:expr) => {
                    match header.encoding {
                        Encoding::Ascii => {
                            text.clear();
                            let n = reader
                                .get_mut()
                                .read_line(&mut text)
                                .map_err(|e| err(Some(at), format!("cannot read: {e}")))?;
                            if n == 0 {
                                return Err(err(
                                    Some(at),
                                    format!(
                                        "the file ends in `{name}` element {k} of the {} the \
                                         header declares",
                                        def.count
                                    ),
                                ));
                            }
                            line += 1;
                            $parser.read_ascii_element(&text, def).map_err(failed)?
                        }
                        Encoding::BinaryLittleEndian => $parser
                            .read_little_endian_element(reader.get_mut(), def)
                            .map_err(failed)?,
                        Encoding::BinaryBigEndian => $parser
                            .read_big_endian_element(reader.get_mut(), def)
                            .map_err(failed)?,
                    }
                };
            }
            match name.as_str() {
                "vertex" => {
                    let v: Vertex = element!(vparser);
                    let [Some(x), Some(y), Some(z)] = v.xyz else {
                        return Err(err(Some(at), format!("vertex {k} lacks a coordinate")));
                    };
                    let p = DVec3::new(x, y, z);
                    if !p.is_finite() {
                        return Err(err(
                            Some(at),
                            format!(
                                "vertex {k} has a coordinate that is not finite (<{x}, {y}, {z}>)"
                            ),
                        ));
                    }
                    vertices.push(p);
                    if with_normals {
                        let [Some(x), Some(y), Some(z)] = v.normal else {
                            return Err(err(Some(at), format!("vertex {k} lacks a normal")));
                        };
                        normals.push(DVec3::new(x, y, z));
                    }
                }
                "face" => {
                    let f: Face = element!(fparser);
                    let ids = f.indices.unwrap_or_default();
                    poly.clear();
                    for &i in &ids {
                        match u32::try_from(i) {
                            Ok(i) => poly.push(i),
                            Err(_) => {
                                return Err(err(
                                    Some(at),
                                    format!("face {k}: vertex index {i} out of range"),
                                ))
                            }
                        }
                    }
                    if with_normals {
                        polys.push_with_normals(&poly, &poly, at);
                    } else {
                        polys.push(&poly, at);
                    }
                }
                _ => {
                    let _: Skip = element!(sparser);
                }
            }
        }
    }
    Mesh::build(file, kind.to_string(), vertices, polys, normals)
}

/// A parser's message on one line, without its line prefix (the location says it) and
/// without the copy of the input it quotes.
fn first_line(s: &str) -> String {
    let mut s = match s.split_once(": ") {
        Some((l, rest)) if l.starts_with("Line ") => rest,
        _ => s,
    }
    .to_string();
    // The quoted input line, which may hold its own line end.
    if let Some(i) = s.find("String: '") {
        let end = s[i + 9..].find('\'').map_or(s.len(), |j| i + 9 + j + 1);
        s.replace_range(i..end, "");
    }
    s.lines()
        .map(|l| l.trim().trim_end_matches([',', ' ']))
        .filter(|l| !l.is_empty() && !l.starts_with("String:"))
        .map(|l| l.trim_end_matches('.'))
        .collect::<Vec<_>>()
        .join(": ")
}

//! Wavefront OBJ through the `tobj` crate. `tobj` reads the geometry (positions in `f64`, the
//! faces of every group); a scan of the lines beside it gives every face its line, tells
//! faces (`f`) from polylines (`l`, which are no surface and are skipped), and finds what
//! `tobj` accepts or reports without a line: coordinates that are NaN or infinite, faces of
//! fewer than three vertices, vertex indices out of range (checked, as `tobj` does, against
//! the vertices read by the end of the face's group, so a face may name a vertex given after
//! it in its group). Materials are not read (`mtllib` names no file that is opened); comment
//! and material lines may hold any bytes, group and object names any bytes beyond ASCII.

use std::io::{BufRead, Read};

use glam::DVec3;

use super::{Location, Mesh, MeshError, Polygons};

/// One `f` or `l` line.
struct FaceLine {
    line: u64,
    polyline: bool,
    /// Every corner names a normal (`v//vn`, `v/vt/vn`): `tobj` makes one up for a corner
    /// without.
    normals: bool,
}

pub(super) fn read(file: &str, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let lines = scan(file, bytes)?;
    // `..Default::default()` stands for the fields `tobj`'s optional features add.
    #[allow(clippy::needless_update)]
    let opts = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: false,
        ignore_lines: false,
        ..Default::default()
    };
    let filtered = for_tobj(bytes);
    let bytes = &filtered[..];
    let mut reader = Tracked { bytes, pos: 0 };
    let (models, _materials) =
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed)).map_err(
            |e| {
                let at = line_at(bytes, reader.pos);
                let hint = match e {
                    tobj::LoadError::FaceTexCoordOutOfBounds
                    | tobj::LoadError::FaceNormalOutOfBounds
                    | tobj::LoadError::FaceColorOutOfBounds => {
                        " (in a face of the group that ends at this line)"
                    }
                    _ => "",
                };
                MeshError {
                    file: file.to_string(),
                    at: Some(Location::Line(at)),
                    message: format!("{e}{hint}"),
                }
            },
        )?;
    let mut vertices = Vec::new();
    let mut normals = Vec::new();
    let mut polys = Polygons::default();
    let mut next = lines.iter();
    for model in &models {
        let m = &model.mesh;
        let offset = vertices.len();
        vertices.extend(
            m.positions
                .chunks_exact(3)
                .map(|p| DVec3::new(p[0], p[1], p[2])),
        );
        // Normals count when every corner of the group's faces names one.
        let normal_offset = normals.len();
        let with_normals =
            !m.normal_indices.is_empty() && m.normal_indices.len() == m.indices.len();
        if with_normals {
            normals.extend(
                m.normals
                    .chunks_exact(3)
                    .map(|n| DVec3::new(n[0], n[1], n[2])),
            );
        }
        let mut poly_normals = Vec::new();
        let threes;
        let arities: &[u32] = if m.face_arities.is_empty() {
            threes = vec![3u32; m.indices.len() / 3];
            &threes
        } else {
            &m.face_arities
        };
        let mut start = 0usize;
        let mut poly = Vec::new();
        for &n in arities {
            let end = start + n as usize;
            let (Some(face), Some(ids)) = (next.next(), m.indices.get(start..end)) else {
                return Err(mismatch(file));
            };
            start = end;
            if face.polyline {
                continue;
            }
            poly.clear();
            for &i in ids {
                let i = u32::try_from(offset + i as usize).map_err(|_| mismatch(file))?;
                poly.push(i);
            }
            let at = Location::Line(face.line);
            match m.normal_indices.get(start - ids.len()..start) {
                Some(nids) if with_normals && face.normals => {
                    poly_normals.clear();
                    for &i in nids {
                        let i = u32::try_from(normal_offset + i as usize)
                            .map_err(|_| mismatch(file))?;
                        poly_normals.push(i);
                    }
                    polys.push_with_normals(&poly, &poly_normals, at);
                }
                _ => polys.push(&poly, at),
            }
        }
    }
    if next.next().is_some() {
        return Err(mismatch(file));
    }
    Mesh::build(file, "OBJ".to_string(), vertices, polys, normals)
}

/// The first word of a line, for lines that may not be UTF-8.
fn keyword(line: &[u8]) -> &[u8] {
    let start = line
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(line.len());
    let rest = &line[start..];
    let end = rest
        .iter()
        .position(|b| b.is_ascii_whitespace())
        .unwrap_or(rest.len());
    &rest[..end]
}

/// Lines whose text the mesh does not need, where other tools put any bytes: comments, and
/// material names and libraries (materials are not read).
fn is_free_text(kw: &[u8]) -> bool {
    kw.starts_with(b"#") || kw == b"usemtl" || kw == b"mtllib"
}

/// Names of groups, objects and smoothing groups: read for their boundaries only.
fn is_name(kw: &[u8]) -> bool {
    kw == b"g" || kw == b"o" || kw == b"s"
}

/// The bytes `tobj` reads: comment and material lines blanked (spaces, so lines and offsets
/// stay), bytes beyond ASCII in names made `_` (`tobj` takes only UTF-8 text).
fn for_tobj(bytes: &[u8]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    let mut start = 0;
    for raw in bytes.split(|&b| b == b'\n') {
        let line = &mut out[start..start + raw.len()];
        let kw = keyword(raw);
        if is_free_text(kw) {
            line.fill(b' ');
        } else if is_name(kw) {
            for b in line.iter_mut().filter(|b| !b.is_ascii()) {
                *b = b'_';
            }
        }
        start += raw.len() + 1;
    }
    out
}

fn mismatch(file: &str) -> MeshError {
    MeshError {
        file: file.to_string(),
        at: None,
        message: "the OBJ reader's faces do not match the file's face lines".to_string(),
    }
}

/// The line (1-based) the reader stopped in, having consumed `pos` bytes.
fn line_at(bytes: &[u8], pos: usize) -> u64 {
    let pos = pos.min(bytes.len());
    let newlines = bytes[..pos].iter().filter(|&&b| b == b'\n').count() as u64;
    if pos > 0 && bytes[pos - 1] == b'\n' {
        newlines
    } else {
        newlines + 1
    }
}

/// The bytes as `tobj` reads them, counting what it consumed.
struct Tracked<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Read for Tracked<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let rest = &self.bytes[self.pos..];
        let n = rest.len().min(buf.len());
        buf[..n].copy_from_slice(&rest[..n]);
        self.pos += n;
        Ok(n)
    }
}

impl BufRead for Tracked<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        Ok(&self.bytes[self.pos..])
    }
    fn consume(&mut self, amt: usize) {
        self.pos = (self.pos + amt).min(self.bytes.len());
    }
}

/// The face lines of the file, in order; the first problem `tobj` would not locate is an
/// error.
fn scan(file: &str, bytes: &[u8]) -> Result<Vec<FaceLine>, MeshError> {
    let err = |line: u64, message: String| MeshError {
        file: file.to_string(),
        at: Some(Location::Line(line)),
        message,
    };
    let mut faces = Vec::new();
    let mut vertices: i64 = 0;
    // Faces of the current group: line and greatest vertex index (0-based).
    let mut pending: Vec<(u64, i64)> = Vec::new();
    let check = |pending: &mut Vec<(u64, i64)>, vertices: i64| {
        let bad = pending.iter().find(|&&(_, i)| i >= vertices).copied();
        pending.clear();
        match bad {
            Some((line, i)) => Err(err(
                line,
                format!(
                    "vertex index {} out of range: {vertices} vertices by the end of the face's group",
                    i + 1
                ),
            )),
            None => Ok(()),
        }
    };
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = n as u64 + 1;
        let kw = keyword(raw);
        if is_free_text(kw) {
            continue;
        }
        let lossy;
        let text = match std::str::from_utf8(raw) {
            Ok(t) => t,
            Err(_) if is_name(kw) => {
                lossy = String::from_utf8_lossy(raw);
                &lossy
            }
            Err(e) => return Err(err(line, format!("not UTF-8 text ({e})"))),
        };
        let mut words = text.split_whitespace();
        match words.next() {
            Some("v") => {
                let mut c = [0.0f64; 3];
                for (k, slot) in c.iter_mut().enumerate() {
                    let w = words.next().ok_or_else(|| {
                        err(line, format!("vertex has {k} coordinates; expected x y z"))
                    })?;
                    *slot = w.parse().map_err(|_| {
                        err(line, format!("vertex coordinate `{w}` is not a number"))
                    })?;
                }
                let rest: Vec<&str> = words.collect();
                if let [w] = rest[..] {
                    let w: f64 = w
                        .parse()
                        .map_err(|_| err(line, format!("vertex weight `{w}` is not a number")))?;
                    if w == 0.0 {
                        return Err(err(line, "vertex weight w is 0".to_string()));
                    }
                    for v in &mut c {
                        *v /= w;
                    }
                }
                if let Some(bad) = c.iter().find(|v| !v.is_finite()) {
                    return Err(err(
                        line,
                        format!(
                            "vertex {} has a coordinate that is not finite ({bad})",
                            vertices + 1
                        ),
                    ));
                }
                vertices += 1;
            }
            Some(kw @ ("f" | "l")) => {
                let polyline = kw == "l";
                let mut count = 0usize;
                let mut max = -1i64;
                let mut normals = true;
                for w in words {
                    count += 1;
                    normals &= w.split('/').nth(2).is_some_and(|n| !n.is_empty());
                    let v = w.split('/').next().unwrap_or("");
                    let i: i64 = v.parse().map_err(|_| {
                        err(line, format!("`{w}` does not start with a vertex index"))
                    })?;
                    let resolved = match i {
                        0 => {
                            return Err(err(
                                line,
                                "vertex index 0 out of range (OBJ counts vertices from 1)"
                                    .to_string(),
                            ))
                        }
                        i if i < 0 => vertices + i,
                        i => i - 1,
                    };
                    if resolved < 0 {
                        return Err(err(
                            line,
                            format!("vertex index {i} out of range: {vertices} vertices before it"),
                        ));
                    }
                    max = max.max(resolved);
                }
                if !polyline && count < 3 {
                    return Err(err(
                        line,
                        format!("face has {count} vertices; a face needs at least 3"),
                    ));
                }
                pending.push((line, max));
                faces.push(FaceLine {
                    line,
                    polyline,
                    normals,
                });
            }
            Some("o" | "g") => check(&mut pending, vertices)?,
            _ => {}
        }
    }
    check(&mut pending, vertices)?;
    Ok(faces)
}
